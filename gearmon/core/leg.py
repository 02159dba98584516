"""A landing-gear leg as it is in service, for the coupled world: unsprung mass, unilateral tire and oleo.

The quarter-car of :mod:`gearmon.core.strut` strokes about the static position with a prescribed
shock at the tire. Here the leg is absolute, as on the airframe: its stroke ``s`` is measured from
full extension (``s >= 0`` compresses), its upper end is the airframe's attachment point, whose
height ``h_a(t)`` above the runway the rigid-body simulation gives, and its lower end is the
unsprung mass ``m`` on its tire, at height ``y`` (the undeformed tire's bottom; the runway is
``y = 0``); at full extension the tire's bottom is at the attachment's height (the attachment
point is where the JSBSim model had the wheel's contact), so ``s = y - h_a``:

    m y'' = F_tire - F_strut - m g
    F_tire = max(0, k1 d + c1 d')  where the tire is deflected, d = -y > 0, else 0  (unilateral)
    F_strut = F_spring(s) + F_damper(s') + F_friction(s') + F_stops(s, s')

and ``F_strut`` acts upward on the airframe at the attachment point. ``F_spring`` is the gas spring
compressed polytropically from its charge at full extension, ``P0 A (V0 / (V0 - A s))^n``, or a
linear spring ``F_pre + k2 s`` (preload ``F_pre``, default 0), scaled by the stiffness fraction at
every stroke; the damper is eq. (5)'s power law, ``a2 |s'|^alpha sgn s'``, with a rebound
coefficient ``rebound x a2`` when the strut extends (``s' < 0``); the seal friction is Coulomb,
``F_c tanh(s' / FRICTION_VELOCITY)`` (regularised so the integration stays smooth); the stops are
stiff, damped and one-sided, at full extension (the strut hangs topped out against its preload in
the air) and at full compression (bottoming). Nothing here knows the airframe: the attachment's
motion is an input, the strut force an output.

:func:`advance` integrates a set of legs over one coupling step ``dt`` with ``substeps`` classical
RK4 steps, the attachment's height following ``h + v t + a t^2 / 2`` over the step, and returns the
step's mean strut and tire forces (the impulse the airframe receives, so that momentum passes
exactly between the two sides) and the energy each dissipative element took.

Units: SI throughout (m, m/s, kg, N, J).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from gearmon.core.errors import ParameterError
from gearmon.core.units import STANDARD_GRAVITY

__all__ = [
    "FRICTION_VELOCITY",
    "STOP_DAMPING_RATIO",
    "STOP_STIFFNESS_FACTOR",
    "Leg",
    "LegState",
    "StepResult",
    "advance",
    "hanging",
    "substeps_for",
]

#: Velocity scale of the regularised Coulomb friction: ``F_c tanh(v / FRICTION_VELOCITY)``. [m/s]
FRICTION_VELOCITY = 0.01
#: The stops' stiffness as a multiple of the tire's: stiff against every other element. [-]
STOP_STIFFNESS_FACTOR = 10.0
#: The stops' damping ratio on the unsprung mass (no ringing at the stop). [-]
STOP_DAMPING_RATIO = 0.7
#: A leg hangs rigidly from its attachment (no integration) while its tire is this far clear of the
#: runway and its stop's transient has died out to ``HANG_TOLERANCE`` (position [m]; velocity:
#: per coupling step). [m]
HANG_CLEARANCE = 0.02
HANG_TOLERANCE = 1e-5
#: Largest RK4 substep on the fastest leg mode (omega h <= this; RK4's error per step ~ (omega h)^5 / 120). [-]
MAX_OMEGA_STEP = 0.3


@dataclass(frozen=True)
class Leg:
    """One leg's parameters, absolute (strokes from full extension).

    Parameters
    ----------
    name : str
        The strut's name. [-]
    m : float
        Unsprung mass. [kg]
    k1 : float
        Tire stiffness. [N/m]
    c1 : float
        Tire damping coefficient. [N s/m]
    a2 : float
        Damper coefficient in compression, health included. [N (s/m)^alpha]
    alpha : float
        Damper exponent. [-]
    stroke_max : float
        Full stroke: the bottom stop is beyond it. [m]
    gas_force0 : float
        Gas spring: force at full extension, ``P0 A`` (NaN: linear spring). [N]
    gas_length0 : float
        Gas spring: gas column at full extension, ``V0 / A``. [m]
    gas_exponent : float
        Gas spring: polytropic exponent ``n``. [-]
    k2 : float
        Linear spring rate (ignored for a gas spring). [N/m]
    preload : float
        Linear spring force at full extension. [N]
    stiffness : float
        Spring force relative to nominal at every stroke (a low gas charge). [-]
    rebound : float
        Damper coefficient in extension relative to compression. [-]
    friction : float
        Coulomb seal friction force. [N]
    """

    name: str
    m: float
    k1: float
    c1: float
    a2: float
    alpha: float
    stroke_max: float
    gas_force0: float = math.nan
    gas_length0: float = math.nan
    gas_exponent: float = math.nan
    k2: float = 0.0
    preload: float = 0.0
    stiffness: float = 1.0
    rebound: float = 1.0
    friction: float = 0.0
    k_stop: float = field(init=False)
    c_stop: float = field(init=False)
    spring0: float = field(init=False)  # the spring's force at full extension, the preload [N]

    def __post_init__(self) -> None:
        for key in ("m", "k1", "stroke_max", "stiffness", "rebound"):
            value = getattr(self, key)
            if not (math.isfinite(value) and value > 0):
                raise ParameterError(f"leg {self.name}: {key} must be finite and > 0, got {value!r}")
        for key in ("c1", "a2", "friction", "preload", "k2"):
            value = getattr(self, key)
            if not (math.isfinite(value) and value >= 0):
                raise ParameterError(f"leg {self.name}: {key} must be finite and >= 0, got {value!r}")
        if self.is_gas and not (self.gas_length0 > self.stroke_max and self.gas_exponent >= 1.0):
            raise ParameterError(
                f"leg {self.name}: the gas column {self.gas_length0!r} m must exceed the stroke {self.stroke_max} m"
            )
        k_stop = STOP_STIFFNESS_FACTOR * self.k1
        object.__setattr__(self, "k_stop", k_stop)
        object.__setattr__(self, "c_stop", 2.0 * STOP_DAMPING_RATIO * math.sqrt(k_stop * self.m))
        object.__setattr__(self, "spring0", self.spring(0.0))

    @property
    def is_gas(self) -> bool:
        """True for a gas spring."""
        return math.isfinite(self.gas_force0)

    def spring(self, s: float) -> float:
        """Spring force at stroke ``s`` (clamped to [0, stroke_max]: the stops take over beyond). [N]"""
        s = min(max(s, 0.0), self.stroke_max)
        if self.is_gas:
            return self.stiffness * self.gas_force0 * (self.gas_length0 / (self.gas_length0 - s)) ** self.gas_exponent
        return self.stiffness * (self.preload + self.k2 * s)

    def spring_energy(self, s: float) -> float:
        """Energy stored in the spring from full extension to stroke ``s``; beyond [0, stroke_max]
        the force is held at its end value (:meth:`spring`), so the energy continues linearly. [J]"""
        if s < 0.0:
            return self.spring(0.0) * s
        if s > self.stroke_max:
            return self._spring_energy(self.stroke_max) + self.spring(self.stroke_max) * (s - self.stroke_max)
        return self._spring_energy(s)

    def _spring_energy(self, s: float) -> float:
        if self.is_gas:
            n, length = self.gas_exponent, self.gas_length0
            f0 = self.stiffness * self.gas_force0
            if n == 1.0:
                return -f0 * length * math.log((length - s) / length)
            return f0 * length / (n - 1.0) * ((length / (length - s)) ** (n - 1.0) - 1.0)
        return self.stiffness * (self.preload * s + 0.5 * self.k2 * s * s)

    def damper(self, v: float) -> float:
        """Damper force at stroke velocity ``v`` (compression positive). [N]"""
        a = self.a2 if v >= 0.0 else self.a2 * self.rebound
        return math.copysign(a * abs(v) ** self.alpha, v)

    def stops(self, s: float, v: float) -> float:
        """Force of the top (``s < 0``) and bottom (``s > stroke_max``) stops, one-sided. [N]"""
        if s < 0.0:
            return min(0.0, self.k_stop * s + self.c_stop * v)
        if s > self.stroke_max:
            return max(0.0, self.k_stop * (s - self.stroke_max) + self.c_stop * v)
        return 0.0

    def stop_energy(self, s: float) -> float:
        """Elastic energy in a stop at stroke ``s``. [J]"""
        over = -s if s < 0.0 else max(s - self.stroke_max, 0.0)
        return 0.5 * self.k_stop * over * over

    def tire(self, y: float, ydot: float) -> float:
        """Tire force on the unsprung mass, upward, ``>= 0`` (unilateral). [N]"""
        if y >= 0.0:
            return 0.0
        return max(0.0, -self.k1 * y - self.c1 * ydot)

    def omega_max(self) -> float:
        """Fastest mode of the unsprung mass: on its stops. [rad/s]"""
        return math.sqrt((self.k_stop + self.k1) / self.m)


@dataclass
class LegState:
    """The state of one leg and its running energy account.

    Attributes
    ----------
    y, ydot : float
        Height of the unsprung mass (the undeformed tire's bottom above the runway) and its rate. [m], [m/s]
    damper_work, friction_work, tire_work, stop_work : float
        Energy dissipated so far by the damper, the seal friction, the tire's damping and the
        stops' damping. [J]
    hanging : bool
        Topped out in the air, moving with the attachment (:func:`advance`). [-]
    """

    y: float
    ydot: float
    hanging: bool = False
    damper_work: float = 0.0
    friction_work: float = 0.0
    tire_work: float = 0.0
    stop_work: float = 0.0


@dataclass(frozen=True)
class StepResult:
    """One coupling step of one leg: the forces the airframe receives, averaged over the step.

    Attributes
    ----------
    strut_force : float
        Mean strut force, upward on the airframe. [N]
    tire_force : float
        Mean tire force, upward on the unsprung mass. [N]
    stroke, stroke_rate : float
        At the end of the step. [m], [m/s]
    acceleration : float
        Specific force of the unsprung mass at the end of the step, ``(F_tire - F_strut) / m``, up. [m/s^2]
    strut_force_end, tire_force_end : float
        At the end of the step. [N]
    """

    strut_force: float
    tire_force: float
    stroke: float
    stroke_rate: float
    acceleration: float
    strut_force_end: float
    tire_force_end: float


def substeps_for(legs: Sequence[Leg], dt: float) -> int:
    """RK4 substeps per coupling step ``dt`` [s] so that omega h <= ``MAX_OMEGA_STEP`` on every leg. [-]"""
    fastest = max((leg.omega_max() for leg in legs), default=0.0)
    return max(1, math.ceil(fastest * dt / MAX_OMEGA_STEP))


def _forces(leg: Leg, s: float, sdot: float, y: float, ydot: float) -> tuple[float, float, float, float, float]:
    """(strut force, tire force, damper force, friction force, stop force) at one instant. [N]"""
    damper = leg.damper(sdot)
    friction = leg.friction * math.tanh(sdot / FRICTION_VELOCITY) if leg.friction else 0.0
    stop = leg.stops(s, sdot)
    strut = leg.spring(s) + damper + friction + stop
    return strut, leg.tire(y, ydot), damper, friction, stop


def advance(
    legs: Sequence[Leg],
    states: Sequence[LegState],
    h: Sequence[float],
    v: Sequence[float],
    a: Sequence[float],
    dt: float,
    substeps: int | Sequence[int],
) -> list[StepResult]:
    """Integrate every leg over one coupling step; update ``states`` in place.

    Parameters
    ----------
    legs : sequence of Leg
        The legs.
    states : sequence of LegState
        Their states at the step's start (updated to its end).
    h, v, a : sequence of float
        Each attachment point's height above the runway, vertical velocity (up) and vertical
        acceleration (up) at the step's start; over the step the point follows ``h + v t + a t^2 / 2``.
        [m], [m/s], [m/s^2]
    dt : float
        The coupling step. [s]
    substeps : int or sequence of int
        RK4 steps per coupling step, one count for all legs or one per leg (:func:`substeps_for`). [-]

    Returns
    -------
    list of StepResult
        Per leg, the step's mean forces (RK4's stage weights: the same quadrature as the state) and
        the end state.
    """
    counts = [substeps] * len(legs) if isinstance(substeps, int) else list(substeps)
    return [
        _advance_leg(leg, st, h0, v0, a0, dt, n) for leg, st, h0, v0, a0, n in zip(legs, states, h, v, a, counts, strict=True)
    ]


def _stage_function(leg: Leg, h0: float, v0: float, a0: float) -> Callable[[float, float, float], tuple[float, ...]]:
    """The leg's right-hand side with the attachment at ``h0 + v0 t + a0 t^2 / 2``: at (y, y', t) it
    gives (y'', strut force, tire force, damper, friction, stop and tire-damping powers). The forces of
    :meth:`Leg.spring`, :meth:`Leg.damper`, :meth:`Leg.stops` and :meth:`Leg.tire`, inlined: this is the hot loop."""
    g, m = STANDARD_GRAVITY, leg.m
    c1, k1t, a2, alpha, rebound, fr = leg.c1, leg.k1, leg.a2, leg.alpha, leg.rebound, leg.friction
    k_stop, c_stop, s_max, stiff = leg.k_stop, leg.c_stop, leg.stroke_max, leg.stiffness
    gas, f0, l0, n_gas, pre, k2 = leg.is_gas, leg.gas_force0, leg.gas_length0, leg.gas_exponent, leg.preload, leg.k2
    tanh = math.tanh

    def stage(yy: float, vv: float, t: float) -> tuple[float, ...]:
        sdot = vv - v0 - a0 * t
        s = yy - h0 - v0 * t - 0.5 * a0 * t * t
        sc = 0.0 if s < 0.0 else (s_max if s > s_max else s)
        spring = stiff * f0 * (l0 / (l0 - sc)) ** n_gas if gas else stiff * (pre + k2 * sc)
        coeff = a2 if sdot >= 0.0 else a2 * rebound
        damper = coeff * sdot**alpha if sdot >= 0.0 else -coeff * (-sdot) ** alpha
        fric = fr * tanh(sdot / FRICTION_VELOCITY) if fr else 0.0
        if s < 0.0:
            stop = k_stop * s + c_stop * sdot
            stop = stop if stop < 0.0 else 0.0
        elif s > s_max:
            stop = k_stop * (s - s_max) + c_stop * sdot
            stop = stop if stop > 0.0 else 0.0
        else:
            stop = 0.0
        strut = spring + damper + fric + stop
        tire = -k1t * yy - c1 * vv if yy < 0.0 else 0.0
        if tire <= 0.0:
            return -strut / m - g, strut, 0.0, damper * sdot, fric * sdot, stop * sdot, 0.0
        return (tire - strut) / m - g, strut, tire, damper * sdot, fric * sdot, stop * sdot, c1 * vv * vv

    return stage


def _advance_leg(leg: Leg, st: LegState, h0: float, v0: float, a0: float, dt: float, substeps: int) -> StepResult:
    """One leg over one coupling step (see :func:`advance`)."""
    g, m = STANDARD_GRAVITY, leg.m
    h1, v1 = h0 + v0 * dt + 0.5 * a0 * dt * dt, v0 + a0 * dt
    # the top stop's deflection while the leg hangs: it holds the preload, the weight and the inertia
    over = (leg.spring0 + m * (g + a0)) / leg.k_stop
    clear = h1 - over > HANG_CLEARANCE + 2.0 * abs(v1) * dt
    if st.hanging and clear:
        # topped out in the air, the stop's transient over: the unsprung mass moves with the
        # attachment (the stop's deflection held), and the strut carries its weight and inertia
        st.y, st.ydot = h1 - over, v1
        force = -m * (g + a0)
        return StepResult(force, 0.0, -over, 0.0, g + a0, force, 0.0)
    if st.hanging:  # the tire is about to reach the runway: integrate from the hanging state now
        st.y, st.ydot, st.hanging = h0 - over, v0, False
    stage = _stage_function(leg, h0, v0, a0)
    dh = dt / substeps
    y, yd = st.y, st.ydot
    sums = [0.0] * 6  # strut, tire, damper, friction, stop, tire damping
    for k in range(substeps):
        t0 = k * dh
        # classical RK4 on (y, y'), the attachment at each stage's own time
        r1 = stage(y, yd, t0)
        v2 = yd + 0.5 * dh * r1[0]
        r2 = stage(y + 0.5 * dh * yd, v2, t0 + 0.5 * dh)
        v3 = yd + 0.5 * dh * r2[0]
        r3 = stage(y + 0.5 * dh * v2, v3, t0 + 0.5 * dh)
        v4 = yd + dh * r3[0]
        r4 = stage(y + dh * v3, v4, t0 + dh)
        y += dh * (yd + 2.0 * v2 + 2.0 * v3 + v4) / 6.0
        yd += dh * (r1[0] + 2.0 * r2[0] + 2.0 * r3[0] + r4[0]) / 6.0
        for j in range(6):
            sums[j] += (r1[j + 1] + 2.0 * r2[j + 1] + 2.0 * r3[j + 1] + r4[j + 1]) / 6.0
    st.y, st.ydot = y, yd
    st.hanging = clear and abs(y - h1 + over) < HANG_TOLERANCE and abs(yd - v1) < HANG_TOLERANCE / dt
    st.damper_work += sums[2] * dh
    st.friction_work += sums[3] * dh
    st.stop_work += sums[4] * dh
    st.tire_work += sums[5] * dh
    s, sdot = y - h1, yd - v1
    strut, tire, *_ = _forces(leg, s, sdot, y, yd)
    return StepResult(
        strut_force=sums[0] / substeps,
        tire_force=sums[1] / substeps,
        stroke=s,
        stroke_rate=sdot,
        acceleration=(tire - strut) / m,
        strut_force_end=strut,
        tire_force_end=tire,
    )


def hanging(leg: Leg, h: float, g: float = STANDARD_GRAVITY) -> LegState:
    """The leg topped out in the air below an attachment at height ``h`` [m], at rest: the stop
    holds the preload and the unsprung weight. [-]"""
    over = (leg.spring(0.0) + leg.m * g) / leg.k_stop  # the top stop's deflection
    return LegState(y=h - over, ydot=0.0, hanging=True)
