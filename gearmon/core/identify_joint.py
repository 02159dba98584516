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

The algebra (the estimator's, in fewer operations): each least squares from an upper triangular
factor ``R`` of its design with the target appended, ``Rᵀ R`` the design's Gram matrix: the
Cholesky factor of the Gram matrix (summed over blocks of ``GRAM_BLOCK`` samples, each product small
enough that OpenBLAS keeps it on one thread, where ``lstsq`` on a 3000-row design spent twice its
wall time in CPU on two cores), the coefficients from its top block corrected once by the residual
(the corrected semi-normal equations: the accuracy of a QR's while the scaled columns' squared
condition times epsilon is below ``GRAM_CONDITION``), or, above that or where the Cholesky fails,
Householder QR of blocks of rows
(:func:`_r_factor`). The rank is read from the block's singular values as ``numpy.linalg.lstsq``
reads it (``rcond`` the machine epsilon times the larger dimension), and of the HAC sandwich only
the two rows the damper and spring coefficients need
(:func:`gearmon.core.identify_covariance.long_run_covariance` of two score series, not the FFT of
every column). The fits of one strut that differ only in nuisance columns and fit on the same
samples (:func:`fit_working_nested`) share one factor: its leading ``m`` x ``m`` block is the
factor of the design's first ``m`` columns, so each nested fit is a leading block of it. Readings
agree with the column-by-column ``lstsq`` and FFT sandwich to rounding (scripts/bench_rigid.py's
notes).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.identify_covariance import HAC_PERIODS, long_run_covariance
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
    a = float(alpha) if alpha is not None else _searched_alpha(design)
    return _fits(sig, fc, design, [design.A.shape[0] - 1], (a, alpha is not None))[0][0]


def fit_working_nested(
    base: StrokeSignals,
    rows: FloatArray,
    specs: Sequence[tuple[Sequence[int], bool]],
    fc: float,
    alpha: float | None,
    part: FloatArray | None = None,
) -> tuple[list[Identification], float]:
    """:func:`fit_working` of each variant of ``base`` in ``specs``: the variant's nuisance rows are
    ``rows`` [any] at its indices, then ``base``'s own, and its ``hanging`` flag its. Equal to
    ``[fit_working(replace(base, nuisance=vstack([rows[list(r)], base.nuisance])), fc, alpha,
    hanging=h) for r, h in specs]`` to rounding; the variants fitted on the same samples whose rows
    nest (each holds the rows of the smaller ones) share one triangular factor, their design's
    columns ordered so that each is a leading block of it (see the module notes). The exponent
    ``alpha`` [-] searched (None), or variants that do not nest, are fitted one by one.

    With the fits, :func:`damper_gain` of the first variant for the target ``part`` (the records'
    grid [m/s^2]) at the first fit's exponent, from the same factor [m/s^2 (s/m)^alpha]; NaN
    without ``part`` or where the first variant is not identified."""
    fits: list[Identification | None] = [None] * len(specs)
    gain = math.nan
    for hanging in dict.fromkeys(h for _, h in specs):
        members = sorted((i for i, (_, h) in enumerate(specs) if h == hanging), key=lambda i: len(specs[i][0]))
        order: list[int] = []
        for i in members:
            r = [int(j) for j in specs[i][0]]
            if alpha is None or len(set(r)) != len(r) or not set(order) <= set(r):
                order = []
                break
            order += [j for j in r if j not in order]
        else:
            design = _design(base, fc, hanging, rows[order])
            own = base.nuisance.shape[0]  # the kept nuisance columns: base's first, then the rows in ``order``
            if isinstance(design, str):
                group = [Identification(False, reason=design)] * len(members)
            else:
                fixed = 5 + int(np.count_nonzero(design.keep[:own]))
                m = [fixed + int(np.count_nonzero(design.keep[own : own + len(specs[i][0])])) for i in members]
                assert alpha is not None  # a searched exponent is fitted variant by variant
                group, R, refined = _fits(base, fc, design, m, (float(alpha), True))
                first = members.index(0) if 0 in members else -1
                if part is not None and first >= 0 and group[first].identified:
                    gain = _part_gain(design, R, m[first], np.asarray(part, dtype=float)[design.used], float(alpha), refined)
            for i, fit in zip(members, group, strict=True):
                fits[i] = fit
            continue
        for i in members:
            variant = dataclasses.replace(base, nuisance=np.vstack([rows[list(specs[i][0])], base.nuisance]))
            fit = fits[i] = fit_working(variant, fc, alpha, hanging=hanging)
            if i == 0 and part is not None and fit.identified:
                gain = damper_gain(variant, fc, fit.alpha, part, hanging=hanging)
    return [f for f in fits if f is not None], gain


def _part_gain(design: _Design, R: FloatArray | None, m: int, v: FloatArray, alpha: float, refined: bool) -> float:
    """The damper coefficient per sprung mass [m/s^2 (s/m)^alpha] that the least squares of another
    target ``v`` (on the fitted samples [m/s^2]) on ``design``'s first ``m`` columns give, from the
    factor ``R`` of its Gram matrix (``refined``: the well-conditioned Cholesky factor, corrected
    once by the residual; else the columns are solved again, :func:`_least_squares`)."""
    Xt = design.A[:m]
    if R is None or not refined:
        b = _least_squares(np.vstack([Xt, v]))[0]
    else:
        inverse = np.linalg.inv(R[:m, :m])
        b = inverse @ (inverse.T @ (Xt @ v))
        b = b + inverse @ (inverse.T @ (Xt @ (v - b @ Xt)))
    return -float(b[0]) / design.vmax**alpha


def _searched_alpha(design: _Design) -> float:
    """The damper exponent of least residual over ``ALPHA_RANGE`` (step ``ALPHA_STEP``), refined by a
    parabola through the best and its neighbours. [-]"""
    alphas = list(np.round(np.arange(ALPHA_RANGE[0], ALPHA_RANGE[1] + 1e-9, ALPHA_STEP), 6))
    rss = np.array([_least_squares(_at_exponent(design, a))[1] for a in alphas])
    i = int(np.argmin(rss))
    a_best = float(alphas[i])
    if 0 < i < len(alphas) - 1:
        den = rss[i - 1] - 2.0 * rss[i] + rss[i + 1]
        if den > 0:
            a_best = alphas[i] + 0.5 * ALPHA_STEP * (rss[i - 1] - rss[i + 1]) / den
    return float(a_best)


def _fits(
    sig: StrokeSignals, fc: float, design: _Design, sizes: list[int], exponent: tuple[float, bool]
) -> tuple[list[Identification], FloatArray, bool]:
    """The fits of ``design``'s target on its first ``m`` columns for each ``m`` in ``sizes``, at the
    damper exponent ``exponent`` (its value [-] and whether it was fixed): one factor for all, the
    Cholesky factor of the Gram matrix where it is well conditioned, else the QR's (module notes);
    with the factor and whether it is the Cholesky's."""
    A = _at_exponent(design, exponent[0])
    total = float(np.sum((design.y - np.mean(design.y)) ** 2))
    R = _cholesky_factor(A)
    refine, full = _well_conditioned(R[:-1, :-1], A.shape[1]) if R is not None else (False, False)
    if not refine or R is None:
        R = _r_factor(A.T)
    # the leading blocks of a triangular factor's inverse are its leading blocks' inverses
    inverse = np.asarray(np.linalg.inv(R[:-1, :-1]), dtype=np.float64) if refine else None
    fits = [_identified(sig, fc, design, R, m, exponent, total, inverse=inverse, full=full) for m in sizes]
    return fits, R, refine


def _collinear() -> Identification:
    """A fit whose columns are collinear."""
    return Identification(False, reason="the force law's columns are collinear on the fitted samples (no unique fit)")


def _identified(
    sig: StrokeSignals,
    fc: float,
    design: _Design,
    R: FloatArray,
    m: int,
    exponent: tuple[float, bool],
    total: float,
    *,
    inverse: FloatArray | None,
    full: bool,
) -> Identification:
    """The fit of ``design``'s target on its first ``m`` columns (at the exponent ``exponent``: its
    value [-] and whether it was fixed) from ``R``, an upper triangular factor of the columns with
    the target appended (``total`` the target's sum of squares about its mean [(m/s^2)^2]):
    coefficients, the rank as ``lstsq`` reads it (``full``: known full, :func:`_well_conditioned`),
    fit quality, and the damper's and spring's HAC covariance (see the module notes). ``inverse``:
    the inverse of the factor's columns' block for a Gram matrix's factor (its leading block is
    this fit's), the coefficients then corrected once by the residual; None: a QR's."""
    a, fixed = exponent
    A = design.A
    n = A.shape[1]
    refine = inverse is not None
    if R.shape[0] < m:
        return _collinear()
    if not (full or _full_rank(R[:m, :m], n)):
        return _collinear()
    assert sig.in_contact is not None  # _design checked it
    fs, k, vmax, y = sig.fs, int(np.count_nonzero(sig.in_contact > 0)), design.vmax, design.y
    inv = inverse[:m, :m] if inverse is not None else np.linalg.inv(R[:m, :m])
    beta = inv @ R[:m, -1]
    Xt = A[:m]  # the columns as rows (m, n)
    r = y - beta @ Xt
    if refine:  # the corrected semi-normal equations: one step on the residual
        beta = beta + inv @ (inv.T @ (Xt @ r))
        r = y - beta @ Xt
    r_ss = float(r @ r)
    quality = 1.0 - r_ss / total if total > 0 else math.nan
    # rows 0 and 1 of (XᵀX)^-1 = R^-1 R^-T: the sandwich's damper and spring rows from two score series
    bread = inv[:2] @ inv.T
    cov = long_run_covariance((bread @ Xt).T * r[:, None], round(HAC_PERIODS * fs / fc))
    gain = -float(beta[0]) / vmax**a
    p = float(beta[1])
    # _damping_ratio reads the spring's coefficient with the quarter-car path's sign
    cov_b = cov * np.array([[1.0, -1.0], [-1.0, 1.0]])
    return _physical(
        (gain, cov[0, 0] / vmax ** (2 * a), p, cov[1, 1], vmax, 0.0),
        (a, 0.0, fixed),
        lambda: _damping_ratio(gain, p, vmax, a, cov_b, 0.0, np.zeros(2), None),
        quality,
        k,
    )


@dataclasses.dataclass(frozen=True)
class _Design:
    """The fitted samples' regressors and target (:func:`_design`)."""

    #: (p + 1, n): the damper's column (row 0, :func:`_at_exponent`), -law(s), 1, t, t^2, the kept
    #: nuisance rows, the target [-], [m], [-], [any], [m/s^2]
    A: FloatArray
    u: FloatArray  # stroke velocity over its peak, zero where the strut hangs [-]
    vmax: float  # the peak stroke velocity [m/s]
    keep: BoolArray  # which of the nuisance rows were kept (not constant on the fitted samples) [-]
    used: NDArray[np.intp]  # the fitted samples, indices into the record [-]

    @property
    def y(self) -> FloatArray:
        """The target on the fitted samples. [m/s^2]"""
        return self.A[-1]


def _design(sig: StrokeSignals, fc: float, hanging: bool = False, more: FloatArray | None = None) -> _Design | str:
    """The fitted samples' columns as rows: the damper's (left to :func:`_at_exponent`), ``-law(s), 1,
    t, t^2``, the nuisance rows (``sig``'s, then ``more``'s; one constant on the samples left out),
    then the target [m/s^2]; with the stroke velocity over its peak ``u`` [-] (zero where the strut
    hangs) and the peak stroke velocity [m/s]; or why the strut cannot be fitted. ``hanging``: the
    samples where the leg hangs (:func:`_hanging`) are fitted too (see the module notes)."""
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
    used = np.flatnonzero(working | _hanging(sig.in_contact, working, fs) if hanging else working)
    n = used.size
    t = used / fs
    t = t / max(float(t[-1]), 1e-12)
    sources = [np.asarray(x, dtype=float) for x in (sig.nuisance, more) if x is not None and x.size]
    rows = sum(x.shape[0] for x in sources)
    A = np.empty((6 + rows, n))  # the nuisance rows gathered in place, the constant ones then dropped
    A[1], A[2], A[3], A[4] = -sig.spring_column[used], 1.0, t, t * t
    at = 5
    for x in sources:
        np.take(x, used, axis=1, out=A[at : at + x.shape[0]])
        at += x.shape[0]
    keep = _varying(A[5:at])
    p = 5 + int(np.count_nonzero(keep))
    if p < at:
        A[5:p] = A[5:at][keep]
    A = A[: p + 1]
    A[p] = sig.fuselage[used]
    u = np.where(working[used], sig.velocity_raw[used], 0.0) / vmax
    return _Design(A, u, vmax, np.asarray(keep, dtype=bool), used)


#: Rows whose largest magnitude is below this have their spread computed in full by :func:`_varying`. [any]
_TINY = 1e-100


def _varying(rows: FloatArray) -> BoolArray:
    """``numpy.std(rows, axis=1) > 0``: which rows are not constant, read from their range where that
    decides it (unequal values of a row not tiny have a positive spread; an all-zero row none) and
    from ``numpy.std`` for the other rows (a constant non-zero row may keep a spread of rounding). [-]"""
    if not rows.size:
        return np.zeros(rows.shape[0], dtype=bool)
    hi, lo = np.max(rows, axis=1), np.min(rows, axis=1)
    keep = hi > lo
    unsure = ((hi == lo) & (hi != 0.0)) | (keep & (np.maximum(np.abs(hi), np.abs(lo)) < _TINY))
    if np.any(unsure):
        keep[unsure] = np.std(rows[unsure], axis=1) > 0
    return np.asarray(keep, dtype=bool)


def _at_exponent(design: _Design, alpha: float) -> FloatArray:
    """``design``'s columns with the damper's, ``phi_alpha(u) = sign(u) |u|^alpha``, in row 0 (set in place). [-]"""
    design.A[0] = np.sign(design.u) * np.abs(design.u) ** alpha
    return design.A


#: Hanging samples this close to a working one are left out: the tire may carry the leg topped
#: out there (before the strut breaks out, after it tops out with the tire still down). [s]
HANGING_GUARD = 0.1


def _hanging(in_contact: FloatArray, working: BoolArray, fs: float) -> BoolArray:
    """Samples where the leg hangs topped out (``in_contact`` 0), ``HANGING_GUARD`` [s] or more from a
    working sample; ``fs`` the rate [Hz]."""
    g = max(1, round(HANGING_GUARD * fs))
    # working samples within g of each sample, from a running count (exact in integers)
    running = np.cumsum(working, dtype=np.int64)
    count = np.concatenate([np.zeros(g + 1, dtype=np.int64), running, np.full(g, running[-1] if running.size else 0)])
    near = count[2 * g + 1 :] - count[: working.size] > 0
    return np.asarray((in_contact == 0) & ~near)


def damper_gain(sig: StrokeSignals, fc: float, alpha: float, target: FloatArray, *, hanging: bool = False) -> float:
    """The damper coefficient per sprung mass, ``a2 / M`` [m/s^2 (s/m)^alpha], that :func:`fit_working`'s
    least squares at the exponent ``alpha`` give for another ``target`` on ``sig``'s working samples
    and columns (the fit is linear in its target: a part of the force gives its part of the
    coefficient); NaN where nothing can be fitted."""
    design = _design(dataclasses.replace(sig, fuselage=np.asarray(target, dtype=float)), fc, hanging)
    if isinstance(design, str):
        return math.nan
    b, _, _ = _least_squares(_at_exponent(design, alpha))
    return -float(b[0]) / design.vmax**alpha


def _least_squares(A: FloatArray) -> tuple[FloatArray, float, bool]:
    """Least squares of the last row of ``A`` (p + 1, n) on the others: coefficients, residual sum
    of squares and whether the columns have full rank (rank-deficient: ``lstsq``'s minimum-norm
    solution), as :func:`_identified` solves it. [units of y / X], [y^2], [-]"""
    p, n = A.shape[0] - 1, A.shape[1]
    X, y = A[:p], A[p]
    b: FloatArray | None = None
    R = _cholesky_factor(A)
    refine = R is not None and _well_conditioned(R[:p, :p], n)[0]
    if not refine or R is None:
        R = _r_factor(A.T)
    if R.shape[0] >= p and _full_rank(R[:p, :p], n):
        inverse = np.linalg.inv(R[:p, :p])
        b = inverse @ R[:p, -1]
        if refine:
            b = b + inverse @ (inverse.T @ (X @ (y - b @ X)))
    full = b is not None
    if b is None:
        b = np.linalg.lstsq(X.T, y, rcond=None)[0]
    r = y - b @ X
    return np.asarray(b, dtype=np.float64), float(r @ r), full


def _full_rank(block: FloatArray, n: int) -> bool:
    """Whether the square triangular factor ``block`` of an ``n``-row design has full rank as
    ``numpy.linalg.lstsq`` (``rcond=None``) reads the design: every singular value above the machine
    epsilon times ``max(n, p)`` times the largest (the factor's singular values are the design's)."""
    s = np.linalg.svd(block, compute_uv=False)
    return bool(s.size and s[-1] > np.finfo(float).eps * max(n, block.shape[0]) * s[0])


#: Samples per block of :func:`_cholesky_factor`'s Gram matrix: a block's product of up to 20
#: columns stays below OpenBLAS's threshold for threading (about 262 000 multiply-adds). [-]
GRAM_BLOCK = 512
#: The Gram matrix's factor is taken while the machine epsilon times the squared condition of the
#: fit's columns, each scaled to unit norm, is below this, else Householder QR: the coefficients,
#: corrected once, then agree with QR's, and the covariance's ``(XᵀX)^-1`` (as the former
#: ``inv(X.T @ X)``) within about this, relative (the coupled world's designs: 2e-12 to 1e-8). [-]
GRAM_CONDITION = 1e-8


def _well_conditioned(block: FloatArray, n: int) -> tuple[bool, bool]:
    """Whether the ``n`` rows' columns whose Gram matrix's factor is ``block`` (square, upper
    triangular), scaled to unit norm, have ``eps cond^2`` below ``GRAM_CONDITION`` (the leading
    blocks' too: a subset of scaled columns is no worse conditioned); and whether every leading
    block then has full rank as ``lstsq`` reads it, with ten times its margin: the unscaled
    columns' singular values span at most the scaled condition times the columns' norms' span. [-]"""
    norms = np.sqrt(np.sum(block * block, axis=0))
    if not np.all(norms > 0):
        return False, False
    s = np.linalg.svd(block / norms, compute_uv=False)
    eps = np.finfo(float).eps
    if not (s[-1] > 0 and (s[0] / s[-1]) ** 2 * eps < GRAM_CONDITION):
        return False, False
    return True, bool(float(np.min(norms) / np.max(norms)) * float(s[-1] / s[0]) > 10.0 * eps * max(n, block.shape[0]))


def _cholesky_factor(A: FloatArray) -> FloatArray | None:
    """The upper triangular ``R`` with ``Rᵀ R = A Aᵀ`` (``A`` the columns as rows, (p, n)) from the
    Gram matrix summed over blocks of ``GRAM_BLOCK`` samples; None where it is not positive definite."""
    G = np.zeros((A.shape[0], A.shape[0]))
    for i in range(0, A.shape[1], GRAM_BLOCK):
        B = A[:, i : i + GRAM_BLOCK]
        G += B @ B.T
    try:
        return np.asarray(np.linalg.cholesky(G).T)
    except np.linalg.LinAlgError:
        return None


#: Rows of a block of :func:`_r_factor`'s QR: a block's Householder steps on ``QR_BLOCK`` x ``p``
#: stay below OpenBLAS's threshold for threading its matrix-vector products (about 9200 elements)
#: for up to 36 columns. [-]
QR_BLOCK = 256


def _r_factor(A: FloatArray) -> FloatArray:
    """The upper triangular factor ``R`` of ``A = Q R`` (``numpy.linalg.qr``'s, up to the signs of its
    rows) by Householder QR of blocks of ``QR_BLOCK`` rows, then of their factors stacked (the tall
    skinny QR: the same backward stability), each block's call on one thread. [units of A]"""
    R = np.asarray(A, dtype=float)
    p = R.shape[1]
    while R.shape[0] > QR_BLOCK and 2 * p <= QR_BLOCK:
        n = R.shape[0]
        blocks = -(-n // QR_BLOCK)
        padded = np.zeros((blocks * QR_BLOCK, p))  # zero rows change no factor
        padded[:n] = R
        R = np.asarray(np.linalg.qr(padded.reshape(blocks, QR_BLOCK, p), mode="r")).reshape(-1, p)
    return np.asarray(np.linalg.qr(R, mode="r"))


__all__ = ["GRAM_BLOCK", "MIN_WORKING_SAMPLES", "QR_BLOCK", "damper_gain", "fit_working", "fit_working_nested"]
