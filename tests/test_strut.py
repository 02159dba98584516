"""Quarter-car model (eq. 3, 14): closed forms, frequency vs time domain, batching, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gearmon import dsp
from gearmon.calibration import linear_damping_index
from gearmon.errors import ParameterError, SignalError
from gearmon.shock import GaussianPulse
from gearmon.strut import QuarterCar, frequency_response, simulate

FS = 1000.0
T = 15.0


def paper_car(**changes):
    """The strut of eq. (17)."""
    values = dict(mu=10.0, omega1=62.8, omega2=6.28, zeta1=0.05, zeta2=0.3)
    values.update(changes)
    return QuarterCar.from_ratios(**values)


def test_ratios_round_trip():
    """Eq. (4) and (15): the physical fields give back the ratios they were built from."""
    car = QuarterCar.from_ratios(mu=8.0, omega1=70.0, omega2=9.0, zeta1=0.07, zeta2=0.33, M=420.0)
    assert_allclose([car.mu, car.omega1, car.omega2, car.zeta1, car.zeta2], [8.0, 70.0, 9.0, 0.07, 0.33], rtol=1e-12)
    assert_allclose(car.k2, 420.0 * 81.0, rtol=1e-12)
    assert_allclose(car.c1, 2 * 0.07 * (420.0 / 8.0) * 70.0, rtol=1e-12)
    assert_allclose(car.fc, 9.0 / (2 * math.pi), rtol=1e-12)


def test_undamped_natural_frequencies_match_the_eigenvalues():
    """The closed-form roots equal the eigenvalues of the undamped eq. (14) written as K x = Omega^2 x."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        mu, w1, w2 = rng.uniform(2, 20), rng.uniform(30, 150), rng.uniform(4, 20)
        car = QuarterCar.from_ratios(mu=mu, omega1=w1, omega2=w2, zeta2=0.2)
        # y'' = -K y with y = (y1, y2), from eq. (14) with all damping zero
        K = np.array([[w1**2, -mu * w2**2], [-(w1**2), (1 + mu) * w2**2]])
        expected = np.sort(np.sqrt(np.linalg.eigvals(K).real))
        assert_allclose(car.natural_frequencies(), expected, rtol=1e-10)


def test_natural_frequencies_limits():
    """A rigid tire leaves the strut mode at omega2; a rigid strut leaves one mass on the tire."""
    stiff_tire = QuarterCar.from_ratios(mu=10.0, omega1=1e5, omega2=6.0, zeta2=0.1)
    assert_allclose(stiff_tire.natural_frequencies()[0], 6.0, rtol=1e-6)
    stiff_strut = QuarterCar.from_ratios(mu=10.0, omega1=60.0, omega2=1e5, zeta2=0.1)
    # both masses on the tire: sqrt(k1 / (m + M)) = omega1 / sqrt(1 + mu)
    assert_allclose(stiff_strut.natural_frequencies()[0], 60.0 / math.sqrt(11.0), rtol=1e-6)


def test_frequency_response_limits():
    """At DC both masses follow the ground (H = 1); the steady state is unit gain."""
    h1, h2 = frequency_response(paper_car(), np.array([1e-6]))
    assert_allclose([h1[0], h2[0]], [1.0, 1.0], atol=1e-9)


def test_time_domain_spectra_equal_transfer_functions():
    """The DFT of the simulated accelerations equals H(f) X0(f) at the band's bins."""
    car = paper_car(omega1=2 * math.pi * np.array([9.95, 10.0, 10.05]))
    u = GaussianPulse(1.0, 0.01, 0.05).sample(FS, T)
    r = simulate(car, u, FS)
    mask = dsp.band_mask(u.size, FS, float(car.fc))
    f = np.fft.rfftfreq(u.size, 1 / FS)[mask]
    h1, h2 = frequency_response(car, f)
    X0 = np.fft.rfft(u)[mask]
    for sim, h in ((r.x1dd, h1), (r.x2dd, h2)):
        spec = np.fft.rfft(sim, axis=-1)[..., mask]
        # RK4 at omega1 dt = 0.063 and the response left at T = 15 s: relative error ~ 1e-5
        assert_allclose(spec, h * X0, rtol=1e-4, atol=1e-4 * np.abs(h * X0).max())


