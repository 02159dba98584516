"""ArduPilot DataFlash logs (``.bin``): records of the types their FMT records define.

Every ``0xA3 0x95`` is a candidate record; the FMT records give each type its length [bytes] and
numpy layout, the byte walk (:mod:`gearmon.telemetry.walk`) follows the records, and each wanted
type is decoded at once. ``TimeUS`` [us] or ``TimeMS`` [ms] become seconds; the format characters'
own scales (``c``, ``C``, ``e``, ``E`` times 0.01, ``L`` times 1e-7) and ``_DATAFLASH_SI`` (degrees
to radians, cm/s to m/s) give SI. Also the DataFlash half of format detection (``_df_run``).
"""

from __future__ import annotations

import dataclasses
import mmap
import struct
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import TelemetryError
from gearmon.core.units import CMPS_TO_MPS, DEG_TO_RAD, MS_TO_S, US_TO_S
from gearmon.telemetry import highrate
from gearmon.telemetry.clock import _Clock
from gearmon.telemetry.logdata import _CAST, _SCALE, SYNC_RUN, Fields, LogData, Stream, _absent, _text
from gearmon.telemetry.walk import _groups, _links, _offset_kind, _pairs, _skips_warning, _walk_chain, release, span_of

#: DataFlash record types read by default (``IMU``, ``ACC`` and ``GYR`` take in every instance; the
#: batch sampler's ``ISBH``/``ISBD`` and the raw ``ACC``/``GYR`` become high-rate IMU streams,
#: :mod:`gearmon.telemetry.highrate`; ``PARM`` gives :attr:`LogData.parameters`).
DATAFLASH_DEFAULTS: dict[str, tuple[str, ...]] = {
    "IMU": ("AccX", "AccY", "AccZ", "GyrX", "GyrY", "GyrZ"),
    "ACC": ("SampleUS", "AccX", "AccY", "AccZ"),
    "GYR": ("SampleUS", "GyrX", "GyrY", "GyrZ"),
    "ISBH": ("N", "type", "instance", "mul", "smp_cnt", "SampleUS", "smp_rate"),
    "ISBD": ("N", "seqno", "x", "y", "z"),
    "PARM": ("Name", "Value"),
    "ATT": ("Roll", "Pitch", "Yaw"),
    "BARO": ("Alt", "CRt"),
    "CTUN": ("Alt", "BAlt", "BarAlt", "CRt", "CRate"),
    "GPS": ("Lat", "Lng", "Alt", "Spd", "VZ", "GWk", "GMS", "Week", "TimeMS"),
    "VIBE": ("VibeX", "VibeY", "VibeZ", "Clip0", "Clip1", "Clip2"),
    "EV": ("Id",),
    "MODE": ("Mode", "ModeNum"),
    "MSG": ("Message",),
}

#: DataFlash fields converted to SI after the format character's own scale (``c``, ``C``, ``e``,
#: ``E`` times 0.01, ``L`` times 1e-7): degrees to radians, centimetres per second to m/s.
_DATAFLASH_SI: dict[str, dict[str, float]] = {
    "ATT": {k: DEG_TO_RAD for k in ("Roll", "Pitch", "Yaw", "DesRoll", "DesPitch", "DesYaw", "ErrRP", "ErrYaw")},
    "CTUN": {k: CMPS_TO_MPS for k in ("CRt", "DCRt", "CRate", "DCRate")},
}

_DF_HEAD = b"\xa3\x95"
_DF_FMT_TYPE = 128
_DF_FMT_LENGTH = 89
_DF_TYPES: dict[str, Any] = {
    "a": ("<i2", (32,)),
    "b": "i1",
    "B": "u1",
    "h": "<i2",
    "H": "<u2",
    "i": "<i4",
    "I": "<u4",
    "f": "<f4",
    "d": "<f8",
    "n": "S4",
    "N": "S16",
    "Z": "S64",
    "c": "<i2",
    "C": "<u2",
    "e": "<i4",
    "E": "<u4",
    "L": "<i4",
    "M": "u1",
    "q": "<i8",
    "Q": "<u8",
}
_DF_SCALE = {"c": 0.01, "C": 0.01, "e": 0.01, "E": 0.01, "L": 1e-7}
#: Old instance names: record name -> (stream base, instance).
_DF_INSTANCES = {
    "IMU2": ("IMU", 1),
    "IMU3": ("IMU", 2),
    "ACC1": ("ACC", 0),
    "ACC2": ("ACC", 1),
    "ACC3": ("ACC", 2),
    "GYR1": ("GYR", 0),
    "GYR2": ("GYR", 1),
    "GYR3": ("GYR", 2),
}
#: Record types whose time always feeds the clock (with every wanted type that has one).
_DF_CLOCK = ("IMU", "ATT", "BARO", "CTUN")
#: Streams always named with their instance, ``IMU[0]``.
_DF_MULTI = ("IMU", "ACC", "GYR")
#: Streams whose records' byte offsets [bytes] are kept in ``Stream.info["offsets"]`` (the batch
#: sampler's blocks find their header by file order).
_DF_OFFSETS = ("ISBH", "ISBD")


