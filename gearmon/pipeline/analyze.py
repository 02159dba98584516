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
* the hard-landing verdict against the airframe's thresholds, or ``GENERIC_SINK_RATE`` /
  ``GENERIC_LOAD_FACTOR`` without an airframe;
* per strut (with an airframe whose gear streams are in the log): the contact in the gear
  accelerometer (:mod:`gearmon.pipeline.impact`), the record from ``PRE_CONTACT`` before it, the fuselage
  acceleration above the strut (its own stream, or the CG IMU moved to the strut by rigid-body
  transfer, :mod:`gearmon.core.kinematics`), the shock fitted to the gear record (its ``V0`` sets the
  power-law calibration), then :func:`gearmon.core.assess.assess_strut`; plus the suspension frequency
  estimated from the two records (:func:`suspension_frequency`).

Units: SI inside (s, m, m/s, m/s^2, Hz); load factors in g.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, MutableMapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core import cg_only, dsp
from gearmon.core.arrays import FloatArray
from gearmon.core.assess import PRE_CONTACT, StrutAssessment, assess_strut, assess_strut_cg_only
from gearmon.core.calibration import Calibration
from gearmon.core.errors import GearmonError, SamplingError, SignalError, TelemetryError
from gearmon.core.jsonable import clean
from gearmon.core.kinematics import vertical_at_point
from gearmon.core.rules import DEFAULT_DURATION, LATE_CONTACT_MARGIN, verdict
from gearmon.core.shock import GaussianPulse
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.pipeline import gates
from gearmon.pipeline.detect import Event, FlightSignals, Touchdown, find_touchdowns
from gearmon.pipeline.impact import ShockFit, find_contact, fit_shock
from gearmon.sim.airframe import Airframe, StrutDefinition
from gearmon.telemetry.columns import ColumnMap, read_columns
from gearmon.telemetry.readers import LogData, Stream, read_log
from gearmon.telemetry.records import LAND_COMPLETE_TEXT, LANDED_STATE_ON_GROUND, StreamSpec

#: Hard-landing thresholds without an airframe: 10 ft/s, the limit descent velocity of
#: 14 CFR 25.473(a)(2), and 2.6 g, the usual airline hard-landing criterion. [m/s], [g]
GENERIC_SINK_RATE = 3.048
GENERIC_LOAD_FACTOR = 2.6
#: Sink rate: the descent over this span before the touchdown, widened up to the max. [s]
SINK_WINDOW = 0.6
SINK_WINDOW_MAX = 2.0
#: The log's own vertical speed, up positive, by format: (stream, field, sign to up). Not MAVLink's
#: GLOBAL_POSITION_INT.vz: ArduCopter of 2015 sent it up positive (the dronekit tlog), not down. [-]
_CLIMB_STREAMS: dict[str, list[tuple[str, str, float]]] = {
    "tlog": [("VFR_HUD", "climb", 1.0)],
    "dataflash": [("CTUN", "CRt", 1.0), ("CTUN", "CRate", 1.0)],
    "ulog": [("vehicle_local_position", "vz", -1.0)],
    "csv": [("VFR_HUD", "climb", 1.0)],
}
#: Peak load factor: from 0.2 s before the first contact to this long after the last. [s]
PEAK_AFTER = 3.0
#: A strut's gear contact is searched from this long before the touchdown ... [s]
CONTACT_BEFORE = 1.0
#: Records are shortened to a multiple of this (so that landings share calibrations). [s]
RECORD_STEP = 0.5
#: GPS time starts 1980-01-06T00:00:00Z; GPS - UTC leap seconds from the given UNIX time on. [s]
GPS_EPOCH_UNIX = 315964800.0
_LEAP = ((1341100800.0, 16.0), (1435708800.0, 17.0), (1483228800.0, 18.0))
#: CG IMU streams in order of preference (field of the vertical specific force, body z down).
_TLOG_IMUS = ("HIGHRES_IMU", "SCALED_IMU", "SCALED_IMU2", "SCALED_IMU3")

#: Event streams and the field each needs.
_EVENT_FIELDS = (
    ("EV", "Id"),
    ("MSG", "Message"),
    ("STATUSTEXT", "text"),
    ("EXTENDED_SYS_STATE", "landed_state"),
    ("vehicle_land_detected", "landed"),
    ("vehicle_status", "arming_state"),
)

#: A nonlinear strut whose identified health or stiffness is this far from nominal has its shock
#: refitted on the identified model (the nominal one misreads its V0). [-]
REFIT_CHANGE = 0.1
#: A CG-only record starts this long before the strut's contact: the noise and offset reference. [s]
CG_ONLY_PRE_CONTACT = 0.5

NO_AIRFRAME = "no --aircraft given: damping needs the airframe's gear streams and strut models"


# ============================================================================================
# results


