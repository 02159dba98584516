"""Write a :class:`~gearmon.telemetry.records.FlightRecord` as a MAVLink telemetry log or a CSV table.

:func:`write_tlog` writes what a ground station records from a MAVLink 2 link: every message
preceded by the 8-byte big-endian time it was received, in microseconds since the epoch, messages
in time order with one running sequence number. :func:`write_csv` writes the same signals as one
table in SI units. Both write atomically: a temporary file in the target's directory, then
:func:`os.replace`, so a failure never leaves a half-written file.

The SI values of the record are converted to MAVLink units here, once, with the factors of
:mod:`gearmon.core.units`; integer fields are rounded to nearest (ties to even) and saturated at their
range, and every saturated sample is counted (:attr:`TlogSummary.clipped`), never wrapped.
pymavlink is imported only when a tlog is written.
"""

from __future__ import annotations

import csv
import io
import os
import struct
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, TelemetryError
from gearmon.core.outputs import replacing
from gearmon.core.units import (
    CDEG_TO_RAD,
    CMPS_TO_MPS,
    DEGE7_TO_DEG,
    MG_TO_MPS2,
    MM_TO_M,
    MRADPS_TO_RADPS,
    MS_TO_S,
    PERCENT_TO_FRACTION,
    US_TO_S,
)
from gearmon.telemetry.records import (
    ACCELEROMETER_KEY,
    LANDED_STATE_IN_AIR,
    LANDED_STATE_LANDING,
    LANDED_STATE_TAKEOFF,
    Channel,
    FlightRecord,
    StreamSpec,
    state_at,
)

IntArray = NDArray[np.int64]

#: Fixed delay from the autopilot clock to the ground station's receive stamp. [s]
LINK_LATENCY = 0.002
#: MAV_AUTOPILOT written in HEARTBEAT (3: ArduPilot, whose custom_mode numbers the record uses). [-]
AUTOPILOT_ARDUPILOTMEGA = 3
#: Messages per chunk of the write loop (bounds the Python lists built at once). [-]
CHUNK = 65536

#: Saturation limits of signed fields, symmetric (the most negative code is never written). [count]
INT16 = (-32767, 32767)
INT32 = (-(2**31 - 1), 2**31 - 1)
UINT32_MAX = 2**32 - 1
UINT64_MAX = 2**64 - 1
#: GLOBAL_POSITION_INT.hdg when the heading is unknown. [cdeg]
HDG_UNKNOWN = 65535
#: HIGHRES_IMU.fields_updated: bits 0-5 are x/y/z acc, x/y/z gyro. [-]
HIGHRES_ACC_GYRO = 0b111111
HIGHRES_ZACC = 0b000100
#: The ground station's link number lives in the two low bits of the tlog stamp (MAVProxy: link 0). [us]
LINK_BITS = 3


def _mavlink() -> ModuleType:
    try:
        from pymavlink.dialects.v20 import common
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise TelemetryError("writing a .tlog needs pymavlink (pip install pymavlink)") from exc
    return common


@dataclass(frozen=True)
class TlogSummary:
    """What :func:`write_tlog` wrote.

    Parameters
    ----------
    path
        The log written. [-]
    messages
        Number of messages of each MAVLink type (NAMED_VALUE_FLOAT summed over names). [-]
    duration
        From the first to the last message on the autopilot clock. [s]
    clipped
        Samples saturated at the range of each integer field, by ``"MESSAGE.field"``; every
        integer field written is listed, with 0 when nothing was clipped. [-]
    """

    path: Path
    messages: dict[str, int]
    duration: float
    clipped: dict[str, int]

    def to_dict(self) -> dict[str, Any]:
        """The summary as plain types (``path`` as a string)."""
        out = asdict(self)
        out["path"] = str(self.path)
        return out


# --------------------------------------------------------------------------------------------
# SI -> MAVLink units, once


class _Quantiser:
    """Round SI values to MAVLink integer fields, saturating and counting."""

    def __init__(self) -> None:
        self.clipped: dict[str, int] = {}

    def __call__(self, key: str, values_mavlink: FloatArray, lo: int, hi: int) -> IntArray:
        raw = np.rint(values_mavlink)
        if not np.all(np.isfinite(raw)):
            bad = int(np.flatnonzero(~np.isfinite(raw))[0])
            raise TelemetryError(f"{key} cannot be written: sample {bad} is NaN or infinite")
        over = (raw < lo) | (raw > hi)
        self.clipped[key] = self.clipped.get(key, 0) + int(np.count_nonzero(over))
        return np.clip(raw, lo, hi).astype(np.int64)

    def time(self, key: str, t: FloatArray, per_unit: float) -> IntArray:
        """Autopilot time to an unsigned count of ``per_unit`` seconds (ms or us), which must fit."""
        ticks = np.rint(t / per_unit).astype(np.int64) if t.size else np.zeros(0, np.int64)
        limit = UINT32_MAX if per_unit == MS_TO_S else UINT64_MAX
        if ticks.size and ticks[-1] > limit:
            raise TelemetryError(f"{key} cannot hold t = {t[-1]} s (beyond {limit} ticks of {per_unit} s)")
        return ticks


