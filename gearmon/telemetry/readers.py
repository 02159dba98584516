"""Flight-log readers: MAVLink ``.tlog``, ArduPilot DataFlash ``.bin``, PX4 ``.ulg`` and gearmon CSV.

:func:`read_log` recognises the format from the file's content (never its extension): a magic,
or the first run of ``SYNC_RUN`` valid frames or records, after whatever leading bytes; it decodes
only the messages asked for into numpy arrays on the autopilot clock, resynchronising after
foreign bytes anywhere, converts the fields whose unit is known to SI once, here, and returns a
:class:`LogData`. ``docs/readers.md`` lists the formats, the default messages, the units
converted, segments, bad packets and warnings.

Speed comes from never building one Python object per message: tlog frames and DataFlash records
are located by a byte walk, checked (tlog CRC) and decoded with numpy over all frames of a type at
once. pymavlink stays the source of the MAVLink message definitions (field layout, CRC extra);
pyulog reads ULog files.
"""

from __future__ import annotations

import contextlib
import csv
import io
import re
import struct
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import TelemetryError
from gearmon.core.units import (
    CDEG_TO_RAD,
    CMPS_TO_MPS,
    DEG_TO_RAD,
    DEGE7_TO_DEG,
    MG_TO_MPS2,
    MM_TO_M,
    MRADPS_TO_RADPS,
    MS_TO_S,
    US_TO_S,
)

#: Formats :func:`read_log` recognises. [-]
FORMATS = ("tlog", "dataflash", "ulog", "csv")

#: A drop of the autopilot clock by more than this starts a new segment (a reboot). [s]
REBOOT_DROP = 1.0
#: A drop counts as a reboot only if this many clock entries from it all stay below the old peak. [-]
REBOOT_CONFIRM = 50
#: A forward jump of the autopilot clock by more than this within a segment is reported as a gap. [s]
GAP = 5.0
#: At most this many gaps or skips are listed one by one in the warnings. [-]
MAX_LISTED = 5

_IMU_FIELDS = ("xacc", "yacc", "zacc", "xgyro", "ygyro", "zgyro")
_ULOG_XYZ = ("[0]", "[1]", "[2]")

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
#: DataFlash record types read by default (``IMU`` and ``ACC`` take in every instance).
DATAFLASH_DEFAULTS: dict[str, tuple[str, ...]] = {
    "IMU": ("AccX", "AccY", "AccZ", "GyrX", "GyrY", "GyrZ"),
    "ACC": ("AccX", "AccY", "AccZ"),
    "ATT": ("Roll", "Pitch", "Yaw"),
    "BARO": ("Alt", "CRt"),
    "CTUN": ("Alt", "BAlt", "BarAlt", "CRt", "CRate"),
    "GPS": ("Lat", "Lng", "Alt", "Spd", "VZ", "GWk", "GMS", "Week", "TimeMS"),
    "VIBE": ("VibeX", "VibeY", "VibeZ", "Clip0", "Clip1", "Clip2"),
    "EV": ("Id",),
    "MODE": ("Mode", "ModeNum"),
    "MSG": ("Message",),
}
#: ULog topics read by default.
ULOG_DEFAULTS: dict[str, tuple[str, ...]] = {
    "sensor_combined": tuple(f"accelerometer_m_s2{i}" for i in _ULOG_XYZ) + tuple(f"gyro_rad{i}" for i in _ULOG_XYZ),
    "vehicle_attitude": ("q[0]", "q[1]", "q[2]", "q[3]"),
    "vehicle_local_position": ("z", "vz"),
    "vehicle_global_position": ("lat", "lon", "alt"),
    "vehicle_land_detected": ("landed", "maybe_landed", "ground_contact"),
    "vehicle_status": ("arming_state", "nav_state"),
}
#: What ``read_log`` decodes when given no ``messages``: the three sets above; each reader takes its own.
DEFAULT_MESSAGES: dict[str, tuple[str, ...]] = MAVLINK_DEFAULTS | DATAFLASH_DEFAULTS | ULOG_DEFAULTS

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

#: DataFlash fields converted to SI after the format character's own scale (``c``, ``C``, ``e``,
#: ``E`` times 0.01, ``L`` times 1e-7): degrees to radians, centimetres per second to m/s.
_DATAFLASH_SI: dict[str, dict[str, float]] = {
    "ATT": {k: DEG_TO_RAD for k in ("Roll", "Pitch", "Yaw", "DesRoll", "DesPitch", "DesYaw", "ErrRP", "ErrYaw")},
    "CTUN": {k: CMPS_TO_MPS for k in ("CRt", "DCRt", "CRate", "DCRate")},
}

# ============================================================================================
# results


@dataclass(frozen=True, eq=False)
class Stream:
    """One message type (or one instance of it) decoded from a log.

    Parameters
    ----------
    t
        Autopilot time of each record: time since boot from the record's own ``time_boot_ms``,
        ``time_usec``, ``TimeUS``, ``TimeMS`` or ULog ``timestamp``; for records that carry no
        clock, the time of the nearest preceding record that does (NaN before the first). [s]
    fields
        Decoded fields by source name, float64 in SI where the unit is known (``docs/readers.md``),
        text fields as ``str`` arrays. [SI]
    segment
        Boot segment of each record: 0 until the first autopilot reboot, then 1, ... [-]
    """

    t: FloatArray
    fields: dict[str, NDArray[Any]] = field(default_factory=dict)
    segment: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    def __len__(self) -> int:
        return int(self.t.size)

    def rate(self) -> float:
        """Median sampling rate over the segment-internal intervals, NaN if under two records. [Hz]"""
        dt = np.diff(self.t)[np.diff(self.segment) == 0] if self.t.size > 1 else np.zeros(0)
        dt = dt[np.isfinite(dt) & (dt > 0)]
        return float(1.0 / np.median(dt)) if dt.size else float("nan")


