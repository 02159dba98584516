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

* :func:`frequency_response`, exact, for linear dampers (``alpha = 1``) and the spring's tangent
  ``k2``: transfer functions from ``x0''`` to ``x1''`` and ``x2''``;
* :func:`simulate`, time domain, for any ``alpha > 0`` and linear or gas springs (mixed in one
  batch): classical fourth-order Runge-Kutta on the sample grid, vectorised over the batch.

References
----------
T. Sireteanu, A.-M. Mitu, G. Ghita, *Condition monitoring of vehicle dampers using shock
excitation*, eq. (1)-(5), (14)-(15).
N. S. Currey, *Aircraft Landing Gear Design: Principles and Practices*, AIAA, 1988, ch. 5 (the
isothermal static and polytropic dynamic air curves of an oleo-pneumatic strut).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, SignalError, SimulationError

#: Below this strut velocity a power-law damper with alpha < 1 is smoothed (its slope is infinite
#: at zero velocity, which an explicit integrator cannot follow). [m/s]
DEFAULT_VELOCITY_EPS = 1e-3

#: The integrator sub-divides a sample interval until ``omega * h`` of the fastest mode is at most
#: this (RK4 phase error per step about ``(omega h)^5 / 120``). [-]
MAX_OSCILLATION_STEP = 0.3
#: ... and ``rate * h`` of the fastest real decay at most this (RK4 is stable to 2.78). [-]
MAX_DECAY_STEP = 2.0
#: The automatic plan re-integrates a batch holding a gas spring at most this many times when the run
#: met a steeper damper or a stiffer gas spring (compressed further) than the plan assumed. [-]
MAX_REFINEMENTS = 6
#: The step plan guesses the strut's peak velocity as this times the shock's peak velocity; the
#: run is checked against the velocity actually reached and repeated finer if needed. [-]
VELOCITY_GUESS = 1.25
#: One RK4 step spans at most this many sample intervals (a power of two). [-]
MAX_SAMPLES_PER_STEP = 4
#: A step may span m samples only if the input holds at most this fraction of its energy above
#: ``fs / (4 m)``: the step then sees the input at its start, middle and end samples only. [-]
SMOOTH_INPUT_ENERGY = 1e-6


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


def frequency_response(car: QuarterCar, f: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Transfer functions from the shock acceleration to the gear and fuselage accelerations.

    Laplace transform of eq. (14) at ``s = 2 pi i f``; linear dampers only.

    Parameters
    ----------
    car : QuarterCar
        Strut parameters (batch shape ``S``); ``alpha`` must be 1. A gas spring enters by its
        tangent ``k2``: the small-amplitude limit of its response.
    f : array
        Frequencies (shape ``F``). [Hz]

    Returns
    -------
    H1, H2 : numpy.ndarray of complex, shape ``S + F``
        ``X1''(f) / X0''(f)`` (unsprung) and ``X2''(f) / X0''(f)`` (sprung). [-]
    """
    car.require_linear("the frequency-domain path")
    nd = len(car.shape)
    s = (2j * math.pi * _arr(f)).reshape((1,) * nd + np.shape(f))

    def ex(v: FloatArray) -> FloatArray:
        return np.asarray(np.broadcast_to(v, car.shape)).reshape(car.shape + (1,) * np.ndim(f))

    w1, w2, mu = ex(car.omega1), ex(car.omega2), ex(car.mu)
    z1, z2 = ex(car.zeta1), ex(car.zeta2)
    t1 = 2.0 * z1 * w1 * s + w1**2  # tire force per unsprung mass, per unit deflection
    t2 = 2.0 * z2 * w2 * s + w2**2  # strut force per sprung mass, per unit stroke
    s2 = s * s
    det = (s2 + t1) * (s2 + (1.0 + mu) * t2) - mu * t1 * t2
    y1 = -(s2 + (1.0 + mu) * t2) / det  # Y1 / X0''
    y2 = -t1 / det  # Y2 / X0''
    # x1'' = -f1 - w1^2 y1 + mu (f2 + w2^2 y2) and x2'' = -(f2 + w2^2 y2): equivalent to eq. (2).
    h1 = -t1 * y1 + mu * t2 * y2
    h2 = -t2 * y2
    return h1, h2


@dataclass(frozen=True)
class StrutResponse:
    """Time histories of a (batch of) strut(s) on a uniform grid.

    Attributes
    ----------
    fs : float
        Sampling rate. [Hz]
    x0dd : numpy.ndarray
        Shock acceleration at the tire/ground contact. [m/s^2]
    x1dd : numpy.ndarray
        Absolute acceleration of the unsprung mass (gear). [m/s^2]
    x2dd : numpy.ndarray
        Absolute acceleration of the sprung mass (fuselage above the leg). [m/s^2]
    stroke : numpy.ndarray
        Strut compression ``-y2 = x1 - x2`` from its static position. [m]
    stroke_rate : numpy.ndarray
        Strut compression velocity ``-y2'``. [m/s]
    damper_force : numpy.ndarray
        Damper force ``a2 |y2'|^alpha sgn y2'`` (positive in extension). [N]
    """

    fs: float
    x0dd: FloatArray
    x1dd: FloatArray
    x2dd: FloatArray
    stroke: FloatArray
    stroke_rate: FloatArray
    damper_force: FloatArray

    @property
    def t(self) -> FloatArray:
        """Sample times. [s]"""
        return np.arange(self.x1dd.shape[-1]) / self.fs

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python view (lists), keys as the attribute names."""
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in self.__dict__.items()}


