"""Accelerometers checked against what they must read: 1 g when the airframe is steady, one another while rigidly joined.

A scale error (a wrong range setting, a unit slip, a failing sensor) reads as a damper change: the
strut's force, recovered from the body's motion, scales with the CG IMU's gain, and its stroke,
integrated from the gear accelerometer less the fuselage's, takes a gear gain error as a stroke
hundreds of times too long. Two facts find it without any model of the strut:

* **Steady, an accelerometer reads 1 g.** Wherever the airframe neither turns nor changes its vertical
  speed (at rest on the ground, or in steady flight), its specific force is ``g`` upward, and a
  body-fixed accelerometer along the body's z axis reads ``g cos(pitch) cos(roll)``. Steady stretches
  are found from the gyros alone (:func:`steady_windows`: a window whose mean rate stays below
  ``STEADY_RATE``); the accelerometer's gain is the median over them of its mean over that expected
  reading.
* **Rigidly joined, two accelerometers read the same.** A leg hanging on its top stop in the air
  moves with the airframe: its gear accelerometer (along the strut) reads what the fuselage record
  above it reads. The ratio of the two over the hanging stretch is the gear's gain over the fuselage's.

A gain more than ``GAIN_TOLERANCE`` from 1, by more than ``FAULT_SIGMAS`` of its own standard error
besides, is flagged. SI: [m/s^2], [rad], [rad/s], [s], [Hz].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.units import STANDARD_GRAVITY

#: A calibrated accelerometer's scale error stays well inside this (MEMS IMUs after the autopilot's
#: calibration: 0.5-2 %; the steady-flight reading's own spread in light turbulence about 1 %); a
#: range, unit or gain fault is 10 % or more. [-]
GAIN_TOLERANCE = 0.05
#: ... and beyond the tolerance by this many of the reading's standard errors (a noisy reading near the
#: tolerance is not a fault). [-]
FAULT_SIGMAS = 3.0
#: Steady windows: this long, with the gyros' mean rate magnitude below ``STEADY_RATE``. [s]
STEADY_WINDOW = 0.5
#: A window is steady if the gyros' mean rate is below this: a coordinated pull-up at load factor
#: ``n`` pitches at ``(n - 1) g / V``, so 0.01 rad/s bounds ``n - 1`` to 0.06 at 60 m/s and far less
#: at taxi speeds. [rad/s]
STEADY_RATE = 0.01
#: Fewer steady windows than this check nothing. [-]
MIN_STEADY_WINDOWS = 2
#: Fewer hanging samples than this check no gear gain. [-]
MIN_HANGING_SAMPLES = 8


@dataclass(frozen=True)
class GainCheck:
    """An accelerometer's gain read from what it must read.

    Attributes
    ----------
    gain : float
        The measured scale: reading over expected. [-]
    sigma : float
        Its standard error: the median's over the steady windows (``1.25 std / sqrt(n)`` of the
        per-window readings), or the ratio's from the records' scatter (hanging). [-]
    seconds : float
        How much record it was read on. [s]
    basis : str
        ``"steady"`` (1 g in steady windows) or ``"hanging"`` (against the fuselage record).
    """

    gain: float
    sigma: float
    seconds: float
    basis: str

    @property
    def faulty(self) -> bool:
        """True when the gain is more than ``GAIN_TOLERANCE`` plus ``FAULT_SIGMAS`` standard errors from 1."""
        return not abs(self.gain - 1.0) <= GAIN_TOLERANCE + FAULT_SIGMAS * self.sigma

    def describe(self, what: str) -> str:
        """The finding in words, for a refusal or a warning."""
        if self.basis == "steady":
            how = f"{self.gain:.2f} g where the gyros show the airframe steady ({self.seconds:.1f} s of the record)"
        else:
            how = f"{self.gain:.2f} times the fuselage record while the leg hangs in the air ({self.seconds:.2f} s)"
        return f"{what} reads {how}, expected 1 within {GAIN_TOLERANCE:.2f}: a gain, range or unit error"


def steady_windows(t: FloatArray, p: FloatArray, q: FloatArray, r: FloatArray | None = None) -> list[slice]:
    """The ``STEADY_WINDOW``-long stretches of ``t`` [s] where the gyros' mean rate magnitude
    (``p``, ``q`` and ``r`` if given [rad/s]) stays below ``STEADY_RATE``, as index slices."""
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        return []
    rate = np.hypot(np.asarray(p, dtype=float), np.asarray(q, dtype=float))
    if r is not None:
        rate = np.hypot(rate, np.asarray(r, dtype=float))
    edges = np.searchsorted(t, np.arange(float(t[0]), float(t[-1]), STEADY_WINDOW))
    if edges.size < 2:
        return []
    # every window's mean at once: np.add.reduceat sums each stretch as np.mean does (pairwise)
    count = np.diff(edges)
    sums = np.add.reduceat(rate, edges)[:-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        steady = (count >= 2) & (sums / count < STEADY_RATE)
    return [slice(int(a), int(b)) for a, b in zip(edges[:-1][steady].tolist(), edges[1:][steady].tolist(), strict=True)]


def steady_gain(
    t: FloatArray,
    f_up: FloatArray,
    pitch: FloatArray,
    roll: FloatArray,
    windows: list[slice],
    *,
    level: FloatArray | None = None,
) -> GainCheck | None:
    """A body-z accelerometer's gain from ``windows`` (:func:`steady_windows`) of its up specific
    force ``f_up`` [m/s^2] and the attitude [rad] on the same clock ``t`` [s]; None with fewer than
    ``MIN_STEADY_WINDOWS`` windows. ``level``: ``cos(pitch) cos(roll)`` [-] where the caller has it."""
    if len(windows) < MIN_STEADY_WINDOWS:
        return None
    f = np.asarray(f_up, dtype=float)
    expected = (
        STANDARD_GRAVITY * np.cos(pitch) * np.cos(roll) if level is None else STANDARD_GRAVITY * np.asarray(level, dtype=float)
    )
    starts = np.array([w.start for w in windows])
    stops = np.array([w.stop for w in windows])
    if np.any(stops - starts < 1) or stops[-1] > f.size:
        readings = np.array([float(np.mean(f[w]) / np.mean(expected[w])) for w in windows])
    else:  # each window's sums at once, summed as np.mean sums them
        bounds = np.append(np.column_stack([starts, stops]).ravel(), f.size)
        padded = (np.append(f, 0.0), np.append(expected, 0.0))
        sum_f, sum_e = (np.add.reduceat(x, bounds)[:-1:2] for x in padded)
        n = stops - starts
        readings = (sum_f / n) / (sum_e / n)
    if not np.all(np.isfinite(readings)):
        return None
    tt = np.asarray(t, dtype=float)
    seconds = float(sum((tt[stops - 1] - tt[starts]).tolist()))
    sigma = 1.2533 * float(np.std(readings, ddof=1)) / math.sqrt(readings.size)  # the median's, of normal readings
    return GainCheck(float(np.median(readings)), sigma, seconds, "steady")


def hanging_gain(gear: FloatArray, fuselage: FloatArray, fs: float) -> GainCheck | None:
    """The gear accelerometer's gain over the fuselage record's, from records ``gear`` and
    ``fuselage`` [m/s^2] at ``fs`` [Hz] taken while the leg hangs topped out: the ratio of their
    means, its standard error from their scatter; None with fewer than ``MIN_HANGING_SAMPLES``
    samples or a fuselage record whose mean is not positive. (The ratio of means, not a regression:
    a fuselage record moved from the CG IMU carries the gyros' differentiated noise times the lever
    arm, which would bias a regression's slope low; the means both read the airframe's 1 g or so.)"""
    g, f = np.asarray(gear, dtype=float), np.asarray(fuselage, dtype=float)
    n = g.size
    if n < MIN_HANGING_SAMPLES or not (np.all(np.isfinite(g)) and np.all(np.isfinite(f))):
        return None
    mean_f = float(np.mean(f))
    if not mean_f > 0:
        return None
    ratio = float(np.mean(g)) / mean_f
    sigma = math.sqrt((float(np.var(g, ddof=1)) + ratio**2 * float(np.var(f, ddof=1))) / n) / mean_f
    return GainCheck(ratio, sigma, n / fs, "hanging")


__all__ = ["FAULT_SIGMAS", "GAIN_TOLERANCE", "GainCheck", "hanging_gain", "steady_gain", "steady_windows"]
