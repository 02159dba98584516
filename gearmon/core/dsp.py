"""Band-pass filtering and the damping efficiency index (eq. 16 of the paper).

The index is the absolute correlation coefficient of the gear (unsprung) and fuselage (sprung)
accelerations after both are band-pass filtered around the suspension frequency
``f_c = omega2 / 2 pi``. The paper asks for "an octave band-pass filter with central frequency f_c
and bandwidth about 0.7 f_c". Two readings are offered, chosen by name (``FILTERS``):

* ``"brickwall"`` (default): keep the FFT bins of the whole record in
  ``[f_c (1 - h), f_c (1 + h)]`` with ``h = 0.35``; this reproduces Table 1 within 0.003;
* ``"butterworth"``: a 2nd-order Butterworth band-pass over the octave ``[f_c/sqrt 2, f_c sqrt 2]``
  run forward and backward (zero phase); it misses Table 1 by up to about 0.04.

References
----------
T. Sireteanu, A.-M. Mitu, G. Ghita, *Condition monitoring of vehicle dampers using shock
excitation*, eq. (16), Table 1.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, SamplingError, SignalError

#: Half-width of the analysis band relative to f_c (bandwidth 0.7 f_c). [-]
DEFAULT_HALF_WIDTH = 0.35
#: The sampling rate must be at least this many times the top of the band. [-]
SAMPLES_PER_TOP_PERIOD = 4.0
#: In-band energy below this fraction of the record's energy counts as none (rounding only). [-]
NO_ENERGY = 1e-20
#: The record must hold at least this many periods of f_c. [-]
MIN_PERIODS = 5.0


def band_edges(fc: float, half_width: float = DEFAULT_HALF_WIDTH) -> tuple[float, float]:
    """Edges ``(f_c (1 - h), f_c (1 + h))`` of the analysis band. [Hz]

    Parameters
    ----------
    fc : float
        Centre frequency. [Hz]
    half_width : float
        Half-width relative to ``fc``, ``0 < h < 1``. [-]
    """
    if not (np.isfinite(fc) and fc > 0):
        raise ParameterError(f"band centre f_c must be positive Hz, got {fc!r}")
    if not 0 < half_width < 1:
        raise ParameterError(f"band half-width must lie in (0, 1) of f_c, got {half_width!r}")
    return fc * (1.0 - half_width), fc * (1.0 + half_width)


def required_sampling_rate(fc: float, half_width: float = DEFAULT_HALF_WIDTH) -> float:
    """Lowest sampling rate gearmon accepts for a band around ``fc``: 4 x the top edge. [Hz]

    Parameters
    ----------
    fc : float
        Centre frequency. [Hz]
    half_width : float
        Half-width relative to ``fc``. [-]
    """
    return SAMPLES_PER_TOP_PERIOD * band_edges(fc, half_width)[1]


def check_sampling(fs: float, n_samples: int, fc: float, half_width: float = DEFAULT_HALF_WIDTH, name: str = "signal") -> None:
    """Raise unless a record of ``n_samples`` at ``fs`` can resolve the band around ``fc``.

    The rate must reach ``SAMPLES_PER_TOP_PERIOD`` times the band top (:class:`SamplingError`, whose
    message says "not assessable at N Hz, needs M Hz") and the record must hold ``MIN_PERIODS``
    periods of ``fc`` (:class:`SignalError`).

    Parameters
    ----------
    fs : float
        Sampling rate. [Hz]
    n_samples : int
        Record length. [samples]
    fc : float
        Band centre. [Hz]
    half_width : float
        Band half-width relative to ``fc``. [-]
    name : str
        What the signal is, for the message.
    """
    if not (np.isfinite(fs) and fs > 0):
        raise ParameterError(f"sampling rate must be positive Hz, got {fs!r}")
    need = required_sampling_rate(fc, half_width)
    if fs < need:
        raise SamplingError(
            f"{name}: not assessable at {fs:g} Hz, needs {need:g} Hz "
            f"({SAMPLES_PER_TOP_PERIOD:g} x the band top {band_edges(fc, half_width)[1]:.3g} Hz)"
        )
    duration = n_samples / fs
    if duration < MIN_PERIODS / fc:
        raise SignalError(
            f"{name}: record of {duration:.3g} s is shorter than {MIN_PERIODS:g} periods of "
            f"f_c = {fc:.3g} Hz ({MIN_PERIODS / fc:.3g} s)"
        )


def check_record(x: FloatArray, fs: float, fc: float, half_width: float = DEFAULT_HALF_WIDTH, name: str = "signal") -> None:
    """Raise a :class:`SignalError` unless ``x`` can be analysed in the band around ``fc``.

    Parameters
    ----------
    x : numpy.ndarray
        Samples, time on the last axis. [m/s^2]
    fs : float
        Sampling rate. [Hz]
    fc : float
        Band centre. [Hz]
    half_width : float
        Band half-width relative to ``fc``. [-]
    name : str
        What the signal is, for the message.
    """
    if x.ndim == 0:
        raise SignalError(f"{name}: expected an array of samples, got a scalar")
    check_sampling(fs, x.shape[-1], fc, half_width, name)
    if not np.all(np.isfinite(x)):
        bad = int(np.count_nonzero(~np.isfinite(x)))
        raise SignalError(f"{name}: {bad} sample(s) are NaN or infinite")


def band_mask(n: int, fs: float, fc: float, half_width: float = DEFAULT_HALF_WIDTH) -> NDArray[np.bool_]:
    """Which ``rfft`` bins of an ``n``-sample record lie in the band (edges included).

    Parameters
    ----------
    n : int
        Record length in samples. [-]
    fs : float
        Sampling rate. [Hz]
    fc : float
        Band centre. [Hz]
    half_width : float
        Band half-width relative to ``fc``. [-]
    """
    lo, hi = band_edges(fc, half_width)
    f = np.fft.rfftfreq(n, 1.0 / fs)
    # relative tolerance so that an edge falling on a bin up to rounding is kept
    tol = 1e-9 * fs
    return (f >= lo - tol) & (f <= hi + tol)


def _brickwall(x: FloatArray, fs: float, fc: float, half_width: float) -> FloatArray:
    n = x.shape[-1]
    spec = np.fft.rfft(x, axis=-1)
    spec[..., ~band_mask(n, fs, fc, half_width)] = 0.0
    return np.fft.irfft(spec, n=n, axis=-1)


def _butterworth(x: FloatArray, fs: float, fc: float, half_width: float) -> FloatArray:
    # an octave band, as the paper names it; half_width is not used by this reading
    from scipy import signal

    sos = signal.butter(2, [fc / math.sqrt(2.0), fc * math.sqrt(2.0)], btype="bandpass", fs=fs, output="sos")
    return signal.sosfiltfilt(sos, x, axis=-1)


#: Band-pass filters by name: ``f(x, fs, fc, half_width) -> filtered x``.
FILTERS: dict[str, Callable[[FloatArray, float, float, float], FloatArray]] = {
    "brickwall": _brickwall,
    "butterworth": _butterworth,
}


def bandpass(
    x: ArrayLike, fs: float, fc: float, *, filter: str = "brickwall", half_width: float = DEFAULT_HALF_WIDTH
) -> FloatArray:
    """Band-pass ``x`` around ``fc`` (time on the last axis).

    Parameters
    ----------
    x : array
        Samples. [any unit; returned in the same]
    fs : float
        Sampling rate. [Hz]
    fc : float
        Band centre. [Hz]
    filter : str
        A key of ``FILTERS``.
    half_width : float
        Band half-width relative to ``fc`` (``"brickwall"``). [-]
    """
    try:
        fn = FILTERS[filter]
    except KeyError:
        raise ParameterError(f"unknown band-pass filter {filter!r}; choose one of {sorted(FILTERS)}") from None
    arr = np.asarray(x, dtype=float)
    check_record(arr, fs, fc, half_width)
    return fn(arr, fs, fc, half_width)


def correlation(a: ArrayLike, b: ArrayLike) -> FloatArray:
    """Absolute correlation coefficient of ``a`` and ``b`` along the last axis, eq. (16). [-]

    Parameters
    ----------
    a, b : array
        Signals of equal length (leading dimensions broadcast). [any unit]
    """
    xa = np.asarray(a, dtype=float)
    xb = np.asarray(b, dtype=float)
    xa = xa - xa.mean(axis=-1, keepdims=True)
    xb = xb - xb.mean(axis=-1, keepdims=True)
    num = np.sum(xa * xb, axis=-1)
    den = np.sqrt(np.sum(xa * xa, axis=-1) * np.sum(xb * xb, axis=-1))
    if np.any(den == 0):
        raise SignalError("a filtered signal is identically zero: no energy in the analysis band")
    return np.asarray(np.clip(np.abs(num) / den, 0.0, 1.0))


def damping_index(
    unsprung: ArrayLike,
    sprung: ArrayLike,
    fs: float,
    fc: float,
    *,
    filter: str = "brickwall",
    half_width: float = DEFAULT_HALF_WIDTH,
) -> FloatArray:
    """Damping efficiency index ``Id``, eq. (16): ``|corr(x1''_f, x2''_f)|``. [-]

    Parameters
    ----------
    unsprung : array
        Gear (unsprung-mass) vertical acceleration, time on the last axis. [m/s^2]
    sprung : array
        Fuselage (sprung-mass) vertical acceleration above the same leg. [m/s^2]
    fs : float
        Sampling rate of both. [Hz]
    fc : float
        Suspension frequency ``omega2 / 2 pi``, the band centre. [Hz]
    filter : str
        A key of ``FILTERS``.
    half_width : float
        Band half-width relative to ``fc``. [-]
    """
    a = np.asarray(unsprung, dtype=float)
    b = np.asarray(sprung, dtype=float)
    if a.shape[-1:] != b.shape[-1:]:
        raise SignalError(f"gear and fuselage records differ in length: {a.shape[-1:]} vs {b.shape[-1:]} samples")
    check_record(a, fs, fc, half_width, "gear acceleration")
    check_record(b, fs, fc, half_width, "fuselage acceleration")
    method = INDEX_METHODS.get(filter)
    if method is None:
        raise ParameterError(f"unknown band-pass filter {filter!r}; choose one of {sorted(INDEX_METHODS)}")
    return method(a, b, fs, fc, half_width)


def _require_band_energy(in_band: FloatArray, total: FloatArray, name: str, fc: float) -> None:
    if np.any(in_band <= NO_ENERGY * total):
        raise SignalError(f"{name} acceleration has no energy in the analysis band around {fc:.3g} Hz")


def _index_brickwall(a: FloatArray, b: FloatArray, fs: float, fc: float, half_width: float) -> FloatArray:
    """Eq. (16) with the brick-wall band, straight from the two records' spectra (Parseval)."""
    mask = band_mask(a.shape[-1], fs, fc, half_width)
    spectra = []
    for name, x in (("gear", a), ("fuselage", b)):
        spec = np.fft.rfft(x, axis=-1)
        power = np.abs(spec) ** 2
        _require_band_energy(power[..., mask].sum(axis=-1), power[..., 1:].sum(axis=-1), name, fc)
        spectra.append(spec[..., mask])
    return damping_index_from_spectra(*spectra)


