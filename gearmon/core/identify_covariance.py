"""The residual-based covariance every identification shares: Newey-West (HAC) in the frequency domain.

:func:`_hac_covariance` gives the heteroskedasticity-and-autocorrelation-consistent sandwich
``(XᵀX)^-1 S (XᵀX)^-1`` of a least-squares fit's coefficients from its design (or Jacobian) and
residuals; ``HAC_PERIODS`` sets its lags in nominal suspension periods. :func:`long_run_covariance`
gives the same ``S`` of any score series in time, for a fit that needs a few rows of the sandwich
only (the joint path's, :mod:`gearmon.core.identify_joint`). The restoring-force, the
simulated and the CG-only fits add it to their own propagation of the sensors' noise. Pure numpy;
the covariance is in the squared units of the coefficients.
"""

from __future__ import annotations

import numpy as np

from gearmon.core.arrays import FloatArray

#: Lags of the covariance's Newey-West sum, in nominal suspension periods. [-]
HAC_PERIODS = 1.0
#: Autocovariance lags summed for a record's low-frequency noise level (:func:`low_frequency_variance`):
#: the CG IMU's transfer to a strut adds the pitch and roll rates' central difference
#: (``np.gradient``), noise whose lag-2 autocovariance is minus half its variance. [-]
NOISE_LAGS = 2


def low_frequency_variance(rest: FloatArray, lags: int = NOISE_LAGS) -> float:
    """The level a record's noise has at frequencies far below its rate, as a white variance: the sum
    of its autocovariances up to ``lags`` (``2 pi`` times its spectral density at zero), from the rest
    samples (their mean removed), between 0 and their variance. [(m/s^2)^2]

    The coefficients of a fit in a band far below the rate, and the integrals of the stroke, see a
    record's noise only there. For white noise it is the variance; for the CG IMU moved to a strut it
    is much less: the differentiated gyros' noise (``x q'``, central differences) has its power near
    half the rate and none at zero, and counting its variance as white made the standard errors of the
    tlog path two to five times too wide (measured in ``tests/test_identification_landings.py``).
    """
    x = np.asarray(rest, dtype=float)
    if x.size < 2:
        return 0.0
    x = x - float(np.mean(x))
    n = x.size
    gamma = [float(x[: n - k] @ x[k:]) / n for k in range(min(lags, n - 1) + 1)]
    return min(max(gamma[0] + 2.0 * sum(gamma[1:]), 0.0), gamma[0])


def _hac_covariance(X: FloatArray, r: FloatArray, lags: int) -> FloatArray:
    """Newey-West ``(XᵀX)^-1 S (XᵀX)^-1``: ``S`` the Bartlett-weighted sum of the autocovariances of
    the scores ``h_t = x_t r_t`` up to ``lags``, evaluated in frequency as ``Hᴴ diag(W) H`` (``W`` the
    lag window's spectrum; zero-padded past the lags: linear, not circular, correlations).

    Heteroskedasticity- and autocorrelation-consistent: the residuals are coloured by the band-pass
    and largest where the regressors are (a stationary residual spectrum alone undercounts them).
    """
    h = X * r[:, None]
    n = h.shape[0]
    lags = int(min(max(lags, 1), n - 1))
    nfft = 1 << int(n + lags).bit_length()
    H = np.fft.rfft(h, nfft, axis=0)  # (bins, k)
    window = np.zeros(nfft)
    w = 1.0 - np.arange(lags + 1) / (lags + 1.0)  # Bartlett
    window[: lags + 1] = w
    window[nfft - lags :] = w[1:][::-1]
    W = np.fft.rfft(window).real
    weight = np.full(W.size, 2.0)  # one-sided spectrum: every bin but DC and Nyquist twice
    weight[0] = weight[-1] = 1.0
    S = np.real((H.conj() * (weight * W)[:, None]).T @ H) / nfft
    bread = np.linalg.inv(X.T @ X)
    return np.asarray(bread @ S @ bread)


def long_run_covariance(scores: FloatArray, lags: int) -> FloatArray:
    """The Bartlett-weighted (Newey-West) long-run covariance of score series, (k, k): the ``S`` of
    :func:`_hac_covariance` for ``scores`` (n, k) in place of its ``x_t r_t``, ``sum_|j|<=L (1 - |j| /
    (L + 1)) sum_t h_t h_(t+j)ᵀ`` with ``L`` the ``lags`` (clipped to 1 .. n - 1 as there). [the
    scores' units squared]

    In time, in O(n k^2): the Bartlett window is the autocorrelation of a box of ``L + 1`` samples
    over ``L + 1``, so ``S = sum_s G_s G_sᵀ / (L + 1)`` with ``G_s`` the sum of the scores ``s - L ..
    s`` (every ``s`` at which the box overlaps the record: the linear, zero-padded correlations of
    the frequency-domain form, which it equals to rounding). The sandwich's rows ``i`` and ``j`` of
    a linear fit are this of the two series ``r_t x_t (XᵀX)^-1 e_i`` and ``... e_j``: a fit that
    needs only those takes two series instead of the design's columns through the FFT.
    """
    h = np.asarray(scores, dtype=float)
    if h.ndim == 1:
        h = h[:, None]
    n, k = h.shape
    lags = int(min(max(lags, 1), n - 1))
    # e[i] is the sum of the first clip(i - lags, 0, n) scores
    e = np.zeros((n + 2 * lags + 1, k))
    np.cumsum(h, axis=0, out=e[lags + 1 : n + lags + 1])
    e[n + lags + 1 :] = e[n + lags]
    g = e[lags + 1 :] - e[: n + lags]  # the box's sums, s = 0 .. n + lags - 1
    return np.asarray(g.T @ g / (lags + 1.0))
