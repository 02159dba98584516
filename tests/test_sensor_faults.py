"""Accelerometer gain errors found, named and kept out of the damper's reading (issue 24, "sensors as they are").

Closed-form records first (:mod:`gearmon.core.sensor_checks`: 1 g in steady windows, the ratio of
two rigidly joined accelerometers), then the coupled world: JSBSim's rigid airframe on gearmon's
legs, a pa28 with its left main worn to 0.5, its sensors built with a scale error on one stream
(``--gain``), the MAVLink log written and read back, ``analyze_log(..., airframe_model="rigid")``.
The truth is the gain the world applied. The shipped airframes have no fuselage accelerometer
stream of their own (the fuselage record above each strut is the CG IMU moved there), so the
fuselage record's gain is the CG IMU's (``gain imu=``).
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import pytest

from gearmon.core.sensor_checks import (
    FAULT_SIGMAS,
    GAIN_TOLERANCE,
    STEADY_RATE,
    STEADY_WINDOW,
    GainCheck,
    hanging_gain,
    steady_gain,
    steady_windows,
)
from gearmon.core.units import STANDARD_GRAVITY as G
from gearmon.pipeline.analyze import analyze_log
from gearmon.sim.airframe import load_airframe
from gearmon.sim.coupled import run_coupled
from gearmon.sim.coupled_landing import landing_from_raw, legs_of
from gearmon.sim.synthetic import flight_record
from gearmon.telemetry.writer import write_tlog

WORN = {"left_main": 0.5}


def test_steady_gain_reads_the_scale_where_the_gyros_are_quiet() -> None:
    # 10 s at 200 Hz: a body-z accelerometer with gain 1.3 on an airframe pitched 0.05 rad and rolled
    # 0.1 rad, steady except for a 2 s pull-up (pitch rate 0.05 rad/s, 2 g) that must not count
    fs, gain, pitch, roll = 200.0, 1.3, 0.05, 0.1
    t = np.arange(0.0, 10.0, 1.0 / fs)
    rng = np.random.default_rng(3)
    q = np.where((t >= 2.0) & (t < 4.0), 0.05, 0.0) + rng.normal(0.0, 0.002, t.size)
    p = rng.normal(0.0, 0.002, t.size)
    f = gain * G * math.cos(pitch) * math.cos(roll) + rng.normal(0.0, 0.1, t.size)
    f = np.where((t >= 2.0) & (t < 4.0), 2.0 * G, f)
    windows = steady_windows(t, p, q)
    # 20 windows of STEADY_WINDOW = 0.5 s; the 4 in the pull-up have a mean rate of 0.05 > STEADY_RATE
    assert STEADY_WINDOW == 0.5 and STEADY_RATE < 0.05
    assert len(windows) == 20 - 4 - 1  # the last window ends at the record's end: searchsorted's edges stop before it
    check = steady_gain(t, f, np.full(t.size, pitch), np.full(t.size, roll), windows)
    assert check is not None and check.basis == "steady"
    # each window's mean holds 0.1 / sqrt(100) = 0.01 m/s^2 of noise, 1e-3 of g: 5e-3 is 5 of them
    assert check.gain == pytest.approx(gain, abs=5e-3)
    assert check.faulty
    # without enough steady windows, nothing is checked
    assert steady_gain(t, f, np.full(t.size, pitch), np.full(t.size, roll), windows[:1]) is None


def test_hanging_gain_is_the_ratio_of_two_joined_accelerometers() -> None:
    rng = np.random.default_rng(4)
    fuselage = G * (1.0 + 0.05 * np.sin(np.linspace(0.0, 3.0, 100))) + rng.normal(0.0, 0.1, 100)
    gear = 1.5 * fuselage + rng.normal(0.0, 0.1, 100)
    check = hanging_gain(gear, fuselage, 200.0)
    assert check is not None and check.seconds == pytest.approx(0.5)
    # the ratio of means' standard error: sqrt(var g + 1.5^2 var f) / sqrt(n) / mean f, with var f the
    # sine's 0.35^2 and the noise's 0.1^2 [m/s^2]^2 (g: 1.5 times that, plus its own 0.1^2); to 20 %
    var_f = 0.05**2 * G**2 * float(np.var(np.sin(np.linspace(0.0, 3.0, 100)))) + 0.1**2
    expected = math.sqrt(1.5**2 * var_f + 0.1**2 + 1.5**2 * var_f) / 10.0 / float(np.mean(fuselage))
    assert check.sigma == pytest.approx(expected, rel=0.2)
    assert abs(check.gain - 1.5) <= 4.0 * check.sigma
    # a noisy fuselage record (the CG IMU moved by the lever arm: 2 m/s^2 of differentiated gyro noise)
    # leaves the ratio of means unbiased, where a regression's slope would fall by 2^2 / 9.8^2 = 4 %
    # (2000 samples: the mean's noise is 2 / sqrt(2000) / 9.8 = 0.5 % of the ratio, the slope's bias 8 of those)
    base = G * (1.0 + 0.05 * np.sin(np.linspace(0.0, 30.0, 2000)))
    check = hanging_gain(1.5 * base, base + rng.normal(0.0, 2.0, 2000), 200.0)
    assert check is not None and abs(check.gain - 1.5) <= 4.0 * check.sigma < 0.04
    assert hanging_gain(gear[:5], fuselage[:5], 200.0) is None


EDGE = 1e-3  # either side of the tolerance [-]


@pytest.mark.parametrize(
    ("gain", "faulty"),
    [
        (1.0, False),
        (1.0 + GAIN_TOLERANCE - EDGE, False),
        (1.0 + GAIN_TOLERANCE + EDGE, True),
        (1.0 - GAIN_TOLERANCE - EDGE, True),
        (math.nan, True),
    ],
)
def test_a_gain_beyond_the_tolerance_is_a_fault(gain: float, faulty: bool) -> None:
    check = GainCheck(gain, 0.0, 1.0, "hanging")
    assert check.faulty is faulty
    assert "gain, range or unit error" in check.describe("the gear accelerometer")


def test_a_noisy_reading_near_the_tolerance_is_not_a_fault() -> None:
    # 1.06 +- 0.01: beyond GAIN_TOLERANCE by one standard error only (FAULT_SIGMAS = 3 are needed)
    assert FAULT_SIGMAS == 3.0
    assert not GainCheck(1.0 + GAIN_TOLERANCE + 0.01, 0.01, 1.0, "hanging").faulty
    assert GainCheck(1.0 + GAIN_TOLERANCE + 0.031, 0.01, 1.0, "hanging").faulty


@pytest.fixture(scope="module")
def flown() -> tuple:
    """One coupled pa28 landing at 2 m/s, left main worn to 0.5; sensors are built per test."""
    frame = load_airframe("pa28")
    raw = run_coupled(
        frame.jsbsim_model, legs=legs_of(frame, frame.mass, WORN, {}), strut_contacts=[s.contact for s in frame.struts],
        main_contacts=frame.main_contacts, sink_rate=2.0, mass=frame.mass, speed=frame.approach_speed,
        aircraft_path=frame.jsbsim_root, duration=15.0,
    )  # fmt: skip
    return frame, raw


def _read(flown: tuple, gain: dict[str, float]) -> dict:
    frame, raw = flown
    tables = {"health": WORN, "stiffness": {}, "skew": {}, "gain": gain}
    landing = landing_from_raw(frame, raw, frame.mass, tables, frame.noise_rms, 11, 15.0)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "landing.tlog"
        write_tlog(path, flight_record(landing))
        analysis = analyze_log(path, frame, airframe_model="rigid")
    return {s.assessment.name: s.assessment for s in analysis.landings[0].struts}


def _gain_in(reason: str) -> float:
    """The gain a sensor-fault refusal names ("... reads 1.50 g ..." or "... reads 1.50 times ...")."""
    return float(reason.split(" reads ", 1)[1].split(" ", 1)[0])


def test_sound_sensors_raise_no_fault(flown: tuple) -> None:
    struts = _read(flown, {})
    for a in struts.values():
        assert not (a.reason or "").startswith("sensor fault"), a.reason
    # and the worn main is read (issue 24 acceptance 1's 0.10 allowance on a main with noise)
    assert abs(struts["left_main"].health - 0.5) <= 0.10


@pytest.mark.parametrize("gain", [1.5, 0.7])
def test_a_cg_imu_gain_error_is_named_on_every_strut(flown: tuple, gain: float) -> None:
    for name, a in _read(flown, {"imu": gain}).items():
        assert not a.assessable and a.reason.startswith("sensor fault: the CG IMU"), (name, a.reason)
        # read on the steady stretches (the approach, the airframe at rest): to 0.01 (their mean's noise is far below)
        assert _gain_in(a.reason) == pytest.approx(gain, abs=0.01)


def test_a_gear_gain_error_is_named_on_its_own_strut(flown: tuple) -> None:
    struts = _read(flown, {"left_main": 0.8})
    a = struts["left_main"]
    assert not a.assessable and a.reason.startswith("sensor fault: the gear accelerometer"), a.reason
    assert _gain_in(a.reason) == pytest.approx(0.8, abs=0.02)  # 16 hanging samples at 0.1 m/s^2 noise: 2e-3 of the ratio
    for name in ("nose", "right_main"):
        assert not (struts[name].reason or "").startswith("sensor fault"), (name, struts[name].reason)


def test_a_gain_within_the_tolerance_passes(flown: tuple) -> None:
    """A 3 % scale error is within a calibrated IMU's (GAIN_TOLERANCE): no fault; the worn main still
    reads within the 0.10 allowance (the force scales by 3 %)."""
    struts = _read(flown, {"imu": 1.03})
    assert not any((a.reason or "").startswith("sensor fault") for a in struts.values())
    assert abs(struts["left_main"].health - 0.5) <= 0.10


@pytest.mark.parametrize("factor", [1.1, 0.9])
def test_a_landing_mass_10_percent_off_the_files_is_covered(factor: float) -> None:
    """Issue 24 acceptance 4: the world lands at 1.1 (0.9) times the airframe file's mass, which the
    log does not state; the analysis uses the file's. The mass part of each strut's force (the heave
    row) carries the file's ``mass_uncertainty`` (5 %, one sigma) into its health's standard error:
    every assessed main's 90 % interval (+-1.645 sigma) covers its truth, on two noise seeds."""
    frame = load_airframe("pa28")
    mass = factor * frame.mass
    raw = run_coupled(
        frame.jsbsim_model,
        legs=legs_of(frame, mass, WORN, {}),
        strut_contacts=[s.contact for s in frame.struts],
        main_contacts=frame.main_contacts,
        sink_rate=2.0,
        mass=mass,
        speed=frame.approach_speed * math.sqrt(factor),
        aircraft_path=frame.jsbsim_root,
        duration=15.0,
    )  # fmt: skip  (the approach speed scaled as `simulate --mass` scales it: the same lift coefficient)
    read = []
    for seed in (31, 32):
        tables = {"health": WORN, "stiffness": {}, "skew": {}, "gain": {}}
        landing = landing_from_raw(frame, raw, mass, tables, frame.noise_rms, seed, 15.0)
        assert landing.mass == pytest.approx(mass) and frame.mass != pytest.approx(mass)
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "landing.tlog"
            write_tlog(path, flight_record(landing))
            analysis = analyze_log(path, frame, airframe_model="rigid")
        for s in analysis.landings[0].struts:
            a = s.assessment
            if a.assessable and a.name.endswith("main"):
                truth = WORN.get(a.name, 1.0)
                read.append((seed, a.name, a.health, a.health_sigma, truth))
                assert abs(a.health - truth) <= 1.645 * a.health_sigma, read[-1]
                # ... and an interval of use: all of it on the truth's side of the service threshold (the truths,
                # 0.5 and 1.0, are 0.2 and 0.3 from it), so that it still tells the verdict and the mass's share
                # of the error cannot widen this check at will
                low, high = a.health - 1.645 * a.health_sigma, a.health + 1.645 * a.health_sigma
                assert high < frame.service_health if truth < frame.service_health else low > frame.service_health, read[-1]
    assert len(read) >= 2, read  # two mains read at least: a test of refusals alone would pass vacuously