@dataclass(frozen=True)
class _DfFormat:
    name: str
    length: int
    formats: str
    columns: tuple[str, ...]
    dtype: np.dtype[Any]


def _df_format(body: bytes) -> _DfFormat | None:
    """A FMT record's payload (Type, Length, Name, Format, Columns) as a numpy layout, None if invalid."""
    try:
        _, length, name_b, fmt_b, cols_b = struct.unpack("<BB4s16s64s", body)
        name = name_b.split(b"\0", 1)[0].decode("ascii")
        fmt = fmt_b.split(b"\0", 1)[0].decode("ascii")
        cols = tuple(cols_b.split(b"\0", 1)[0].decode("ascii").split(","))
    except (struct.error, UnicodeDecodeError):
        return None
    if not name or len(cols) != len(fmt) or any(c not in _DF_TYPES for c in fmt) or len(set(cols)) != len(cols):
        return None
    dtype = np.dtype([(c, _DF_TYPES[f]) for c, f in zip(cols, fmt)])
    if dtype.itemsize + 3 != length:
        return None
    return _DfFormat(name, length, fmt, cols, dtype)


def _df_time_column(fmt: _DfFormat) -> str | None:
    """The column holding time since boot: TimeUS, or TimeMS except in old GPS records (GPS time of week)."""
    if "TimeUS" in fmt.columns:
        return "TimeUS"
    if "TimeMS" in fmt.columns and not fmt.name.startswith("GPS"):
        return "TimeMS"
    return None


def _df_column(buf: NDArray[np.uint8], offs: NDArray[np.int64], fmt: _DfFormat, column: str) -> NDArray[Any]:
    """One numeric column of the records at ``offs``, without decoding the rest."""
    kind, offset = fmt.dtype.fields[column][:2] if fmt.dtype.fields else (np.dtype("u1"), 0)
    return _rows(buf, offs + 3 + offset, kind.itemsize).view(kind).ravel()


def _rows(buf: NDArray[np.uint8], starts: NDArray[np.int64], width: int) -> NDArray[np.uint8]:
    """The ``width`` bytes at each of ``starts`` as one (n, width) array: rows of a sliding-window view
    of the file, so that no index array of n x width offsets (8 bytes per byte) is built."""
    if starts.size == 0:
        return np.zeros((0, width), dtype=np.uint8)
    return np.lib.stride_tricks.sliding_window_view(buf, width)[starts]


#: A mapped log is scanned and decoded by spans of this many bytes, each span's pages let go after
#: it (``walk.release``): the file's bytes never all resident at once. [bytes]
_DF_SPAN: int | None = None


def _df_span(n: int) -> int:
    """The span of a file of ``n`` bytes: ``_DF_SPAN`` if set, else :func:`~gearmon.telemetry.walk.span_of`
    (a sixteenth of the file within 512 KiB and 8 MiB: a small log is not all resident either). [bytes]"""
    return _DF_SPAN or span_of(n)


def _heads_and_types(data: Any, buf: NDArray[np.uint8]) -> tuple[NDArray[np.int64], NDArray[np.uint8]]:
    """Every ``0xA3 0x95`` candidate's offset [bytes] and the type byte after it, span by span (each
    span's pages let go after it). [-]"""
    n = buf.size
    heads, types = [], []
    span = _df_span(n)
    for at in range(0, max(n - 2, 0), span):
        end = min(at + span, n - 2)
        h = _pairs(buf[at : end + 1], 0xA3, 0x95, end - at).astype(_offset_kind(n)) + at
        heads.append(h)
        types.append(buf[h + 2])
        release(data, at, end)
    if not heads:
        return np.zeros(0, dtype=_offset_kind(n)), np.zeros(0, dtype=np.uint8)
    return np.concatenate(heads), np.concatenate(types)


