"""The quarter-car's time-domain path: eq. (3) integrated by vectorised fourth-order Runge-Kutta.

:func:`simulate` integrates a batch of struts (any damper exponent, linear and gas springs mixed)
from rest under the shock acceleration at the tire, on the input's sample grid: it plans the step
from the fastest oscillation and decay (:func:`_step_plan`), spans several samples per step for a
smooth input (cubic-Hermite states between) or several steps per sample for a stiff strut, checks
the damper slope and gas stiffness actually met and re-integrates finer when the plan fell short.
Results are :class:`StrutResponse` time histories: accelerations [m/s^2], stroke [m], stroke rate
[m/s], damper force [N], at the input's rate [Hz].
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, SignalError, SimulationError
from gearmon.core.strut_adaptive import RTOL as ADAPTIVE_RTOL
from gearmon.core.strut_adaptive import bending, integrate_adaptive

if TYPE_CHECKING:
    from gearmon.core.strut import QuarterCar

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
#: The adaptive path (``method="adaptive"``) gains by stepping freely where the input is linear; an
#: input bending at more than this fraction of its samples (noise) is integrated by the RK4 plan. [-]
ROUGH_FRACTION = 0.25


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
    energy = _high_energy(u, fs)
    m = 1
    while 2 * m <= MAX_SAMPLES_PER_STEP and 2 * m * dt <= h_max and u.shape[-1] > 4 * m:
        if energy(fs / (8 * m)) > SMOOTH_INPUT_ENERGY:
            break
        m *= 2
    return m, 1


def _high_energy(u: FloatArray, fs: float) -> Callable[[float], float]:
    """The fraction of the input's energy (all rows) above a frequency [Hz], as a function of it. [-]"""
    energy = np.sum(np.abs(np.fft.rfft(u - u.mean(axis=-1, keepdims=True), axis=-1)) ** 2, axis=0)
    freqs = np.fft.rfftfreq(u.shape[-1], 1.0 / fs)
    total = float(energy.sum())
    return lambda f: float(energy[freqs > f].sum()) / total if total > 0 else 0.0


