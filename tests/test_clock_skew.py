"""A clock offset between the gear accelerometer and the CG IMU estimated, reported and corrected (issue 24, acceptance 4).

Closed-form records first (:mod:`gearmon.core.clock_offset`: the band-limited shift, then the
estimator on a strut whose force law is exact, with and without noise), then the coupled world:
JSBSim's rigid airframe on gearmon's legs, healthy, 2 m/s, default noise, its sensors built with
one stream's clock late (``--skew``), the MAVLink log written and read back,
``analyze_log(..., airframe_model="rigid")``. The truth is the skew the world applied: the gear
stream late reads positive, the CG IMU late negative (the offset is the gear's against the IMU's).
The rigid path reads the CG IMU (the struts' forces and, moved above each strut, the fuselage
record: the shipped airframes have no fuselage accelerometer of their own), so ``fuselage=`` skews
what it reads exactly as ``imu=`` does (``gearmon.sim.coupled_landing._fault``: the CG IMU takes the
``fuselage`` entry); both are flown here.

Measured (docs/identification.md, "Clock offsets"): acceptance 4 is not met (a strict xfail, so
that a change that meets it shows); what holds is tested: no correction or warning without a skew,
the reported standard errors covering the skew, a resolved offset corrected.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import pytest

from gearmon.core.clock_offset import ClockOffset, delayed, estimate_offset
from gearmon.pipeline.analyze import analyze_log
from gearmon.pipeline.results import StrutResult
from gearmon.sim.airframe import load_airframe
from gearmon.sim.coupled import run_coupled
from gearmon.sim.coupled_landing import landing_from_raw, legs_of
from gearmon.sim.synthetic import flight_record
from gearmon.telemetry.writer import write_tlog

FS = 200.0  # [Hz] the shipped airframes' gear and IMU rate: one sample is 5 ms


def test_delayed_is_a_band_limited_shift() -> None:
    # a Gaussian pulse (sigma 20 ms: its spectrum is 1e-9 of its peak at 60 Hz, far below the
    # 100 Hz Nyquist) on a slope, delayed by 2.3 samples, against the pulse evaluated at t - d
    t = np.arange(400) / FS
    d = 2.3 / FS

    def x(tt: np.ndarray) -> np.ndarray:
        return np.asarray(3.0 * np.exp(-0.5 * ((tt - 1.0) / 0.02) ** 2) + 0.5 * tt)

    y = delayed(x(t), d, FS)
    # away from the ends (the line through them is shifted exactly; the pulse lies 1 s from them),
    # to 1e-6 of the pulse's height: the spectrum's truncation, not the shift, limits it
    assert np.max(np.abs(y[20:-20] - x(t[20:-20] - d))) < 3e-6
    assert np.allclose(delayed(y, -d, FS)[20:-20], x(t)[20:-20], atol=3e-6)


def _strut(offset: float, noise: float, seed: int) -> tuple[np.ndarray, ...]:
    """A strut whose force law holds exactly: a smooth compression ``s`` (a 0.1 m bump, 0.3 s wide,
    from 0.2 s of rest) stroked by the gear under a still fuselage, force ``-c y' + k s`` per
    sprung mass (linear damper and spring), the gear's record ``offset`` [s] late, white noise of
    ``noise`` [m/s^2] on the force. Returns gear, fuselage, force, states (none) and rest samples."""
    n, rest = 400, 40
    t = np.arange(n) / FS

    def compression(tt: np.ndarray) -> np.ndarray:
        tau = np.clip((tt - rest / FS) / 0.3, 0.0, 1.0)
        return np.asarray(0.1 * np.sin(np.pi * tau) ** 4)

    h = 1e-4
    s = compression(t)
    s_dd = lambda tt: (compression(tt + h) - 2.0 * compression(tt) + compression(tt - h)) / h**2  # noqa: E731
    velocity = -(compression(t + h) - compression(t - h)) / (2.0 * h)  # extension rate y' = -s'
    fuselage = np.full(n, 9.80665)
    gear = fuselage + s_dd(t - offset)  # y'' = fuselage - gear = -s'', the gear's clock late by offset
    rng = np.random.default_rng(seed)
    force = -8.0 * velocity + 60.0 * s + rng.normal(0.0, noise, n)
    return gear, fuselage, force, np.empty((0, n)), rest


def _estimate(offset: float, noise: float, seed: int) -> ClockOffset | None:
    gear, fuselage, force, states, rest = _strut(offset, noise, seed)
    return estimate_offset(gear, fuselage, force, states, FS, 1.0, 1.0, lambda s: np.asarray(s), rest)


def test_an_exact_strut_reads_its_offset_noise_free() -> None:
    """Noise-free, the force law exact: the offset (0.74 of a sample, either sign) is read to 0.05 ms,
    a hundredth of a sample (the records' integration at 200 Hz, third order, is all that is left)."""
    for offset in (0.0037, -0.0037, 0.0):
        c = _estimate(offset, 0.0, 0)
        assert c is not None
        assert c.offset == pytest.approx(offset, abs=5e-5), c
        assert c.beyond_one_sample is False and c.resolved


def test_the_offsets_standard_error_is_the_scatter_over_noise_draws() -> None:
    """0.3 m/s^2 of white noise on the force (3 % of its swing here), 40 draws, an offset of 1.7
    samples: the estimates scatter as their standard errors say (their rms standardised error within
    0.6-1.5: the root of a chi-square of 40 degrees of freedom over 40 lies within 0.78-1.22 19 times
    in 20, and each standard error is itself read from 40 rest samples; measured 1.13), and their mean
    is the offset within 3 standard errors of the mean (no bias)."""
    truth = 1.7 / FS
    found = [_estimate(truth, 0.3, seed) for seed in range(40)]
    assert all(c is not None for c in found)
    err = np.array([c.offset - truth for c in found if c is not None])
    sig = np.array([c.sigma for c in found if c is not None])
    z = float(np.sqrt(np.mean((err / sig) ** 2)))
    assert 0.6 <= z <= 1.5, (z, err, sig)
    assert abs(float(np.mean(err))) <= 3.0 * float(np.std(err)) / math.sqrt(err.size)
    # and every draw warns: 1.7 samples late is beyond one sample by more than its error here
    assert all(c.beyond_one_sample for c in found if c is not None)


WORLD_SEED = 21  # the noise seed of every coupled landing here: none of those the estimator was chosen on (11, 12)


@pytest.fixture(scope="module")
def flown() -> dict[str, tuple]:
    """Each shipped airframe with a rigid path, healthy, at 2 m/s (one JSBSim run each; sensors per test)."""
    out = {}
    for name in ("pa28", "737", "uav20"):
        frame = load_airframe(name)
        raw = run_coupled(
            frame.jsbsim_model, legs=legs_of(frame, frame.mass, {}, {}), strut_contacts=[s.contact for s in frame.struts],
            main_contacts=frame.main_contacts, sink_rate=2.0, mass=frame.mass, speed=frame.approach_speed,
            aircraft_path=frame.jsbsim_root, duration=15.0,
        )  # fmt: skip
        out[name] = (frame, raw)
    return out


_READ: dict[tuple[str, tuple[tuple[str, float], ...]], list[StrutResult]] = {}


def _read(flown: dict[str, tuple], name: str, skew: dict[str, float]) -> list[StrutResult]:
    """The rigid path's struts of ``name``'s landing with ``skew`` [s] on its sensors (kept per case)."""
    key = (name, tuple(sorted(skew.items())))
    if key not in _READ:
        frame, raw = flown[name]
        tables = {"health": {}, "stiffness": {}, "skew": skew, "gain": {}}
        landing = landing_from_raw(frame, raw, frame.mass, tables, frame.noise_rms, WORLD_SEED, 15.0)
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "landing.tlog"
            write_tlog(path, flight_record(landing))
            analysis = analyze_log(path, frame, airframe_model="rigid")
        _READ[key] = list(analysis.landings[0].struts)
    return _READ[key]


def _truth(skew: dict[str, float]) -> float:
    """The gear stream's offset against the CG IMU's that ``skew`` makes. [s]"""
    return skew.get("gear", 0.0) - skew.get("imu", skew.get("fuselage", 0.0))


def _warned(s: StrutResult) -> bool:
    return any(w.startswith("clock offset:") for w in s.assessment.warnings)


#: Issue 24 acceptance 4's limits: the offset within 1 ms, the health within 0.05 of the truth (1).
OFFSET_LIMIT, HEALTH_LIMIT = 0.001, 0.05
AIRFRAMES = ("pa28", "uav20", "737")
#: ``fuselage=`` and ``imu=`` skew the same CG IMU here (the module notes): one of each.
SKEWS = ({"gear": 0.005}, {"gear": 0.010}, {"fuselage": 0.005}, {"imu": 0.010})


def _violations(flown: dict[str, tuple], name: str, skew: dict[str, float]) -> list[tuple]:
    """What breaks acceptance 4 on ``name``'s struts with ``skew``: an offset not estimated or more than
    1 ms off, no warning above one sample (or one below), a health not read within 0.05 of 1."""
    truth, out = _truth(skew), []
    for s in _read(flown, name, skew):
        a, c = s.assessment, s.clock_offset
        if c is None or abs(c.offset - truth) > OFFSET_LIMIT:
            out.append((name, skew, a.name, "offset", None if c is None else (round(c.offset * 1e3, 2), round(c.sigma * 1e3, 2))))
        if _warned(s) is not (abs(truth) > 1.0 / FS):
            out.append((name, skew, a.name, "warning", _warned(s)))
        if not (a.assessable and abs(a.health - 1.0) <= HEALTH_LIMIT):
            out.append((name, skew, a.name, "health", round(a.health, 3) if a.assessable else a.reason))
    return out


@pytest.mark.xfail(
    strict=True,
    reason="issue 24 acceptance 4 not met: per strut the offset's standard error is 2-6 ms on the pa28 (nothing "
    "resolved beyond 3 standard errors at 5 ms), 0.3-2 ms on the uav20's mains, and the 737's mains show no "
    "minimum within +-15 ms (docs/identification.md, 'Clock offsets')",
)
def test_acceptance_4_skew_estimated_within_1_ms_and_corrected(flown: dict[str, tuple]) -> None:
    """Acceptance 4 on every strut of every airframe with a rigid path, 5 and 10 ms on the gear stream and
    on the CG IMU: offset within 1 ms, health within 0.05 of 1 after the correction, the warning above
    one sample (5 and 10 ms both are); and with no skew the offset within 1 ms of 0, no warning."""
    bad = [v for name in AIRFRAMES for skew in SKEWS for v in _violations(flown, name, skew)]
    for name in AIRFRAMES:
        for s in _read(flown, name, {}):
            c = s.clock_offset
            if c is None or abs(c.offset) > OFFSET_LIMIT or _warned(s):
                bad.append((name, {}, s.assessment.name, "no skew", None if c is None else round(c.offset * 1e3, 2)))
    assert not bad, bad


@pytest.mark.parametrize("name", AIRFRAMES)
def test_no_skew_corrects_and_warns_nothing(flown: dict[str, tuple], name: str) -> None:
    """The check fails the other way too: with the clocks in step no strut is corrected or warns of an
    offset (a correction by the noise alone would only move the health)."""
    for s in _read(flown, name, {}):
        assert not _warned(s), (s.assessment.name, s.assessment.warnings)
        assert s.clock_offset is None or not s.clock_offset.corrected, (s.assessment.name, s.clock_offset)


def test_the_estimates_cover_the_skew(flown: dict[str, tuple]) -> None:
    """Every resolved estimate (standard error within a sample) of every case above lies within 3 of its
    standard errors of the world's skew (a normal reading's 99.7 %; 60 struts, so one outside would be
    chance only one time in six), and at least 20 are resolved, so that the check is exercised: the
    reported uncertainty is not too small, whatever the estimate's precision."""
    checked = []
    for name in AIRFRAMES:
        for skew in ({}, *SKEWS):
            for s in _read(flown, name, skew):
                c = s.clock_offset
                if c is not None and c.resolved:
                    checked.append((name, skew, s.assessment.name, c.offset, c.sigma))
                    assert abs(c.offset - _truth(skew)) <= 3.0 * c.sigma, checked[-1]
    assert len(checked) >= 20, checked


def test_a_10_ms_late_cg_imu_is_corrected_on_the_pa28(flown: dict[str, tuple]) -> None:
    """Where the estimate is resolved beyond 3 standard errors it is corrected and warned of, and the
    health then reads within acceptance 4's 0.05 of 1 (uncorrected, this landing's nose reads 0.80 and
    both mains are refused as imprecise)."""
    struts = _read(flown, "pa28", {"imu": 0.010})
    for s in struts:
        a, c = s.assessment, s.clock_offset
        assert c is not None and c.corrected and _warned(s), (a.name, c, a.warnings)
        assert a.assessable and abs(a.health - 1.0) <= HEALTH_LIMIT, (a.name, a.health, a.reason)


def test_the_json_reports_the_offset(flown: dict[str, tuple]) -> None:
    """``clock_offset`` in the strut's JSON: the estimate and its standard error [s], the two streams,
    the sample period, whether it was corrected and whether it exceeds one sample."""
    struts = _read(flown, "pa28", {"gear": 0.010})
    s = next(s for s in struts if s.clock_offset is not None)
    d = s.to_dict()["clock_offset"]
    assert set(d) == {"offset", "sigma", "streams", "samples", "sample_period", "resolved", "corrected", "beyond_one_sample"}
    assert d["offset"] == pytest.approx(s.clock_offset.offset) and d["sigma"] > 0
    assert d["streams"][0].startswith("NAMED_VALUE_FLOAT:GEAR_") and d["streams"][1].startswith("CG IMU transfer")
    assert d["sample_period"] == pytest.approx(1.0 / FS)
