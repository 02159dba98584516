"""Dissipated power and equivalent linearization (eq. 5-8, 20) against closed forms and quadrature."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import quad

from gearmon.core import damping
from gearmon.core.errors import ParameterError

ALPHAS = (0.5, 1.0, 2.0)


@pytest.mark.parametrize("alpha", (0.3, *ALPHAS, 3.0))
def test_eq6_is_the_area_under_the_force(alpha):
    """Eq. (6) is int_{-v}^{v} |F| dv, checked by quadrature."""
    a2, v = 1234.0, 0.8
    area, _ = quad(lambda x: abs(float(damping.damper_force(x, a2, alpha))), -v, v, points=[0.0])
    assert_allclose(damping.dissipated_power(a2, alpha, v), area, rtol=1e-9)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_energy_per_harmonic_cycle(alpha):
    """Integral of F * ydot over one cycle of y = Y sin(w t) equals the Gamma-function closed form."""
    a2, Y, w = 900.0, 0.05, 7.0
    period = 2 * math.pi / w
    t = np.linspace(0.0, period, 200_001)
    ydot = Y * w * np.cos(w * t)
    work = np.trapezoid(damping.damper_force(ydot, a2, alpha) * ydot, t)
    assert_allclose(damping.energy_per_cycle(a2, alpha, Y * w, w), work, rtol=1e-8)


def test_linear_energy_per_cycle_is_pi_c_omega_y2():
    c, Y, w = 1100.0, 0.02, 6.28
    assert_allclose(damping.energy_per_cycle(c, 1.0, Y * w, w), math.pi * c * w * Y**2, rtol=1e-12)


def test_eq6_differs_from_the_energy_by_an_alpha_dependent_factor():
    """omega E / P(eq. 6) = sqrt(pi) (alpha+1) Gamma(alpha/2+1) / Gamma(alpha/2+3/2): pi, 2.62, 4."""
    w, v = 3.0, 1.0
    ratios = [float(damping.energy_per_cycle(1.0, a, v, w) * w / damping.dissipated_power(1.0, a, v)) for a in ALPHAS]
    expected = [math.sqrt(math.pi) * (a + 1) * math.gamma(a / 2 + 1) / math.gamma(a / 2 + 1.5) for a in ALPHAS]
    assert_allclose(ratios, expected, rtol=1e-12)
    assert_allclose(ratios[1], math.pi, rtol=1e-12)
    assert_allclose(ratios[2], 4.0, rtol=1e-12)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_eq8_equates_eq6_powers(alpha):
    """Figs. 2-3: c2 = 1100 N s/m at 1 m/s dissipates 1100 W; a2 of eq. (8) dissipates the same."""
    c2, v = 1100.0, 1.0
    a2 = damping.power_law_coefficient(c2, alpha, v)
    assert_allclose(a2, (alpha + 1) / 2 * c2, rtol=1e-12)  # eq. (8) at ydot_max = 1 m/s
    assert_allclose(damping.dissipated_power(a2, alpha, v), 1100.0, rtol=1e-12)
    assert_allclose(damping.dissipated_power(c2, 1.0, v), 1100.0, rtol=1e-12)  # eq. (7)
    assert_allclose(damping.equivalent_linear_coefficient(a2, alpha, v), c2, rtol=1e-12)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_eq20_consistent_form(alpha):
    """zeta2e = c2e / (2 omega2 M) (eq. 15 with eq. 8) = 2 lambda2 / (alpha + 1); = lambda2 at alpha = 1."""
    a2, v, w2, M = 2500.0, 0.7, 6.28, 300.0
    c2e = damping.equivalent_linear_coefficient(a2, alpha, v)
    z = damping.equivalent_zeta2(a2, alpha, v, w2, M)
    lam = damping.lambda2(a2, alpha, v, w2, M)
    assert_allclose(z, c2e / (2 * w2 * M), rtol=1e-12)
    assert_allclose(z, 2 * lam / (alpha + 1), rtol=1e-12)
    if alpha == 1.0:
        assert_allclose(z, lam, rtol=1e-12)
    else:
        assert_allclose(damping.linearization_velocity(z, a2, alpha, w2, M), v, rtol=1e-12)


def test_bad_inputs():
    with pytest.raises(ParameterError, match="alpha"):
        damping.dissipated_power(1.0, 0.0, 1.0)
    with pytest.raises(ParameterError, match="ydot_max"):
        damping.power_law_coefficient(1.0, 2.0, -1.0)
    with pytest.raises(ParameterError, match="linear damper"):
        damping.linearization_velocity(0.3, 1.0, 1.0, 6.28, 1.0)