@dataclass(frozen=True)
class StrutResult:
    """One strut in one landing: the assessment and what led to it.

    Attributes
    ----------
    assessment : StrutAssessment
        Index, zeta2, health (see :class:`gearmon.core.assess.StrutAssessment`).
    verdict : str
        OK / WATCH / SERVICE / NOT ASSESSED.
    contact_time : float
        The strut's first contact, autopilot clock (NaN when not found). [s]
    shock : ShockFit or None
        The fitted shock (``V0`` = the strut's contact sink rate). [m/s]
    linearization_velocity : float
        Power-law damper: the stroke velocity at which the linear equivalent ``zeta2`` holds (eq. 20). [m/s]
    frequency, frequency_nominal : float
        Suspension frequency from the records' transmissibility (:func:`suspension_frequency`), and
        the airframe's. The identified one is the assessment's ``frequency_identified``;
        ``frequency_shift`` is ``frequency_identified / frequency_nominal - 1`` (a spring that has
        lost gas charge shows as a negative shift). [Hz]
    rate : float
        Rate of the records (the slower of gear and fuselage source). [Hz]
    fuselage_source : str
        The fuselage stream, or ``"CG IMU transfer (<stream>)"``.
    """

    assessment: StrutAssessment
    verdict: str
    contact_time: float = math.nan
    shock: ShockFit | None = None
    linearization_velocity: float = math.nan
    frequency: float = math.nan
    frequency_nominal: float = math.nan
    rate: float = math.nan
    fuselage_source: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view (keys in ``docs/analyze.md``; NaN becomes None)."""
        out = self.assessment.to_dict()
        ident, ref = self.assessment.frequency_identified, self.frequency_nominal
        shift = ident / ref - 1.0 if math.isfinite(ident) and math.isfinite(ref) and ref > 0 else math.nan
        method = self.assessment.identification_method
        out.update(
            {
                "method": None if method is None else ("cg_only" if method == "cg_only" else "two_accelerometers"),
                "verdict": self.verdict,
                "contact_time": self.contact_time,
                "contact_sink_rate": self.shock.sink_rate if self.shock else math.nan,
                "shock_sigma": float(np.asarray(self.shock.pulse.sigma)) if self.shock else math.nan,
                "shock_fit_residual": self.shock.residual if self.shock else math.nan,
                "linearization_velocity": self.linearization_velocity,
                "frequency": self.frequency,
                "frequency_nominal": self.frequency_nominal,
                "frequency_shift": shift,
                "rate": self.rate,
                "fuselage_source": self.fuselage_source,
            }
        )
        return clean(out)


@dataclass(frozen=True)
class LandingResult:
    """One landing.

    Attributes
    ----------
    touchdown : Touchdown
        Time (autopilot clock), segment, method, confirming events, bounces, touch-and-go.
    touchdown_utc : float
        UNIX time of the touchdown when the log carries UTC (NaN otherwise). [s]
    sink_rate : float
        CG sink speed at touchdown (the first gear contact). [m/s]
    peak_load_factor : float
        Largest CG vertical load factor of the landing. [g]
    hard_landing_reasons : tuple of str
        Thresholds exceeded (empty: not a hard landing).
    struts : tuple of StrutResult
        Per strut of the airframe (empty without one).
    notes : tuple of str
        What no event confirmed, why no damping was assessed.
    sink_rate_source : str
        What gave the sink rate: the log's vertical speed (``"VFR_HUD.climb"``, ``"CTUN.CRt"``) or
        the height's rate (``"height rate (CTUN.Alt)"``).
    """

    touchdown: Touchdown
    touchdown_utc: float
    sink_rate: float
    peak_load_factor: float
    hard_landing_reasons: tuple[str, ...]
    struts: tuple[StrutResult, ...] = ()
    notes: tuple[str, ...] = ()
    sink_rate_source: str = ""

    @property
    def hard_landing(self) -> bool:
        """True when a threshold was exceeded."""
        return bool(self.hard_landing_reasons)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view (keys in ``docs/analyze.md``)."""
        td = self.touchdown
        return clean(
            {
                "touchdown_time": td.time,
                "touchdown_utc": self.touchdown_utc,
                "segment": td.segment,
                "method": td.method,
                "confirmed_by": list(td.confirmed_by),
                "bounces": list(td.bounces),
                "touch_and_go": td.touch_and_go,
                "sink_rate": self.sink_rate,
                "sink_rate_source": self.sink_rate_source or None,
                "peak_load_factor": self.peak_load_factor,
                "hard_landing": self.hard_landing,
                "hard_landing_reasons": list(self.hard_landing_reasons),
                "struts": [s.to_dict() for s in self.struts],
                "notes": list(self.notes),
            }
        )


