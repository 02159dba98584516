"""MAVLink ``.tlog`` frames into streams: the clock, the wanted fields as logged, the streams in SI.

After the walk and the CRC (:mod:`gearmon.telemetry.tlog`), the frames of each message type are
read in one pass over the file per kind of read, span by span (each span's pages let go after it):
first the ``time_boot_ms`` [ms] of every clocked message (the clock: boot segments, the time of
unclocked messages, the duration), then only the fields asked for, packed. The streams keep those
fields as logged (int16 mG, ...) in a :class:`~gearmon.telemetry.logdata.Fields`, which converts each
to float64 SI (``MAVLINK_SI``) when read: the working set stays near the file's size.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.units import MS_TO_S, US_TO_S
from gearmon.telemetry.clock import _Clock
from gearmon.telemetry.logdata import _CAST, _HEADING, _SCALE, Fields, LogData, Stream, _absent, _text
from gearmon.telemetry.tlog import (
    _ARMED_FLAG,
    _AUTOPILOT_INVALID,
    _BOOT_USEC_LIMIT,
    _CLOCK_MESSAGES,
    _GCS_TYPE,
    MAVLINK_SI,
    _gather,
    _mav_defs,
    _MavDef,
    _tlog_frames,
    _tlog_warnings,
)
from gearmon.telemetry.walk import _groups, _indices, release, span_of

#: The frames of one message type: frame offsets [bytes], payload offsets [bytes], payload lengths [bytes].
_Unit = tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.uint8]]
#: One read of :func:`_gathered`: payload offsets [bytes], payload lengths [bytes], the message's
#: layout, the fields to keep (None: the 4 bytes at ``offset`` as ``<u4``) and that offset [bytes].
_Job = tuple[NDArray[np.int64], NDArray[np.uint8], np.dtype[Any], list[str] | None, int]


def _units(
    defs: Mapping[int, _MavDef],
    frames: NDArray[np.int64],
    header: NDArray[np.uint8],
    plen: NDArray[np.uint8],
    by_id: dict[int, NDArray[np.int64]],
    wanted_ids: set[int],
) -> tuple[dict[int, _Unit], NDArray[np.int64], dict[int, NDArray[np.int64]]]:
    """The frames to read per message type, the clock's frame offsets [bytes] in file order, and per
    clocked type the rank of its frames among them. The clock: the wanted messages with
    ``time_boot_ms`` and the usual clock carriers (else every timed one); the other timed messages'
    first and last frames (they bound the log's span)."""
    timed = {k for k in by_id if defs[k].time_offset is not None}
    clock_ids = {k for k in timed if k in wanted_ids or defs[k].name in _CLOCK_MESSAGES} or timed
    units: dict[int, _Unit] = {}
    picked: dict[int, NDArray[np.int64]] = {}
    clocked = np.zeros(frames.size, dtype=bool)
    for k, idx in by_id.items():
        if k not in wanted_ids and k not in clock_ids:
            if k not in timed:
                continue
            idx = idx[[0, -1]]
        offs = frames[idx]
        units[k] = (offs, offs + 8 + header[idx].astype(offs.dtype), plen[idx])
        if k in timed:
            clocked[idx] = True
            picked[k] = idx
    union = _indices(clocked)
    del clocked
    ranks = {k: np.searchsorted(union, idx).astype(union.dtype) for k, idx in picked.items()}
    return units, frames[union], ranks


def _gathered(data: Any, buf: NDArray[np.uint8], jobs: list[_Job]) -> list[NDArray[Any]]:
    """Per job its records' kept fields packed (or the ``<u4`` at its offset), each zero past the
    frame's payload (MAVLink 2 truncation), into arrays allocated once and filled span by span of
    the file in one pass, each span's pages let go after it (:func:`~gearmon.telemetry.walk.release`). [-]"""
    outs: list[NDArray[Any]] = []
    for pay, _, dtype, keep, _ in jobs:
        fields: Mapping[str, Any] = dtype.fields or {}
        kind = np.dtype("<u4") if keep is None else np.dtype([(f, fields[f][0]) for f in keep])
        outs.append(np.empty(pay.size, dtype=kind))
    span = span_of(len(data))
    edges = np.arange(0, len(data) + span, span, dtype=np.int64)
    cuts = [np.searchsorted(pay, edges) for pay, _, _, _, _ in jobs]
    for j in range(edges.size - 1):
        for (pay, pl, dtype, keep, offset), out, cut in zip(jobs, outs, cuts, strict=True):
            lo, hi = int(cut[j]), int(cut[j + 1])
            if hi <= lo:
                continue
            if keep is None:
                width = np.clip(pl[lo:hi].astype(np.int16) - offset, 0, 4)
                out[lo:hi] = _gather(buf, pay[lo:hi] + offset, width, 4).view("<u4").ravel()
            else:
                out[lo:hi] = _gather(buf, pay[lo:hi], pl[lo:hi], dtype.itemsize).view(dtype).ravel()[keep]
        release(data, int(edges[j]), int(edges[j + 1]))
    return outs


def _clock(
    data: Any, buf: NDArray[np.uint8], defs: Mapping[int, _MavDef], units: dict[int, _Unit], offsets: NDArray[np.int64],
    ranks: dict[int, NDArray[np.int64]],
) -> tuple[_Clock, dict[int, NDArray[np.uint32]]]:  # fmt: skip
    """The clock of the log's ``time_boot_ms`` [ms] and each clocked message type's ``time_boot_ms``. [-]"""
    ids = list(ranks)
    jobs: list[_Job] = [(units[k][1], units[k][2], defs[k].dtype, None, defs[k].time_offset or 0) for k in ids]
    stamps = dict(zip(ids, _gathered(data, buf, jobs), strict=True))
    del jobs
    times = np.empty(offsets.size)
    for k in ids:
        times[ranks.pop(k)] = stamps[k] * MS_TO_S  # each type's ranks let go once used
    return _Clock(offsets, times, ordered=True), stamps


def _keep(d: _MavDef, wanted: dict[str, tuple[str, ...]]) -> list[str]:
    """The fields of a wanted message read from its frames (in layout order): those asked for (all
    for NAMED_VALUE_FLOAT, whose streams may each ask for others), what HEARTBEAT's filter and
    ``armed`` need, a ``time_usec`` that may be its time; not ``time_boot_ms`` (the clock's pass reads it)."""
    asked = set(d.names) if d.name == "NAMED_VALUE_FLOAT" else set(wanted.get(d.name, ()) or d.names)
    if d.name == "HEARTBEAT":
        asked |= {"type", "autopilot", "base_mode"}
    if d.time_offset is None:
        asked.add("time_usec")
    return [f for f in d.names if f in asked and f != "time_boot_ms"]


def _mav_time(record: NDArray[Any] | None, stamps: NDArray[np.uint32] | None, filled: FloatArray | None) -> FloatArray:
    """Each message's own ``time_boot_ms`` [ms] or boot ``time_usec`` [us], else ``filled``, the
    clock's time (:meth:`_Clock.fill`). [s]"""
    if stamps is not None:
        return stamps.astype(np.float64) * MS_TO_S
    names = (record.dtype.names or ()) if record is not None else ()
    if record is not None and "time_usec" in names and record.size and int(record["time_usec"].max()) < _BOOT_USEC_LIMIT:
        return record["time_usec"].astype(np.float64) * US_TO_S
    assert filled is not None
    return filled


def _mav_groups(
    name: str, record: NDArray[Any] | None, keep: NDArray[np.bool_] | None, wanted: dict[str, tuple[str, ...]]
) -> list[tuple[str, NDArray[np.bool_] | None]]:
    """The streams of one message type with their rows (None: all): one per wanted ``NAMED_VALUE_FLOAT`` label, else one."""
    if name != "NAMED_VALUE_FLOAT" or record is None:
        return [(name, keep)]
    groups: list[tuple[str, NDArray[np.bool_] | None]] = []
    # the few distinct names decoded, not every record's (two raw names may read as one label)
    raw, which = np.unique(record["name"], return_inverse=True)
    labels = _text(raw)
    for label in sorted(set(labels.tolist())):
        stream_name = f"NAMED_VALUE_FLOAT:{label}"
        if "NAMED_VALUE_FLOAT" in wanted or stream_name in wanted:
            groups.append((stream_name, np.isin(which, np.flatnonzero(labels == label))))
    return groups


def _mav_field(fields: Fields, message: str, name: str, values: NDArray[Any]) -> None:
    """One MAVLink field kept as logged in ``fields``, with its SI conversion; arrays split into
    ``name[i]``, text decoded."""
    if values.dtype.kind == "S":
        fields.put(name, _text(values))
        return
    factor = MAVLINK_SI.get(message, {}).get(name, 1.0)
    if message == "GLOBAL_POSITION_INT" and name == "hdg":  # UINT16_MAX: unknown
        fields.put(name, values, _HEADING, factor)
    elif values.ndim == 2:
        for i in range(values.shape[1]):
            fields.put(f"{name}[{i}]", np.ascontiguousarray(values[:, i]), _SCALE, factor)
    else:
        fields.put(name, values, _SCALE, factor)


def _rows(values: NDArray[Any], mask: NDArray[np.bool_] | None) -> NDArray[Any]:
    return values if mask is None else values[mask]


def _message_streams(
    d: _MavDef, record: NDArray[Any] | None, stamps: NDArray[np.uint32] | None, t: FloatArray, seg: NDArray[np.int64],
    wanted: dict[str, tuple[str, ...]], explicit: bool, warnings: list[str],
) -> dict[str, Stream]:  # fmt: skip
    """The streams of one decoded message type in SI; a missing field asked for is added to ``warnings``."""
    keep = None
    if d.name == "HEARTBEAT" and record is not None:  # the vehicle's, not the ground station's
        keep = (record["type"] != _GCS_TYPE) & (record["autopilot"] != _AUTOPILOT_INVALID)
    streams: dict[str, Stream] = {}
    for stream_name, mask in _mav_groups(d.name, record, keep, wanted):
        fields_wanted = wanted.get(stream_name, wanted.get(d.name, ()))
        fields = Fields()
        for f in fields_wanted or d.names:
            if f not in d.names:
                if explicit:
                    warnings.append(f"{d.name} has no field {f!r}")
                continue
            if f == "time_boot_ms" and stamps is not None:  # read by the clock's pass
                _mav_field(fields, d.name, f, _rows(stamps, mask))
            elif record is not None:
                _mav_field(fields, d.name, f, _rows(record[f], mask))
        if d.name == "HEARTBEAT" and record is not None:
            fields.put("armed", (_rows(record["base_mode"], mask) & _ARMED_FLAG) != 0, _CAST)
        streams[stream_name] = Stream(_rows(t, mask), fields, _rows(seg, mask))
    return streams


def _read_tlog(path: Path, data: Any, wanted: dict[str, tuple[str, ...]], explicit: bool, start: int = 0) -> LogData:
    """A tlog's streams from its bytes or a map of the file (``docs/readers.md``)."""
    defs = _mav_defs()
    buf = np.frombuffer(data, dtype=np.uint8)
    frames, skips, truncated, checked = _tlog_frames(path, data, buf, defs, start)
    ok, known, msgid, header, plen = checked
    del checked
    warnings, bad = _tlog_warnings(skips, truncated, ok, known, msgid)
    by_name = {d.name: k for k, d in defs.items()}
    wanted_ids = {by_name[n.split(":", 1)[0]] for n in wanted if n.split(":", 1)[0] in by_name}
    by_id = _groups(msgid, ok)
    del ok, known, msgid
    units, clock_offsets, ranks = _units(defs, frames, header, plen, by_id, wanted_ids)
    del frames, header, plen, by_id  # per message type from here: the working set
    clock, stamps = _clock(data, buf, defs, units, clock_offsets, ranks)
    del clock_offsets, ranks
    ids = [k for k in units if k in wanted_ids]  # in message id order, as the streams are
    filled = {k: clock.fill(units[k][0]) for k in ids if defs[k].time_offset is None}
    duration, clock_warnings = clock.duration_and_warnings(in_place=True)
    clock.forget_times()  # the reboots' offsets are all the segments need
    keep = {k: _keep(defs[k], wanted) for k in ids}
    wide = [k for k in ids if keep[k]]
    jobs: list[_Job] = [(units[k][1], units[k][2], defs[k].dtype, keep[k], 0) for k in wide]
    records = dict(zip(wide, _gathered(data, buf, jobs), strict=True))
    del jobs
    streams: dict[str, Stream] = {}
    for k in ids:
        offsets = units.pop(k)[0]
        record, own = records.pop(k, None), stamps.pop(k, None)
        t = _mav_time(record, own, filled.pop(k, None))
        streams.update(_message_streams(defs[k], record, own, t, clock.segment(offsets), wanted, explicit, warnings))
    if explicit:

        def found(name: str) -> bool:
            return name in streams or (name == "NAMED_VALUE_FLOAT" and any(s.startswith(name) for s in streams))

        warnings += _absent(wanted, streams, "messages", found)
    return LogData(path, "tlog", duration, bad, warnings + clock_warnings, streams)