def _index_butterworth(a: FloatArray, b: FloatArray, fs: float, fc: float, half_width: float) -> FloatArray:
    """Eq. (16) on the Butterworth-filtered records, in the time domain."""
    filtered = []
    for name, x in (("gear", a), ("fuselage", b)):
        fx = _butterworth(x, fs, fc, half_width)
        total = np.sum((x - x.mean(axis=-1, keepdims=True)) ** 2, axis=-1)
        _require_band_energy(np.sum(fx**2, axis=-1), total, name, fc)
        filtered.append(fx)
    return correlation(*filtered)


#: Damping index by filter name: ``f(gear, fuselage, fs, fc, half_width) -> Id``. The brick-wall
#: index is computed from the in-band spectra, equal (Parseval) to correlating the filtered records.
INDEX_METHODS: dict[str, Callable[[FloatArray, FloatArray, float, float, float], FloatArray]] = {
    "brickwall": _index_brickwall,
    "butterworth": _index_butterworth,
}


def damping_index_from_spectra(X1: ArrayLike, X2: ArrayLike) -> FloatArray:
    """Eq. (16) for a brick-wall band, from the two spectra at the band's bins (last axis). [-]

    By Parseval, ``sum x1f x2f = (2/N) Re sum X1 conj(X2)`` over the positive-frequency bins of the
    band, and the band holds no DC, so the filtered means are zero.

    Parameters
    ----------
    X1, X2 : array of complex
        Spectra of the gear and fuselage accelerations at the in-band bins. [any common unit]
    """
    s1 = np.asarray(X1, dtype=complex)
    s2 = np.asarray(X2, dtype=complex)
    num = np.sum((s1 * np.conj(s2)).real, axis=-1)
    den = np.sqrt(np.sum(np.abs(s1) ** 2, axis=-1) * np.sum(np.abs(s2) ** 2, axis=-1))
    if np.any(den == 0):
        raise SignalError("no energy in the analysis band")
    return np.asarray(np.clip(np.abs(num) / den, 0.0, 1.0))