def simulate(
    car: QuarterCar,
    x0dd: ArrayLike,
    fs: float,
    *,
    velocity_eps: float = DEFAULT_VELOCITY_EPS,
    substeps: int | None = None,
    method: str = "adaptive",
    rtol: float = ADAPTIVE_RTOL,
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
        Fixed-step RK4 (``method="rk4"`` implied) with this many steps per sample interval (input
        linearly interpolated inside it).
    method : str
        ``"adaptive"`` (default): the Dormand-Prince 5(4) pair with its step under error control
        and dense output on the sample grid (:func:`gearmon.core.strut_adaptive.integrate_adaptive`),
        within about 1e-5 of the peaks of ``"rk4"``, several times faster on a landing. An input
        bending at most samples (:func:`_rough`: noise, which the adaptive step would follow kink
        by kink, or a shock filling a short record) goes the ``"rk4"`` way.
        ``"rk4"``: classical RK4, the reference.
    rtol : float
        The adaptive path's error allowed per step, relative to each state's scale (default
        :data:`gearmon.core.strut_adaptive.RTOL`: the outputs within about 1e-5 of their peaks). [-] Without ``substeps``
        :func:`_step_plan` picks its step: the longest that keeps the fastest oscillation at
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
    Both methods advance the state ``(y1, y1', y2, y2')`` of eq. (3) for the whole batch by each
    numpy operation (the cost is per step, nearly independent of the batch size). With
    ``alpha = 1`` and linear springs they integrate the linear model of eq. (14);
    :func:`frequency_response` is the exact path the tests compare with. A gas spring replaces
    ``w2^2 y2`` by ``-F(y2)/M`` (:meth:`QuarterCar.spring_force` of ``-stroke``).
    """
    u = _checked_shock(x0dd, fs, velocity_eps)
    if method not in ("adaptive", "rk4") or not 0 < rtol < 1e-2:
        raise ParameterError(f"method must be 'adaptive' or 'rk4' and rtol in (0, 0.01), got {method!r}, {rtol!r}")
    batch = np.broadcast_shapes(car.shape, u.shape[:-1])
    n = u.shape[-1]
    u = np.broadcast_to(u, (*batch, n)).reshape(-1, n)
    b = _flat_batch(car, batch, u.shape[0])
    rhs = _rhs(b, velocity_eps)
    if method == "adaptive" and substeps is None and not _rough(u):
        states = _adaptive(rhs, u, fs, b, velocity_eps, rtol)
    else:
        states = _rk4(rhs, u, fs, b, substeps, velocity_eps)
    return _response(states, u, fs, b, batch, velocity_eps)


def _rk4(
    rhs: Callable[[FloatArray, FloatArray], FloatArray], u: FloatArray, fs: float, b: _Batch, substeps: int | None, eps: float
) -> FloatArray:
    """States[c, b, k] by the fixed-step RK4: ``substeps`` per sample, or the automatic plan
    (:func:`_step_plan`, refined by :func:`_refined`) without them."""
    automatic = substeps is None
    if substeps is None:
        per_step, substeps = _step_plan(fs, u, b.mu, b.w1s, b.w2s, b.c1m, b.gain, b.alpha, eps)
    else:
        per_step = 1
    if substeps < 1:
        raise ParameterError(f"substeps must be at least 1, got {substeps!r}")
    states = _integrate(rhs, u, fs, per_step, substeps)
    if automatic:
        states = _refined(states, rhs, u, fs, b, per_step, substeps, eps)
    _check_finite(states, b.length)
    return states


def _rough(u: FloatArray) -> bool:
    """Whether the input bends (:func:`gearmon.core.strut_adaptive.bending`) at more than
    ``ROUGH_FRACTION`` of its samples: noise, or a shock filling the record."""
    return float(np.mean(bending(u))) > ROUGH_FRACTION


def _adaptive(
    rhs: Callable[[FloatArray, FloatArray], FloatArray], u: FloatArray, fs: float, b: _Batch, eps: float, rtol: float
) -> FloatArray:
    """States[c, b, k] by :func:`gearmon.core.strut_adaptive.integrate_adaptive`: each component's
    scale from the shock's peak velocity ``V`` [m/s] and acceleration ``A`` [m/s^2] (the strut's
    ``V / omega2`` and ``V``; the tire's ``A / omega1^2`` and ``A / omega1``, at most ``V``: the gear
    acceleration ``x1''``, of the shock's order, is the small difference of the tire's and the
    strut's forces, so the tire's deflection must be held that finely), the first step and the
    span over a bending input from the RK4 plan (:func:`_step_plan`)."""
    dt = 1.0 / fs
    velocity = np.maximum(np.max(np.abs(np.cumsum(u, axis=-1)), axis=-1) * dt, eps)
    w1 = np.sqrt(b.w1s)
    tire = np.minimum(np.max(np.abs(u), axis=-1) / w1, velocity)  # the gear's acceleration is the shock's order
    scale = np.vstack([tire / w1, tire, velocity / np.sqrt(b.w2s), velocity])
    per_step, substeps = _step_plan(fs, u, b.mu, b.w1s, b.w2s, b.c1m, b.gain, b.alpha, eps)
    return integrate_adaptive(rhs, u, fs, scale, per_step * dt / substeps, np.isfinite(b.length), max(per_step, 2), rtol)


def _response(states: FloatArray, u: FloatArray, fs: float, b: _Batch, batch: tuple[int, ...], eps: float) -> StrutResponse:
    """The :class:`StrutResponse` of shape ``batch + (n,)`` from the states (which it overwrites)."""
    n = u.shape[-1]
    x1dd, x2dd, stroke, stroke_rate, damper_force = _outputs(states, n, b, eps)
    shape = (*batch, n)
    return StrutResponse(
        fs=float(fs),
        x0dd=u.reshape(shape),
        x1dd=x1dd.reshape(shape),
        x2dd=x2dd.reshape(shape),
        stroke=stroke.reshape(shape),
        stroke_rate=stroke_rate.reshape(shape),
        damper_force=damper_force.reshape(shape),
    )


def _checked_shock(x0dd: ArrayLike, fs: float, velocity_eps: float) -> FloatArray:
    """The shock input as a float array, or the error that says why :func:`simulate` cannot use it. [m/s^2]"""
    u = np.asarray(x0dd, dtype=float)
    if u.ndim == 0 or u.shape[-1] < 2:
        raise SignalError("the shock input needs at least 2 samples")
    if not np.all(np.isfinite(u)):
        raise SignalError("the shock input holds NaN or infinite values")
    if not (np.isfinite(fs) and fs > 0):
        raise ParameterError(f"sampling rate must be positive Hz, got {fs!r}")
    if not velocity_eps > 0:
        raise ParameterError(f"velocity_eps must be positive m/s, got {velocity_eps!r}")
    return u


@dataclass(frozen=True)
class _Batch:
    """The batch's parameters flattened to one entry per case (contiguous float arrays).

    ``mu`` and ``opm = 1 + mu`` [-]; ``w1s``, ``w2s``: ``omega1^2``, ``omega2^2`` [1/s^2]; ``c1m``:
    ``c1/m`` [1/s]; ``gain``: ``a2/M`` [(m/s^2) (s/m)^alpha]; ``alpha`` [-]; ``length``,
    ``exponent``: the gas spring's column [m] and exponent [-]; ``M``: the sprung mass [kg].
    """

    mu: FloatArray
    opm: FloatArray
    w1s: FloatArray
    w2s: FloatArray
    c1m: FloatArray
    gain: FloatArray
    alpha: FloatArray
    length: FloatArray
    exponent: FloatArray
    M: FloatArray


def _flat_batch(car: QuarterCar, batch: tuple[int, ...], nb: int) -> _Batch:
    """``car``'s parameters broadcast to ``batch`` and flattened to ``nb`` cases."""

    def flat(v: ArrayLike) -> FloatArray:
        return np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), batch).reshape(nb), dtype=float)

    mu, w1s, w2s = flat(car.mu), flat(car.omega1**2), flat(car.omega2**2)
    c1m = flat(np.asarray(car.c1, dtype=float) / np.asarray(car.m, dtype=float))
    gain = flat(np.asarray(car.a2, dtype=float) / np.asarray(car.M, dtype=float))
    alpha = flat(car.alpha)
    length, exponent = flat(car.gas_length), flat(car.gas_exponent)
    return _Batch(mu, 1.0 + mu, w1s, w2s, c1m, gain, alpha, length, exponent, flat(car.M))