@dataclass(eq=False)
class LogData:
    """What :func:`read_log` found in one log.

    Parameters
    ----------
    path
        The log read. [-]
    format
        ``"tlog"``, ``"dataflash"``, ``"ulog"`` or ``"csv"``. [-]
    duration
        Sum over boot segments of the span of the autopilot clock. [s]
    bad_packets
        Frames or records that could not be used: CRC failures, lost synchronisation (each run of
        skipped bytes counts once), unknown DataFlash record types. [-]
    warnings
        What was skipped or looks odd: skipped bytes, truncation, reboots, clock gaps. [-]
    streams
        Decoded streams by name (``docs/readers.md``). [-]
    """

    path: Path
    format: str
    duration: float
    bad_packets: int = 0
    warnings: list[str] = field(default_factory=list)
    streams: dict[str, Stream] = field(default_factory=dict)

    @property
    def segments(self) -> int:
        """Number of boot segments seen in the decoded streams (at least 1). [-]"""
        tops = [int(s.segment.max()) for s in self.streams.values() if s.segment.size]
        return max(tops, default=0) + 1

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary: format, duration, bad packets, warnings, and per stream its count and rate."""
        return {
            "path": str(self.path),
            "format": self.format,
            "duration_s": self.duration,
            "segments": self.segments,
            "bad_packets": self.bad_packets,
            "warnings": list(self.warnings),
            "streams": {
                name: {"count": len(s), "rate_hz": s.rate(), "fields": list(s.fields)} for name, s in self.streams.items()
            },
        }


# ============================================================================================
# shared helpers


class _Clock:
    """File-order autopilot clock: (byte offset, time) of every record carrying a time."""

    def __init__(self, offsets: NDArray[np.int64], times: FloatArray, ordered: bool = False) -> None:
        order = slice(None) if ordered else np.argsort(offsets, kind="stable")
        self.offsets = offsets[order]
        self.times = times[order]
        self.boundaries = self._reboots()

    def _reboots(self) -> NDArray[np.int64]:
        """Offsets where the clock restarts: a drop by more than REBOOT_DROP that the next records confirm."""
        times = self.times
        if times.size < 2:
            return np.zeros(0, dtype=np.int64)
        out: list[int] = []
        start, search = 0, 1
        while search < times.size:
            peak = np.maximum.accumulate(times[start:])
            drops = np.flatnonzero(times[start + 1 :] < peak[:-1] - REBOOT_DROP) + start + 1
            found = -1
            for i in drops[drops >= search].tolist():
                # a reboot, not a burst of late messages: the clock stays down for the next entries
                if np.all(times[i : i + REBOOT_CONFIRM] < peak[i - 1 - start] - REBOOT_DROP):
                    found = i
                    break
            if found < 0:
                break
            out.append(int(self.offsets[found]))
            start, search = found, found + 1
        return np.asarray(out, dtype=np.int64)

    def segment(self, offsets: NDArray[np.int64]) -> NDArray[np.int64]:
        return np.searchsorted(self.boundaries, offsets, side="right").astype(np.int64)

    def fill(self, offsets: NDArray[np.int64]) -> FloatArray:
        """Time of the nearest preceding clocked record, NaN before the first."""
        index = np.searchsorted(self.offsets, offsets, side="right") - 1
        out = self.times[np.clip(index, 0, None)] if self.times.size else np.full(offsets.shape, np.nan)
        return np.where(index >= 0, out, np.nan)

    def duration_and_warnings(self) -> tuple[float, list[str]]:
        if self.times.size == 0:
            return 0.0, []
        seg = self.segment(self.offsets)
        warnings: list[str] = []
        duration = 0.0
        gaps: list[str] = []
        for k in range(int(seg.max()) + 1):
            t = self.times[seg == k]
            duration += float(t.max() - t.min())
            order = np.sort(t)
            jumps = np.flatnonzero(np.diff(order) > GAP)
            gaps += [f"{order[j + 1] - order[j]:.1f} s at t = {order[j]:.1f} s (segment {k})" for j in jumps.tolist()]
            if k:
                warnings.append(f"autopilot reboot: the clock restarts at t = {t.min():.3f} s (segment {k})")
        if gaps:
            more = f" and {len(gaps) - MAX_LISTED} more" if len(gaps) > MAX_LISTED else ""
            warnings.append(f"autopilot clock gaps over {GAP:g} s: {'; '.join(gaps[:MAX_LISTED])}{more}")
        return duration, warnings


def _text(values: NDArray[Any]) -> NDArray[np.str_]:
    """Fixed-width byte strings to str, cut at the first NUL, undecodable bytes replaced."""
    return np.array([bytes(v).split(b"\0", 1)[0].decode("utf-8", "replace") for v in values.tolist()], dtype=np.str_)


def _gather(buf: NDArray[np.uint8], starts: NDArray[np.int64], lengths: NDArray[np.int64], width: int) -> NDArray[np.uint8]:
    """Rows of ``width`` bytes from ``starts``, each zero past its own length (MAVLink 2 truncation)."""
    cols = np.arange(width)
    index = np.minimum(starts[:, None] + cols, buf.size - 1)
    rows = buf[index]
    rows[cols[None, :] >= lengths[:, None]] = 0
    return np.ascontiguousarray(rows)


def _skips_warning(skips: list[tuple[int, int]], what: str) -> list[str]:
    if not skips:
        return []
    listed = ", ".join(f"{n} at byte {at}" for at, n in skips[:MAX_LISTED])
    more = f" and {len(skips) - MAX_LISTED} more runs" if len(skips) > MAX_LISTED else ""
    total = sum(n for _, n in skips)
    return [f"skipped {total} bytes that are not {what} ({listed}{more})"]


def _normalise(messages: Mapping[str, Sequence[str]] | None) -> tuple[dict[str, tuple[str, ...]], bool]:
    if messages is None:
        return dict(DEFAULT_MESSAGES), False
    if not isinstance(messages, Mapping):
        raise TelemetryError(f"messages must map message names to field names, got {type(messages).__name__}")
    out: dict[str, tuple[str, ...]] = {}
    for name, fields in messages.items():
        if not isinstance(name, str) or isinstance(fields, str) or not all(isinstance(f, str) for f in fields):
            raise TelemetryError(f"messages must map message names to sequences of field names, got {name!r}: {fields!r}")
        out[name] = tuple(fields)
    return out, True


# ============================================================================================
# MAVLink telemetry logs (.tlog)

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


def _x25(data: bytes, starts: NDArray[np.int64], widths: NDArray[np.int64], extra: NDArray[np.int64]) -> NDArray[np.int64]:
    """MAVLink's CRC-16/MCRF4XX of ``widths`` bytes from each start, then of its CRC-extra byte.

    Table-driven over all frames at once, two bytes per step through little-endian 16-bit views of
    the file at even and odd offsets. Frames are sorted by width (longest first), so the frames
    still running at each step are a leading slice.
    """
    crc = np.full(starts.size, 0xFFFF, dtype=np.uint16)
    buf = np.frombuffer(data, dtype=np.uint8)
    for parity in (0, 1):
        rows = np.flatnonzero((starts & 1) == parity)
        if not rows.size:
            continue
        rows = rows[np.argsort(-widths[rows], kind="stable")]
        width = widths[rows]
        words = np.frombuffer(data[parity : parity + (len(data) - parity) // 2 * 2], dtype="<u2")
        at = (starts[rows] - parity) >> 1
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
    return crc.astype(np.int64)


def _chain(nxt: NDArray[np.int64], start: int) -> NDArray[np.int64]:
    """The indices reached from ``start`` by following ``nxt`` until -1, in order (pointer doubling)."""
    m = nxt.size
    jump = np.append(np.where(nxt < 0, m, nxt), m)  # m: the sink, which stays put
    members = np.array([start], dtype=np.int64)
    while members[-1] != m:
        ahead = jump[members]  # the next len(members) nodes
        members = np.concatenate([members, ahead])
        jump = jump[jump]
    return members[: int(np.argmax(members == m))]


class _Follower:
    """Chains of ``nxt`` links: pointer doubling for the first few, then a plain loop (many breaks)."""

    DOUBLING = 8

    def __init__(self, nxt: NDArray[np.int64]) -> None:
        self.nxt = nxt
        self.calls = 0
        self.links: list[int] | None = None

    def __call__(self, start: int) -> NDArray[np.int64]:
        self.calls += 1
        if self.calls <= self.DOUBLING:
            return _chain(self.nxt, start)
        if self.links is None:
            self.links = self.nxt.tolist()
        links = self.links
        out = [start]
        k = links[start]
        while k >= 0:
            out.append(k)
            k = links[k]
        return np.asarray(out, dtype=np.int64)


def _walk_chain(
    cand: NDArray[np.int64],
    ends: NDArray[np.int64],
    nxt: NDArray[np.int64],
    resumable: NDArray[np.bool_],
    n: int,
    cut_short: Callable[[int], bool],
    start: int = 0,
    drop_unlinked: bool = False,
    accept: Callable[[int], bool] | None = None,
) -> tuple[NDArray[np.int64], list[tuple[int, int]], bool]:
    """Follow the chain of frames or records linked end to start, resynchronising where it breaks.

    Parameters
    ----------
    cand, ends : numpy.ndarray
        Candidate start offsets (sorted) and where each candidate's frame would end. [bytes]
    nxt : numpy.ndarray
        Index of the candidate starting where each one ends, -1 if none. [-]
    resumable : numpy.ndarray of bool
        Candidates a walk may resume on (they link on, or end the file). [-]
    n : int
        File size. [bytes]
    cut_short : callable
        Whether the unreadable bytes from an offset to the end are a frame cut short (a truncated
        file) rather than skipped garbage.
    start : int
        Where the log's data begins (:func:`_find_start`); the bytes before it are one skipped run. [bytes]
    drop_unlinked : bool
        Drop the last unit of a chain that breaks before the end of the file (it joins the skipped
        run): the bytes after it are foreign, and without a CRC (DataFlash) nothing tells whether
        they began inside it. [-]
    accept : callable, optional
        Whether the walk may resynchronise on a candidate (by index) that ``resumable`` allows:
        a tlog frame must pass its CRC there. [-]

    Returns
    -------
    chain, skips, truncated
        Indices of the candidates on the chain; runs of skipped bytes (offset, count); whether the
        file ends in a cut frame.
    """
    m = cand.size
    pieces: list[NDArray[np.int64]] = []
    skips: list[tuple[int, int]] = []
    truncated = False
    # the byte where the next frame should start, and the next candidate to try
    pos, k = start, int(np.searchsorted(cand, start))
    if start > 0:
        skips.append((0, start))
    follow = _Follower(nxt)
    allowed = np.flatnonzero(resumable)
    while True:
        # resynchronise: the first candidate at or after pos that links on (or ends the file)
        j = int(np.searchsorted(allowed, max(k, int(np.searchsorted(cand, pos)))))
        if accept is not None and pos > start and j < allowed.size:
            tried = allowed[j : j + _ACCEPT_TRIES].tolist()
            good = next((i for i, h in enumerate(tried) if accept(h)), len(tried))
            j += good if good < len(tried) else len(tried)
        k = int(allowed[j]) if j < allowed.size else m
        begin = int(cand[k]) if k < m else n
        if begin > pos:
            if k >= m and cut_short(pos):
                truncated = True
            else:
                skips.append((pos, begin - pos))
        if k >= m:
            break
        piece = follow(k)
        if ends[piece[-1]] > n:
            truncated = True
            piece = piece[:-1]
            if piece.size:
                pieces.append(piece)
            break
        last = int(piece[-1])
        pos = int(ends[last])
        k = last + 1
        if pos >= n:
            pieces.append(piece)
            break
        if drop_unlinked and not cut_short(pos):
            piece = piece[:-1]
            pos = int(cand[last])
        if piece.size:
            pieces.append(piece)
    chain = np.concatenate(pieces) if pieces else np.zeros(0, dtype=np.int64)
    return chain, skips, truncated


#: Resynchronisation tries the CRC of at most this many candidates before taking the next. [-]
_ACCEPT_TRIES = 64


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
    body = buf[8:]
    # a frame magic 8 bytes on, and a stamp whose top byte is 0 (microseconds since 1970, until 2254)
    cand = np.flatnonzero(((body == 0xFE) | (body == 0xFD)) & (buf[:-8] == 0)).astype(np.int64)
    cand = cand[cand + 10 < n]
    if exclude is not None and exclude.size:
        cand = cand[~np.isin(cand, exclude)]
    v2 = buf[cand + 8] == 0xFD
    flags = np.where(v2, buf[cand + 10], 0).astype(np.int64)
    good = ~v2 | ((flags & 0xFE) == 0)
    cand, v2, flags = cand[good], v2[good], flags[good]
    plen = buf[cand + 9].astype(np.int64)
    ends = cand + np.where(v2, 20 + plen + 13 * (flags & 1), 16 + plen)
    link = np.searchsorted(cand, ends)
    linked = (link < cand.size) & (cand[np.minimum(link, cand.size - 1)] == ends)
    nxt = np.where(linked, link, -1)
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


def _groups(keys: NDArray[np.int64], mask: NDArray[np.bool_]) -> dict[int, NDArray[np.int64]]:
    """Indices where ``mask`` holds, grouped by key, each group in index order."""
    idx = np.flatnonzero(mask)
    sub = keys[idx]
    if sub.size and 0 <= sub.min() and sub.max() < 1 << 16:
        sub = sub.astype(np.uint16)  # numpy's stable sort of 16-bit keys is a radix sort
    order = idx[np.argsort(sub, kind="stable")]
    values, starts = np.unique(keys[order], return_index=True)
    return {int(v): part for v, part in zip(values.tolist(), np.split(order, starts[1:]))}


#: Walks of a tlog at most: a frame that swallowed good ones (its length byte foreign) is excluded
#: and the log walked again. [-]
_SWALLOW_PASSES = 4


def _frame_lengths(buf: NDArray[np.uint8], frames: NDArray[np.int64]) -> NDArray[np.int64]:
    """Length of each frame from its magic to its end (CRC and MAVLink 2 signature included). [bytes]"""
    v2 = buf[frames + 8] == 0xFD
    plen = buf[frames + 9].astype(np.int64)
    signed = np.where(v2, buf[np.minimum(frames + 10, buf.size - 1)] & 1, 0).astype(np.int64)
    return np.where(v2, 12 + plen + 13 * signed, 8 + plen)


def _tlog_crc(
    data: bytes, buf: NDArray[np.uint8], frames: NDArray[np.int64], defs: Mapping[int, _MavDef]
) -> tuple[NDArray[np.bool_], NDArray[np.bool_], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Per frame: CRC valid, id known to pymavlink, message id, header length, payload length and offset."""
    magic = buf[frames + 8]
    v2 = magic == 0xFD
    plen = buf[frames + 9].astype(np.int64)
    msgid = np.where(v2, 0, buf[np.minimum(frames + 13, buf.size - 1)]).astype(np.int64)
    v2i = np.flatnonzero(v2)
    f2 = frames[v2i]
    msgid[v2i] = buf[f2 + 15].astype(np.int64) | (buf[f2 + 16].astype(np.int64) << 8) | (buf[f2 + 17].astype(np.int64) << 16)
    header = np.where(v2, 10, 6)
    payload = frames + 8 + header
    # CRC of every frame, grouped by the number of bytes covered
    extra_of = np.full(max(defs) + 2, -1, dtype=np.int64)  # the last entry: any id beyond the dialect
    for k, d in defs.items():
        extra_of[k] = d.crc_extra
    extra = extra_of[np.minimum(msgid, extra_of.size - 1)]
    known = extra >= 0
    ok = np.zeros(frames.size, dtype=bool)
    covered = header - 1 + plen
    stored = buf[payload + plen].astype(np.int64) | (buf[payload + plen + 1].astype(np.int64) << 8)
    idx = np.flatnonzero(known)
    ok[idx] = _x25(data, frames[idx] + 9, covered[idx], extra[idx]) == stored[idx]
    return ok, known, msgid, header, plen, payload