@pytest.mark.parametrize(
    "params",
    [
        dict(mu=10.0, omega1=62.8, omega2=6.28, zeta1=0.0, zeta2=0.1),
        dict(mu=10.0, omega1=62.8, omega2=6.28, zeta1=0.1, zeta2=0.5),
        dict(mu=6.0, omega1=80.0, omega2=12.0, zeta1=0.03, zeta2=0.25),
        dict(mu=15.0, omega1=45.0, omega2=9.0, zeta1=0.08, zeta2=0.7),
    ],
)
@pytest.mark.parametrize("sigma", [0.01, 0.02])
def test_frequency_and_time_domain_index_agree(params, sigma):
    """Exact frequency path and RK4 time path give the same Id within 1e-3 (acceptance)."""
    car = QuarterCar.from_ratios(**params)
    u = GaussianPulse(1.0, sigma, 0.05).sample(FS, T)
    r = simulate(car, u, FS)
    td = dsp.damping_index(r.x1dd, r.x2dd, FS, float(car.fc))
    fd = linear_damping_index(car, u, FS)
    assert_allclose(td, fd, atol=1e-3)


def test_velocity_is_conserved():
    """After the shock, both masses move with the ground: the integral of x1'' and x2'' is V0."""
    u = GaussianPulse(1.4, 0.01, 0.05).sample(FS, T)
    r = simulate(paper_car(zeta2=0.4), u, FS)
    # the response at zeta2 = 0.4 has decayed by exp(-zeta2 omega2 T) ~ 1e-16 at the end
    assert_allclose(np.trapezoid(r.x1dd, dx=1 / FS), 1.4, rtol=1e-3)
    assert_allclose(np.trapezoid(r.x2dd, dx=1 / FS), 1.4, rtol=1e-3)
    assert abs(r.stroke[-1]) < 1e-6 and abs(r.stroke_rate[-1]) < 1e-6


def test_power_law_with_alpha_one_is_the_linear_model():
    """Eq. (5) with alpha = 1 and a2 = c2 is the linear damper of eq. (14), through the generic law."""
    lin = paper_car(zeta2=0.3)
    pl = QuarterCar.from_ratios(mu=10.0, omega1=62.8, omega2=6.28, zeta1=0.05, lambda2=0.3, alpha=1.0)
    assert_allclose(pl.a2, lin.a2, rtol=1e-15)
    u = GaussianPulse(1.0, 0.01, 0.05).sample(FS, T)
    # batch alpha = 1 with alpha = 1.5 so that the generic power-law code runs for the alpha = 1 row
    mixed = QuarterCar.from_ratios(mu=10.0, omega1=62.8, omega2=6.28, zeta1=0.05, lambda2=0.3, alpha=np.array([1.0, 1.5]))
    r_mixed = simulate(mixed, u, FS)
    r_lin = simulate(lin, u, FS)
    assert_allclose(r_mixed.x1dd[0], r_lin.x1dd, rtol=1e-12, atol=1e-12)
    assert_allclose(r_mixed.x2dd[0], r_lin.x2dd, rtol=1e-12, atol=1e-12)
    assert not np.allclose(r_mixed.x2dd[1], r_lin.x2dd, atol=1e-3)  # alpha = 1.5 really differs


def test_damper_force_follows_eq5():
    """The recorded damper force is a2 |v|^alpha sgn v of the recorded strut velocity."""
    car = QuarterCar.from_ratios(mu=10.0, omega1=62.8, omega2=6.28, zeta1=0.05, lambda2=0.3, alpha=2.0, M=500.0)
    r = simulate(car, GaussianPulse(1.0, 0.01, 0.05).sample(FS, 5.0), FS)
    v = -r.stroke_rate  # y2'
    assert_allclose(r.damper_force, float(car.a2) * np.abs(v) * v, rtol=1e-12, atol=1e-9)


