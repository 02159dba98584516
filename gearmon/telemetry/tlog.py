"""MAVLink telemetry logs (``.tlog``): each frame after its 8-byte receive stamp [us], CRC-checked.

The frames are located by a byte walk (:mod:`gearmon.telemetry.walk`), checked with MAVLink's
CRC-16/MCRF4XX and decoded with numpy over all frames of a message type at once; pymavlink's
ardupilotmega dialect (imported lazily) gives the field layouts and CRC extras. Times from
``time_boot_ms`` [ms] or a boot ``time_usec`` [us] become seconds; ``MAVLINK_SI`` converts mG,
mrad/s, mm, cm/s and cdeg to SI and degE7 to degrees. Also the tlog half of format detection (``_tlog_run``).
"""

from __future__ import annotations

import re
import struct
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from gearmon.core.errors import TelemetryError
from gearmon.core.units import CDEG_TO_RAD, CMPS_TO_MPS, DEGE7_TO_DEG, MG_TO_MPS2, MM_TO_M, MRADPS_TO_RADPS
from gearmon.telemetry.logdata import SYNC_RUN
from gearmon.telemetry.walk import _links, _offset_kind, _scan, _skips_warning, _walk_chain, by_span, release

_IMU_FIELDS = ("xacc", "yacc", "zacc", "xgyro", "ygyro", "zgyro")

#: MAVLink messages read by default, each with the fields kept (empty: all).
MAVLINK_DEFAULTS: dict[str, tuple[str, ...]] = {
    "HEARTBEAT": ("type", "autopilot", "base_mode", "custom_mode", "system_status"),
    "ATTITUDE": ("roll", "pitch", "yaw", "rollspeed", "pitchspeed", "yawspeed"),
    "GLOBAL_POSITION_INT": ("lat", "lon", "alt", "relative_alt", "vx", "vy", "vz", "hdg"),
    "VFR_HUD": ("airspeed", "groundspeed", "alt", "climb"),
    "SCALED_IMU": _IMU_FIELDS,
    "SCALED_IMU2": _IMU_FIELDS,
    "SCALED_IMU3": _IMU_FIELDS,
    "RAW_IMU": _IMU_FIELDS,
    "HIGHRES_IMU": _IMU_FIELDS,
    "NAMED_VALUE_FLOAT": ("value",),
    "STATUSTEXT": ("severity", "text"),
    "EXTENDED_SYS_STATE": ("vtol_state", "landed_state"),
    "SYSTEM_TIME": ("time_unix_usec",),
}

#: MAVLink fields converted to SI: factor by (message, field). Angles, float fields and the raw
#: RAW_IMU counts are kept as sent.
MAVLINK_SI: dict[str, dict[str, float]] = {
    **{
        name: {"xacc": MG_TO_MPS2, "yacc": MG_TO_MPS2, "zacc": MG_TO_MPS2}
        | {"xgyro": MRADPS_TO_RADPS, "ygyro": MRADPS_TO_RADPS, "zgyro": MRADPS_TO_RADPS}
        for name in ("SCALED_IMU", "SCALED_IMU2", "SCALED_IMU3")
    },
    "GLOBAL_POSITION_INT": {
        "lat": DEGE7_TO_DEG,
        "lon": DEGE7_TO_DEG,
        "alt": MM_TO_M,
        "relative_alt": MM_TO_M,
        "vx": CMPS_TO_MPS,
        "vy": CMPS_TO_MPS,
        "vz": CMPS_TO_MPS,
        "hdg": CDEG_TO_RAD,
    },
}

_STRUCT_DTYPES = {
    "B": "u1",
    "b": "i1",
    "H": "<u2",
    "h": "<i2",
    "I": "<u4",
    "i": "<i4",
    "Q": "<u8",
    "q": "<i8",
    "f": "<f4",
    "d": "<f8",
}
#: time_usec below this is time since boot (above, UNIX time). [us]
_BOOT_USEC_LIMIT = 10**12
_GCS_TYPE = 6
_AUTOPILOT_INVALID = 8
_ARMED_FLAG = 128
#: Messages whose time_boot_ms always feeds the clock (with every wanted message that has one).
_CLOCK_MESSAGES = ("SYSTEM_TIME", "ATTITUDE", "GLOBAL_POSITION_INT")
_HDG_UNKNOWN = 65535