def _read_tlog(path: Path, data: bytes, wanted: dict[str, tuple[str, ...]], explicit: bool, start: int = 0) -> LogData:
    defs = _mav_defs()
    buf = np.frombuffer(data, dtype=np.uint8)
    excluded = np.zeros(0, dtype=np.int64)
    for _ in range(_SWALLOW_PASSES):
        frames, skips, truncated, cand = _walk_tlog(data, start, excluded)
        if frames.size == 0:
            raise TelemetryError(f"{path} holds no MAVLink frame after its tlog header")
        ok, known, msgid, _header, plen, payload = _tlog_crc(data, buf, frames, defs)
        # a frame failing its CRC whose claimed length covers a frame that passes its own (a foreign
        # byte in its header): it swallowed good frames; walk again without it as a candidate
        failed = frames[known & ~ok]
        if failed.size == 0:
            break
        ends = failed + 8 + _frame_lengths(buf, failed)
        lo, hi = np.searchsorted(cand, failed, side="right"), np.searchsorted(cand, ends)
        owner = np.repeat(np.arange(failed.size), hi - lo)
        inside = cand[np.concatenate([np.arange(a, b) for a, b in zip(lo.tolist(), hi.tolist())] or [np.zeros(0, np.int64)])]
        whole = inside + 8 + _frame_lengths(buf, inside) <= buf.size
        good = np.zeros(inside.size, dtype=bool)
        if np.any(whole):
            crc_ok, crc_known, *_ = _tlog_crc(data, buf, inside[whole], defs)
            good[whole] = crc_ok & crc_known
        swallowing = np.unique(failed[owner[good]])
        if swallowing.size == 0:
            break
        excluded = np.union1d(excluded, swallowing)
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
    clocked = np.zeros(frames.size, dtype=bool)
    clock_t = np.zeros(frames.size)
    decoded: dict[int, NDArray[Any]] = {}
    by_name = {d.name: k for k, d in defs.items()}
    wanted_ids = {by_name[n.split(":", 1)[0]] for n in wanted if n.split(":", 1)[0] in by_name}
    by_id = _groups(msgid, ok)
    timed = {k for k in by_id if defs[k].time_offset is not None}
    # the clock: the wanted messages with time_boot_ms and the usual clock carriers (else every timed one)
    clock_ids = {k for k in timed if k in wanted_ids or defs[k].name in _CLOCK_MESSAGES} or timed
    for k, idx in by_id.items():
        d = defs[k]
        if k not in wanted_ids and k not in clock_ids:
            if k in timed:  # its first and last frames only: they bound the log's span
                idx = idx[[0, -1]]
            else:
                continue
        if k in wanted_ids:
            rows = _gather(buf, payload[idx], plen[idx], d.dtype.itemsize)
            decoded[k] = rows.view(d.dtype).ravel()
            record = decoded[k]
            tb = record["time_boot_ms"] if d.time_offset is not None else None
        else:
            off = d.time_offset or 0
            rows = _gather(buf, payload[idx] + off, np.clip(plen[idx] - off, 0, 4), 4)
            tb = rows.view("<u4").ravel()
        if tb is not None:
            clocked[idx] = True
            clock_t[idx] = tb * MS_TO_S
    clock = _Clock(frames[clocked], clock_t[clocked], ordered=True)

    streams: dict[str, Stream] = {}
    for k, record in decoded.items():
        d = defs[k]
        offsets = frames[by_id[k]]
        keep = np.ones(offsets.size, dtype=bool)
        if d.name == "HEARTBEAT":  # the vehicle's, not the ground station's
            keep = (record["type"] != _GCS_TYPE) & (record["autopilot"] != _AUTOPILOT_INVALID)
        names = record.dtype.names or ()
        if "time_boot_ms" in names:
            t = record["time_boot_ms"].astype(np.float64) * MS_TO_S
        elif "time_usec" in names and record.size and int(record["time_usec"].max()) < _BOOT_USEC_LIMIT:
            t = record["time_usec"].astype(np.float64) * US_TO_S
        else:
            t = clock.fill(offsets)
        seg = clock.segment(offsets)
        groups: list[tuple[str, NDArray[np.bool_]]] = []
        if d.name == "NAMED_VALUE_FLOAT":
            labels = _text(record["name"])
            for label in sorted(set(labels.tolist())):
                stream_name = f"NAMED_VALUE_FLOAT:{label}"
                if "NAMED_VALUE_FLOAT" in wanted or stream_name in wanted:
                    groups.append((stream_name, keep & (labels == label)))
        else:
            groups.append((d.name, keep))
        for stream_name, mask in groups:
            fields_wanted = wanted.get(stream_name, wanted.get(d.name, ()))
            fields: dict[str, NDArray[Any]] = {}
            for f in fields_wanted or names:
                if f not in names:
                    if explicit:
                        warnings.append(f"{d.name} has no field {f!r}")
                    continue
                fields.update(_mav_field(d.name, f, record[f][mask]))
            if d.name == "HEARTBEAT":
                fields["armed"] = ((record["base_mode"][mask] & _ARMED_FLAG) != 0).astype(np.float64)
            streams[stream_name] = Stream(t[mask], fields, seg[mask])
    if explicit:
        for name in wanted:
            if name not in streams and not (name == "NAMED_VALUE_FLOAT" and any(s.startswith(name) for s in streams)):
                warnings.append(f"no {name} messages in the log")
    duration, clock_warnings = clock.duration_and_warnings()
    return LogData(path, "tlog", duration, bad, warnings + clock_warnings, streams)