@pytest.mark.parametrize("gain", [0.7, 1.4])
def test_the_hard_landing_verdict_is_not_judged_on_a_faulty_imu(flown: tuple, gain: float) -> None:
    """The load factor is the CG IMU's: a 0.7 gain reads a 3 g landing as 2.1 g, a missed inspection.
    The default (quarter-car) analysis says "cannot be judged" and names the accelerometer; the
    same landing's sound sensors give a verdict."""
    frame, raw = flown
    verdicts = {}
    for g in (1.0, gain):
        tables = {"health": WORN, "stiffness": {}, "skew": {}, "gain": {"imu": g}}
        landing = landing_from_raw(frame, raw, frame.mass, tables, frame.noise_rms, 11, 15.0)
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "landing.tlog"
            write_tlog(path, flight_record(landing))
            verdicts[g] = analyze_log(path, frame).landings[0].verdict
    assert verdicts[1.0].status in ("no", "hard", "severe")
    assert verdicts[gain].status == "unknown" and "load factor's accelerometer reads" in verdicts[gain].reason
    assert _gain_in(verdicts[gain].reason) == pytest.approx(gain, abs=0.01)


def test_real_logs_imus_read_1_g_where_steady() -> None:
    """The real logs of ../shared/logs (ArduPilot DataFlash and tlog, PX4 ULog): every CG IMU with gyros
    and an attitude stream reads 1 g within 2 % where its gyros show the airframe steady (a calibrated
    MEMS IMU's 0.5-2 %), none is flagged; at least five such IMUs, so that the check is exercised."""
    from gearmon.pipeline.rigid import imu_gain
    from gearmon.pipeline.signals import segment_signals
    from gearmon.telemetry.readers import read_log

    logs = Path(__file__).resolve().parents[1].parent / "shared" / "logs"
    checked = []
    for path in sorted(logs.iterdir()):
        if path.suffix not in (".bin", ".tlog", ".ulg"):
            continue
        log = read_log(path)
        for sig, imu in segment_signals(log, None):
            check = imu_gain(log, sig.segment, imu) if imu is not None else None
            if check is not None:
                checked.append((path.name, sig.segment, check.gain))
                assert abs(check.gain - 1.0) <= 0.02 and not check.faulty, checked[-1]
    assert len(checked) >= 5, checked