def _damper_law(gain: FloatArray, alpha: FloatArray, eps: float) -> Callable[[FloatArray], FloatArray]:
    """Damper force per sprung mass, ``(a2/M) |v|^alpha sgn v``, as a function of ``v`` [m/s].

    Exponents 1 and 2 get their exact cheap forms; other exponents use
    ``v (v^2 + eps^2)^((alpha - 1)/2)``, smoothed below ``eps`` only when some ``alpha < 1``.
    """
    if np.all(alpha == 1.0):
        return lambda v: gain * v
    if np.all(alpha == 2.0):
        return lambda v: gain * v * np.abs(v)
    half = 0.5 * (alpha - 1.0)
    eps2 = eps * eps if np.any(alpha < 1.0) else 0.0
    return lambda v: gain * v * (v * v + eps2) ** half


def _spring_law(w2s: FloatArray, length: FloatArray, exponent: FloatArray) -> Callable[[FloatArray], FloatArray]:
    """Spring force per sprung mass resisting the extension, ``-F(y2)/M``, as a function of ``y2`` [m].

    ``w2^2 y2`` (eq. 3) where ``length`` is infinite, ``(F_s/M) [1 - (L_s/(L_s + y2))^n]`` with
    ``F_s/M = w2^2 L_s / n`` elsewhere; NaN, without a floating-point warning, where the stroke
    reaches the gas column (``y2 <= -L_s``), which a step too coarse near it can do.
    """
    gas = np.isfinite(length)
    if not np.any(gas):
        return lambda y: w2s * y
    ls = np.where(gas, length, 1.0)
    n = np.where(gas, exponent, 1.0)
    gain = w2s * ls / n
    if np.all(gas):

        def gas_only(y: FloatArray) -> FloatArray:
            gap = ls + y
            return gain * (1.0 - (ls / np.where(gap > 0, gap, np.nan)) ** n)

        return gas_only

    def mixed(y: FloatArray) -> FloatArray:
        gap = ls + y
        return np.where(gas, gain * (1.0 - (ls / np.where(gas, np.where(gap > 0, gap, np.nan), 1.0)) ** n), w2s * y)

    return mixed


def _stiffening(length: FloatArray, exponent: FloatArray, y2_min: FloatArray) -> FloatArray:
    """Local spring stiffness over ``k2`` at the deepest compression ``y2_min`` reached, per row. [-]

    ``(L_s / (L_s + y))^(n + 1)`` for a gas spring compressed (``y < 0``), 1 otherwise.
    """
    gas = np.isfinite(length) & (y2_min < 0)
    ls = np.where(gas, length, 1.0)
    gap = np.where(gas, ls + y2_min, 1.0)
    return np.where(gas & (gap > 0), (ls / np.where(gap > 0, gap, 1.0)) ** (np.where(gas, exponent, 1.0) + 1.0), 1.0)


def _fastest_decay(
    mu: FloatArray, c1m: FloatArray, gain: FloatArray, alpha: FloatArray, velocity: ArrayLike, eps: float
) -> float:
    """Fastest real decay rate of the batch: tire damping plus the damper's steepest slope. [1/s]

    The slope per sprung mass is taken at v = 0 for the smoothed alpha < 1 law (the derivative of
    ``v (v^2 + eps^2)^((alpha-1)/2)`` is ``eps^(alpha-1)`` there) and at ``velocity`` otherwise; the
    unsprung mass feels it ``1 + mu`` times.
    """
    v = np.asarray(velocity, dtype=float)
    slope = np.where(alpha < 1.0, gain * eps ** np.minimum(alpha - 1.0, 0.0), alpha * gain * v ** np.maximum(alpha - 1.0, 0.0))
    return float(np.max(c1m + (1.0 + mu) * slope))