def _mav_field(message: str, name: str, values: NDArray[Any]) -> dict[str, NDArray[Any]]:
    """One decoded MAVLink field in SI; arrays split into ``name[i]``, text decoded."""
    if values.dtype.kind == "S":
        return {name: _text(values)}
    factor = MAVLINK_SI.get(message, {}).get(name, 1.0)
    if message == "GLOBAL_POSITION_INT" and name == "hdg":  # UINT16_MAX: unknown
        return {name: np.where(values == _HDG_UNKNOWN, np.nan, values * factor)}
    with np.errstate(invalid="ignore"):  # signalling NaNs in damaged float fields
        if values.ndim == 2:
            return {f"{name}[{i}]": values[:, i].astype(np.float64) * factor for i in range(values.shape[1])}
        return {name: values.astype(np.float64) * factor}


# ============================================================================================
# DataFlash logs (.bin)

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
}
#: Record types whose time always feeds the clock (with every wanted type that has one).
_DF_CLOCK = ("IMU", "ATT", "BARO", "CTUN")
#: Streams always named with their instance, ``IMU[0]``.
_DF_MULTI = ("IMU", "ACC")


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
    rows = np.ascontiguousarray(buf[(offs + 3 + offset)[:, None] + np.arange(kind.itemsize)])
    return rows.view(kind).ravel()


