"""Strut health over landings: a Kalman filter on (health, drift per landing), forecasts, status.

Each landing's assessment gives the strut's damper health ``h`` (``a2`` relative to nominal, the
quantity that does not move with landing severity, also for power-law dampers) with its spread
``sigma_h``. This module follows ``h`` over the airframe's landings with filterpy's linear Kalman
filter and turns the estimate into a status and a service forecast. It is pure: no file, database
or CLI here (``gearmon.fleet.store`` keeps the states, ``gearmon.cli`` prints them).

Model (one step per landing of the airframe, assessed or not)::

    x = [h, d]            health [-] and drift per landing [1/landing]
    x_k = F x_{k-1} + w   F = [[1, 1], [0, 1]],  w ~ N(0, Q)
    z_k = h_k + v         v ~ N(0, lambda (sigma_h^2 + MEASUREMENT_FLOOR^2))

* ``Q`` is filterpy's ``Q_discrete_white_noise(2, dt=1, var=PROCESS_VARIANCE)`` (a random walk of the
  drift) plus ``HEALTH_WALK^2`` on the health (wear that is not a steady trend).
* ``sigma_h`` is the identification's standard error of the landing's health
  (``StrutAssessment.health_sigma``); ``MEASUREMENT_FLOOR`` is added in quadrature so that no
  reading claims to be better than the identification ever is.
* The identification also errs by about the same amount at every landing of a strut (its error on
  noise-free records, :func:`systematic_error`, larger as a damper fails): no number of landings averages that away. The filter
  follows the readings' health ``h + b``; the true health's error is the filter's plus ``b``, so the
  stored ``P_hh`` (and every sigma shown) is the filter's plus ``systematic_error(h)^2`` (a
  "consider" bias, issue 27: without it the band of a strut read for 200 landings shrank below the
  identification's own bias and covered a failing strut's truth in 72 % of its landings).
* ``lambda`` (``TrackState.noise_scale``) is the strut's measurement-noise scale, estimated from its
  own innovations by covariance matching (``E[y^2] = P_hh + lambda R``, each landing weighted by
  its information ``(R / S)^2``, a prior of ``SCALE_PRIOR`` landings at 1), kept in ``SCALE_RANGE``.
* Innovation check: a reading more than ``JUMP_SIGMAS`` innovation sigmas from the prediction
  (``sqrt(P_hh + min(lambda, 1) R)``: a scale grown on a trend does not hide it) is a jump (a seal
  failure, wear faster than the drift allowed): it is flagged (``TrackState.jump``) and the
  covariance grows by the innovation squared before the update, so the track follows the reading
  instead of averaging the jump away.
* The prior is a nominal strut, ``h = 1 +- 0.3``, ``d = 0 +- 0.002`` per landing; after a
  maintenance action (:func:`restart`) the given health ``+- SERVICE_SIGMA``.
* A landing where the strut was not assessed advances the state (``predict``) without an update.

The constants come from ``scripts/study_process_noise.py``; its tables are in ``docs/fleet.md``.

Status (:func:`summarize`): SERVICE when the health estimate is below the airframe's service
threshold; WATCH when it is within ``WATCH_MARGIN`` of it, its 90 % interval reaches the threshold,
or the forecast reaches it within ``WATCH_LANDINGS``; OK otherwise; NO DATA before the first
assessed landing. A forecast is made only when the decline is significant (drift below zero by more
than ``FORECAST_SIGNIFICANCE`` sigma); its interval is the delta-method 90 % interval of the crossing.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from gearmon.core.errors import ParameterError
from gearmon.core.jsonable import clean
from gearmon.core.rules import STATUS_ORDER, WATCH_MARGIN, health_status, worst

#: Variance of the white-noise drift acceleration per landing (filterpy ``var``). [1/landing^2]
PROCESS_VARIANCE = 1e-8
#: Random walk of the health itself per landing, 1-sigma (wear that is not a steady trend). [-]
HEALTH_WALK = 0.001
#: 1-sigma of the error every reading of a strut shares, beside its own, where a strut spends its
#: service life: the identification's error on noise-free records of the 737's mains at 1-3 m/s and
#: health 0.4-1.0 (``python scripts/study_process_noise.py --noise-free``; docs/fleet.md, "Held-out
#: coverage"). Below, as a damper fails, :func:`systematic_error` grows. [-]
SYSTEMATIC_ERROR = 0.0012
#: The systematic error of a failing damper, as ``FAILING_BIAS / health`` where that exceeds
#: ``SYSTEMATIC_ERROR`` (health below 0.29): the same noise-free records' largest errors at health
#: 0.1 and 0.05 (the same command and section). [-]
FAILING_BIAS = 0.00035
#: Added in quadrature to each landing's health standard error. [-]
MEASUREMENT_FLOOR = 0.002
#: Prior weight (in landings' worth of innovations) of the measurement-noise scale 1. [-]
SCALE_PRIOR = 3.0
#: The measurement-noise scale is kept in this range: down to the ratio of error to reported variance
#: the noise study found for the mains (docs/fleet.md; errors correlated with the sink rate make the
#: innovations shrink it further than is true), up to a standard error 4.5 times too small. [-]
SCALE_RANGE = (0.3, 20.0)
#: A measurement this many innovation sigmas from the prediction is a jump. [-]
JUMP_SIGMAS = 3.5
#: 1-sigma of the health of a strut just serviced (``gearmon service``). [-]
SERVICE_SIGMA = 0.05
#: Prior of a strut never assessed: health and its 1-sigma. [-]
PRIOR_HEALTH = (1.0, 0.3)
#: Prior of the drift and its 1-sigma. [1/landing]
PRIOR_DRIFT = (0.0, 0.002)
#: WATCH when the forecast crossing is at most this many landings away. [landings]
WATCH_LANDINGS = 50.0
#: A forecast needs the drift below zero by this many of its sigmas. [-]
FORECAST_SIGNIFICANCE = 2.0
#: Two-sided 90 % normal quantile, for the forecast interval. [-]
FORECAST_Z = 1.6449


def systematic_error(health: float) -> float:
    """1-sigma of the error all readings of a strut at ``health`` share (a "consider" bias the filter
    cannot average away): ``SYSTEMATIC_ERROR``, or ``FAILING_BIAS / health`` where that is larger (a
    failing damper). [-]"""
    h = abs(health) if math.isfinite(health) else 1.0
    return max(SYSTEMATIC_ERROR, FAILING_BIAS / max(h, 0.01))


_F = np.array([[1.0, 1.0], [0.0, 1.0]])
_H = np.array([[1.0, 0.0]])


@functools.cache
def _kalman() -> tuple[Any, Any, Any]:
    """filterpy's ``predict``, ``update`` and the process noise ``Q``, imported on first use.

    filterpy's import takes about a second (it loads matplotlib); ``gearmon status`` only reads
    stored states and never needs it.
    """
    from filterpy.common import Q_discrete_white_noise
    from filterpy.kalman import predict, update

    q = Q_discrete_white_noise(dim=2, dt=1.0, var=PROCESS_VARIANCE) + np.diag([HEALTH_WALK**2, 0.0])
    return predict, update, q


@dataclass(frozen=True)
class TrackState:
    """The filter's state after a landing.

    Attributes
    ----------
    health, drift : float
        Estimated health [-] and drift per landing [1/landing].
    p_hh, p_hd, p_dd : float
        Covariance of (health, drift); ``p_hh`` includes ``systematic_error(health)^2`` (the filter's
        own is ``p_hh - systematic_error(health)^2``). [-^2, 1/landing, 1/landing^2]
    landings : int
        Landings of the airframe stepped through (assessed or not). [-]
    assessed : int
        Of those, landings where this strut was assessed. [-]
    nis : float
        This landing's normalised innovation squared ``(z - h_pred)^2 / S``; NaN when not assessed. [-]
    jump : bool
        The innovation check flagged this landing's measurement as a jump (``nis > JUMP_SIGMAS^2``):
        the filter restarted its covariance there instead of averaging the jump away.
    scale_num, scale_den : float
        The running weighted sums of the measurement-noise scale (see :func:`step`). [-]
    """

    health: float
    drift: float
    p_hh: float
    p_hd: float
    p_dd: float
    landings: int = 0
    assessed: int = 0
    nis: float = math.nan
    jump: bool = False
    scale_num: float = SCALE_PRIOR
    scale_den: float = SCALE_PRIOR

    @property
    def noise_scale(self) -> float:
        """The measurement-noise scale: the variance the innovations show over the reported one. [-]"""
        lo, hi = SCALE_RANGE
        return min(max(self.scale_num / self.scale_den, lo), hi) if self.scale_den > 0 else 1.0

    @classmethod
    def prior(cls) -> TrackState:
        """A strut never assessed (see the module notes)."""
        return cls(
            PRIOR_HEALTH[0],
            PRIOR_DRIFT[0],
            PRIOR_HEALTH[1] ** 2 + systematic_error(PRIOR_HEALTH[0]) ** 2,
            0.0,
            PRIOR_DRIFT[1] ** 2,
        )

    @property
    def health_sigma(self) -> float:
        """1-sigma of the health estimate. [-]"""
        return math.sqrt(max(self.p_hh, 0.0))

    @property
    def drift_sigma(self) -> float:
        """1-sigma of the drift estimate. [1/landing]"""
        return math.sqrt(max(self.p_dd, 0.0))

    def to_dict(self) -> dict[str, Any]:
        """Plain view: the fields by name (the ``tracks`` columns of ``docs/fleet.md``)."""
        return dict(self.__dict__)


def step(state: TrackState, health: float | None = None, sigma: float | None = None) -> TrackState:
    """Advance one landing; update with the landing's health when it was assessed.

    Parameters
    ----------
    state : TrackState
        State after the previous landing (``TrackState.prior()`` before the first).
    health : float, optional
        This landing's health estimate; None (or NaN) when the strut was not assessed. [-]
    sigma : float, optional
        Its 1-sigma spread (NaN or None: the floor alone). [-]

    Returns
    -------
    TrackState
    """
    predict, update, q = _kalman()
    x = np.array([state.health, state.drift])
    # the filter's own covariance (a track stored before 0.2.0 lacks the systematic part: floored at 0)
    p = np.array([[max(state.p_hh - systematic_error(state.health) ** 2, 0.0), state.p_hd], [state.p_hd, state.p_dd]])
    x, p = predict(x, p, _F, q)
    assessed = health is not None and math.isfinite(health)
    nis, jump = math.nan, False
    num, den = state.scale_num, state.scale_den
    if health is not None and assessed:
        s = 0.0 if sigma is None or not math.isfinite(sigma) else float(sigma)
        reported = s * s + MEASUREMENT_FLOOR**2
        r = state.noise_scale * reported
        innovation = float(health) - float(x[0])
        predicted = float(p[0, 0])
        total = predicted + r
        nis = innovation**2 / total
        # the jump check trusts the reading's own standard error unless the innovations showed it too
        # large: a scale grown on a trend the drift has not caught up with must not hide the trend
        jump = innovation**2 / (predicted + min(state.noise_scale, 1.0) * reported) > JUMP_SIGMAS**2
        if jump:
            # a jump (a seal failure, wear faster than the drift allowed): health and drift may both
            # have changed by as much as the innovation, so the measurement sets the health and the
            # next landings the drift
            p = p + innovation**2 * np.eye(2)
        else:
            # covariance matching: E[innovation^2] = P_hh + scale * reported; each landing's estimate
            # of the scale, weighted by its information (reported / total)^2
            weight = (reported / total) ** 2
            num += weight * (innovation**2 - predicted) / reported
            den += weight
        x, p = update(x, p, np.array([float(health)]), np.array([[r]]), _H)
    return TrackState(
        float(x[0]),
        float(x[1]),
        float(p[0, 0]) + systematic_error(float(x[0])) ** 2,
        float(0.5 * (p[0, 1] + p[1, 0])),
        float(p[1, 1]),
        state.landings + 1,
        state.assessed + int(assessed),
        nis,
        jump,
        num,
        den,
    )


def restart(state: TrackState, health: float = 1.0) -> TrackState:
    """The state right after a maintenance action (``gearmon service``): the strut's health is set.

    Parameters
    ----------
    state : TrackState
        State before the action (its landing counts carry on).
    health : float
        Health of the strut as serviced (1.0: as new). [-]

    Returns
    -------
    TrackState
        Health ``health +- SERVICE_SIGMA`` (and :func:`systematic_error`), drift the prior's (``PRIOR_DRIFT``).
    """
    if not (math.isfinite(health) and 0 < health <= 2):
        raise ParameterError(f"the health of a serviced strut must be in (0, 2], got {health!r}")
    return TrackState(
        health,
        PRIOR_DRIFT[0],
        SERVICE_SIGMA**2 + systematic_error(health) ** 2,
        0.0,
        PRIOR_DRIFT[1] ** 2,
        state.landings,
        state.assessed,
        scale_num=state.scale_num,  # the strut's measurements keep their noise
        scale_den=state.scale_den,
    )


def track(measurements: Iterable[tuple[float | None, float | None]], start: TrackState | None = None) -> list[TrackState]:
    """Run the filter over landings in order; the state after each.

    Parameters
    ----------
    measurements : iterable of (health, sigma)
        Per landing; ``(None, None)`` (or NaN) for a landing where the strut was not assessed. [-]
    start : TrackState, optional
        State to continue from (default: the prior).

    Returns
    -------
    list of TrackState
    """
    state = TrackState.prior() if start is None else start
    out = []
    for health, sigma in measurements:
        state = step(state, health, sigma)
        out.append(state)
    return out


@dataclass(frozen=True)
class Forecast:
    """Landings until the health estimate reaches the service threshold.

    Attributes
    ----------
    landings : float
        Central estimate; 0 when already below; NaN when no significant decline. [landings]
    low, high : float
        90 % interval (``high`` is inf when the drift may be zero at that level). [landings]
    """

    landings: float
    low: float
    high: float

    def to_dict(self) -> dict[str, Any]:
        """Plain view (NaN and inf become None)."""
        return clean(self.__dict__)


def forecast(state: TrackState, threshold: float) -> Forecast:
    """Landings until ``health + drift * n`` reaches ``threshold`` (delta-method interval).

    Parameters
    ----------
    state : TrackState
        Current state.
    threshold : float
        Service threshold of the airframe. [-]

    Returns
    -------
    Forecast

    Notes
    -----
    ``n = (threshold - h) / d``; ``var(n) = (P_hh + 2 n P_hd + n^2 P_dd) / d^2`` to first order. The
    interval is ``n +- 1.645 sd``, clipped at 0; its upper end is infinite when the drift's 90 %
    bound reaches zero.
    """
    h, d = state.health, state.drift
    if h <= threshold:
        return Forecast(0.0, 0.0, 0.0)
    if not (d < 0 and -d > FORECAST_SIGNIFICANCE * state.drift_sigma):
        return Forecast(math.nan, math.nan, math.nan)
    n = (threshold - h) / d
    var = (state.p_hh + 2.0 * n * state.p_hd + n * n * state.p_dd) / (d * d)
    sd = math.sqrt(max(var, 0.0))
    high = n + FORECAST_Z * sd if -d > FORECAST_Z * state.drift_sigma else math.inf
    return Forecast(n, max(n - FORECAST_Z * sd, 0.0), high)


@dataclass(frozen=True)
class StrutHealth:
    """What the fleet status shows for one strut.

    Attributes
    ----------
    strut : str
        Strut name.
    state : TrackState
        The filter's state after the airframe's latest landing.
    threshold : float
        The airframe's service threshold. [-]
    forecast : Forecast
        Landings until the threshold. [landings]
    status : str
        OK / WATCH / SERVICE / NO DATA.
    """

    strut: str
    state: TrackState
    threshold: float
    forecast: Forecast
    status: str

    @property
    def drift_per_100(self) -> float:
        """Drift per 100 landings. [1/(100 landings)]"""
        return 100.0 * self.state.drift

    def action(self) -> str:
        """One line for the maintenance engineer."""
        n = self.forecast.landings
        if self.status == "NO DATA":
            return f"{self.strut}: not assessed yet"
        if self.status == "SERVICE":
            return f"service {self.strut} now (health {self.state.health:.2f} below {self.threshold:g})"
        if self.state.jump:
            return (
                f"{self.strut}: health jumped to {self.state.health:.2f} at the latest landing "
                f"({math.sqrt(self.state.nis):.1f} sigma from the track): inspect the strut and the log"
            )
        if math.isfinite(n):
            return f"service {self.strut} within about {n:.0f} landings"
        return f"{self.strut}: no significant decline"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view (keys in ``docs/fleet.md``); NO DATA has ``null`` health and drift (the prior is no reading)."""
        measured = self.status != "NO DATA"
        return {
            "strut": self.strut,
            "status": self.status,
            "health": self.state.health if measured else None,
            "health_sigma": self.state.health_sigma if measured else None,
            "drift_per_100": self.drift_per_100 if measured else None,
            "drift_per_100_sigma": 100.0 * self.state.drift_sigma if measured else None,
            "threshold": self.threshold,
            "forecast": self.forecast.to_dict(),
            "landings": self.state.landings,
            "assessed": self.state.assessed,
            "jump": self.state.jump,
            "action": self.action(),
        }