def _walk_dataflash(
    data: bytes | mmap.mmap, start: int = 0
) -> tuple[dict[int, NDArray[np.int64]], dict[int, _DfFormat], list[tuple[int, int]], int, bool]:
    """Offsets of the records of each type, their formats, skipped runs, unknown records, truncation.

    Every ``0xA3 0x95`` is a candidate record; the FMT candidates give each type its length (the
    first valid definition wins); a candidate links to the one where it ends. The log is the chain
    of links from the first byte; where it breaks, the walk resumes on the next candidate of a
    known type that links on (or ends the file).
    """
    buf = np.frombuffer(data, dtype=np.uint8)
    n = buf.size
    heads, types = _heads_and_types(data, buf)
    formats: dict[int, _DfFormat] = {}
    for h in heads[(types == _DF_FMT_TYPE) & (heads + _DF_FMT_LENGTH <= n)].tolist():
        fmt = _df_format(data[h + 3 : h + _DF_FMT_LENGTH])
        if fmt is not None and data[h + 3] not in formats:
            formats[data[h + 3]] = fmt
    length_of = np.zeros(256, dtype=heads.dtype)
    length_of[_DF_FMT_TYPE] = _DF_FMT_LENGTH
    for t, fmt in formats.items():
        if t != _DF_FMT_TYPE:
            length_of[t] = fmt.length
    length = length_of[types]
    ends = heads + length
    nxt = _links(heads, ends)
    nxt[length == 0] = -1  # a type no FMT defines links nowhere
    resumable = (length > 0) & ((nxt >= 0) | (ends >= n))
    m = heads.size

    def cut_short(pos: int) -> bool:
        rest, tail = n - pos, data[pos : pos + 3]  # not the whole tail: a copy of the rest of the file
        return (rest < 3 and _DF_HEAD.startswith(tail)) or (tail[:2] == _DF_HEAD and rest >= 3 and length_of[tail[2]] > rest)

    chain, skips, truncated = _walk_chain(heads, ends, nxt, resumable, n, cut_short, start, drop_unlinked=True)
    del ends, nxt, resumable  # the walk's arrays: freed before the records are grouped (the working set)
    taken = np.zeros(m, dtype=bool)
    taken[chain] = True
    del chain
    # heads of types no FMT defines, inside the skipped runs (elsewhere they are payload bytes)
    unknown = 0
    if skips:
        unknown_heads = heads[length == 0]
        for at, count in skips:
            unknown += int(np.searchsorted(unknown_heads, at + count) - np.searchsorted(unknown_heads, at))
    del length
    offsets = {t: heads[idx] for t, idx in _groups(types, taken).items()}
    release(data, 0, n)  # FMT records and the walk's checks touched a few pages
    return offsets, formats, skips, unknown, truncated


#: One decoded record type: stream base name, instance, format, record offsets [bytes], records.
_Decoded = tuple[str, int, _DfFormat, NDArray[np.int64], NDArray[Any]]
#: Part of a stream: record offsets [bytes], times [s] and fields by name (as logged, read in SI).
_Piece = tuple[NDArray[np.int64], FloatArray, Fields]


def _df_tick(time_col: str | None) -> float:
    """Seconds per unit of a time column: ``TimeUS`` counts microseconds, ``TimeMS`` milliseconds. [s]"""
    return US_TO_S if time_col == "TimeUS" else MS_TO_S