@dataclass(frozen=True)
class LogAnalysis:
    """The analysis of one log.

    Attributes
    ----------
    path : pathlib.Path
        The log.
    log : LogData
        What the reader found (format, duration, bad packets, warnings).
    landings : tuple of LandingResult
        In time order.
    airframe : Airframe or None
        The airframe the struts were assessed with.
    thresholds : dict
        Hard-landing thresholds used: ``sink_rate`` [m/s], ``load_factor`` [g], ``source``.
    warnings : tuple of str
        The reader's warnings, then the analysis's own.
    """

    path: Path
    log: LogData
    landings: tuple[LandingResult, ...]
    airframe: Airframe | None
    thresholds: dict[str, Any]
    warnings: tuple[str, ...] = field(default_factory=tuple)

    def to_dict(self) -> dict[str, Any]:
        """The ``gearmon analyze --json`` entry of this log (keys in ``docs/analyze.md``)."""
        return clean(
            {
                "path": str(self.path),
                "format": self.log.format,
                "duration": self.log.duration,
                "bad_packets": self.log.bad_packets,
                "segments": self.log.segments,
                "warnings": list(self.warnings),
                "aircraft": self.airframe.name if self.airframe else None,
                "thresholds": self.thresholds,
                "landings": [landing.to_dict() for landing in self.landings],
            }
        )


# ============================================================================================
# from the log's streams to signals


def _segment(stream: Stream, segment: int) -> tuple[FloatArray, dict[str, NDArray[Any]]]:
    m = (stream.segment == segment) & np.isfinite(stream.t)
    return stream.t[m], {k: v[m] for k, v in stream.fields.items()}


def _time_order(t: FloatArray) -> NDArray[np.intp]:
    """Indices that put samples in time order, keeping the first of repeated times."""
    order = np.argsort(t, kind="stable")
    keep = np.concatenate([[True], np.diff(t[order]) > 0])
    return order[keep]


@dataclass(frozen=True)
class CgImu:
    """The CG IMU of one segment: vertical specific force up [m/s^2], roll and pitch rates [rad/s]."""

    name: str
    t: FloatArray
    f_up: FloatArray
    p: FloatArray | None
    q: FloatArray | None


def cg_imu(log: LogData, segment: int, airframe: Airframe | None) -> CgImu | None:
    """The CG IMU: the airframe's message, else the first IMU stream the log has (gear streams excluded)."""
    gear = (
        {StreamSpec.parse(s.gear_stream, s.gear_rate or 1.0).message for s in airframe.struts if s.gear_stream}
        if airframe
        else set()
    )
    gear |= (
        {StreamSpec.parse(s.fuselage_stream, 1.0).message for s in airframe.struts if s.fuselage_stream} if airframe else set()
    )
    order: list[tuple[str, str, str, str]] = []
    if log.format == "tlog":
        names = ([airframe.imu_message] if airframe else []) + [n for n in _TLOG_IMUS if n not in gear]
        order = [(n, "zacc", "xgyro", "ygyro") for n in dict.fromkeys(names)]
    elif log.format == "dataflash":
        order = [("IMU[0]", "AccZ", "GyrX", "GyrY"), ("ACC[0]", "AccZ", "", "")]
    elif log.format == "ulog":
        order = [("sensor_combined", "accelerometer_m_s2[2]", "gyro_rad[0]", "gyro_rad[1]")]
    elif log.format == "csv":
        order = [("IMU", "zacc", "xgyro", "ygyro")]
    for name, acc, gx, gy in order:
        stream = log.streams.get(name)
        if stream is None or acc not in stream.fields:
            continue
        t, f = _segment(stream, segment)
        if t.size < 3:
            continue
        sel = _time_order(t)
        t = t[sel]
        p = f[gx][sel].astype(float) if gx in f else None
        q = f[gy][sel].astype(float) if gy in f else None
        return CgImu(name, t, -f[acc][sel].astype(float), p, q)
    return None


def _height(log: LogData, segment: int) -> tuple[str, FloatArray, FloatArray] | None:
    """Height above home, up positive: (source, t, h)."""
    choices: list[tuple[str, str, float]] = {
        "tlog": [("GLOBAL_POSITION_INT", "relative_alt", 1.0), ("VFR_HUD", "alt", 1.0)],
        "dataflash": [("CTUN", "Alt", 1.0), ("BARO", "Alt", 1.0), ("BARO[0]", "Alt", 1.0)],
        "ulog": [("vehicle_local_position", "z", -1.0)],
        "csv": [("GLOBAL_POSITION_INT", "relative_alt", 1.0)],
    }.get(log.format, [])
    return _first_stream(log, segment, choices)


def _climb_rate(log: LogData, segment: int) -> tuple[str, FloatArray, FloatArray] | None:
    """The log's own vertical speed, up positive: (source, t, climb [m/s]), None without one."""
    return _first_stream(log, segment, _CLIMB_STREAMS.get(log.format, []))


