"""Power-law dampers and their equivalent linearization (eq. 5-8 and 20 of the paper).

A hydraulic damper is described by ``F = a2 |v|^alpha sgn v`` (eq. 5). The paper's "dissipated power"
for a harmonic motion of peak velocity ``ydot_max`` is the area under ``|F|`` over
``[-ydot_max, ydot_max]`` (eq. 6); equating it with that of a linear damper ``F = c2 v`` (eq. 7) gives
the energetic correspondence of eq. (8), and with eq. (15) the equivalent damping ratio of eq. (20).

Note on eq. (6): the area of eq. (6) is *not* the energy a damper dissipates over one cycle of
``y = Y sin(omega t)``. That energy, ``E = \\oint F dy``, is
``E = a2 ydot_max^(alpha+1) / omega * 2 sqrt(pi) Gamma(alpha/2 + 1) / Gamma(alpha/2 + 3/2)``
(:func:`energy_per_cycle`); its ratio to eq. (6), ``omega E / P = sqrt(pi) (alpha + 1)
Gamma(alpha/2 + 1) / Gamma(alpha/2 + 3/2)``, is pi for alpha = 1 but 2.62 for alpha = 0.5 and 4 for
alpha = 2. gearmon implements eq. (6)-(8) as the paper defines them (the method's calibration
rests on them) and offers the physical energy for comparison.

References
----------
T. Sireteanu, A.-M. Mitu, G. Ghita, *Condition monitoring of vehicle dampers using shock
excitation*, eq. (5)-(8), (15), (20).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError


def _positive(name: str, value: ArrayLike) -> FloatArray:
    v = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(v) & (v > 0)):
        raise ParameterError(f"{name} must be finite and > 0, got {np.ravel(v)[:3].tolist()}")
    return v


def damper_force(velocity: ArrayLike, a2: ArrayLike, alpha: ArrayLike) -> FloatArray:
    """Power-law damper force ``a2 |v|^alpha sgn v``, eq. (5). [N]

    Parameters
    ----------
    velocity : array
        Relative velocity across the damper. [m/s]
    a2 : float or array
        Damper coefficient. [N (s/m)^alpha]
    alpha : float or array
        Exponent, > 0. [-]
    """
    v = np.asarray(velocity, dtype=float)
    alpha_ = _positive("damper exponent alpha [-]", alpha)
    return np.asarray(a2, dtype=float) * np.abs(v) ** alpha_ * np.sign(v)


def dissipated_power(a2: ArrayLike, alpha: ArrayLike, ydot_max: ArrayLike) -> FloatArray:
    """The paper's dissipated power per cycle, ``2 a2 ydot_max^(alpha+1) / (alpha + 1)``, eq. (6). [W]

    Defined as ``int_{-ydot_max}^{ydot_max} |F(v)| dv`` (see the module note: this is not the
    energy dissipated over one harmonic cycle).

    Parameters
    ----------
    a2 : float or array
        Damper coefficient. [N (s/m)^alpha]
    alpha : float or array
        Exponent. [-]
    ydot_max : float or array
        Peak velocity of the harmonic motion. [m/s]
    """
    alpha_ = _positive("damper exponent alpha [-]", alpha)
    v = _positive("linearization velocity ydot_max [m/s]", ydot_max)
    return 2.0 * np.asarray(a2, dtype=float) * v ** (alpha_ + 1.0) / (alpha_ + 1.0)


def energy_per_cycle(a2: ArrayLike, alpha: ArrayLike, ydot_max: ArrayLike, omega: ArrayLike) -> FloatArray:
    """Energy a power-law damper dissipates over one cycle of ``y = Y sin(omega t)``. [J]

    ``E = a2 ydot_max^(alpha+1) / omega * 2 sqrt(pi) Gamma(alpha/2 + 1) / Gamma(alpha/2 + 3/2)``;
    for alpha = 1, ``E = pi c2 omega Y^2``.

    Parameters
    ----------
    a2 : float or array
        Damper coefficient. [N (s/m)^alpha]
    alpha : float or array
        Exponent. [-]
    ydot_max : float or array
        Peak velocity ``omega Y``. [m/s]
    omega : float or array
        Circular frequency of the motion. [rad/s]
    """
    from scipy.special import gammaln

    alpha_ = _positive("damper exponent alpha [-]", alpha)
    v = _positive("peak velocity ydot_max [m/s]", ydot_max)
    w = _positive("circular frequency omega [rad/s]", omega)
    shape = 2.0 * math.sqrt(math.pi) * np.exp(gammaln(alpha_ / 2.0 + 1.0) - gammaln(alpha_ / 2.0 + 1.5))
    return np.asarray(a2, dtype=float) * v ** (alpha_ + 1.0) / w * shape


def equivalent_linear_coefficient(a2: ArrayLike, alpha: ArrayLike, ydot_max: ArrayLike) -> FloatArray:
    """Linear coefficient with the same eq. (6) power as a power-law damper, inverse of eq. (8). [N s/m]

    ``c2e = 2 a2 ydot_max^(alpha-1) / (alpha + 1)``.

    Parameters
    ----------
    a2 : float or array
        Power-law coefficient. [N (s/m)^alpha]
    alpha : float or array
        Exponent. [-]
    ydot_max : float or array
        Linearization velocity. [m/s]
    """
    alpha_ = _positive("damper exponent alpha [-]", alpha)
    v = _positive("linearization velocity ydot_max [m/s]", ydot_max)
    return 2.0 * np.asarray(a2, dtype=float) * v ** (alpha_ - 1.0) / (alpha_ + 1.0)


def power_law_coefficient(c2: ArrayLike, alpha: ArrayLike, ydot_max: ArrayLike) -> FloatArray:
    """Power-law coefficient matching a linear one at ``ydot_max``, eq. (8). [N (s/m)^alpha]

    ``a2 = (alpha + 1) c2 / (2 ydot_max^(alpha-1))``.

    Parameters
    ----------
    c2 : float or array
        Linear damping coefficient. [N s/m]
    alpha : float or array
        Exponent. [-]
    ydot_max : float or array
        Linearization velocity. [m/s]
    """
    alpha_ = _positive("damper exponent alpha [-]", alpha)
    v = _positive("linearization velocity ydot_max [m/s]", ydot_max)
    return (alpha_ + 1.0) * np.asarray(c2, dtype=float) / (2.0 * v ** (alpha_ - 1.0))


def lambda2(a2: ArrayLike, alpha: ArrayLike, ydot_max: ArrayLike, omega2: ArrayLike, M: ArrayLike) -> FloatArray:
    """Power-law damping parameter ``lambda2 = a2 ydot_max^(alpha-1) / (2 omega2 M)``, eq. (20). [-]

    Parameters
    ----------
    a2 : float or array
        Damper coefficient. [N (s/m)^alpha]
    alpha : float or array
        Exponent. [-]
    ydot_max : float or array
        Linearization velocity. [m/s]
    omega2 : float or array
        Suspension natural frequency. [rad/s]
    M : float or array
        Sprung mass. [kg]
    """
    alpha_ = _positive("damper exponent alpha [-]", alpha)
    v = _positive("linearization velocity ydot_max [m/s]", ydot_max)
    return (
        np.asarray(a2, dtype=float)
        * v ** (alpha_ - 1.0)
        / (2.0 * _positive("omega2 [rad/s]", omega2) * _positive("sprung mass M [kg]", M))
    )


def equivalent_zeta2(a2: ArrayLike, alpha: ArrayLike, ydot_max: ArrayLike, omega2: ArrayLike, M: ArrayLike) -> FloatArray:
    """Equivalent linear damping ratio ``zeta2e = c2e / (2 omega2 M) = 2 lambda2 / (alpha + 1)``, eq. (20). [-]

    Notes
    -----
    The middle expression printed in eq. (20), ``a2 ydot_max^(alpha-1) / (2 (alpha+1) omega2 M)``,
    is half of what eq. (8) and eq. (15) give; the consistent form, used here, is
    ``zeta2e = a2 ydot_max^(alpha-1) / ((alpha+1) omega2 M) = 2 lambda2 / (alpha + 1)``, which also
    satisfies the paper's remark that ``zeta2e = lambda2`` for alpha = 1.

    Parameters
    ----------
    a2 : float or array
        Damper coefficient. [N (s/m)^alpha]
    alpha : float or array
        Exponent. [-]
    ydot_max : float or array
        Linearization velocity. [m/s]
    omega2 : float or array
        Suspension natural frequency. [rad/s]
    M : float or array
        Sprung mass. [kg]
    """
    lam = lambda2(a2, alpha, ydot_max, omega2, M)
    return 2.0 * lam / (np.asarray(alpha, dtype=float) + 1.0)


def linearization_velocity(zeta2e: ArrayLike, a2: ArrayLike, alpha: ArrayLike, omega2: ArrayLike, M: ArrayLike) -> FloatArray:
    """Velocity at which a power-law damper is equivalent to a linear damping ratio, eq. (20) solved. [m/s]

    ``ydot_max = (zeta2e (alpha + 1) omega2 M / a2)^(1 / (alpha - 1))``; undefined for alpha = 1.

    Parameters
    ----------
    zeta2e : float or array
        Equivalent linear damping ratio. [-]
    a2 : float or array
        Damper coefficient. [N (s/m)^alpha]
    alpha : float or array
        Exponent, != 1. [-]
    omega2 : float or array
        Suspension natural frequency. [rad/s]
    M : float or array
        Sprung mass. [kg]
    """
    alpha_ = _positive("damper exponent alpha [-]", alpha)
    if np.any(alpha_ == 1.0):
        raise ParameterError("a linear damper (alpha = 1) is equivalent to itself at every velocity")
    ratio = _positive("zeta2e [-]", zeta2e) * (alpha_ + 1.0) * np.asarray(omega2, dtype=float) * np.asarray(M, dtype=float)
    return (ratio / _positive("damper coefficient a2", a2)) ** (1.0 / (alpha_ - 1.0))
