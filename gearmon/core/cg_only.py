"""A strut identified from the fuselage's response alone: the CG IMU moved above it, the touchdown known.

No ordinary autopilot or flight-data recorder has an accelerometer on a gear leg, so the two-record
identification of :mod:`gearmon.core.identify` has nothing to work on in most real logs. The touchdown
itself is a known input, though: the strut's tire meets the ground at the sink rate the log
measures, and the tire, the unsprung mass and the sprung share come from the airframe file. So the
fuselage's response above the strut (the CG IMU and its gyros moved there by rigid-body transfer,
:func:`gearmon.core.kinematics.vertical_at_point`) is fitted by output error: the paper's quarter-car
(:func:`gearmon.core.strut.simulate`, the strut's own spring shape and damper exponent), hit by the
Gaussian shock of eq. (9) at the tire, predicts it, and

    theta = (ln health, ln stiffness, V0, ln sigma, t_c)

(the damper coefficient and the spring relative to nominal, the shock's velocity, width and
centre) are fitted by nonlinear least squares (``scipy.optimize.least_squares``, trust-region
reflective within bounds). The tire and the unsprung mass stay fixed at the airframe's values.
The shock's width matters where it is not short against the strut's period: a nose wheel set
down by the airframe's rotation (``docs/cg_only.md``).

* The model is simulated at ``SIMULATION_RATE`` or faster and decimated to the record's rate
  through the same anti-alias filter as gearmon's sensors (``scipy.signal.resample_poly``).
* Both sides are low-passed at ``LOWPASS`` times the nominal suspension frequency (the tire mode
  and the shock's exact shape, which a CG IMU cannot resolve, carry no strut information) and
  cleared of a quadratic in time (the lift's decay, the IMU's offset).
* The Jacobian is taken by forward differences, the whole set in one batched simulation.
* The start is the best of a grid over health and stiffness, each with its least-squares shock
  amplitude, the shock at the log's sink rate and the airframe's mid calibration width.
* Standard errors: the noise's spectrum is estimated from the record before the contact (the
  transferred gyro noise is blue, not white) and propagated to first order through the fit,
  ``Cov = B (Jᵀ Σ J) B``, ``B = (JᵀJ)^-1``; the residual's Newey-West covariance (model error) is
  added.

Limits (``docs/cg_only.md``): the quarter-car takes each strut's sprung share as its own rigid
mass; the rigid-body transfer gives the point above a strut exactly only for three legs (three
equations, three unknown forces), and an airframe's flexible modes are not in it. The record's rate
must resolve the strut's mode: ``min_rate`` says how fast a log must be.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core import dsp
from gearmon.core.arrays import FloatArray
from gearmon.core.errors import SignalError, SimulationError
from gearmon.core.identify_covariance import HAC_PERIODS, _hac_covariance
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, simulate

#: The model is simulated at least this fast, at a whole multiple of the record's rate. [Hz]
SIMULATION_RATE = 200.0
#: Residual low-pass, times the nominal suspension frequency (capped at 0.4 of the rate). [-]
LOWPASS = 6.0
#: A record slower than this many times the nominal suspension frequency cannot hold the strut's
#: mode and its decay under the low-pass with room below the Nyquist frequency (``min_rate``). [-]
RATE_FACTOR = 8.0
#: Nuisance polynomial degree (lift decay, IMU offset). [-]
NUISANCE_DEGREE = 2
#: The fit simulates by the fixed-step RK4 plan (``simulate(method="rk4")``), not the adaptive
#: default: an adaptive step makes the model a non-smooth function of the parameters at its error
#: tolerance (a step accepted or not, a step boundary crossing a sample), which the optimiser's
#: path follows: the same record read from a tlog and from its CSV export (equal to 1e-12) then
#: fitted to zeta2 1e-4 apart (tests/test_cg_only_logs.py). [-]
FIT_METHOD = "rk4"
#: Health and stiffness start grid. [-]
HEALTH_GRID = tuple(float(h) for h in np.geomspace(0.03, 2.0, 8))
STIFFNESS_GRID = (0.7, 1.0, 1.3)
#: Bounds of the fit: health, stiffness (relative), V0 [m/s], the shock width (the lower end a
#: factor on the airframe's narrowest calibration width, the upper this fraction of the nominal
#: period) [-], and the pulse start's shift from the contact guess [s].
HEALTH_BOUNDS = (0.01, 4.0)
STIFFNESS_BOUNDS = (0.3, 3.0)
V0_BOUNDS = (0.05, 8.0)
SIGMA_BOUNDS = (0.25, 0.1)
CENTRE_SPAN = 0.15
#: Below this fit quality the response above the strut is not the strut's (noise, another strut,
#: the airframe's rotation): not identified. [-]
MIN_FIT_QUALITY = 0.5
#: The fitted parameters, in order (for messages). [-]
PARAMETERS = ("health", "stiffness", "contact velocity", "shock width", "contact time")
#: The fit spans this many nominal suspension periods after the contact (the impact, the rebound
#: and the decay; later the strut is at rest under the lift's slow change). [-]
FIT_PERIODS = 3.0
#: The fit stops when the cost changes by less than this fraction (a tenth of a standard error's
#: worth on the records tried). [-]
TOLERANCE = 1e-4


#: The strut's response must rise this many noise standard deviations above its level (both
#: low-passed like the fit) to count as its contact. [-]
ONSET_SNR = 6.0
#: The onset is where the low-passed deviation first exceeds this fraction of its peak. [-]
ONSET_FRACTION = 0.05
#: The level and the noise are read over this span, ending this long before the search. [s]
ONSET_BASELINE = (1.0, 0.2)


def find_onset(t: FloatArray, up: FloatArray, fc: float, t_from: float, t_to: float) -> tuple[float | None, float]:
    """The strut's contact in the fuselage's response above it, and the response's peak over the noise.

    Both low-passed as the fit (``LOWPASS``): the gyro noise a rigid-body transfer differentiates
    grows with frequency and would swamp the raw signal far from the CG. The onset is the first
    sample in ``[t_from, t_to]`` whose deviation from the level before it exceeds ``ONSET_FRACTION``
    of the window's peak deviation and ``ONSET_SNR`` noise deviations (the flare's own slow motion
    far from the CG must not count), if the peak is that high; else None. Returns ``(time or None, peak / noise)``. [s], [-]

    Parameters
    ----------
    t : numpy.ndarray
        Sample times, increasing and evenly spaced. [s]
    up : numpy.ndarray
        Vertical specific force above the strut, up positive. [m/s^2]
    fc : float
        Nominal suspension frequency. [Hz]
    t_from, t_to : float
        Search window. [s]

    Raises
    ------
    SignalError
        If ``t`` or ``up`` holds NaN or infinite values.
    """
    if not (np.all(np.isfinite(up)) and np.all(np.isfinite(t))):
        raise SignalError("the record holds NaN or infinite samples: no onset can be found in it")
    rate = 1.0 / float(np.median(np.diff(t)))
    sos = dsp.butter_sos(4, min(LOWPASS * fc, 0.4 * rate), "lowpass", rate)
    smooth = dsp.sosfiltfilt(sos, up) if up.size > 27 else up
    base = (t >= t_from - ONSET_BASELINE[0]) & (t < t_from - ONSET_BASELINE[1])
    window = (t >= t_from) & (t <= t_to)
    if np.count_nonzero(base) < 3 or np.count_nonzero(window) < 3:
        return None, 0.0
    level, noise = float(np.median(smooth[base])), float(np.std(smooth[base]))
    dev = np.abs(smooth[window] - level)
    peak = float(np.max(dev))
    ratio = peak / noise if noise > 0 else math.inf
    if ratio < ONSET_SNR:
        return None, ratio
    first = int(np.flatnonzero(dev > max(ONSET_FRACTION * peak, ONSET_SNR * noise))[0])
    return float(t[window][first]), ratio


def min_rate(fc: float) -> float:
    """The slowest record that can identify a strut of nominal suspension frequency ``fc``. [Hz]"""
    return RATE_FACTOR * fc


@dataclass(frozen=True)
class CgOnlyFit:
    """The fit of one strut from the fuselage's response.

    Attributes
    ----------
    identified : bool
    reason : str or None
        Why not identified.
    health, health_sigma : float
        Damper coefficient relative to nominal. [-]
    stiffness_ratio, stiffness_ratio_sigma : float
        Spring force relative to nominal. [-]
    zeta2, zeta2_sigma : float
        Eq. (8)'s equivalent linear damping ratio at the simulated peak stroke velocity. [-]
    frequency, frequency_sigma : float
        ``sqrt(k2/M) / 2 pi`` of the fitted spring. [Hz]
    v0, v0_sigma : float
        The shock's velocity (the strut's contact sink rate). [m/s]
    sigma : float
        The shock's Gaussian width. [s]
    contact : float
        The shock's start ``t_c - 3 sigma`` from the record's start. [s]
    peak_stroke_velocity, peak_stroke : float
        Of the fitted simulation. [m/s], [m]
    fit_quality : float
        ``1 - |residual|^2 / |target|^2`` on the low-passed, detrended record. [-]
    """

    identified: bool
    reason: str | None = None
    health: float = math.nan
    health_sigma: float = math.nan
    stiffness_ratio: float = math.nan
    stiffness_ratio_sigma: float = math.nan
    zeta2: float = math.nan
    zeta2_sigma: float = math.nan
    frequency: float = math.nan
    frequency_sigma: float = math.nan
    v0: float = math.nan
    v0_sigma: float = math.nan
    sigma: float = math.nan
    contact: float = math.nan
    peak_stroke_velocity: float = math.nan
    peak_stroke: float = math.nan
    fit_quality: float = math.nan


def _noise_spectrum(rest: FloatArray, fs: float, nfft: int) -> FloatArray:
    """One-sided noise power spectral density on ``rfft`` bins of ``nfft`` from the rest samples
    (Welch, linear detrend), flat at their variance when there are too few. [(m/s^2)^2/Hz]"""
    from scipy import signal

    f = np.fft.rfftfreq(nfft, 1.0 / fs)
    if rest.size < 16:
        var = float(np.var(rest)) if rest.size > 1 else 0.0
        return np.full(f.size, 2.0 * var / fs)
    fw, pw = signal.welch(rest, fs=fs, nperseg=min(rest.size, 64), detrend="linear")
    return np.asarray(np.interp(f, fw, pw))


def identify_cg_only(
    fuselage: FloatArray,
    fs: float,
    car: QuarterCar,
    *,
    pre_contact: float,
    sink_rate: float,
    sigmas: Sequence[float],
) -> CgOnlyFit:
    """Fit the strut to the fuselage's response above it (see the module notes).

    Parameters
    ----------
    fuselage : numpy.ndarray
        Vertical specific force above the strut, up positive, from ``pre_contact`` before the
        contact guess (the samples before it are the noise and offset reference). [m/s^2]
    fs : float
        Its rate. [Hz]
    car : QuarterCar
        The strut's nominal model (one strut).
    pre_contact : float
        Record start to the contact guess. [s]
    sink_rate : float
        The log's sink rate at the touchdown (the shock's starting velocity; NaN: 1 m/s). [m/s]
    sigmas : sequence of float
        The airframe's calibration shock widths. [s]
    """
    from scipy.optimize import least_squares

    x = np.asarray(fuselage, dtype=float)
    fc = float(np.asarray(car.fc))
    if fs < min_rate(fc):
        return CgOnlyFit(False, reason=f"not assessable at {fs:.0f} Hz, needs {min_rate(fc):.0f} Hz")
    rest = max(2, int(pre_contact * fs * 0.9))
    x = x[: round((pre_contact + FIT_PERIODS / fc) * fs)]
    n = x.size
    if n < rest + round(2.0 * fs / fc) or not np.all(np.isfinite(x)):
        return CgOnlyFit(False, reason=f"the record ({n} samples) is too short or not finite for the fit")
    model = _ResponseModel.build(x, rest, fs, fc, car, pre_contact)
    total = float(model.goal @ model.goal)
    if not total > 0:
        return CgOnlyFit(False, reason="no fuselage motion after the contact")
    sigma0 = math.sqrt(min(sigmas) * max(sigmas))
    s_lo, s_hi = SIGMA_BOUNDS[0] * min(sigmas), max(SIGMA_BOUNDS[1] / fc, 4.0 * max(sigmas))
    v_start = sink_rate if math.isfinite(sink_rate) and sink_rate > 0 else 1.0
    lower = np.array([math.log(HEALTH_BOUNDS[0]), math.log(STIFFNESS_BOUNDS[0]), V0_BOUNDS[0], math.log(s_lo), -CENTRE_SPAN])
    upper = np.array([math.log(HEALTH_BOUNDS[1]), math.log(STIFFNESS_BOUNDS[1]), V0_BOUNDS[1], math.log(s_hi), CENTRE_SPAN])
    try:
        theta0 = _start(model, total, v_start, (sigma0, s_hi), (lower, upper))
    except SimulationError as exc:
        return CgOnlyFit(False, reason=f"the strut model failed on the start grid: {exc}")
    try:
        sol = least_squares(
            model.residual,
            theta0,
            jac=model.jacobian,
            bounds=(lower, upper),
            x_scale=np.array([1.0, 1.0, 1.0, 1.0, 0.01]),
            ftol=TOLERANCE,
            xtol=TOLERANCE,
        )
    except (SimulationError, ValueError, np.linalg.LinAlgError) as exc:
        return CgOnlyFit(False, reason=f"the fit failed: {exc}")
    theta = sol.x
    r = sol.fun
    quality = 1.0 - float(r @ r) / total
    if quality < MIN_FIT_QUALITY:
        return CgOnlyFit(
            False, reason=f"the strut model explains only {quality:.0%} of the response above the strut", fit_quality=quality
        )
    pinned = [name for name, v, lo, hi in zip(PARAMETERS, theta, lower, upper) if v <= lo + 1e-6 or v >= hi - 1e-6]
    if pinned:
        return CgOnlyFit(False, reason=f"the fit ran to the bound of its {', '.join(pinned)}", fit_quality=quality)
    return _fitted(model, theta, r, x[:rest], fc, quality)


def _shaped(lowpass: FloatArray, poly: FloatArray, pinv: NDArray[Any], y: FloatArray) -> FloatArray:
    """``y`` low-passed (zero phase, along the last axis) and cleared of the nuisance polynomial. [m/s^2]"""
    from scipy import signal

    z = signal.sosfiltfilt(lowpass, y, axis=-1)
    return np.asarray(z - (z @ pinv.T) @ poly.T)


@dataclass
class _ResponseModel:
    """The fit's model of the fuselage's response above the strut, and its target.

    The strut's nominal parameters (``a2`` [N (s/m)^alpha], ``k2`` [N/m], ``M`` [kg], ``alpha`` [-]),
    the record's rate ``fs`` and length ``n``, the simulation's ``k`` times faster rate, the contact
    guess ``pre_contact`` [s], the shaping filter and polynomial (:func:`_shaped`), the shaped
    target ``goal`` [m/s^2] and the Jacobian's forward-difference ``steps`` (in ``theta``'s units).
    ``memo`` keeps the last batched evaluation for the optimiser's Jacobian call at the same point.
    """

    car: QuarterCar
    a2: float
    k2: float
    M: float
    alpha: float
    fs: float
    n: int
    k: int
    pre_contact: float
    lowpass: FloatArray
    poly: FloatArray
    pinv: NDArray[Any]
    goal: FloatArray
    steps: FloatArray
    memo: dict[bytes, tuple[FloatArray, FloatArray, FloatArray, FloatArray]] = field(default_factory=dict)

    @classmethod
    def build(cls, x: FloatArray, rest: int, fs: float, fc: float, car: QuarterCar, pre_contact: float) -> _ResponseModel:
        """The model of the record ``x`` (``rest`` samples before the contact) at rate ``fs`` [Hz]."""
        from scipy import signal

        n = x.size
        k = max(1, math.ceil(SIMULATION_RATE / fs))
        fs_sim = k * fs
        target = x - float(np.mean(x[:rest]))
        lowpass = signal.butter(4, min(LOWPASS * fc, 0.4 * fs), "lowpass", fs=fs, output="sos")
        t = np.arange(n) / max(n - 1, 1)
        poly = np.vstack([t**j for j in range(NUISANCE_DEGREE + 1)]).T
        pinv = np.linalg.pinv(poly)
        goal = _shaped(lowpass, poly, pinv, target)
        a2, k2, M = float(np.asarray(car.a2)), float(np.asarray(car.k2)), float(np.asarray(car.M))
        alpha = float(np.asarray(car.alpha))
        steps = np.array([1e-3, 1e-3, 1e-3, 1e-3, 0.1 / fs_sim])
        return cls(car, a2, k2, M, alpha, fs, n, k, pre_contact, lowpass, poly, pinv, goal, steps)

    def shaped(self, y: FloatArray) -> FloatArray:
        """:func:`_shaped` with this model's filter and polynomial. [m/s^2]"""
        return _shaped(self.lowpass, self.poly, self.pinv, y)

    def run(self, thetas: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Fuselage response at the record's rate, peak stroke velocity and peak stroke per row."""
        from scipy import signal

        k, n = self.k, self.n
        fs_sim = k * self.fs
        n_sim = n * k
        th = np.atleast_2d(thetas)
        cars = self.car.replace(a2=self.a2 * np.exp(th[:, 0]), k2=self.k2 * np.exp(th[:, 1]))
        width = np.exp(th[:, 3])
        pulse = GaussianPulse(V0=th[:, 2], sigma=width, tc=self.pre_contact + 3.0 * width + th[:, 4])
        x0dd = pulse.sample(fs_sim, n_sim / fs_sim)[..., :n_sim]
        r = simulate(cars, x0dd, fs_sim, method=FIT_METHOD)
        out = signal.resample_poly(r.x2dd, 1, k, axis=-1)[..., :n] if k > 1 else r.x2dd
        return np.asarray(out), np.max(np.abs(r.stroke_rate), axis=-1), np.max(r.stroke, axis=-1)

    def evaluate(self, theta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Residual, Jacobian (forward differences), peak stroke velocities and strokes at ``theta``
        and its steps: one batched simulation (its cost hardly depends on the batch), kept for the
        Jacobian call the optimiser makes at the same point."""
        key = theta.tobytes()
        if key not in self.memo:
            steps = self.steps
            rows = np.vstack([theta[None, :], theta[None, :] + np.diag(steps)])
            out, vmax, stroke = self.run(rows)
            shaped_out = self.shaped(out)
            jac = ((shaped_out[1:] - shaped_out[0]) / steps[:, None]).T
            self.memo.clear()
            self.memo[key] = (shaped_out[0] - self.goal, np.asarray(jac), vmax, stroke)
        return self.memo[key]

    def residual(self, theta: FloatArray) -> FloatArray:
        """The shaped model less the shaped record at ``theta``. [m/s^2]"""
        return self.evaluate(theta)[0]

    def jacobian(self, theta: FloatArray) -> FloatArray:
        """The residual's Jacobian at ``theta``. [m/s^2 per unit of theta]"""
        return self.evaluate(theta)[1]


def _start(
    model: _ResponseModel, total: float, v_start: float, widths: tuple[float, float], bounds: tuple[FloatArray, FloatArray]
) -> FloatArray:
    """The fit's start: the best of the health, stiffness and shock-width grid, each with the shock
    amplitude that fits it best (exact for a linear strut), clipped inside the ``bounds``.

    ``total`` is the shaped record's sum of squares [(m/s^2)^2], ``v_start`` the log's sink rate
    [m/s], ``widths`` the airframe's mid calibration width and the upper width bound [s].
    """
    sigma0, s_hi = widths
    lower, upper = bounds
    width_grid = (sigma0, math.sqrt(sigma0 * s_hi)) if s_hi > 2.0 * sigma0 else (sigma0,)
    grid = np.array(
        [[math.log(h), math.log(s), v_start, math.log(w), 0.0] for h in HEALTH_GRID for s in STIFFNESS_GRID for w in width_grid]
    )
    responses = model.shaped(model.run(grid)[0])
    goal = model.goal
    num, den = responses @ goal, np.einsum("ij,ij->i", responses, responses)
    scale = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    cost = total - scale * num
    best = int(np.argmin(np.where(scale > 0, cost, np.inf)))
    theta0 = grid[best].copy()
    theta0[2] = float(np.clip(v_start * scale[best], *V0_BOUNDS))
    return np.asarray(np.clip(theta0, lower + 1e-9, upper - 1e-9))


def _fitted(model: _ResponseModel, theta: FloatArray, r: FloatArray, rest: FloatArray, fc: float, quality: float) -> CgOnlyFit:
    """The identified strut at the optimum ``theta`` with residual ``r``: its covariance (the rest
    samples' noise propagated through the fit, plus what the residual's Newey-West shows beyond it)
    and eq. (8)'s zeta2."""
    from scipy import signal

    fs = model.fs
    _, J, vmax, stroke = model.evaluate(theta)
    # noise: its spectrum from the rest samples, propagated through the fit (first order)
    try:
        bread = np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        return CgOnlyFit(False, reason="the fit is singular: the record holds too little of the strut's response")
    nfft = 1 << int(2 * model.n).bit_length()
    W = np.fft.rfft(signal.sosfiltfilt(model.lowpass, J, axis=0), nfft, axis=0)
    psd = _noise_spectrum(rest - float(np.mean(rest)), fs, nfft)
    weight = np.full(psd.size, 2.0)
    weight[0] = weight[-1] = 1.0
    meat = np.real((W.conj() * (weight * psd * fs / 2.0)[:, None]).T @ W) / nfft
    noise = bread @ meat @ bread
    # the residual of an output-error fit is the noise plus model error: its Newey-West covariance counts
    # the noise again, so only what it shows beyond the rest samples' noise is added
    beyond = np.linalg.eigh(_hac_covariance(J, r, round(HAC_PERIODS * fs / fc)) - noise)
    cov = noise + (beyond.eigenvectors * np.maximum(beyond.eigenvalues, 0.0)) @ beyond.eigenvectors.T
    z, dz = _zeta2_slopes(model, theta, vmax)
    h, s = math.exp(theta[0]), math.exp(theta[1])
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    w2 = math.sqrt(model.k2 * s / model.M)
    return CgOnlyFit(
        True,
        health=h,
        health_sigma=h * float(sd[0]),
        stiffness_ratio=s,
        stiffness_ratio_sigma=s * float(sd[1]),
        zeta2=z,
        zeta2_sigma=math.sqrt(max(float(dz @ cov @ dz), 0.0)),
        frequency=w2 / (2.0 * math.pi),
        frequency_sigma=0.5 * float(sd[1]) * w2 / (2.0 * math.pi),
        v0=float(theta[2]),
        v0_sigma=float(sd[2]),
        sigma=math.exp(theta[3]),
        contact=model.pre_contact + float(theta[4]),
        peak_stroke_velocity=float(vmax[0]),
        peak_stroke=float(stroke[0]),
        fit_quality=quality,
    )


def _zeta2_slopes(model: _ResponseModel, theta: FloatArray, vmax: FloatArray) -> tuple[float, FloatArray]:
    """Eq. (8)'s zeta2 at the simulated peak stroke velocity and its slopes over the parameters, from
    the peak velocities ``vmax`` [m/s] of ``theta`` and its forward steps. [-], [1/unit of theta]"""
    steps = model.steps
    a2, k2, M, alpha = model.a2, model.k2, model.M, model.alpha
    near = np.vstack([theta[None, :], theta[None, :] + np.diag(steps)])

    def zeta(th: FloatArray, v: float) -> float:
        gain = a2 * math.exp(th[0]) * 2.0 * v ** (alpha - 1.0) / (alpha + 1.0)
        return gain / (2.0 * math.sqrt(k2 * math.exp(th[1]) * M))

    z = zeta(theta, float(vmax[0]))
    dz = np.array([(zeta(near[i + 1], float(vmax[i + 1])) - z) / steps[i] for i in range(theta.size)])
    return z, dz
