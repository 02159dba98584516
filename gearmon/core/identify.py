"""Physical identification of a strut's damper and spring from the two accelerometers.

The restoring-force method (Masri and Caughey, 1979; Worden and Tomlinson, 2001, ch. 7) applied to
the paper's quarter-car: the sprung mass above a strut obeys

    x2'' = -(a2/M) |y'|^alpha sgn y' - (k2/M) y          (eq. 3 of the paper, second line)

with ``y = x2 - x1`` the strut's extension from its static position. The gear (``x1''``) and
fuselage (``x2''``) accelerometers give ``x2''`` directly and ``y'' = x2'' - x1''``, whose
integrals are the stroke velocity and stroke. So the fuselage acceleration is a *linear* function
of the force terms ``phi_alpha(y') = |y'|^alpha sgn y'`` and ``y``: for a given exponent, one
linear least-squares fit gives ``a2/M`` and ``k2/M = omega2^2``, for any damping ratio, mass ratio,
tire or shock. There is no calibration and no branch ambiguity.

How the fit is made (``docs/identification.md``):

1. ``y''`` is the difference of the two records (gravity cancels). Integrated once (cumulative
   trapezoid, from rest at the record's start) and high-passed well below the band (a relative
   offset of the two sensors integrates to a ramp, their noise to a random walk), it gives ``y'``;
   integrated again and high-passed likewise, ``y``.
2. The fit runs on band-limited signals: the same zero-phase Butterworth band-pass ``L`` around the
   strut's nominal suspension frequency is applied to ``x2''`` and to every regressor. ``L`` is
   linear, so ``L x2'' = -(a2/M) L phi(y') - omega2^2 L y`` holds exactly; what is outside the band
   (gravity, lift decay, the tire mode, sensor offsets) drops out. The drift that an offset left in
   ``y''`` leaves in ``y'`` and ``y`` (``b t`` and ``b t^2 / 2``) is absorbed by two nuisance
   regressors ``L t`` and ``L t^2``. The nonlinear damper regressor is computed from the stroke
   velocity high-passed well below the band, so that integration drift does not enter it.
3. The exponent is either fixed (the airframe's) or found by a one-dimensional search of the
   residual over ``ALPHA_RANGE`` (grid, then a parabola through the best three points).
4. Standard errors come from the residuals with a frequency-domain heteroskedasticity-and-
   autocorrelation-consistent covariance (Xᵀ Ω X from the smoothed residual spectrum): the filtered
   residuals are coloured, and whatever noise reached them (sensor noise, the rigid-body transfer
   of a CG IMU, model error) is counted. Derived quantities propagate them to first order.
5. A linear-spring strut read at or above critical damping (``HEAVY_DAMPING``) is refitted by
   output error in time (:func:`identify_simulated`): its stroke simulated from the gear record
   instead of integrated from both, since the spring of a creeping stroke sits below the band.

Everything here is pure numpy/scipy on SI arrays.

References
----------
S. F. Masri, T. K. Caughey, *A nonparametric identification technique for nonlinear dynamic
problems*, J. Appl. Mech. 46 (1979) 433-447.
K. Worden, G. R. Tomlinson, *Nonlinearity in Structural Dynamics*, IOP, 2001, ch. 7.
T. Sireteanu, A.-M. Mitu, G. Ghita, *Condition monitoring of vehicle dampers using shock
excitation*, eq. (3), (5), (8), (20).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import signal
from scipy.integrate import cumulative_trapezoid

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, SignalError
from gearmon.core.strut import spring_force

#: Band of the fit relative to the nominal suspension frequency (lower, upper edge). [-]
BAND = (0.3, 3.0)
#: Butterworth order of each edge of the band-pass (applied forward and backward: twice this). [-]
BAND_ORDER = 2
#: A gas spring's shape is evaluated no closer to its gas column than this fraction of it (integration
#: drift in a noisy stroke must not reach the singularity). [-]
GAS_COLUMN_MARGIN = 0.9
#: The integrated stroke velocity and stroke are high-passed (second-order Butterworth, forward and
#: backward) at this fraction of the nominal suspension frequency (:func:`stroke_signals`). [-]
VELOCITY_HIGHPASS = 0.1
#: Exponents searched when alpha is not fixed. [-]
ALPHA_RANGE = (0.3, 3.0)
#: Grid step of the exponent search before the parabolic refinement. [-]
ALPHA_STEP = 0.1
#: Lags of the covariance's Newey-West sum, in nominal suspension periods. [-]
HAC_PERIODS = 1.0
#: The fit ends where the strut's motion has sunk into the noise or into a small remainder of the
#: landing: the last time the band-limited fuselage power, smoothed over ``WINDOW_PERIODS`` nominal
#: periods, exceeds this many times the record's noise floor (its 5th percentile) and
#: ``WINDOW_DYNAMIC`` times its peak, plus ``WINDOW_PERIODS`` periods. [-]
WINDOW_SNR = 30.0
#: (see ``WINDOW_SNR``) [-]
WINDOW_DYNAMIC = 1e-2
#: Smoothing and margin of the fit window, in nominal suspension periods. [-]
WINDOW_PERIODS = 2.0
#: Fewer rest samples than this give no estimate of the sensors' relative offset and noise
#: (:func:`stroke_signals`). [-]
MIN_REST_SAMPLES = 8


@dataclass(frozen=True)
class Identification:
    """What the restoring-force fit found for one strut in one landing.

    Attributes
    ----------
    identified : bool
        False when no fit could be made; ``reason`` says why.
    reason : str or None
        Why not.
    alpha, alpha_sigma : float
        Damper exponent used (fixed: sigma 0) or found by the search, and its standard error. [-]
    damping_per_mass, damping_per_mass_sigma : float
        ``a2 / M`` of ``F = a2 |v|^alpha sgn v``. [(m/s^2) (s/m)^alpha]
    omega2_squared, omega2_squared_sigma : float
        ``k2 / M``, the tangent spring stiffness per sprung mass. [1/s^2]
    frequency, frequency_sigma : float
        Suspension frequency ``sqrt(k2/M) / 2 pi``. [Hz]
    peak_stroke_velocity, peak_stroke_velocity_sigma : float
        Largest ``|y'|`` of the landing (eq. 8's ``ydot_max``; between the samples, by a parabola),
        and its standard error from the sensors' integrated noise. [m/s]
    zeta2, zeta2_sigma : float
        Equivalent linear damping ratio at ``peak_stroke_velocity`` (eq. 8 and 15; the damping ratio
        itself for ``alpha = 1``). [-]
    fit_quality : float
        ``1 - |residual|^2 / |L x2''|^2`` of the band-limited fit (1 = perfect). [-]
    samples : int
        Samples fitted.
    alpha_fixed : bool
        Whether the exponent was given.
    method : str
        ``equation error`` (:func:`identify`) or ``output error`` (:func:`identify_output_error`).
    """

    identified: bool
    reason: str | None = None
    alpha: float = math.nan
    alpha_sigma: float = math.nan
    damping_per_mass: float = math.nan
    damping_per_mass_sigma: float = math.nan
    omega2_squared: float = math.nan
    omega2_squared_sigma: float = math.nan
    frequency: float = math.nan
    frequency_sigma: float = math.nan
    peak_stroke_velocity: float = math.nan
    peak_stroke_velocity_sigma: float = math.nan
    zeta2: float = math.nan
    zeta2_sigma: float = math.nan
    fit_quality: float = math.nan
    samples: int = 0
    alpha_fixed: bool = True
    method: str = "equation error"

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python view (NaN stays NaN; callers clean it for JSON)."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class StrokeSignals:
    """The records turned into the fit's inputs (all on the records' grid).

    Attributes
    ----------
    fs : float
        Rate. [Hz]
    fuselage : numpy.ndarray
        ``x2''`` (the fuselage record as given: specific force or acceleration). [m/s^2]
    stroke_acceleration, stroke_velocity, stroke : numpy.ndarray
        ``y''``, ``y'`` and ``y`` (extension positive, from the record's start; ``y'`` and ``y``
        high-passed at ``VELOCITY_HIGHPASS`` times the nominal suspension frequency, ``y`` about its
        rest mean). [m/s^2], [m/s], [m]
    velocity_hp : numpy.ndarray
        ``stroke_velocity``. [m/s]
    velocity_raw : numpy.ndarray
        ``y''`` less the sensors' relative offset, integrated from rest (third order) and not
        high-passed: the damper regressor's argument (:func:`identify`). The offset is the rest
        samples' mean; with fewer than ``MIN_REST_SAMPLES``, the drift ``b t`` the integral shows over
        the record's last tenth, where the strut is at rest again. [m/s]
    rest_samples : int
        Rest samples used for the offset and the noise (0: fewer than ``MIN_REST_SAMPLES`` given). [-]
    gear_noise, fuselage_noise : float
        Standard deviations of the two records' noise: over the rest samples, else from the first
        differences over the record's last tenth (where the strut is nearly still). [m/s^2]
    """

    fs: float
    fuselage: FloatArray
    stroke_acceleration: FloatArray
    stroke_velocity: FloatArray
    stroke: FloatArray
    velocity_hp: FloatArray
    velocity_raw: FloatArray
    rest_samples: int
    gear_noise: float
    fuselage_noise: float


def _noise(x: FloatArray, rest: int) -> float:
    """Standard deviation of a record's noise (see :class:`StrokeSignals`). [m/s^2]"""
    if rest > 0:
        return float(np.std(x[:rest]))
    tail = np.diff(x[-max(3, x.size // 10) :])
    return float(np.std(tail)) / math.sqrt(2.0) if tail.size > 1 else 0.0


def stroke_signals(gear: FloatArray, fuselage: FloatArray, fs: float, fc: float, rest_samples: int = 0) -> StrokeSignals:
    """Stroke acceleration, velocity and stroke from the gear and fuselage records.

    Parameters
    ----------
    gear, fuselage : numpy.ndarray
        Vertical accelerations (or specific forces, the same convention for both) of the gear
        (unsprung) and of the fuselage above the strut (sprung), up positive. [m/s^2]
    fs : float
        Their rate. [Hz]
    fc : float
        Nominal suspension frequency. [Hz]
    rest_samples : int
        Samples at the start before the strut's contact (at rest): their mean stroke is the static
        reference of ``stroke``, their mean stroke acceleration the sensors' relative offset. [-]
    """
    x1, x2 = _checked(gear, fuselage, fs, fc)
    return _stroke_signals(x1, x2, fs, fc, rest_samples, stroke=True)


def _end_weights(n: int, dt: float) -> FloatArray:
    """Weights ``w`` of the offset estimate without rest samples, ``b = w . v`` (the mean velocity over
    the record's last tenth over its mean time there), for :func:`_noise_covariance`. [1/s]"""
    k = max(1, n // 10)
    w = np.zeros(n)
    t_end = float(np.mean(np.arange(n - k, n))) * dt
    w[n - k :] = 1.0 / (k * max(t_end, dt))
    return w


def _checked(gear: FloatArray, fuselage: FloatArray, fs: float, fc: float) -> tuple[FloatArray, FloatArray]:
    """The two records as float arrays, or the error that says why they cannot be used."""
    x1 = np.asarray(gear, dtype=float)
    x2 = np.asarray(fuselage, dtype=float)
    if x1.shape != x2.shape or x1.ndim != 1:
        raise SignalError(f"gear and fuselage records must be 1-D and of one length, got {x1.shape} and {x2.shape}")
    if not (np.all(np.isfinite(x1)) and np.all(np.isfinite(x2))):
        raise SignalError("the records hold NaN or infinite values")
    if not (math.isfinite(fs) and fs > 0 and math.isfinite(fc) and fc > 0):
        raise ParameterError(f"rate and suspension frequency must be positive Hz, got {fs!r} and {fc!r}")
    return x1, x2


def _checked_signals(gear: FloatArray, fuselage: FloatArray, fs: float, fc: float, rest_samples: int) -> StrokeSignals:
    """:func:`stroke_signals` without the stroke (a linear strut's fit does not use it)."""
    x1, x2 = _checked(gear, fuselage, fs, fc)
    return _stroke_signals(x1, x2, fs, fc, rest_samples, stroke=False)


def _stroke_signals(x1: FloatArray, x2: FloatArray, fs: float, fc: float, rest_samples: int, *, stroke: bool) -> StrokeSignals:
    """:func:`stroke_signals` on checked records; without ``stroke`` (a linear strut's fit needs neither),
    ``stroke_velocity`` and ``velocity_hp`` are ``velocity_raw`` high-passed from rest and ``stroke``
    is empty."""
    d = x2 - x1
    dt = 1.0 / fs
    hp = _highpass(fs, fc)
    rest = int(rest_samples) if MIN_REST_SAMPLES <= rest_samples <= d.size else 0
    if rest:
        v_raw = _cumulative_simpson(d - float(np.mean(d[:rest])), dt)
    else:
        # no rest before contact: the strut is at rest again at the record's end, where the offset's
        # drift b t is all the integrated velocity holds
        v_int = _cumulative_simpson(d, dt)
        t = np.arange(d.size) * dt
        w = _end_weights(d.size, dt)
        v_raw = v_int - float(w @ v_int) * t
    if not stroke:
        v_hp = _zero_phase(hp, v_raw)
        return StrokeSignals(fs, x2, d, v_hp, np.empty(0), v_hp, v_raw, rest, _noise(x1, rest), _noise(x2, rest))
    v = cumulative_trapezoid(d, dx=dt, initial=0.0)
    # the sensors' offset and noise, integrated, wander off (b t, a random walk); the strut's own
    # stroke velocity has almost nothing below a fraction of its suspension frequency (its integral,
    # the stroke, starts and ends at rest), so a zero-phase high-pass there removes the wander
    v = signal.sosfiltfilt(hp, v)
    y = cumulative_trapezoid(v, dx=dt, initial=0.0)
    # the same for the stroke: the velocity's remaining wander, integrated, would move a gas spring's
    # operating point (measured on a 737 main: the stiffness scatter fell from 2.8 % to 1 %)
    y = signal.sosfiltfilt(hp, y)
    if rest_samples > 0:
        y = y - float(np.mean(y[:rest_samples]))
    return StrokeSignals(fs, x2, d, v, y, v, v_raw, rest, _noise(x1, rest), _noise(x2, rest))


def _band(fs: float, fc: float) -> NDArray[Any]:
    lo, hi = BAND[0] * fc, min(BAND[1] * fc, 0.45 * fs)
    if not lo < hi:
        raise SignalError(f"a {fs:g} Hz record cannot hold the identification band around {fc:.2f} Hz")
    return _butter(BAND_ORDER, (lo, hi), "bandpass", fs)


@functools.lru_cache(maxsize=64)
def _butter(order: int, edges: float | tuple[float, float], btype: str, fs: float) -> NDArray[Any]:
    """``scipy.signal.butter`` in second-order sections, kept per design: a strut's rate and nominal
    frequency repeat landing after landing, and a design costs more than the filtering (callers must
    not write to it: scipy's filters need a writable array, so it is not frozen). [-]"""
    return np.asarray(signal.butter(order, edges, btype=btype, fs=fs, output="sos"))


def _highpass(fs: float, fc: float) -> NDArray[Any]:
    """The stroke's high-pass at ``VELOCITY_HIGHPASS * fc`` (:func:`stroke_signals`). [-]"""
    return _butter(2, VELOCITY_HIGHPASS * fc, "highpass", fs)


def _damper_feature(v: FloatArray, alpha: FloatArray) -> FloatArray:
    """``|v|^alpha sgn v`` for each exponent (rows). [(m/s)^alpha]"""
    a = np.asarray(alpha, dtype=float)[:, None]
    return np.sign(v)[None, :] * np.abs(v)[None, :] ** a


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


def _cumulative_simpson(y: FloatArray, dx: float) -> FloatArray:
    """Cumulative integral from 0 along the last axis, each interval by the parabola through it and the
    next sample, ``dx/12 (5 y_i + 8 y_(i+1) - y_(i+2))`` (the last through the previous one): third
    order like :func:`scipy.integrate.cumulative_simpson`, vectorised. [y s]"""
    y = np.asarray(y, dtype=float)
    out = np.zeros_like(y)
    if y.shape[-1] < 3:
        out[..., 1:] = np.cumsum(0.5 * dx * (y[..., 1:] + y[..., :-1]), axis=-1)
        return out
    step = np.empty((*y.shape[:-1], y.shape[-1] - 1))
    step[..., :-1] = 5.0 * y[..., :-2] + 8.0 * y[..., 1:-1] - y[..., 2:]
    step[..., -1] = -y[..., -3] + 8.0 * y[..., -2] + 5.0 * y[..., -1]
    out[..., 1:] = np.cumsum(step, axis=-1) * (dx / 12.0)
    return out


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
    the target does, for the band-limited relation to stay exact (measured without it: suspension
    frequencies 0.1 % high at 4 Hz, many standard errors): a column built from the high-passed
    velocity gets ``L``, one built from the unfiltered velocity, and the target, get the cascade.
    """
    band = _band(fs, fc)
    return band, np.vstack([_highpass(fs, fc), band])


def _zero_phase(sos: NDArray[Any], x: FloatArray) -> FloatArray:
    """Forward-backward filtering along the last axis from rest, without padding: exactly self-adjoint
    (``R F R F`` with ``F`` the causal filter and ``R`` time reversal), so the noise propagation of
    :func:`_noise_covariance` can apply it in adjoint order. Its edge transients need no care: every
    column passes the same operator and the nuisance columns take what a constant leaves."""
    forward = signal.sosfilt(sos, x, axis=-1)
    return np.asarray(signal.sosfilt(sos, forward[..., ::-1], axis=-1)[..., ::-1])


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
    return _zero_phase(cascade, np.vstack([np.ones(n), t, t * t, fuselage]))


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
    variables, whose scatter a residual-based covariance of a short transient undercounts (measured:
    threefold on heavily damped struts). Each coefficient is a linear functional of the two noise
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
    g2 = on_dd.copy()
    g2[:k] += z_target
    g1 = -on_dd
    full = sig.fuselage_noise**2 * (g2 @ g2.T) + sig.gear_noise**2 * (g1 @ g1.T)
    return full[:k, :k], float(full[k, k]), full[:k, k]


def identify(
    gear: FloatArray,
    fuselage: FloatArray,
    fs: float,
    fc: float,
    *,
    alpha: float | None = 1.0,
    rest_samples: int = 0,
    gas_length: float = math.inf,
    gas_exponent: float = math.nan,
) -> Identification:
    """Identify the strut's damper and spring per sprung mass from one landing's records.

    Parameters
    ----------
    gear, fuselage : numpy.ndarray
        Gear and fuselage-above-the-strut vertical accelerations (or specific forces), up positive,
        from shortly before the strut's contact. [m/s^2]
    fs : float
        Their rate. [Hz]
    fc : float
        Nominal suspension frequency (centre of the fit's band). [Hz]
    alpha : float or None
        Damper exponent; None searches it over ``ALPHA_RANGE``. [-]
    rest_samples : int
        Samples before contact (see :func:`stroke_signals`). [-]
    gas_length, gas_exponent : float
        The airframe's gas spring about the static position (gas column ``L_s`` and polytropic
        exponent); ``inf`` for a linear spring. Its shape is fixed and its scale fitted, as the
        damper's exponent is fixed and its coefficient fitted (:func:`spring_shape`). [m], [-]

    Returns
    -------
    Identification
        ``identified`` False (with the reason) when the records hold no usable strut motion.

    Notes
    -----
    Equivalent linear damping ratio (eq. 8 and 15 of the paper):
    ``zeta2 = (a2/M) 2 ydot_max^(alpha-1) / (alpha+1) / (2 omega2)``; it needs no sprung mass.
    Standard errors: the residuals' HAC covariance (model error, whatever reached the fuselage) plus
    the first-order propagation of the sensors' noise through the regressors and the peak velocity
    (:func:`_noise_covariance`).
    """
    if alpha is not None and not (math.isfinite(alpha) and alpha > 0):
        raise ParameterError(f"damper exponent alpha must be > 0, got {alpha!r}")
    if not (gas_length > 0 and (math.isinf(gas_length) or gas_exponent >= 1.0)):
        raise ParameterError(
            f"a gas spring needs gas_length > 0 [m] and gas_exponent >= 1 [-], got {gas_length!r}, {gas_exponent!r}"
        )
    gas = not math.isinf(gas_length)
    sig = stroke_signals(gear, fuselage, fs, fc, rest_samples) if gas else _checked_signals(gear, fuselage, fs, fc, rest_samples)
    n = sig.fuselage.size
    if n < 16:
        return Identification(False, reason=f"a record of {n} samples is too short to identify the strut")
    try:
        filters = _fit_filters(fs, fc)
    except SignalError as exc:
        return Identification(False, reason=str(exc))
    fixed = alpha is not None
    if alpha is not None:
        alphas = np.array([float(alpha)])
    else:
        alphas = np.round(np.arange(ALPHA_RANGE[0], ALPHA_RANGE[1] + 1e-9, ALPHA_STEP), 6)
    # two candidates for the damper's velocity: unfiltered from rest (exact, but the rest mean's error
    # drifts it) and high-passed (drift-free, but it bends a heavily damped stroke's slow creep and
    # lowers its peak); the one that explains the fuselage better is kept
    hp = _highpass(fs, fc)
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
    if best is None:
        return Identification(False, reason="the strut did not move (no stroke velocity)")
    design, vmax, a, b = best.design, best.vmax, best.alpha, best.beta
    n_fit = design.target.size
    total = float(design.target @ design.target)
    X = design.X(0)
    r = design.target - X @ b
    quality = 1.0 - float(r @ r) / total if total > 0 else math.nan
    if not (total > 0 and math.isfinite(quality)):
        return Identification(False, reason="no fuselage motion in the identification band")
    lags = round(HAC_PERIODS * fs / fc)
    cov_noise, vmax_var, cov_bv = _noise_covariance(sig, filters, hp, best, (gas_length, gas_exponent))
    # the residuals' covariance counts model error and whatever reached the fuselage; the noise
    # propagation what reached the regressors (the residuals' alone undercounted that twofold to
    # fivefold on short transients, measured), so the two are added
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
    if not (p > 0 and gain > 0):
        return Identification(
            False,
            reason=f"the fit gave no physical strut (k2/M = {p:.3g} 1/s^2, a2/M = {gain:.3g})",
            fit_quality=quality,
            samples=n_fit,
        )
    w2 = math.sqrt(p)
    f2 = w2 / (2.0 * math.pi)
    f2_sigma = math.sqrt(max(p_var, 0.0)) / (2.0 * w2) / (2.0 * math.pi)
    factor = vmax ** (a - 1.0) / (a + 1.0)  # eq. 8: c2e = 2 a2 ydot^(alpha-1) / (alpha+1); zeta = c2e / (2 M w2)
    zeta = gain * factor / w2
    # zeta over (beta_damper, beta_spring, ydot_max): gain = -beta_damper / vmax^alpha, p = -beta_spring
    jz = np.array([-factor / (w2 * vmax**a), gain * factor / (2.0 * w2**3), zeta * (a - 1.0) / vmax])
    cz = np.zeros((3, 3))
    cz[:2, :2] = cov[:2, :2]
    cz[2, 2] = vmax_var
    cz[:2, 2] = cz[2, :2] = cov_bv[:2]
    zeta_sigma = math.sqrt(max(float(jz @ cz @ jz), 0.0))
    if not fixed and alpha_sigma > 0:
        # exponent uncertainty moves zeta through ydot^(alpha-1)/(alpha+1) (gain re-fitted at each alpha is
        # not propagated: a deliberate first-order approximation, see docs/identification.md)
        dz_da = zeta * (math.log(vmax) - 1.0 / (a + 1.0))
        zeta_sigma = math.hypot(zeta_sigma, dz_da * alpha_sigma)
    if zeta >= HEAVY_DAMPING and not gas and sig.rest_samples:
        simulated = identify_simulated(
            gear, fuselage, fs, fc, alpha=alpha, rest_samples=sig.rest_samples, start=(gain, p, a), n_fit=n_fit
        )
        if simulated.identified:
            return simulated
    return Identification(
        True,
        alpha=a,
        alpha_sigma=alpha_sigma,
        damping_per_mass=gain,
        damping_per_mass_sigma=math.sqrt(max(gain_var, 0.0)),
        omega2_squared=p,
        omega2_squared_sigma=math.sqrt(max(p_var, 0.0)),
        frequency=f2,
        frequency_sigma=f2_sigma,
        peak_stroke_velocity=vmax,
        peak_stroke_velocity_sigma=math.sqrt(max(vmax_var, 0.0)),
        zeta2=zeta,
        zeta2_sigma=zeta_sigma,
        fit_quality=quality,
        samples=n_fit,
        alpha_fixed=fixed,
    )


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


#: :func:`identify` hands a linear-spring strut whose equation-error zeta2 is at least this over to
#: :func:`identify_simulated`. Above critical damping the strut does not oscillate: its spring shows
#: only in the slow creep back to rest, below the band, where the integrated sensor noise in the
#: stroke swamps the equation-error fit (measured on the independent simulator's zeta2 = 1.5
#: corners with 0.05 m/s^2 noise: zeta2 0.24 off, the spring 45 %). [-]
HEAVY_DAMPING = 1.0
#: Integration substeps per record sample in :func:`identify_simulated` (the gear record is
#: interpolated band-limited to them; measured on the same corners: the simulation's residual
#: against the exact solution 0.7 % of the fuselage signal with 1, 0.1-1.3 % with 4, no better with
#: 8, where the 200 Hz samples' own reconstruction limits it). [-]
SIMULATION_SUBSTEPS = 4
#: The simulation's residual is low-passed at this multiple of the nominal suspension frequency (the
#: tire mode and the samplers' reconstruction above it carry no strut information; measured: the
#: zeta2 error of a 4 Hz strut on a 30 Hz tire fell from 0.027 to 0.007). [-]
SIMULATION_LOWPASS = 6.0
#: The simulation covers at least this many nominal periods after the rest samples (the creep). [-]
SIMULATION_PERIODS = 4.0
#: Nuisance polynomial of the simulation's residual: its degree (lift decay, an offset's drift). [-]
SIMULATION_NUISANCE_DEGREE = 2


def _simulate_stroke(a1: list[float], h: float, gain: float, p: float, alpha: float) -> tuple[FloatArray, FloatArray]:
    """The stroke of a linear-spring, power-law-damper strut driven by the gear's acceleration.

    ``y'' = -gain phi_alpha(y') - p y - a1(t)`` from rest, by the second-order backward
    differentiation formula (its first step backward Euler) on the step ``h``: L-stable, so the
    infinite slope of a damper with ``alpha < 1`` at zero velocity, and a heavy damper on a fast
    strut, cost it no stability. Each step's implicit equation is scalar and monotone; Newton solves
    it in ``v`` (``alpha >= 1``) or in ``u = phi(v)`` (``alpha < 1``, where ``v(u)`` is smooth).

    Parameters
    ----------
    a1 : list of float
        The gear's acceleration from rest, one value per step. [m/s^2]
    h : float
        Step. [s]
    gain, p : float
        ``a2/M`` and ``k2/M``. [(m/s^2) (s/m)^alpha], [1/s^2]
    alpha : float
        Damper exponent. [-]

    Returns
    -------
    fuselage, velocity : numpy.ndarray
        The fuselage's acceleration ``-(gain phi(y') + p y)`` and the stroke velocity at each step. [m/s^2], [m/s]
    """
    n = len(a1)
    out = [0.0] * n
    vel = [0.0] * n
    inv = 1.0 / alpha
    y0 = v0 = ym = vm = 0.0
    for i in range(1, n):
        if i == 1:
            c, Y, V = h, y0, v0
        else:
            c, Y, V = 2.0 * h / 3.0, (4.0 * y0 - ym) / 3.0, (4.0 * v0 - vm) / 3.0
        # v1 = V + c (-gain phi(v1) - p (Y + c v1) - a1):  A v1 + B phi(v1) = C
        A = 1.0 + c * c * p
        B = c * gain
        C = V - c * (p * Y + a1[i])
        if alpha == 1.0:
            v1 = C / (A + B)
        elif alpha < 1.0:
            u = math.copysign(abs(v0) ** alpha, v0)
            for _ in range(50):
                au = abs(u)
                du = (A * math.copysign(au**inv, u) + B * u - C) / (A * inv * au ** (inv - 1.0) + B)
                u -= du
                if abs(du) <= 1e-12 * (1.0 + abs(u)):
                    break
            v1 = math.copysign(abs(u) ** inv, u)
        else:
            v1 = v0
            for _ in range(50):
                av = abs(v1)
                dv = (A * v1 + B * math.copysign(av**alpha, v1) - C) / (A + B * alpha * av ** (alpha - 1.0))
                v1 -= dv
                if abs(dv) <= 1e-12 * (1.0 + abs(v1)):
                    break
        y1 = Y + c * v1
        ym, vm, y0, v0 = y0, v0, y1, v1
        out[i] = -(gain * math.copysign(abs(v1) ** alpha, v1) + p * y1)
        vel[i] = v1
    return np.asarray(out), np.asarray(vel)


def identify_simulated(
    gear: FloatArray,
    fuselage: FloatArray,
    fs: float,
    fc: float,
    *,
    alpha: float | None,
    rest_samples: int,
    start: tuple[float, float, float],
    n_fit: int = 0,
) -> Identification:
    """A linear-spring strut identified by output error in time: the fuselage simulated from the gear.

    For a heavily damped strut (:data:`HEAVY_DAMPING`) the equation-error fit of :func:`identify`
    loses its spring to the integrated noise of the stroke. Here the stroke is not integrated from
    the records: it is simulated, from rest, by the strut's own equation driven by the gear record,

        y'' = -(a2/M) phi_alpha(y') - (k2/M) y - x1''(t),      x2'' = -(a2/M) phi_alpha(y') - (k2/M) y,

    (:func:`_simulate_stroke`, the gear record interpolated band-limited to ``SIMULATION_SUBSTEPS``
    steps per sample), and ``(ln a2/M, ln k2/M[, alpha])`` are fitted by nonlinear least squares to
    the fuselage record, both low-passed at ``SIMULATION_LOWPASS`` times ``fc`` and cleared of a
    polynomial (``SIMULATION_NUISANCE_DEGREE``: lift decay, offsets). The simulated stroke is a stable
    system's response, so the gear noise stays bounded in it instead of wandering as an integral;
    the fuselage noise is in the output only. Lift changes during the fit move the true stroke by
    ``dL/k2``, which the nuisance polynomial takes only in the output: the method is meant for the
    heavily damped strut, not as the general fit.

    Standard errors: the residuals' Newey-West covariance through the Gauss-Newton sandwich; the
    peak stroke velocity is the simulation's, its error propagated through its parameter slopes.

    Parameters
    ----------
    gear, fuselage : numpy.ndarray
        As for :func:`identify`, with ``rest_samples`` of rest before contact. [m/s^2]
    fs, fc : float
        Rate and nominal suspension frequency. [Hz]
    alpha : float or None
        Damper exponent; None fits it too (from ``start``). [-]
    rest_samples : int
        Samples at rest before contact (at least ``MIN_REST_SAMPLES``): the simulation starts there. [-]
    start : tuple of float
        Starting ``(a2/M, k2/M, alpha)``, e.g. the equation-error fit's. [model units]
    n_fit : int
        Samples fitted from the record's start (0: to ``SIMULATION_PERIODS`` nominal periods after
        the rest, at least). [-]
    """
    from scipy.optimize import least_squares

    x1, x2 = _checked(gear, fuselage, fs, fc)
    n = x1.size
    rest = int(rest_samples)
    if not MIN_REST_SAMPLES <= rest < n - 16:
        return Identification(False, reason=f"the simulation needs {MIN_REST_SAMPLES} rest samples before contact, got {rest}")
    if not (start[0] > 0 and start[1] > 0 and start[2] > 0):
        return Identification(False, reason=f"no physical start for the simulation: {start}")
    n_fit = min(n, max(int(n_fit), rest + round(SIMULATION_PERIODS * fs / fc)))
    a1 = x1[rest:n_fit] - float(np.mean(x1[:rest]))
    target = x2[rest:n_fit] - float(np.mean(x2[:rest]))
    m = SIMULATION_SUBSTEPS
    drive = signal.resample_poly(a1, m, 1).tolist()
    h = 1.0 / (fs * m)
    lowpass = _butter(4, min(SIMULATION_LOWPASS * fc, 0.4 * fs), "lowpass", fs)
    t = np.arange(target.size) / max(target.size - 1, 1)
    poly = np.vstack([t**k for k in range(SIMULATION_NUISANCE_DEGREE + 1)]).T
    pinv = np.linalg.pinv(poly)

    def project(x: FloatArray) -> FloatArray:
        return np.asarray(x - poly @ (pinv @ x))

    goal = project(signal.sosfiltfilt(lowpass, target))
    fixed = alpha is not None

    def model(theta: FloatArray) -> tuple[FloatArray, FloatArray]:
        a = float(alpha) if alpha is not None else float(theta[2])
        acc, vel = _simulate_stroke(drive, h, math.exp(theta[0]), math.exp(theta[1]), a)
        return acc[::m], vel

    def residual(theta: FloatArray) -> FloatArray:
        if not fixed and not ALPHA_RANGE[0] <= theta[2] <= ALPHA_RANGE[1]:
            return np.full(goal.size, 1e6)
        acc, _ = model(theta)
        return project(signal.sosfiltfilt(lowpass, acc)) - goal

    theta0 = np.array([math.log(start[0]), math.log(start[1])] + ([] if fixed else [start[2]]))
    try:
        sol = least_squares(residual, theta0, method="lm", x_scale=1.0)
    except (ValueError, np.linalg.LinAlgError, OverflowError, ZeroDivisionError) as exc:
        return Identification(False, reason=f"the simulation fit failed: {exc}")
    theta = sol.x
    a = float(alpha) if alpha is not None else float(theta[2])
    if not (sol.success and np.all(np.isfinite(theta)) and ALPHA_RANGE[0] <= a <= ALPHA_RANGE[1]):
        return Identification(False, reason="the simulation fit did not converge")
    gain, p = math.exp(theta[0]), math.exp(theta[1])
    r, jac = sol.fun, sol.jac
    total = float(goal @ goal)
    quality = 1.0 - float(r @ r) / total if total > 0 else math.nan
    # the peak stroke velocity's slopes over the parameters (one-sided differences)
    _, vel = model(theta)
    vmax = float(np.max(np.abs(vel)))
    if not vmax > 0:
        return Identification(False, reason="the simulated strut did not move")
    equivalent = 2.0 * gain * vmax ** (a - 1.0) / (a + 1.0)  # eq. 8, per sprung mass [1/s]
    cov = _hac_covariance(jac, r, round(HAC_PERIODS * fs / fc)) + _simulation_noise_covariance(
        jac, lambda x: signal.sosfiltfilt(lowpass, x, axis=0), (equivalent, p), fs, x1[:rest], x2[:rest]
    )
    slopes = np.empty(theta.size)
    for j in range(theta.size):
        step = 1e-4 * max(1.0, abs(theta[j]))
        moved = theta.copy()
        moved[j] += step
        slopes[j] = (float(np.max(np.abs(model(moved)[1]))) - vmax) / step
    w2 = math.sqrt(p)
    factor = vmax ** (a - 1.0) / (a + 1.0)
    zeta = gain * factor / w2
    # d ln zeta / d theta: ln gain, -ln p / 2, the exponent; all through ln vmax^(alpha - 1)
    jz = np.array([1.0, -0.5] + ([] if fixed else [math.log(vmax) - 1.0 / (a + 1.0)])) + (a - 1.0) * slopes / vmax
    zeta_sigma = zeta * math.sqrt(max(float(jz @ cov @ jz), 0.0))
    lnp_sigma = math.sqrt(max(float(cov[1, 1]), 0.0))
    return Identification(
        True,
        alpha=a,
        alpha_sigma=0.0 if fixed else math.sqrt(max(float(cov[2, 2]), 0.0)),
        damping_per_mass=gain,
        damping_per_mass_sigma=gain * math.sqrt(max(float(cov[0, 0]), 0.0)),
        omega2_squared=p,
        omega2_squared_sigma=p * lnp_sigma,
        frequency=w2 / (2.0 * math.pi),
        frequency_sigma=0.5 * lnp_sigma * w2 / (2.0 * math.pi),
        peak_stroke_velocity=vmax,
        peak_stroke_velocity_sigma=math.sqrt(max(float(slopes @ cov @ slopes), 0.0)),
        zeta2=zeta,
        zeta2_sigma=zeta_sigma,
        fit_quality=quality,
        samples=n_fit,
        alpha_fixed=fixed,
        method="simulation",
    )


def _simulation_noise_covariance(
    jac: FloatArray,
    lowpass: Any,
    strut: tuple[float, float],
    fs: float,
    gear_rest: FloatArray,
    fuselage_rest: FloatArray,
) -> FloatArray:
    """First-order covariance of :func:`identify_simulated`'s parameters from the sensors' white noise.

    A residual-based covariance misses most of it: the scores ``J r`` sum to zero at the optimum, and
    the low-passed residual has few degrees of freedom (measured on a zeta2 = 1.5 strut: the Newey-West
    error of ``ln k2/M`` 0.003 where 16 noise draws scattered 0.011). So the noise is propagated:
    ``d theta = -(JᵀJ)^-1 Jᵀ P F e`` with ``F`` the low-pass, ``P`` the nuisance projection (``J``
    holds both already, ``P`` is idempotent), ``e`` the fuselage noise, or ``H e`` for the gear's, ``H``
    the strut's transfer from the gear to the fuselage (linearised at the landing's equivalent
    damping, eq. 8), whose rest-mean error also enters as a step.

    Parameters
    ----------
    jac : numpy.ndarray
        The fit's Jacobian (samples, parameters).
    lowpass : callable
        The residual's zero-phase low-pass along axis 0.
    strut : tuple of float
        Equivalent linear damping and stiffness per sprung mass ``(c2e/M, k2/M)``. [1/s], [1/s^2]
    fs : float
        Rate. [Hz]
    gear_rest, fuselage_rest : numpy.ndarray
        The records' rest samples (their noise). [m/s^2]
    """
    c, p = strut
    b, a = signal.bilinear([c, p], [1.0, c, p], fs)
    bread = np.linalg.inv(jac.T @ jac)
    w = lowpass(jac)  # the zero-phase filter is its own adjoint
    on_gear = signal.lfilter(b, a, w[::-1], axis=0)[::-1]  # H's adjoint: time-reversed
    step = jac.T @ lowpass(signal.lfilter(b, a, np.ones(jac.shape[0])))
    s_gear, s_fuselage = float(np.std(gear_rest)), float(np.std(fuselage_rest))
    meat = s_fuselage**2 * (w.T @ w) + s_gear**2 * (on_gear.T @ on_gear) + s_gear**2 / gear_rest.size * np.outer(step, step)
    return np.asarray(bread @ meat @ bread)
