"""From a log's streams to each boot segment's signals for the touchdown detector.

Per segment (:func:`flight_signals`): the CG load factor [g] on the autopilot clock [s], the height
above home [m] and the log's own vertical speed [m/s], both up positive, the land, arm and disarm
events the log carries (ArduPilot EV and MSG, MAVLink STATUSTEXT, HEARTBEAT and EXTENDED_SYS_STATE,
PX4 vehicle_land_detected and vehicle_status, the CSV table's STATE) and the armed spans [s].
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.pipeline.detect import Event, FlightSignals
from gearmon.pipeline.streams import CgImu, cg_imu, first_stream, in_segment, in_segment_all
from gearmon.sim.airframe import Airframe
from gearmon.telemetry.readers import LogData
from gearmon.telemetry.records import LAND_COMPLETE_TEXT, LANDED_STATE_ON_GROUND

#: The log's own vertical speed, up positive, by format: (stream, field, sign to up). Not MAVLink's
#: GLOBAL_POSITION_INT.vz: ArduCopter of 2015 sent it up positive (the dronekit tlog), not down. [-]
_CLIMB_STREAMS: dict[str, list[tuple[str, str, float]]] = {
    "tlog": [("VFR_HUD", "climb", 1.0)],
    "dataflash": [("CTUN", "CRt", 1.0), ("CTUN", "CRate", 1.0)],
    "ulog": [("vehicle_local_position", "vz", -1.0)],
    "csv": [("VFR_HUD", "climb", 1.0)],
}


def _height(log: LogData, segment: int) -> tuple[str, FloatArray, FloatArray] | None:
    """Height above home, up positive: (source, t, h)."""
    choices: list[tuple[str, str, float]] = {
        "tlog": [("GLOBAL_POSITION_INT", "relative_alt", 1.0), ("VFR_HUD", "alt", 1.0)],
        "dataflash": [("CTUN", "Alt", 1.0), ("BARO", "Alt", 1.0), ("BARO[0]", "Alt", 1.0)],
        "ulog": [("vehicle_local_position", "z", -1.0)],
        "csv": [("GLOBAL_POSITION_INT", "relative_alt", 1.0)],
    }.get(log.format, [])
    return first_stream(log, segment, choices)


def _climb_rate(log: LogData, segment: int) -> tuple[str, FloatArray, FloatArray] | None:
    """The log's own vertical speed, up positive: (source, t, climb [m/s]), None without one."""
    return first_stream(log, segment, _CLIMB_STREAMS.get(log.format, []))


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
        t, f = in_segment_all(S["EV"], segment)
        for time, ident in zip(t, f["Id"], strict=True):
            kind = {10: "arm", 11: "disarm", 17: "land", 18: "land"}.get(int(ident))
            if kind:
                arming |= kind != "land"
                events.append(Event(at(float(time)), kind, f"EV {int(ident)}"))
    for name, key in (("MSG", "Message"), ("STATUSTEXT", "text")):
        if name in S and key in S[name].fields:
            t, f = in_segment_all(S[name], segment)
            for time, text in zip(t, f[key], strict=True):
                if LAND_COMPLETE_TEXT in str(text).lower():
                    events.append(Event(at(float(time)), "land", f"{name} '{str(text).strip()}'"))
    if "HEARTBEAT" in S and "armed" in S["HEARTBEAT"].fields:
        t, f = in_segment(S["HEARTBEAT"], segment)
        arming = True
        events += _arm_events(t, f["armed"], "HEARTBEAT")
    if "EXTENDED_SYS_STATE" in S and "landed_state" in S["EXTENDED_SYS_STATE"].fields:
        t, f = in_segment(S["EXTENDED_SYS_STATE"], segment)
        for time, old, new in _transitions(t, f["landed_state"]):
            if old is not None and new == LANDED_STATE_ON_GROUND:
                events.append(Event(time, "land", "EXTENDED_SYS_STATE"))
    if "vehicle_land_detected" in S and "landed" in S["vehicle_land_detected"].fields:
        t, f = in_segment(S["vehicle_land_detected"], segment)
        for time, old, new in _transitions(t, f["landed"]):
            if old == 0 and new == 1:
                events.append(Event(time, "land", "vehicle_land_detected"))
    if "vehicle_status" in S and "arming_state" in S["vehicle_status"].fields:
        t, f = in_segment(S["vehicle_status"], segment)
        arming = True
        armed_state = 2  # PX4 vehicle_status.ARMING_STATE_ARMED
        for time, old, new in _transitions(t, f["arming_state"]):
            if new == armed_state or (old == armed_state):
                events.append(Event(time, "arm" if new == armed_state else "disarm", "vehicle_status"))
    if "STATE" in S and {"armed", "landed_state"} <= set(S["STATE"].fields):
        t, f = in_segment(S["STATE"], segment)
        arming = True
        events += _arm_events(t, f["armed"], "CSV armed")
        for time, old, new in _transitions(t, f["landed_state"]):
            if old is not None and new == LANDED_STATE_ON_GROUND:
                events.append(Event(time, "land", "CSV landed_state"))
    events.sort(key=lambda e: e.time)
    return events, arming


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
    return [sig for sig, _ in segment_signals(log, airframe)]


def segment_signals(log: LogData, airframe: Airframe | None) -> list[tuple[FlightSignals, CgImu | None]]:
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


__all__ = ["flight_signals", "segment_signals"]
