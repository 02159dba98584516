"""Simulated landings: JSBSim touchdowns through the oleo models to the assessment, against the truth."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from pymavlink import mavutil
from test_touchdown_timing import height_sink_rate

from gearmon.core.errors import ParameterError
from gearmon.sim.airframe import load_airframe
from gearmon.sim.landing import assess_landing, simulate_landing, to_dict
from gearmon.sim.synthetic import flight_record
from gearmon.telemetry.writer import write_tlog

AIRFRAMES = ("737", "pa28", "uav20")


@pytest.fixture(scope="module")
def frames():
    return {name: load_airframe(name) for name in AIRFRAMES}


@pytest.mark.parametrize("name", AIRFRAMES)
def test_sink_rate_is_the_one_asked(frames, name):
    """For every airframe and 0.5, 1, 2, 3 m/s, the CG's descent at touchdown, read from the run's CG height
    (test_touchdown_timing.height_sink_rate, not the vertical speed the trim controller accepts within
    2.5 % of its own reading), is within 2.5 % of the request, and simulate reports it within 0.2 %."""
    for sink in (0.5, 1.0, 2.0, 3.0):
        landing = simulate_landing(frames[name], sink_rate=sink, duration=5.0)
        descent = height_sink_rate(landing)
        assert abs(descent - sink) <= 0.025 * sink, (name, sink, descent)
        assert abs(landing.sink_rate - descent) <= 0.002 * descent, (name, sink, landing.sink_rate, descent)


@pytest.fixture(scope="module")
def transport_landings(frames):
    """The transport at 2 m/s: healthy; one main strut at 0.6; both again with the default noise."""
    frame = frames["737"]
    cases = {}
    for label, health in (("healthy", {}), ("left_main_0.6", {"left_main": 0.6})):
        for noise in (0.0, frame.noise_rms):
            landing = simulate_landing(frame, sink_rate=2.0, health=health, noise=noise, seed=7)
            cases[label, noise > 0] = (landing, assess_landing(landing))
    return cases


@pytest.mark.parametrize("label", ["healthy", "left_main_0.6"])
@pytest.mark.parametrize(("noisy", "zeta_tol", "health_tol"), [(False, 0.02, 0.08), (True, 0.04, 0.15)])
def test_transport_estimates_match_the_truth(transport_landings, label, noisy, zeta_tol, health_tol):
    """Issue acceptance: zeta2 within 0.02 and health within 0.08 of the truth noise-free, 0.04 and
    0.15 with the airframe's default noise, for every strut."""
    landing, assessments = transport_landings[label, noisy]
    for strut, est in zip(landing.struts, assessments, strict=True):
        assert est.assessable, (strut.name, est.reason)
        assert abs(est.zeta2 - strut.zeta2_true) <= zeta_tol, (strut.name, est.zeta2, strut.zeta2_true)
        assert abs(est.health - strut.health) <= health_tol, (strut.name, est.health, strut.health)


def test_noise_free_records_give_the_true_index(transport_landings):
    """Without noise the sensor records carry the oleo model's index (anti-aliased and decimated to
    200 Hz: within 2e-3, the FIR's ripple in the band)."""
    landing, assessments = transport_landings["healthy", False]
    for strut, est in zip(landing.struts, assessments, strict=True):
        assert abs(est.damping_index - strut.damping_index) < 2e-3


def test_truth_is_physical(transport_landings):
    """zeta2_true from the strut's own parameters and its simulated peak stroke velocity (eq. 8 and
    15 written out here), never from an index; the 737 mains are orifice dampers (alpha = 2)."""
    landing, _ = transport_landings["left_main_0.6", False]
    for strut in landing.struts:
        car = strut.car
        a2, alpha, k2, M = (float(np.asarray(getattr(car, f))) for f in ("a2", "alpha", "k2", "M"))
        v = float(np.max(np.abs(strut.response.stroke_rate)))
        c2e = 2.0 * a2 * v ** (alpha - 1.0) / (alpha + 1.0)
        assert strut.zeta2_true == pytest.approx(c2e / (2.0 * math.sqrt(k2 * M)), rel=1e-12)
    assert {s.name: s.definition.damper_alpha for s in landing.struts} == {"nose": 1.0, "left_main": 2.0, "right_main": 2.0}


def test_a_degraded_strut_is_told_apart(transport_landings):
    landing, assessments = transport_landings["left_main_0.6", False]
    by_name = {a.name: a for a in assessments}
    assert by_name["left_main"].health < landing.airframe.service_health < by_name["right_main"].health
    doc = to_dict(landing, assessments)
    verdicts = {s["name"]: s["verdict"] for s in doc["struts"]}
    assert verdicts == {"nose": "OK", "left_main": "SERVICE", "right_main": "OK"}


def test_hard_landing_exactly_when_a_threshold_is_exceeded(transport_landings, tmp_path):
    """Each threshold just above and just below this landing's own figure, the other out of reach (the ``limits``
    rule of ``[thresholds]``: the 737 file without its ``[hard_landing]`` table)."""
    landing, _ = transport_landings["healthy", False]
    sink, nz = landing.sink_rate, landing.peak_load_factor
    text = landing.airframe.path.read_text(encoding="utf-8")
    head, _, rest = text.partition("[hard_landing]")
    plain = tmp_path / "gearmon.toml"
    plain.write_text(head + "[servicing]" + rest.partition("\n[servicing]")[2], encoding="utf-8")
    frame = dataclasses.replace(landing.airframe, path=plain)
    for sink_limit, nz_limit, expected in (
        (sink * 0.99, 9.0, True),
        (sink * 1.01, 9.0, False),
        (9.0, nz * 0.99, True),
        (9.0, nz * 1.01, False),
    ):
        changed = dataclasses.replace(
            landing, airframe=dataclasses.replace(frame, sink_rate_limit=sink_limit, load_factor_limit=nz_limit)
        )
        assert changed.hard_landing is expected, (sink_limit, nz_limit)
        assert len(changed.hard_landing_reasons()) == int(expected)