@dataclass(frozen=True)
class _MavDef:
    name: str
    crc_extra: int
    dtype: np.dtype[Any]
    names: tuple[str, ...]
    #: Byte offset of time_boot_ms in the payload, None if the message has none. [-]
    time_offset: int | None


_MAV_DEFS: dict[int, _MavDef] | None = None


def _mav_defs() -> dict[int, _MavDef]:
    """numpy layouts of every message of pymavlink's ardupilotmega dialect (a superset of common)."""
    global _MAV_DEFS
    if _MAV_DEFS is None:
        try:
            from pymavlink.dialects.v20 import ardupilotmega as mav
        except ImportError as exc:  # pragma: no cover - pymavlink is a dependency
            raise TelemetryError(f"reading a .tlog needs pymavlink: {exc}") from exc
        defs: dict[int, _MavDef] = {}
        for msgid, cls in mav.mavlink_map.items():
            tokens = re.findall(r"(\d*)([a-zA-Z])", cls.unpacker.format.lstrip("<"))
            if len(tokens) != len(cls.ordered_fieldnames):
                continue  # pragma: no cover - every pymavlink definition matches
            names, formats, offsets = [], [], []
            offset = 0
            for name, (count, char) in zip(cls.ordered_fieldnames, tokens):
                n = int(count or 1)
                fmt: Any = f"S{n}" if char in "sc" else (_STRUCT_DTYPES[char] if n == 1 else (_STRUCT_DTYPES[char], (n,)))
                names.append(name)
                formats.append(fmt)
                offsets.append(offset)
                offset += struct.calcsize("<" + count + char)
            dtype = np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": offset})
            time_offset = offsets[names.index("time_boot_ms")] if "time_boot_ms" in names else None
            defs[int(msgid)] = _MavDef(cls.msgname, int(cls.crc_extra), dtype, tuple(names), time_offset)
        _MAV_DEFS = defs
    return _MAV_DEFS


def _crc_tables() -> tuple[NDArray[np.uint16], NDArray[np.uint16]]:
    """CRC-16/MCRF4XX lookup tables: one byte at a time, and two bytes at a time (65536 entries)."""
    table = np.arange(256, dtype=np.int64)
    tmp = (table ^ (table << 4)) & 0xFF
    t8 = (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4)
    x = np.arange(1 << 16, dtype=np.int64)
    low = t8[x & 0xFF]
    t16 = (low >> 8) ^ t8[((x >> 8) ^ low) & 0xFF]  # two steps: the state is then a function of crc ^ word
    return t8.astype(np.uint16), t16.astype(np.uint16)


_CRC8, _CRC16 = _crc_tables()