def _df_decode(
    data: Any,
    buf: NDArray[np.uint8],
    offsets: dict[int, NDArray[np.int64]],
    formats: dict[int, _DfFormat],
    wanted: dict[str, tuple[str, ...]],
) -> tuple[list[_Decoded], _Clock]:
    """The wanted record types decoded, and the clock of the log's ``TimeUS`` [us] or ``TimeMS`` [ms]."""
    clock_off: list[NDArray[np.int64]] = []
    clock_t: list[FloatArray] = []
    # the clock: every wanted record type with a time, and the usual carriers (else every timed type)
    timed = {t for t in offsets if t in formats and t != _DF_FMT_TYPE and _df_time_column(formats[t])}
    clock_types = {t for t in timed if formats[t].name in wanted or _DF_INSTANCES.get(formats[t].name, ("",))[0] in wanted} | {
        t for t in timed if formats[t].name in _DF_CLOCK
    } or timed
    jobs: list[tuple[NDArray[np.int64], _DfFormat, list[str] | str | None]] = []  # records' kept columns or one column
    kept: list[tuple[str, int, _DfFormat, NDArray[np.int64], str | None]] = []
    for typ, offs in offsets.items():
        fmt = formats.get(typ)
        if fmt is None or typ == _DF_FMT_TYPE:
            continue
        base, instance = _DF_INSTANCES.get(fmt.name, (fmt.name, 0))
        if base not in wanted and fmt.name not in wanted:
            base = ""
        time_col = _df_time_column(fmt)
        if not base and typ not in clock_types:
            if time_col:  # its first and last records only: they bound the log's span
                ends = offs[[0, -1]]
                clock_off.append(ends)
                clock_t.append(_df_column(buf, ends, fmt, time_col) * _df_tick(time_col))
            continue
        jobs.append((offs, fmt, _df_keep(fmt, base, wanted) if base else time_col))
        kept.append((base, instance, fmt, offs, time_col))
    decoded: list[_Decoded] = []
    for (base, instance, fmt, offs, time_col), got in zip(kept, _gathered(data, buf, jobs)):
        if base:
            decoded.append((base, instance, fmt, offs, got))
            times = got[time_col] if time_col else None
        else:
            times = got
        if times is not None:
            clock_off.append(offs)
            clock_t.append(times.astype(np.float64) * _df_tick(time_col))
    return decoded, _merged_clock(clock_off, clock_t)


#: Clocks of at least this many entries are merged by searches (:func:`_merged_clock`), smaller ones
#: by one argsort (same entries, same order). [-]
_MERGE_FROM = 1 << 18


def _merged_clock(offsets: list[NDArray[np.int64]], times: list[FloatArray]) -> _Clock:
    """The clock of the timed records, given per record type (offsets [bytes] in file order, times
    [s]): the offsets sorted in place and each type's times put at its records' places, no
    argsort of every entry (the working set). A type read for its span alone (its first and last
    record) may give one record twice: both entries kept, as a concatenation would."""
    if not offsets:
        return _Clock(np.zeros(0, dtype=np.int64), np.zeros(0))
    if sum(o.size for o in offsets) < _MERGE_FROM:  # a small log: one argsort is faster than a search per type
        return _Clock(np.concatenate(offsets), np.concatenate(times))
    union = np.concatenate(offsets)
    union.sort(kind="stable")
    merged = np.empty(union.size)
    for offs, t in zip(offsets, times, strict=True):
        merged[np.searchsorted(union, offs, side="left")] = t
        merged[np.searchsorted(union, offs, side="right") - 1] = t  # the same places, but for a record given twice
    return _Clock(union, merged, ordered=True)


def _packed(fmt: _DfFormat, col: list[str] | str | None) -> np.dtype[Any]:
    """The layout of a job's output: the columns kept, packed (all: None), or one column's type."""
    if isinstance(col, str):
        return fmt.dtype[col]
    fields: Mapping[str, Any] = fmt.dtype.fields or {}
    return fmt.dtype if col is None else np.dtype([(c, fields[c][0]) for c in col])


def _df_keep(fmt: _DfFormat, key: str, wanted: dict[str, tuple[str, ...]]) -> list[str]:
    """The columns of a wanted record type read from the file: those asked for (all if none), its
    time and its instance ``I``, in layout order (the rest is never copied out of the file). [-]"""
    asked = set(wanted.get(key if key in wanted else fmt.name, ()) or fmt.columns) | {_df_time_column(fmt), "I"}
    return [c for c in fmt.columns if c in asked]