def _first_stream(log: LogData, segment: int, choices: list[tuple[str, str, float]]) -> tuple[str, FloatArray, FloatArray] | None:
    """The first of ``choices`` (stream, field, sign to up) with two finite samples in the segment:
    ("stream.field", t, signed values) in time order, None without one. [s], [field's SI unit]"""
    for name, key, sign in choices:
        stream = log.streams.get(name)
        if stream is None or key not in stream.fields:
            continue
        t, f = _segment(stream, segment)
        ok = np.isfinite(f[key])
        if np.count_nonzero(ok) < 2:
            continue
        t, v = t[ok], sign * f[key][ok].astype(float)
        order = np.argsort(t, kind="stable")
        return f"{name}.{key}", t[order], v[order]
    return None


def _transitions(t: FloatArray, state: NDArray[Any]) -> list[tuple[float, Any, Any]]:
    """(time, old, new) at each change of a state stream; the first sample is a change from None."""
    if t.size == 0:
        return []
    idx = np.flatnonzero(state[1:] != state[:-1]) + 1
    return [(float(t[0]), None, state[0])] + [(float(t[i]), state[i - 1], state[i]) for i in idx]


def _arm_events(t: FloatArray, armed: NDArray[Any], source: str) -> list[Event]:
    """Arm and disarm events of a 0/1 armed-state stream (an initial 0 is no disarm)."""
    return [
        Event(time, "arm" if new == 1 else "disarm", source)
        for time, old, new in _transitions(t, armed)
        if new == 1 or (old is not None and new == 0)
    ]


def _events(log: LogData, segment: int, start: float) -> tuple[list[Event], bool]:
    """Land, arm and disarm events of a segment; and whether the log reports arming at all."""
    events: list[Event] = []
    arming = False
    S = log.streams

    def at(t: float) -> float:
        return t if math.isfinite(t) else start

    if "EV" in S and "Id" in S["EV"].fields:
        t, f = _segment_all(S["EV"], segment)
        for time, ident in zip(t, f["Id"], strict=True):
            kind = {10: "arm", 11: "disarm", 17: "land", 18: "land"}.get(int(ident))
            if kind:
                arming |= kind != "land"
                events.append(Event(at(float(time)), kind, f"EV {int(ident)}"))
    for name, key in (("MSG", "Message"), ("STATUSTEXT", "text")):
        if name in S and key in S[name].fields:
            t, f = _segment_all(S[name], segment)
            for time, text in zip(t, f[key], strict=True):
                if LAND_COMPLETE_TEXT in str(text).lower():
                    events.append(Event(at(float(time)), "land", f"{name} '{str(text).strip()}'"))
    if "HEARTBEAT" in S and "armed" in S["HEARTBEAT"].fields:
        t, f = _segment(S["HEARTBEAT"], segment)
        arming = True
        events += _arm_events(t, f["armed"], "HEARTBEAT")
    if "EXTENDED_SYS_STATE" in S and "landed_state" in S["EXTENDED_SYS_STATE"].fields:
        t, f = _segment(S["EXTENDED_SYS_STATE"], segment)
        for time, old, new in _transitions(t, f["landed_state"]):
            if old is not None and new == LANDED_STATE_ON_GROUND:
                events.append(Event(time, "land", "EXTENDED_SYS_STATE"))
    if "vehicle_land_detected" in S and "landed" in S["vehicle_land_detected"].fields:
        t, f = _segment(S["vehicle_land_detected"], segment)
        for time, old, new in _transitions(t, f["landed"]):
            if old == 0 and new == 1:
                events.append(Event(time, "land", "vehicle_land_detected"))
    if "vehicle_status" in S and "arming_state" in S["vehicle_status"].fields:
        t, f = _segment(S["vehicle_status"], segment)
        arming = True
        armed_state = 2  # PX4 vehicle_status.ARMING_STATE_ARMED
        for time, old, new in _transitions(t, f["arming_state"]):
            if new == armed_state or (old == armed_state):
                events.append(Event(time, "arm" if new == armed_state else "disarm", "vehicle_status"))
    if "STATE" in S and {"armed", "landed_state"} <= set(S["STATE"].fields):
        t, f = _segment(S["STATE"], segment)
        arming = True
        events += _arm_events(t, f["armed"], "CSV armed")
        for time, old, new in _transitions(t, f["landed_state"]):
            if old is not None and new == LANDED_STATE_ON_GROUND:
                events.append(Event(time, "land", "CSV landed_state"))
    events.sort(key=lambda e: e.time)
    return events, arming


def _segment_all(stream: Stream, segment: int) -> tuple[FloatArray, dict[str, NDArray[Any]]]:
    """Like :func:`_segment` but keeps records without a clock of their own yet (NaN time)."""
    m = stream.segment == segment
    return stream.t[m], {k: v[m] for k, v in stream.fields.items()}


