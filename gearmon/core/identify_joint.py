"""A strut of a rigid airframe fitted against its own force, where it works: the joint path's force-law fit.

On a rigid airframe each leg hangs topped out before the touchdown, works while its tire is on the
runway, and tops out again in every bounce; lift keeps the airframe light for seconds. The strut's
force (recovered from the body's motion, :mod:`gearmon.core.rigid_body`) obeys its force law only
while it works:

    F / M = -(a2 / M) phi_alpha(y') + kappa (k2 / M) law(s) + nuisance           (s > TOPPED_OUT_STROKE)

with ``y'`` the extension rate, ``s`` the compression from full extension (both from the two
accelerometers, re-zeroed where the leg is topped out,
:func:`gearmon.core.identify_signals.with_target`), ``law`` the airframe's spring (a gas spring
from its charge, or linear) over its nominal tangent stiffness ``k2`` at the static position, and
``kappa`` the spring's scale (the gas charge, or the linear spring's stiffness, relative to
nominal). Where it hangs, the stop's force (the leg's weight and inertia, the stop's own
transients at every top-out) follows no law worth fitting, so the force law's columns are zero
there; the least squares run unfiltered on the working samples and, optionally, on the hanging
ones away from them (``HANGING_GUARD``), where the recovered force is the leg's weight and inertia
(two columns of the stop: a constant and the gear record) plus the aerodynamics, so that the
aerodynamic columns are fitted where the strut does not hide them too (before the touchdown and in
every bounce). The band-pass of the quarter-car path
(:mod:`gearmon.core.identify_restoring`) would smear the top-out transients into them. The nuisance
columns take a constant, a drift ``t`` and ``t^2`` and the aerodynamic states the caller gives
(the airframe's heave velocity, pitch and roll angles and rates: lift and moments change within
the struts' band).

Standard errors: the fitted samples' residuals with a HAC (Newey-West) covariance, lags over
``HAC_PERIODS`` nominal periods. SI throughout: [m/s^2], [m/s], [m], [Hz].
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.identify_covariance import HAC_PERIODS, _hac_covariance
from gearmon.core.identify_restoring import ALPHA_RANGE, ALPHA_STEP, _damping_ratio, _physical
from gearmon.core.identify_result import Identification
from gearmon.core.identify_signals import StrokeSignals

#: A boolean mask (any shape). [-]
BoolArray = NDArray[np.bool_]

#: Fewer working samples than this, or than half a nominal period's worth, identify nothing. [-]
MIN_WORKING_SAMPLES = 32
#: ... or than this many nominal periods. [-]
MIN_WORKING_PERIODS = 0.25


def fit_working(sig: StrokeSignals, fc: float, alpha: float | None, *, hanging: bool = False) -> Identification:
    """The force law fitted on ``sig``'s working samples (see the module notes): ``sig`` from
    :func:`~gearmon.core.identify_signals.with_target` with a spring law; ``alpha`` the damper
    exponent, None to search ``ALPHA_RANGE``; ``hanging``: with the samples where the leg hangs.
    ``omega2_squared`` is ``kappa k2 / M``."""
    design = _design(sig, fc, hanging)
    if isinstance(design, str):
        return Identification(False, reason=design)
    u, others, y, vmax = design
    assert sig.in_contact is not None  # _design checked it
    fs, k = sig.fs, int(np.count_nonzero(sig.in_contact > 0))  # the working samples: the strut's time at work
    alphas = (
        [float(alpha)] if alpha is not None else list(np.round(np.arange(ALPHA_RANGE[0], ALPHA_RANGE[1] + 1e-9, ALPHA_STEP), 6))
    )
    fits = [_solve(u, a, others, y) for a in alphas]
    rss = np.array([f[1] for f in fits])
    i = int(np.argmin(rss))
    a_best = alphas[i]
    if 0 < i < len(alphas) - 1:
        den = rss[i - 1] - 2.0 * rss[i] + rss[i + 1]
        if den > 0:
            a_best = alphas[i] + 0.5 * ALPHA_STEP * (rss[i - 1] - rss[i + 1]) / den
    X = _columns(u, a_best, others)
    beta, r_ss, full = fits[i] if a_best == alphas[i] else _solve(u, a_best, others, y)
    if not full:
        return Identification(False, reason="the force law's columns are collinear on the fitted samples (no unique fit)")
    r = y - X @ beta
    total = float(np.sum((y - np.mean(y)) ** 2))
    quality = 1.0 - r_ss / total if total > 0 else math.nan
    cov = _hac_covariance(X, r, round(HAC_PERIODS * fs / fc))
    gain = -float(beta[0]) / vmax**a_best
    p = float(beta[1])
    cov_b = cov.copy()
    cov_b[1, :] *= -1.0  # _damping_ratio reads the spring's coefficient with the quarter-car path's sign
    cov_b[:, 1] *= -1.0
    return _physical(
        (gain, cov[0, 0] / vmax ** (2 * a_best), p, cov[1, 1], vmax, 0.0),
        (a_best, 0.0, alpha is not None),
        lambda: _damping_ratio(gain, p, vmax, a_best, cov_b, 0.0, np.zeros(2), None),
        quality,
        k,
    )


def _design(sig: StrokeSignals, fc: float, hanging: bool = False) -> tuple[FloatArray, FloatArray, FloatArray, float] | str:
    """The fitted samples' stroke velocity over its peak ``u`` [-] (zero where the strut hangs), the
    columns besides the damper's (``-law(s), 1, t, t^2, nuisance...``), the target [m/s^2] and the
    peak stroke velocity [m/s]; or why the strut cannot be fitted. ``hanging``: the samples where
    the leg hangs (:func:`_hanging`) are fitted too (see the module notes)."""
    assert sig.in_contact is not None and sig.spring_column is not None
    working: BoolArray = sig.in_contact > 0
    fs = sig.fs
    k = int(np.count_nonzero(working))
    if k < max(MIN_WORKING_SAMPLES, round(MIN_WORKING_PERIODS * fs / fc)):
        return f"the strut worked for only {k / fs:.2f} s of the record (topped out the rest)"
    v = sig.velocity_raw[working]
    vmax = float(np.max(np.abs(v)))
    if not vmax > 0:
        return "the strut did not move (no stroke velocity)"
    used = working | _hanging(sig.in_contact, working, fs) if hanging else working
    n = int(np.count_nonzero(used))
    t = np.flatnonzero(used) / fs
    t = t / max(float(t[-1]), 1e-12)
    extra = sig.nuisance[:, used] if sig.nuisance.size else np.empty((0, n))
    keep = np.std(extra, axis=1) > 0 if extra.size else np.zeros(0, dtype=bool)
    others = np.vstack([-sig.spring_column[used], np.ones(n), t, t * t, extra[keep]]).T
    u = np.where(working, sig.velocity_raw, 0.0)[used] / vmax
    return u, others, sig.fuselage[used], vmax


#: Hanging samples this close to a working one are left out: the tire may carry the leg topped
#: out there (before the strut breaks out, after it tops out with the tire still down). [s]
HANGING_GUARD = 0.1


def _hanging(in_contact: FloatArray, working: BoolArray, fs: float) -> BoolArray:
    """Samples where the leg hangs topped out (``in_contact`` 0), ``HANGING_GUARD`` [s] or more from a
    working sample; ``fs`` the rate [Hz]."""
    g = max(1, round(HANGING_GUARD * fs))
    near = np.convolve(working.astype(float), np.ones(2 * g + 1), mode="same") > 0
    return np.asarray((in_contact == 0) & ~near)


def damper_gain(sig: StrokeSignals, fc: float, alpha: float, target: FloatArray, *, hanging: bool = False) -> float:
    """The damper coefficient per sprung mass, ``a2 / M`` [m/s^2 (s/m)^alpha], that :func:`fit_working`'s
    least squares at the exponent ``alpha`` give for another ``target`` on ``sig``'s working samples
    and columns (the fit is linear in its target: a part of the force gives its part of the
    coefficient); NaN where nothing can be fitted."""
    design = _design(dataclasses.replace(sig, fuselage=np.asarray(target, dtype=float)), fc, hanging)
    if isinstance(design, str):
        return math.nan
    u, others, y, vmax = design
    b, _, _ = _solve(u, alpha, others, y)
    return -float(b[0]) / vmax**alpha


def _columns(u: FloatArray, alpha: float, others: FloatArray) -> FloatArray:
    """``[phi_alpha(u), -law(s), 1, t, t^2, nuisance...]`` on the working samples."""
    return np.column_stack([np.sign(u) * np.abs(u) ** alpha, others])


def _solve(u: FloatArray, alpha: float, others: FloatArray, y: FloatArray) -> tuple[FloatArray, float, bool]:
    """Least squares of ``y`` on :func:`_columns`: coefficients, residual sum of squares and whether
    the columns have full rank."""
    X = _columns(u, alpha, others)
    b, _, rank, _ = np.linalg.lstsq(X, y, rcond=None)
    r = y - X @ b
    return np.asarray(b, dtype=np.float64), float(r @ r), bool(rank == X.shape[1])


__all__ = ["MIN_WORKING_SAMPLES", "damper_gain", "fit_working"]