def _step_plan(
    fs: float,
    u: FloatArray,
    mu: FloatArray,
    w1s: FloatArray,
    w2s: FloatArray,
    c1m: FloatArray,
    gain: FloatArray,
    alpha: FloatArray,
    eps: float,
) -> tuple[int, int]:
    """RK4 step for a batch: ``(samples per step m, steps per sample s)``, one of them 1.

    The step keeps the fastest oscillation at ``omega h <= MAX_OSCILLATION_STEP`` and the fastest
    decay at ``rate h <= MAX_DECAY_STEP``. The damper's slope is taken at zero velocity for the
    smoothed ``alpha < 1`` law and at ``VELOCITY_GUESS`` times the shock's peak velocity for
    ``alpha >= 1``. Steps longer than a sample
    interval also need a smooth input (``SMOOTH_INPUT_ENERGY``).
    """
    dt = 1.0 / fs
    oscillation = float(np.max(np.sqrt(w1s + (1.0 + mu) * w2s)))
    velocity = max(VELOCITY_GUESS * float(np.max(np.abs(np.cumsum(u, axis=-1)))) * dt, eps)
    decay = _fastest_decay(mu, c1m, gain, alpha, velocity, eps)
    h_max = min(MAX_OSCILLATION_STEP / oscillation, MAX_DECAY_STEP / decay if decay > 0 else math.inf)
    if h_max < dt:
        return 1, math.ceil(dt / h_max)
    energy = np.sum(np.abs(np.fft.rfft(u - u.mean(axis=-1, keepdims=True), axis=-1)) ** 2, axis=0)
    freqs = np.fft.rfftfreq(u.shape[-1], dt)
    total = float(energy.sum())
    m = 1
    while 2 * m <= MAX_SAMPLES_PER_STEP and 2 * m * dt <= h_max and u.shape[-1] > 4 * m:
        if total > 0 and float(energy[freqs > fs / (8 * m)].sum()) > SMOOTH_INPUT_ENERGY * total:
            break
        m *= 2
    return m, 1


