"""The paper's reading (``Id`` through the strut's linear ``Id -> zeta2`` calibration) and its error bar.

``paper_zeta2_sigma`` (``Calibration.estimate(...).sigma``, ``calibration.nuisance_spread``) claims to
be the RMS error of the reading for a landing whose nuisance (tire damping, tire stiffness, shock
width) lies anywhere in the calibrated ranges. Checked here against closed forms, then over landings
of the quarter-car world whose nuisance, damping, sink rate and accelerometer noise are drawn at
random with seeds used for nothing else (issue 27: coverage of the 90 % interval bounded on both
sides).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearmon.core import assess_calibration as ac
from gearmon.core import dsp
from gearmon.core.calibration import nuisance_spread
from gearmon.core.rules import DEFAULT_DURATION
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, simulate
from gearmon.sim.airframe import load_airframe
from gearmon.sim.landing import DEFAULT_RATE, sensor_samples

#: Two-sided 90 % normal quantile. [-]
Z90 = 1.6449
#: Issue 27: the 90 % interval covers the truth in 85-97 % of the landings: an interval too narrow
#: (below 85 %) or too wide (above 97 %: 1.4 times the right width covers 98 %) fails. [-]
COVERAGE_BOUNDS = (0.85, 0.97)
#: Landings of the coverage test: the binomial spread of a true 90 % is 2.1 % at 200, so the bounds
#: sit 2.4 and 3.3 spreads away. [-]
LANDINGS = 200
#: Seed of the coverage test's world, used by no other test or study (the error bar was worked out on
#: seeds 1 and 2 of the same world). [-]
SEED = 27_2712


# ============================================================================================
# closed forms


def _grid() -> dict[str, np.ndarray]:
    """A full factorial nuisance grid like the calibrations': 3 tire dampings x 3 stiffnesses x 3 widths."""
    z1, w1, sh = np.meshgrid([0.0, 0.05, 0.1], [90.0, 95.0, 100.0], [0.0, 1.0, 2.0], indexing="ij")
    return {"zeta1": z1.ravel(), "omega1": w1.ravel(), "shock": sh.ravel()}


def test_a_reading_linear_in_one_nuisance_has_the_uniform_spread() -> None:
    """Reading ``0.5 + 2 zeta1``, zeta1 uniform on [0, 0.1]: the standard deviation is
    ``2 x 0.1 / sqrt(12)`` (the grid's own, ``2 x 0.1 sqrt(2/3) / 2``, is sqrt(2) times larger)."""
    cases = _grid()
    per_case = 0.5 + 2.0 * cases["zeta1"]
    assert nuisance_spread(per_case[:, None], cases)[0] == pytest.approx(0.2 / math.sqrt(12.0), rel=1e-12)
    assert np.std(per_case) == pytest.approx(math.sqrt(2.0) * 0.2 / math.sqrt(12.0), rel=1e-12)


def test_a_curved_effect_adds_its_variance_and_the_mean_curve_offset() -> None:
    """Reading ``0.5 + 0.01 t + 0.004 t^2`` over the shock's place t in [-1, 1] plus ``0.003 s`` over the
    stiffness's s, both uniform: variance ``0.01^2/3 + 0.004^2 4/45 + 0.003^2/3`` (the moments of a
    uniform t: E t^2 = 1/3, var t^2 = 4/45), mean ``0.5 + 0.004/3``; a reading of 0.5 is off that mean
    by ``0.004/3``, which adds in quadrature."""
    cases = _grid()
    t = cases["shock"] - 1.0
    s = (cases["omega1"] - 95.0) / 5.0
    per_case = (0.5 + 0.01 * t + 0.004 * t**2 + 0.003 * s)[:, None]
    var = 0.01**2 / 3 + 0.004**2 * 4 / 45 + 0.003**2 / 3
    assert nuisance_spread(per_case, cases)[0] == pytest.approx(math.sqrt(var), rel=1e-12)
    got = nuisance_spread(per_case, cases, np.array([0.5]))[0]
    assert got == pytest.approx(math.sqrt(var + (0.004 / 3) ** 2), rel=1e-12)


