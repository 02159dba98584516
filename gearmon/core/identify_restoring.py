"""The restoring-force fit of one strut: the band-limited least squares of the sprung mass's equation.

``x2'' = -(a2/M) phi_alpha(y') - (k2/M) g(y)``, band-passed, is linear in ``a2/M`` and ``k2/M``:
this module builds the fit's design (:class:`_Design`: the damper and spring columns, the nuisance
columns and the target on the fit window), solves it per damper exponent with the exponent search
(:func:`_fit_velocity`), locates the peak stroke velocity, propagates the sensors' noise to the
coefficients (:func:`_noise_covariance`) and turns the best fit into an
:class:`~gearmon.core.identify_result.Identification` (:func:`_identification`). The public entry
point is :func:`gearmon.core.identify.identify`. SI throughout: [m/s^2], [m/s], [m], [Hz].
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.identify_covariance import HAC_PERIODS, _hac_covariance, low_frequency_variance
from gearmon.core.identify_result import Identification
from gearmon.core.identify_signals import (
    StrokeSignals,
    _band,
    _cumulative_simpson,
    _end_weights,
    _highpass,
    _zero_phase,
)
from gearmon.core.strut import spring_force

#: A gas spring's shape is evaluated no closer to its gas column than this fraction of it (integration
#: drift in a noisy stroke must not reach the singularity). [-]
GAS_COLUMN_MARGIN = 0.9
#: Exponents searched when alpha is not fixed. [-]
ALPHA_RANGE = (0.3, 3.0)
#: Grid step of the exponent search before the parabolic refinement. [-]
ALPHA_STEP = 0.1
#: The fit ends where the strut's motion has sunk into the noise or into a small remainder of the
#: landing: the last time the band-limited fuselage power, smoothed over ``WINDOW_PERIODS`` nominal
#: periods, exceeds this many times the record's noise floor (its 5th percentile) and
#: ``WINDOW_DYNAMIC`` times its peak, plus ``WINDOW_PERIODS`` periods. [-]
WINDOW_SNR = 30.0
#: (see ``WINDOW_SNR``) [-]
WINDOW_DYNAMIC = 1e-2
#: Smoothing and margin of the fit window, in nominal suspension periods. [-]
WINDOW_PERIODS = 2.0


def _damper_feature(v: FloatArray, alpha: FloatArray) -> FloatArray:
    """``|v|^alpha sgn v`` for each exponent (rows). [(m/s)^alpha]"""
    a = np.asarray(alpha, dtype=float)[:, None]
    return np.sign(v)[None, :] * np.abs(v)[None, :] ** a


def spring_shape(y: FloatArray, gas_length: float = math.inf, gas_exponent: float = math.nan) -> FloatArray:
    """The spring's force per unit tangent stiffness about the static position, ``g(y)``, ``g'(0) = 1``. [m]

    ``y`` for a linear spring; ``(L_s / n) [1 - (L_s / (L_s + y))^n]`` for a polytropic gas spring
    (:func:`gearmon.core.strut.spring_force` with ``k2 = 1``, sign turned to a restoring force), so that
    the spring force per sprung mass is ``omega2^2 g(y)``: a low gas charge scales it at every stroke.

    Parameters
    ----------
    y : numpy.ndarray
        Extension from the static position. [m]
    gas_length : float
        Gas column at rest ``L_s`` (``inf``: a linear spring). [m]
    gas_exponent : float
        Polytropic exponent ``n``. [-]
    """
    if not math.isfinite(gas_length):
        return np.asarray(y, dtype=float)
    safe = np.maximum(np.asarray(y, dtype=float), -GAS_COLUMN_MARGIN * gas_length)
    return np.asarray(-spring_force(safe, 1.0, gas_length, gas_exponent))


def _fit_filters(fs: float, fc: float) -> tuple[NDArray[Any], NDArray[Any]]:
    """The fit's filters: the band-pass ``L``, and ``L`` after the stroke's high-pass (one cascade).

    Every column's linear content must pass the high-pass of :func:`stroke_signals` exactly once, as
    the target does, for the band-limited relation to stay exact (without it the suspension
    frequency reads high: docs/identification.md, "Figures behind the constants"): a column built from the high-passed
    velocity gets ``L``, one built from the unfiltered velocity, and the target, get the cascade.
    """
    band = _band(fs, fc)
    return band, np.vstack([_highpass(fs, fc), band])


def _fit_window(target: FloatArray, fs: float, fc: float) -> int:
    """Samples from the record's start over which the strut moves above the noise (see ``WINDOW_SNR``).

    Cutting the fit where the motion has decayed keeps the regressors' noise (integrated sensor
    noise, which errors-in-variables turns into a bias towards zero) from piling up over a quiet
    tail. The band-limited relation holds sample by sample, so any window is exact noise-free.
    """
    n = target.size
    width = max(3, round(WINDOW_PERIODS * fs / fc))
    if n < 4 * width:
        return n
    c = np.concatenate([[0.0], np.cumsum(target * target)])  # moving mean by a cumulative sum: O(n)
    lo = np.clip(np.arange(n) - width // 2, 0, n)
    hi = np.clip(lo + width, 0, n)
    power = (c[hi] - c[lo]) / width
    floor = float(np.partition(power, n // 20)[n // 20])  # the 5th percentile
    loud = np.flatnonzero(power > max(WINDOW_SNR * floor, WINDOW_DYNAMIC * float(np.max(power))))
    if loud.size == 0 or floor <= 0:
        return n
    return int(min(n, loud[-1] + width))


@dataclass(frozen=True)
class _Design:
    """The fit's band-limited columns on the fit window.

    ``features``: ``L phi`` per damper exponent (rows); ``shared``: ``L g(y)`` (the spring,
    :func:`spring_shape`), ``L 1``, ``L t`` and ``L t^2`` (a constant's filter transient, an offset's
    drift); ``target``: ``L x2''``.
    """

    target: FloatArray
    features: FloatArray
    shared: FloatArray

    def X(self, i: int = 0) -> FloatArray:
        """Design matrix ``[L phi_i, L g(y), L 1, L t, L t^2]`` (samples, 5)."""
        return np.vstack([self.features[i], self.shared]).T


def _shared_columns(sig: StrokeSignals, cascade: NDArray[Any]) -> FloatArray:
    """``L 1``, ``L t``, ``L t^2`` and the target ``L x2''`` through the cascade (every candidate's). (4, n)"""
    n = sig.fuselage.size
    t = np.arange(n) / sig.fs
    t = t / max(t[-1], 1e-12)  # scaled for conditioning; the nuisance coefficients are not reported
    # the fuselage from its start (gravity and its offset out of the filter's start transient)
    fuselage = sig.fuselage - float(np.mean(sig.fuselage[: max(sig.rest_samples, 1)]))
    extra = sig.nuisance if sig.nuisance.size else np.empty((0, n))
    extra = extra - extra[:, : max(sig.rest_samples, 1)].mean(axis=1, keepdims=True)
    return _zero_phase(cascade, np.vstack([np.ones(n), t, t * t, extra, fuselage]))


def _design(
    sig: StrokeSignals,
    filters: tuple[NDArray[Any], NDArray[Any]],
    others: FloatArray,
    features: FloatArray,
    spring: FloatArray,
    fc: float,
    n_fit: int | None = None,
    *,
    high_passed: bool,
) -> _Design:
    """Filter the damper and spring columns and cut every column to the fit window (``n_fit``
    samples; None: :func:`_fit_window` of the target). ``others``: :func:`_shared_columns`.
    ``high_passed``: the damper and spring columns are built from the high-passed velocity and get
    the band-pass alone (:func:`_fit_filters`)."""
    band, cascade = filters
    strut = _zero_phase(band if high_passed else cascade, np.vstack([features, spring[None, :]]))
    if n_fit is None:
        n_fit = _fit_window(others[-1], sig.fs, fc)
    nf = features.shape[0]
    return _Design(others[-1, :n_fit], strut[:nf, :n_fit], np.vstack([strut[nf:, :n_fit], others[:-1, :n_fit]]))


def _solve(d: _Design) -> tuple[FloatArray, FloatArray]:
    """Least squares per damper feature: coefficients (nf, 5) and residual sums of squares (nf,)."""
    nf = d.features.shape[0]
    beta = np.empty((nf, 1 + d.shared.shape[0]))
    rss = np.empty(nf)
    for i in range(nf):
        X = d.X(i)
        b, *_ = np.linalg.lstsq(X, d.target, rcond=None)
        beta[i] = b
        r = d.target - X @ b
        rss[i] = float(r @ r)
    return beta, rss


def _peak(v: FloatArray, v_hp: FloatArray, fs: float, fc: float) -> tuple[float, int, float]:
    """Largest ``|v|`` of the landing between the samples (a parabola through the largest and its
    neighbours), its sample and its time from the record's start. [m/s], [-], [s]

    The landing's peak is located on the drift-free high-passed velocity ``v_hp`` and read off ``v``
    within a quarter nominal period of it: the integrated noise and offset of an unfiltered ``v``
    can outgrow a small strut's peak late in the record.
    """
    a = np.abs(v)
    k = int(np.argmax(np.abs(v_hp)))
    reach = max(1, round(0.25 * fs / fc))
    lo, hi = max(0, k - reach), min(a.size, k + reach + 1)
    i = lo + int(np.argmax(a[lo:hi]))
    peak, shift = float(a[i]), 0.0
    if 0 < i < a.size - 1:
        y0, y1, y2 = float(a[i - 1]), peak, float(a[i + 1])
        den = y0 - 2.0 * y1 + y2
        if den < 0:
            shift = 0.5 * (y0 - y2) / den
            peak = y1 - 0.25 * (y0 - y2) * shift
    return peak, i, (i + shift) / fs


@dataclass(frozen=True)
class _Fit:
    """The fit with one damper velocity ``v``: its exponent, coefficients and residual sum of squares."""

    design: _Design
    v: FloatArray
    high_passed: bool
    vmax: float
    i_peak: int
    t_peak: float
    alpha: float
    beta: FloatArray
    rss: float
    spring: FloatArray


def _fit_velocity(
    sig: StrokeSignals,
    filters: tuple[NDArray[Any], NDArray[Any]],
    others: FloatArray,
    v: FloatArray,
    high_passed: bool,
    alphas: FloatArray,
    fc: float,
    n_fit: int | None,
    gas_length: float,
    gas_exponent: float,
) -> _Fit | None:
    """The fit with the damper's velocity ``v``, over the exponents ``alphas`` (more than one: the
    search, a grid then a parabola through the best three). None when ``v`` does not move."""
    fs = sig.fs
    vmax, i_peak, t_peak = _peak(v, sig.velocity_hp, fs, fc)
    if not vmax > 0:
        return None
    # regressors in units of the landing's peak velocity keep the search well conditioned
    u = v / vmax
    if math.isinf(gas_length):
        # a linear spring's column is filtered like every other: the stroke integrated from the
        # damper's velocity, whose drift the nuisance columns take
        spring = _cumulative_simpson(v, 1.0 / fs)
    else:
        # a gas spring's shape needs the stroke itself about static (high-passed against the drift)
        spring = spring_shape(sig.stroke, gas_length, gas_exponent)
    design = _design(sig, filters, others, _damper_feature(u, alphas), spring, fc, n_fit, high_passed=high_passed)
    beta, rss = _solve(design)
    a_best = float(alphas[0])
    if alphas.size > 1:
        i = int(np.argmin(rss))
        a_best = float(alphas[i])
        if 0 < i < alphas.size - 1:
            y0, y1, y2 = rss[i - 1], rss[i], rss[i + 1]
            den = y0 - 2.0 * y1 + y2
            if den > 0:
                a_best = float(alphas[i] + 0.5 * ALPHA_STEP * (y0 - y2) / den)
        features = _damper_feature(u, np.array([a_best]))
        design = _design(sig, filters, others, features, spring, fc, design.target.size, high_passed=high_passed)
        beta, rss = _solve(design)
    return _Fit(design, v, high_passed, vmax, i_peak, t_peak, a_best, beta[0], float(rss[0]), spring)


def _noise_covariance(
    sig: StrokeSignals, filters: tuple[NDArray[Any], NDArray[Any]], hp: NDArray[Any], fit: _Fit, gas: tuple[float, float]
) -> tuple[FloatArray, float, FloatArray]:
    """First-order covariance of the coefficients and the peak velocity from the sensors' white noise.

    The two records' noise (:class:`StrokeSignals`) reaches the target directly (the fuselage's) and
    the regressors through the stroke acceleration's integrals (both records'): errors in the
    variables, whose scatter a residual-based covariance of a short transient undercounts
    (docs/identification.md, "Figures behind the constants"). Each coefficient is a linear functional of the two noise
    sequences to first order; its weights come from the fit's operators applied in adjoint order
    (window, zero-phase filter, the damper's slope, integrations, the rest-mean offset), so the
    covariance is exact to first order (checked against Monte Carlo to the sampling error of 40 draws,
    but for the high-passed candidate's damper coefficient, up to twice too large).

    Returns the covariance of the coefficients, the variance of the peak velocity and their
    covariances. [model units], [m^2/s^2], [model units m/s]
    """
    n, fs = sig.fuselage.size, sig.fs
    dt = 1.0 / fs
    X = fit.design.X(0)
    k = X.shape[1]
    A = np.zeros((k, n))
    A[:, : X.shape[0]] = np.linalg.solve(X.T @ X, X.T)  # d beta = A (d target - d X beta), on the window
    band, cascade = filters
    z_target = _zero_phase(cascade, A)  # self-adjoint
    z_strut = _zero_phase(band, A) if fit.high_passed else z_target

    def integral_adjoint(a: FloatArray) -> FloatArray:
        return np.asarray(dt * np.cumsum(a[..., ::-1], axis=-1)[..., ::-1])

    b_phi, b_spring = float(fit.beta[0]), float(fit.beta[1])
    u = fit.v / fit.vmax
    with np.errstate(divide="ignore"):
        slope = fit.alpha * np.abs(u) ** (fit.alpha - 1.0) / fit.vmax  # the damper's slope d phi / d v
    slope[~np.isfinite(slope)] = 0.0
    # weights on the damper's velocity noise: its own column and, for a linear spring, its integral
    on_v = -b_phi * slope * z_strut
    gas_length, gas_exponent = gas
    on_d = np.zeros((k, n))
    if math.isinf(gas_length):
        on_v = on_v - b_spring * integral_adjoint(z_strut)
    else:
        h = 1e-4 * max(float(np.max(np.abs(sig.stroke))), 1e-6)
        up, down = (spring_shape(sig.stroke + e, gas_length, gas_exponent) for e in (h, -h))
        g_slope = (up - down) / (2 * h)
        # the gas spring's stroke: high-passed integrals of the high-passed integral (stroke_signals)
        w = _zero_phase(hp, -b_spring * g_slope * z_strut)
        on_d = integral_adjoint(_zero_phase(hp, integral_adjoint(w)))
    peak = np.zeros((1, n))
    peak[0, fit.i_peak] = float(np.sign(fit.v[fit.i_peak]))
    both = np.vstack([on_v, peak])
    if fit.high_passed:
        both = _zero_phase(hp, both)
    # both: the weights on the unfiltered velocity (velocity_raw); on_dd: on the stroke acceleration
    on_dd = integral_adjoint(both)
    on_dd[:k] += on_d
    if sig.rest_samples:
        # the rest mean subtracted from every sample: its weight returns on the rest samples
        on_dd[:, : sig.rest_samples] -= np.sum(on_dd, axis=-1, keepdims=True) / sig.rest_samples
    else:
        # the offset read off the end (v - (w . v) t): the weight on v less its moment, on w
        on_dd -= integral_adjoint(np.outer(both @ (np.arange(n) * dt), _end_weights(n, dt)))
    # stroke acceleration = fuselage - gear
    g1 = -on_dd
    fus_var, gear_var = _noise_levels(sig)
    if sig.target_noise is None:
        g2 = on_dd.copy()
        g2[:k] += z_target
        full = fus_var * (g2 @ g2.T) + gear_var * (g1 @ g1.T)
    else:  # a target of its own (the joint path): its noise apart from the stroke's records'
        full = (sig.fuselage_noise**2 + sig.gear_noise**2) * (on_dd @ on_dd.T)
        full[:k, :k] += sig.target_noise**2 * (z_target @ z_target.T)
    return full[:k, :k], float(full[k, k]), full[:k, k]


def _noise_levels(sig: StrokeSignals) -> tuple[float, float]:
    """The fuselage's and the gear's noise as the white variances the fit sees (its band and the
    stroke's integrals lie far below the rate): :func:`low_frequency_variance` of their rest samples,
    else the records' standard deviations squared (:class:`StrokeSignals`). [(m/s^2)^2]"""
    rest = sig.rest_samples
    if not rest:
        return sig.fuselage_noise**2, sig.gear_noise**2
    fuselage = sig.fuselage[:rest]
    return low_frequency_variance(fuselage), low_frequency_variance(fuselage - sig.stroke_acceleration[:rest])


def _alpha_sigma(
    sig: StrokeSignals,
    sos: NDArray[Any],
    u: FloatArray,
    a: float,
    beta_phi: float,
    X: FloatArray,
    r: FloatArray,
    lags: int,
    n_fit: int,
) -> float:
    """Standard error of the searched exponent (Gauss-Newton linearisation at the optimum). [-]

    The model's derivative with respect to alpha is ``beta_phi L(phi_alpha(u) ln|u|)``; appended to
    the design (filtered as the damper's column), the HAC covariance of the augmented fit gives
    alpha's variance.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        dphi = np.where(u != 0, np.sign(u) * np.abs(u) ** a * np.log(np.abs(u)), 0.0)
    col = beta_phi * _zero_phase(sos, dphi)[:n_fit]
    cov = _hac_covariance(np.column_stack([X, col]), r, lags)
    return float(math.sqrt(max(cov[-1, -1], 0.0)))


def _best_fit(
    sig: StrokeSignals,
    filters: tuple[NDArray[Any], NDArray[Any]],
    hp: NDArray[Any],
    alphas: FloatArray,
    fc: float,
    gas: tuple[float, float],
) -> _Fit | None:
    """The better of the two candidate fits for the damper's velocity (None: the strut did not move).

    Two candidates: unfiltered from rest (exact, but the rest mean's error drifts it) and high-passed
    (drift-free, but it bends a heavily damped stroke's slow creep and lowers its peak); the one that
    explains the fuselage better is kept. Both use the first one's fit window.
    """
    gas_length, gas_exponent = gas
    v_hp = sig.velocity_hp if sig.stroke.size == 0 else _zero_phase(hp, sig.velocity_raw)
    candidates = [(v_hp, True)]
    candidates.insert(0, (sig.velocity_raw, False))
    others = _shared_columns(sig, filters[1])
    best: _Fit | None = None
    n_fit: int | None = None
    for v, high_passed in candidates:
        fit = _fit_velocity(sig, filters, others, v, high_passed, alphas, fc, n_fit, gas_length, gas_exponent)
        if fit is None:
            continue
        n_fit = fit.design.target.size
        if best is None or fit.rss < best.rss:
            best = fit
    return best


def _identification(
    sig: StrokeSignals,
    filters: tuple[NDArray[Any], NDArray[Any]],
    hp: NDArray[Any],
    best: _Fit,
    fc: float,
    gas: tuple[float, float],
    *,
    fixed: bool,
) -> Identification:
    """The best fit's :class:`Identification`: its coefficients negated into ``a2/M`` and ``k2/M``, their
    covariance (the residuals' HAC plus the propagated sensor noise) and the derived quantities; not
    identified when the band holds no fuselage motion or the fit is not a physical strut."""
    fs = sig.fs
    design, vmax, a, b = best.design, best.vmax, best.alpha, best.beta
    n_fit = design.target.size
    total = float(design.target @ design.target)
    X = design.X(0)
    r = design.target - X @ b
    quality = 1.0 - float(r @ r) / total if total > 0 else math.nan
    if not (total > 0 and math.isfinite(quality)):
        return Identification(False, reason="no fuselage motion in the identification band")
    lags = round(HAC_PERIODS * fs / fc)
    cov_noise, vmax_var, cov_bv = _noise_covariance(sig, filters, hp, best, gas)
    # the residuals' covariance counts model error and whatever reached the fuselage; the noise
    # propagation what reached the regressors (the residuals' alone undercount that on short
    # transients), so the two are added
    cov = _hac_covariance(X, r, lags) + cov_noise
    # x2'' = -(a2/M) phi(v) - (k2/M) y: coefficients are negated; phi(v) = vmax^alpha phi(u)
    gain = -b[0] / vmax**a
    gain_var = cov[0, 0] / vmax ** (2 * a)
    p = -b[1]
    p_var = cov[1, 1]
    alpha_sigma = 0.0
    if not fixed:
        sos = filters[0] if best.high_passed else filters[1]
        alpha_sigma = _alpha_sigma(sig, sos, best.v / vmax, a, float(b[0]), X, r, lags, n_fit)
    return _physical(
        (gain, gain_var, p, p_var, vmax, vmax_var),
        (a, alpha_sigma, fixed),
        lambda: _damping_ratio(gain, p, vmax, a, cov, vmax_var, cov_bv, alpha_sigma if not fixed else None),
        quality,
        n_fit,
    )


def _physical(
    values: tuple[float, float, float, float, float, float],
    exponent: tuple[float, float, bool],
    zeta: Callable[[], tuple[float, float]],
    quality: float,
    samples: int,
) -> Identification:
    """The :class:`Identification` of a fit's ``a2/M``, ``k2/M`` and peak stroke velocity with their
    variances (``values``: gain, its variance, k2/M, its variance, peak velocity, its variance), the
    exponent (value, standard error, fixed) and ``zeta`` (the damping ratio and its standard error,
    computed only for a physical strut); not identified when either coefficient is not positive."""
    gain, gain_var, p, p_var, vmax, vmax_var = values
    alpha, alpha_sigma, fixed = exponent
    if not (p > 0 and gain > 0):
        return Identification(
            False,
            reason=f"the fit gave no physical strut (k2/M = {p:.3g} 1/s^2, a2/M = {gain:.3g})",
            fit_quality=quality,
            samples=samples,
        )
    w2 = math.sqrt(p)
    zeta2, zeta2_sigma = zeta()
    return Identification(
        True,
        alpha=alpha,
        alpha_sigma=alpha_sigma,
        damping_per_mass=gain,
        damping_per_mass_sigma=math.sqrt(max(gain_var, 0.0)),
        omega2_squared=p,
        omega2_squared_sigma=math.sqrt(max(p_var, 0.0)),
        frequency=w2 / (2.0 * math.pi),
        frequency_sigma=math.sqrt(max(p_var, 0.0)) / (2.0 * w2) / (2.0 * math.pi),
        peak_stroke_velocity=vmax,
        peak_stroke_velocity_sigma=math.sqrt(max(vmax_var, 0.0)),
        zeta2=zeta2,
        zeta2_sigma=zeta2_sigma,
        fit_quality=quality,
        samples=samples,
        alpha_fixed=fixed,
    )


def _damping_ratio(
    gain: float,
    p: float,
    vmax: float,
    a: float,
    cov: FloatArray,
    vmax_var: float,
    cov_bv: FloatArray,
    alpha_sigma: float | None,
) -> tuple[float, float]:
    """Equivalent linear damping ratio at the peak stroke velocity and its standard error. [-], [-]

    Eq. 8: ``c2e = 2 a2 ydot^(alpha-1) / (alpha+1)``, ``zeta = c2e / (2 M w2)``, propagated to first
    order from the damper and spring coefficients and the peak velocity (``cov``, ``vmax_var`` and
    their covariances ``cov_bv``), and from the searched exponent's ``alpha_sigma`` (None: fixed).
    """
    w2 = math.sqrt(p)
    factor = vmax ** (a - 1.0) / (a + 1.0)  # eq. 8: c2e = 2 a2 ydot^(alpha-1) / (alpha+1); zeta = c2e / (2 M w2)
    zeta = gain * factor / w2
    # zeta over (beta_damper, beta_spring, ydot_max): gain = -beta_damper / vmax^alpha, p = -beta_spring
    jz = np.array([-factor / (w2 * vmax**a), gain * factor / (2.0 * w2**3), zeta * (a - 1.0) / vmax])
    cz = np.zeros((3, 3))
    cz[:2, :2] = cov[:2, :2]
    cz[2, 2] = vmax_var
    cz[:2, 2] = cz[2, :2] = cov_bv[:2]
    zeta_sigma = math.sqrt(max(float(jz @ cz @ jz), 0.0))
    if alpha_sigma is not None and alpha_sigma > 0:
        # exponent uncertainty moves zeta through ydot^(alpha-1)/(alpha+1) (gain re-fitted at each alpha is
        # not propagated: a deliberate first-order approximation, see docs/identification.md)
        dz_da = zeta * (math.log(vmax) - 1.0 / (a + 1.0))
        zeta_sigma = math.hypot(zeta_sigma, dz_da * alpha_sigma)
    return zeta, zeta_sigma