def _armed_spans(events: list[Event], start: float, end: float) -> tuple[tuple[float, float], ...]:
    spans: list[tuple[float, float]] = []
    since: float | None = None
    first = True
    for e in events:
        if e.kind == "arm" and since is None:
            since = e.time
        elif e.kind == "disarm":
            if since is not None:
                spans.append((since, e.time))
            elif first:
                spans.append((start, e.time))  # armed before the log's first record
            since = None
        if e.kind in ("arm", "disarm"):
            first = False
    if since is not None:
        spans.append((since, end))
    return tuple(spans)


def flight_signals(log: LogData, airframe: Airframe | None = None) -> list[FlightSignals]:
    """Each boot segment's signals for the touchdown detector.

    Parameters
    ----------
    log : LogData
        The log as read.
    airframe : Airframe, optional
        Names the CG IMU (tlog) and the streams that are not the CG IMU.
    """
    return [sig for sig, _ in _segments(log, airframe)]


def _segments(log: LogData, airframe: Airframe | None) -> list[tuple[FlightSignals, CgImu | None]]:
    """Each boot segment's detector signals, with the CG IMU they came from (for the struts)."""
    out = []
    for seg in range(log.segments):
        times = [s.t[(s.segment == seg) & np.isfinite(s.t)] for s in log.streams.values()]
        times = [t for t in times if t.size]
        if not times:
            continue
        start = float(min(t.min() for t in times))
        end = float(max(t.max() for t in times))
        imu = cg_imu(log, seg, airframe)
        height = _height(log, seg)
        climb = _climb_rate(log, seg)
        events, arming = _events(log, seg, start)
        signals = FlightSignals(
            segment=seg,
            start=start,
            end=end,
            t_load=imu.t if imu else np.zeros(0),
            load_factor=imu.f_up / STANDARD_GRAVITY if imu else np.zeros(0),
            t_height=height[1] if height else np.zeros(0),
            height=height[2] if height else np.zeros(0),
            events=tuple(events),
            armed=_armed_spans(events, start, end) if arming else None,
            sources=tuple(s for s in (imu.name if imu else None, height[0] if height else None) if s),
            t_climb=climb[1] if climb else np.zeros(0),
            climb=climb[2] if climb else np.zeros(0),
            climb_source=climb[0] if climb else "",
            height_source=height[0] if height else "",
        )
        out.append((signals, imu))
    return out


# ============================================================================================
# per landing


def _utc_offset(log: LogData, segment: int) -> float:
    """UNIX time minus autopilot time in a segment, from SYSTEM_TIME, DataFlash GPS or the CSV ``utc_s`` (NaN if unknown). [s]"""
    S = log.streams
    if "UTC" in S:
        t, f = _segment(S["UTC"], segment)
        ok = f["unix"] > GPS_EPOCH_UNIX
        if np.any(ok):
            return float(np.median(f["unix"][ok] - t[ok]))
    if "SYSTEM_TIME" in S and "time_unix_usec" in S["SYSTEM_TIME"].fields:
        t, f = _segment(S["SYSTEM_TIME"], segment)
        unix = f["time_unix_usec"].astype(float) * 1e-6
        ok = unix > GPS_EPOCH_UNIX
        if np.any(ok):
            return float(np.median(unix[ok] - t[ok]))
    for name in ("GPS", "GPS[0]"):
        if name not in S:
            continue
        t, f = _segment(S[name], segment)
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


def _peak_load(sig: FlightSignals, td: Touchdown) -> float:
    last = td.bounces[-1] if td.bounces else td.time
    m = (sig.t_load >= td.time - 0.2) & (sig.t_load <= last + PEAK_AFTER)
    return float(np.max(sig.load_factor[m])) if np.any(m) else math.nan


