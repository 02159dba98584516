"""Calibration curves and their inversion, on landings simulated in the time domain."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gearmon.core import calibration as cb
from gearmon.core import damping, dsp
from gearmon.core.errors import CalibrationRangeError, ParameterError, SamplingError
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, simulate

# A light-aircraft-like strut: f_c = 1.5 Hz, tire at 12 Hz, sampled at 500 Hz for 15 s.
MU, W1, W2, M = 8.0, 2 * math.pi * 12.0, 2 * math.pi * 1.5, 400.0
FS, T, V0 = 500.0, 15.0, 1.5
SHOCKS = (GaussianPulse(V0, 0.012, 0.08), GaussianPulse(V0, 0.025, 0.12))
# the landing: nuisance values inside, but not on, the calibrated grid
LANDING = GaussianPulse(V0, 0.018, 0.1)
LANDING_TIRE = dict(omega1=W1 * math.sqrt(1.05), zeta1=0.03)


@pytest.fixture(scope="module")
def linear_cal():
    return cb.calibrate_linear(MU, W1, W2, fs=FS, duration=T, shocks=SHOCKS)


def simulated_index(car):
    r = simulate(car, LANDING.sample(FS, T), FS)
    return dsp.damping_index(r.x1dd, r.x2dd, FS, W2 / (2 * math.pi))


def test_branch_starts_at_the_minimum(linear_cal):
    start, stop = linear_cal.branch
    curve = linear_cal.mean_index
    assert curve[start] == curve.min()
    assert np.all(np.diff(curve[start:stop]) > 0)
    assert stop == curve.size  # rises to the end of the grid


@pytest.mark.parametrize("zeta2", [0.2, 0.3, 0.45, 0.6, 0.9])
def test_linear_estimate_recovers_the_damping_ratio(linear_cal, zeta2):
    """A time-domain landing with unseen tire and shock values reads back its zeta2.

    The reported sigma is the spread over the nuisance cases (tire damping, stiffness, shock width):
    the truth must lie within 2 sigma of the estimate. Absolute bound 0.02: near the bottom of the
    curve (zeta2 = 0.2 here) the shock width moves Id by ~0.01, a sigma of ~0.02 in zeta2; from
    zeta2 = 0.3 on, sigma is below 0.006.
    """
    car = QuarterCar.from_ratios(mu=MU, omega2=W2, zeta2=zeta2, M=M, **LANDING_TIRE)
    est = linear_cal.estimate(simulated_index(car))
    assert bool(est.in_range)
    error = abs(float(est.value) - zeta2)
    assert error <= 2 * float(est.sigma)
    assert error <= 0.02


def test_out_of_range_is_flagged_or_raised(linear_cal):
    lo, hi = linear_cal.valid_index_range
    est = linear_cal.estimate([lo - 0.01, hi + 0.01, 0.5 * (lo + hi)])
    assert est.in_range.tolist() == [False, False, True]
    assert_allclose(est.value[:2], linear_cal.valid_grid_range, rtol=1e-12)  # clipped to the ends
    with pytest.raises(CalibrationRangeError, match="outside the calibrated range"):
        linear_cal.estimate(hi + 0.01, strict=True)


def test_polynomial_display_fit_follows_the_curve(linear_cal):
    """A quintic fit stays within 0.01 of the monotone PCHIP inverse over the branch (a cubic, as in
    eq. 19, is checked over the paper's narrower range in test_paper)."""
    coef = linear_cal.polynomial(5)
    lo, hi = linear_cal.valid_index_range
    x = np.linspace(lo + 0.02, hi, 50)
    assert np.abs(np.polynomial.polynomial.polyval(x, coef) - linear_cal.estimate(x).value).max() < 0.01


@pytest.mark.parametrize("alpha", [0.5, 1.0, 2.0])
def test_power_law_linearization_and_direct_inversion_agree(linear_cal, alpha):
    """Section 5: Id -> zeta2e -> c2e -> a2 (eq. 8, 20) and the nonlinear calibration give the same a2.

    Both read the same simulated landing; they agree within 1 % (two monotone interpolations of the
    same calibration data) and each lies within 5 % of the true a2 (the nuisance spread, ~3 % here).
    """
    nonlinear = cb.calibrate_power_law(MU, W1, W2, alpha, fs=FS, duration=T, shocks=SHOCKS)
    car = QuarterCar.from_ratios(mu=MU, omega2=W2, lambda2=0.4, alpha=alpha, M=M, **LANDING_TIRE)
    index = simulated_index(car)
    linearized = cb.estimate_power_law_linearized(index, linear_cal, nonlinear, M)
    direct = cb.estimate_power_law_direct(index, nonlinear, M)
    assert_allclose(linearized.a2, direct, rtol=0.01)
    assert_allclose(direct, car.a2, rtol=0.05)
    assert_allclose(linearized.a2, car.a2, rtol=0.05)
    # eq. (20) closes the loop: the a2 found is equivalent to zeta2e at the ydot_max found
    assert_allclose(damping.equivalent_zeta2(linearized.a2, alpha, linearized.ydot_max, W2, M), linearized.zeta2e, rtol=1e-9)


def test_linear_index_refuses_power_law_and_low_rates():
    pl = QuarterCar.from_ratios(mu=MU, omega1=W1, omega2=W2, lambda2=0.3, alpha=2.0)
    u = LANDING.sample(FS, T)
    with pytest.raises(ParameterError, match="linear damper"):
        cb.linear_damping_index(pl, u, FS)
    lin = QuarterCar.from_ratios(mu=MU, omega1=W1, omega2=W2, zeta2=0.3)
    with pytest.raises(SamplingError, match="not assessable at 6 Hz"):
        cb.linear_damping_index(lin, LANDING.sample(6.0, T), 6.0)
    with pytest.raises(ParameterError, match="grid"):
        cb.calibrate_linear(MU, W1, W2, fs=FS, duration=T, zeta2=[0.3, 0.2, 0.1])
