"""Write a :class:`~gearmon.telemetry.records.FlightRecord` as an ArduPilot DataFlash log (``.bin``), as ArduPilot would.

The record's CG IMU is first brought to the sensor's own rate ``sensor_rate`` [Hz] (band-limited
interpolation, :func:`sensor_signal`: the record is band-limited at its own Nyquist frequency).
From those samples, as ArduPilot logs them:

* ``IMU`` at the loop rate [Hz]: each axis through ArduPilot's second-order low-pass
  (``INS_ACCEL_FILTER``, ``INS_GYRO_FILTER`` [Hz], a biquad at the sensor rate, as
  ``LowPassFilter2p``: the Butterworth by the bilinear transform with pre-warping), the latest
  filtered sample at each loop tick;
* optionally the batch sampler (:class:`BatchSampler`): ``ISBH`` + ``ISBD`` blocks of 32 int16 per
  axis, ``raw = round(value * mul)``; a capture of ``count`` samples of one sensor, then the flush
  (``per_interval`` samples written every ``interval``, no sampling meanwhile), accelerometer and
  gyro alternating;
* optionally the raw IMU (``raw_imu``): ``ACC`` and ``GYR`` for every sensor sample, ``SampleUS`` its time;
* ``PARM`` rows saying so (``INS_ACCEL_FILTER``, ``INS_GYRO_FILTER``, ``SCHED_LOOP_RATE``,
  ``LOG_BITMASK``, ``INS_LOG_BAT_*``); ``ATT``, ``CTUN`` (height above home, climb rate), ``GPS``
  (its week and ms for UTC), ``EV`` (arm, disarm, land complete) and ``MODE``.

ArduPilot logs no gear accelerometer: a strut is identified from the CG IMU alone. Records in time
order; written atomically (:func:`gearmon.core.outputs.replacing`).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core import dsp
from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, TelemetryError
from gearmon.core.outputs import replacing
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.telemetry.highrate import BLOCK, ISB_ACCEL, ISB_GYRO
from gearmon.telemetry.records import LANDED_STATE_ON_GROUND, FlightRecord

#: The batch sampler's multipliers: int16 full scale over 16 g and over 2000 deg/s (truncated). [1/(m/s^2)], [1/(rad/s)]
MUL_ACCEL = int(32767 / (16.0 * STANDARD_GRAVITY))
MUL_GYRO = int(32767 / math.radians(2000.0))
#: LOG_BITMASK bits: IMU (7), IMU_FAST (18), IMU_RAW (19), with ATTITUDE_FAST, GPS, CTUN (0, 2, 4). [-]
LOG_IMU, LOG_IMU_FAST, LOG_IMU_RAW = 1 << 7, 1 << 18, 1 << 19
LOG_BASE = (1 << 0) | (1 << 2) | (1 << 4)
#: EV ids: armed, disarmed, land complete. [-]
EV_ARMED, EV_DISARMED, EV_LAND_COMPLETE = 10, 11, 18
#: GPS time starts 1980-01-06T00:00:00Z, 18 leap seconds ahead of UTC since 2017. [s]
GPS_EPOCH_UNIX, GPS_LEAP = 315964800.0, 18.0
ATT_RATE, CTUN_RATE, GPS_RATE = 50.0, 10.0, 5.0

_HEAD = b"\xa3\x95"
#: name -> (type id, format, columns)
_FORMATS: dict[str, tuple[int, str, str]] = {
    "FMT": (128, "BBnNZ", "Type,Length,Name,Format,Columns"),
    "PARM": (129, "QNf", "TimeUS,Name,Value"),
    "IMU": (130, "QBffffffIIfBBHH", "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,EG,EA,T,GH,AH,GHz,AHz"),
    "ACC": (131, "QBQfff", "TimeUS,I,SampleUS,AccX,AccY,AccZ"),
    "GYR": (132, "QBQfff", "TimeUS,I,SampleUS,GyrX,GyrY,GyrZ"),
    "ISBH": (133, "QHBBHHQf", "TimeUS,N,type,instance,mul,smp_cnt,SampleUS,smp_rate"),
    "ISBD": (134, "QHHaaa", "TimeUS,N,seqno,x,y,z"),
    "ATT": (135, "QccccCCCC", "TimeUS,DesRoll,Roll,DesPitch,Pitch,DesYaw,Yaw,ErrRP,ErrYaw"),
    "CTUN": (136, "Qfffhh", "TimeUS,ThO,Alt,BAlt,DCRt,CRt"),
    "GPS": (137, "QBIHBcLLefffB", "TimeUS,Status,GMS,GWk,NSats,HDop,Lat,Lng,Alt,Spd,GCrs,VZ,U"),
    "EV": (138, "QB", "TimeUS,Id"),
    "MODE": (139, "QMB", "TimeUS,Mode,ModeNum"),
}
_CHARS = {"B": "u1", "b": "i1", "M": "u1", "h": "<i2", "H": "<u2", "i": "<i4", "I": "<u4", "f": "<f4", "d": "<f8",
          "Q": "<u8", "q": "<i8", "c": "<i2", "C": "<u2", "e": "<i4", "E": "<u4", "L": "<i4",
          "n": "S4", "N": "S16", "Z": "S64", "a": ("<i2", (32,))}  # fmt: skip


def _dtype(name: str) -> np.dtype[Any]:
    _, fmt, cols = _FORMATS[name]
    return np.dtype(
        [("_h0", "u1"), ("_h1", "u1"), ("_type", "u1")] + [(c, _CHARS[f]) for c, f in zip(cols.split(","), fmt, strict=True)]
    )


@dataclass(frozen=True)
class BatchSampler:
    """ArduPilot's batch sampler (``INS_LOG_BAT_*``) as :func:`write_dataflash` runs it.

    Parameters
    ----------
    count
        ``INS_LOG_BAT_CNT``: samples per capture, a multiple of 32. [-]
    interval
        ``INS_LOG_BAT_LGIN``: the flush writes ``per_interval`` samples every ``interval``. [s]
    per_interval
        ``INS_LOG_BAT_LGCT``: samples written per interval, a multiple of 32. [-]
    start
        When the first capture (of the accelerometer) begins, autopilot time. [s]
    drop
        ``(capture, seqno)`` of ISBD blocks not written (a full log buffer), captures from 0. [-]
    """

    count: int = 1024
    interval: float = 0.020
    per_interval: int = 32
    start: float = 0.0
    drop: tuple[tuple[int, int], ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        if self.count < BLOCK or self.count % BLOCK or self.count > 65535:
            raise ParameterError(
                f"the batch sampler's count (INS_LOG_BAT_CNT) must be a multiple of 32 up to 65504, got {self.count}"
            )
        if self.per_interval < BLOCK or self.per_interval % BLOCK:
            raise ParameterError(f"INS_LOG_BAT_LGCT must be a positive multiple of 32, got {self.per_interval}")
        if not (self.interval > 0 and math.isfinite(self.interval)) or not (self.start >= 0 and math.isfinite(self.start)):
            raise ParameterError(f"the batch sampler needs interval > 0 and start >= 0, got {self.interval} s, {self.start} s")

    @property
    def flush(self) -> float:
        """How long a capture takes to write (no sampling meanwhile). [s]"""
        return self.count / self.per_interval * self.interval


@dataclass(frozen=True)
class DataflashSummary:
    """What :func:`write_dataflash` wrote: the path, records per type [-], parameters [-], samples
    saturated at int16 in ISBD [-], and the batch captures: (sensor type, first sample, last
    sample, last block written) [s]."""

    path: Path
    records: dict[str, int]
    parameters: dict[str, float]
    clipped: int
    captures: list[tuple[int, float, float, float]]

    def to_dict(self) -> dict[str, Any]:
        return {"path": str(self.path), "records": self.records, "parameters": self.parameters, "clipped": self.clipped,
                "captures": [list(c) for c in self.captures]}  # fmt: skip


def sensor_signal(record: FlightRecord, sensor_rate: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The CG IMU at the sensor's rate: times ``k / sensor_rate`` [s], specific force (3, n) [m/s^2],
    rates (3, n) [rad/s], body FRD; band-limited interpolation of the record's uniform samples."""
    t = record.imu.t
    rate = 1.0 / float(np.median(np.diff(t)))
    frac = Fraction(sensor_rate / rate).limit_denominator(1000)
    if abs(float(frac) * rate - sensor_rate) > 1e-9 * sensor_rate or np.max(np.abs(np.diff(t) * rate - 1.0)) > 1e-6:
        raise TelemetryError(
            f"the {sensor_rate:g} Hz sensor cannot be sampled from the record's {rate:g} Hz IMU "
            "(not uniform or not a rational ratio)"
        )
    keys = ("xacc", "yacc", "zacc", "xgyro", "ygyro", "zgyro")
    x = np.stack([record.imu.values[k] for k in keys])
    y = dsp.resample_poly(x, frac.numerator, frac.denominator) if frac != 1 else x
    first = math.ceil(float(t[0]) * sensor_rate - 1e-9)
    n = min(y.shape[1], math.floor(float(t[-1]) * sensor_rate + 1e-9) - first + 1)
    ts = (first + np.arange(n)) / sensor_rate
    return ts, y[:3, :n], y[3:, :n]


