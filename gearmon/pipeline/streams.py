"""A log's streams cut to one boot segment, put in time order and onto the struts' sample grid.

The CG IMU of a segment (:class:`CgImu`, :func:`cg_imu`: vertical specific force up [m/s^2], roll
and pitch rates [rad/s]), an accelerometer stream named by a :class:`StreamSpec`
(:func:`gear_stream`: time [s], specific force up [m/s^2], rate [Hz]), the first of several
candidate streams with samples (height [m], vertical speed [m/s]), and the uniform grid the struts
are assessed on (:func:`on_grid`; record lengths a multiple of ``RECORD_STEP`` [s]).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.sim.airframe import Airframe
from gearmon.telemetry.readers import LogData, Stream
from gearmon.telemetry.records import StreamSpec

#: Records are shortened to a multiple of this (so that landings share calibrations). [s]
RECORD_STEP = 0.5
#: CG IMU streams in order of preference (field of the vertical specific force, body z down).
_TLOG_IMUS = ("HIGHRES_IMU", "SCALED_IMU", "SCALED_IMU2", "SCALED_IMU3")


def in_segment(stream: Stream, segment: int) -> tuple[FloatArray, dict[str, NDArray[Any]]]:
    """The records of one boot segment that have a finite time: (t [s], fields by name)."""
    m = (stream.segment == segment) & np.isfinite(stream.t)
    return stream.t[m], {k: v[m] for k, v in stream.fields.items()}


def _time_order(t: FloatArray) -> NDArray[np.intp]:
    """Indices that put samples in time order, keeping the first of repeated times."""
    order = np.argsort(t, kind="stable")
    keep = np.concatenate([[True], np.diff(t[order]) > 0])
    return order[keep]


def in_segment_all(stream: Stream, segment: int) -> tuple[FloatArray, dict[str, NDArray[Any]]]:
    """Like :func:`in_segment` but keeps records without a clock of their own yet (NaN time)."""
    m = stream.segment == segment
    return stream.t[m], {k: v[m] for k, v in stream.fields.items()}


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
        t, f = in_segment(stream, segment)
        if t.size < 3:
            continue
        sel = _time_order(t)
        t = t[sel]
        p = f[gx][sel].astype(float) if gx in f else None
        q = f[gy][sel].astype(float) if gy in f else None
        return CgImu(name, t, -f[acc][sel].astype(float), p, q)
    return None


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


__all__ = ["RECORD_STEP", "CgImu", "cg_imu", "first_stream", "gear_stream", "in_segment", "in_segment_all", "on_grid"]