def test_batch_equals_single_runs():
    zeta2 = np.array([0.15, 0.3, 0.6])
    sigma = np.array([[0.01], [0.02]])
    car = paper_car(zeta2=zeta2)
    u = GaussianPulse(1.0, sigma, 0.05).sample(FS, 5.0)  # (2, 1, N)
    # the default step plan depends on the whole batch; with a fixed step a batch is its rows
    r = simulate(car, u, FS, substeps=1)
    assert r.x2dd.shape == (2, 3, 5000)
    for i in range(2):
        for j in range(3):
            single = simulate(paper_car(zeta2=zeta2[j]), u[i, 0], FS, substeps=1)
            assert_allclose(r.x2dd[i, j], single.x2dd, rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("alpha", [1.0, 2.0])
def test_steps_over_several_samples_match_one_step_per_sample(alpha):
    """The default plan (here one RK4 step per 4 samples, Hermite in between) against a step per
    sample: within 1e-3 of the peak on x1'' (tire mode, omega1 h = 0.25), 3e-4 on x2'' (RK4's
    error over the 4 ms step, O((omega h)^4)), and 1e-5 on Id."""
    car = QuarterCar.from_ratios(mu=10.0, omega1=62.8, omega2=6.28, zeta1=0.05, lambda2=0.35, alpha=alpha)
    u = GaussianPulse(1.0, 0.01, 0.05).sample(FS, T)
    coarse, fine = simulate(car, u, FS), simulate(car, u, FS, substeps=1)
    assert np.abs(coarse.x1dd - fine.x1dd).max() < 1e-3 * np.abs(fine.x1dd).max()
    assert np.abs(coarse.x2dd - fine.x2dd).max() < 3e-4 * np.abs(fine.x2dd).max()
    fc = float(car.fc)
    assert abs(dsp.damping_index(coarse.x1dd, coarse.x2dd, FS, fc) - dsp.damping_index(fine.x1dd, fine.x2dd, FS, fc)) < 1e-5


def test_rough_input_is_stepped_sample_by_sample():
    """A shock with content near Nyquist is not stepped over: the result equals substeps=1 exactly."""
    rng = np.random.default_rng(11)
    u = GaussianPulse(1.0, 0.01, 0.05).sample(FS, 5.0) + 0.5 * rng.normal(size=5000)
    car = paper_car()
    assert_allclose(simulate(car, u, FS).x2dd, simulate(car, u, FS, substeps=1).x2dd, rtol=0, atol=0)


def test_substeps_refine_towards_the_same_answer():
    """Halving the RK4 step changes a stiff alpha = 0.5 case by less than 1e-3 of its peak."""
    car = QuarterCar.from_ratios(mu=10.0, omega1=62.8, omega2=6.28, zeta1=0.05, lambda2=0.4, alpha=0.5)
    u = GaussianPulse(1.0, 0.01, 0.05).sample(FS, 5.0)
    a = simulate(car, u, FS).x2dd
    b = simulate(car, u, FS, substeps=4).x2dd
    assert np.abs(a - b).max() < 1e-3 * np.abs(b).max()


@pytest.mark.parametrize(
    ("field", "value"),
    [("m", 0.0), ("M", -1.0), ("k1", 0.0), ("k2", -5.0), ("alpha", 0.0), ("alpha", -1.0), ("c1", -1.0), ("a2", float("nan"))],
)
def test_bad_parameters_raise(field, value):
    good = dict(m=50.0, M=500.0, k1=2e5, c1=100.0, k2=2e4, a2=3e3, alpha=1.0)
    good[field] = value
    with pytest.raises(ParameterError, match=field):
        QuarterCar(**good)


def test_bad_inputs_raise():
    car = paper_car()
    with pytest.raises(SignalError, match="NaN"):
        simulate(car, np.array([0.0, np.nan, 0.0]), FS)
    with pytest.raises(ParameterError):
        QuarterCar.from_ratios(mu=10.0, omega1=62.8, omega2=6.28, zeta2=0.3, lambda2=0.3)
    with pytest.raises(ParameterError, match="alpha"):
        QuarterCar.from_ratios(mu=10.0, omega1=62.8, omega2=6.28, lambda2=0.3, alpha=0.0)
    pl = QuarterCar.from_ratios(mu=10.0, omega1=62.8, omega2=6.28, lambda2=0.3, alpha=2.0)
    with pytest.raises(ParameterError, match="linear damper"):
        frequency_response(pl, [1.0])
    with pytest.raises(ParameterError, match="broadcast"):
        QuarterCar(m=np.ones(2), M=np.ones(3), k1=1.0, c1=0.0, k2=1.0, a2=1.0)
