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


def rfft_at(x: ArrayLike, bins: ArrayLike) -> NDArray[np.complex128]:
    """``np.fft.rfft(x, axis=-1)[..., bins]`` as a direct sum over the columns where some row of ``x``
    is non-zero (the others add exactly nothing): for a short pulse in a long record (the paper's
    Gaussian shocks are zero to the last bit outside about 80 sigma) and a few bins, far less work
    than the whole transform; the same values to rounding, the phases reduced exactly
    (``k n mod N``). [x's unit]"""
    arr = np.asarray(x, dtype=float)
    k = np.asarray(bins, dtype=np.int64)
    n = arr.shape[-1]
    cols = np.flatnonzero(np.any(arr.reshape(-1, n) != 0.0, axis=0))
    phase = np.outer(cols, k) % n  # (cols, bins), exact in integers
    return np.asarray(arr[..., cols] @ np.exp(phase * (-2j * math.pi / n)))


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


# -- Butterworth sections and zero-phase filtering without scipy.signal ----------------------------
# The strut identification filters every record (a high-pass on the integrated stroke, the band of
# its fit); importing scipy.signal for that costs a process about 0.6 s of CPU (it loads
# scipy.stats too). The same filters from numpy and one LAPACK routine (scipy.linalg, which the
# identification's optimiser loads anyway); tests/test_dsp.py checks them against scipy.signal.


def butter_sos(order: int, edges: float | tuple[float, float], btype: str, fs: float) -> NDArray[np.float64]:
    """A digital Butterworth filter in second-order sections, as ``scipy.signal.butter(order, edges,
    btype, fs=fs, output="sos")`` designs it (analog prototype, pre-warped bilinear transform); the
    sections may be paired and ordered otherwise. ``btype``: ``"lowpass"``, ``"highpass"`` or
    ``"bandpass"``; ``edges`` [Hz], a pair for the band-pass; ``fs`` [Hz]. Rows ``b0 b1 b2 1 a1 a2``."""
    if order < 1 or btype not in ("lowpass", "highpass", "bandpass"):
        raise ParameterError(f"a Butterworth filter needs order >= 1 and a known type, got {order!r}, {btype!r}")
    band = np.atleast_1d(np.asarray(edges, dtype=float))
    if band.size != (2 if btype == "bandpass" else 1) or not np.all((band > 0) & (band < fs / 2)):
        raise ParameterError(f"the {btype} edges must lie between 0 and fs / 2 = {fs / 2:g} Hz, got {edges!r}")
    warped = 4.0 * np.tan(np.pi * band / fs)  # pre-warped, on scipy's normalised scale (fs = 2)
    proto = -np.exp(1j * np.pi * np.arange(-order + 1, order, 2) / (2 * order))  # analog poles, unit cut-off
    if btype == "lowpass":
        poles, zero, gain = proto * warped[0], -1.0, float(warped[0] ** order)
    elif btype == "highpass":
        poles, zero, gain = warped[0] / proto, 1.0, float(np.real(1.0 / np.prod(-proto)))
    else:
        wo, bw = math.sqrt(warped[0] * warped[1]), float(warped[1] - warped[0])
        half = proto * bw / 2.0
        root = np.sqrt(half * half - wo * wo)
        poles, zero, gain = np.concatenate([half + root, half - root]), 0.0, float(bw**order)
    z_digital = (4.0 + poles) / (4.0 - poles)  # bilinear transform at fs = 2
    n_zeros = 0 if btype == "lowpass" else order  # analog zeros at the origin (high- and band-pass)
    gain *= float(np.real(4.0**n_zeros / np.prod(4.0 - poles)))
    zeros = np.full(poles.size, zero, dtype=complex) if btype != "bandpass" else np.r_[np.ones(order), -np.ones(order)]
    return _sections(zeros.astype(complex), z_digital, gain)


