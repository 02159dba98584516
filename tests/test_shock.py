"""Shock inputs against the closed forms of section 3 (eq. 9-13, Fig. 8)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import cumulative_trapezoid, quad

from gearmon.core.errors import ParameterError, SignalError
from gearmon.core.shock import GaussianPulse, SampledShock, time_grid

FS = 10_000.0  # fine grid so that trapezoidal integration errors are far below the tolerances


def test_eq13_width_peak_average_as_printed():
    """Eq. (13): V0 = 1 m/s, sigma = 0.01 s gives 0.06 s, 39.9 m/s^2 and 16.7 m/s^2 (printed to 3 digits)."""
    p = GaussianPulse(V0=1.0, sigma=0.01, tc=0.05)
    assert_allclose(p.width, 0.06, rtol=1e-12)
    assert_allclose(p.peak, 39.9, atol=0.05)  # printed to 0.1
    assert_allclose(p.average, 16.7, atol=0.05)  # printed to 0.1
    # exact closed forms of eq. (12)
    assert_allclose(p.peak, 1.0 / (0.01 * math.sqrt(2 * math.pi)), rtol=1e-12)
    assert_allclose(p.average, 1.0 / 0.06, rtol=1e-12)


def test_peak_is_the_sampled_maximum():
    """The sampled pulse's largest value (taken at t = tc, on the grid) equals eq. (12)'s peak."""
    p = GaussianPulse(V0=2.5, sigma=0.015, tc=0.1)
    x = p.sample(FS, 1.0)
    assert_allclose(x.max(), p.peak, rtol=1e-12)
    assert np.argmax(x) == round(0.1 * FS)


def test_average_over_the_width():
    """Eq. (12): the mean over the 6-sigma width is V0 (2 Phi(3) - 1) / (6 sigma), about V0 / (6 sigma)."""
    p = GaussianPulse(V0=1.0, sigma=0.01, tc=0.05)
    mean, _ = quad(lambda t: float(p.acceleration(t)), 0.02, 0.08)
    mean /= 0.06
    assert_allclose(mean, (2 * 0.9986501019683699 - 1) / 0.06, rtol=1e-9)  # Phi(3), tabulated
    assert_allclose(mean, p.average, rtol=3e-3)  # eq. (12)'s "approximately": the 0.27 % outside the width


def test_pulse_integral_closed_form():
    """The integral from t0 equals V0 Phi((tc - t0) / sigma), by quadrature."""
    p = GaussianPulse(V0=1.3, sigma=0.02, tc=0.2)
    for t0 in (0.0, 0.1, 0.14, 0.2, 0.25):
        value, _ = quad(lambda t: float(p.acceleration(t)), t0, 1.0, points=[0.2])
        assert_allclose(value, p.integral_from(t0), rtol=1e-9, atol=1e-12)


def test_eq11_integral_equals_v0_from_three_sigma():
    """Eq. (11): starting at t0 <= tc - 3 sigma the pulse delivers V0 to within 1.35e-3 V0.

    The paper claims "less than 1 per mille"; the exact one-sided shortfall at t0 = tc - 3 sigma is
    1 - Phi(3) = 1.35e-3, and it drops below 1e-3 from t0 = tc - 3.09 sigma on.
    """
    V0, sigma, tc = 1.0, 0.01, 0.05
    p = GaussianPulse(V0=V0, sigma=sigma, tc=tc)
    t = time_grid(FS, 1.0)
    for k in (3.0, 3.5, 5.0):
        t0 = tc - k * sigma
        x = p.acceleration(t[t >= t0 - 1e-12] if t0 > 0 else t)
        integral = np.trapezoid(x, dx=1.0 / FS)
        assert abs(integral - V0) <= 1.35e-3 * V0 + 1e-6  # 1 - Phi(3) = 1.3499e-3, plus trapezoid error
    for k in (3.1, 4.0, 5.0):
        assert abs(float(p.integral_from(tc - k * sigma)) - V0) < 1e-3 * V0


def test_velocity_and_displacement_integrate_the_acceleration():
    """Fig. 6: x0' and x0 are the running integrals of x0'' (trapezoidal, fine grid)."""
    p = GaussianPulse(V0=1.0, sigma=0.01, tc=0.05, A0=0.3)
    t = time_grid(FS, 0.5)
    v = cumulative_trapezoid(p.acceleration(t), t, initial=0.0) + p.velocity(t[0])
    x = cumulative_trapezoid(p.velocity(t), t, initial=0.0) + p.displacement(t[0])
    # trapezoid rule: the error of a running integral is at most dt^2 / 12 * (max f' - min f')
    dt = 1.0 / FS
    jerk_max = 1.0 / (0.01**2 * math.sqrt(2 * math.pi)) * math.exp(-0.5)  # max |d x0''/dt|, at tc +- sigma
    assert_allclose(v, p.velocity(t), atol=dt**2 / 12 * 2 * jerk_max)
    assert_allclose(x, p.displacement(t), atol=dt**2 / 12 * 2 * (float(p.peak) + 0.3))
    assert_allclose(p.velocity(10.0) - 0.3 * 10.0, 1.0, rtol=1e-12)  # eq. (11): the pulse adds V0