def summarize(strut: str, state: TrackState, threshold: float) -> StrutHealth:
    """Status and forecast of one strut from its state.

    Parameters
    ----------
    strut : str
        Strut name.
    state : TrackState
        The filter's state after the latest landing.
    threshold : float
        Service threshold, health below which the strut needs service. [-]
    """
    if not (math.isfinite(threshold) and 0 < threshold < 1):
        raise ParameterError(f"service threshold must be in (0, 1), got {threshold!r}")
    fc = forecast(state, threshold)
    low = state.health - FORECAST_Z * state.health_sigma  # the 90 % interval's lower end
    if state.assessed == 0:
        status = "NO DATA"
    else:
        status = health_status(state.health, low, threshold)
        if status == "OK" and fc.landings <= WATCH_LANDINGS:
            status = "WATCH"
    return StrutHealth(strut, state, threshold, fc, status)


__all__ = [
    "FAILING_BIAS",
    "FORECAST_SIGNIFICANCE",
    "HEALTH_WALK",
    "JUMP_SIGMAS",
    "MEASUREMENT_FLOOR",
    "PROCESS_VARIANCE",
    "SERVICE_SIGMA",
    "STATUS_ORDER",
    "SYSTEMATIC_ERROR",
    "WATCH_LANDINGS",
    "WATCH_MARGIN",
    "Forecast",
    "StrutHealth",
    "TrackState",
    "forecast",
    "restart",
    "step",
    "summarize",
    "systematic_error",
    "track",
    "worst",
]