def suspension_frequency(gear: FloatArray, fuselage: FloatArray, fs: float, fc: float) -> float:
    """Suspension frequency from the fuselage/gear transmissibility. [Hz]

    For the strut alone (base excitation of the sprung mass by the gear), ``|X2/X1| = 1`` exactly at
    ``sqrt(2) f_c`` whatever the damping; the crossing of the spectra's ratio through 1 between
    ``f_c / 2`` and ``2 sqrt(2) f_c`` (nominal) is found by linear interpolation of the ratio
    smoothed over 5 bins, and divided by ``sqrt(2)``. NaN when the ratio does not cross.

    Parameters
    ----------
    gear, fuselage : numpy.ndarray
        The records. [m/s^2]
    fs : float
        Rate. [Hz]
    fc : float
        Nominal suspension frequency (where to look). [Hz]
    """
    x1 = np.abs(np.fft.rfft(gear - np.mean(gear)))
    x2 = np.abs(np.fft.rfft(fuselage - np.mean(fuselage)))
    f = np.fft.rfftfreq(gear.size, 1.0 / fs)
    kernel = np.ones(5) / 5.0
    ratio = np.convolve(x2, kernel, "same") / np.maximum(np.convolve(x1, kernel, "same"), 1e-300)
    m = np.flatnonzero((f >= 0.5 * fc) & (f <= 2.0 * math.sqrt(2.0) * fc))
    if m.size < 2:
        return math.nan
    r = ratio[m] - 1.0
    cross = np.flatnonzero((r[:-1] > 0) & (r[1:] <= 0))
    if cross.size == 0:
        return math.nan
    i = cross[np.argmin(np.abs(f[m][cross] - math.sqrt(2.0) * fc))]
    f0, f1, r0, r1 = f[m][i], f[m][i + 1], r[i], r[i + 1]
    return float((f0 + (f1 - f0) * r0 / (r0 - r1)) / math.sqrt(2.0))


def on_grid(t: FloatArray, x: FloatArray, t0: float, fs: float, n: int) -> FloatArray:
    """``x(t)`` linearly interpolated onto ``n`` samples at ``fs`` from ``t0`` (the grid the struts are assessed on). [-]"""
    return np.asarray(np.interp(t0 + np.arange(n) / fs, t, x))


def gear_stream(log: LogData, spec: StreamSpec, segment: int) -> tuple[FloatArray, FloatArray, float] | None:
    """(t, up specific force [m/s^2], rate [Hz]) of an accelerometer stream in a segment."""
    if log.format == "csv":  # gearmon CSV tables: one `gear:<label>` stream per accelerometer (docs/readers.md)
        name, key = f"gear:{spec.label}", "acc"
    elif spec.message == StreamSpec.NAMED:
        name, key = f"{spec.message}:{spec.field}", "value"
    else:
        name, key = spec.message, spec.field
    stream = log.streams.get(name)
    if stream is None or key not in stream.fields:
        return None
    t, f = _segment(stream, segment)
    if t.size < 3:
        return None
    sel = _time_order(t)
    t, v = t[sel], f[key][sel].astype(float)
    rate = 1.0 / float(np.median(np.diff(t)))
    return t, -v, rate