def _sections(zeros: NDArray[np.complex128], poles: NDArray[np.complex128], gain: float) -> NDArray[np.float64]:
    """Second-order sections from conjugate-symmetric zeros and poles: the poles in pairs, nearest the
    unit circle last; each pair with the two zeros nearest it; the gain in the first section."""
    upper = poles[np.imag(poles) > 1e-12 * np.abs(poles)]
    real = np.sort(np.real(poles[np.abs(np.imag(poles)) <= 1e-12 * np.abs(poles)]))
    pairs = [(p, np.conj(p)) for p in upper] + [tuple(real[i : i + 2]) for i in range(0, real.size, 2)]
    pairs.sort(key=lambda pair: -max(abs(1.0 - abs(v)) for v in pair))
    left = list(zeros)
    rows = []
    for pair in pairs:
        mine = []
        for _ in range(len(pair)):
            j = int(np.argmin([min(abs(z - v) for v in pair) for z in left]))
            mine.append(left.pop(j))
        b, a = np.real(np.poly(mine)), np.real(np.poly(pair))
        rows.append(np.r_[np.pad(b, (0, 3 - b.size)), np.pad(a, (0, 3 - a.size))])
    sos = np.array(rows)
    sos[0, :3] *= gain
    return sos


def sosfilt(sos: NDArray[np.float64], x: ArrayLike, *, axis: int = -1, zi: ArrayLike | None = None) -> FloatArray:
    """The cascade of second-order sections applied along ``axis``, from rest or from the direct
    form II transposed states ``zi`` (shape ``(sections, *x's other axes, 2)``): per section, the
    feed-forward part by slicing and the recursion as one banded lower-triangular solve (LAPACK
    ``dtbtrs``, all other axes at once). [x's unit]"""
    from scipy.linalg import lapack

    y = np.moveaxis(np.asarray(x, dtype=float), axis, 0)
    shape = y.shape
    y = y.reshape(shape[0], -1)
    states = None if zi is None else np.asarray(zi, dtype=float)
    for i, (b0, b1, b2, a0, a1, a2) in enumerate(np.asarray(sos, dtype=float)):
        rhs = b0 * y
        rhs[1:] += b1 * y[:-1]
        rhs[2:] += b2 * y[:-2]
        if states is not None:
            s = states[i].reshape(-1, 2)  # one row of (z1, z2) per column of y
            rhs[0] += s[:, 0]
            rhs[1] += s[:, 1]
        band = np.zeros((3, shape[0]))
        band[0], band[1, :-1], band[2, :-2] = a0, a1, a2
        y, info = lapack.dtbtrs(band, rhs, uplo="L")
        if info != 0:
            raise SignalError(f"the filter's recursion could not be solved (LAPACK dtbtrs info {info})")
    return np.moveaxis(np.asarray(y).reshape(shape), 0, axis)


def sosfilt_zi(sos: NDArray[np.float64]) -> NDArray[np.float64]:
    """Direct form II transposed states of each section in the steady state of a unit step, as
    :func:`scipy.signal.sosfilt_zi` gives them (shape ``(sections, 2)``). [-]"""
    out = np.zeros((len(sos), 2))
    scale = 1.0
    for i, (b0, b1, b2, _, a1, a2) in enumerate(np.asarray(sos, dtype=float)):
        # the states z1, z2 unchanged by input 1 and output g = sum(b) / sum(a)
        g = (b0 + b1 + b2) / (1.0 + a1 + a2)
        z2 = b2 - a2 * g
        out[i] = scale * np.array([g - b0, z2])
        scale *= g
    return out


