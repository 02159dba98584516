"""The clock offset between a strut's gear accelerometer and the CG IMU, from the strut's own impact.

A logger's clock that runs late by ``d`` stamps at ``t`` what its sensor read at ``t - d``: the
stream is a pure time shift of the true one. On the rigid airframe's joint path
(:mod:`gearmon.core.assess_joint`) the strut's force (recovered from the CG IMU's specific force and
gyros, :mod:`gearmon.core.rigid_body`) and the fuselage record above it (the CG IMU moved there) are
on the IMU's clock; the stroke is integrated from the fuselage record less the gear accelerometer's.
So only the relative offset of the gear stream against the IMU enters the reading, and a shift of
the gear record by ``-d`` (or of the IMU's records by ``+d``) puts every signal of the fit on one
clock again, whichever of the two was late. Uncorrected it reads as a damper change: the stroke
velocity is off by ``d`` times the gear's acceleration, which at the tire's impact is tens of m/s^2
(the coupled pa28's healthy mains read 1.04-1.11 with the gear 5 ms late, 0.86-0.90 with the IMU
5 ms late).

**Estimator: a delay parameter in the force-law fit over the first compression.** For each trial
offset ``d`` the gear record is delayed by ``-d`` (band-limited, :func:`delayed`), the stroke
velocity and compression integrated from rest, and the strut's force per sprung mass fitted by
least squares on the damper's ``|y'|^alpha sgn y'``, the airframe's spring law, a constant, a drift
``t`` and the aerodynamic states (the joint fit's nuisance columns). At the true offset the strut's
equation holds exactly, up to the records' noise; at any other the stroke velocity carries
``(d - d_true)`` times the gear's acceleration, which no column can take (it is a pulse at the
impact, not a smooth aerodynamic change), so the residual sum of squares is least at the true
offset. The offset is the minimum of a scan (``SCAN_STEP`` over +-``SCAN_RANGE``), refined by the
parabola through the three best points, the window recomputed at the estimate and scanned again
finer (``RESCAN_STEP`` over +-``RESCAN_RANGE``, recentred while the minimum is at its edge).
It is unbiased in the sense that matters here: the world's skew is a pure shift of one stream and
the shift is inverted exactly (to the records' band), so any bias is the force law's own model error
over the window, not the estimator's. Measured noise-free on the coupled pa28 (left main, right main,
nose): 0.0-0.4 ms at no skew and with the gear 5 ms late; on a strut whose law is exact, 0.05 ms.

The fit is over the first compression only, from the stroke's break-out (the compression past
:data:`~gearmon.core.identify_signals.TOPPED_OUT_STROKE`, where the leg leaves its top stop; before
it the stop, not the force law, carries the tire's load) to its first top-out or ``WINDOW_PERIODS``
nominal periods: the impact carries the timing (the gear's acceleration is largest there), while over
the whole record the aerodynamics' model error, which the spread of the joint fit's variants
measures at several percent of the force, swamps it (a scan over the whole record read a 5 ms gear
skew on a pa28 main as -1 ms). Target and columns are low-passed alike at ``LOWPASS`` (the fit is
linear in its coefficients, so a common linear filter leaves the equation exact): the recovered
force carries the gyros' differentiated noise, which grows with frequency, and a 20 Hz low-pass
keeps the tire's impact (its mode lies at 10-20 Hz) while most of that noise goes.

**Standard error from the data.** At the optimum the fit is linearised in ``d`` (Gauss-Newton): the
model's derivative in ``d`` at the fitted coefficients (central differences) is one more column. Its
coefficient's variance is the larger of the HAC (Newey-West) covariance of the augmented least
squares on the fit's residual (lags over ``HAC_CYCLES`` cycles of the low-pass), which takes the
model error the residual shows, and the target's noise propagated through the low-pass and the least
squares (:func:`_propagated`, the noise's autocovariances read on the rest samples): at the optimum
the residual alone undercounts the noise, the offset's score summing to zero there on a window of
few degrees of freedom. The spread to a second fit (``VARIANTS``: another low-pass and window) is
added in quadrature, as the joint fit spreads the health over its aerodynamic variants. No constant
enters it. An offset is corrected only where it is resolved (``RESOLUTION``) and beyond
``SIGNIFICANCE`` standard errors (:attr:`ClockOffset.corrected`). SI: [s], [Hz], [m/s^2], [m/s], [m].
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal, overload

import numpy as np
from numpy.typing import NDArray

from gearmon.core import dsp
from gearmon.core.arrays import FloatArray
from gearmon.core.identify_covariance import _hac_covariance
from gearmon.core.identify_signals import TOPPED_OUT_STROKE, _cumulative_simpson

#: Offsets are searched over +-this (one and a half samples at 100 Hz, three at 200 Hz) ... [s]
SCAN_RANGE = 0.015
#: ... on a grid this fine, then refined by a parabola through the best three points. [s]
SCAN_STEP = 0.001
#: The second scan, about the first's estimate (its window at that estimate), spans +-this ... [s]
RESCAN_RANGE = 0.002
#: ... on this grid (a twentieth of a sample at 200 Hz). [s]
RESCAN_STEP = 0.00025
#: ... recentred at most this many times while its minimum lies at its edge. [-]
RESCANS = 3
#: The fit window ends at the strut's first top-out or this many nominal periods after its
#: break-out, whichever is first: the first compression and the start of the rebound. [-]
WINDOW_PERIODS = 0.5
#: Target and columns are low-passed here (second-order Butterworth, forward and backward). [Hz]
LOWPASS = 20.0
#: The reported fit (low-pass [Hz], window [nominal periods]) first, then the one whose difference
#: from it is the choice's share of the uncertainty (added in quadrature to the HAC standard error,
#: as :mod:`gearmon.core.assess_joint` spreads the health over its aerodynamic variants). [Hz], [-]
VARIANTS = ((LOWPASS, WINDOW_PERIODS), (30.0, 0.75))
#: The HAC covariance's lags span this many periods of ``LOWPASS``. [-]
HAC_CYCLES = 2.0
#: The records are used up to this many periods of ``LOWPASS`` past the latest window's end (the
#: forward-backward low-pass settles within about one). [-]
SETTLE_CYCLES = 3.0
#: An offset whose standard error exceeds this many sample periods is not resolved (not corrected). [-]
RESOLUTION = 1.0
#: The target's noise covariance is read up to this lag (the gyros' central differences reach lag 2). [-]
NOISE_LAGS = 2
#: An offset is corrected only beyond this many of its standard errors (as a gain fault must be
#: beyond its tolerance by as many, :data:`gearmon.core.sensor_checks.FAULT_SIGMAS`). [-]
SIGNIFICANCE = 3.0
#: A window with fewer samples than this estimates nothing. [-]
MIN_WINDOW = 16


@dataclass(frozen=True)
class ClockOffset:
    """The gear accelerometer's clock against the CG IMU's, read from one strut's impact.

    Attributes
    ----------
    offset : float
        How late the gear stream is against the IMU's (positive: its values are stamped later than
        the IMU's of the same instant; the IMU late reads negative). [s]
    sigma : float
        Its standard error (see the module notes). [s]
    fs : float
        The records' rate: one sample is ``1 / fs``. [Hz]
    samples : int
        Samples of the window it was fitted on. [-]
    """

    offset: float
    sigma: float
    fs: float
    samples: int

    @property
    def resolved(self) -> bool:
        """True when the standard error is within ``RESOLUTION`` sample periods: an offset read no better
        cannot say whether the clocks differ by a sample, and is not corrected."""
        return math.isfinite(self.sigma) and self.sigma <= RESOLUTION / self.fs

    @property
    def corrected(self) -> bool:
        """True when the offset is resolved and beyond ``SIGNIFICANCE`` of its standard errors from 0:
        the gear record is shifted back by it. A reading within that is the records' noise, and a
        shift by it would only move the health (by 0.02-0.03 per ms on the coupled pa28's struts)."""
        return self.resolved and abs(self.offset) > SIGNIFICANCE * self.sigma

    @property
    def beyond_one_sample(self) -> bool:
        """True when the offset exceeds one sample period."""
        return abs(self.offset) > 1.0 / self.fs

    def describe(self, gear: str, imu: str) -> str:
        """The finding in words, naming the two streams, for a warning."""
        late, early = (gear, imu) if self.offset > 0 else (imu, gear)
        return (
            f"clock offset: {late} runs {abs(self.offset) * 1e3:.1f} +- {self.sigma * 1e3:.1f} ms late against "
            f"{early} ({abs(self.offset) * self.fs:.1f} samples), corrected before the identification"
        )


def delayed(x: FloatArray, delay: float, fs: float) -> FloatArray:
    """``x`` delayed by ``delay`` (``y(t) = x(t - delay)``), band-limited: the line through its end
    samples is taken off (so the record's step from end to start does not ring), the rest shifted by
    a linear phase on its zero-padded spectrum, the line put back shifted.

    Parameters
    ----------
    x : numpy.ndarray
        A record on a uniform grid. [any unit]
    delay : float
        The delay; negative advances. [s]
    fs : float
        The rate. [Hz]
    """
    x = np.asarray(x, dtype=float)
    if x.size < 2 or delay == 0.0:
        return x.copy()
    return _delays(x, np.array([float(delay)]), fs)[0]


def _delays(x: FloatArray, delays: FloatArray, fs: float) -> FloatArray:
    """:func:`delayed` for each of ``delays`` [s] at once: shape ``(len(delays), len(x))``."""
    n = x.size
    k = np.arange(n, dtype=float)
    slope = (x[-1] - x[0]) / (n - 1)
    rest = x - (x[0] + slope * k)
    m = 1 << int(2 * n).bit_length()
    f = np.fft.rfftfreq(m, 1.0 / fs)
    spectrum = np.fft.rfft(rest, m)
    shifted = np.fft.irfft(spectrum[None, :] * np.exp(-2j * np.pi * np.outer(delays, f)), m, axis=-1)[:, :n]
    return np.asarray(shifted + x[0] + slope * (k[None, :] - np.asarray(delays)[:, None] * fs))


@dataclass(frozen=True)
class _Records:
    """The inputs of :func:`estimate_offset`, as it takes them."""

    gear: FloatArray
    fuselage: FloatArray
    force: FloatArray
    states: FloatArray
    fs: float
    fc: float
    alpha: float
    spring_law: Callable[[FloatArray], FloatArray]
    rest: int
    lowpass: float = 0.0
    periods: float = 0.0
    cache: dict[tuple[float, int, int], tuple[FloatArray, FloatArray]] = field(default_factory=dict, compare=False)


def estimate_offset(
    gear: FloatArray,
    fuselage: FloatArray,
    force: FloatArray,
    states: FloatArray,
    fs: float,
    fc: float,
    alpha: float,
    spring_law: Callable[[FloatArray], FloatArray],
    rest_samples: int,
) -> ClockOffset | None:
    """The gear stream's offset against the IMU's (see the module notes), or None: no break-out, a
    window too short, or a minimum at the scan's edge (an offset beyond ``SCAN_RANGE``, or none the
    records resolve).

    Parameters
    ----------
    gear, fuselage : numpy.ndarray
        The gear and fuselage-above-the-strut records, up specific force, one grid from
        ``rest_samples`` before the contact. [m/s^2]
    force : numpy.ndarray
        The strut's upward force on the airframe over its nominal sprung mass, same grid. [m/s^2]
    states : numpy.ndarray, shape (m, n)
        The aerodynamic states taken as nuisance columns (heave velocity [m/s], attitude [rad],
        rates [rad/s]), same grid.
    fs : float
        The rate. [Hz]
    fc : float
        The strut's nominal suspension frequency. [Hz]
    alpha : float
        The damper's exponent. [-]
    spring_law : callable
        The nominal spring force over the nominal tangent stiffness, of the compression from full
        extension [m] -> [m] (:func:`gearmon.pipeline.rigid.spring_law`).
    rest_samples : int
        Samples before the contact (the leg hanging): the records' relative offset. [-]
    """
    # the records up to the latest a window can end (a break-out within half a period of the contact),
    # and the low-pass's settling beyond: the rest plays no part, and the scan's cost scales with it
    rest = int(rest_samples)
    longest = max(p for _, p in VARIANTS)
    n = min(np.asarray(gear).size, rest + round((longest + 0.5) * fs / fc + SETTLE_CYCLES * fs / min(c for c, _ in VARIANTS)))
    rec = _Records(
        np.asarray(gear, dtype=float)[:n], np.asarray(fuselage, dtype=float)[:n], np.asarray(force, dtype=float)[:n],
        np.atleast_2d(np.asarray(states, dtype=float))[:, :n], float(fs), float(fc), float(alpha), spring_law, rest,
    )  # fmt: skip
    if rec.rest < 2 or rec.gear.size < rec.rest + MIN_WINDOW or not np.all(np.isfinite(rec.force)):
        return None
    found = [_estimate(dataclasses.replace(rec, lowpass=min(c, 0.4 * rec.fs), periods=p)) for c, p in VARIANTS]
    main = found[0]
    if main is None:
        return None
    offset, sigma, samples = main
    spread = max((abs(f[0] - offset) for f in found[1:] if f is not None), default=0.0)
    if any(f is None for f in found[1:]):
        spread = math.inf  # a variant without a minimum: the window's choice decides, nothing is resolved
    return ClockOffset(offset, math.hypot(sigma, spread), rec.fs, samples)


def _estimate(rec: _Records) -> tuple[float, float, int] | None:
    """One variant's offset [s], its HAC standard error [s] and window samples [-], or None: the first
    scan, then the fine one about its estimate with the window there, recentred (up to
    ``RESCANS`` times) while its minimum lies at its edge (the window moved with the estimate)."""
    window = _window(rec, 0.0)
    estimate = None if window is None else _scan(rec, window, 0.0, SCAN_RANGE, SCAN_STEP)
    for _ in range(RESCANS):
        if estimate is None:
            return None
        window = _window(rec, estimate)
        if window is None:
            return None
        found = _scan(rec, window, estimate, RESCAN_RANGE, RESCAN_STEP, edge=True)
        if abs(found - estimate) < RESCAN_RANGE:
            estimate = found
            break
        estimate = found
    else:
        return None
    window = _window(rec, estimate)
    if window is None:
        return None
    return estimate, _sigma(rec, window, estimate), window.stop - window.start


@functools.lru_cache(maxsize=16)
def _lowpass(cutoff: float, fs: float) -> NDArray[np.float64]:
    """The second-order Butterworth low-pass at ``cutoff`` [Hz] for rate ``fs`` [Hz], kept per design
    (callers must not write to it)."""
    return dsp.butter_sos(2, cutoff, "lowpass", fs)


def _stroke(rec: _Records, offset: float) -> tuple[FloatArray, FloatArray]:
    """Stroke velocity (extension positive) [m/s] and compression from full extension [m] with the
    gear record shifted back by ``offset`` [s] (:func:`_strokes`)."""
    v, s = _strokes(rec, np.array([float(offset)]))
    return v[0], s[0]


def _strokes(rec: _Records, offsets: FloatArray) -> tuple[FloatArray, FloatArray]:
    """:func:`_stroke` for each of ``offsets`` [s], rows of ``(len(offsets), n)``: the gear record
    shifted back, the difference integrated from rest (the rest samples' mean difference, the
    records' relative offset, taken off). [m/s], [m]"""
    acc = rec.fuselage[None, :] - _delays(rec.gear, -np.asarray(offsets, dtype=float), rec.fs)
    acc = acc - np.mean(acc[:, : rec.rest], axis=1, keepdims=True)
    v = _cumulative_simpson(acc, 1.0 / rec.fs)
    return v, np.maximum(-_cumulative_simpson(v, 1.0 / rec.fs), 0.0)


def _window(rec: _Records, offset: float) -> slice | None:
    """The first compression at ``offset`` [s]: from the break-out to the first top-out or
    ``WINDOW_PERIODS`` nominal periods (see the module notes); None if too short."""
    _, s = _stroke(rec, offset)
    out = np.flatnonzero(s[rec.rest :] > TOPPED_OUT_STROKE)
    if out.size == 0:
        return None
    on = rec.rest + int(out[0])
    back = np.flatnonzero(s[on:] <= TOPPED_OUT_STROKE)
    settle = round(SETTLE_CYCLES * rec.fs / rec.lowpass)
    end = min(on + (int(back[0]) if back.size else s.size), on + round(rec.periods * rec.fs / rec.fc), s.size - settle)
    return slice(on, end) if end - on >= MIN_WINDOW else None


def _designs(rec: _Records, window: slice, offsets: FloatArray) -> tuple[list[FloatArray], FloatArray]:
    """The low-passed columns (damper, spring, 1, t, states) on ``window`` at each of ``offsets`` [s],
    and the target (:func:`_moving`)."""
    moving, fixed, y = _moving(rec, window, offsets)
    return [np.column_stack([m, fixed]) for m in moving], y


def _moving(rec: _Records, window: slice, offsets: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The low-passed damper and spring columns on ``window`` at each of ``offsets`` [s], ``(k, n, 2)``,
    the offset-free ones (1, t, states) and the target. Only the damper's and the spring's depend on
    the offset, filtered together in one call; the rest once per window (the filter acts on each
    column alone: the same result)."""
    v, s = _strokes(rec, offsets)
    vmax = np.maximum(np.max(np.abs(v[:, window]), axis=1, keepdims=True), 1e-12)
    damper = np.sign(v) * np.abs(v / vmax) ** rec.alpha
    spring = -np.asarray(rec.spring_law(s), dtype=float)
    moving = dsp.sosfiltfilt(_lowpass(rec.lowpass, rec.fs), np.vstack([damper, spring]).T, axis=0)[window]
    fixed, y = _fixed(rec, window)
    k = v.shape[0]
    return np.stack([moving[:, :k].T, moving[:, k:].T], axis=2), fixed, y


def _fixed(rec: _Records, window: slice) -> tuple[FloatArray, FloatArray]:
    """The offset-free low-passed columns (1, t, states) and target on ``window``, kept per window."""
    key = (rec.lowpass, window.start, window.stop)
    if key not in rec.cache:
        n = rec.force.size
        t = (np.arange(n) - window.start) / max(window.stop - window.start, 1)
        sos = _lowpass(rec.lowpass, rec.fs)
        X = dsp.sosfiltfilt(sos, np.column_stack([np.ones(n), t, rec.states.T]), axis=0)
        rec.cache[key] = (np.asarray(X[window]), np.asarray(dsp.sosfiltfilt(sos, rec.force)[window]))
    return rec.cache[key]


def _rss(rec: _Records, window: slice, offsets: FloatArray) -> FloatArray:
    """The least squares' residual sums of squares at each of ``offsets`` [s]. [m^2/s^4]

    All offsets at once by Frisch-Waugh-Lovell: the offset-free columns are projected out of the
    target and of every offset's two moving columns once (one least squares with many right-hand
    sides), and each offset's fit is then a two-column least squares on what is left, its residual
    that of the whole fit (exactly, to rounding)."""
    moving, fixed, y = _moving(rec, window, offsets)
    k, n, _ = moving.shape
    rhs = np.column_stack([y, moving.transpose(1, 0, 2).reshape(n, 2 * k)])
    # the projection by einsum, not BLAS: a product with many right-hand sides would spin a second
    # thread for a few hundred rows (CPU twice the wall time on the 737)
    coef = np.einsum("pn,nk->pk", np.linalg.pinv(fixed), rhs)
    left = rhs - np.einsum("np,pk->nk", fixed, coef)
    y_left, m_left = left[:, 0], left[:, 1:].reshape(n, k, 2).transpose(1, 0, 2)
    gram = np.einsum("kni,knj->kij", m_left, m_left)
    cross = np.einsum("kni,n->ki", m_left, y_left)
    b = np.einsum("kij,kj->ki", np.linalg.pinv(gram, rcond=1e-13, hermitian=True), cross)
    r = y_left[None, :] - np.einsum("kni,ki->kn", m_left, b)
    return np.asarray(np.einsum("kn,kn->k", r, r))


@overload
def _scan(rec: _Records, window: slice, centre: float, span: float, step: float) -> float | None: ...
@overload
def _scan(rec: _Records, window: slice, centre: float, span: float, step: float, edge: Literal[True]) -> float: ...
def _scan(rec: _Records, window: slice, centre: float, span: float, step: float, edge: bool = False) -> float | None:
    """The residual's minimum over ``centre +- span`` [s] on a grid of ``step`` [s], refined by a
    parabola; at the grid's edge (no minimum inside) None, or with ``edge`` that edge."""
    grid = centre + np.arange(-span, span + 0.5 * step, step)
    rss = _rss(rec, window, grid)
    i = int(np.argmin(rss))
    if i == 0 or i == grid.size - 1:
        return float(grid[i]) if edge else None
    den = rss[i - 1] - 2.0 * rss[i] + rss[i + 1]
    shift = 0.5 * step * (rss[i - 1] - rss[i + 1]) / den if den > 0 else 0.0
    return float(grid[i] + shift)


def _sigma(rec: _Records, window: slice, offset: float) -> float:
    """The offset's standard error [s] of the fit linearised in the offset (the module notes): the
    larger of the HAC covariance on the fit's residual and the target's noise propagated through the
    low-pass (:func:`_propagated`); NaN where the augmented design is singular."""
    h = RESCAN_STEP
    (X, plus, minus), y = _designs(rec, window, np.array([offset, offset + h, offset - h]))
    b, *_ = np.linalg.lstsq(X, y, rcond=None)
    r = y - X @ b
    jac = (plus @ b - minus @ b) / (2.0 * h)
    Xa = np.column_stack([X, jac])
    try:
        hac = float(_hac_covariance(Xa, r, round(HAC_CYCLES * rec.fs / rec.lowpass))[-1, -1])
        propagated = _propagated(rec, window, Xa)
    except np.linalg.LinAlgError:
        return math.nan
    var = max(hac, propagated)
    return math.sqrt(var) if var >= 0 else math.nan


def _propagated(rec: _Records, window: slice, Xa: FloatArray) -> float:
    """The variance of the last coefficient of the least squares on ``Xa`` (the window's low-passed
    columns) from the target's noise, ``B Xaᵀ L C Lᵀ Xa B`` (``B = (XaᵀXa)^-1``, ``L`` the low-pass's
    rows over the window, ``C`` the noise's covariance: its autocovariances up to ``NOISE_LAGS`` read
    on the rest samples, a quadratic in time taken off, where the hanging leg's force is smooth).
    At the optimum the fit's own residual undercounts it: the offset's score sums to zero there and the
    low-passed window has few degrees of freedom (noise-free records with white noise of known level
    added scattered twice the HAC's standard error). [s^2]"""
    rest = rec.force[: rec.rest]
    t = np.arange(rest.size, dtype=float)
    rest = rest - np.polyval(np.polyfit(t, rest, min(2, rest.size - 1)), t)
    n = rest.size
    gamma = [float(rest[: n - k] @ rest[k:]) / n for k in range(min(NOISE_LAGS, n - 1) + 1)]
    # only the last coefficient's row of B Xaᵀ L is needed, and only the samples whose impulse response
    # reaches the window (the low-pass's decays within SETTLE_CYCLES of its period; twice that is taken)
    m = rec.force.size
    reach = round(2.0 * SETTLE_CYCLES * rec.fs / rec.lowpass)
    lo, hi = max(0, window.start - reach), min(m, window.stop + reach)
    impulses = np.zeros((m, hi - lo))
    impulses[np.arange(lo, hi), np.arange(hi - lo)] = 1.0
    L = dsp.sosfiltfilt(_lowpass(rec.lowpass, rec.fs), impulses, axis=0)[window]
    w = Xa @ np.linalg.inv(Xa.T @ Xa)[-1]
    g = w @ L
    return float(gamma[0] * (g @ g) + 2.0 * sum(gk * float(g[:-k] @ g[k:]) for k, gk in enumerate(gamma) if k))


__all__ = [
    "LOWPASS",
    "RESOLUTION",
    "SCAN_RANGE",
    "SCAN_STEP",
    "SIGNIFICANCE",
    "WINDOW_PERIODS",
    "ClockOffset",
    "delayed",
    "estimate_offset",
]
