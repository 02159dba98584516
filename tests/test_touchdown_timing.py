"""One definition of the touchdown and its sink rate, shared by ``gearmon simulate`` and ``gearmon analyze``.

The definition (docs/simulate.md, docs/analyze.md): the touchdown is the first gear contact, nose
or main, whichever touches first; the sink rate is the CG sink speed at that instant. Issue 17's
acceptance 5: every shipped airframe, ``simulate --tlog`` at sink rates 0.5-3.5 m/s, then
``analyze`` noise-free: the touchdown within two IMU samples of the first gear contact, the sink
rate within 5 % of simulate's, and the hard-landing verdict of each threshold the same on both
sides of it.

The truth is the JSBSim run's own: the first weight-on-wheel sample of any strut's contact
(``ContactRun.first_contact_time``, on the log's clock: plus ``BOOT_LEAD``) and the CG vertical
speed there. The log is what ``gearmon simulate --tlog`` writes (``flight_record`` then
``write_tlog``, as in ``gearmon/cli.py``); it is analyzed as ``gearmon analyze --aircraft`` does.
Records of 5 s after each contact instead of 15 s keep the sweep short: the touchdown, the descent
and the impact are the same (the 737 mains are then too short to assess, which leaves their
contacts in place), and the calibrations are shared in one cache dict.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from gearmon.pipeline.analyze import analyze_log
from gearmon.sim.airframe import load_airframe
from gearmon.sim.landing import SimulatedLanding, simulate_landing
from gearmon.sim.synthetic import BOOT_LEAD, flight_record
from gearmon.telemetry.writer import write_tlog

AIRFRAMES = ("737", "pa28", "uav20")
#: The issue's range, every 0.5 m/s. [m/s]
SINK_RATES = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5)
#: Beside them, each airframe's sink-rate limit x (1 -+ 3 %): cases just on each side of it, 3 %
#: being outside the 2.5 % within which simulate holds the descent it flies
#: (``gearmon.sim.jsbsim_session.SINK_RATE_ACCEPTANCE``; the CG height's reading of it is asserted
#: below), so the verdict on each side is not in doubt. [-]
NEAR_LIMIT = (0.97, 1.03)
#: uav20 reaches its 6 g load-factor limit only at 3.5 m/s (6.00 g): one case above it. [m/s]
EXTRA = {"uav20": (4.0,)}
#: A load factor this close to its limit is not compared: the tlog's SCALED_IMU is in 1 mG steps
#: and the IMU's 200 Hz samples of the 1 kHz peak differ from it by up to 3 mG here. [g]
LOAD_BAND = 0.01
#: A rule judged at its table's recorder rate (the 737's Boeing AMM rule at 16 Hz) reads the median over the
#: recorder's sampling phases: from simulate's run and from the tlog's 200 Hz IMU those medians are of different
#: phase sets (the pulse's shape between samples), so a reading this close to the threshold is not compared. [g]
RATE_BAND = 0.05
RECORD = 5.0  # record length after each contact [s]


def _first_gear_contact(landing: SimulatedLanding) -> float:
    """The JSBSim run's first weight on any strut's wheel, on the log's clock. [s]"""
    contacts = [landing.run.contacts[s.contact].first_contact_time for s in landing.airframe.struts]
    return BOOT_LEAD + min(t for t in contacts if math.isfinite(t))


def height_sink_rate(landing: SimulatedLanding) -> float:
    """The CG's descent over the last sample before the first gear contact, from the JSBSim run's CG height
    (not from its vertical-speed output, which simulate's sink rate and the trim controller read). [m/s]"""
    run = landing.run
    wow = np.any([run.contacts[s.contact].wow for s in landing.airframe.struts], axis=0)
    i = int(np.argmax(wow))
    assert wow[i] and i > 0
    return float((run.cg_height[i - 1] - run.cg_height[i]) / (run.t[i] - run.t[i - 1]))


def _threshold_verdicts(reasons: list[str] | tuple[str, ...]) -> tuple[bool, bool]:
    """(sink-rate limit exceeded, load-factor limit exceeded) from a list of hard-landing reasons."""
    return any(r.startswith("sink rate") for r in reasons), any(r.startswith("peak load factor") for r in reasons)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[dict[str, float | bool]]]:
    """Per airframe, per case: simulate's figures and analyze's, in one process (one calibration cache)."""
    folder: Path = tmp_path_factory.mktemp("timing")
    cache: dict = {}
    out: dict[str, list[dict[str, float | bool]]] = {}
    for name in AIRFRAMES:
        frame = load_airframe(name)
        rates = sorted({*SINK_RATES, *(frame.sink_rate_limit * f for f in NEAR_LIMIT), *EXTRA.get(name, ())})
        rows = []
        for v in rates:
            landing = simulate_landing(frame, sink_rate=v, duration=RECORD)
            path = folder / f"{name}-{v:.3f}.tlog"
            write_tlog(path, flight_record(landing))
            (found,) = analyze_log(path, frame, cache=cache).landings
            (cg_only,) = analyze_log(path).landings  # without --aircraft: the CG IMU's impact alone
            sim_sink, sim_load = _threshold_verdicts(landing.hard_landing_reasons())
            got_sink, got_load = _threshold_verdicts(found.hard_landing_reasons)
            # the airframe rule's load-factor criterion as analyze judged it (a rate-dependent rule judges what its
            # table's recorder reads: docs/airframe.md), and its threshold
            assert found.verdict is not None
            load_check = next(c for c in found.verdict.checks if c.quantity == "peak_load_factor" and c.level == "hard")
            rows.append(
                {
                    "asked": v,
                    "contact": _first_gear_contact(landing),
                    "touchdown": found.touchdown.time,
                    "cg_touchdown": cg_only.touchdown.time,
                    "imu_rate": frame.imu_rate,
                    "sim_sink_rate": landing.sink_rate,
                    "height_sink_rate": height_sink_rate(landing),
                    "sink_rate": found.sink_rate,
                    "sim_peak": landing.peak_load_factor,
                    "peak": found.peak_load_factor,
                    "sim_hard_sink": sim_sink,
                    "hard_sink": got_sink,
                    "sim_hard_load": sim_load,
                    "hard_load": got_load,
                    "sink_limit": frame.sink_rate_limit,
                    "load_limit": load_check.threshold,
                    "judged_load": load_check.value,
                    "band": LOAD_BAND if load_check.rate == found.verdict.rate else RATE_BAND,
                }
            )
        out[name] = rows
    return out