def _gathered(
    data: Any, buf: NDArray[np.uint8], jobs: list[tuple[NDArray[np.int64], _DfFormat, list[str] | str | None]]
) -> list[NDArray[Any]]:
    """Per job ``(offsets, format, columns)`` the records at ``offsets``, their columns kept
    (a list: packed) or that one column of them (a name), into arrays allocated once and filled
    span by span of the file in one pass, each span's pages let go after it (``walk.release``). [-]"""
    outs = [np.empty(offs.size, dtype=_packed(fmt, col)) for offs, fmt, col in jobs]
    span = _df_span(buf.size)
    bounds = np.arange(0, buf.size + span, span)
    cuts = [np.searchsorted(offs, bounds) for offs, _, _ in jobs]
    for j, at in enumerate(bounds[:-1].tolist()):
        for (offs, fmt, col), out, cut in zip(jobs, outs, cuts):
            lo, hi = int(cut[j]), int(cut[j + 1])
            if hi > lo and isinstance(col, list) and not col:
                continue  # none of the wanted columns is in this format (a damaged FMT's names): nothing to copy
            if hi > lo and not isinstance(col, str):
                records = _rows(buf, offs[lo:hi] + 3, fmt.length - 3).view(fmt.dtype).ravel()
                out[lo:hi] = records if col is None else records[col]
            elif hi > lo and isinstance(col, str):
                out[lo:hi] = _df_column(buf, offs[lo:hi], fmt, col)
        release(data, at, at + span)
    return outs


def _df_fields(record: NDArray[Any], fmt: _DfFormat, key: str, wanted: dict[str, tuple[str, ...]]) -> Fields:
    """The wanted columns of the records of one type, each copied as logged with its conversion to
    SI (format scale, then ``_DATAFLASH_SI``; read as float64 from the :class:`Fields`); text decoded."""
    fields_wanted = wanted.get(key, ())
    fields = Fields()
    for col in fields_wanted or fmt.columns:
        if col not in fmt.columns:
            continue
        char = fmt.formats[fmt.columns.index(col)]
        values = record[col]
        if values.dtype.kind == "S":
            fields.put(col, _text(values))
        elif values.ndim == 2:
            fields.put(col, np.ascontiguousarray(values), _CAST)
        else:
            factor = _DF_SCALE.get(char, 1.0) * _DATAFLASH_SI.get(key, {}).get(col, 1.0)
            fields.put(col, np.ascontiguousarray(values), _SCALE, factor)
    return fields


def _df_pieces(decoded: list[_Decoded], clock: _Clock, wanted: dict[str, tuple[str, ...]]) -> dict[str, list[_Piece]]:
    """The decoded records by stream name (``IMU[0]``, ``ATT``), one piece per record type or
    instance; ``decoded`` is emptied as its types are made into pieces."""
    pieces: dict[str, list[_Piece]] = {}
    while decoded:  # each type's records let go once its pieces are made (the working set)
        base, instance, fmt, offs, record = decoded.pop(0)
        time_col = _df_time_column(fmt)
        if time_col:
            t = record[time_col].astype(np.float64) * _df_tick(time_col)
        else:
            t = clock.fill(offs)
        key = base if base in wanted else fmt.name
        fields = _df_fields(record, fmt, key, wanted)
        if "I" in fmt.columns and fmt.name == base:
            inst = record["I"].astype(np.int64)
            for i in np.unique(inst).tolist():
                m = inst == i
                pieces.setdefault(f"{key}[{i}]", []).append((offs[m], t[m], fields.subset(m)))
        else:
            name = f"{key}[{instance}]" if key in _DF_MULTI else key
            pieces.setdefault(name, []).append((offs, t, fields))
    return pieces


def _df_streams(pieces: dict[str, list[_Piece]], clock: _Clock) -> dict[str, Stream]:
    """Each stream's pieces merged in file order, keeping the fields every piece has."""
    streams: dict[str, Stream] = {}
    for name, parts in pieces.items():
        if len(parts) == 1:  # one record type: already in file order, no copy
            offs, t, fields = parts[0]
        else:
            offs = np.concatenate([p[0] for p in parts])
            order = np.argsort(offs, kind="stable")
            offs, t = offs[order], np.concatenate([p[1] for p in parts])[order]
            keys = [k for k in parts[0][2] if all(k in p[2] for p in parts)]
            fields = Fields.concat([p[2] for p in parts], order, keys)
        info = {"offsets": offs} if name in _DF_OFFSETS else {}
        streams[name] = Stream(t, fields, clock.segment(offs), info)
    return streams


