"""The quarter-car's default time-domain path: eq. (3) by an adaptive Dormand-Prince 5(4) pair.

:func:`integrate_adaptive` advances a whole batch of struts (every numpy operation over all of them)
with one step size that the embedded error estimate controls, the fifth-order solution carried on,
and writes the states on the input's sample grid from the pair's quartic dense output (Shampine
1986). A landing is stiff only while the stroke is fast (the damper's slope over the unsprung mass)
and smooth elsewhere, so the step grows to several sample intervals outside the impact: the cost
is a few thousand steps for a 15 s record at 1 kHz where the fixed-step RK4 of
:mod:`gearmon.core.strut_simulation` (kept as ``method="rk4"``, the reference the tests compare
with) needs one or more per sample. No compiled dependency and no ``scipy.integrate`` (whose
import alone costs half a second of CPU): the loop's cost is per step, the batch rides along.

The input between samples is linear, as the fixed-step path's.

References
----------
J. R. Dormand, P. J. Prince, *A family of embedded Runge-Kutta formulae*, J. Comput. Appl. Math.
6 (1980) 19-26. L. F. Shampine, *Some practical Runge-Kutta formulas*, Math. Comp. 46 (1986) 135-150
(the dense output).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import SimulationError

#: Relative error allowed per step, against the component's scale (:func:`integrate_adaptive`);
#: the outputs then follow the fixed-step RK4 within about 1e-5 of their peaks. [-]
RTOL = 3e-8
#: Step-size controller: safety factor and the bounds of one change. [-]
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
#: A step shorter than this fraction of the sample interval means the model left its domain. [-]
MIN_STEP = 1e-9

# the Dormand-Prince 5(4) tableau, the error weights (fifth less fourth order) and the dense output
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
_A = (
    np.array([1 / 5]),
    np.array([3 / 40, 9 / 40]),
    np.array([44 / 45, -56 / 15, 32 / 9]),
    np.array([19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729]),
    np.array([9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]),
)
_B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
_P = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)


def integrate_adaptive(
    rhs: Callable[[FloatArray, FloatArray], FloatArray],
    u: FloatArray,
    fs: float,
    scale: FloatArray,
    h0: float,
    gas: FloatArray,
    span: int,
    rtol: float = RTOL,
) -> FloatArray:
    """Eq. (3) from rest over the record; returns states[c, b, k] (component, case, sample).

    Parameters
    ----------
    rhs : callable
        ``rhs(z, u)``: the state derivative for states ``z`` of shape ``(4, nb)`` under the shock
        acceleration ``u`` of shape ``(nb,)`` (:func:`gearmon.core.strut_simulation._rhs`).
    u : numpy.ndarray, shape ``(nb, n)``
        Shock acceleration samples at ``k / fs``. [m/s^2]
    fs, h0 : float
        The samples' rate [Hz]; the first step [s].
    scale : numpy.ndarray, shape ``(4, nb)``
        Each state component's magnitude (deflections [m], velocities [m/s]).
    gas : numpy.ndarray of bool, shape ``(nb,)``
        Which cases have a gas spring (for the error message).
    span : int
        A step from, or into, a stretch where the input is not linear spans at most this many
        sample intervals (its stages then see the input every ``span / 2`` samples at most); over
        a stretch where every case's input is linear within ``RTOL`` of its peak (before the
        contact, after the shock) the step is free.
    rtol : float
        The error allowed per step, relative to ``max(scale, |z|)`` per component. [-]

    Raises
    ------
    SimulationError
        When the step must shrink below ``MIN_STEP`` of the sample interval: a stroke stepped past
        its gas column, or the model diverged.
    """
    nb, n = u.shape
    dt = 1.0 / fs
    t_end = (n - 1) * dt
    u_t = np.ascontiguousarray(u.T)
    du_t = np.diff(u_t, axis=0)
    atol = rtol * scale.reshape(-1)
    next_bend = _next_bend(u)

    def f(t: float, y: FloatArray) -> FloatArray:
        x = t * fs
        k = min(int(x), n - 2)
        return rhs(y.reshape(4, nb), u_t[k] + (x - k) * du_t[k]).reshape(-1)

    out = np.empty((4 * nb, n))
    y = np.zeros(4 * nb)
    out[:, 0] = y
    ks = np.empty((7, 4 * nb))
    ks[0] = f(0.0, y)
    t, h, done = 0.0, min(h0, span * dt, t_end), 1
    while done < n:
        y_new, err = _step(f, t, y, h, ks)
        with np.errstate(invalid="ignore", over="ignore"):
            norm = float(np.max(np.abs(err) / (atol + rtol * np.maximum(np.abs(y), np.abs(y_new)))))
        if not norm <= 1.0:  # NaN too: the step left the model's domain
            h *= MIN_FACTOR if not math.isfinite(norm) else max(MIN_FACTOR, SAFETY * norm**-0.2)
            if h < MIN_STEP * dt:
                _fail(gas, y)
            continue
        t_new = t + h if t + h < t_end - 1e-12 * dt else t_end
        last = n if t_new >= t_end else min(int(t_new * fs) + 1, n)
        if last > done:
            x = (np.arange(done, last) * dt - t) / h
            q = ks.T @ _P  # (4 nb, 4)
            out[:, done:last] = y[:, None] + h * (q @ np.vstack([x, x * x, x**3, x**4]))
            done = last
        t, y = t_new, y_new
        ks[0] = ks[6]
        cap = max(span * dt, next_bend[min(int(t * fs), n - 1)] * dt - t)
        h = min(h * (MAX_FACTOR if norm == 0 else min(MAX_FACTOR, SAFETY * norm**-0.2)), cap, max(t_end - t, 0.0) or h)
    return out.reshape(4, nb, n)


def bending(u: FloatArray) -> NDArray[np.bool_]:
    """Per sample, whether the input of some case bends there (its second difference beyond
    ``RTOL`` of its peak); the last sample counts as a bend. Shape ``(n,)``."""
    n = u.shape[1]
    peak = np.max(np.abs(u), axis=-1, keepdims=True)
    bend = np.zeros(n, dtype=bool)
    bend[-1] = True
    bend[1:-1] = np.any(np.abs(u[:, 2:] - 2.0 * u[:, 1:-1] + u[:, :-2]) > RTOL * peak, axis=0)
    return bend


def _next_bend(u: FloatArray) -> NDArray[np.intp]:
    """Per sample ``k``, the first sample after it where the input bends (:func:`bending`; the last
    sample if none): between samples the input is linear, so it stays linear from ``k / fs`` to there."""
    n = u.shape[1]
    index = np.where(bending(u), np.arange(n), n - 1)
    following = np.minimum.accumulate(index[::-1])[::-1]  # the first bend at or after k
    return np.asarray(np.append(following[1:], n - 1))


def _step(
    f: Callable[[float, FloatArray], FloatArray], t: float, y: FloatArray, h: float, ks: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """One Dormand-Prince step from ``(t, y)`` of length ``h`` [s]; ``ks[0]`` holds ``f(t, y)`` and
    ``ks`` receives every stage. Returns the fifth-order state and the error estimate."""
    for s, a in enumerate(_A, start=1):
        ks[s] = f(t + _C[s] * h, y + h * (a @ ks[:s]))
    y_new = y + h * (_B @ ks[:6])
    ks[6] = f(t + h, y_new)
    return y_new, h * (_E @ ks)


def _fail(gas: FloatArray, y: FloatArray) -> None:
    """Raise the :class:`SimulationError` of a step that cannot shrink any further."""
    if np.all(gas):
        raise SimulationError(
            "the stroke reached the gas column (y2 <= -gas_length) or the strut simulation diverged: "
            "the adaptive step shrank below 1e-9 of the sample interval"
        )
    raise SimulationError("the strut simulation diverged: the adaptive step shrank below 1e-9 of the sample interval")