def _walk_dataflash(
    data: bytes, start: int = 0
) -> tuple[dict[int, NDArray[np.int64]], dict[int, _DfFormat], list[tuple[int, int]], int, bool]:
    """Offsets of the records of each type, their formats, skipped runs, unknown records, truncation.

    Every ``0xA3 0x95`` is a candidate record; the FMT candidates give each type its length (the
    first valid definition wins); a candidate links to the one where it ends. The log is the chain
    of links from the first byte; where it breaks, the walk resumes on the next candidate of a
    known type that links on (or ends the file).
    """
    buf = np.frombuffer(data, dtype=np.uint8)
    n = buf.size
    heads = np.flatnonzero((buf[:-2] == 0xA3) & (buf[1:-1] == 0x95)).astype(np.int64) if n >= 3 else np.zeros(0, np.int64)
    types = buf[heads + 2].astype(np.int64)
    formats: dict[int, _DfFormat] = {}
    for h in heads[(types == _DF_FMT_TYPE) & (heads + _DF_FMT_LENGTH <= n)].tolist():
        fmt = _df_format(data[h + 3 : h + _DF_FMT_LENGTH])
        if fmt is not None and data[h + 3] not in formats:
            formats[data[h + 3]] = fmt
    length_of = np.zeros(256, dtype=np.int64)
    length_of[_DF_FMT_TYPE] = _DF_FMT_LENGTH
    for t, fmt in formats.items():
        if t != _DF_FMT_TYPE:
            length_of[t] = fmt.length
    length = length_of[types]
    ends = heads + length
    link = np.searchsorted(heads, ends)
    linked = (length > 0) & (link < heads.size) & (heads[np.minimum(link, max(heads.size - 1, 0))] == ends)
    nxt = np.where(linked, link, -1)
    resumable = (length > 0) & (linked | (ends >= n))
    m = heads.size

    def cut_short(pos: int) -> bool:
        tail = data[pos:]
        return (len(tail) < 3 and _DF_HEAD.startswith(tail)) or (tail[:2] == _DF_HEAD and length_of[tail[2]] > len(tail))

    chain, skips, truncated = _walk_chain(heads, ends, nxt, resumable, n, cut_short, start, drop_unlinked=True)
    taken = np.zeros(m, dtype=bool)
    taken[chain] = True
    # heads of types no FMT defines, inside the skipped runs (elsewhere they are payload bytes)
    unknown = 0
    if skips:
        unknown_heads = heads[length == 0]
        for at, count in skips:
            unknown += int(np.searchsorted(unknown_heads, at + count) - np.searchsorted(unknown_heads, at))
    offsets = {t: heads[idx] for t, idx in _groups(types, taken).items()}
    return offsets, formats, skips, unknown, truncated


