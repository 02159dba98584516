"""The calibrations the per-strut assessment reads the paper's index through, keyed for a cache.

:func:`linear_calibration` (``Id -> zeta2``, exact frequency-domain path) and
:func:`health_calibration` (``Id -> health`` of a power-law strut at one contact sink rate,
time-domain and batched) build :class:`~gearmon.core.calibration.Calibration` objects for the strut
an airframe file describes, over its nuisance (tire damping, tire stiffness +-10 %, shock widths),
and keep them in any mutable mapping under a stable key of their parameters.
:func:`shocks_for` gives the calibration shocks, :func:`equivalent_damping_ratio` the exact linear
equivalent of a simulated landing. Rates in [Hz], durations and widths in [s], velocities in [m/s].
"""

from __future__ import annotations

import hashlib
from collections.abc import MutableMapping, Sequence
from typing import Any

import numpy as np

from gearmon.core import calibration
from gearmon.core.arrays import FloatArray
from gearmon.core.calibration import Calibration
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar

#: Records start this long before the strut's first contact. [s]
PRE_CONTACT = 0.1
#: Tire stiffness factors every calibration spans (section 4 of the paper: +-10 %). [-]
TIRE_STIFFNESS_FACTORS = (0.9, 1.0, 1.1)
#: Health grid of the power-law calibrations (a2 relative to nominal). [-]
HEALTH_GRID = tuple(round(0.3 + 0.1 * i, 2) for i in range(13))
#: Damping-ratio grid of the linear calibrations (wider than the paper's: oleos run near critical). [-]
ZETA2_GRID = tuple(round(0.05 + 0.01 * i, 2) for i in range(246))
#: Power-law calibrations are computed at the contact sink rate rounded to this step, so that
#: struts touching at nearly the same speed share one (1 % of 2 m/s at most). [m/s]
SINK_RATE_STEP = 0.05
#: Rate at which calibrations simulate (the records' band content does not depend on it). [Hz]
CALIBRATION_RATE = 500.0


def shocks_for(contact_sink_rate: float, sigmas: Sequence[float]) -> list[GaussianPulse]:
    """The calibration's shock inputs: Gaussian pulses of ``V0 = contact_sink_rate``, starting at contact.

    Each pulse starts ``PRE_CONTACT`` into the record: ``t_c = PRE_CONTACT + 3 sigma``.

    Parameters
    ----------
    contact_sink_rate : float
        The strut's vertical velocity at contact. [m/s]
    sigmas : sequence of float
        Pulse widths spanned. [s]
    """
    return [GaussianPulse(V0=contact_sink_rate, sigma=s, tc=PRE_CONTACT + 3.0 * s) for s in sigmas]


def spanned_widths(sigmas: Sequence[float]) -> tuple[float, ...]:
    """The shock widths a linear calibration spans: two widths (a range's ends) and their middle. [s]

    The index moves with the shock width along a curve (the 737 nose's in ``docs/analyze.md``, "The
    paper's error bar"): the two ends alone cannot show that curvature, and the error of a landing
    whose width lies anywhere between them (``calibration.nuisance_spread``) needs it. The
    middle costs one more frequency-domain case per tire case. Other lists are used as given.
    """
    widths = tuple(float(s) for s in sigmas)
    if len(widths) == 2 and widths[0] != widths[1]:
        return (min(widths), 0.5 * (widths[0] + widths[1]), max(widths))
    return widths


def _key(kind: str, **params: Any) -> str:
    """A stable cache key: the parameters' exact reprs (floats round-trip), hashed."""
    blob = repr(sorted((k, repr(v)) for k, v in params.items()))
    return f"{kind}-{hashlib.sha256(blob.encode()).hexdigest()[:24]}"


def linear_calibration(
    car: QuarterCar,
    *,
    duration: float,
    zeta1: Sequence[float],
    sigmas: Sequence[float],
    cache: MutableMapping[str, Calibration] | None = None,
) -> Calibration:
    """The strut's ``Id -> zeta2`` calibration (exact frequency-domain path).

    Parameters
    ----------
    car : QuarterCar
        The strut (its ``mu``, ``omega1``, ``omega2`` are used).
    duration : float
        Record length. [s]
    zeta1 : sequence of float
        Tire damping ratios spanned. [-]
    sigmas : sequence of float
        Shock widths spanned; two widths are the ends of a range, spanned at its middle too
        (:func:`spanned_widths`). [s]
    cache : mutable mapping, optional
        Where calibrations are kept between calls.
    """
    mu, w1, w2 = float(car.mu), float(car.omega1), float(car.omega2)
    sigmas = spanned_widths(sigmas)
    key = _key(
        "linear", mu=mu, omega1=w1, omega2=w2, duration=duration, zeta1=list(zeta1), sigmas=list(sigmas), fs=CALIBRATION_RATE
    )
    if cache is not None and key in cache:
        return cache[key]
    # the linear index does not depend on the shock amplitude: 1 m/s
    cal = calibration.calibrate_linear(
        mu,
        w1,
        w2,
        fs=CALIBRATION_RATE,
        duration=duration,
        zeta1=zeta1,
        tire_stiffness_factors=TIRE_STIFFNESS_FACTORS,
        shocks=shocks_for(1.0, sigmas),
    )
    if cache is not None:
        cache[key] = cal
    return cal


