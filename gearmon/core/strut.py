"""Quarter-car model of one landing-gear leg (sections 2 and 4 of the paper).

The unsprung mass ``m`` (wheel, axle, lower strut) rides on the tire (stiffness ``k1``, linear damping
``c1``); the sprung mass ``M`` (the share of the airframe above the leg) rides on the strut (stiffness
``k2``, damper ``F = a2 |v|^alpha sgn v``, eq. 5). The input is the shock acceleration ``x0''(t)`` at the
tire/ground contact. In the relative coordinates ``y1 = x1 - x0`` (tire deflection) and
``y2 = x2 - x1`` (strut extension from the static position; ``y2 < 0`` compresses) the equations of
motion are eq. (3):

    y1'' = -f1 - w1^2 y1 + mu f2 + mu w2^2 y2 - x0''
    y2'' =  f1 + w1^2 y1 - (1 + mu) f2 - (1 + mu) w2^2 y2

with ``f1 = c1 y1' / m``, ``f2 = F(y2') / M``, ``mu = M/m``, ``w1^2 = k1/m``, ``w2^2 = k2/M`` (eq. 4). The
absolute accelerations are ``x1'' = y1'' + x0''`` (gear, unsprung) and ``x2'' = y2'' + y1'' + x0''``
(fuselage above the leg, sprung), section 4.

**Gas spring (optional).** An oleo's spring is its gas column. Given the column length ``L_s`` at the
static position (gas volume over piston area) and the polytropic exponent ``n``, the spring force on
the sprung mass relative to static is

    F(y2) = F_s [ (L_s / (L_s + y2))^n - 1 ],    F_s = k2 L_s / n,

whose tangent at ``y2 = 0`` is ``k2``: the term ``w2^2 y2`` of eq. (3) becomes ``-F(y2)/M``. ``F_s`` is
the static force the gas carries (the leg's share of the weight); ``k2`` stays the strut's stiffness
at rest, so the paper's ratios, the frequency-domain path and the calibrations keep using it. The
model stays referenced to the static position, as the paper's is. ``L_s = inf`` is the linear spring
(the limit of ``F`` at fixed ``k2``).

Two solution paths share one parameter object, :class:`QuarterCar`, whose fields may be arrays (a
batch of struts simulated in one call):

* :func:`frequency_response` (:mod:`gearmon.core.strut_frequency`), exact, for linear dampers
  (``alpha = 1``) and the spring's tangent ``k2``: transfer functions from ``x0''`` to ``x1''`` and
  ``x2''``;
* :func:`simulate` (:mod:`gearmon.core.strut_simulation`), time domain, for any ``alpha > 0`` and
  linear or gas springs (mixed in one batch): classical fourth-order Runge-Kutta on the sample
  grid, vectorised over the batch, returning a :class:`StrutResponse`.

This module holds the model itself (:class:`QuarterCar`, :func:`spring_force`, the gas spring's static
state :func:`gas_spring`) and re-exports both paths, so every name stays importable from here.

References
----------
T. Sireteanu, A.-M. Mitu, G. Ghita, *Condition monitoring of vehicle dampers using shock
excitation*, eq. (1)-(5), (14)-(15).
N. S. Currey, *Aircraft Landing Gear Design: Principles and Practices*, AIAA, 1988, ch. 5 (the
isothermal static and polytropic dynamic air curves of an oleo-pneumatic strut).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError
from gearmon.core.errors import SignalError as SignalError
from gearmon.core.errors import SimulationError as SimulationError
from gearmon.core.strut_frequency import frequency_response
from gearmon.core.strut_simulation import (
    DEFAULT_VELOCITY_EPS,
    MAX_DECAY_STEP,
    MAX_OSCILLATION_STEP,
    MAX_REFINEMENTS,
    MAX_SAMPLES_PER_STEP,
    SMOOTH_INPUT_ENERGY,
    VELOCITY_GUESS,
    StrutResponse,
    simulate,
)

__all__ = [
    "DEFAULT_VELOCITY_EPS",
    "MAX_DECAY_STEP",
    "MAX_OSCILLATION_STEP",
    "MAX_REFINEMENTS",
    "MAX_SAMPLES_PER_STEP",
    "SMOOTH_INPUT_ENERGY",
    "VELOCITY_GUESS",
    "GasSpring",
    "QuarterCar",
    "StrutResponse",
    "frequency_response",
    "gas_spring",
    "simulate",
    "spring_force",
]


def _arr(value: ArrayLike) -> FloatArray:
    return np.asarray(value, dtype=float)


#: The fields of :class:`QuarterCar` that hold physical parameters, in constructor order.
_FIELDS = ("m", "M", "k1", "c1", "k2", "a2", "alpha", "gas_length", "gas_exponent")


@dataclass(frozen=True)
class QuarterCar:
    """Parameters of one strut (or a batch: every field may be an array; they broadcast).

    Parameters
    ----------
    m : float or array
        Unsprung mass (wheel, tire, axle, sliding tube). [kg]
    M : float or array
        Sprung mass carried by the leg. [kg]
    k1 : float or array
        Tire vertical stiffness. [N/m]
    c1 : float or array
        Tire linear damping coefficient. [N s/m]
    k2 : float or array
        Strut stiffness at the static position: the linear spring's rate, or the gas spring's
        tangent ``n F_s / L_s``. [N/m]
    a2 : float or array
        Damper coefficient of ``F = a2 |v|^alpha sgn v``, eq. (5); equals ``c2`` when alpha = 1.
        [N (s/m)^alpha]
    alpha : float or array
        Damper exponent, ``alpha > 0`` (1 = linear viscous). [-]
    gas_length : float or array
        Gas column at the static position, ``L_s = V_s / A`` (gas volume over piston area), > 0;
        ``inf`` (the default) for a linear spring. The stroke from static can never reach it. [m]
    gas_exponent : float or array
        Polytropic exponent ``n >= 1`` of the gas spring (1 isothermal, 1.4 adiabatic nitrogen);
        needed where ``gas_length`` is finite, ignored where it is ``inf`` (default NaN). [-]

    Notes
    -----
    With a gas spring the force on the sprung mass relative to static is
    ``F(y2) = F_s [(L_s / (L_s + y2))^n - 1]`` with ``F_s = k2 L_s / n`` (:attr:`gas_force`), whose
    tangent at ``y2 = 0`` is ``k2`` (:func:`spring_force`). Its potential
    ``F_s [L_s^n (L_s + y2)^(1-n) / (n - 1) - L_s / (n - 1) + y2]`` grows without bound as the
    stroke nears the gas column for ``n >= 1``, so the stroke never reaches it.
    """

    m: ArrayLike
    M: ArrayLike
    k1: ArrayLike
    c1: ArrayLike
    k2: ArrayLike
    a2: ArrayLike
    alpha: ArrayLike = 1.0
    gas_length: ArrayLike = math.inf
    gas_exponent: ArrayLike = math.nan
    shape: tuple[int, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        checks = {
            "unsprung mass m [kg]": (self.m, "> 0"),
            "sprung mass M [kg]": (self.M, "> 0"),
            "tire stiffness k1 [N/m]": (self.k1, "> 0"),
            "strut stiffness k2 [N/m]": (self.k2, "> 0"),
            "damper exponent alpha [-]": (self.alpha, "> 0"),
            "tire damping c1 [N s/m]": (self.c1, ">= 0"),
            "damper coefficient a2 [N (s/m)^alpha]": (self.a2, ">= 0"),
        }
        for name, (value, rule) in checks.items():
            v = _arr(value)
            ok = np.isfinite(v) & ((v > 0) if rule == "> 0" else (v >= 0))
            if not np.all(ok):
                bad = v[~ok] if v.ndim else v
                raise ParameterError(f"{name} must be finite and {rule}, got {np.ravel(bad)[:3].tolist()}")
        length = _arr(self.gas_length)
        if not np.all(length > 0):  # NaN fails too
            raise ParameterError(f"gas column gas_length [m] must be > 0 (inf: a linear spring), got {self.gas_length!r}")
        try:
            shape = np.broadcast_shapes(*(np.shape(getattr(self, n)) for n in _FIELDS))
        except ValueError as exc:
            raise ParameterError(f"strut parameter arrays do not broadcast together: {exc}") from None
        gas, exponent = np.broadcast_arrays(np.isfinite(length), _arr(self.gas_exponent))
        if not np.all(exponent[gas] >= 1.0):  # NaN fails too
            raise ParameterError(
                "gas exponent gas_exponent [-] must be >= 1 (1 isothermal, 1.4 adiabatic) where gas_length is finite, "
                f"got {np.ravel(exponent[gas & ~(exponent >= 1.0)])[:3].tolist()}"
            )
        object.__setattr__(self, "shape", shape)

    # -- construction from the paper's ratios ---------------------------------------------------
    @classmethod
    def from_ratios(
        cls,
        mu: ArrayLike,
        omega1: ArrayLike,
        omega2: ArrayLike,
        zeta1: ArrayLike = 0.0,
        zeta2: ArrayLike | None = None,
        *,
        lambda2: ArrayLike | None = None,
        alpha: ArrayLike = 1.0,
        M: ArrayLike = 1.0,
        reference_velocity: ArrayLike = 1.0,
        gas_length: ArrayLike = math.inf,
        gas_exponent: ArrayLike = math.nan,
    ) -> QuarterCar:
        """Build a strut from the paper's dimensionless description (eq. 4, 15, 20).

        Give ``zeta2`` for a linear damper, or ``lambda2`` (with ``alpha``) for a power-law damper:
        ``a2 = 2 lambda2 omega2 M / ydot_ref^(alpha - 1)`` (eq. 20 with ``ydot_max = ydot_ref``).

        Parameters
        ----------
        mu : float or array
            Mass ratio M/m. [-]
        omega1 : float or array
            Tire natural frequency ``sqrt(k1/m)``. [rad/s]
        omega2 : float or array
            Suspension natural frequency ``sqrt(k2/M)``. [rad/s]
        zeta1 : float or array
            Tire damping ratio ``c1 / (2 m omega1)``, eq. (15). [-]
        zeta2 : float or array, optional
            Strut damping ratio ``c2 / (2 M omega2)``, eq. (15); linear damper. [-]
        lambda2 : float or array, optional
            Power-law damping parameter of eq. (20) at ``reference_velocity``. [-]
        alpha : float or array
            Damper exponent (with ``lambda2``). [-]
        M : float or array
            Sprung mass; the accelerations do not depend on it. [kg]
        reference_velocity : float or array
            Velocity ``ydot_max`` at which ``lambda2`` is defined. [m/s]
        gas_length, gas_exponent : float or array
            Gas spring about static, as in :class:`QuarterCar` (default: a linear spring). [m], [-]
        """
        if (zeta2 is None) == (lambda2 is None):
            raise ParameterError("give exactly one of zeta2 (linear damper) or lambda2 (power law)")
        mu_, w1, w2, M_ = _arr(mu), _arr(omega1), _arr(omega2), _arr(M)
        if zeta2 is not None:
            damping, exponent = _arr(zeta2), _arr(1.0)
        elif lambda2 is not None:
            damping, exponent = _arr(lambda2), _arr(alpha)
        if not np.all(exponent > 0):
            raise ParameterError(f"damper exponent alpha [-] must be > 0, got {alpha!r}")
        if not np.all(_arr(reference_velocity) > 0):
            raise ParameterError(f"reference velocity [m/s] must be > 0, got {reference_velocity!r}")
        m = M_ / mu_
        a2 = 2.0 * damping * w2 * M_ / _arr(reference_velocity) ** (exponent - 1.0)
        return cls(
            m=m,
            M=M_,
            k1=m * w1**2,
            c1=2.0 * _arr(zeta1) * m * w1,
            k2=M_ * w2**2,
            a2=a2,
            alpha=exponent,
            gas_length=gas_length,
            gas_exponent=gas_exponent,
        )

    # -- derived quantities (eq. 4, 15) ---------------------------------------------------------
    @property
    def mu(self) -> FloatArray:
        """Mass ratio ``M/m``, eq. (4). [-]"""
        return _arr(self.M) / _arr(self.m)

    @property
    def omega1(self) -> FloatArray:
        """Tire natural frequency ``sqrt(k1/m)``, eq. (4). [rad/s]"""
        return np.sqrt(_arr(self.k1) / _arr(self.m))

    @property
    def omega2(self) -> FloatArray:
        """Suspension natural frequency ``sqrt(k2/M)``, eq. (4). [rad/s]"""
        return np.sqrt(_arr(self.k2) / _arr(self.M))

    @property
    def fc(self) -> FloatArray:
        """Centre of the analysis band, ``f_c = omega2 / 2 pi``. [Hz]"""
        return self.omega2 / (2 * math.pi)

    @property
    def zeta1(self) -> FloatArray:
        """Tire damping ratio ``c1 / (2 m omega1)``, eq. (15). [-]"""
        return _arr(self.c1) / (2.0 * _arr(self.m) * self.omega1)

    @property
    def zeta2(self) -> FloatArray:
        """Strut damping ratio ``c2 / (2 M omega2)``, eq. (15); linear dampers only. [-]"""
        self.require_linear("zeta2")
        return _arr(self.a2) / (2.0 * _arr(self.M) * self.omega2)

    @property
    def is_linear(self) -> bool:
        """True when every damper of the batch has ``alpha == 1``."""
        return bool(np.all(_arr(self.alpha) == 1.0))

    @property
    def has_gas_spring(self) -> bool:
        """True when some strut of the batch has a gas spring (a finite ``gas_length``)."""
        return bool(np.any(np.isfinite(_arr(self.gas_length))))

    @property
    def gas_force(self) -> FloatArray:
        """Static force of the gas spring, ``F_s = k2 L_s / n``; NaN for a linear spring. [N]"""
        length, k2 = np.broadcast_arrays(_arr(self.gas_length), _arr(self.k2))
        gas = np.isfinite(length)
        exponent = np.where(gas, np.broadcast_to(_arr(self.gas_exponent), gas.shape), 1.0)
        return np.asarray(np.where(gas, k2 * np.where(gas, length, 0.0) / exponent, np.nan))

    def spring_force(self, y2: ArrayLike) -> FloatArray:
        """Spring force on the sprung mass relative to static, at extension ``y2`` (up positive). [N]

        ``-k2 y2`` for a linear spring, ``F_s [(L_s / (L_s + y2))^n - 1]`` for a gas spring
        (:func:`spring_force`).

        Parameters
        ----------
        y2 : array
            Strut extension from static, ``-stroke`` (:attr:`StrutResponse.stroke`); its leading
            axes are the batch shape, any further axes (time) follow. [m]
        """
        y = _arr(y2)
        extra = (1,) * max(y.ndim - len(self.shape), 0)

        def ex(v: ArrayLike) -> FloatArray:
            return np.asarray(np.broadcast_to(_arr(v), self.shape)).reshape(self.shape + extra)

        return spring_force(y, ex(self.k2), ex(self.gas_length), ex(self.gas_exponent))

    def with_stiffness(self, fraction: ArrayLike) -> QuarterCar:
        """The strut with its spring force scaled by ``fraction`` at every stroke (a low gas charge).

        ``F(y2) -> fraction F(y2)``: ``k2`` (and so ``F_s``) scaled, the gas column and exponent, and
        so the static position, kept. [-]

        Parameters
        ----------
        fraction : float or array
            Spring force relative to nominal, > 0. [-]
        """
        f = _arr(fraction)
        if not np.all(np.isfinite(f) & (f > 0)):
            raise ParameterError(f"stiffness fraction [-] must be finite and > 0, got {fraction!r}")
        return self.replace(k2=_arr(self.k2) * f)

    def require_linear(self, what: str) -> None:
        """Raise :class:`ParameterError` unless every damper is linear (``alpha == 1``)."""
        if not self.is_linear:
            raise ParameterError(
                f"{what} needs a linear damper (alpha = 1); use the equivalent linearization of "
                "gearmon.core.damping for power-law dampers"
            )

    def natural_frequencies(self) -> FloatArray:
        """Undamped natural frequencies of the two-mass system, lower first (last axis). [rad/s]

        Roots of ``Omega^4 - (w1^2 + (1 + mu) w2^2) Omega^2 + w1^2 w2^2 = 0``, the undamped
        characteristic equation of eq. (14).
        """
        w1s, w2s, mu = self.omega1**2, self.omega2**2, self.mu
        b = w1s + (1.0 + mu) * w2s
        disc = np.sqrt(b**2 - 4.0 * w1s * w2s)
        return np.stack(np.broadcast_arrays(np.sqrt(0.5 * (b - disc)), np.sqrt(0.5 * (b + disc))), axis=-1)

    @classmethod
    def stack(cls, cars: Sequence[QuarterCar]) -> QuarterCar:
        """One batch (shape ``(len(cars),)``) of single struts (linear and gas springs may mix)."""
        return cls(*(np.array([float(np.asarray(getattr(c, f))) for c in cars]) for f in _FIELDS))

    def replace(self, **changes: Any) -> QuarterCar:
        """A copy with some fields changed (physical SI fields only)."""
        values = {n: getattr(self, n) for n in _FIELDS}
        values.update(changes)
        return QuarterCar(**values)


def spring_force(
    y2: ArrayLike, k2: ArrayLike, gas_length: ArrayLike = math.inf, gas_exponent: ArrayLike = math.nan
) -> FloatArray:
    """Strut spring force on the sprung mass relative to static, up (extension) positive. [N]

    ``-k2 y2`` where ``gas_length`` is infinite; the polytropic gas spring
    ``F_s [(L_s / (L_s + y2))^n - 1]`` with ``F_s = k2 L_s / n`` elsewhere, whose tangent at
    ``y2 = 0`` is ``-k2``.

    Parameters
    ----------
    y2 : array
        Extension from the static position (``y2 < 0`` compresses). [m]
    k2 : float or array
        Stiffness at the static position. [N/m]
    gas_length : float or array
        Gas column at the static position ``L_s``; ``inf`` for a linear spring. [m]
    gas_exponent : float or array
        Polytropic exponent ``n``. [-]

    Raises
    ------
    ParameterError
        Where the stroke reaches the gas column (``y2 <= -L_s``).
    """
    y, k, length = np.broadcast_arrays(_arr(y2), _arr(k2), _arr(gas_length))
    gas = np.isfinite(length)
    if not np.any(gas):
        return np.asarray(-k * y)
    exponent = np.where(gas, np.broadcast_to(_arr(gas_exponent), gas.shape), 1.0)
    safe = np.where(gas, length, 1.0)
    gap = safe + y
    if np.any(gas & ~(gap > 0)):
        raise ParameterError(
            f"the stroke reaches the gas column: extension {np.min(y[gas & ~(gap > 0)]):.4g} m <= -gas_length "
            f"({np.min(length[gas & ~(gap > 0)]):.4g} m)"
        )
    ratio = np.where(gas, safe / np.where(gas, gap, 1.0), 1.0)
    return np.asarray(np.where(gas, k * safe / exponent * (ratio**exponent - 1.0), -k * y))


@dataclass(frozen=True)
class GasSpring:
    """An oleo's gas spring at rest under its static load, derived from its charge (:func:`gas_spring`).

    Attributes
    ----------
    static_force : float
        Load the gas carries at rest, ``F_s``. [N]
    static_pressure : float
        Gas pressure at rest, ``P_s = F_s / A``. [Pa]
    static_compression : float
        Stroke from full extension to the static position. [m]
    gas_length : float
        Gas column at the static position, ``L_s = V_s / A``. [m]
    stiffness : float
        Tangent stiffness at the static position, ``k2 = n F_s / L_s``. [N/m]
    exponent : float
        Polytropic exponent of the dynamic stroke, ``n``. [-]
    """

    static_force: float
    static_pressure: float
    static_compression: float
    gas_length: float
    stiffness: float
    exponent: float

    def pressure(self, stroke: ArrayLike) -> FloatArray:
        """Gas pressure at a dynamic stroke from the static position, ``P_s (L_s / (L_s - s))^n``. [Pa]

        Parameters
        ----------
        stroke : array
            Compression from the static position, less than ``gas_length``. [m]
        """
        return np.asarray(self.static_pressure * (self.gas_length / (self.gas_length - _arr(stroke))) ** self.exponent)


def gas_spring(precharge: float, area: float, volume: float, exponent: float, load: float) -> GasSpring:
    """The static state of an oleo's gas spring from its charge and its static load.

    The strut settles under its load slowly, along the isothermal static air curve (Currey ch. 5):
    ``P_s = load / A`` and ``V_s = V_0 P_0 / P_s``; the dynamic stroke about that state is
    polytropic with exponent ``n``, whose tangent at rest is ``k2 = n P_s A^2 / V_s = n F_s / L_s``.
    The pressures are absolute, and the atmosphere's push on the piston's outside
    (``p_atm / P_s``, a percent at transport pressures) is neglected.

    Parameters
    ----------
    precharge : float
        Gas pressure at full extension, ``P_0``. [Pa]
    area : float
        Piston area the gas pushes on, ``A``. [m^2]
    volume : float
        Gas volume at full extension, ``V_0``. [m^3]
    exponent : float
        Polytropic exponent of the dynamic stroke, ``n >= 1``. [-]
    load : float
        Static load on the gas: the leg's sprung mass times g. [N]

    Raises
    ------
    ParameterError
        On a non-positive value, ``n < 1``, or a precharge that holds the load by itself (the
        strut would rest fully extended).
    """
    values = {"precharge [Pa]": precharge, "piston area [m^2]": area, "gas volume [m^3]": volume, "static load [N]": load}
    for name, value in values.items():
        if not (math.isfinite(value) and value > 0):
            raise ParameterError(f"gas spring {name} must be finite and > 0, got {value!r}")
    if not (math.isfinite(exponent) and exponent >= 1.0):
        raise ParameterError(f"gas spring exponent [-] must be >= 1, got {exponent!r}")
    if precharge * area >= load:
        raise ParameterError(
            f"the precharge force {precharge * area:.4g} N (precharge x area) holds the static load {load:.4g} N: "
            "the strut would rest fully extended"
        )
    static_pressure = load / area
    static_volume = volume * precharge / static_pressure
    length = static_volume / area
    return GasSpring(
        static_force=load,
        static_pressure=static_pressure,
        static_compression=(volume - static_volume) / area,
        gas_length=length,
        stiffness=exponent * load / length,
        exponent=exponent,
    )
