"""High-rate IMU streams from a log's raw records, with exact sample times [s] and the filter they went through.

* ArduPilot's batch sampler (``INS_LOG_BAT_*``): an ``ISBH`` header opens each batch (``N``, sensor
  ``type`` 0 accelerometer / 1 gyro, ``instance``, ``mul``, ``smp_cnt``, ``SampleUS`` [us],
  ``smp_rate`` [Hz]); ``ISBD`` blocks (``N``, ``seqno``, ``x``, ``y``, ``z``: int16[32]) follow. Sample
  ``i`` of block ``seqno`` was taken at ``SampleUS + (32 seqno + i) / smp_rate`` (not the block's
  ``TimeUS``, when it was written) and is worth ``raw / mul`` [m/s^2 or rad/s]. A block whose header
  is missing, whose seqno lies beyond ``smp_cnt`` or repeats one already read is dropped (counted
  in a warning); a missing seqno is a hole of 32 samples in the stream's times. Streams:
  ``BAT_ACC[i]`` (``AccX``, ``AccY``, ``AccZ``) and ``BAT_GYR[i]`` (``GyrX``, ``GyrY``, ``GyrZ``);
  with ``INS_LOG_BAT_OPT`` bit 2 (pre- and post-filter) the instances from ``INS_MAX_INSTANCES`` on
  are taken as the post-filter copies of instance ``i - 3``: ``BAT_ACC_POST[i]``, ``BAT_GYR_POST[i]``.
* ArduPilot's raw IMU (``LOG_BITMASK`` bit 19 IMU_RAW, later ``INS_RAW_LOG_OPT``): ``ACC[i]`` and
  ``GYR[i]`` records, one per sensor sample, timed by their own ``SampleUS`` [us].
* PX4's ``sensor_accel_fifo`` / ``sensor_gyro_fifo`` (``SDLOG_PROFILE`` high rate): ``samples``
  int16 values per axis ``x[0..31]`` ... times ``scale`` [m/s^2 or rad/s], ``dt`` [us] apart, the
  last at ``timestamp_sample`` [us]; flattened into one sample per row, fields ``x``, ``y``, ``z``.

Every stream's :attr:`~gearmon.telemetry.logdata.Stream.info` says what it is (``kind``), its
nominal ``rate`` [Hz] and the low-pass it went through from the log's parameters (``filter``: ""
for raw sensor samples, ``"INS_ACCEL_FILTER 20 Hz"``, or ``"unknown"`` without the parameter).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.units import US_TO_S
from gearmon.telemetry.logdata import Fields, Stream

#: Samples per ISBD block and per PX4 FIFO row. [-]
BLOCK = 32
#: ArduPilot's INS_MAX_INSTANCES: pre+post-filter batch logging numbers the post-filter copies from here. [-]
INS_MAX_INSTANCES = 3
#: INS_LOG_BAT_OPT bits: 1 sensor rate, 2 post-filter, 4 pre- and post-filter. [-]
BAT_OPT_POST = 2
BAT_OPT_PRE_POST = 4
#: ISBH sensor types. [-]
ISB_ACCEL, ISB_GYRO = 0, 1

KIND_BATCH = "batch sampler"
KIND_RAW = "raw IMU"
KIND_FIFO = "PX4 FIFO"
KIND_LOOP = "loop-rate IMU"


def _filter(params: Mapping[str, float], name: str) -> str:
    """The low-pass named by parameter ``name`` (``"INS_ACCEL_FILTER 20 Hz"``; "" if 0, off; "unknown" if absent)."""
    if name not in params:
        return "unknown"
    value = float(params[name])
    return f"{name} {value:g} Hz" if value > 0 else ""


def parameters(stream: Stream | None) -> dict[str, float]:
    """A DataFlash ``PARM`` stream (``Name``, ``Value``) as a dict, the last value of each name winning. [-]"""
    if stream is None or "Name" not in stream.fields or "Value" not in stream.fields:
        return {}
    return {str(k): float(v) for k, v in zip(stream.fields["Name"].tolist(), stream.fields["Value"].tolist(), strict=True)}


def _batch_headers(isbh: Stream, isbd: Stream) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
    """For each ISBD block, the index of its ISBH header (the last one before it in the file with
    its ``N``: ``info["offsets"]``, the records' byte offsets), and which blocks have one."""
    h_n = isbh.fields["N"].astype(np.int64)
    d_n = isbd.fields["N"].astype(np.int64)
    h_off = np.asarray(isbh.info["offsets"], dtype=np.int64)
    d_off = np.asarray(isbd.info["offsets"], dtype=np.int64)
    h_key = (h_n << 40) | h_off
    order = np.argsort(h_key, kind="stable")
    at = np.searchsorted(h_key[order], (d_n << 40) | d_off) - 1
    ok = at >= 0
    idx = order[np.maximum(at, 0)]
    ok &= h_n[idx] == d_n
    return idx, ok


def batch_streams(isbh: Stream, isbd: Stream, params: Mapping[str, float]) -> tuple[dict[str, Stream], list[str]]:
    """The batch sampler's ISBH/ISBD records as ``BAT_ACC[i]``, ``BAT_GYR[i]`` (and ``*_POST[i]``) streams, with warnings."""
    needed_h = {"N", "type", "instance", "mul", "smp_cnt", "SampleUS", "smp_rate"}
    needed_d = {"N", "seqno", "x", "y", "z"}
    if not needed_h <= set(isbh.fields) or not needed_d <= set(isbd.fields):
        return {}, ["ISBH/ISBD records lack the batch sampler's fields: not read"]
    warnings: list[str] = []
    idx, ok = _batch_headers(isbh, isbd)
    seqno = isbd.fields["seqno"].astype(np.int64)
    ok &= seqno * BLOCK < isbh.fields["smp_cnt"].astype(np.int64)[idx]
    ok &= (isbh.fields["mul"][idx] > 0) & (isbh.fields["smp_rate"][idx] > 0)
    # a block repeated (same header, same seqno) is read once
    key = idx * 65536 + seqno
    first = np.zeros(key.size, dtype=bool)
    _, where = np.unique(np.where(ok, key, -1 - np.arange(key.size)), return_index=True)
    first[where] = True
    ok &= first
    if np.count_nonzero(~ok):
        warnings.append(
            f"{np.count_nonzero(~ok)} ISBD blocks without a matching ISBH header (or beyond its count, or repeated): dropped"
        )
    option = int(params.get("INS_LOG_BAT_OPT", 0))
    out: dict[str, Stream] = {}
    h_type = isbh.fields["type"].astype(np.int64)
    h_inst = isbh.fields["instance"].astype(np.int64)
    for sensor, base, cols, filt in (
        (ISB_ACCEL, "BAT_ACC", ("AccX", "AccY", "AccZ"), "INS_ACCEL_FILTER"),
        (ISB_GYRO, "BAT_GYR", ("GyrX", "GyrY", "GyrZ"), "INS_GYRO_FILTER"),
    ):
        for inst in np.unique(h_inst[h_type == sensor]).tolist():
            m = ok & (h_type[idx] == sensor) & (h_inst[idx] == inst)
            if not np.any(m):
                continue
            post = (option & BAT_OPT_PRE_POST and inst >= INS_MAX_INSTANCES) or (
                option & BAT_OPT_POST and not option & BAT_OPT_PRE_POST
            )
            number = inst - INS_MAX_INSTANCES if option & BAT_OPT_PRE_POST and inst >= INS_MAX_INSTANCES else inst
            name = f"{base}_POST[{number}]" if post and option & BAT_OPT_PRE_POST else f"{base}[{number}]"
            out[name] = _one_batch_stream(isbh, isbd, idx[m], np.flatnonzero(m), cols, _filter(params, filt) if post else "")
    return out, warnings


def _one_batch_stream(
    isbh: Stream, isbd: Stream, heads: NDArray[np.int64], rows: NDArray[np.int64], cols: tuple[str, ...], filt: str
) -> Stream:
    """One sensor instance's blocks: every sample at its own time [s], ``raw / mul`` [SI], in time order."""
    rate = isbh.fields["smp_rate"].astype(np.float64)[heads]
    start = isbh.fields["SampleUS"].astype(np.float64)[heads] * US_TO_S
    seq = isbd.fields["seqno"].astype(np.float64)[rows]
    t = start[:, None] + (BLOCK * seq[:, None] + np.arange(BLOCK)) / rate[:, None]
    mul = isbh.fields["mul"].astype(np.float64)[heads][:, None]
    fields = {c: (isbd.fields[a][rows] / mul).ravel() for c, a in zip(cols, ("x", "y", "z"), strict=True)}
    fields["batch"] = np.repeat(isbh.fields["N"].astype(np.float64)[heads], BLOCK)
    nominal = float(np.median(rate)) if rate.size else float("nan")
    # per capture: its first and last sample, and when its last block was written (the flush's end) [s]
    written = isbd.t[rows]
    captures, where = np.unique(heads, return_inverse=True)
    first = np.full(captures.size, np.inf)
    last = np.full(captures.size, -np.inf)
    flushed = np.full(captures.size, -np.inf)
    np.minimum.at(first, where, t[:, 0])
    np.maximum.at(last, where, t[:, -1])
    np.maximum.at(flushed, where, np.where(np.isfinite(written), written, -np.inf))
    batch_times = sorted(zip(first.tolist(), last.tolist(), flushed.tolist(), strict=True))
    info = {"kind": KIND_BATCH, "rate": nominal, "filter": filt, "batch_times": batch_times}
    t = t.ravel()
    segment = np.repeat(isbd.segment[rows], BLOCK)
    order = np.lexsort((t, segment))
    return Stream(t[order], {k: v[order] for k, v in fields.items()}, segment[order], info)


def raw_imu_stream(stream: Stream) -> Stream:
    """An ArduPilot raw ``ACC[i]`` / ``GYR[i]`` stream on its own ``SampleUS`` [us] (unchanged without it)."""
    if "SampleUS" not in stream.fields:
        return stream
    t = stream.fields["SampleUS"].astype(np.float64) * US_TO_S
    fields = (
        stream.fields.subset(None, drop=("SampleUS",))
        if isinstance(stream.fields, Fields)
        else {k: v for k, v in stream.fields.items() if k != "SampleUS"}
    )
    info = {"kind": KIND_RAW, "rate": _median_rate(t), "filter": ""}
    return Stream(t, fields, stream.segment, info)


def loop_imu_info(params: Mapping[str, float]) -> dict[str, Any]:
    """What the ordinary ``IMU[i]`` stream went through: ``INS_ACCEL_FILTER`` and ``INS_GYRO_FILTER`` (``docs/readers.md``)."""
    return {"kind": KIND_LOOP, "filter": _filter(params, "INS_ACCEL_FILTER"), "gyro_filter": _filter(params, "INS_GYRO_FILTER")}


def _median_rate(t: NDArray[np.float64]) -> float:
    dt = np.diff(t)
    dt = dt[np.isfinite(dt) & (dt > 0)]
    return float(1.0 / np.median(dt)) if dt.size else float("nan")


def fifo_stream(data: Mapping[str, NDArray[Any]]) -> Stream | None:
    """A PX4 ``sensor_accel_fifo`` / ``sensor_gyro_fifo`` topic (pyulog's columns) flattened: one row per sample.

    Sample ``i`` of a row of ``samples`` was taken ``(samples - 1 - i) dt`` [us] before the row's
    ``timestamp_sample`` [us]; its value is ``x[i] * scale`` [m/s^2 or rad/s]. None if a column is missing.
    """
    keys = ["timestamp_sample", "dt", "scale", "samples"] + [f"{a}[{i}]" for a in "xyz" for i in range(BLOCK)]
    if any(k not in data for k in keys):
        return None
    count = np.asarray(data["samples"], dtype=np.int64)
    dt = np.asarray(data["dt"], dtype=np.float64) * US_TO_S
    last = np.asarray(data["timestamp_sample"], dtype=np.float64) * US_TO_S
    scale = np.asarray(data["scale"], dtype=np.float64)
    i = np.arange(BLOCK)
    valid = (i[None, :] < np.minimum(count, BLOCK)[:, None]) & (dt[:, None] > 0)
    t = last[:, None] - (count[:, None] - 1 - i[None, :]) * dt[:, None]
    fields = {}
    for axis in "xyz":
        raw = np.stack([np.asarray(data[f"{axis}[{k}]"], dtype=np.float64) for k in range(BLOCK)], axis=1)
        fields[axis] = (raw * scale[:, None])[valid]
    t = t[valid]
    order = np.argsort(t, kind="stable")
    info = {"kind": KIND_FIFO, "rate": _median_rate(t[order]), "filter": ""}
    return Stream(t[order], {k: v[order] for k, v in fields.items()}, np.zeros(t.size, dtype=np.int64), info)


def ulog_filter_info(params: Mapping[str, float]) -> dict[str, Any]:
    """What PX4's ``sensor_combined`` went through: ``IMU_ACCEL_CUTOFF`` and ``IMU_GYRO_CUTOFF``."""
    return {"kind": KIND_LOOP, "filter": _filter(params, "IMU_ACCEL_CUTOFF"), "gyro_filter": _filter(params, "IMU_GYRO_CUTOFF")}


__all__ = [
    "BLOCK",
    "INS_MAX_INSTANCES",
    "KIND_BATCH",
    "KIND_FIFO",
    "KIND_LOOP",
    "KIND_RAW",
    "batch_streams",
    "fifo_stream",
    "loop_imu_info",
    "parameters",
    "raw_imu_stream",
    "ulog_filter_info",
]
