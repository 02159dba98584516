"""Shock acceleration inputs at the tire/ground contact (section 3 of the paper).

Two kinds of input drive the strut model:

* :class:`GaussianPulse`, the analytic pulse of eq. (9)-(10) with its width, peak and average
  (eq. 11-13), its speed scaling and its amplitude spectrum (Fig. 8);
* :class:`SampledShock`, any sampled acceleration record (from a touchdown run or a measurement).

Both give samples on a uniform time grid through ``sample(fs, duration)``; the strut simulation and
the calibration only ever see those samples.

References
----------
T. Sireteanu, A.-M. Mitu, G. Ghita, *Condition monitoring of vehicle dampers using shock
excitation* (the seed paper of gearmon), section 3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, SignalError

#: ``exp(-z^2 / 2)`` underflows to exactly 0.0 in float64 for ``z^2 > 1490.3`` (``|z| > 38.6``). [-]
_EXP_UNDERFLOW_Z2 = 39.0**2

#: -3 dB attenuation expressed as an amplitude ratio. [-]
MINUS_3_DB = 10.0 ** (-3.0 / 20.0)


def time_grid(fs: float, duration: float) -> FloatArray:
    """Uniform sample times ``k / fs`` covering ``[0, duration)``.

    Parameters
    ----------
    fs : float
        Sampling rate. [Hz]
    duration : float
        Record length. [s]

    Returns
    -------
    numpy.ndarray
        Sample times, ``round(duration * fs)`` of them. [s]
    """
    if not (np.isfinite(fs) and fs > 0):
        raise ParameterError(f"sampling rate must be a positive number of Hz, got {fs!r}")
    if not (np.isfinite(duration) and duration > 0):
        raise ParameterError(f"record length must be a positive number of seconds, got {duration!r}")
    n = round(duration * fs)
    if n < 2:
        raise ParameterError(f"a record of {duration} s at {fs} Hz holds fewer than 2 samples")
    return np.arange(n) / fs


@dataclass(frozen=True)
class GaussianPulse:
    """Gaussian shock acceleration with an offset, eq. (9).

    ``x0''(t) = A0 + V0 / (sigma sqrt(2 pi)) exp(-(t - t_c)^2 / (2 sigma^2))``

    Each parameter may be an array: the pulse is then a batch of pulses, broadcast together.

    Parameters
    ----------
    V0 : float or array
        Shock velocity, the integral of the pulse. [m/s]
    sigma : float or array
        Standard deviation of the Gaussian; the effective width is 6 sigma (eq. 11). [s]
    tc : float or array
        Time of the pulse centre. [s]
    A0 : float or array
        Constant acceleration offset (0 for the paper's G model, eq. 10). [m/s^2]
    """

    V0: ArrayLike = 1.0
    sigma: ArrayLike = 0.01
    tc: ArrayLike = 0.05
    A0: ArrayLike = 0.0

    def __post_init__(self) -> None:
        sigma = np.asarray(self.sigma, dtype=float)
        if not np.all(np.isfinite(sigma) & (sigma > 0)):
            raise ParameterError(f"pulse sigma must be positive seconds, got {self.sigma!r}")
        for name in ("V0", "tc", "A0"):
            if not np.all(np.isfinite(np.asarray(getattr(self, name), dtype=float))):
                raise ParameterError(f"pulse {name} must be finite, got {getattr(self, name)!r}")

    # -- closed forms of eq. (11)-(13) ---------------------------------------------------------
    @property
    def width(self) -> FloatArray:
        """Effective pulse width ``Delta t = 6 sigma``, eq. (11). [s]"""
        return 6.0 * np.asarray(self.sigma, dtype=float)

    @property
    def peak(self) -> FloatArray:
        """Peak acceleration above the offset, ``V0 / (sigma sqrt(2 pi))``, eq. (12). [m/s^2]"""
        return np.asarray(self.V0, dtype=float) / (np.asarray(self.sigma, dtype=float) * math.sqrt(2 * math.pi))

    @property
    def average(self) -> FloatArray:
        """Average acceleration over the width, ``V0 / (6 sigma)``, eq. (12). [m/s^2]"""
        return np.asarray(self.V0, dtype=float) / (6.0 * np.asarray(self.sigma, dtype=float))

    def integral_from(self, t0: ArrayLike) -> FloatArray:
        """Velocity the pulse (offset excluded) imparts from ``t0`` onwards, ``V0 Phi((t_c - t0)/sigma)``.

        Notes
        -----
        Eq. (11): for ``t0 <= t_c - 3 sigma`` this equals ``V0`` up to ``V0 (1 - Phi(3)) = 1.35e-3 V0``.
        The paper's "less than 1 per mille" holds from ``t0 <= t_c - 3.09 sigma`` on.

        Parameters
        ----------
        t0 : float or array
            Start of the integration. [s]

        Returns
        -------
        numpy.ndarray
            Integrated velocity. [m/s]
        """
        from scipy.special import ndtr

        tc = np.asarray(self.tc, dtype=float)
        sigma = np.asarray(self.sigma, dtype=float)
        return np.asarray(self.V0, dtype=float) * ndtr((tc - np.asarray(t0, dtype=float)) / sigma)

    def at_speed(self, speed: float, reference_speed: float = 1.0) -> GaussianPulse:
        """The same bump ridden at another speed: ``sigma_V = (V1 / V) sigma`` (section 3).

        Parameters
        ----------
        speed : float
            Vehicle speed V. [m/s]
        reference_speed : float
            Speed V1 at which ``sigma`` was given. [m/s]
        """
        if speed <= 0 or reference_speed <= 0:
            raise ParameterError(f"speeds must be positive m/s, got {speed!r} and {reference_speed!r}")
        sigma = np.asarray(self.sigma, dtype=float) * (reference_speed / speed)
        return GaussianPulse(V0=self.V0, sigma=sigma, tc=self.tc, A0=self.A0)

    # -- time histories (Fig. 6-7) --------------------------------------------------------------
    def _bcast(self, t: ArrayLike) -> tuple[FloatArray, ...]:
        t = np.asarray(t, dtype=float)
        return (
            *tuple(
                np.asarray(v, dtype=float)[..., None] if np.ndim(v) else np.asarray(v, dtype=float)
                for v in (self.V0, self.sigma, self.tc, self.A0)
            ),
            t,
        )

    def acceleration(self, t: ArrayLike) -> FloatArray:
        """Shock acceleration ``x0''(t)``, eq. (9). Batch dimensions come first. [m/s^2]

        Parameters
        ----------
        t : array
            Times. [s]
        """
        V0, sigma, tc, A0, t = self._bcast(t)
        z2 = ((t - tc) / sigma) ** 2
        # exp(-z^2 / 2) is exactly 0.0 in float64 beyond |z| = 38.6: evaluated only inside |z| < 39
        gauss = np.exp(-0.5 * z2, where=z2 < _EXP_UNDERFLOW_Z2, out=np.zeros(z2.shape))
        return A0 + V0 / (sigma * math.sqrt(2 * math.pi)) * gauss

    def velocity(self, t: ArrayLike) -> FloatArray:
        """Shock velocity ``x0'(t)`` from ``x0'(-inf) = 0``. [m/s]

        Parameters
        ----------
        t : array
            Times. [s]
        """
        from scipy.special import ndtr

        V0, sigma, tc, A0, t = self._bcast(t)
        return A0 * t + V0 * ndtr((t - tc) / sigma)

    def displacement(self, t: ArrayLike) -> FloatArray:
        """Shock displacement ``x0(t)`` (the bump profile at 1 m/s, Fig. 6). [m]

        Parameters
        ----------
        t : array
            Times. [s]
        """
        from scipy.special import ndtr

        V0, sigma, tc, A0, t = self._bcast(t)
        z = (t - tc) / sigma
        gauss = np.exp(-0.5 * z**2) / math.sqrt(2 * math.pi)
        # integral of Phi((s - tc)/sigma) ds = sigma (z Phi(z) + phi(z))
        return 0.5 * A0 * t**2 + V0 * sigma * (z * ndtr(z) + gauss)

    def sample(self, fs: float, duration: float) -> FloatArray:
        """Samples ``x0''(k / fs)`` over ``[0, duration)``. [m/s^2]

        Parameters
        ----------
        fs : float
            Sampling rate. [Hz]
        duration : float
            Record length. [s]
        """
        t = time_grid(fs, duration)
        if any(np.ndim(v) for v in (self.V0, self.sigma, self.tc, self.A0)):
            return self.acceleration(t)
        # one pulse: outside |t - tc| < 39 sigma every sample is exactly A0 + 0.0 (the exponential has
        # underflowed), so only the samples inside are computed (the same values, bit for bit)
        sigma, tc, a0 = (float(np.asarray(v, dtype=float)) for v in (self.sigma, self.tc, self.A0))
        reach = math.sqrt(_EXP_UNDERFLOW_Z2) * sigma
        lo, hi = np.searchsorted(t, [tc - reach, tc + reach])
        out = np.full(t.size, a0 + 0.0)
        out[lo:hi] = self.acceleration(t[lo:hi])
        return out

    # -- spectrum (Fig. 8) ------------------------------------------------------------------------
    def amplitude_spectrum(self, f: ArrayLike) -> FloatArray:
        """Amplitude of the Fourier transform of the pulse (offset excluded). [m/s]

        ``|X0(f)| = V0 exp(-(2 pi f sigma)^2 / 2)``: a low-pass shape (Fig. 8).

        Parameters
        ----------
        f : array
            Frequencies. [Hz]
        """
        V0, sigma, _tc, _A0, f = self._bcast(f)
        return np.abs(V0) * np.exp(-0.5 * (2 * math.pi * f * sigma) ** 2)

    @property
    def cutoff_frequency(self) -> FloatArray:
        """-3 dB cut-off of the amplitude spectrum, ``sqrt(2 ln 10^(3/20)) / (2 pi sigma)``. [Hz]"""
        return math.sqrt(-2.0 * math.log(MINUS_3_DB)) / (2 * math.pi * np.asarray(self.sigma, dtype=float))


@dataclass(frozen=True)
class SampledShock:
    """A shock acceleration given as samples, e.g. derived from a touchdown run or measured.

    Parameters
    ----------
    samples : array
        Acceleration at the tire/ground contact, sample k at time ``k / fs`` (batch dimensions
        first). [m/s^2]
    fs : float
        Sampling rate of ``samples``. [Hz]
    """

    samples: ArrayLike
    fs: float

    def __post_init__(self) -> None:
        x = np.asarray(self.samples, dtype=float)
        if x.ndim == 0 or x.shape[-1] < 2:
            raise SignalError("a sampled shock needs at least 2 samples")
        if not np.all(np.isfinite(x)):
            raise SignalError("the sampled shock holds NaN or infinite values")
        if not (np.isfinite(self.fs) and self.fs > 0):
            raise ParameterError(f"sampling rate must be positive Hz, got {self.fs!r}")

    def sample(self, fs: float, duration: float) -> FloatArray:
        """Samples at ``fs`` over ``[0, duration)``, linearly interpolated, zero past the record. [m/s^2]

        Parameters
        ----------
        fs : float
            Sampling rate wanted. [Hz]
        duration : float
            Record length. [s]
        """
        t = time_grid(fs, duration)
        x = np.asarray(self.samples, dtype=float)
        t_src = np.arange(x.shape[-1]) / self.fs
        if fs == self.fs and x.shape[-1] >= t.size:
            return x[..., : t.size].copy()
        flat = x.reshape(-1, x.shape[-1])
        out = np.stack([np.interp(t, t_src, row, right=0.0) for row in flat])
        return out.reshape((*x.shape[:-1], t.size))

    @property
    def velocity_change(self) -> FloatArray:
        """Integral of the record (trapezoidal): the shock velocity V0. [m/s]"""
        x = np.asarray(self.samples, dtype=float)
        return np.trapezoid(x, dx=1.0 / self.fs, axis=-1)