def _rhs(b: _Batch, velocity_eps: float) -> Callable[[FloatArray, FloatArray], FloatArray]:
    """Eq. (3)'s right-hand side ``rhs(z, u)`` for the state ``z = (y1, y1', y2, y2')`` of every case
    (rows: components) under the shock acceleration ``u`` [m/s^2], elementwise over the batch."""
    mu, w1s, c1m, opm = b.mu, b.w1s, b.c1m, b.opm
    damper = _damper_law(b.gain, b.alpha, velocity_eps)
    spring = _spring_law(b.w2s, b.length, b.exponent)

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

    return rhs


def _integrate(
    rhs: Callable[[FloatArray, FloatArray], FloatArray], u: FloatArray, fs: float, per_step: int, substeps: int
) -> FloatArray:
    """RK4 over the record; returns states[c, b, k] (component, case, sample)."""
    n, nb = u.shape[-1], u.shape[0]
    dt = 1.0 / fs
    steps = -(-(n - 1) // per_step)  # RK4 steps of per_step samples covering samples 0 .. n - 1
    pad = steps * per_step + 2 - n
    u_ext = np.concatenate([u, np.repeat(u[:, -1:], pad, axis=1)], axis=1).T.copy()  # (steps * m + 2, nb)
    z = np.zeros((4, nb))
    if per_step > 1:
        return _integrate_long_steps(rhs, u_ext, z, steps, per_step, dt)
    return _integrate_substeps(rhs, u_ext, z, n, substeps, dt)


def _integrate_long_steps(
    rhs: Callable[[FloatArray, FloatArray], FloatArray], u_ext: FloatArray, z: FloatArray, steps: int, per_step: int, dt: float
) -> FloatArray:
    """:func:`_integrate` with one RK4 step over ``per_step`` samples of the padded input ``u_ext``.

    The step's midpoint input is the middle sample, and the states between the step's ends are
    cubic-Hermite interpolated from the end states and slopes. Returns states[c, b, k].
    """
    nb = z.shape[1]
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
    return states


def _integrate_substeps(
    rhs: Callable[[FloatArray, FloatArray], FloatArray], u_ext: FloatArray, z: FloatArray, n: int, substeps: int, dt: float
) -> FloatArray:
    """:func:`_integrate` with ``substeps`` RK4 steps per sample interval, the input linearly
    interpolated inside it. Returns states[c, b, k]."""
    nb = z.shape[1]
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


def _refined(
    states: FloatArray,
    rhs: Callable[[FloatArray, FloatArray], FloatArray],
    u: FloatArray,
    fs: float,
    b: _Batch,
    per_step: int,
    substeps: int,
    velocity_eps: float,
) -> FloatArray:
    """The automatic plan's states, integrated again finer while the run met a steeper damper or a
    stiffer gas spring than the plan assumed (at most ``MAX_REFINEMENTS`` times with a gas spring,
    once without). Returns states[c, b, k]."""
    mu, w1s, w2s, c1m, gain, alpha, opm = b.mu, b.w1s, b.w2s, b.c1m, b.gain, b.alpha, b.opm
    length, exponent = b.length, b.exponent
    gas = np.isfinite(length)
    # a batch of linear springs is checked once, as it always was (its results stay bit for bit)
    for _ in range(MAX_REFINEMENTS if np.any(gas) else 1):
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
        states = _integrate(rhs, u, fs, per_step, substeps)
    return states


def _check_finite(states: FloatArray, length: FloatArray) -> None:
    """Raise :class:`SimulationError` when a case diverged or its stroke reached its gas column."""
    gas = np.isfinite(length)
    if not np.all(np.isfinite(states)):
        rows = np.flatnonzero(~np.all(np.isfinite(states), axis=(0, 2)))
        if np.all(gas[rows]):
            raise SimulationError(
                f"the stroke of batch row(s) {rows[:5].tolist()} reached the gas column (y2 <= -gas_length): "
                "the integration step was too coarse near it; give more substeps"
            )
        raise SimulationError("the strut simulation diverged; give more substeps")


def _outputs(
    states: FloatArray, n: int, b: _Batch, velocity_eps: float
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """Gear and fuselage accelerations, stroke, stroke rate and damper force from the states (which
    it overwrites). [m/s^2], [m/s^2], [m], [m/s], [N]"""
    gain, alpha, mu, w1s, w2s, c1m = b.gain, b.alpha, b.mu, b.w1s, b.w2s, b.c1m
    length, exponent = b.length, b.exponent
    gas = np.isfinite(length)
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
    f2 *= b.M[:, None]  # damper force
    return x1dd, x2dd, y2, v2, f2