def _read_dataflash(path: Path, data: bytes, wanted: dict[str, tuple[str, ...]], explicit: bool, start: int = 0) -> LogData:
    offsets, formats, skips, unknown, truncated = _walk_dataflash(data, start)
    buf = np.frombuffer(data, dtype=np.uint8)
    warnings = _skips_warning(skips, "DataFlash records")
    if truncated:
        warnings.append("the last record is cut short (truncated file): dropped")
    if unknown:
        warnings.append(f"{unknown} records of a type with no FMT skipped")
    if _DF_FMT_TYPE not in offsets:
        raise TelemetryError(f"{path} holds no DataFlash FMT record: not a readable DataFlash log")

    clock_off: list[NDArray[np.int64]] = []
    clock_t: list[FloatArray] = []
    decoded: list[tuple[str, int, _DfFormat, NDArray[np.int64], NDArray[Any]]] = []
    # the clock: every wanted record type with a time, and the usual carriers (else every timed type)
    timed = {t for t in offsets if t in formats and t != _DF_FMT_TYPE and _df_time_column(formats[t])}
    clock_types = {t for t in timed if formats[t].name in wanted or _DF_INSTANCES.get(formats[t].name, ("",))[0] in wanted} | {
        t for t in timed if formats[t].name in _DF_CLOCK
    } or timed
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
                clock_t.append(_df_column(buf, ends, fmt, time_col) * (US_TO_S if time_col == "TimeUS" else MS_TO_S))
            continue
        if base:
            rows = buf[(offs + 3)[:, None] + np.arange(fmt.length - 3)]
            record = rows.view(fmt.dtype).ravel()
            decoded.append((base, instance, fmt, offs, record))
            times = record[time_col] if time_col else None
        else:
            assert time_col is not None
            times = _df_column(buf, offs, fmt, time_col)
        if times is not None:
            clock_off.append(offs)
            clock_t.append(times.astype(np.float64) * (US_TO_S if time_col == "TimeUS" else MS_TO_S))
    clock = _Clock(
        np.concatenate(clock_off) if clock_off else np.zeros(0, dtype=np.int64),
        np.concatenate(clock_t) if clock_t else np.zeros(0),
    )

    pieces: dict[str, list[tuple[NDArray[np.int64], FloatArray, dict[str, NDArray[Any]]]]] = {}
    for base, instance, fmt, offs, record in decoded:
        time_col = _df_time_column(fmt)
        if time_col:
            t = record[time_col].astype(np.float64) * (US_TO_S if time_col == "TimeUS" else MS_TO_S)
        else:
            t = clock.fill(offs)
        key = base if base in wanted else fmt.name
        fields_wanted = wanted.get(key, ())
        fields: dict[str, NDArray[Any]] = {}
        for col in fields_wanted or fmt.columns:
            if col not in fmt.columns:
                continue
            char = fmt.formats[fmt.columns.index(col)]
            values = record[col]
            if values.dtype.kind == "S":
                fields[col] = _text(values)
            elif values.ndim == 2:
                fields[col] = values.astype(np.float64)
            else:
                factor = _DF_SCALE.get(char, 1.0) * _DATAFLASH_SI.get(key, {}).get(col, 1.0)
                with np.errstate(invalid="ignore"):  # signalling NaNs in damaged float fields
                    fields[col] = values.astype(np.float64) * factor
        if "I" in fmt.columns and fmt.name == base:
            inst = record["I"].astype(np.int64)
            for i in np.unique(inst).tolist():
                m = inst == i
                pieces.setdefault(f"{key}[{i}]", []).append((offs[m], t[m], {k: v[m] for k, v in fields.items()}))
        else:
            name = f"{key}[{instance}]" if key in _DF_MULTI else key
            pieces.setdefault(name, []).append((offs, t, fields))

    streams: dict[str, Stream] = {}
    for name, parts in pieces.items():
        offs = np.concatenate([p[0] for p in parts])
        order = np.argsort(offs, kind="stable")
        t = np.concatenate([p[1] for p in parts])[order]
        keys = [k for k in parts[0][2] if all(k in p[2] for p in parts)]
        fields = {k: np.concatenate([p[2][k] for p in parts])[order] for k in keys}
        streams[name] = Stream(t, fields, clock.segment(offs[order]))
    if explicit:
        for name in wanted:
            if not any(s == name or s.startswith(name + "[") for s in streams):
                warnings.append(f"no {name} records in the log")
    duration, clock_warnings = clock.duration_and_warnings()
    bad = len(skips)
    return LogData(path, "dataflash", duration, bad, warnings + clock_warnings, streams)