def _angle_ticks(values_ticks: FloatArray, full_turn: int) -> IntArray:
    """Round an angle to integer ticks in [0, full_turn): a heading wraps, it does not saturate."""
    return np.mod(np.mod(np.rint(values_ticks), full_turn), full_turn).astype(np.int64)


# --------------------------------------------------------------------------------------------
# streams: one MAVLink message type sampled on the autopilot clock


@dataclass
class _Stream:
    """One message type to write: its times and its constructor's arguments.

    ``columns`` holds, in the constructor's order, either an array (one entry per message) or a
    scalar (the same in every message).
    """

    message: str
    t: FloatArray
    cls: Callable[..., Any]
    columns: list[Any]

    def rows(self, start: int, stop: int) -> Iterator[tuple[Any, ...]]:
        parts = [np.asarray(c)[start:stop].tolist() if isinstance(c, np.ndarray) else [c] * (stop - start) for c in self.columns]
        return zip(*parts)


def _periodic(start: float, stop: float, rate: float) -> FloatArray:
    count = int(np.floor((stop - start) * rate + 1e-9)) + 1
    return start + np.arange(count) / rate


def _imu_columns(q: _Quantiser, message: str, channel: Channel) -> list[Any]:
    v = channel.values
    if message == "SCALED_IMU":
        ms = q.time(f"{message}.time_boot_ms", channel.t, MS_TO_S)
        acc = [q(f"{message}.{k}", v[k] / MG_TO_MPS2, *INT16) for k in ("xacc", "yacc", "zacc")]
        gyro = [q(f"{message}.{k}", v[k] / MRADPS_TO_RADPS, *INT16) for k in ("xgyro", "ygyro", "zgyro")]
        return [ms, *acc, *gyro, 0, 0, 0, 0]
    us = q.time(f"{message}.time_usec", channel.t, US_TO_S)
    si = [v[k] for k in ("xacc", "yacc", "zacc", "xgyro", "ygyro", "zgyro")]
    return [us, *si, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, HIGHRES_ACC_GYRO, 0]


def _accelerometer_columns(q: _Quantiser, spec: StreamSpec, channel: Channel) -> list[Any]:
    acc = channel.values[ACCELEROMETER_KEY]
    key = f"{spec.message}:{spec.field}" if spec.message == StreamSpec.NAMED else spec.message
    if spec.message == StreamSpec.NAMED:
        ms = q.time(f"{key}.time_boot_ms", channel.t, MS_TO_S)
        return [ms, spec.field.encode("ascii"), acc]
    if spec.message == "HIGHRES_IMU":
        us = q.time(f"{key}.time_usec", channel.t, US_TO_S)
        return [us, 0.0, 0.0, acc, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, HIGHRES_ZACC, 0]
    ms = q.time(f"{key}.time_boot_ms", channel.t, MS_TO_S)
    return [ms, 0, 0, q(f"{key}.zacc", acc / MG_TO_MPS2, *INT16), 0, 0, 0, 0, 0, 0, 0]


def _check_accelerometers(record: FlightRecord, tlog: bool) -> None:
    seen: dict[str, StreamSpec] = {}
    for spec, channel in record.accelerometers:
        if spec.label in seen:
            raise TelemetryError(f"two accelerometers share the stream {spec}")
        seen[spec.label] = spec
        if tlog and spec.message == "HIGHRES_IMU" and record.imu_message == "HIGHRES_IMU":
            raise TelemetryError(
                f"accelerometer {spec} and the CG IMU would both be HIGHRES_IMU id 0; move one to another stream"
            )
        if tlog and len(channel) > 2:
            rate = 1.0 / float(np.median(np.diff(channel.t)))
            if abs(rate - spec.rate) > 0.1 * spec.rate:
                raise TelemetryError(
                    f"accelerometer {spec} is declared at {spec.rate:g} Hz but its channel samples at {rate:.6g} Hz"
                )