def sosfiltfilt(sos: NDArray[np.float64], x: ArrayLike, *, axis: int = -1) -> FloatArray:
    """Zero-phase filtering as :func:`scipy.signal.sosfiltfilt` with its defaults: odd extension by
    ``3 (2 sections + 1 - trailing zeros)`` samples at both ends, each pass started in the steady state
    of its first sample. [x's unit]"""
    sos = np.asarray(sos, dtype=float)
    arr = np.moveaxis(np.asarray(x, dtype=float), axis, -1)
    pad = 3 * (2 * len(sos) + 1 - min(int(np.sum(sos[:, 2] == 0)), int(np.sum(sos[:, 5] == 0))))
    if arr.shape[-1] <= pad:
        raise SignalError(f"the record must be longer than {pad} samples for zero-phase filtering, got {arr.shape[-1]}")
    first, last = arr[..., :1], arr[..., -1:]
    ext = np.concatenate([2 * first - arr[..., pad:0:-1], arr, 2 * last - arr[..., -2 : -pad - 2 : -1]], axis=-1)
    zi = sosfilt_zi(sos)[:, None, :]  # (sections, 1, 2), broadcast over the other axes
    lead = ext.reshape(-1, ext.shape[-1])
    forward = sosfilt(sos, lead, zi=zi * lead[None, :, :1])
    backward = sosfilt(sos, forward[:, ::-1], zi=zi * forward[None, :, -1:])[:, ::-1]
    return np.moveaxis(backward[:, pad:-pad].reshape(arr.shape), -1, axis)


#: Output samples gathered at once by :func:`resample_poly` (bounds its working memory). [-]
_RESAMPLE_BLOCK = 4096


def resample_poly(x: ArrayLike, up: int, down: int) -> FloatArray:
    """``x`` resampled by ``up / down`` along its last axis, as :func:`scipy.signal.resample_poly`
    ``(x, up, down, axis=-1, padtype="line")`` computes it with its default window: the low-pass FIR
    ``firwin(20 r + 1, 1 / r, window=("kaiser", 5.0))`` (``r = max(up, down)``, unit gain at 0 Hz,
    times ``up``) applied to the zero-stuffed signal, the signal extended at both ends along the line
    through its first and last samples, the output delayed to the centre of the filter;
    ``ceil(n up / down)`` samples. [x's unit]"""
    if up != int(up) or down != int(down) or up < 1 or down < 1:
        raise ParameterError(f"the resampling factors must be integers >= 1, got {up!r} / {down!r}")
    g = math.gcd(int(up), int(down))
    up, down = int(up) // g, int(down) // g
    arr = np.asarray(x, dtype=float)
    n = arr.shape[-1]
    if up == down == 1:
        return arr.copy()
    if n < 2:
        raise SignalError(f"resampling needs at least 2 samples, got {n}")
    rate = max(up, down)
    half = 10 * rate
    m = np.arange(2 * half + 1) - half
    h = np.sinc(m / rate) / rate * np.kaiser(2 * half + 1, 5.0)
    h *= up / np.sum(h)
    n_out = -(-n * up // down)
    pre_pad = down - half % down
    pre_remove = (half + pre_pad) // down
    # output j is sum_k x_ext[k] h[p_j - k up] over 0 <= p_j - k up <= 2 half (upfirdn's convolution)
    p = (np.arange(n_out) + pre_remove) * down - pre_pad
    k = -((2 * half - p) // up) + np.arange(-(-(2 * half + 1) // up))[:, None]  # (taps, n_out): every k in reach
    first, last = arr[..., :1], arr[..., -1:]
    slope = (last - first) / (n - 1)
    lo, hi = int(k.min()), int(k.max())
    ext = np.concatenate([first + np.arange(lo, 0) * slope, arr, last + np.arange(1, hi - n + 2) * slope], axis=-1)
    if up == 1:  # plain decimation: one direct convolution per row (C speed), every down-th sample kept
        rows = ext.reshape(-1, ext.shape[-1])
        full = np.stack([np.convolve(row, h) for row in rows])
        return np.asarray(full[:, p - lo].reshape(*arr.shape[:-1], n_out))
    out = np.empty((*arr.shape[:-1], n_out))
    for start in range(0, n_out, _RESAMPLE_BLOCK):  # blocks bound the gathered (taps, block) array
        kb = k[:, start : start + _RESAMPLE_BLOCK]
        tap = p[start : start + _RESAMPLE_BLOCK] - kb * up
        weight = np.where((tap >= 0) & (tap <= 2 * half), h[np.clip(tap, 0, 2 * half)], 0.0)
        out[..., start : start + _RESAMPLE_BLOCK] = np.einsum("...tm,tm->...m", ext[..., kb - lo], weight)
    return out