# ============================================================================================
# ULog (.ulg), through pyulog


class _ReadBudgetExceeded(RuntimeError):
    """pyulog kept reading far past the file's size: it loops on some corrupt files."""


class _Budgeted(io.BytesIO):
    """The file's bytes, refusing more than a few passes over them (pyulog can loop on corrupt data)."""

    def __init__(self, data: bytes) -> None:
        super().__init__(data)
        self.calls_left = 2 * len(data) + 10_000
        self.bytes_left = 8 * len(data) + (1 << 20)

    def read(self, size: int | None = -1, /) -> bytes:
        out = super().read(size)
        self.calls_left -= 1
        self.bytes_left -= len(out)
        if self.calls_left < 0 or self.bytes_left < 0:
            raise _ReadBudgetExceeded("it keeps re-reading the same bytes (corrupt file)")
        return out


def _read_ulog(path: Path, data: bytes, wanted: dict[str, tuple[str, ...]], explicit: bool, start: int = 0) -> LogData:
    try:
        from pyulog import ULog
    except ImportError as exc:  # pragma: no cover - pyulog is a dependency
        raise TelemetryError(f"reading the ULog {path} needs pyulog: {exc}") from exc
    said = io.StringIO()  # pyulog prints its complaints about corrupt data: keep them as warnings
    try:
        with contextlib.redirect_stdout(said):
            log = ULog(_Budgeted(data), message_name_filter_list=list(wanted), disable_str_exceptions=True)
    except Exception as exc:  # pyulog raises many kinds on a damaged file; the caller gets one
        raise TelemetryError(f"cannot read the ULog {path}: {type(exc).__name__}: {exc}") from exc
    warnings: list[str] = []
    lines = [line.strip() for line in said.getvalue().splitlines() if line.strip()]
    if lines:
        more = f" and {len(lines) - 1} more messages" if len(lines) > 1 else ""
        warnings.append(f"pyulog: {lines[0]}{more}")
    if getattr(log, "file_corruption", False):
        warnings.append("pyulog found corrupt data and skipped it")
    dropouts = getattr(log, "dropouts", [])
    if dropouts:
        total = sum(getattr(d, "duration", 0) for d in dropouts)
        warnings.append(f"{len(dropouts)} logging dropouts, {total} ms in all")
    streams: dict[str, Stream] = {}
    for item in log.data_list:
        name = item.name if item.multi_id == 0 else f"{item.name}[{item.multi_id}]"
        if "timestamp" not in item.data:
            continue
        t = np.asarray(item.data["timestamp"], dtype=np.float64) * US_TO_S
        fields_wanted = wanted.get(item.name, ())
        fields = {
            k: np.asarray(v, dtype=np.float64)
            for k, v in item.data.items()
            if k != "timestamp" and (not fields_wanted or k in fields_wanted) and np.asarray(v).dtype.kind in "biuf"
        }
        streams[name] = Stream(t, fields, np.zeros(t.size, dtype=np.int64))
    if explicit:
        for name in wanted:
            if not any(s == name or s.startswith(name + "[") for s in streams):
                warnings.append(f"no {name} messages in the log")
    first = float(getattr(log, "start_timestamp", 0))
    last = float(getattr(log, "last_timestamp", first))
    return LogData(path, "ulog", max(last - first, 0.0) * US_TO_S, 0, warnings, streams)


# ============================================================================================
# gearmon CSV tables (write_csv)

_CSV_STREAMS = {"att": "ATTITUDE", "pos": "GLOBAL_POSITION_INT", "hud": "VFR_HUD", "imu": "IMU"}
_CSV_STATE = ("armed", "mode", "landed_state")


def _read_csv(path: Path, data: bytes, wanted: dict[str, tuple[str, ...]], explicit: bool, start: int = 0) -> LogData:
    try:
        rows = list(csv.reader(io.StringIO(data.decode("utf-8"))))
        header = rows[0]
        table = np.array([[float(x) for x in row] for row in rows[1:] if row], dtype=np.float64).reshape(-1, len(header))
    except (UnicodeDecodeError, ValueError, IndexError) as exc:
        raise TelemetryError(f"cannot read the CSV table {path}: {exc}") from exc
    cols = {name: table[:, i] for i, name in enumerate(header)}
    t = cols["t_s"]
    groups: dict[str, dict[str, FloatArray]] = {"STATE": {k: cols[k] for k in _CSV_STATE if k in cols}}
    if "utc_s" in cols:
        groups["UTC"] = {"unix": cols["utc_s"]}
    for name, values in cols.items():
        prefix, _, rest = name.partition("_")
        if prefix in _CSV_STREAMS:
            groups.setdefault(_CSV_STREAMS[prefix], {})[rest.rsplit("_", 1)[0]] = values
        elif prefix == "gear":
            groups.setdefault(f"gear:{rest.rsplit('_', 1)[0]}", {})["acc"] = values
    streams: dict[str, Stream] = {}
    for name, fields in groups.items():
        if not fields:
            continue
        have = np.any(np.isfinite(np.column_stack(list(fields.values()))), axis=1)
        streams[name] = Stream(t[have], {k: v[have] for k, v in fields.items()}, np.zeros(int(have.sum()), dtype=np.int64))
    duration = float(t.max() - t.min()) if t.size else 0.0
    return LogData(path, "csv", duration, 0, [], streams)