def test_load_factor_is_one_before_touchdown(transport_landings):
    """Steady descent: 1 g at the CG until the first contact (exactly: no strut force yet)."""
    landing, _ = transport_landings["healthy", False]
    before = landing.run.t < landing.run.touchdown_time - 0.2
    assert np.all(landing.load_factor[before] == 1.0)
    assert landing.peak_load_factor > 1.0


def test_bottoming_out_is_a_hard_landing_and_an_inspection(frames):
    """A travel shorter than the stroke: the landing lists the bottoming among its hard-landing
    reasons, and the assessment sees it from the records alone (verdict INSPECT)."""
    frame = frames["uav20"]
    struts = tuple(dataclasses.replace(s, travel=0.005) for s in frame.struts)
    landing = simulate_landing(dataclasses.replace(frame, struts=struts), sink_rate=2.0)
    assert all(s.bottomed and s.max_stroke > 0.005 for s in landing.struts)
    reasons = landing.hard_landing_reasons()
    for s in landing.struts:
        assert any(r.startswith(f"{s.name} bottomed out: stroke ") for r in reasons), reasons
    doc = to_dict(landing, assess_landing(landing))
    assert landing.hard_landing and doc["hard_landing"]
    assert {s["verdict"] for s in doc["struts"]} == {"INSPECT"}


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(sink_rate=0.0), "sink rate must be a positive"),
        (dict(sink_rate=-1.0), "sink rate must be a positive"),
        (dict(sink_rate=2.0, health={"tail": 0.5}), "no strut 'tail'"),
        (dict(sink_rate=2.0, health={"nose": 0.0}), r"health of nose must be in \[0.02, 2\], got 0.0"),
        (dict(sink_rate=2.0, health={"nose": 2.5}), r"health of nose must be in \[0.02, 2\], got 2.5"),
        (dict(sink_rate=2.0, stiffness={"nose": 0.01}), r"stiffness of nose must be in \[0.02, 2\], got 0.01"),
        (dict(sink_rate=2.0, stiffness={"tail": 0.5}), "no strut 'tail'"),
        (dict(sink_rate=2.0, noise=-0.1), "noise must be a non-negative"),
    ],
)
def test_bad_arguments(frames, kwargs, message):
    with pytest.raises(ParameterError, match=message):
        simulate_landing(frames["737"], **kwargs)


def test_tlog_reads_back_with_the_airframe_rates(frames, tmp_path):
    """The tlog of a simulated landing reads through pymavlink's own reader with zero bad packets,
    and each stream's rate is the airframe file's (autopilot clock; within 1 %)."""
    frame = frames["737"]
    landing = simulate_landing(frame, sink_rate=2.0, duration=15.0)
    path = tmp_path / "landing.tlog"
    write_tlog(path, flight_record(landing))
    log = mavutil.mavlink_connection(str(path))
    times: dict[str, list[float]] = {}
    bad = 0
    while True:
        msg = log.recv_match()
        if msg is None:
            break
        kind = msg.get_type()
        if kind == "BAD_DATA":
            bad += 1
            continue
        key = f"NAMED_VALUE_FLOAT:{msg.name}" if kind == "NAMED_VALUE_FLOAT" else kind
        stamp = msg.time_usec * 1e-6 if kind == "HIGHRES_IMU" else getattr(msg, "time_boot_ms", math.nan) * 1e-3
        times.setdefault(key, []).append(stamp)
    assert bad == 0
    expected = {frame.imu_message: frame.imu_rate}
    for s in frame.struts:
        expected[s.gear_stream.split(".")[0]] = s.gear_rate
    for key, rate in expected.items():
        t = np.asarray(times[key])
        measured = (t.size - 1) / (t[-1] - t[0])
        assert abs(measured - rate) <= 0.01 * rate, (key, measured, rate)
    for kind in ("HEARTBEAT", "SYSTEM_TIME", "ATTITUDE", "GLOBAL_POSITION_INT", "VFR_HUD", "EXTENDED_SYS_STATE"):
        assert kind in times


@pytest.mark.parametrize("name", ["pa28", "uav20"])
def test_power_law_struts_read_back_their_health(frames, name):
    """The power-law airframes (alpha 1.5 and 0.8) at 2 m/s, noise-free, one main strut at 0.6: the
    same limits as the transport's (zeta2 0.02, health 0.08), and the free exponent search finds
    the damper's exponent (within 0.05: the search's grid step is 0.1, refined by a parabola)."""
    landing = simulate_landing(frames[name], sink_rate=2.0, health={"right_main": 0.6})
    for strut, est in zip(landing.struts, assess_landing(landing), strict=True):
        assert est.assessable, (strut.name, est.reason)
        assert abs(est.alpha - strut.definition.damper_alpha) <= 0.05, (strut.name, est.alpha)
        assert abs(est.zeta2 - strut.zeta2_true) <= 0.02, (strut.name, est.zeta2, strut.zeta2_true)
        assert abs(est.health - strut.health) <= 0.08, (strut.name, est.health, strut.health)