def health_calibration(
    car: QuarterCar,
    *,
    nominal_a2: float,
    contact_sink_rate: float,
    duration: float,
    zeta1: Sequence[float],
    sigmas: Sequence[float],
    cache: MutableMapping[str, Calibration] | None = None,
) -> Calibration:
    """``Id -> health`` of a power-law strut at one contact sink rate (time-domain, batched).

    The grid is ``HEALTH_GRID``: ``a2 = health * nominal_a2``, expressed as eq. (20)'s ``lambda2`` at
    1 m/s; :attr:`Calibration.grid` holds the health values.

    Parameters
    ----------
    car : QuarterCar
        The strut (``alpha`` is the damper's exponent).
    nominal_a2 : float
        Damper coefficient at health 1. [N (s/m)^alpha]
    contact_sink_rate : float
        Shock velocity V0 of this landing at this strut. [m/s]
    duration : float
        Record length. [s]
    zeta1, sigmas, cache
        As for :func:`linear_calibration`.
    """
    mu, w1, w2, alpha, M = (
        float(car.mu),
        float(car.omega1),
        float(car.omega2),
        float(np.asarray(car.alpha)),
        float(np.asarray(car.M)),
    )
    key = _key(
        "health", mu=mu, omega1=w1, omega2=w2, alpha=alpha, M=M, a2=nominal_a2, v0=contact_sink_rate, duration=duration,
        zeta1=list(zeta1), sigmas=list(sigmas), fs=CALIBRATION_RATE, grid=list(HEALTH_GRID),
    )  # fmt: skip
    if cache is not None and key in cache:
        return cache[key]
    health = np.asarray(HEALTH_GRID)
    lambda2 = health * nominal_a2 / (2.0 * w2 * M)
    # tire damping moves Id by < 1e-3 (Table 1 of the paper; tests/test_paper.py): its two extremes
    # bound it, the inner values would only cost simulation time
    extremes = sorted({min(zeta1), max(zeta1)})
    cal = calibration.calibrate_power_law(
        mu, w1, w2, alpha, fs=CALIBRATION_RATE, duration=duration, lambda2=lambda2, reference_velocity=1.0,
        zeta1=extremes, tire_stiffness_factors=TIRE_STIFFNESS_FACTORS, shocks=shocks_for(contact_sink_rate, sigmas),
    )  # fmt: skip
    cal = Calibration("health", health, cal.index, cal.cases, cal.omega2, cal.mu, cal.fs, cal.duration, cal.alpha, 1.0)
    if cache is not None:
        cache[key] = cal
    return cal


def equivalent_damping_ratio(car: QuarterCar, x0dd: FloatArray, fs: float, index: float) -> float:
    """The linear damping ratio whose strut gives ``index`` for exactly this shock and tire. [-]

    Section 5's equivalence ``Id(lambda2) = Id(zeta2e)`` with no nuisance left: the strut's own tire
    (``car``'s ``mu``, ``omega1``, ``zeta1``, ``omega2``) and the exact shock samples; the "true"
    ``zeta2`` of a power-law strut in a simulated landing.

    Parameters
    ----------
    car : QuarterCar
        The strut (its damper is replaced by linear ones).
    x0dd : numpy.ndarray
        The landing's shock acceleration samples, from the record's start. [m/s^2]
    fs : float
        Their sampling rate. [Hz]
    index : float
        The strut's noise-free damping index. [-]
    """
    grid = np.round(np.arange(0.02, 2.0001, 0.005), 4)
    lin = QuarterCar.from_ratios(mu=car.mu, omega1=car.omega1, omega2=car.omega2, zeta1=car.zeta1, zeta2=grid, M=car.M)
    curve = calibration.linear_damping_index(lin, x0dd, fs)
    single = Calibration("zeta2", grid, curve[None, :], {}, float(car.omega2), float(car.mu), fs, x0dd.shape[-1] / fs)
    return float(single.estimate(index).value)