def _state_streams(record: FlightRecord, mav: ModuleType, q: _Quantiser) -> list[_Stream]:
    """HEARTBEAT, SYSTEM_TIME and EXTENDED_SYS_STATE at their rates over the record's span."""
    start, stop = record.span
    boot_us = round(record.boot_time_utc / US_TO_S)
    streams: list[_Stream] = []

    t = _periodic(start, stop, record.heartbeat_rate)
    armed = state_at(record.armed, t).astype(bool)
    landed = state_at(record.landed_state, t)
    in_air = np.isin(landed, (LANDED_STATE_IN_AIR, LANDED_STATE_TAKEOFF, LANDED_STATE_LANDING))
    base_mode = mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | np.where(armed, mav.MAV_MODE_FLAG_SAFETY_ARMED, 0)
    status = np.where(in_air, mav.MAV_STATE_ACTIVE, mav.MAV_STATE_STANDBY)
    custom_mode = state_at(record.mode, t)
    streams.append(
        _Stream(
            "HEARTBEAT",
            t,
            mav.MAVLink_heartbeat_message,
            [record.vehicle_type, AUTOPILOT_ARDUPILOTMEGA, base_mode, custom_mode, status, 3],
        )
    )

    t = _periodic(start, stop, record.system_time_rate)
    ms = q.time("SYSTEM_TIME.time_boot_ms", t, MS_TO_S)
    streams.append(
        _Stream(
            "SYSTEM_TIME", t, mav.MAVLink_system_time_message, [boot_us + q.time("SYSTEM_TIME.time_unix_usec", t, US_TO_S), ms]
        )
    )

    t = _periodic(start, stop, record.extended_sys_state_rate)
    landed = state_at(record.landed_state, t)
    streams.append(
        _Stream("EXTENDED_SYS_STATE", t, mav.MAVLink_extended_sys_state_message, [mav.MAV_VTOL_STATE_UNDEFINED, landed])
    )
    return streams


def _position_stream(record: FlightRecord, mav: ModuleType, q: _Quantiser) -> _Stream:
    """GLOBAL_POSITION_INT in MAVLink units: degE7, mm, cm/s, cdeg (UINT16_MAX: heading unknown)."""
    ch = record.position
    v = ch.values
    if np.any(np.isinf(v["hdg"])):
        raise TelemetryError("GLOBAL_POSITION_INT.hdg cannot be written: it holds infinite values (NaN means unknown)")
    hdg = _angle_ticks(np.nan_to_num(v["hdg"] / CDEG_TO_RAD), 36000)
    hdg[np.isnan(v["hdg"])] = HDG_UNKNOWN
    cols = [
        q.time("GLOBAL_POSITION_INT.time_boot_ms", ch.t, MS_TO_S),
        q("GLOBAL_POSITION_INT.lat", v["lat"] / DEGE7_TO_DEG, *INT32),
        q("GLOBAL_POSITION_INT.lon", v["lon"] / DEGE7_TO_DEG, *INT32),
        q("GLOBAL_POSITION_INT.alt", v["alt"] / MM_TO_M, *INT32),
        q("GLOBAL_POSITION_INT.relative_alt", v["relative_alt"] / MM_TO_M, *INT32),
        *(q(f"GLOBAL_POSITION_INT.{k}", v[k] / CMPS_TO_MPS, *INT16) for k in ("vx", "vy", "vz")),
        hdg,
    ]
    return _Stream("GLOBAL_POSITION_INT", ch.t, mav.MAVLink_global_position_int_message, cols)


def _vfr_hud_stream(record: FlightRecord, mav: ModuleType, q: _Quantiser) -> _Stream:
    """VFR_HUD: speeds [m/s], heading in whole degrees, throttle [%], altitude [m], climb [m/s]."""
    ch = record.vfr_hud
    v = ch.values
    if not np.all(np.isfinite(v["heading"])):
        raise TelemetryError("VFR_HUD.heading cannot be written: it holds NaN or infinite values")
    cols = [
        v["airspeed"],
        v["groundspeed"],
        _angle_ticks(v["heading"], 360),
        q("VFR_HUD.throttle", v["throttle"] / PERCENT_TO_FRACTION, 0, 100),
        v["alt"],
        v["climb"],
    ]
    return _Stream("VFR_HUD", ch.t, mav.MAVLink_vfr_hud_message, cols)