# ============================================================================================
# detection and the public reader

_ULOG_MAGIC = b"ULog\x01\x12\x35"
#: A log's data begins at the first run of this many consecutive units: stamped MAVLink frames,
#: each starting where the previous ends, at least half of them CRC-valid (a message whose
#: definition changed since fails its CRC: the dronekit tlog's id 142), or DataFlash records of
#: types an FMT record defines. A shorter run that ends the file counts too. [-]
SYNC_RUN = 4
#: The run is searched for in this many first bytes of the file (leading garbage, a foreign header). [bytes]
SYNC_SEARCH = 1 << 20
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


def _find_start(data: bytes) -> tuple[str, int] | None:
    """The format and the offset where the log's data begins, None if no format matches.

    ULog and CSV by their first bytes; a DataFlash log or a tlog at the first run of ``SYNC_RUN``
    valid units, at byte 0 (a clean file: checked first, at no cost) or within the first
    ``SYNC_SEARCH`` bytes, the earlier of the two formats' runs.
    """
    if data.startswith(_ULOG_MAGIC):
        return "ulog", 0
    if data.startswith(b"t_s,"):
        return "csv", 0
    if _df_run(data, 0, {}):
        return "dataflash", 0
    if _tlog_run(data, 0):
        return "tlog", 0
    window = data[: SYNC_SEARCH + 512]
    lengths = _df_lengths(window)
    buf = np.frombuffer(window, dtype=np.uint8)[: SYNC_SEARCH + 2]
    found: tuple[str, int] | None = None
    if buf.size > 2:
        for h in np.flatnonzero((buf[:-2] == 0xA3) & (buf[1:-1] == 0x95)).tolist():
            if _df_run(data, h, lengths):
                found = ("dataflash", h)
                break
    limit = found[1] if found else SYNC_SEARCH
    body = buf[8 : limit + 8]
    for c in np.flatnonzero(((body == 0xFE) | (body == 0xFD)) & (buf[: body.size] == 0)).tolist():
        if _tlog_run(data, c):
            return "tlog", c
    return found


def detect_format(data: bytes) -> str | None:
    """The log format of a file from its content, None if none matches.

    Parameters
    ----------
    data
        The file's bytes (the first ``SYNC_SEARCH`` bytes suffice). [-]

    Returns
    -------
    str or None
        ``"ulog"`` (the ``ULog`` magic at byte 0), ``"csv"`` (a ``t_s,`` header), ``"dataflash"``
        (a run of ``SYNC_RUN`` consecutive records of types defined by FMT records) or ``"tlog"``
        (a run of ``SYNC_RUN`` consecutive CRC-valid MAVLink frames, each after its 8-byte stamp),
        the run at byte 0 or after leading bytes of another kind, whichever format's run comes
        first; a shorter run that ends the file counts.
    """
    found = _find_start(data)
    return found[0] if found else None


_READERS = {"tlog": _read_tlog, "dataflash": _read_dataflash, "ulog": _read_ulog, "csv": _read_csv}


def read_log(path: str | Path, messages: Mapping[str, Sequence[str]] | None = None) -> LogData:
    """Read a flight log, decoding only the messages asked for.

    Parameters
    ----------
    path
        A MAVLink ``.tlog``, an ArduPilot DataFlash ``.bin``, a PX4 ``.ulg`` or a gearmon CSV
        table; the format is recognised from the content, whatever the extension. [-]
    messages
        Message name -> fields to keep (an empty sequence keeps all). MAVLink and ULog names as
        sent; DataFlash names without instance (``IMU`` also reads ``IMU2``, ``IMU3``);
        ``NAMED_VALUE_FLOAT:<name>`` selects one named value. None reads
        :data:`DEFAULT_MESSAGES`. CSV tables are always read whole. [-]

    Returns
    -------
    LogData
        Streams on the autopilot clock in SI, boot segments, bad-packet count and warnings.

    Raises
    ------
    TelemetryError
        If the file cannot be read, is empty, or is none of the formats (the message names the file
        and the formats expected), or if ``messages`` is not a mapping of names to field names.
    """
    path = Path(path)
    wanted, explicit = _normalise(messages)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise TelemetryError(f"cannot read the log {path}: {exc.strerror or exc}") from exc
    if not data:
        raise TelemetryError(f"{path} is empty: expected a MAVLink .tlog, a DataFlash .bin, a ULog .ulg or a gearmon CSV")
    found = _find_start(data)
    if found is None:
        raise TelemetryError(
            f"{path} is not a flight log: expected a MAVLink .tlog ({SYNC_RUN} consecutive CRC-valid frames, each after "
            f"an 8-byte stamp), a DataFlash .bin ({SYNC_RUN} consecutive records of FMT-defined types), a ULog (the "
            f"'ULog' magic) or a gearmon CSV ('t_s,' header), none found in its first {min(len(data), SYNC_SEARCH)} "
            f"bytes; it starts {data[:12].hex(' ')}"
        )
    kind, start = found
    return _READERS[kind](path, data, wanted, explicit, start)
