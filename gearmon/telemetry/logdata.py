"""What a log reader returns, :class:`LogData` holding :class:`Stream` objects, and what every reader shares.

A :class:`Stream` holds one message type's records: autopilot time [s], fields in SI where the unit
is known, boot segment [-]. :class:`LogData` holds the streams of one log with its duration [s],
bad-packet count [-] and warnings. Beside them: the constants and helpers every format module uses
(``SYNC_RUN`` [-], ``MAX_LISTED`` [-], text decoding, the "no such message" warnings). No pymavlink
or pyulog here.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray

#: At most this many gaps or skips are listed one by one in the warnings. [-]
MAX_LISTED = 5
#: A log's data begins at the first run of this many consecutive units: stamped MAVLink frames,
#: each starting where the previous ends, at least half of them CRC-valid (a message whose
#: definition changed since fails its CRC: the dronekit tlog's id 142), or DataFlash records of
#: types an FMT record defines. A shorter run that ends the file counts too. [-]
SYNC_RUN = 4


#: How a :class:`Fields` entry becomes float64 SI on access: kept as it is (text, float64), cast, cast
#: and scaled, or MAVLink's heading (``UINT16_MAX``: unknown, NaN) scaled. [-]
_AS_IS, _CAST, _SCALE, _HEADING = 0, 1, 2, 3
_HDG_UNKNOWN = 65535


def _convert(raw: NDArray[Any], how: int, factor: float) -> NDArray[Any]:
    """A raw field in float64 SI: the same expressions, element by element, as a reader converting at once."""
    if how == _AS_IS:
        return raw
    if how == _HEADING:
        return np.where(raw == _HDG_UNKNOWN, np.nan, raw * factor)
    with np.errstate(invalid="ignore"):  # signalling NaNs in damaged float fields
        return raw.astype(np.float64) * factor if how == _SCALE else raw.astype(np.float64)


class Fields(Mapping[str, NDArray[Any]]):
    """A stream's fields kept as logged (int16 mG, float32, ...), each converted to float64 SI when read.

    ``fields[name]`` gives a new float64 array in SI (text fields as ``str`` arrays) computed from the
    logged values by the expression a reader would apply at once (cast, times the SI factor [SI per
    logged unit]): the values are those of an eager conversion, bit for bit, at a quarter to a half of
    its memory. :meth:`rows` converts only the rows asked for.
    """

    __slots__ = ("_entries",)

    def __init__(self) -> None:
        self._entries: dict[str, tuple[NDArray[Any], int, float]] = {}

    def put(self, name: str, raw: NDArray[Any], how: int = _AS_IS, factor: float = 1.0) -> None:
        """Keep ``raw`` under ``name``, to be converted by ``how`` (``_CAST``, ``_SCALE`` by ``factor``
        [SI per logged unit], ``_HEADING``, ``_AS_IS``) when read. [-]"""
        self._entries[name] = (raw, how, float(factor))

    def __getitem__(self, name: str) -> NDArray[Any]:
        raw, how, factor = self._entries[name]
        return _convert(raw, how, factor)

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    @property
    def nbytes(self) -> int:
        """Memory of the logged values held. [bytes]"""
        return sum(raw.nbytes for raw, _, _ in self._entries.values())

    def rows(self, index: Any) -> dict[str, NDArray[Any]]:
        """Every field at the rows ``index`` (a mask or indices) in float64 SI, converting only those rows."""
        return {name: _convert(raw[index], how, factor) for name, (raw, how, factor) in self._entries.items()}

    def subset(self, index: Any, drop: Iterable[str] = ()) -> Fields:
        """The rows ``index`` of every field (but ``drop``), still as logged. [-]"""
        out = Fields()
        skip = set(drop)
        for name, (raw, how, factor) in self._entries.items():
            if name not in skip:
                out._entries[name] = (raw if index is None else raw[index], how, factor)
        return out

    @staticmethod
    def concat(parts: list[Fields], order: NDArray[np.int64] | None, keys: list[str]) -> Fields:
        """The fields ``keys`` of ``parts`` one after the other, then taken in ``order``: as logged where
        every part logs a field alike (same type, conversion and factor), else converted first. [-]"""
        out = Fields()
        for key in keys:
            entries = [p._entries[key] for p in parts]
            alike = all((r.dtype, h, f) == (entries[0][0].dtype, entries[0][1], entries[0][2]) for r, h, f in entries)
            if alike:
                raw = np.concatenate([r for r, _, _ in entries])
                out._entries[key] = (raw if order is None else raw[order], entries[0][1], entries[0][2])
            else:
                values = np.concatenate([_convert(*e) for e in entries])
                out._entries[key] = (values if order is None else values[order], _AS_IS, 1.0)
        return out


def field_rows(fields: Mapping[str, NDArray[Any]], index: Any) -> dict[str, NDArray[Any]]:
    """The rows ``index`` of every field, in float64 SI (:meth:`Fields.rows` where the fields are kept as logged)."""
    if isinstance(fields, Fields):
        return fields.rows(index)
    return {k: v[index] for k, v in fields.items()}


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
        text fields as ``str`` arrays; the tlog and DataFlash readers give a :class:`Fields`, which
        keeps the logged values and converts each field when it is read. [SI]
    segment
        Boot segment of each record: 0 until the first autopilot reboot, then 1, ...; integers,
        from the tlog and DataFlash readers in the narrowest signed type that holds the count
        (int8 below 127 reboots). [-]
    info
        What a high-rate IMU stream is (:mod:`gearmon.telemetry.highrate`): ``kind``, nominal
        ``rate`` [Hz], the ``filter`` it went through ("" raw, ``"INS_ACCEL_FILTER 20 Hz"``,
        ``"unknown"``); empty for other streams. [-]
    """

    t: FloatArray
    fields: Mapping[str, NDArray[Any]] = field(default_factory=dict)
    segment: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    info: dict[str, Any] = field(default_factory=dict)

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
    #: The autopilot's parameters the log records (DataFlash PARM, ULog parameters), by name. [-]
    parameters: dict[str, float] = field(default_factory=dict)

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


def _text(values: NDArray[Any]) -> NDArray[np.str_]:
    """Fixed-width byte strings to str, cut at the first NUL, undecodable bytes replaced."""
    return np.array([bytes(v).split(b"\0", 1)[0].decode("utf-8", "replace") for v in values.tolist()], dtype=np.str_)


def _absent(wanted: Iterable[str], streams: Iterable[str], what: str, found: Callable[[str], bool] | None = None) -> list[str]:
    """``no <name> <what> in the log`` for each wanted name no stream carries.

    By default a name is found as a stream or as an instance of one (``IMU`` in ``IMU[0]``);
    ``found`` replaces that test.
    """
    names = list(streams)
    if found is None:

        def found(name: str) -> bool:
            return any(s == name or s.startswith(name + "[") for s in names)

    return [f"no {name} {what} in the log" for name in wanted if not found(name)]
