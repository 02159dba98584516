"""Quarter-car model (eq. 3, 14): closed forms, frequency vs time domain, batching, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gearmon.core import dsp
from gearmon.core.calibration import linear_damping_index
from gearmon.core.errors import ParameterError, SignalError, SimulationError
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, frequency_response, gas_spring, simulate, spring_force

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
    # the fixed-step RK4 (the adaptive step of a batch follows its hardest row, so rows match only
    # to the error tolerance there)
    r_mixed = simulate(mixed, u, FS, method="rk4")
    r_lin = simulate(lin, u, FS, method="rk4")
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
    """A shock with content near Nyquist is not stepped over: the RK4 plan's result equals substeps=1
    exactly, and the default (adaptive) path, which leaves a rough input to that plan, too."""
    rng = np.random.default_rng(11)
    u = GaussianPulse(1.0, 0.01, 0.05).sample(FS, 5.0) + 0.5 * rng.normal(size=5000)
    car = paper_car()
    fine = simulate(car, u, FS, substeps=1).x2dd
    assert_allclose(simulate(car, u, FS, method="rk4").x2dd, fine, rtol=0, atol=0)
    assert_allclose(simulate(car, u, FS).x2dd, fine, rtol=0, atol=0)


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


# -- the polytropic gas spring ----------------------------------------------------------------------

#: A gas strut on the paper-like car: 500 kg sprung, k2 = 2e4 N/m (f_c = 1.0 Hz), a 0.2 m gas column.
GAS = dict(m=50.0, M=500.0, k1=2.0e5, c1=0.0, k2=2.0e4, a2=0.0, gas_length=0.2, gas_exponent=1.3)


def polytropic_potential(y2, k2, length, n):
    """Closed form: U(y2) = -int_0^y2 F = F_s [L^n (L + y2)^(1 - n) / (n - 1) - L / (n - 1) + y2], F_s = k2 L / n."""
    fs = k2 * length / n
    return fs * (length**n * (length + y2) ** (1.0 - n) / (n - 1.0) - length / (n - 1.0) + y2)


def test_gas_spring_force_closed_forms_and_tangent():
    """F(y) = F_s [(L/(L+y))^n - 1], F_s = k2 L / n: zero at rest, tangent -k2, the linear limit for L -> inf."""
    k2, length, n = 2.0e4, 0.2, 1.3
    car = QuarterCar(**GAS)
    assert_allclose(car.gas_force, k2 * length / n, rtol=1e-15)
    # half the column compressed: F = F_s (2^n - 1); isothermal (n = 1) it is exactly F_s
    assert_allclose(car.spring_force(-0.1), k2 * length / n * (2.0**n - 1.0), rtol=1e-14)
    assert_allclose(spring_force(-0.1, k2, length, 1.0), k2 * length, rtol=1e-14)
    assert car.spring_force(0.0) == 0.0
    # central difference: truncation F''' h^2 / 6 ~ k2 (n+1)(n+2)/6 (h/L)^2 = 1e-9 k2 at h = 1e-5 L;
    # rounding F_s eps / h ~ 2e-6 k2
    h = 1e-5 * length
    slope = (car.spring_force(h) - car.spring_force(-h)) / (2 * h)
    assert_allclose(slope, -k2, rtol=1e-5)
    # a long column is the linear spring: relative deviation (n + 1)/2 |y|/L, the first neglected term
    y = np.linspace(-0.01, 0.01, 11)
    long_column = spring_force(y, k2, 1e4, n)
    assert_allclose(long_column, -k2 * y, rtol=(n + 1) / 2 * 0.01 / 1e4 * 1.01)
    assert_allclose(QuarterCar(**{**GAS, "gas_length": math.inf}).spring_force(y), -k2 * y, rtol=0, atol=0)


def test_gas_spring_from_charge():
    """Isothermal settling under the load, P_s = load / A, V_s = V_0 P_0 / P_s; tangent n P_s A^2 / V_s."""
    gas = gas_spring(precharge=1.0e6, area=0.01, volume=0.004, exponent=1.3, load=4.0e4)
    assert_allclose(gas.static_pressure, 4.0e6, rtol=1e-15)
    assert_allclose(gas.gas_length, 0.001 / 0.01, rtol=1e-14)  # V_s = 0.004 x 1e6 / 4e6 = 0.001 m^3
    assert_allclose(gas.static_compression, (0.004 - 0.001) / 0.01, rtol=1e-14)
    assert_allclose(gas.stiffness, 1.3 * 4.0e6 * 0.01**2 / 0.001, rtol=1e-14)
    assert_allclose(gas.pressure(0.05), 4.0e6 * 2.0**1.3, rtol=1e-14)  # half the column: 2^n
    with pytest.raises(ParameterError, match="rest fully extended"):
        gas_spring(precharge=5.0e6, area=0.01, volume=0.004, exponent=1.3, load=4.0e4)
    with pytest.raises(ParameterError, match="exponent"):
        gas_spring(precharge=1.0e6, area=0.01, volume=0.004, exponent=0.9, load=4.0e4)


def test_small_amplitude_gas_response_is_the_linear_one():
    """At a stroke of 1e-3 of the gas column the gas strut responds as the linear one.

    The spring's first neglected term is a relative force error eps = (n + 1)/2 ymax/L; the
    response error is the linear strut's response to it, at most eps / (2 zeta2) (resonant
    amplification). Being second order, it doubles when the amplitude doubles."""
    lin = paper_car(zeta2=0.3, M=500.0)
    n = 1.3
    u = GaussianPulse(0.02, 0.01, 0.05).sample(FS, 5.0)
    r_lin = simulate(lin, u, FS, substeps=1)
    ymax = float(np.abs(r_lin.stroke).max())
    errors = []
    for ratio in (1e-3, 2e-3):
        r = simulate(lin.replace(gas_length=ymax / ratio, gas_exponent=n), u, FS, substeps=1)
        eps = (n + 1) / 2 * ratio
        for sim, ref in ((r.x1dd, r_lin.x1dd), (r.x2dd, r_lin.x2dd), (r.stroke, r_lin.stroke)):
            assert np.abs(sim - ref).max() <= eps / (2 * 0.3) * np.abs(ref).max()
        errors.append(np.abs(r.stroke - r_lin.stroke).max())
    assert_allclose(errors[1] / errors[0], 2.0, rtol=0.01)


def test_free_oscillation_keeps_the_polytropic_energy():
    """Undamped after the shock: kinetic + tire + polytropic potential is constant, at 0.71 of the column.

    Velocities relative to the ground come from the trapezoid rule at 4 kHz (relative error
    (omega h)^2 / 12 ~ 6e-5 for the fastest mode, omega = 108 rad/s at the deepest stroke); the tire
    deflection from m x1'' + M x2'' = -k1 y1 exactly. The linear potential k2 y2^2 / 2 in its place
    is not conserved at all."""
    from scipy.integrate import cumulative_trapezoid

    fs = 4000.0
    car = QuarterCar(**GAS)
    m, M, k1, k2, length, n = (GAS[k] for k in ("m", "M", "k1", "k2", "gas_length", "gas_exponent"))
    u = GaussianPulse(1.5, 0.01, 0.05).sample(fs, 3.0)
    r = simulate(car, u, fs)
    y2 = -r.stroke
    assert 0.6 < -y2.min() / length < 0.8  # deep in the nonlinear range
    v1 = cumulative_trapezoid(r.x1dd - u, dx=1 / fs, initial=0.0)
    v2 = v1 - r.stroke_rate
    y1 = -(m * r.x1dd + M * r.x2dd) / k1
    kinetic_and_tire = 0.5 * m * v1**2 + 0.5 * M * v2**2 + 0.5 * k1 * y1**2
    free = r.t > 0.05 + 6 * 0.01
    energy = (kinetic_and_tire + polytropic_potential(y2, k2, length, n))[free]
    assert np.ptp(energy) < 1e-3 * energy.mean()
    linear = (kinetic_and_tire + 0.5 * k2 * y2**2)[free]
    assert np.ptp(linear) > 0.5 * linear.mean()
    # and the spring's work along the path is the potential's drop
    work = cumulative_trapezoid(car.spring_force(y2) * -r.stroke_rate, dx=1 / fs, initial=0.0)
    potential = polytropic_potential(y2, k2, length, n)
    assert np.abs(work + potential).max() < 1e-4 * potential.max()


def test_gas_strut_forces_follow_their_laws():
    """Damper a2 |v| v (eq. 5, alpha = 2) and spring F(y2) on the recorded motion; M x2'' is their difference."""
    car = QuarterCar(**{**GAS, "c1": 100.0, "a2": 3.0e3, "alpha": 2.0})
    r = simulate(car, GaussianPulse(2.0, 0.01, 0.05).sample(FS, 3.0), FS)
    v = -r.stroke_rate
    assert_allclose(r.damper_force, 3.0e3 * np.abs(v) * v, rtol=1e-12, atol=1e-9)
    spring = car.spring_force(-r.stroke)
    assert_allclose(500.0 * r.x2dd, spring - r.damper_force, rtol=1e-9, atol=1e-9 * np.abs(spring).max())
    assert r.stroke.max() > 0.3 * GAS["gas_length"]


def test_stiffness_scales_the_spring_force_at_every_stroke():
    """with_stiffness(f): f F(y) at every stroke, k2 and F_s scaled, the gas column kept."""
    y = np.linspace(-0.15, 0.1, 26)
    for params in (GAS, {**GAS, "gas_length": math.inf}):
        car = QuarterCar(**params)
        weak = car.with_stiffness(0.6)
        assert_allclose(weak.spring_force(y), 0.6 * car.spring_force(y), rtol=1e-13, atol=1e-12)
        assert_allclose(weak.k2, 0.6 * params["k2"], rtol=1e-15)
        assert weak.gas_length == car.gas_length
        assert_allclose(weak.fc, math.sqrt(0.6) * car.fc, rtol=1e-14)
    u = GaussianPulse(1.0, 0.01, 0.05).sample(FS, 3.0)
    lin = paper_car()
    assert_allclose(
        simulate(lin.with_stiffness(1.5), u, FS).x2dd, simulate(lin.replace(k2=1.5 * lin.k2), u, FS).x2dd, rtol=0, atol=0
    )
    with pytest.raises(ParameterError, match="stiffness fraction"):
        lin.with_stiffness(0.0)


def test_mixed_batch_of_linear_and_gas_struts():
    """One batch: its linear rows are the linear code's results bit for bit, its gas rows the single runs'."""
    lin = QuarterCar(**{**GAS, "gas_length": math.inf, "c1": 100.0, "a2": 2.0e3})
    gas = lin.replace(gas_length=0.2, gas_exponent=1.3)
    batch = QuarterCar.stack([lin, gas, lin.replace(alpha=2.0), gas.replace(alpha=2.0)])
    u = GaussianPulse(1.0, 0.01, 0.05).sample(FS, 3.0)
    r = simulate(batch, u, FS, substeps=2)
    for i, single in enumerate((lin, gas, lin.replace(alpha=2.0), gas.replace(alpha=2.0))):
        one = simulate(single, u, FS, substeps=2)
        exact = 0.0 if i % 2 == 0 else 1e-13
        for a, b in ((r.x1dd[i], one.x1dd), (r.x2dd[i], one.x2dd), (r.stroke[i], one.stroke)):
            assert_allclose(a, b, rtol=exact, atol=exact * np.abs(b).max())
    assert not np.allclose(r.x2dd[0], r.x2dd[1], atol=1e-3)


def test_deep_gas_stroke_refines_the_step():
    """A stroke to 0.98 of the column stiffens the spring (1/0.02)^2.3 = 8000-fold: the first, coarse
    run steps past the column; the automatic plan refines until the step follows the stiffest spring
    met (against a fixed fine step, to 1e-4 of the peak), and the stroke never reaches the gas."""
    car = QuarterCar(**{**GAS, "gas_length": 0.05, "a2": 200.0, "alpha": 2.0})
    u = GaussianPulse(2.0, 0.01, 0.05).sample(FS, 0.6)
    auto, fine = simulate(car, u, FS, method="rk4"), simulate(car, u, FS, substeps=32)
    assert 0.95 < auto.stroke.max() / 0.05 < 1.0
    assert np.abs(auto.x2dd - fine.x2dd).max() < 1e-4 * np.abs(fine.x2dd).max()
    # the adaptive step holds the stroke to its scale at rest, not to the 8000-fold stiffer spring
    # at the bottom, whose force magnifies the stroke's error: 5e-4 of the peak here (a strut 2 %
    # short of bottoming; landings within travel hold 1e-5, tests/test_strut_adaptive.py)
    adaptive = simulate(car, u, FS)
    assert 0.95 < adaptive.stroke.max() / 0.05 < 1.0
    assert np.abs(adaptive.x2dd - fine.x2dd).max() < 5e-4 * np.abs(fine.x2dd).max()
    with pytest.raises(SimulationError, match="gas column"):
        simulate(car, 1.5 * u, FS, substeps=1)  # too coarse, and a fixed step is not refined


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"gas_length": 0.0}, "gas_length"),
        ({"gas_length": float("nan")}, "gas_length"),
        ({"gas_exponent": 0.9}, "gas_exponent"),
        ({"gas_exponent": float("nan")}, "gas_exponent"),
    ],
)
def test_bad_gas_parameters_raise(changes, message):
    with pytest.raises(ParameterError, match=message):
        QuarterCar(**{**GAS, **changes})


def test_stroke_to_the_gas_column_raises():
    QuarterCar(**{**GAS, "gas_length": math.inf, "gas_exponent": float("nan")})  # a linear spring needs no exponent
    with pytest.raises(ParameterError, match="gas column"):
        QuarterCar(**GAS).spring_force(-0.2)