def _records(name: str, t: FloatArray, **columns: Any) -> tuple[NDArray[np.int64], NDArray[Any]]:
    """Records of one type: their time [us] (the sort key) and the structured rows."""
    rows = np.zeros(t.size, dtype=_dtype(name))
    rows["_h0"], rows["_h1"], rows["_type"] = 0xA3, 0x95, _FORMATS[name][0]
    us = np.rint(np.asarray(t) * 1e6).astype(np.int64)
    rows["TimeUS"] = us
    for key, value in columns.items():
        rows[key] = value
    return us, rows


def _fmt_rows() -> NDArray[Any]:
    rows = np.zeros(len(_FORMATS), dtype=_dtype("FMT"))
    for k, (name, (typ, fmt, cols)) in enumerate(_FORMATS.items()):
        length = _dtype(name).itemsize
        rows[k] = (0xA3, 0x95, 128, typ, length, name.encode(), fmt.encode(), cols.encode())
    return rows


def _loop_imu(ts: FloatArray, acc: FloatArray, gyr: FloatArray, sensor_rate: float, loop_rate: float, accel_filter: float,
              gyro_filter: float, t_end: float) -> tuple[NDArray[np.int64], NDArray[Any]]:  # fmt: skip
    """``IMU`` at the loop rate: the latest sample at each tick of each axis through its biquad. [s], [SI]"""

    def lowpass(x: FloatArray, cutoff: float) -> FloatArray:
        if cutoff <= 0:
            return x
        sos = dsp.butter_sos(2, cutoff, "lowpass", sensor_rate)  # scipy.signal.butter(2, cutoff, fs=...)
        zi = dsp.sosfilt_zi(sos)[:, None, :] * x[None, :, :1]  # started at rest on the first sample
        return dsp.sosfilt(sos, x, axis=1, zi=zi)

    fa, fg = lowpass(acc, accel_filter), lowpass(gyr, gyro_filter)
    ticks = np.arange(math.ceil(ts[0] * loop_rate), math.floor(min(ts[-1], t_end) * loop_rate) + 1) / loop_rate
    at = np.clip(np.searchsorted(ts, ticks + 1e-9, side="right") - 1, 0, ts.size - 1)
    cols = {f"Acc{a}": fa[i, at] for i, a in enumerate("XYZ")} | {f"Gyr{a}": fg[i, at] for i, a in enumerate("XYZ")}
    return _records("IMU", ticks, I=0, T=25.0, GH=1, AH=1, GHz=round(sensor_rate), AHz=round(sensor_rate), **cols)