def _assess_strut(
    log: LogData,
    airframe: Airframe,
    strut: StrutDefinition,
    td: Touchdown,
    until: float,
    imu: CgImu | None,
    cache: MutableMapping[str, Calibration] | None,
    *,
    sink_rate: float = math.nan,
    cg_only: bool = False,
) -> StrutResult:
    car = airframe.quarter_car(strut)
    fc = float(car.fc)

    def refuse(reason: str, **kw: Any) -> StrutResult:
        return StrutResult(
            StrutAssessment(name=strut.name, assessable=False, reason=reason, fc=fc), "NOT ASSESSED", frequency_nominal=fc, **kw
        )

    gear = None
    if strut.gear_stream and not cg_only:
        gear_spec = StreamSpec.parse(strut.gear_stream, strut.gear_rate or 1.0)
        gear = gear_stream(log, gear_spec, td.segment)
    if gear is None:
        # no accelerometer on the leg in this log (or --cg-only): the fuselage's response alone
        return _assess_strut_cg_only(airframe, strut, td, until, imu, sink_rate, refuse)
    t_g, up_g, rate_g = gear
    if strut.fuselage_stream:
        fus_spec = StreamSpec.parse(strut.fuselage_stream, strut.fuselage_rate or strut.gear_rate or 1.0)
        fus = gear_stream(log, fus_spec, td.segment)
        if fus is None:
            return refuse(f"fuselage stream {fus_spec} is not in the log")
        t_f, up_f, rate_f = fus
        source = str(fus_spec)
    else:
        if imu is None or imu.p is None or imu.q is None:
            return refuse("no fuselage stream and no CG IMU with gyros to derive it from")
        t_f = imu.t
        rate_f = 1.0 / float(np.median(np.diff(imu.t)))
        try:
            up_f = vertical_at_point(imu.t, imu.f_up, imu.p, imu.q, strut.position)
        except SignalError as exc:
            return refuse(f"cannot move the CG IMU to the strut: {exc}")
        source = f"CG IMU transfer ({imu.name})"
    rate = min(rate_g, rate_f)
    for what, r in (("gear stream " + str(gear_spec), rate_g), (source, rate_f)):
        try:
            dsp.check_sampling(r, 10**9, fc, name=what)
        except SamplingError as exc:
            return refuse(str(exc).split(": ", 1)[-1] + f" ({what})", rate=r, fuselage_source=source)
    fs = rate_g
    contact = find_contact(t_g, up_g, td.time - CONTACT_BEFORE, min(td.time + LATE_CONTACT_MARGIN, until))
    if contact is None:
        return refuse("no impact in the gear accelerometer near the touchdown", rate=rate, fuselage_source=source)
    stop = min(float(t_g[-1]), float(t_f[-1]), until)
    try:
        start = contact - PRE_CONTACT
        head = on_grid(t_g, up_g, start, fs, round(fs * (PRE_CONTACT + 1.0)))
        fit = fit_shock(car, head, fs, pre_contact=PRE_CONTACT, sigmas=airframe.calibration_sigma)
        contact = start + float(np.asarray(fit.pulse.tc)) - 3.0 * float(np.asarray(fit.pulse.sigma))
        start = contact - PRE_CONTACT
        available = min(DEFAULT_DURATION, stop - start)
        duration = math.floor(available / RECORD_STEP + 1e-9) * RECORD_STEP
        n = round(duration * fs)
        dsp.check_sampling(fs, n, fc, name=strut.name)
    except (SignalError, SamplingError) as exc:
        return refuse(str(exc), contact_time=contact, rate=rate, fuselage_source=source)
    g = on_grid(t_g, up_g, start, fs, n)
    f = on_grid(t_f, up_f, start, fs, n)
    a = assess_strut(
        strut.name,
        g,
        f,
        fs,
        car,
        nominal_a2=strut.damper_a2,
        zeta1=airframe.calibration_zeta1,
        sigmas=airframe.calibration_sigma,
        travel=airframe.travel(strut),
        cache=cache,
    )
    changed = abs(a.health - 1.0) > REFIT_CHANGE or abs(a.stiffness_ratio - 1.0) > REFIT_CHANGE
    if a.assessable and changed and (strut.damper_alpha != 1.0 or strut.has_gas_spring):
        # the shock's V0 read again on the strut as identified: a worn orifice damper changes the
        # gear's response to the same shock (the nominal model read a 737 main at health 0.6 7 % low)
        identified = airframe.quarter_car(strut, health=a.health, stiffness=a.stiffness_ratio)
        fit = fit_shock(identified, head, fs, pre_contact=PRE_CONTACT, sigmas=airframe.calibration_sigma)
    # eq. (8) linearises at the landing's peak stroke velocity (the identification measures it)
    v_lin = a.peak_stroke_velocity if a.assessable and strut.damper_alpha != 1.0 else math.nan
    a = _health_reference(a, strut)
    return StrutResult(
        a,
        verdict(a, airframe.service_health),
        contact_time=contact,
        shock=fit,
        linearization_velocity=v_lin,
        frequency=suspension_frequency(g, f, fs, fc),
        frequency_nominal=fc,
        rate=rate,
        fuselage_source=source,
    )


def _health_reference(a: StrutAssessment, strut: StrutDefinition) -> StrutAssessment:
    """A strut without ``damper_a2``: its health against the placeholder means nothing, so it goes
    (NaN) and ``health_reference`` says ``baseline``; ``a2`` stays, the fleet store's baseline
    divides it (:mod:`gearmon.fleet.baseline`)."""
    if strut.damper_known or not a.assessable:
        return a
    return dataclasses.replace(a, health=math.nan, health_sigma=math.nan, health_reference="baseline")