def test_two_widths_are_spanned_at_their_middle_too() -> None:
    assert ac.spanned_widths([0.035, 0.01]) == pytest.approx((0.01, 0.0225, 0.035), rel=1e-15)
    assert ac.spanned_widths([0.01, 0.02, 0.04]) == (0.01, 0.02, 0.04)  # a list of three is used as given


# ============================================================================================
# coverage in the quarter-car world


def _world(rng: np.random.Generator) -> tuple[QuarterCar, np.ndarray, np.ndarray, dict[str, float]]:
    """The 737's nose strut (linear damper, so its zeta2 is a parameter, no estimator's output) over
    ``LANDINGS`` landings, each with its own damping, tire, shock and sink rate drawn uniformly: zeta2
    0.25-1.15 (the calibration's rising branch, 0.12-1.2, less its flat bottom and the top grid step),
    tire damping 0-0.1 and stiffness 0.9-1.1 of nominal and shock width 0.010-0.035 s (the airframe
    file's calibrated ranges), sink 1-3 m/s. Returns the nominal strut, the true zeta2, the records'
    indices and the figures of the run."""
    frame = load_airframe("737")
    nose = next(s for s in frame.struts if s.damper_alpha == 1.0)
    car = frame.quarter_car(nose, mass=None)
    n = LANDINGS
    zeta2 = rng.uniform(0.25, 1.15, n)
    lo, hi = min(frame.calibration_sigma), max(frame.calibration_sigma)
    width, v0 = rng.uniform(lo, hi, n), rng.uniform(1.0, 3.0, n)
    world = QuarterCar.from_ratios(
        mu=car.mu, omega1=car.omega1 * np.sqrt(rng.uniform(0.9, 1.1, n)), omega2=car.omega2,
        zeta1=rng.uniform(0.0, 0.1, n), zeta2=zeta2, M=car.M,
    )  # fmt: skip
    pulses = [GaussianPulse(v, w, ac.PRE_CONTACT + 3.0 * w) for v, w in zip(v0, width, strict=True)]
    shocks = np.stack([p.sample(DEFAULT_RATE, DEFAULT_DURATION) for p in pulses])
    response = simulate(world, shocks, DEFAULT_RATE)  # time domain; the calibration is frequency domain
    fs = nose.gear_rate or frame.imu_rate
    gear, fus = (sensor_samples(x, DEFAULT_RATE, fs) for x in (response.x1dd, response.x2dd))
    gear = gear + rng.normal(0.0, frame.noise_rms, gear.shape)
    fus = fus + rng.normal(0.0, frame.noise_rms, fus.shape)
    index = np.array([dsp.damping_index(g, f, fs, float(car.fc)) for g, f in zip(gear, fus, strict=True)])
    return car, zeta2, index, {"fs": fs, "noise": frame.noise_rms}


def test_paper_reading_covers_the_truth_on_both_sides() -> None:
    """The paper's 90 % interval ``paper_zeta2 +- 1.645 paper_zeta2_sigma`` holds the true zeta2 in 85-97 %
    of the landings (the calibration as ``gearmon analyze`` builds it for this strut)."""
    frame = load_airframe("737")
    car, truth, index, run = _world(np.random.default_rng(SEED))
    cal = ac.linear_calibration(car, duration=DEFAULT_DURATION, zeta1=frame.calibration_zeta1, sigmas=frame.calibration_sigma)
    est = cal.estimate(index)
    assert np.all(est.in_range), "every drawn zeta2 lies on the rising branch"
    error = est.value - truth
    covered = float(np.mean(np.abs(error) <= Z90 * est.sigma))
    rms_z = float(np.sqrt(np.mean((error / est.sigma) ** 2)))
    low, high = COVERAGE_BOUNDS
    assert low <= covered <= high, f"{covered:.3f} of {truth.size} covered (RMS standardised error {rms_z:.2f}, {run})"