_Part = tuple[NDArray[np.int64], NDArray[Any]]
_Capture = tuple[int, float, float, float]


def _batches(
    ts: FloatArray, acc: FloatArray, gyr: FloatArray, sensor_rate: float, batch: BatchSampler
) -> tuple[list[_Part], int, list[_Capture]]:
    """ISBH and ISBD records: captures of ``count`` samples, each flushed before the next (the other sensor)."""
    out: list[_Part] = []
    captures: list[_Capture] = []
    clipped = 0
    i0 = max(0, math.ceil((batch.start - ts[0]) * sensor_rate - 1e-9))
    blocks = batch.count // BLOCK
    spacing = batch.interval * BLOCK / batch.per_interval  # between blocks written [s]
    drop = set(batch.drop)
    number = 0
    while i0 + batch.count <= ts.size:
        sensor = ISB_ACCEL if number % 2 == 0 else ISB_GYRO
        values, mul = (acc, MUL_ACCEL) if sensor == ISB_ACCEL else (gyr, MUL_GYRO)
        end = float(ts[i0 + batch.count - 1])
        written = end + spacing * (1 + np.arange(blocks))
        raw = np.rint(values[:, i0 : i0 + batch.count] * mul)
        clipped += int(np.count_nonzero(np.abs(raw) > 32767))
        raw = np.clip(raw, -32767, 32767).astype(np.int16).reshape(3, blocks, BLOCK)
        keep = np.array([(number, s) not in drop for s in range(blocks)])
        out.append(_records("ISBH", np.array([written[0] - 1e-5]), N=number % 65536, type=sensor, instance=0, mul=mul,
                            smp_cnt=batch.count, SampleUS=round(float(ts[i0]) * 1e6), smp_rate=sensor_rate))  # fmt: skip
        out.append(_records("ISBD", written[keep], N=number % 65536, seqno=np.arange(blocks)[keep],
                            x=raw[0][keep], y=raw[1][keep], z=raw[2][keep]))  # fmt: skip
        captures.append((sensor, float(ts[i0]), end, float(written[-1])))
        # the next capture starts with the first sensor sample after the flush
        i0 = int(np.searchsorted(ts, written[-1], side="right"))
        number += 1
    return out, clipped, captures