def _assess_strut_cg_only(
    airframe: Airframe,
    strut: StrutDefinition,
    td: Touchdown,
    until: float,
    imu: CgImu | None,
    sink_rate: float,
    refuse: Callable[..., StrutResult],
) -> StrutResult:
    """One strut from the CG IMU alone (:func:`gearmon.core.assess.assess_strut_cg_only`): the IMU moved
    above the strut, its contact the first impact there, the record from ``CG_ONLY_PRE_CONTACT``
    before it (the noise and offset reference)."""
    car = airframe.quarter_car(strut)
    fc = float(car.fc)
    if imu is None or imu.p is None or imu.q is None:
        return refuse("no gear stream and no CG IMU with gyros to identify the strut from")
    rate = 1.0 / float(np.median(np.diff(imu.t)))
    source = f"CG IMU transfer ({imu.name})"
    needed = cg_only.min_rate(fc)
    if rate < needed:
        return refuse(
            f"not assessable at {rate:.0f} Hz, needs {needed:.0f} Hz: log the IMU faster (ArduPilot: the IMU_FAST "
            "logging option or the batch sampler; PX4: SDLOG_PROFILE with high-rate sensors)",
            rate=rate,
            fuselage_source=source,
        )
    try:
        up_f = vertical_at_point(imu.t, imu.f_up, imu.p, imu.q, strut.position)
    except SignalError as exc:
        return refuse(f"cannot move the CG IMU to the strut: {exc}", rate=rate, fuselage_source=source)
    contact, snr = cg_only.find_onset(imu.t, up_f, fc, td.time - CONTACT_BEFORE, min(td.time + LATE_CONTACT_MARGIN, until))
    if contact is None:
        return refuse(
            f"no response above the noise at the strut (peak {snr:.1f} noise deviations, needs {cg_only.ONSET_SNR:g}): "
            "the CG IMU cannot resolve it (a quieter or faster IMU, or a gear accelerometer, would)",
            rate=rate,
            fuselage_source=source,
        )
    start = contact - CG_ONLY_PRE_CONTACT
    stop = min(float(imu.t[-1]), until)
    available = min(DEFAULT_DURATION, stop - contact)
    if available < 2.0 / fc:
        return refuse(f"only {max(available, 0.0):.1f} s of the log after the contact", rate=rate, fuselage_source=source)
    n = round((CG_ONLY_PRE_CONTACT + available) * rate)
    f = on_grid(imu.t, up_f, start, rate, n)
    a, fit = assess_strut_cg_only(
        strut.name,
        f,
        rate,
        car,
        pre_contact=CG_ONLY_PRE_CONTACT,
        sink_rate=sink_rate,
        sigmas=airframe.calibration_sigma,
        travel=airframe.travel(strut),
    )
    if not a.assessable:
        return refuse(a.reason or "not identified", rate=rate, fuselage_source=source)
    # the shock the fit found; its residual relative, as the gear fit's
    pulse = GaussianPulse(V0=fit.v0, sigma=fit.sigma, tc=fit.contact + 3.0 * fit.sigma)
    shock = ShockFit(pulse=pulse, residual=math.sqrt(max(1.0 - fit.fit_quality, 0.0)))
    a = _health_reference(a, strut)
    return StrutResult(
        a,
        verdict(a, airframe.service_health),
        contact_time=start + fit.contact,
        shock=shock,
        linearization_velocity=a.peak_stroke_velocity if strut.damper_alpha != 1.0 else math.nan,
        frequency_nominal=fc,
        rate=rate,
        fuselage_source=source,
    )


def analyze_data(
    log: LogData,
    airframe: Airframe | None = None,
    *,
    cache: MutableMapping[str, Calibration] | None = None,
    progress: Callable[[str], None] | None = None,
    cg_only: bool = False,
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
    """
    if log.format == "csv" and not math.isfinite(log.duration):  # the CSV's only clock is t_s
        raise TelemetryError(f"{log.path}: column t_s holds a NaN or infinite time; expected seconds since boot in every row")
    if airframe is None:
        limit_sink, limit_load, source = GENERIC_SINK_RATE, GENERIC_LOAD_FACTOR, "generic"
    else:
        limit_sink, limit_load, source = airframe.sink_rate_limit, airframe.load_factor_limit, airframe.name
    thresholds: dict[str, Any] = {"sink_rate": limit_sink, "load_factor": limit_load, "source": source}
    warnings = list(log.warnings)
    for name, key in _EVENT_FIELDS:
        if name in log.streams and key not in log.streams[name].fields:
            warnings.append(f"{name} records carry no {key} field (damaged format definition?): their events are ignored")
    landings: list[LandingResult] = []
    for sig, imu in _segments(log, airframe):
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
                clock = gates.clock_fault(
                    log, td, until
                )  # data quality (gearmon.pipeline.gates): a clock going back, nothing to assess
                struts = tuple(
                    _assess_strut(log, airframe, s, td, until, imu, cache, sink_rate=sink0, cg_only=cg_only)
                    for s in (airframe.struts if clock is None else ())
                )
                struts, unfit = gates.check_landing(log, airframe, td, until, struts, clock=clock)
                notes += unfit
                if not any(s.assessment.assessable for s in struts):
                    notes += (
                        "no strut could be assessed: " + "; ".join(f"{s.assessment.name}: {s.assessment.reason}" for s in struts),
                    )
                td = _first_gear_contact(td, struts)
            sink, sink_source = _sink_rate(sig, td.time)
            peak = _peak_load(sig, td)
            reasons = []
            if sink > limit_sink:
                reasons.append(f"sink rate {sink:.2f} m/s > {limit_sink:g} m/s")
            if peak > limit_load:
                reasons.append(f"peak load factor {peak:.2f} g > {limit_load:g} g")
            landings.append(LandingResult(td, td.time + offset, sink, peak, tuple(reasons), struts, notes, sink_source))
    return LogAnalysis(Path(log.path), log, tuple(landings), airframe, thresholds, tuple(warnings))


def analyze_log(
    path: str | Path,
    airframe: Airframe | None = None,
    *,
    cache: MutableMapping[str, Calibration] | None = None,
    progress: Callable[[str], None] | None = None,
    cg_only: bool = False,
    columns: ColumnMap | None = None,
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
    return analyze_data(log, airframe, cache=cache, progress=progress, cg_only=cg_only)


__all__ = [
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