def _x25(data: Any, starts: NDArray[np.int64], widths: NDArray[np.int64], extra: NDArray[np.int64]) -> NDArray[np.int64]:
    """MAVLink's CRC-16/MCRF4XX of ``widths`` bytes from each start, then of its CRC-extra byte.

    Table-driven over all frames at once, two bytes per step through little-endian 16-bit views of
    the bytes they cover at even and odd offsets. Frames are sorted by width (longest first), so the frames
    still running at each step are a leading slice.
    """
    crc = np.full(starts.size, 0xFFFF, dtype=np.uint16)
    buf = np.frombuffer(data, dtype=np.uint8)
    for parity in (0, 1):
        rows = np.flatnonzero((starts & 1) == parity)
        if not rows.size:
            continue
        rows = rows[np.argsort(-widths[rows], kind="stable")].astype(np.int32 if starts.size < 2**31 else np.int64)
        width = widths[rows]
        # the bytes the frames cover, from an offset of their parity, as an aligned little-endian
        # 16-bit array: a copy of that range only (an odd-offset view of the file is unaligned, and
        # np.take copies an unaligned source whole on every call)
        base = int(starts[rows].min())
        stop = min(int((starts[rows] + width).max()) + 1, buf.size)
        span = buf[base:stop].copy()
        words = span[: span.size - span.size % 2].view("<u2")
        at = (starts[rows] - base) >> 1
        c = crc[rows]
        scratch = np.empty_like(c)
        # frames whose width exceeds 2 j + 1 take a word at step j; those of width exactly 2 j + 1 a last byte
        over = np.searchsorted(-width, -(2 * np.arange(int(width[0]) // 2 + 1) + 1), side="left")
        exact = np.searchsorted(-width, -(2 * np.arange(int(width[0]) // 2 + 1) + 1), side="right")
        for j in range(int(width[0]) // 2 + 1):
            lo, hi = int(over[j]), int(exact[j])
            if hi > lo:  # odd widths ending here: one byte
                tail = buf[starts[rows[lo:hi]] + width[lo:hi] - 1]
                c[lo:hi] = (c[lo:hi] >> 8) ^ _CRC8[(c[lo:hi] ^ tail) & 0xFF]
            n_words = int(np.searchsorted(-width, -(2 * j + 2), side="right"))
            if n_words == 0:
                break
            head, word = c[:n_words], scratch[:n_words]
            np.take(words, at[:n_words], out=word)
            np.bitwise_xor(head, word, out=word)
            np.take(_CRC16, word, out=head)
            at[:n_words] += 1
        crc[rows] = c
    crc = (crc >> 8) ^ _CRC8[(crc ^ extra.astype(np.uint8)) & 0xFF]
    return crc.astype(np.int32)


def _gather(buf: NDArray[np.uint8], starts: NDArray[np.int64], lengths: NDArray[Any], width: int) -> NDArray[np.uint8]:
    """Rows of ``width`` bytes from ``starts``, each zero past its own length (MAVLink 2 truncation)."""
    if not starts.size:
        return np.empty((0, width), dtype=np.uint8)
    last = buf.size - width
    if int(starts.max()) <= last:  # rows of a sliding-window view: no n x width index array
        rows = np.lib.stride_tricks.as_strided(buf, shape=(last + 1, width), strides=(1, 1))[starts]
    else:
        rows = np.empty((starts.size, width), dtype=np.uint8)
        inside = starts <= last
        if last >= 0 and np.any(inside):
            rows[inside] = np.lib.stride_tricks.as_strided(buf, shape=(last + 1, width), strides=(1, 1))[starts[inside]]
        # frames that reach the file's end
        rows[~inside] = buf[np.minimum(starts[~inside, None] + np.arange(width), buf.size - 1)]
    short = np.flatnonzero(lengths < width)
    if short.size:  # truncated payloads: their missing bytes are zero
        cols = np.arange(width)
        rows[short[:, None], cols[None, :]] *= cols[None, :] < lengths[short, None]
    return rows


def _walk_tlog(
    data: bytes, start: int = 0, exclude: NDArray[np.int64] | None = None
) -> tuple[NDArray[np.int64], list[tuple[int, int]], bool, NDArray[np.int64]]:
    """Offsets of each ``stamp + frame``; runs of skipped bytes (offset, count); whether the end is
    cut; every candidate offset.

    Every offset whose byte 8 is a frame magic is a candidate (but those of ``exclude``); a candidate
    links to the one where its frame ends. The log is the chain of links from ``start``; where it
    breaks, the walk resynchronises on the next candidate that passes its CRC.
    """
    buf = np.frombuffer(data, dtype=np.uint8)
    n = buf.size
    if n < 17:
        return np.zeros(0, dtype=np.int64), [(0, n)] if n else [], n > 0, np.zeros(0, dtype=np.int64)

    def hits(at: int, end: int) -> NDArray[np.bool_]:
        # a frame magic 8 bytes on, and a stamp whose top byte is 0 (microseconds since 1970, until
        # 2254); by chunks (no whole-file boolean temporaries), the offsets 32-bit below 2 GiB, each
        # chunk's pages let go after it
        magic = buf[at + 8 : end + 8]
        hit = magic == 0xFE
        hit |= magic == 0xFD
        hit &= buf[at:end] == 0
        release(data, at, end)
        return hit

    cand = _scan(n - 10, hits, _offset_kind(n))  # cand + 10 < n
    if exclude is not None and exclude.size:
        cand = cand[~np.isin(cand, exclude)]
    magic, flags, plen = (np.empty(cand.size, dtype=np.uint8) for _ in range(3))
    for lo, hi in by_span(data, cand):  # the three header bytes of every candidate, span by span
        at = cand[lo:hi]
        magic[lo:hi], plen[lo:hi], flags[lo:hi] = buf[at + 8], buf[at + 9], buf[at + 10]
    v2 = magic == 0xFD
    del magic
    flags = np.where(v2, flags, 0).astype(np.uint8)
    good = ~v2 | ((flags & 0xFE) == 0)
    cand, v2, flags, plen = cand[good], v2[good], flags[good], plen[good].astype(cand.dtype)
    del good
    ends = cand + np.where(v2, 20 + plen + 13 * (flags & 1).astype(cand.dtype), 16 + plen)
    del v2, flags, plen
    nxt = _links(cand, ends)
    # any candidate may resume the walk if it passes its CRC (``accept``): a frame between two
    # foreign blocks is read too
    resumable = np.ones(cand.size, dtype=bool)

    chain, skips, truncated = _walk_chain(
        cand,
        ends,
        nxt,
        resumable,
        n,
        lambda pos: n - pos < 17 + 255,
        start,
        accept=lambda k: _tlog_frame_end(data, int(cand[k]))[1],
    )
    return cand[chain], skips, truncated, cand


#: Walks of a tlog at most: a frame that swallowed good ones (its length byte foreign) is excluded
#: and the log walked again. [-]
_SWALLOW_PASSES = 4


def _frame_lengths(buf: NDArray[np.uint8], frames: NDArray[np.int64]) -> NDArray[np.int64]:
    """Length of each frame from its magic to its end (CRC and MAVLink 2 signature included). [bytes]"""
    v2 = buf[frames + 8] == 0xFD
    plen = buf[frames + 9].astype(np.int64)
    signed = np.where(v2, buf[np.minimum(frames + 10, buf.size - 1)] & 1, 0).astype(np.int64)
    return np.where(v2, 12 + plen + 13 * signed, 8 + plen)


#: What :func:`_tlog_crc` finds per frame: CRC valid, id known, message id, header length and
#: payload length (the last two 8-bit). [-], [-], [-], [bytes], [bytes]
_Checked = tuple[NDArray[np.bool_], NDArray[np.bool_], NDArray[np.int64], NDArray[np.uint8], NDArray[np.uint8]]


def _tlog_crc(data: bytes, buf: NDArray[np.uint8], frames: NDArray[np.int64], defs: Mapping[int, _MavDef]) -> _Checked:
    """Per frame: CRC valid, id known to pymavlink, message id, header and payload length [bytes];
    span by span of the file for frames in file order (each span's pages let go after it)."""
    m = frames.size
    ok, known = np.zeros(m, dtype=bool), np.zeros(m, dtype=bool)
    msgid = cast(NDArray[np.int64], np.zeros(m, dtype=np.int32))  # ids are 24-bit (typed as int64)
    header, plen = np.zeros(m, dtype=np.uint8), np.zeros(m, dtype=np.uint8)
    extra_of = np.full(max(defs) + 2, -1, dtype=np.int32)  # the last entry: any id beyond the dialect
    for k, d in defs.items():
        extra_of[k] = d.crc_extra
    order = None if m < 2 or bool(np.all(frames[1:] >= frames[:-1])) else np.argsort(frames, kind="stable")
    at = frames if order is None else frames[order]
    late: list[tuple[NDArray[np.int64], NDArray[np.uint8], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]] = []
    for lo, hi in by_span(data, at):
        checked, (where, rows, widths, extra, stored) = _crc_part(data, buf, at[lo:hi], extra_of)
        ok[lo:hi], known[lo:hi], msgid[lo:hi], header[lo:hi], plen[lo:hi] = checked
        late.append((where + lo, rows, widths, extra, stored))
    if any(part[0].size for part in late):  # the longest frames, whose bytes each span copied out
        where, widths, extra, stored = (cast(NDArray[np.int64], np.concatenate([p[i] for p in late])) for i in (0, 2, 3, 4))
        width = max(part[1].shape[1] for part in late)
        rows = np.zeros((where.size, width), dtype=np.uint8)
        at_row = 0
        for part in late:
            rows[at_row : at_row + part[1].shape[0], : part[1].shape[1]] = part[1]
            at_row += part[1].shape[0]
        ok[where] = _x25(rows.reshape(-1), np.arange(where.size, dtype=np.int64) * width, widths, extra) == stored
    del late
    if order is not None:  # back to the frames' own order
        back = np.empty_like(order)
        back[order] = np.arange(m)
        ok, known, msgid, header, plen = ok[back], known[back], msgid[back], header[back], plen[back]
    return ok, known, msgid, header, plen


#: A span's CRCs run two bytes a step up to its longest frame: the longest sixty-fourth of its frames
#: (above this width) is left for one pass over all spans' (their bytes copied out), so that a few
#: long frames do not make every span take 140 steps. [bytes]
_SHORT_WIDTH = 64


def _crc_part(
    data: bytes, buf: NDArray[np.uint8], frames: NDArray[np.int64], extra_of: NDArray[np.int32]
) -> tuple[_Checked, tuple[NDArray[np.int64], NDArray[np.uint8], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]]:
    """:func:`_tlog_crc` of some frames, ``extra_of`` the CRC extra by message id (-1: unknown); the
    longest frames' CRC not computed but returned to compute: their indices, bytes (one row each,
    zero after the width), widths, CRC extras and stored CRCs."""
    # every per-frame array 32-bit (ids are 24-bit, lengths under 300, offsets below 2 GiB where
    # frames is): half the working set of 64-bit ones
    kind = np.int32 if frames.dtype.itemsize <= 4 else np.int64
    v2 = buf[frames + 8] == 0xFD
    plen = cast(NDArray[np.int64], buf[frames + 9].astype(kind))  # typed as int64 (the offsets' width)
    msgid = cast(NDArray[np.int64], np.where(v2, 0, buf[np.minimum(frames + 13, buf.size - 1)]).astype(np.int32))
    v2i = np.flatnonzero(v2)
    f2 = frames[v2i]
    msgid[v2i] = buf[f2 + 15].astype(np.int32) | (buf[f2 + 16].astype(np.int32) << 8) | (buf[f2 + 17].astype(np.int32) << 16)
    del v2i, f2
    header = cast(NDArray[np.int64], np.where(v2, 10, 6).astype(kind))
    del v2
    extra = cast(NDArray[np.int64], extra_of[np.minimum(msgid, extra_of.size - 1)])
    known = extra >= 0
    ok = np.zeros(frames.size, dtype=bool)
    end = frames + 8 + header + plen
    stored = buf[end].astype(np.int32) | (buf[end + 1].astype(np.int32) << 8)
    del end
    idx = np.flatnonzero(known)
    widths = (header - 1 + plen)[idx]
    limit = int(np.partition(widths, widths.size - widths.size // 64 - 1)[widths.size - widths.size // 64 - 1]) if idx.size else 0
    short = widths <= max(limit, _SHORT_WIDTH)
    now, later = idx[short], idx[~short]
    ok[now] = _x25(data, frames[now] + 9, widths[short], extra[now]) == stored[now]
    rows = _gather(buf, frames[later] + 9, widths[~short], int(widths[~short].max(initial=0)))
    checked = ok, known, msgid, header.astype(np.uint8), plen.astype(np.uint8)
    return checked, (later.astype(np.int64), rows, widths[~short].astype(np.int64), extra[later], stored[later].astype(np.int64))


def _swallowing(
    data: bytes, buf: NDArray[np.uint8], defs: Mapping[int, _MavDef], cand: NDArray[np.int64], failed: NDArray[np.int64]
) -> NDArray[np.int64]:
    """The frames among ``failed`` (CRC failures) whose claimed length covers a frame that passes its own CRC."""
    ends = failed + 8 + _frame_lengths(buf, failed)
    lo, hi = np.searchsorted(cand, failed, side="right"), np.searchsorted(cand, ends)
    owner = np.repeat(np.arange(failed.size), hi - lo)
    inside = cand[np.concatenate([np.arange(a, b) for a, b in zip(lo.tolist(), hi.tolist())] or [np.zeros(0, np.int64)])]
    whole = inside + 8 + _frame_lengths(buf, inside) <= buf.size
    good = np.zeros(inside.size, dtype=bool)
    if np.any(whole):
        crc_ok, crc_known, *_ = _tlog_crc(data, buf, inside[whole], defs)
        good[whole] = crc_ok & crc_known
    return np.unique(failed[owner[good]])


def _tlog_frames(
    path: Path, data: bytes, buf: NDArray[np.uint8], defs: Mapping[int, _MavDef], start: int
) -> tuple[NDArray[np.int64], list[tuple[int, int]], bool, _Checked]:
    """The frames of the log, skipped runs, truncation and each frame's :func:`_tlog_crc` check.

    A frame failing its CRC whose claimed length covers a frame that passes its own (a foreign byte
    in its header) swallowed good frames: the log is walked again without it as a candidate.
    """
    excluded = np.zeros(0, dtype=np.int64)
    for _ in range(_SWALLOW_PASSES):
        frames, skips, truncated, cand = _walk_tlog(data, start, excluded)
        if frames.size == 0:
            raise TelemetryError(f"{path} holds no MAVLink frame after its tlog header")
        checked = _tlog_crc(data, buf, frames, defs)
        ok, known = checked[0], checked[1]
        failed = frames[known & ~ok]
        if failed.size == 0:
            break
        swallowing = _swallowing(data, buf, defs, cand, failed)
        if swallowing.size == 0:
            break
        excluded = np.union1d(excluded, swallowing)
    return frames, skips, truncated, checked


def _tlog_warnings(
    skips: list[tuple[int, int]], truncated: bool, ok: NDArray[np.bool_], known: NDArray[np.bool_], msgid: NDArray[np.int64]
) -> tuple[list[str], int]:
    """The warnings about skipped bytes, a cut end, CRC failures and unknown ids; the bad-packet count."""
    warnings = _skips_warning(skips, "MAVLink frames")
    if truncated:
        warnings.append("the last frame is cut short (truncated file): dropped")
    bad = len(skips)
    unknown = int((~known).sum())
    crc_bad = known & ~ok
    bad += int(crc_bad.sum())
    if crc_bad.any():
        ids, counts = np.unique(msgid[crc_bad], return_counts=True)
        listed = ", ".join(f"{c} on id {i}" for i, c in zip(ids.tolist(), counts.tolist()))
        warnings.append(f"{int(crc_bad.sum())} frames fail their CRC and were dropped ({listed})")
    if unknown:
        ids = np.unique(msgid[~known])
        warnings.append(
            f"{unknown} frames of message ids unknown to pymavlink skipped ({', '.join(map(str, ids[:10].tolist()))})"
        )
    return warnings, bad


#: The receive stamps of a tlog run lie within this of each other. [s]
SYNC_STAMP_SPAN = 86400.0
_CRC8_LIST: list[int] = _CRC8.astype(np.int64).tolist()
_CUT = -2  # a unit cut short by the end of the file


def _x25_bytes(chunk: bytes, extra: int) -> int:
    """MAVLink's CRC-16/MCRF4XX of ``chunk`` then of its CRC-extra byte (one frame, in Python)."""
    crc = 0xFFFF
    table = _CRC8_LIST
    for byte in chunk:
        crc = (crc >> 8) ^ table[(crc ^ byte) & 0xFF]
    return (crc >> 8) ^ table[(crc ^ extra) & 0xFF]


def _tlog_frame_end(data: bytes, at: int) -> tuple[int, bool]:
    """Where the stamp + frame at ``at`` ends (``_CUT`` if the file ends inside it, -1 if no frame
    starts there) and whether it is a CRC-valid frame of a message id pymavlink knows. [bytes], [-]"""
    n = len(data)
    if at + 10 > n:
        return (_CUT if at < n else -1), False
    if data[at] != 0:  # the stamp's top byte: microseconds since 1970, until 2254
        return -1, False
    magic = data[at + 8]
    if magic == 0xFE:
        header, plen = 6, data[at + 9]
        end = at + 16 + plen
    elif magic == 0xFD:
        if at + 11 > n:
            return _CUT, False
        flags, plen = data[at + 10], data[at + 9]
        if flags & 0xFE:
            return -1, False
        header = 10
        end = at + 20 + plen + (13 if flags & 1 else 0)
    else:
        return -1, False
    if end > n:
        return _CUT, False
    msgid = data[at + 13] if magic == 0xFE else data[at + 15] | data[at + 16] << 8 | data[at + 17] << 16
    d = _mav_defs().get(msgid)
    if d is None:
        return end, False
    crc_at = at + 8 + header + plen
    stored = data[crc_at] | data[crc_at + 1] << 8
    return end, _x25_bytes(data[at + 9 : crc_at], d.crc_extra) == stored


def _tlog_run(data: bytes, at: int) -> bool:
    """Whether ``SYNC_RUN`` consecutive frames with plausible stamps, at least half CRC-valid, start at ``at``."""
    stamps: list[int] = []
    valid = 0
    pos = at
    while len(stamps) < SYNC_RUN:
        end, ok = _tlog_frame_end(data, pos) if pos < len(data) else (_CUT, False)
        if end == _CUT:  # the file ends (or is cut) after a shorter run
            return valid > 0 and 2 * valid >= len(stamps)
        if end < 0 or (not stamps and not ok):  # the run starts on a valid frame
            return False
        stamps.append(int.from_bytes(data[pos : pos + 8], "big"))
        valid += ok
        pos = end
    return 2 * valid >= SYNC_RUN and max(stamps) - min(stamps) <= SYNC_STAMP_SPAN * 1e6