def _flight_records(record: FlightRecord) -> list[tuple[NDArray[np.int64], NDArray[Any]]]:
    """ATT, CTUN, GPS, EV and MODE from the record (centidegrees, cm/s, 1e-7 deg, cm as DataFlash stores them)."""
    att, pos, hud = record.attitude, record.position, record.vfr_hud
    cdeg = {k: np.clip(np.rint(np.degrees(att.values[k]) * 100.0), -32767, 32767) for k in ("roll", "pitch")}
    yaw = np.mod(np.rint(np.degrees(att.values["yaw"]) * 100.0), 36000.0)
    out = [_records("ATT", att.t, DesRoll=cdeg["roll"], Roll=cdeg["roll"], DesPitch=cdeg["pitch"], Pitch=cdeg["pitch"],
                    DesYaw=yaw, Yaw=yaw)]  # fmt: skip
    climb = np.interp(pos.t, hud.t, hud.values["climb"])
    crt = np.clip(np.rint(climb * 100.0), -32767, 32767)
    throttle = np.interp(pos.t, hud.t, hud.values["throttle"])
    h = pos.values["relative_alt"]
    out.append(_records("CTUN", pos.t, ThO=throttle, Alt=h, BAlt=h, DCRt=crt, CRt=crt))
    gps_time = record.boot_time_utc + pos.t + GPS_LEAP - GPS_EPOCH_UNIX
    week = np.floor(gps_time / 604800.0)
    vx, vy = pos.values["vx"], pos.values["vy"]
    out.append(_records("GPS", pos.t, Status=3, GMS=np.rint((gps_time - week * 604800.0) * 1000.0), GWk=week, NSats=12,
                        HDop=100, Lat=np.rint(pos.values["lat"] * 1e7), Lng=np.rint(pos.values["lon"] * 1e7),
                        Alt=np.rint(pos.values["alt"] * 100.0), Spd=np.hypot(vx, vy),
                        GCrs=np.mod(np.degrees(np.arctan2(vy, vx)), 360.0), VZ=pos.values["vz"], U=1))  # fmt: skip
    events = [(t, EV_ARMED if armed else EV_DISARMED) for t, armed in record.armed]
    events += [(t, EV_LAND_COMPLETE) for t, state in record.landed_state[1:] if state == LANDED_STATE_ON_GROUND]
    events.sort()
    out.append(_records("EV", np.array([t for t, _ in events]), Id=np.array([i for _, i in events])))
    modes = np.array([m for _, m in record.mode])
    out.append(_records("MODE", np.array([t for t, _ in record.mode]), Mode=modes, ModeNum=modes))
    return out


def _assemble(parts: list[tuple[NDArray[np.int64], NDArray[Any]]]) -> NDArray[np.uint8]:
    """The records of every type as one byte array, in time order (ties in the order of ``parts``)."""
    keys = np.concatenate([us for us, _ in parts])
    lengths = np.concatenate([np.full(us.size, rows.dtype.itemsize, dtype=np.int64) for us, rows in parts])
    order = np.argsort(keys, kind="stable")
    start = np.empty(keys.size, dtype=np.int64)
    start[order] = np.concatenate([[0], np.cumsum(lengths[order])[:-1]])
    buf = np.empty(int(lengths.sum()), dtype=np.uint8)
    at = 0
    for us, rows in parts:
        width = rows.dtype.itemsize
        buf[start[at : at + us.size, None] + np.arange(width)] = rows.view(np.uint8).reshape(us.size, width)
        at += us.size
    return buf