def _streams(record: FlightRecord, mav: ModuleType, q: _Quantiser) -> list[_Stream]:
    """Every message type of the log, in the order that breaks ties between equal times."""
    _check_accelerometers(record, tlog=True)
    if not record.channels():
        raise TelemetryError("the flight record holds no samples: nothing to write")
    streams = _state_streams(record, mav, q)
    ch = record.attitude
    cols: list[Any] = [q.time("ATTITUDE.time_boot_ms", ch.t, MS_TO_S)]
    cols += [ch.values[k] for k in ("roll", "pitch", "yaw", "rollspeed", "pitchspeed", "yawspeed")]
    streams.append(_Stream("ATTITUDE", ch.t, mav.MAVLink_attitude_message, cols))

    streams.append(_position_stream(record, mav, q))
    streams.append(_vfr_hud_stream(record, mav, q))

    classes = {"SCALED_IMU": mav.MAVLink_scaled_imu_message, "HIGHRES_IMU": mav.MAVLink_highres_imu_message}
    streams.append(
        _Stream(record.imu_message, record.imu.t, classes[record.imu_message], _imu_columns(q, record.imu_message, record.imu))
    )

    classes |= {
        "SCALED_IMU2": mav.MAVLink_scaled_imu2_message,
        "SCALED_IMU3": mav.MAVLink_scaled_imu3_message,
        "NAMED_VALUE_FLOAT": mav.MAVLink_named_value_float_message,
    }
    for spec, ch in record.accelerometers:
        streams.append(_Stream(spec.message, ch.t, classes[spec.message], _accelerometer_columns(q, spec, ch)))
    return streams


# --------------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------------
# public writers


def write_tlog(path: str | os.PathLike[str], record: FlightRecord, *, latency: float = LINK_LATENCY) -> TlogSummary:
    """Write a flight as a MAVLink 2 telemetry log (``.tlog``), as a ground station records it.

    Parameters
    ----------
    path
        The log to write; its directory must exist. An existing file is replaced. [-]
    record
        The flight. [SI]
    latency
        Fixed delay added to the autopilot time for the receive stamps. [s]

    Returns
    -------
    TlogSummary
        Message counts, duration and the clipped-sample counts.

    Raises
    ------
    TelemetryError
        If the file cannot be written (nothing is left behind), the record holds no samples, two
        accelerometers share a stream, a declared stream rate is more than 10 % off its channel's
        median rate, or a value cannot be encoded (NaN in an integer field, a float beyond float32,
        a time beyond its field).
    ParameterError
        If ``latency`` is negative.

    Notes
    -----
    Each message is ``stamp + frame``: ``stamp`` the big-endian uint64 receive time in microseconds
    since the epoch, ``round((boot_time_utc + t + latency) / 1 us)`` with its two low bits cleared
    (the link number, 0), ``frame`` a MAVLink 2 frame from ``record.system_id`` and
    ``record.component_id`` with one running sequence number. Messages are in order of autopilot
    time ``t``; at equal times HEARTBEAT, SYSTEM_TIME, EXTENDED_SYS_STATE, ATTITUDE,
    GLOBAL_POSITION_INT, VFR_HUD, the CG IMU, then the accelerometers in record order.
    ``time_boot_ms`` is ``t`` rounded to the nearest millisecond and ``time_usec`` to the nearest
    microsecond. HEARTBEAT, SYSTEM_TIME and EXTENDED_SYS_STATE are sent at their rates from the
    first to the last sample, carrying the state in force at their time. docs/telemetry.md lists
    every field.
    """
    path = Path(path)
    if not np.isfinite(latency) or latency < 0.0:
        raise ParameterError(f"latency must be a non-negative delay, got {latency} s")
    mav = _mavlink()
    q = _Quantiser()
    streams = _streams(record, mav, q)
    start, stop = record.span  # not empty: _streams checked
    boot_us = round(record.boot_time_utc / US_TO_S)

    times = np.concatenate([s.t for s in streams])
    which = np.concatenate([np.full(s.t.size, i, dtype=np.int64) for i, s in enumerate(streams)])
    order = np.lexsort((which, times))
    stamps = (boot_us + np.rint((times[order] + latency) / US_TO_S).astype(np.int64)) & ~LINK_BITS
    if stamps.size and (stamps[0] < 0 or stamps[-1] > UINT64_MAX):
        raise TelemetryError(f"receive times of {path} fall outside the tlog's unsigned microseconds")
    stamp_bytes = stamps.astype(">u8").tobytes()
    which = which[order]

    with replacing(path, "telemetry log", TelemetryError) as handle:
        link = mav.MAVLink(handle, srcSystem=record.system_id, srcComponent=record.component_id)
        taken = [0] * len(streams)
        for begin in range(0, which.size, CHUNK):
            chunk = which[begin : begin + CHUNK]
            counts = np.bincount(chunk, minlength=len(streams)).tolist()
            rows = [s.rows(taken[i], taken[i] + counts[i]) for i, s in enumerate(streams)]
            taken = [a + b for a, b in zip(taken, counts)]
            write = handle.write
            send = link.send
            try:
                for k, i in enumerate(chunk.tolist(), start=begin):
                    write(stamp_bytes[8 * k : 8 * k + 8])
                    send(streams[i].cls(*next(rows[i])))
            except (struct.error, OverflowError) as exc:
                raise TelemetryError(f"cannot encode {streams[i].message} for {path}: {exc}") from exc

    messages: dict[str, int] = {}
    for s in streams:
        messages[s.message] = messages.get(s.message, 0) + int(s.t.size)
    return TlogSummary(path=path, messages=messages, duration=stop - start, clipped=q.clipped)


