"""Post-flight analysis of a log: every landing, its hard-landing figures, each strut's damping.

``analyze_log(path, airframe)`` reads the log (:mod:`gearmon.telemetry.readers`), builds each boot
segment's :class:`gearmon.pipeline.detect.FlightSignals` (CG load factor, height, events, armed spans), finds
the touchdowns (:func:`gearmon.pipeline.detect.find_touchdowns`) and, per landing:

* the sink rate at touchdown (the CG sink rate at the first gear contact): the descent rate at the
  touchdown from the ``SINK_WINDOW`` before it, the log's own vertical speed or the height's
  rate, whichever has the smaller standard error (the window widens to ``SINK_WINDOW_MAX`` on
  slow logs; :func:`_sink_rate`);
* with an airframe, the touchdown moves to the earliest strut's gear-accelerometer contact (its
  shock fit's start), the first gear contact itself;
* the peak vertical load factor at the CG from the first contact to ``PEAK_AFTER`` after the last;
* the hard-landing verdict under the airframe's rule (:mod:`gearmon.pipeline.hard_landing`: the
  manual's ``[hard_landing]``, else its ``[thresholds]``), or ``GENERIC_SINK_RATE`` /
  ``GENERIC_LOAD_FACTOR`` without an airframe; ``unknown`` when a gap in the records covers the touchdown;
* per strut (with an airframe whose gear streams are in the log): the contact in the gear
  accelerometer (:mod:`gearmon.pipeline.impact`), the record from ``PRE_CONTACT`` before it, the fuselage
  acceleration above the strut (its own stream, or the CG IMU moved to the strut by rigid-body
  transfer, :mod:`gearmon.core.kinematics`), the shock fitted to the gear record (its ``V0`` sets the
  power-law calibration), then :func:`gearmon.core.assess.assess_strut`; plus the suspension frequency
  estimated from the two records (:func:`suspension_frequency`).

The pieces live beside this module: the results in :mod:`gearmon.pipeline.results`, the streams
of a segment in :mod:`gearmon.pipeline.streams`, the detector's signals in
:mod:`gearmon.pipeline.signals`, one strut's assessment in :mod:`gearmon.pipeline.struts`; their
public names import from here too.

Units: SI inside (s, m, m/s, m/s^2, Hz); load factors in g.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, MutableMapping
from pathlib import Path
from typing import Any

import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.assess import PRE_CONTACT
from gearmon.core.calibration import Calibration
from gearmon.core.errors import GearmonError, ParameterError, TelemetryError
from gearmon.pipeline import gates
from gearmon.pipeline.detect import FlightSignals, Touchdown, find_touchdowns
from gearmon.pipeline.hard_landing import generic_rule, landing_verdict
from gearmon.pipeline.results import LandingResult, LogAnalysis, StrutResult
from gearmon.pipeline.rigid import RigidSegment, imu_gain, rigid_segment
from gearmon.pipeline.signals import flight_signals, segment_signals
from gearmon.pipeline.streams import RECORD_STEP, CgImu, cg_imu, gear_stream, in_segment, on_grid
from gearmon.pipeline.struts import CONTACT_BEFORE, assess_landing_strut, suspension_frequency
from gearmon.sim.airframe import Airframe
from gearmon.sim.manual import manual_of
from gearmon.telemetry.columns import ColumnMap, read_columns
from gearmon.telemetry.readers import LogData, read_log

#: Hard-landing thresholds without an airframe: 10 ft/s, the limit descent velocity of
#: 14 CFR 25.473(a)(2), and 2.6 g, the usual airline hard-landing criterion. [m/s], [g]
GENERIC_SINK_RATE = 3.048
GENERIC_LOAD_FACTOR = 2.6
#: Sink rate: the descent over this span before the touchdown, widened up to the max. [s]
SINK_WINDOW = 0.6
SINK_WINDOW_MAX = 2.0
#: Peak load factor: from 0.2 s before the first contact to this long after the last. [s]
PEAK_AFTER = 3.0
#: GPS time starts 1980-01-06T00:00:00Z; GPS - UTC leap seconds from the given UNIX time on. [s]
GPS_EPOCH_UNIX = 315964800.0
_LEAP = ((1341100800.0, 16.0), (1435708800.0, 17.0), (1483228800.0, 18.0))

#: Event streams and the field each needs.
_EVENT_FIELDS = (
    ("EV", "Id"),
    ("MSG", "Message"),
    ("STATUSTEXT", "text"),
    ("EXTENDED_SYS_STATE", "landed_state"),
    ("vehicle_land_detected", "landed"),
    ("vehicle_status", "arming_state"),
)

#: The airframe models of the two-accelerometer path (:func:`analyze_data`). [-]
AIRFRAME_MODELS = ("quarter-car", "rigid")
NO_AIRFRAME = "no --aircraft given: damping needs the airframe's gear streams and strut models"


# ============================================================================================
# per landing


def _utc_offset(log: LogData, segment: int) -> float:
    """UNIX time minus autopilot time in a segment, from SYSTEM_TIME, DataFlash GPS or the CSV ``utc_s`` (NaN if unknown). [s]"""
    S = log.streams
    if "UTC" in S:
        t, f = in_segment(S["UTC"], segment)
        ok = f["unix"] > GPS_EPOCH_UNIX
        if np.any(ok):
            return float(np.median(f["unix"][ok] - t[ok]))
    if "SYSTEM_TIME" in S and "time_unix_usec" in S["SYSTEM_TIME"].fields:
        t, f = in_segment(S["SYSTEM_TIME"], segment)
        unix = f["time_unix_usec"].astype(float) * 1e-6
        ok = unix > GPS_EPOCH_UNIX
        if np.any(ok):
            return float(np.median(unix[ok] - t[ok]))
    for name in ("GPS", "GPS[0]"):
        if name not in S:
            continue
        t, f = in_segment(S[name], segment)
        week, ms = (f.get("GWk"), f.get("GMS")) if "GWk" in f else (f.get("Week"), f.get("TimeMS"))
        if week is None or ms is None:
            continue
        gps = GPS_EPOCH_UNIX + week.astype(float) * 604800.0 + ms.astype(float) * 1e-3
        ok = (week > 0) & np.isfinite(t)
        if np.any(ok):
            unix = gps[ok]
            leap = max((s for since, s in _LEAP if float(np.median(unix)) >= since), default=15.0)
            return float(np.median(unix - leap - t[ok]))
    return math.nan


def _rate_at(t: FloatArray, y: FloatArray, at: float, degree: int) -> tuple[float, float]:
    """A polynomial of ``degree`` (1 or 2) fitted to ``(t, y)``: its value (degree 1) or its
    derivative (degree 2) at ``at``, and that figure's standard error from the residuals (infinite
    without a residual degree of freedom). [y] or [y/s]"""
    x = t - at
    basis = np.vander(x, degree + 1, increasing=True)  # 1, x (, x^2)
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    k = 0 if degree == 1 else 1  # value at ``at``, or the derivative there
    dof = t.size - degree - 1
    if dof < 1:
        return float(coef[k]), math.inf
    s2 = float(np.sum((y - basis @ coef) ** 2)) / dof
    cov = s2 * np.linalg.inv(basis.T @ basis)
    return float(coef[k]), math.sqrt(max(float(cov[k, k]), 0.0))


def _sink_rate(sig: FlightSignals, t: float) -> tuple[float, str]:
    """CG sink speed at the touchdown ``t`` from the samples before it, and what gave it (NaN, ""
    without data). [m/s], [-]

    Over ``SINK_WINDOW`` before ``t`` (else ``SINK_WINDOW_MAX``), two readings of the descent rate
    at ``t``: the log's own vertical speed (a straight line through its samples, read at ``t``;
    with fewer than three samples, their mean) and the height's rate (the derivative at ``t`` of
    a parabola through its samples; with fewer than four, the slope of a straight line), so that
    a descent still slowing in the ground effect is read at the contact, not as its mean. The
    reading with the smaller standard error, from its fit's residuals (infinite without a
    residual degree of freedom), is taken: ArduPlane's VFR_HUD.climb scatters by 0.4 m/s where
    its height is smooth, a simulated log's vertical speed is exact. On a tie the vertical speed:
    the autopilot's estimate of the very quantity.
    """
    for window in (SINK_WINDOW, SINK_WINDOW_MAX):
        v = (sig.t_climb >= t - window) & (sig.t_climb <= t)
        m = (sig.t_height >= t - window) & (sig.t_height <= t)
        n_v, n_h = int(np.count_nonzero(v)), int(np.count_nonzero(m))
        climb = (math.inf, math.nan)  # (standard error, sink rate)
        if n_v >= 3 and np.ptp(sig.t_climb[v]) > 0:
            value, se = _rate_at(sig.t_climb[v], sig.climb[v], t, 1)
            climb = (se, -value)
        elif n_v:
            climb = (math.inf, -float(np.mean(sig.climb[v])))
        slope = (math.inf, math.nan)
        if n_h >= 2 and np.ptp(sig.t_height[m]) > 0:
            rate, se = _rate_at(sig.t_height[m], sig.height[m], t, 2 if n_h >= 4 else 1)
            slope = (se, -rate)
        if math.isfinite(climb[1]) and (climb[0] <= slope[0] or not math.isfinite(slope[1])):
            return climb[1], sig.climb_source
        if math.isfinite(slope[1]):
            return slope[1], f"height rate ({sig.height_source})"
    return math.nan, ""


def _first_gear_contact(td: Touchdown, struts: tuple[StrutResult, ...]) -> Touchdown:
    """The touchdown at the earliest strut contact found in a gear accelerometer (method ``gear``:
    the shock fit's start, or the contact itself where the strut was refused after it), if it lies
    within ``CONTACT_BEFORE`` of the impact's onset; else unchanged."""
    contacts = [
        s.contact_time for s in struts if math.isfinite(s.contact_time) and s.assessment.identification_method != "cg_only"
    ]
    if not contacts or abs(min(contacts) - td.time) > CONTACT_BEFORE:
        return td
    return dataclasses.replace(td, time=float(min(contacts)), method="gear")


def _peak_window(td: Touchdown) -> tuple[float, float]:
    """Where the peak load factor is taken: from 0.2 s before the first contact to ``PEAK_AFTER`` after the last. [s]"""
    last = td.bounces[-1] if td.bounces else td.time
    return td.time - 0.2, last + PEAK_AFTER


def _peak_load(sig: FlightSignals, td: Touchdown) -> float:
    start, stop = _peak_window(td)
    m = (sig.t_load >= start) & (sig.t_load <= stop)
    return float(np.max(sig.load_factor[m])) if np.any(m) else math.nan


def _thresholds(airframe: Airframe | None, generic: Any) -> dict[str, Any]:
    """The ``thresholds`` of the JSON: the plain limits [m/s], [g], their source and the rule applied."""
    if airframe is None:
        limits = {"sink_rate": GENERIC_SINK_RATE, "load_factor": GENERIC_LOAD_FACTOR, "source": "generic"}
        return limits | {"rule": generic.to_dict()}
    limits = {"sink_rate": airframe.sink_rate_limit, "load_factor": airframe.load_factor_limit, "source": airframe.name}
    return limits | {"rule": manual_of(airframe).rule.to_dict()}


def analyze_data(
    log: LogData,
    airframe: Airframe | None = None,
    *,
    cache: MutableMapping[str, Calibration] | None = None,
    progress: Callable[[str], None] | None = None,
    cg_only: bool = False,
    model_filter: bool = True,
    airframe_model: str = "quarter-car",
) -> LogAnalysis:
    """Analyze a log already read (see the module notes).

    Parameters
    ----------
    log : LogData
        The log.
    airframe : Airframe, optional
        Thresholds, streams and strut models; without it no damping is assessed.
    cache : mutable mapping, optional
        Calibration cache.
    progress : callable, optional
        Called with a short text before each landing's assessment.
    cg_only : bool
        Identify every strut from the CG IMU alone, ignoring gear streams (``docs/cg_only.md``);
        a strut whose gear stream is not in the log is identified so anyway.
    model_filter : bool
        CG-only from an IMU behind a known filter: undo it (:func:`gearmon.pipeline.coverage.unfilter`), else refuse.
    airframe_model : str
        ``AIRFRAME_MODELS``: the two-accelerometer path's, each strut a quarter car, or the ``rigid``
        airframe's forces (:mod:`gearmon.pipeline.rigid`, ``docs/identification.md``).
    """
    _check_model(airframe_model)
    if log.format == "csv" and not math.isfinite(log.duration):  # the CSV's only clock is t_s
        raise TelemetryError(f"{log.path}: column t_s holds a NaN or infinite time; expected seconds since boot in every row")
    generic = generic_rule(GENERIC_SINK_RATE, GENERIC_LOAD_FACTOR)
    thresholds = _thresholds(airframe, generic)
    warnings = list(log.warnings) + _event_warnings(log)
    landings: list[LandingResult] = []
    for sig, imu in segment_signals(log, airframe):
        rigid = rigid_segment(log, airframe, sig.segment, imu) if airframe is not None and airframe_model == "rigid" else None
        # the CG IMU's gain once per segment: the rigid path's forces already read it
        gain = rigid.imu_gain if isinstance(rigid, RigidSegment) else imu_gain(log, sig.segment, imu) if imu is not None else None
        options: dict[str, Any] = {"cg_only": cg_only, "model_filter": model_filter, "rigid": rigid}
        if sig.t_load.size == 0 and sig.t_height.size == 0:
            warnings.append(f"segment {sig.segment}: no IMU and no height stream: no landing can be found")
            continue
        touchdowns = find_touchdowns(sig)
        offset = _utc_offset(log, sig.segment) if touchdowns else math.nan
        for k, td in enumerate(touchdowns):
            if progress:
                progress(f"landing at {td.time:.1f} s")
            until = touchdowns[k + 1].time - PRE_CONTACT if k + 1 < len(touchdowns) else sig.end
            struts: tuple[StrutResult, ...] = ()
            notes: tuple[str, ...] = td.notes
            if airframe is None:
                notes += (NO_AIRFRAME,)
            else:
                sink0, _ = _sink_rate(sig, td.time)
                clock = gates.clock_fault(log, td, until)  # data quality: a clock going back, nothing to assess
                struts = tuple(
                    assess_landing_strut(log, airframe, s, td, until, imu, cache, sink_rate=sink0, **options)
                    for s in (airframe.struts if clock is None else ())
                )
                struts, unfit = gates.check_landing(log, airframe, td, until, struts, clock=clock)
                notes += unfit + tuple(dict.fromkeys(f"IMU coverage: {s.coverage}" for s in struts if s.coverage))
                if not any(s.assessment.assessable for s in struts):
                    notes += (
                        "no strut could be assessed: " + "; ".join(f"{s.assessment.name}: {s.assessment.reason}" for s in struts),
                    )
                td = _first_gear_contact(td, struts)
                chapters = manual_of(airframe).ata
                struts = tuple(dataclasses.replace(s, ata=chapters.get(s.assessment.name, "")) for s in struts)
            sink, sink_source = _sink_rate(sig, td.time)
            peak = _peak_load(sig, td)
            window = _peak_window(td)
            judged = landing_verdict(log, sig, td, airframe, sink, peak, generic=generic, peak_window=window, imu_gain=gain)
            landings.append(
                LandingResult(td, td.time + offset, sink, peak, judged.reasons, struts, notes, sink_source, verdict=judged)
            )
    return LogAnalysis(Path(log.path), log, tuple(landings), airframe, thresholds, tuple(warnings))


def _event_warnings(log: LogData) -> list[str]:
    """Event streams whose event field is missing (a damaged format definition)."""
    return [
        f"{name} records carry no {key} field (damaged format definition?): their events are ignored"
        for name, key in _EVENT_FIELDS
        if name in log.streams and key not in log.streams[name].fields
    ]


def _check_model(airframe_model: str) -> None:
    if airframe_model not in AIRFRAME_MODELS:
        raise ParameterError(f"airframe model must be one of {', '.join(AIRFRAME_MODELS)}, got {airframe_model!r}")


def analyze_log(
    path: str | Path,
    airframe: Airframe | None = None,
    *,
    cache: MutableMapping[str, Calibration] | None = None,
    progress: Callable[[str], None] | None = None,
    cg_only: bool = False,
    columns: ColumnMap | None = None,
    airframe_model: str = "quarter-car",
) -> LogAnalysis:
    """Read and analyze one log (see :func:`analyze_data`).

    ``columns`` reads a CSV export of another tool through a column map
    (:func:`gearmon.telemetry.columns.read_columns`, ``docs/readers.md``) instead of recognising
    the format.

    Raises
    ------
    TelemetryError
        If the log cannot be read at all (one line naming the file and what was expected).
    """
    log = read_log(path) if columns is None else read_columns(path, columns)
    return analyze_data(log, airframe, cache=cache, progress=progress, cg_only=cg_only, airframe_model=airframe_model)


__all__ = [
    "AIRFRAME_MODELS",
    "RECORD_STEP",
    "CgImu",
    "GearmonError",
    "LandingResult",
    "LogAnalysis",
    "StrutResult",
    "analyze_data",
    "analyze_log",
    "cg_imu",
    "flight_signals",
    "gear_stream",
    "on_grid",
    "suspension_frequency",
]