@pytest.mark.parametrize("name", AIRFRAMES)
def test_simulate_reports_the_sink_rate_at_the_first_gear_contact(sweep, name: str) -> None:
    """simulate's sink rate is the CG's descent at the first gear contact, read independently from the CG
    height, and that descent is the one asked.

    The trim controller accepts its own reading within 2.5 % (SINK_RATE_ACCEPTANCE) and raises otherwise,
    so a check of that reading against 2.5 % could not fail; the CG height's difference over the last
    millisecond of flight is another reading. Limits: simulate's figure within 0.2 % of it (one state
    read twice; the ground effect's deceleration over 1 ms is far below it) and the descent within the
    2.5 % gearmon promises (docs/simulate.md), a tenth of the 737's 0.3 m/s margin to its hard-landing limit.
    """
    for row in sweep[name]:
        assert row["sim_sink_rate"] == pytest.approx(row["height_sink_rate"], rel=0.002), row
        assert row["height_sink_rate"] == pytest.approx(row["asked"], rel=0.025), row


@pytest.mark.parametrize("name", AIRFRAMES)
def test_touchdown_within_two_imu_samples_of_the_first_gear_contact(sweep, name: str) -> None:
    for row in sweep[name]:
        samples = (row["touchdown"] - row["contact"]) * row["imu_rate"]
        assert abs(samples) <= 2.0 + 1e-6, row  # 1e-6: the clocks' float rounding


#: Without an airframe the touchdown is the onset of the CG IMU's impact (gearmon.pipeline.detect.impact_onset):
#: the struts' shocks rise smoothly (a Gaussian pulse from the contact, eq. 10), the nose's over
#: 0.1 s, so the CG record leaves its noise a few samples after the first contact. Measured in
#: this sweep: 0-9 samples late (737 at 0.5 m/s the latest: 8.8); docs/analyze.md states it. [-]
CG_ONSET_LATE = 10.0


@pytest.mark.parametrize("name", AIRFRAMES)
def test_cg_only_onset_resolution(sweep, name: str) -> None:
    for row in sweep[name]:
        samples = (row["cg_touchdown"] - row["contact"]) * row["imu_rate"]
        assert -1e-6 <= samples <= CG_ONSET_LATE, row


@pytest.mark.parametrize("name", AIRFRAMES)
def test_sink_rate_within_five_percent_of_simulate(sweep, name: str) -> None:
    for row in sweep[name]:
        assert row["sink_rate"] == pytest.approx(row["sim_sink_rate"], rel=0.05), row


@pytest.mark.parametrize("name", AIRFRAMES)
def test_hard_landing_verdict_is_simulate_s_on_both_sides_of_each_threshold(sweep, name: str) -> None:
    rows = sweep[name]
    for row in rows:
        assert row["hard_sink"] == row["sim_hard_sink"], row
        if abs(row["judged_load"] - row["load_limit"]) > row["band"]:
            assert row["hard_load"] == row["sim_hard_load"], row
    # both sides of both thresholds are in the sweep (else the test could not fail)
    assert {r["sim_hard_sink"] for r in rows} == {False, True}
    assert {r["sim_hard_load"] for r in rows if abs(r["judged_load"] - r["load_limit"]) > r["band"]} == {False, True}
    # and the sink-rate cases next to the limit, 3 % either side, are among them
    near = [r for r in rows if abs(r["sim_sink_rate"] / r["sink_limit"] - 1.0) < 0.05]
    assert {r["sim_hard_sink"] for r in near} == {False, True}


def test_peak_load_factor_is_simulate_s(sweep) -> None:
    """The CG IMU carries the simulation's load factor: its 200 Hz peak within 5 mG of the 1 kHz one."""
    for rows in sweep.values():
        peaks = np.array([[r["peak"], r["sim_peak"]] for r in rows])
        np.testing.assert_allclose(peaks[:, 0], peaks[:, 1], atol=0.005)
