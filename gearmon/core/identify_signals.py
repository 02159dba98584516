"""The two accelerometer records turned into the identification's inputs: stroke acceleration, velocity, stroke.

:func:`stroke_signals` (and its checked variants) integrate the difference of the gear and fuselage
records into the strut's stroke velocity and stroke, remove the sensors' relative offset and
estimate their noise (:class:`StrokeSignals`). Beside it are the filters and integrators every fit
uses: the band-pass around the nominal suspension frequency and the stroke's high-pass
(Butterworth designs kept per rate and frequency), the exactly self-adjoint zero-phase filter and a
third-order cumulative integral. Inputs and outputs are SI: [m/s^2], [m/s], [m], rates in [Hz].
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core import dsp
from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, SignalError

#: Band of the fit relative to the nominal suspension frequency (lower, upper edge). [-]
BAND = (0.3, 3.0)
#: Butterworth order of each edge of the band-pass (applied forward and backward: twice this). [-]
BAND_ORDER = 2
#: The integrated stroke velocity and stroke are high-passed (second-order Butterworth, forward and
#: backward) at this fraction of the nominal suspension frequency (:func:`stroke_signals`). [-]
VELOCITY_HIGHPASS = 0.1
#: Fewer rest samples than this give no estimate of the sensors' relative offset and noise
#: (:func:`stroke_signals`). [-]
MIN_REST_SAMPLES = 8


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
    target_noise : float or None
        The fit's target is not the fuselage record but the strut's own force per sprung mass
        (:func:`with_target`, the rigid airframe's joint path): the standard deviation of its noise;
        None: the target is ``fuselage``, whose noise also reaches the stroke. [m/s^2]
    nuisance : numpy.ndarray, shape (m, n)
        Extra nuisance regressors of the target (the airframe's aerodynamic states in the joint
        path), filtered as the target is; empty by default. [any]
    in_contact : numpy.ndarray or None
        A strut resting topped out before the contact (:func:`with_target`): 1 where it works
        (below its top stop), 0 where it hangs topped out, -1 past the stretch its stroke is trusted
        over; None: it rests at its static position. [-]
    spring_column : numpy.ndarray or None
        Then also its spring column, ``-in_contact * law(s)`` of its compression from full extension
        ``s = -stroke`` (:mod:`gearmon.core.identify_joint`). [m]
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
    target_noise: float | None = None
    nuisance: FloatArray = field(default_factory=lambda: np.empty((0, 0)))
    in_contact: FloatArray | None = None
    spring_column: FloatArray | None = None


def _noise(x: FloatArray, rest: int) -> float:
    """Standard deviation of a record's noise (see :class:`StrokeSignals`). [m/s^2]"""
    if rest > 0:
        return float(np.std(x[:rest]))
    tail = np.diff(x[-max(3, x.size // 10) :])
    return float(np.std(tail)) / math.sqrt(2.0) if tail.size > 1 else 0.0


def stroke_signals(
    gear: FloatArray, fuselage: FloatArray, fs: float, fc: float, rest_samples: int = 0, *, highpass: bool = True
) -> StrokeSignals:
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
    highpass : bool
        False: ``stroke_velocity`` is ``velocity_raw`` and ``stroke`` its integral, neither high-passed
        (for :func:`with_target` with a spring law, which reads and removes the drift itself where
        the leg tops out, and would discard the high-passed pair).
    """
    x1, x2 = _checked(gear, fuselage, fs, fc)
    return _stroke_signals(x1, x2, fs, fc, rest_samples, stroke=True, highpass=highpass)


#: A strut resting topped out before the contact works where its compression from full extension
#: exceeds this; above it the stop carries the hanging leg. [m]
TOPPED_OUT_STROKE = 1e-2


def with_target(
    sig: StrokeSignals,
    target: FloatArray,
    nuisance: FloatArray | None = None,
    spring_law: Callable[[FloatArray], FloatArray] | None = None,
    fc: float = math.nan,
) -> StrokeSignals:
    """``sig`` (with its stroke) with the fit's target replaced by ``target`` (the strut's own force per
    sprung mass, same grid) and ``nuisance`` rows appended as nuisance regressors: the stroke still
    comes from the two accelerometers. Its noise is read as :class:`StrokeSignals` reads the
    records'. [m/s^2]

    ``spring_law``: the strut rests topped out before the contact (hanging in the air, as every
    leg of a rigid airframe does), so its stroke from rest is its compression from full extension
    ``s`` [m], integrated from rest without the high-pass (the strut does not return to its start:
    it stands at its static position after the landing, or tops out again in a bounce). The law
    gives the nominal spring force over the nominal tangent stiffness at the static position as a
    function of ``s`` [m]: its scale is fitted. Where the strut is topped out (``s`` below
    ``TOPPED_OUT_STROKE``) the force law does not hold, the stop carries the hanging leg: there the
    damper and spring columns are zero and two nuisance columns take the stop's force, a constant
    and the gear record (the leg's weight and inertia).
    """
    x = np.asarray(target, dtype=float)
    if x.shape != sig.fuselage.shape or not np.all(np.isfinite(x)):
        raise SignalError(f"the fit target must be finite and of the records' shape {sig.fuselage.shape}, got {x.shape}")
    extra = np.empty((0, x.size)) if nuisance is None else np.atleast_2d(np.asarray(nuisance, dtype=float))
    if extra.shape[1] != x.size or not np.all(np.isfinite(extra)):
        raise SignalError(f"nuisance regressors must be finite rows of {x.size} samples, got {extra.shape}")
    if spring_law is None:
        return replace(sig, fuselage=x, target_noise=_noise(x, sig.rest_samples), nuisance=extra)
    if not (math.isfinite(fc) and fc > 0):
        raise ParameterError(f"a spring law needs the nominal suspension frequency fc > 0 Hz, got {fc!r}")
    velocity, stroke, held = _topped_out_drift(sig, spring_law, fc)
    s = np.maximum(-stroke, 0.0)
    contact = (s > TOPPED_OUT_STROKE).astype(float)
    contact[held:] = -1.0  # the stroke unknown there (neither working nor hanging): no sample of the fit
    topped = (contact == 0).astype(float)
    law = np.asarray(spring_law(s), dtype=float)
    gear = sig.fuselage - sig.stroke_acceleration
    return replace(
        sig,
        fuselage=x,
        target_noise=_noise(x, sig.rest_samples),
        nuisance=np.vstack([extra, topped, topped * gear, topped * s]),
        stroke=stroke,
        velocity_raw=velocity,
        in_contact=contact,
        spring_column=-(contact > 0).astype(float) * law,
    )


#: The stroke from rest is read for the drift in stretches this long. [s]
TOPPED_CHUNK = 0.25
#: A stretch counts as topped out if its stroke from rest keeps to a line within this rms (a stop's deflection changes by
#: millimetres with the load; a rebound moves centimetres in a chunk). [m]
TOPPED_STILL = 1e-3
#: A topped-out stretch is taken only where the stroke integrated from rest, less the drift found so
#: far, is within this fraction of the static compression of full extension. [-]
TOPPED_OUT_FRACTION = 0.3
#: Past the last topped-out stretch the stroke is trusted for this many nominal periods of the
#: strut's work from its next contact (not from the stretch: a leg that never tops out again after
#: the touchdown works from a moment after the rest before it). [-]
TRUSTED_PERIODS = 1.0


def _static_compression(spring_law: Callable[[FloatArray], FloatArray], fs: float, fc: float) -> float:
    """Compression from full extension at rest on the ground: where the law reaches ``g / omega2^2``
    (the static force over the tangent stiffness, ``k2 = M omega2^2``), by bisection. [m]"""
    goal = 9.80665 / (2.0 * math.pi * fc) ** 2
    lo, hi = 0.0, 10.0 * goal
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if float(np.asarray(spring_law(np.array([mid])))[0]) < goal else (lo, mid)
    return 0.5 * (lo + hi)


def _topped_out_drift(
    sig: StrokeSignals, spring_law: Callable[[FloatArray], FloatArray], fc: float
) -> tuple[FloatArray, FloatArray, int]:
    """The stroke velocity and stroke from rest of a strut that tops out again (bounces), re-zeroed
    where it does, and the samples from the record's start over which they hold. [m/s], [m], [-]

    Integrated twice from rest, the records' offset and noise drift the stroke (a bias of 1e-3 m/s^2
    is 18 mm after 6 s). Where the strut is topped out the truth is known: no stroke velocity, no
    stroke. The record is read in stretches of ``TOPPED_CHUNK``; one whose stroke keeps still
    (``TOPPED_STILL``) near full extension once the drift so far is taken off
    (``TOPPED_OUT_FRACTION`` of the static compression, :func:`_static_compression` at ``fc`` [Hz]:
    a strut standing still on the ground sits there instead) is topped out, and its mean stroke is
    the drift there. The drift is interpolated linearly between those stretches, continued at its
    last rate after the last, and removed (the velocity's by the interpolation's slope)."""
    fs, n = sig.fs, sig.velocity_raw.size
    v0 = sig.velocity_raw
    y0 = _cumulative_simpson(v0, 1.0 / fs)
    s_static = _static_compression(spring_law, fs, fc)
    t = np.arange(n) / fs
    at: list[float] = []
    ay: list[float] = []
    chunk = max(3, round(TOPPED_CHUNK * fs))
    starts = np.arange(0, n, chunk)
    count = np.diff(np.append(starts, n)).astype(float)
    tc = t - t[np.minimum(np.arange(n) // chunk * chunk, n - 1)]  # time within the stretch (conditioning)
    sums = [np.add.reduceat(x, starts) for x in (tc, y0, tc * tc, tc * y0, y0 * y0)]
    t_mean, y_mean = sums[0] / count, sums[1] / count
    var_t = sums[2] / count - t_mean**2
    cov = sums[3] / count - t_mean * y_mean
    var_y = sums[4] / count - y_mean**2
    # the rms about each stretch's own least-squares line, in closed form
    resid = np.sqrt(np.maximum(var_y - np.where(var_t > 0, cov * cov / np.where(var_t > 0, var_t, 1.0), 0.0), 0.0))
    centre = t[starts] + t_mean
    for k in range(starts.size):
        tm, ym = float(centre[k]), float(y_mean[k])
        if len(at) >= 2:  # the drift so far, continued linearly
            predicted = ay[-1] + (ay[-1] - ay[-2]) / (at[-1] - at[-2]) * (tm - at[-1])
        else:
            predicted = ay[-1] if at else 0.0
        still = count[k] < 3 or resid[k] < TOPPED_STILL
        if still and ym - predicted > -TOPPED_OUT_FRACTION * s_static:
            at.append(tm)
            ay.append(ym)
    if not at:
        return v0, y0, min(n, round(fs / fc))
    drift_y = np.interp(t, at, ay)
    if len(at) >= 2:
        after = t > at[-1]
        drift_y[after] = ay[-1] + (ay[-1] - ay[-2]) / (at[-1] - at[-2]) * (t[after] - at[-1])
    # past the last reading the drift grows unchecked (a strut that settles on its static position
    # does not top out again): the stroke is trusted for TRUSTED_PERIODS from the next contact
    y = y0 - drift_y
    last = min(n - 1, round(at[-1] * fs))
    working = np.flatnonzero(-y[last:] > TOPPED_OUT_STROKE)
    start = last + int(working[0]) if working.size else last
    return v0 - np.gradient(drift_y, 1.0 / fs), y, min(n, round(start + TRUSTED_PERIODS * fs / fc))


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


def _stroke_signals(
    x1: FloatArray, x2: FloatArray, fs: float, fc: float, rest_samples: int, *, stroke: bool, highpass: bool = True
) -> StrokeSignals:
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
    if not highpass:
        y_raw = _cumulative_simpson(v_raw, dt)
        return StrokeSignals(fs, x2, d, v_raw, y_raw, v_raw, v_raw, rest, _noise(x1, rest), _noise(x2, rest))
    v = _cumulative_trapezoid(d, dt)
    # the sensors' offset and noise, integrated, wander off (b t, a random walk); the strut's own
    # stroke velocity has almost nothing below a fraction of its suspension frequency (its integral,
    # the stroke, starts and ends at rest), so a zero-phase high-pass there removes the wander
    v = dsp.sosfiltfilt(hp, v)
    y = _cumulative_trapezoid(v, dt)
    # the same for the stroke: the velocity's remaining wander, integrated, would move a gas spring's
    # operating point (docs/identification.md, step 1)
    y = dsp.sosfiltfilt(hp, y)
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
    """A Butterworth filter in second-order sections (:func:`gearmon.core.dsp.butter_sos`, the design
    of ``scipy.signal.butter`` without importing scipy.signal), kept per design: a strut's rate and
    nominal frequency repeat landing after landing (callers must not write to it). [-]"""
    return dsp.butter_sos(order, edges, btype, fs)


def _highpass(fs: float, fc: float) -> NDArray[Any]:
    """The stroke's high-pass at ``VELOCITY_HIGHPASS * fc`` (:func:`stroke_signals`). [-]"""
    return _butter(2, VELOCITY_HIGHPASS * fc, "highpass", fs)


def _cumulative_trapezoid(y: FloatArray, dx: float) -> FloatArray:
    """Cumulative trapezoid integral from 0 (``scipy.integrate.cumulative_trapezoid(y, dx=dx,
    initial=0)``, the same operations). [y s]"""
    return np.concatenate([[0.0], np.cumsum(dx * (y[1:] + y[:-1]) / 2.0)])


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


def _zero_phase(sos: NDArray[Any], x: FloatArray) -> FloatArray:
    """Forward-backward filtering along the last axis from rest, without padding: exactly self-adjoint
    (``R F R F`` with ``F`` the causal filter and ``R`` time reversal), so the noise propagation of
    :func:`_noise_covariance` can apply it in adjoint order. Its edge transients need no care: every
    column passes the same operator and the nuisance columns take what a constant leaves."""
    forward = dsp.sosfilt(sos, x, axis=-1)
    return np.asarray(dsp.sosfilt(sos, forward[..., ::-1], axis=-1)[..., ::-1])