def simulate(
    car: QuarterCar,
    x0dd: ArrayLike,
    fs: float,
    *,
    velocity_eps: float = DEFAULT_VELOCITY_EPS,
    substeps: int | None = None,
) -> StrutResponse:
    """Integrate eq. (3) in time for a batch of struts and shocks, from rest.

    Parameters
    ----------
    car : QuarterCar
        Strut parameters, batch shape ``S`` (any ``alpha > 0``; linear and gas springs may mix).
    x0dd : array, shape ``(..., N)``
        Shock acceleration samples at ``k / fs``; leading dimensions broadcast with ``S``. [m/s^2]
    fs : float
        Sampling rate of the input and of the output. [Hz]
    velocity_eps : float
        For ``alpha < 1`` the damper law is ``v (v^2 + eps^2)^((alpha-1)/2)``, equal to eq. (5) for
        ``|v| >> eps``. [m/s]
    substeps : int, optional
        Runge-Kutta steps per sample interval (input linearly interpolated inside it). By default
        :func:`_step_plan` picks the step: the longest that keeps the fastest oscillation at
        ``omega h <= 0.3`` and the fastest decay at ``rate h <= 2``, either several steps per sample
        (stiff struts) or, for a smooth input, one step over 2 or 4 samples with the states between
        cubic-Hermite interpolated. The run is then checked against the damper slope and the gas
        spring's stiffness it actually met and repeated finer (at most ``MAX_REFINEMENTS`` times).

    Returns
    -------
    StrutResponse
        Arrays of shape ``broadcast(S, x0dd.shape[:-1]) + (N,)``.

    Raises
    ------
    SimulationError
        When the integration diverged, or a stroke reached its gas column (``y2 <= -gas_length``,
        which only a step too coarse near it can do: the gas potential is unbounded there).

    Notes
    -----
    Classical RK4 on the state ``(y1, y1', y2, y2')`` of eq. (3), the whole batch advanced by each
    numpy operation (the cost is per step, nearly independent of the batch size). With
    ``alpha = 1`` and linear springs it integrates the linear model of eq. (14);
    :func:`frequency_response` is the exact path the tests compare it with. A gas spring replaces
    ``w2^2 y2`` by ``-F(y2)/M`` (:func:`spring_force`); batches without one run the linear code
    unchanged. The spring force itself is :meth:`QuarterCar.spring_force` of ``-stroke``.
    """
    u = _arr(x0dd)
    if u.ndim == 0 or u.shape[-1] < 2:
        raise SignalError("the shock input needs at least 2 samples")
    if not np.all(np.isfinite(u)):
        raise SignalError("the shock input holds NaN or infinite values")
    if not (np.isfinite(fs) and fs > 0):
        raise ParameterError(f"sampling rate must be positive Hz, got {fs!r}")
    if not velocity_eps > 0:
        raise ParameterError(f"velocity_eps must be positive m/s, got {velocity_eps!r}")
    batch = np.broadcast_shapes(car.shape, u.shape[:-1])
    n = u.shape[-1]
    u = np.broadcast_to(u, (*batch, n)).reshape(-1, n)
    nb = u.shape[0]

    def flat(v: ArrayLike) -> FloatArray:
        return np.ascontiguousarray(np.broadcast_to(_arr(v), batch).reshape(nb), dtype=float)

    mu, w1s, w2s = flat(car.mu), flat(car.omega1**2), flat(car.omega2**2)
    c1m = flat(_arr(car.c1) / _arr(car.m))
    gain = flat(_arr(car.a2) / _arr(car.M))
    alpha = flat(car.alpha)
    length, exponent = flat(car.gas_length), flat(car.gas_exponent)
    opm = 1.0 + mu
    damper = _damper_law(gain, alpha, velocity_eps)
    spring = _spring_law(w2s, length, exponent)

    automatic = substeps is None
    if substeps is None:
        per_step, substeps = _step_plan(fs, u, mu, w1s, w2s, c1m, gain, alpha, velocity_eps)
    else:
        per_step = 1
    if substeps < 1:
        raise ParameterError(f"substeps must be at least 1, got {substeps!r}")
    dt = 1.0 / fs

    def rhs(z: FloatArray, uu: FloatArray) -> FloatArray:
        # eq. (3) for the state z = (y1, y1', y2, y2'), elementwise over the batch
        f1 = c1m * z[1] + w1s * z[0]
        s2 = damper(z[3]) + spring(z[2])
        d = np.empty_like(z)
        d[0] = z[1]
        d[2] = z[3]
        d[1] = mu * s2 - f1 - uu
        d[3] = f1 - opm * s2
        return d

    def integrate(per_step: int, substeps: int) -> FloatArray:
        """RK4 over the record; returns states[c, b, k] (component, case, sample)."""
        steps = -(-(n - 1) // per_step)  # RK4 steps of per_step samples covering samples 0 .. n - 1
        pad = steps * per_step + 2 - n
        u_ext = np.concatenate([u, np.repeat(u[:, -1:], pad, axis=1)], axis=1).T.copy()  # (steps * m + 2, nb)
        z = np.zeros((4, nb))
        if per_step > 1:
            # one step spans per_step samples; its midpoint input is the middle sample, and the states
            # between the step's ends are cubic-Hermite interpolated from the end states and slopes
            h, half = per_step * dt, per_step // 2
            nodes = np.empty((steps + 1, 4, nb))  # contiguous per step; moved to the output layout below
            slopes = np.empty((steps + 1, 4, nb))
            for j in range(steps):
                i = j * per_step
                k1 = rhs(z, u_ext[i])
                nodes[j], slopes[j] = z, k1
                k2 = rhs(z + (0.5 * h) * k1, u_ext[i + half])
                k3 = rhs(z + (0.5 * h) * k2, u_ext[i + half])
                k4 = rhs(z + h * k3, u_ext[i + per_step])
                z = z + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
            nodes[steps], slopes[steps] = z, rhs(z, u_ext[steps * per_step])
            states = np.empty((4, nb, steps * per_step + 1))  # states[c, b, k]: component c, case b, sample k
            states[:, :, ::per_step] = nodes.transpose(1, 2, 0)
            between, scratch = np.empty((steps, 4, nb)), np.empty((steps, 4, nb))
            for r in range(1, per_step):
                th = r / per_step
                weights = (2 * th**3 - 3 * th**2 + 1, -2 * th**3 + 3 * th**2, h * (th**3 - 2 * th**2 + th), h * (th**3 - th**2))
                np.multiply(nodes[:-1], weights[0], out=between)
                for weight, part in zip(weights[1:], (nodes[1:], slopes[:-1], slopes[1:]), strict=True):
                    np.multiply(part, weight, out=scratch)
                    between += scratch
                states[:, :, r::per_step] = between.transpose(1, 2, 0)
            del nodes, slopes, between, scratch
        else:
            h = dt / substeps
            du = np.diff(u_ext[: n + 1], axis=0) / substeps
            samples = np.empty((n, 4, nb))
            for k in range(n):
                samples[k] = z
                for j in range(substeps):
                    u0 = u_ext[k] + j * du[k]
                    um = u0 + 0.5 * du[k]
                    k1 = rhs(z, u0)
                    k2 = rhs(z + (0.5 * h) * k1, um)
                    k3 = rhs(z + (0.5 * h) * k2, um)
                    k4 = rhs(z + h * k3, u0 + du[k])
                    z = z + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
            states = samples.transpose(1, 2, 0).copy()
            del samples

        return states

    states = integrate(per_step, substeps)
    gas = np.isfinite(length)
    # a batch of linear springs is checked once, as it always was (its results stay bit for bit)
    for _ in range((MAX_REFINEMENTS if np.any(gas) else 1) if automatic else 0):
        # the plan guessed the strut velocity from the shock and took the gas spring at its static
        # stiffness; check the damper slope and the spring's stiffness actually met (the gas spring
        # stiffens as (L_s / (L_s + y2))^(n + 1)) and integrate again with a finer step if needed.
        # A row that left the model's domain (diverged, or stepped past its gas column) says nothing
        # reliable about them: the step is halved for it instead.
        finite = np.all(np.isfinite(states), axis=(0, 2))
        ok = states if np.all(finite) else states[:, finite]
        vmax = np.maximum(np.max(np.abs(ok[3]), axis=-1, initial=0.0), velocity_eps)
        y_min = np.min(ok[2], axis=-1, initial=0.0)
        rate = _fastest_decay(mu[finite], c1m[finite], gain[finite], alpha[finite], vmax, velocity_eps) if ok.size else 0.0
        stiffening = _stiffening(length[finite], exponent[finite], y_min)
        oscillation = float(np.max(np.sqrt(w1s[finite] + opm[finite] * w2s[finite] * stiffening), initial=0.0))
        h = per_step / (fs * substeps)
        slack = 1.0 + 1e-9  # the plan itself may sit exactly at a limit
        if np.all(finite) and rate * h <= MAX_DECAY_STEP * slack and oscillation * h <= MAX_OSCILLATION_STEP * slack:
            break
        need = max(math.ceil(rate / (fs * MAX_DECAY_STEP)), math.ceil(oscillation / (fs * MAX_OSCILLATION_STEP)))
        if not np.all(finite):
            need = max(need, 2 * substeps if per_step == 1 else 1)
        finer = max(substeps if per_step == 1 else 1, need)
        if per_step == 1 and finer <= substeps:
            break
        per_step, substeps = 1, finer
        states = integrate(per_step, substeps)
    if not np.all(np.isfinite(states)):
        rows = np.flatnonzero(~np.all(np.isfinite(states), axis=(0, 2)))
        if np.all(gas[rows]):
            raise SimulationError(
                f"the stroke of batch row(s) {rows[:5].tolist()} reached the gas column (y2 <= -gas_length): "
                "the integration step was too coarse near it; give more substeps"
            )
        raise SimulationError("the strut simulation diverged; give more substeps")

    # outputs over the whole record, in place where a state is no longer needed:
    # x2'' = -(f2 + w2^2 y2) and x1'' = mu (f2 + w2^2 y2) - c1/m y1' - w1^2 y1 (eq. 3 with eq. 2)
    y1, v1, y2, v2 = states[:, :, :n]
    f2 = _damper_law(gain[:, None], alpha[:, None], velocity_eps)(v2)
    if np.any(gas):
        x2dd = _spring_law(w2s[:, None], length[:, None], exponent[:, None])(y2)
    else:
        x2dd = w2s[:, None] * y2
    x2dd += f2
    np.negative(x2dd, out=x2dd)
    x1dd = y1
    x1dd *= -w1s[:, None]
    v1 *= c1m[:, None]
    x1dd -= v1
    np.multiply(x2dd, mu[:, None], out=v1)
    x1dd -= v1
    np.negative(y2, out=y2)  # stroke
    np.negative(v2, out=v2)  # stroke rate
    f2 *= flat(car.M)[:, None]  # damper force

    def shaped(a: FloatArray) -> FloatArray:
        return a.reshape((*batch, n))

    return StrutResponse(
        fs=float(fs),
        x0dd=shaped(u),
        x1dd=shaped(x1dd),
        x2dd=shaped(x2dd),
        stroke=shaped(y2),
        stroke_rate=shaped(v2),
        damper_force=shaped(f2),
    )