def _df_highrate(streams: dict[str, Stream]) -> tuple[dict[str, float], list[str]]:
    """The high-rate IMU streams put in place (:mod:`gearmon.telemetry.highrate`): ISBH/ISBD become
    ``BAT_ACC[i]``/``BAT_GYR[i]``, raw ``ACC[i]``/``GYR[i]`` go on their ``SampleUS``, ``IMU[i]``
    learns its filter; returns the log's parameters (PARM) and the warnings."""
    params = highrate.parameters(streams.pop("PARM", None))
    warnings: list[str] = []
    isbh, isbd = streams.pop("ISBH", None), streams.pop("ISBD", None)
    if isbh is not None and isbd is not None:
        batches, warnings = highrate.batch_streams(isbh, isbd, params)
        streams.update(batches)
    elif isbh is not None or isbd is not None:
        warnings.append("ISBH headers without ISBD blocks (or blocks without headers): no batch sampler stream")
    for name, stream in list(streams.items()):
        if name.startswith(("ACC[", "GYR[")):
            streams[name] = highrate.raw_imu_stream(stream)
        elif name.startswith("IMU["):
            streams[name] = dataclasses.replace(stream, info=highrate.loop_imu_info(params))
    return params, warnings


def _read_dataflash(
    path: Path, data: bytes | mmap.mmap, wanted: dict[str, tuple[str, ...]], explicit: bool, start: int = 0
) -> LogData:
    offsets, formats, skips, unknown, truncated = _walk_dataflash(data, start)
    buf = np.frombuffer(data, dtype=np.uint8)
    warnings = _skips_warning(skips, "DataFlash records")
    if truncated:
        warnings.append("the last record is cut short (truncated file): dropped")
    if unknown:
        warnings.append(f"{unknown} records of a type with no FMT skipped")
    if _DF_FMT_TYPE not in offsets:
        raise TelemetryError(f"{path} holds no DataFlash FMT record: not a readable DataFlash log")
    decoded, clock = _df_decode(data, buf, offsets, formats, wanted)
    del offsets  # the offsets of the types not read (the working set)
    pieces = _df_pieces(decoded, clock, wanted)
    duration, clock_warnings = clock.duration_and_warnings(in_place=True)
    clock.forget_times()  # the reboots' offsets are all the streams' segments need
    streams = _df_streams(pieces, clock)
    del pieces
    params, highrate_warnings = _df_highrate(streams)
    warnings += highrate_warnings
    if explicit:
        warnings += _absent(wanted, streams, "records")
    bad = len(skips)
    return LogData(path, "dataflash", duration, bad, warnings + clock_warnings, streams, params)


def _df_lengths(window: bytes) -> dict[int, int]:
    """Record length by type from the valid FMT records in ``window`` (the first definition wins). [bytes]"""
    buf = np.frombuffer(window, dtype=np.uint8)
    lengths = {_DF_FMT_TYPE: _DF_FMT_LENGTH}
    if buf.size < _DF_FMT_LENGTH:
        return lengths
    heads = np.flatnonzero((buf[:-2] == 0xA3) & (buf[1:-1] == 0x95) & (buf[2:] == _DF_FMT_TYPE))
    for h in heads[heads + _DF_FMT_LENGTH <= buf.size].tolist():
        fmt = _df_format(window[h + 3 : h + _DF_FMT_LENGTH])
        if fmt is not None:
            lengths.setdefault(window[h + 3], fmt.length)
    return lengths


def _df_run(data: bytes, at: int, lengths: Mapping[int, int]) -> bool:
    """Whether ``SYNC_RUN`` consecutive DataFlash records start at ``at``, each of a type defined by
    ``lengths`` or by a valid FMT record met before it in the run (a log starts with its FMTs)."""
    n = len(data)
    known = dict(lengths)
    known[_DF_FMT_TYPE] = _DF_FMT_LENGTH
    pos, count = at, 0
    while count < SYNC_RUN:
        if n - pos < 3:
            return count > 0 and _DF_HEAD.startswith(data[pos:])  # the file ends, maybe in a record
        if data[pos : pos + 2] != _DF_HEAD or data[pos + 2] not in known:
            return False
        if data[pos + 2] == _DF_FMT_TYPE and pos + _DF_FMT_LENGTH <= n:
            fmt = _df_format(data[pos + 3 : pos + _DF_FMT_LENGTH])  # None: old logs' own FMT of FMT, no columns
            if fmt is not None:
                known.setdefault(data[pos + 3], fmt.length)
        pos += known[data[pos + 2]]
        count += 1
        if pos > n:
            return count > 1  # the last record is cut short (a truncated file) after a complete one
    return True
