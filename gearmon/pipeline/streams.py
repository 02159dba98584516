"""A log's streams cut to one boot segment, put in time order and onto the struts' sample grid.

The CG IMU of a segment (:class:`CgImu`, :func:`cg_imu`: vertical specific force up [m/s^2], roll
and pitch rates [rad/s]), an accelerometer stream named by a :class:`StreamSpec`
(:func:`gear_stream`: time [s], specific force up [m/s^2], rate [Hz]), the first of several
candidate streams with samples (height [m], vertical speed [m/s]), and the uniform grid the struts
are assessed on (:func:`on_grid`; record lengths a multiple of ``RECORD_STEP`` [s]).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.sim.airframe import Airframe
from gearmon.telemetry.logdata import field_rows
from gearmon.telemetry.readers import LogData, Stream
from gearmon.telemetry.records import StreamSpec

#: Records are shortened to a multiple of this (so that landings share calibrations). [s]
RECORD_STEP = 0.5
#: CG IMU streams in order of preference (field of the vertical specific force, body z down).
_TLOG_IMUS = ("HIGHRES_IMU", "SCALED_IMU", "SCALED_IMU2", "SCALED_IMU3")


def in_segment(stream: Stream, segment: int) -> tuple[FloatArray, dict[str, NDArray[Any]]]:
    """The records of one boot segment that have a finite time: (t [s], fields by name)."""
    m = (stream.segment == segment) & np.isfinite(stream.t)
    return stream.t[m], field_rows(stream.fields, m)  # only those rows converted to float64 SI


def _time_order(t: FloatArray) -> NDArray[np.intp]:
    """Indices that put samples in time order, keeping the first of repeated times."""
    order = np.argsort(t, kind="stable")
    keep = np.concatenate([[True], np.diff(t[order]) > 0])
    return order[keep]


def in_segment_all(stream: Stream, segment: int) -> tuple[FloatArray, dict[str, NDArray[Any]]]:
    """Like :func:`in_segment` but keeps records without a clock of their own yet (NaN time)."""
    m = stream.segment == segment
    return stream.t[m], field_rows(stream.fields, m)


@dataclass(frozen=True)
class CgImu:
    """The CG IMU of one segment: vertical specific force up [m/s^2], roll and pitch rates [rad/s].

    ``filter`` is the low-pass the accelerometer went through by the log's parameters ("" raw
    sensor samples, ``"INS_ACCEL_FILTER 20 Hz"``, ``"unknown"``), ``kind`` the stream's kind
    (:mod:`gearmon.telemetry.highrate`), ``rates`` where ``p``, ``q`` come from when not from the
    same stream. ``fast`` holds the segment's high-rate accelerometer streams (batch sampler, raw
    IMU, PX4 FIFO), fastest and unfiltered first, each with ``spans``: its runs of samples without
    a gap, (first, last) [s]; ``batches`` (batch sampler): per capture its first and last sample
    and when its last block was written [s].
    """

    name: str
    t: FloatArray
    f_up: FloatArray
    p: FloatArray | None
    q: FloatArray | None
    filter: str = "unknown"
    kind: str = ""
    rates: str = ""
    spans: tuple[tuple[float, float], ...] = ()
    batches: tuple[tuple[float, float, float], ...] = ()
    fast: tuple[CgImu, ...] = ()
    gyro_filter: str = "unknown"

    @property
    def rate(self) -> float:
        """Median sampling rate. [Hz]"""
        return 1.0 / float(np.median(np.diff(self.t)))

    @property
    def source(self) -> str:
        """What the stream is, for the JSON's ``imu_source``: name, kind, rate [Hz], filter, rates' source."""
        kind = f"{self.kind}, " if self.kind else ""
        filt = {"": "unfiltered", "unknown": "filter unknown"}.get(self.filter, f"through {self.filter}")
        rates = f"; rates from {self.rates}" if self.rates else ""
        return f"{self.name} ({kind}{self.rate:.0f} Hz, {filt}{rates})"

    def within(self, t0: float, t1: float) -> CgImu:
        """The samples from ``t0`` to ``t1`` [s] (one span of a high-rate stream)."""
        m = (self.t >= t0) & (self.t <= t1)
        return dataclasses.replace(
            self,
            t=self.t[m],
            f_up=self.f_up[m],
            p=None if self.p is None else self.p[m],
            q=None if self.q is None else self.q[m],
            spans=((t0, t1),),
        )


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
        t, f = in_segment(stream, segment)
        if t.size < 3:
            continue
        sel = _time_order(t)
        t = t[sel]
        p = f[gx][sel].astype(float) if gx in f else None
        q = f[gy][sel].astype(float) if gy in f else None
        imu = CgImu(name, t, -f[acc][sel].astype(float), p, q, stream.info.get("filter", "unknown"), stream.info.get("kind", ""))
        return dataclasses.replace(imu, fast=fast_imus(log, segment, imu), gyro_filter=stream.info.get("gyro_filter", "unknown"))
    return None


#: High-rate accelerometer streams by format, in order of preference: (accelerometer stream, its
#: vertical field (body z down), gyro stream of the same sensor, its roll and pitch fields). [-]
_FAST_IMUS: dict[str, list[tuple[str, str, str, str, str]]] = {
    "dataflash": [
        ("BAT_ACC[0]", "AccZ", "BAT_GYR[0]", "GyrX", "GyrY"),
        ("ACC[0]", "AccZ", "GYR[0]", "GyrX", "GyrY"),
        ("BAT_ACC_POST[0]", "AccZ", "BAT_GYR_POST[0]", "GyrX", "GyrY"),
    ],
    "ulog": [("sensor_accel_fifo", "z", "sensor_gyro_fifo", "x", "y")],
}
#: A high-rate stream's samples further apart than this many nominal periods start a new span. [-]
SPAN_BREAK = 1.5


def _spans(t: FloatArray, rate: float) -> tuple[tuple[float, float], ...]:
    """Runs of samples at most ``SPAN_BREAK`` periods apart: (first, last) [s]."""
    if t.size == 0:
        return ()
    cut = np.flatnonzero(np.diff(t) > SPAN_BREAK / rate)
    starts = np.concatenate([[0], cut + 1])
    ends = np.concatenate([cut, [t.size - 1]])
    return tuple((float(t[a]), float(t[b])) for a, b in zip(starts.tolist(), ends.tolist(), strict=True))


def _group_delay(filter_text: str) -> float:
    """The low-frequency group delay of the second-order Butterworth low-pass ``"NAME f Hz"``:
    ``sqrt(2) / (2 pi f)`` (11.3 ms at 20 Hz; its phase at 3 Hz is then right to 0.2 deg); 0 if none. [s]"""
    try:
        cutoff = float(filter_text.split()[-2])
    except (IndexError, ValueError):
        return 0.0
    return math.sqrt(2.0) / (2.0 * math.pi * cutoff) if cutoff > 0 else 0.0


def _rates_for(
    t: FloatArray, log: LogData, segment: int, gyro: str, gx: str, gy: str, base: CgImu
) -> tuple[FloatArray | None, FloatArray | None, str]:
    """Roll and pitch rates at ``t`` [rad/s]: from the same sensor's gyro stream where it has a sample
    within ``SPAN_BREAK`` periods, else from the CG IMU's (the batch sampler never captures both at
    once), read its filter's group delay later (:func:`_group_delay`: the transfer's rotation
    terms keep their phase)."""
    stream = log.streams.get(gyro)
    gyro_filter = str(log.streams[base.name].info.get("gyro_filter", "unknown")) if base.name in log.streams else "unknown"
    filt = {"": "", "unknown": ", gyro filter unknown"}.get(gyro_filter, f", {gyro_filter}")
    delay = _group_delay(gyro_filter)
    if delay:
        filt += f" advanced by its {delay * 1e3:.1f} ms group delay"
    if base.p is None or base.q is None:
        p = q = None
    else:
        p, q = np.interp(t + delay, base.t, base.p), np.interp(t + delay, base.t, base.q)
    source = f"{base.name}{filt}"
    if stream is not None and gx in stream.fields and gy in stream.fields:
        tg, fg = in_segment(stream, segment)
        if tg.size >= 2:
            sel = _time_order(tg)
            tg = tg[sel]
            period = 1.0 / float(np.median(np.diff(tg)))
            near = np.abs(tg[np.clip(np.searchsorted(tg, t), 0, tg.size - 1)] - t) <= SPAN_BREAK / period
            if not np.any(near) and p is not None and q is not None:
                return p, q, source
            if np.all(near) or p is None or q is None:
                return np.interp(t, tg, fg[gx][sel]), np.interp(t, tg, fg[gy][sel]), gyro
            p = np.where(near, np.interp(t, tg, fg[gx][sel]), p)
            q = np.where(near, np.interp(t, tg, fg[gy][sel]), q)
            source = f"{gyro} where it has samples, else {source}"
    return p, q, source


def fast_imus(log: LogData, segment: int, base: CgImu) -> tuple[CgImu, ...]:
    """The segment's high-rate accelerometer streams as CG IMUs (``_FAST_IMUS``), unfiltered first."""
    out = []
    for acc, field, gyro, gx, gy in _FAST_IMUS.get(log.format, []):
        stream = log.streams.get(acc)
        if stream is None or field not in stream.fields:
            continue
        t, f = in_segment(stream, segment)
        if t.size < 3:
            continue
        sel = _time_order(t)
        t = t[sel]
        rate = float(stream.info.get("rate") or 1.0 / float(np.median(np.diff(t))))
        p, q, rates = _rates_for(t, log, segment, gyro, gx, gy, base)
        batches = tuple((float(a), float(b), float(c)) for a, b, c in stream.info.get("batch_times", ()))
        imu = CgImu(acc, t, -f[field][sel].astype(float), p, q, str(stream.info.get("filter", "unknown")),
                    str(stream.info.get("kind", "")), rates, _spans(t, rate), batches)  # fmt: skip
        out.append(imu)
    out.sort(key=lambda imu: (imu.filter != "", -imu.rate))
    return tuple(out)


def first_stream(log: LogData, segment: int, choices: list[tuple[str, str, float]]) -> tuple[str, FloatArray, FloatArray] | None:
    """The first of ``choices`` (stream, field, sign to up) with two finite samples in the segment:
    ("stream.field", t, signed values) in time order, None without one. [s], [field's SI unit]"""
    for name, key, sign in choices:
        stream = log.streams.get(name)
        if stream is None or key not in stream.fields:
            continue
        t, f = in_segment(stream, segment)
        ok = np.isfinite(f[key])
        if np.count_nonzero(ok) < 2:
            continue
        t, v = t[ok], sign * f[key][ok].astype(float)
        order = np.argsort(t, kind="stable")
        return f"{name}.{key}", t[order], v[order]
    return None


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
    t, f = in_segment(stream, segment)
    if t.size < 3:
        return None
    sel = _time_order(t)
    t, v = t[sel], f[key][sel].astype(float)
    rate = 1.0 / float(np.median(np.diff(t)))
    return t, -v, rate


__all__ = [
    "RECORD_STEP",
    "SPAN_BREAK",
    "CgImu",
    "cg_imu",
    "fast_imus",
    "first_stream",
    "gear_stream",
    "in_segment",
    "in_segment_all",
    "on_grid",
]