def test_amplitude_spectrum_matches_the_fft_of_the_samples():
    """Fig. 8: |X0(f)| = V0 exp(-(2 pi f sigma)^2 / 2), against the DFT of the sampled pulse."""
    p = GaussianPulse(V0=1.0, sigma=0.01, tc=0.1)
    x = p.sample(FS, 2.0)
    f = np.fft.rfftfreq(x.size, 1.0 / FS)
    dft = np.abs(np.fft.rfft(x)) / FS
    keep = f < 100.0
    assert_allclose(dft[keep], p.amplitude_spectrum(f[keep]), rtol=1e-6, atol=1e-9)


def test_cutoff_frequency_is_minus_3_db():
    """Fig. 8: the spectrum is 10^(-3/20) of its DC value at the cut-off, which scales as 1/sigma."""
    for sigma in (0.005, 0.01, 0.02, 0.04):
        p = GaussianPulse(V0=2.0, sigma=sigma)
        ratio = p.amplitude_spectrum(p.cutoff_frequency) / p.amplitude_spectrum(0.0)
        assert_allclose(20 * np.log10(ratio), -3.0, rtol=1e-12)
    assert_allclose(GaussianPulse(sigma=0.01).cutoff_frequency, 0.5 * GaussianPulse(sigma=0.005).cutoff_frequency, rtol=1e-12)
    # closed form for sigma = 0.01 s: sqrt(0.3 ln 10) / (2 pi 0.01) = 13.23 Hz
    assert_allclose(GaussianPulse(sigma=0.01).cutoff_frequency, math.sqrt(0.3 * math.log(10)) / (2 * math.pi * 0.01))


def test_speed_scaling():
    """Section 3: sigma_V = (V1 / V) sigma; the same bump ridden twice as fast is half as wide."""
    p = GaussianPulse(V0=1.0, sigma=0.02)
    fast = p.at_speed(2.0)
    assert_allclose(fast.sigma, 0.01)
    assert_allclose(p.at_speed(5.0, reference_speed=10.0).sigma, 0.04)
    with pytest.raises(ParameterError):
        p.at_speed(0.0)


def test_batched_pulse_broadcasts():
    p = GaussianPulse(V0=1.0, sigma=np.array([0.01, 0.02]), tc=0.1)
    x = p.sample(1000.0, 1.0)
    assert x.shape == (2, 1000)
    assert_allclose(x[1], GaussianPulse(1.0, 0.02, 0.1).sample(1000.0, 1.0), rtol=1e-15)


def test_sampled_shock_round_trip():
    """A sampled shock returns its own samples at its rate and keeps V0 (trapezoidal)."""
    p = GaussianPulse(V0=1.7, sigma=0.02, tc=0.2)
    samples = p.sample(2000.0, 2.0)
    s = SampledShock(samples, fs=2000.0)
    assert_allclose(s.sample(2000.0, 2.0), samples, rtol=0)
    assert_allclose(s.velocity_change, 1.7, rtol=1e-6)
    # linear interpolation to 1 kHz of a pulse 40 samples wide: within 1e-3 of the analytic pulse peak
    assert_allclose(s.sample(1000.0, 2.0), p.sample(1000.0, 2.0), atol=1e-3 * float(p.peak))
    # past the record, zero
    assert np.all(s.sample(2000.0, 3.0)[4000:] == 0.0)


@pytest.mark.parametrize(
    "kwargs",
    [dict(sigma=0.0), dict(sigma=-0.01), dict(sigma=float("nan")), dict(V0=float("nan")), dict(tc=float("inf"))],
)
def test_bad_pulse_parameters(kwargs):
    with pytest.raises(ParameterError):
        GaussianPulse(**kwargs)


def test_bad_sampled_shock():
    with pytest.raises(SignalError, match="NaN"):
        SampledShock(np.array([0.0, np.nan, 1.0]), fs=100.0)
    with pytest.raises(SignalError):
        SampledShock(np.array([1.0]), fs=100.0)
    with pytest.raises(ParameterError):
        SampledShock(np.zeros(10), fs=0.0)
    with pytest.raises(ParameterError):
        time_grid(100.0, -1.0)
