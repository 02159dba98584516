"""The residual-based covariance every identification shares: Newey-West (HAC) in the frequency domain.

:func:`_hac_covariance` gives the heteroskedasticity-and-autocorrelation-consistent sandwich
``(XᵀX)^-1 S (XᵀX)^-1`` of a least-squares fit's coefficients from its design (or Jacobian) and
residuals; ``HAC_PERIODS`` sets its lags in nominal suspension periods. The restoring-force, the
simulated and the CG-only fits add it to their own propagation of the sensors' noise. Pure numpy;
the covariance is in the squared units of the coefficients.
"""

from __future__ import annotations

import numpy as np

from gearmon.core.arrays import FloatArray

#: Lags of the covariance's Newey-West sum, in nominal suspension periods. [-]
HAC_PERIODS = 1.0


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
