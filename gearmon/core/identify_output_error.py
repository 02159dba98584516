"""A linear strut identified by output error in frequency: the fuselage predicted from the gear record.

:func:`identify_output_error` fits the base-excited transfer ``H = (g s + p) / (s^2 + g s + p)``
from the gear's to the fuselage's acceleration on the band's bins of the two spectra, so that the
fuselage record's noise (a CG IMU moved to a strut far from the CG) is in the output only. It
returns an :class:`~gearmon.core.identify_result.Identification` with ``g = c2/M`` [1/s] and
``p = k2/M`` [1/s^2]; the records are in [m/s^2], rates in [Hz].
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.identify_result import Identification
from gearmon.core.identify_signals import BAND

#: Samples at the record's start whose mean is each record's offset in the output-error fit. [-]
OUTPUT_ERROR_REST = 20


def identify_output_error(
    gear: FloatArray, fuselage: FloatArray, fs: float, fc: float, *, start: tuple[float, float]
) -> Identification:
    """A linear strut identified by output error: the fuselage predicted from the gear, fitted in frequency.

    The equation-error fit of :func:`identify` takes the stroke from the difference of the two
    records, so noise in the fuselage record (a CG IMU moved by the rigid-body transfer to a strut
    far from the CG, whose differentiated gyro noise grows with the lever arm) is in its regressors
    too and biases them towards zero. Here the input is the gear record alone: for a linear strut
    the fuselage is its base-excited response,

        X2''(w) = H(w) X1''(w),   H = (g s + p) / (s^2 + g s + p),   s = i w,

    with ``g = c2/M`` and ``p = k2/M``, and ``(g, p)`` are fitted by nonlinear least squares
    (``scipy.optimize.least_squares``) on the band's bins of the zero-padded spectra (the records
    start and end near rest), so that the fuselage noise is only in the output. Standard errors
    from a heteroskedasticity-consistent sandwich over the bins (the transfer noise is blue), times
    2 for the bins' correlation under the twofold zero padding.

    Parameters
    ----------
    gear, fuselage : numpy.ndarray
        As for :func:`identify`. [m/s^2]
    fs, fc : float
        Rate and nominal suspension frequency. [Hz]
    start : tuple of float
        Starting ``(g, p)``, e.g. the equation-error fit's. [1/s], [1/s^2]
    """
    from scipy.optimize import least_squares

    x1 = np.asarray(gear, dtype=float)
    x2 = np.asarray(fuselage, dtype=float)
    n = x1.size
    k = min(OUTPUT_ERROR_REST, n)
    nfft = 2 * n
    f = np.fft.rfftfreq(nfft, 1.0 / fs)
    band = (f >= BAND[0] * fc) & (f <= min(BAND[1] * fc, 0.45 * fs))
    if np.count_nonzero(band) < 4:
        return Identification(False, reason=f"a {n}-sample record holds too few bins in the band", alpha=1.0)
    s = 2j * math.pi * f[band]
    a1 = np.fft.rfft(x1 - float(np.mean(x1[:k])), nfft)[band]
    a2 = np.fft.rfft(x2 - float(np.mean(x2[:k])), nfft)[band]
    scale = np.array([max(abs(start[0]), 1e-6), max(abs(start[1]), 1e-6)])

    def residual(theta: FloatArray) -> FloatArray:
        g, p = theta
        r = a2 - (g * s + p) / (s * s + g * s + p) * a1
        return np.concatenate([r.real, r.imag])

    try:
        sol = least_squares(residual, scale.copy(), x_scale=scale, bounds=([0.0, 0.0], [np.inf, np.inf]))
    except (ValueError, np.linalg.LinAlgError) as exc:
        return Identification(False, reason=f"the output-error fit failed: {exc}", alpha=1.0)
    return _output_error_result(sol, a2, n)


def _output_error_result(sol: Any, a2: NDArray[Any], n: int) -> Identification:
    """:func:`identify_output_error`'s :class:`Identification` from the solved fit ``sol``
    (``scipy.optimize.OptimizeResult``) and the fuselage's band spectrum ``a2``: the sandwich
    covariance over the bins, the fit quality and the damping ratio ``g / (2 sqrt(p))``. [-]"""
    g, p = (float(v) for v in sol.x)
    if not (sol.success and g > 0 and p > 0):
        return Identification(False, reason="the output-error fit gave no physical strut", alpha=1.0)
    jac, r = sol.jac, sol.fun
    m = r.size // 2
    per_bin = np.concatenate([r[:m] ** 2 + r[m:] ** 2] * 2) / 2.0
    try:
        bread = np.linalg.inv(jac.T @ jac)
    except np.linalg.LinAlgError:
        return Identification(False, reason="the output-error fit is singular: the gear record holds no motion", alpha=1.0)
    cov = 2.0 * bread @ ((jac * per_bin[:, None]).T @ jac) @ bread
    g_sd, p_sd = (math.sqrt(max(float(v), 0.0)) for v in np.diag(cov))
    total = float(np.sum(np.abs(a2) ** 2))
    quality = 1.0 - float(r @ r) / total if total > 0 else math.nan
    w2 = math.sqrt(p)
    zeta = g / (2.0 * w2)
    jz = np.array([1.0 / (2.0 * w2), -g / (4.0 * w2**3)])
    return Identification(
        True,
        alpha=1.0,
        alpha_sigma=0.0,
        damping_per_mass=g,
        damping_per_mass_sigma=g_sd,
        omega2_squared=p,
        omega2_squared_sigma=p_sd,
        frequency=w2 / (2.0 * math.pi),
        frequency_sigma=p_sd / (2.0 * w2) / (2.0 * math.pi),
        zeta2=zeta,
        zeta2_sigma=math.sqrt(max(float(jz @ cov @ jz), 0.0)),
        fit_quality=quality,
        samples=n,
        alpha_fixed=True,
        method="output error",
    )