def write_dataflash(
    path: str | os.PathLike[str],
    record: FlightRecord,
    *,
    sensor_rate: float = 1000.0,
    loop_rate: float = 400.0,
    accel_filter: float = 20.0,
    gyro_filter: float = 20.0,
    batch: BatchSampler | None = None,
    raw_imu: bool = False,
) -> DataflashSummary:
    """Write ``record`` as an ArduPilot DataFlash log (see the module notes).

    Parameters
    ----------
    path
        The ``.bin`` to write (replaced atomically). [-]
    record
        The flight, its CG IMU uniformly sampled. [SI]
    sensor_rate
        The IMU sensor's own rate: the batch sampler's and the raw IMU's. [Hz]
    loop_rate
        ``SCHED_LOOP_RATE``: the ``IMU`` message's rate (``LOG_BITMASK`` IMU_FAST). [Hz]
    accel_filter, gyro_filter
        ``INS_ACCEL_FILTER``, ``INS_GYRO_FILTER``: the ``IMU`` message's low-pass cut-offs, 0 for none. [Hz]
    batch
        The batch sampler, None for off (``INS_LOG_BAT_MASK`` 0). [-]
    raw_imu
        Log ``ACC`` and ``GYR`` for every sensor sample (``LOG_BITMASK`` bit 19 IMU_RAW). [-]

    Raises
    ------
    ParameterError
        A rate or cut-off out of its domain (the loop faster than the sensor, a cut-off at or above
        the sensor's Nyquist frequency).
    TelemetryError
        The record's IMU cannot be brought to ``sensor_rate``.
    """
    if not (math.isfinite(sensor_rate) and sensor_rate > 0 and math.isfinite(loop_rate) and 0 < loop_rate <= sensor_rate):
        raise ParameterError(f"need 0 < loop rate <= sensor rate, got {loop_rate} Hz and {sensor_rate} Hz")
    for name, cutoff in (("INS_ACCEL_FILTER", accel_filter), ("INS_GYRO_FILTER", gyro_filter)):
        if not (math.isfinite(cutoff) and 0 <= cutoff < sensor_rate / 2):
            raise ParameterError(
                f"{name} must be 0 (off) or below the sensor's Nyquist frequency {sensor_rate / 2:g} Hz, got {cutoff} Hz"
            )
    ts, acc, gyr = sensor_signal(record, sensor_rate)
    params = {"INS_ACCEL_FILTER": accel_filter, "INS_GYRO_FILTER": gyro_filter, "SCHED_LOOP_RATE": loop_rate,
              "LOG_BITMASK": float(LOG_BASE | LOG_IMU | LOG_IMU_FAST | (LOG_IMU_RAW if raw_imu else 0)),
              "INS_LOG_BAT_MASK": 1.0 if batch else 0.0, "INS_LOG_BAT_OPT": 1.0}  # fmt: skip
    if batch is not None:
        params |= {
            "INS_LOG_BAT_CNT": batch.count,
            "INS_LOG_BAT_LGIN": batch.interval * 1000.0,
            "INS_LOG_BAT_LGCT": batch.per_interval,
        }
    names = list(params)
    parm = _records("PARM", np.zeros(len(names)), Name=[n.encode() for n in names], Value=[params[n] for n in names])
    _, t_end = record.span
    parts = [parm, _loop_imu(ts, acc, gyr, sensor_rate, loop_rate, accel_filter, gyro_filter, t_end)]
    if raw_imu:
        sample_us = np.rint(ts * 1e6).astype(np.int64)
        parts.append(_records("ACC", ts, I=0, SampleUS=sample_us, AccX=acc[0], AccY=acc[1], AccZ=acc[2]))
        parts.append(_records("GYR", ts, I=0, SampleUS=sample_us, GyrX=gyr[0], GyrY=gyr[1], GyrZ=gyr[2]))
    clipped, captures = 0, list[_Capture]()
    if batch is not None:
        isb, clipped, captures = _batches(ts, acc, gyr, sensor_rate, batch)
        parts += isb
    parts += _flight_records(record)
    body = _assemble(parts)
    counts: dict[str, int] = {}
    for _, rows in parts:
        name = next(n for n, (typ, _, _) in _FORMATS.items() if typ == int(rows["_type"][0])) if rows.size else ""
        if name:
            counts[name] = counts.get(name, 0) + rows.size
    out = Path(path)
    with replacing(out, "the DataFlash log", TelemetryError) as handle:
        handle.write(_fmt_rows().tobytes())
        handle.write(body.tobytes())
    return DataflashSummary(out, counts, {k: float(v) for k, v in params.items()}, clipped, captures)


__all__ = ["MUL_ACCEL", "MUL_GYRO", "BatchSampler", "DataflashSummary", "sensor_signal", "write_dataflash"]
