"""A strut's contact in its gear accelerometer: when it touched, and the shock that hit it.

The damping estimate of a power-law strut depends on the shock amplitude (the contact sink rate
``V0`` of the strut), so ``gearmon analyze`` needs ``V0`` per strut, and it needs the record to
start ``PRE_CONTACT`` before the contact, as the calibrations assume.

* :func:`find_contact`: the first gear-accelerometer sample whose deviation from its pre-impact
  level exceeds ``CONTACT_FRACTION`` of the impact's peak deviation. For the paper's Gaussian
  velocity pulse the ground acceleration rises through 5 % of its peak ``3.0 sigma`` before the
  pulse centre, i.e. at the contact itself; the tire delays the gear's rise by a few ms.
* :func:`fit_shock`: the Gaussian pulse (eq. 9) whose response through the strut's nominal
  quarter-car model best matches the first ``FIT_WINDOW`` of the measured gear acceleration
  (least squares over a grid of pulse widths and sink rates, the pulse's timing refined to the
  sample, the amplitude then refined by one linear least-squares scale). It is the model the
  calibrations invert, run forward: the gear's own momentum change, not the CG descent, decides
  ``V0``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import SignalError
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, simulate

#: Contact: the gear's deviation first exceeds this fraction of the impact's peak deviation. [-]
CONTACT_FRACTION = 0.05
#: The deviation must also exceed this many standard deviations of the pre-impact samples. [-]
CONTACT_NOISE_FACTOR = 6.0
#: The pre-impact level is the median over this span before the search window. [s]
BASELINE_SPAN = 0.5
#: The fit compares this much of the record after the contact. [s]
FIT_WINDOW = 0.35
#: Sink-rate grid of the fit (the amplitude is then refined continuously). [m/s]
FIT_SINK_RATES = tuple(round(float(v), 3) for v in np.geomspace(0.2, 6.0, 16))
#: Pulse widths spanned, as factors of the airframe's calibration widths' range. [-]
FIT_SIGMA_FACTORS = (0.5, 2.0)
FIT_SIGMA_COUNT = 17
#: A nonlinear strut's V0 is then searched over this fraction either side of the scaled template's
#: (its response does not scale with the shock), on this many points. [-]
FIT_REFINE_SPAN = 0.3
FIT_REFINE_COUNT = 13
#: Pulse-centre offsets tried around the nominal ``PRE_CONTACT + 3 sigma``. [s]
FIT_SHIFT = 0.03


@dataclass(frozen=True)
class ShockFit:
    """The Gaussian pulse fitted to a strut's gear record.

    Attributes
    ----------
    pulse : GaussianPulse
        ``V0`` [m/s], ``sigma`` [s], ``tc`` [s from the record's start].
    residual : float
        RMS of the fit's residual over the window, relative to the RMS of the measured window. [-]
    """

    pulse: GaussianPulse
    residual: float

    @property
    def sink_rate(self) -> float:
        """The strut's contact sink rate ``V0``. [m/s]"""
        return float(np.asarray(self.pulse.V0))


def find_contact(t: FloatArray, gear_up: FloatArray, t_from: float, t_to: float) -> float | None:
    """Time of the strut's first contact in ``[t_from, t_to]``, or None when no impact shows. [s]

    Parameters
    ----------
    t : numpy.ndarray
        Sample times, increasing. [s]
    gear_up : numpy.ndarray
        Gear vertical specific force, up positive (about +g at rest). [m/s^2]
    t_from, t_to : float
        Search window. [s]
    """
    window = (t >= t_from) & (t <= t_to)
    before = (t >= t_from - BASELINE_SPAN) & (t < t_from)
    if np.count_nonzero(window) < 8:
        return None
    x = gear_up[window]
    # the level before the impact: the preceding span, else the window's first samples (a stream
    # that starts just before the touchdown); the noise from the first differences (robust to the
    # impact and to slow motion: MAD of the differences / sqrt 2)
    level = float(np.median(gear_up[before])) if np.count_nonzero(before) >= 3 else float(np.median(x[:3]))
    spread = 1.4826 * float(np.median(np.abs(np.diff(x)))) / math.sqrt(2.0)
    dev = np.abs(x - level)
    peak = float(np.max(dev))
    threshold = max(CONTACT_FRACTION * peak, CONTACT_NOISE_FACTOR * spread)
    if peak <= CONTACT_NOISE_FACTOR * spread or peak == 0.0:
        return None
    first = int(np.flatnonzero(dev > threshold)[0])
    return float(t[window][first])


def fit_shock(car: QuarterCar, gear_up: FloatArray, fs: float, *, pre_contact: float, sigmas: Sequence[float]) -> ShockFit:
    """Fit the shock pulse to a gear record that starts ``pre_contact`` before the contact.

    Parameters
    ----------
    car : QuarterCar
        The strut's nominal model (a single strut).
    gear_up : numpy.ndarray
        Gear vertical specific force, up positive, from the record's start. [m/s^2]
    fs : float
        Its sampling rate. [Hz]
    pre_contact : float
        Time from the record's start to the contact. [s]
    sigmas : sequence of float
        The airframe's calibration pulse widths; the fit spans ``FIT_SIGMA_FACTORS`` around them. [s]
    """
    n = round((pre_contact + FIT_WINDOW) * fs)
    if gear_up.size < n or n < 8:
        raise SignalError(f"the gear record is too short to fit the shock: {gear_up.size} samples, needs {n}")
    measured = gear_up[:n] - float(np.median(gear_up[: max(2, int(pre_contact * fs * 0.8))]))
    scale = float(np.sqrt(np.mean(measured**2)))
    if scale == 0.0:
        raise SignalError("the gear record shows no impact")
    lo, hi = min(sigmas) * FIT_SIGMA_FACTORS[0], max(sigmas) * FIT_SIGMA_FACTORS[1]
    sigma_grid = np.geomspace(lo, hi, FIT_SIGMA_COUNT)
    shift_steps = np.arange(-round(FIT_SHIFT * fs), round(FIT_SHIFT * fs) + 1)
    # simulate a longer span so that shifted templates stay defined
    pad = int(shift_steps.max())
    length = n + 2 * pad
    pulses = [(v0, s) for v0 in FIT_SINK_RATES for s in sigma_grid]
    x0dd = np.stack(
        [GaussianPulse(V0=v0, sigma=s, tc=pad / fs + pre_contact + 3.0 * s).sample(fs, length / fs)[:length] for v0, s in pulses]
    )
    batch = QuarterCar.stack([car] * len(pulses))
    x1dd = simulate(batch, x0dd, fs).x1dd
    best = (math.inf, 0, 0, 1.0)
    for shift in shift_steps:
        seg = x1dd[:, pad + shift : pad + shift + n]
        # amplitude refinement: best scale a of each template, residual of a * template
        num = seg @ measured
        den = np.einsum("ij,ij->i", seg, seg)
        a = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
        res = np.einsum("ij,ij->i", seg, seg) * a**2 - 2 * a * num + measured @ measured
        i = int(np.argmin(res))
        if res[i] < best[0]:
            best = (float(res[i]), i, int(shift), float(a[i]))
    best_res, best_i, best_shift, best_a = best
    v0, s = pulses[best_i]
    pulse = GaussianPulse(V0=v0 * best_a, sigma=float(s), tc=pre_contact + 3.0 * float(s) - best_shift / fs)
    fit = ShockFit(pulse=pulse, residual=math.sqrt(max(best_res, 0.0) / n) / scale)
    return refine_sink_rate(car, gear_up, fs, fit, pre_contact=pre_contact)


def refine_sink_rate(car: QuarterCar, gear_up: FloatArray, fs: float, fit: ShockFit, *, pre_contact: float) -> ShockFit:
    """The fit's ``V0`` searched again for a nonlinear strut, its width and timing kept.

    A power-law damper's or a gas spring's response does not scale with the shock, so the scaled
    template's ``V0`` is only a first guess: ``V0`` is searched over ``FIT_REFINE_SPAN`` either side
    of it by the unscaled residual (a parabola through the best three of ``FIT_REFINE_COUNT``). A
    linear strut's fit is returned as it is. Call it again with the strut's identified model (its
    health and stiffness) when the nominal one was used first: a worn orifice damper changes the
    gear's response to the same shock.

    Parameters
    ----------
    car : QuarterCar
        The strut's model (a single strut).
    gear_up : numpy.ndarray
        The gear record :func:`fit_shock` was given. [m/s^2]
    fs : float
        Its sampling rate. [Hz]
    fit : ShockFit
        The fit to refine.
    pre_contact : float
        As for :func:`fit_shock`. [s]
    """
    amplitude = float(np.asarray(fit.pulse.V0))
    if (car.is_linear and not car.has_gas_spring) or not amplitude > 0:
        return fit
    n = round((pre_contact + FIT_WINDOW) * fs)
    measured = gear_up[:n] - float(np.median(gear_up[: max(2, int(pre_contact * fs * 0.8))]))
    scale = float(np.sqrt(np.mean(measured**2)))
    sigma, tc = float(np.asarray(fit.pulse.sigma)), float(np.asarray(fit.pulse.tc))
    v0s = amplitude * np.linspace(1.0 - FIT_REFINE_SPAN, 1.0 + FIT_REFINE_SPAN, FIT_REFINE_COUNT)
    x0 = np.stack([GaussianPulse(V0=float(v), sigma=sigma, tc=tc).sample(fs, n / fs)[:n] for v in v0s])
    seg = simulate(QuarterCar.stack([car] * v0s.size), x0, fs).x1dd
    res = np.sum((seg - measured) ** 2, axis=1)
    k = int(np.argmin(res))
    best, best_res = float(v0s[k]), float(res[k])
    if 0 < k < v0s.size - 1:
        den = res[k - 1] - 2.0 * res[k] + res[k + 1]
        if den > 0:
            best = float(v0s[k] + 0.5 * (v0s[1] - v0s[0]) * (res[k - 1] - res[k + 1]) / den)
    residual = math.sqrt(max(best_res, 0.0) / n) / scale if scale > 0 else math.nan
    return ShockFit(pulse=GaussianPulse(V0=best, sigma=sigma, tc=tc), residual=residual)
