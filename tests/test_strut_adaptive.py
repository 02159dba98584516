"""The adaptive Dormand-Prince path of the strut model against the fixed-step RK4 kept as its reference.

The reference is ``simulate(..., method="rk4")`` with a step per sample or finer, whose own error
on these cases is below 4e-6 of the peaks (RK4 at 8 substeps against 2 on the 737 landing). The
limit is the issue's: the same results within 1e-4 of the peak values.
"""

import math

import numpy as np
import pytest

from gearmon.core.errors import ParameterError
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, gas_spring, simulate

OUTPUTS = ("x1dd", "x2dd", "stroke", "stroke_rate", "damper_force")
#: The issue's acceptance: each output within this fraction of its own peak, per strut. [-]
PEAK_FRACTION = 1e-4


def landing_737() -> QuarterCar:
    """aircraft/737's three struts at 52 t (nose linear; mains gas spring, orifice alpha = 2),
    from the values in its gearmon.toml (tire damping ratio 0.05)."""
    main_gas = gas_spring(precharge=6.09e6, area=0.0236, volume=0.01293, exponent=1.3, load=24871.6 * 9.80665)
    noses, mains = (150.0, 806.77, 1.2e6, 1.41e5, 1.49e4), (650.0, 24871.6, 3.4e6, main_gas.stiffness, 3.7e5)
    cars = []
    for (m, big_m, k1, k2, a2), gas in ((noses, None), (mains, main_gas), (mains, main_gas)):
        c1 = 2.0 * 0.05 * math.sqrt(k1 * m)
        extra = {} if gas is None else {"gas_length": gas.gas_length, "gas_exponent": gas.exponent}
        cars.append(QuarterCar(m=m, M=big_m, k1=k1, c1=c1, k2=k2, a2=a2, alpha=1.0 if gas is None else 2.0, **extra))
    return QuarterCar.stack(cars)


def peak_errors(new, ref) -> dict[str, float]:
    """Per output, the largest difference over its peak, worst strut. [-]"""
    out = {}
    for name in OUTPUTS:
        a, b = getattr(new, name), getattr(ref, name)
        out[name] = float(np.max(np.max(np.abs(a - b), axis=-1) / np.max(np.abs(b), axis=-1)))
    return out


def test_737_landing_matches_rk4():
    """The 737's struts hit at 0.25 / 2 / 2 m/s (JSBSim's touchdown: the nose later and slower), at
    1 kHz over 3 s: every output within 1e-4 of its peak of the RK4 plan's (two steps per sample)."""
    car = landing_737()
    pulse = GaussianPulse(V0=np.array([[0.25], [2.0], [2.0]]), sigma=np.array([[0.03], [0.021], [0.022]]), tc=0.1)
    u = pulse.sample(1000.0, 3.0)
    new, ref = simulate(car, u, 1000.0), simulate(car, u, 1000.0, method="rk4")
    assert 0.1 < float(ref.stroke[1].max()) < 0.215  # a real landing stroke, inside the travel
    errors = peak_errors(new, ref)
    assert max(errors.values()) < PEAK_FRACTION, errors


@pytest.mark.parametrize("alpha", [0.5, 1.0, 2.0])
def test_power_law_struts_match_a_fine_rk4(alpha):
    """The paper's strut (eq. 17) with alpha 0.5 (the smoothed law, stiff at rest), 1 and 2 against
    RK4 at 4 steps per sample, 2 s at 1 kHz: within 1e-4 of every peak."""
    car = QuarterCar.from_ratios(mu=10.0, omega1=62.8, omega2=6.28, zeta1=0.05, lambda2=0.35, alpha=alpha)
    u = GaussianPulse(1.0, 0.01, 0.05).sample(1000.0, 2.0)
    errors = peak_errors(simulate(car, u, 1000.0), simulate(car, u, 1000.0, substeps=4))
    assert max(errors.values()) < PEAK_FRACTION, errors


def exact_linear_x2dd(car: QuarterCar, u: np.ndarray, fs: float) -> np.ndarray:
    """x2'' of a linear strut (eq. 14) under the input linear between samples, exactly: the state
    ``(y1, y1', y2, y2', u, u')`` is linear with a constant matrix over each sample interval, so
    one matrix exponential (scipy.linalg.expm) steps it from sample to sample. [m/s^2]"""
    from scipy.linalg import expm

    mu, w1s, w2s = float(car.mu), float(car.omega1) ** 2, float(car.omega2) ** 2
    c1m, g = float(car.c1) / float(car.m), float(car.a2) / float(car.M)
    a = np.zeros((6, 6))
    a[0, 1] = a[2, 3] = a[4, 5] = 1.0
    a[1, :5] = (-w1s, -c1m, mu * w2s, mu * g, -1.0)
    a[3, :4] = (w1s, c1m, -(1 + mu) * w2s, -(1 + mu) * g)
    step = expm(a / fs)[:4]
    z, out = np.zeros(4), np.zeros(u.size)
    for k in range(u.size - 1):
        out[k] = -(g * z[3] + w2s * z[2])
        z = step @ np.concatenate([z, [u[k], (u[k + 1] - u[k]) * fs]])
    out[-1] = -(g * z[3] + w2s * z[2])
    return out


def test_linear_strut_matches_the_exact_solution():
    """A linear strut (eq. 14) against its exact solution for the same piecewise-linear input
    (:func:`exact_linear_x2dd`), 8 s at 500 Hz: x2'' within 1e-5 of its peak."""
    fs = 500.0
    car = QuarterCar.from_ratios(mu=10.0, omega1=62.8, omega2=6.28, zeta1=0.05, zeta2=0.3)
    u = GaussianPulse(1.0, 0.02, 0.2).sample(fs, 8.0)
    exact = exact_linear_x2dd(car, u, fs)
    got = simulate(car, u, fs).x2dd
    assert np.abs(got - exact).max() < 1e-5 * np.abs(exact).max()


def test_a_pulse_after_a_long_rest_is_not_stepped_over():
    """The step grows freely while the input is flat (at rest before the contact) but never steps
    into a bending input by more than its span: a 2-sample-wide pulse after 5.9 s of rest at 200 Hz
    moves the strut as the fixed step says (within 1e-4 of the peak)."""
    fs = 200.0
    car = QuarterCar.from_ratios(mu=10.0, omega1=62.8, omega2=6.28, zeta1=0.05, zeta2=0.3)
    u = GaussianPulse(1.0, 0.01, 5.9).sample(fs, 8.0)
    new, ref = simulate(car, u, fs), simulate(car, u, fs, substeps=4)
    assert np.abs(ref.x2dd).max() > 1.0  # the pulse did hit
    assert np.abs(new.x2dd - ref.x2dd).max() < PEAK_FRACTION * np.abs(ref.x2dd).max()


def test_unknown_method_is_refused():
    with pytest.raises(ParameterError, match="method"):
        simulate(QuarterCar.from_ratios(mu=10.0, omega1=62.8, omega2=6.28, zeta2=0.3), np.zeros(10), 100.0, method="euler")