#: Unit suffix of each value in the CSV header.
_CSV_UNITS = {
    "attitude": (
        "att",
        {"roll": "rad", "pitch": "rad", "yaw": "rad", "rollspeed": "radps", "pitchspeed": "radps", "yawspeed": "radps"},
    ),
    "position": (
        "pos",
        {
            "lat": "deg",
            "lon": "deg",
            "alt": "m",
            "relative_alt": "m",
            "vx": "mps",
            "vy": "mps",
            "vz": "mps",
            "hdg": "rad",
        },
    ),
    "vfr_hud": (
        "hud",
        {"airspeed": "mps", "groundspeed": "mps", "heading": "deg", "throttle": "frac", "alt": "m", "climb": "mps"},
    ),
    "imu": (
        "imu",
        {"xacc": "mps2", "yacc": "mps2", "zacc": "mps2", "xgyro": "radps", "ygyro": "radps", "zgyro": "radps"},
    ),
}


def _own_rows(channel: Channel, key: str, t: FloatArray) -> FloatArray:
    """The channel's samples in the rows of their own times (``t`` holds every ``channel.t``), NaN elsewhere.

    Not sample-and-hold: a held copy in another stream's row would read back as a sample of its own,
    a staircase whose derivative (the CG IMU's gyro, differentiated for the rigid-body transfer) is
    all spikes.
    """
    out = np.full(t.shape, np.nan)
    out[np.searchsorted(t, channel.t)] = channel.values[key]
    return out


def write_csv(path: str | os.PathLike[str], record: FlightRecord) -> Path:
    """Write a flight as one CSV table in SI units on the union of all sample times.

    Parameters
    ----------
    path
        The table to write; its directory must exist. An existing file is replaced. [-]
    record
        The flight. [SI]

    Returns
    -------
    pathlib.Path
        The table written.

    Raises
    ------
    TelemetryError
        If the file cannot be written (nothing is left behind) or two accelerometers share a stream.

    Notes
    -----
    One row per distinct sample time of any channel, in order. Each column holds its channel's
    sample in the row of the sample's time, unchanged, and ``nan`` in the other rows (the states
    ``armed``, ``mode``, ``landed_state`` are given in every row). Columns: ``t_s``, ``utc_s``
    (``boot_time_utc + t``), ``armed`` (0/1), ``mode``, ``landed_state``, then ``att_*``, ``pos_*``,
    ``hud_*``, ``imu_*`` and ``gear_<label>_mps2`` with the unit as the name's suffix; floats are
    written with the shortest repr that reads back exactly. docs/telemetry.md lists every column.
    """
    path = Path(path)
    _check_accelerometers(record, tlog=False)
    t = np.unique(np.concatenate([c.t for c in record.channels().values()] or [np.zeros(0)]))
    columns: dict[str, list[Any]] = {
        "t_s": t.tolist(),
        "utc_s": (record.boot_time_utc + t).tolist(),
        "armed": state_at(record.armed, t).tolist(),
        "mode": state_at(record.mode, t).tolist(),
        "landed_state": state_at(record.landed_state, t).tolist(),
    }
    for name, (prefix, units) in _CSV_UNITS.items():
        channel: Channel = getattr(record, name)
        for key, unit in units.items():
            columns[f"{prefix}_{key}_{unit}"] = _own_rows(channel, key, t).tolist()
    for spec, channel in record.accelerometers:
        columns[f"gear_{spec.label}_mps2"] = _own_rows(channel, ACCELEROMETER_KEY, t).tolist()

    with replacing(path, "CSV table", TelemetryError) as handle:
        text = io.TextIOWrapper(handle, encoding="utf-8", newline="")
        out = csv.writer(text, lineterminator="\n")
        out.writerow(columns)
        out.writerows(zip(*columns.values()))
        text.flush()
        text.detach()
    return path
