"""Flight-log reading behind one call: :func:`read_log` picks the format by content and dispatches.

:func:`read_log` recognises the format from the file's content (never its extension): a magic,
or the first run of ``SYNC_RUN`` [-] valid frames or records within the first ``SYNC_SEARCH``
[bytes], after whatever leading bytes; the reader of that format decodes only the messages asked
for into numpy arrays on the autopilot clock [s], in SI, and returns a :class:`LogData`. One module
per format: :mod:`~gearmon.telemetry.tlog` (MAVLink ``.tlog``, CRC included),
:mod:`~gearmon.telemetry.dataflash` (ArduPilot ``.bin``), :mod:`~gearmon.telemetry.ulog` (PX4
``.ulg``) and :mod:`~gearmon.telemetry.csvlog` (gearmon CSV), over :mod:`~gearmon.telemetry.logdata`
(the results), :mod:`~gearmon.telemetry.clock` (boot segments, gaps) and
:mod:`~gearmon.telemetry.walk` (the byte walk). The names other modules import from here stay
importable here. ``docs/readers.md`` lists the formats, the default messages, the units converted,
segments, bad packets and warnings.
"""

from __future__ import annotations

import mmap
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gearmon.core.errors import TelemetryError
from gearmon.telemetry.clock import GAP, REBOOT_CONFIRM, REBOOT_DROP
from gearmon.telemetry.csvlog import _read_csv
from gearmon.telemetry.dataflash import (
    _DF_FMT_LENGTH,
    _DF_FMT_TYPE,
    DATAFLASH_DEFAULTS,
    _df_column,
    _df_lengths,
    _df_run,
    _df_time_column,
    _read_dataflash,
    _walk_dataflash,
)
from gearmon.telemetry.logdata import MAX_LISTED, SYNC_RUN, LogData, Stream
from gearmon.telemetry.tlog import MAVLINK_DEFAULTS, MAVLINK_SI, SYNC_STAMP_SPAN, _tlog_run
from gearmon.telemetry.tlog_streams import _read_tlog
from gearmon.telemetry.ulog import _ULOG_MAGIC, ULOG_DEFAULTS, _read_ulog

# the public names, and the private ones that scripts import from here (scripts/bench_analyze.py)
__all__ = [
    "DATAFLASH_DEFAULTS",
    "DEFAULT_MESSAGES",
    "FORMATS",
    "GAP",
    "MAVLINK_DEFAULTS",
    "MAVLINK_SI",
    "MAX_LISTED",
    "REBOOT_CONFIRM",
    "REBOOT_DROP",
    "SYNC_RUN",
    "SYNC_SEARCH",
    "SYNC_STAMP_SPAN",
    "ULOG_DEFAULTS",
    "_DF_FMT_LENGTH",
    "_DF_FMT_TYPE",
    "LogData",
    "Stream",
    "_df_column",
    "_df_time_column",
    "_walk_dataflash",
    "detect_format",
    "read_log",
]

#: Formats :func:`read_log` recognises. [-]
FORMATS = ("tlog", "dataflash", "ulog", "csv")

#: What ``read_log`` decodes when given no ``messages``: the three formats' default sets; each reader takes its own.
DEFAULT_MESSAGES: dict[str, tuple[str, ...]] = MAVLINK_DEFAULTS | DATAFLASH_DEFAULTS | ULOG_DEFAULTS

#: The run is searched for in this many first bytes of the file (leading garbage, a foreign header). [bytes]
SYNC_SEARCH = 1 << 20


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
        with path.open("rb") as f:
            head = f.read(_HEAD_BYTES)
            mapped = _mapped(f) if len(head) == _HEAD_BYTES else None
    except OSError as exc:
        raise TelemetryError(f"cannot read the log {path}: {exc.strerror or exc}") from exc
    if not head:
        raise TelemetryError(f"{path} is empty: expected a MAVLink .tlog, a DataFlash .bin, a ULog .ulg or a gearmon CSV")
    found = _find_start(head)  # a run that starts in the search window ends in the head
    if found is None:
        raise TelemetryError(
            f"{path} is not a flight log: expected a MAVLink .tlog ({SYNC_RUN} consecutive CRC-valid frames, each after "
            f"an 8-byte stamp), a DataFlash .bin ({SYNC_RUN} consecutive records of FMT-defined types), a ULog (the "
            f"'ULog' magic) or a gearmon CSV ('t_s,' header), none found in its first {min(len(head), SYNC_SEARCH)} "
            f"bytes; it starts {head[:12].hex(' ')}"
        )
    kind, start = found
    whole = len(head) < _HEAD_BYTES  # the head is the whole file
    data = head if whole else b""
    del head  # 1 MiB: not held beside the map or the bytes read whole
    if kind in ("dataflash", "tlog") and mapped is not None:
        # a DataFlash log or a tlog is read from a map of the file, its pages let go as the reader
        # passes them (docs/readers.md, "Memory"); the other formats read the bytes whole
        try:
            return _READERS[kind](path, mapped, wanted, explicit, start)
        finally:
            _unmap(mapped)
    if mapped is not None:
        _unmap(mapped)
    try:
        data = data if whole else path.read_bytes()
    except OSError as exc:
        raise TelemetryError(f"cannot read the log {path}: {exc.strerror or exc}") from exc
    return _READERS[kind](path, data, wanted, explicit, start)


#: The bytes read first to recognise the format: the search window and room for a run in it. [bytes]
_HEAD_BYTES = SYNC_SEARCH + (1 << 13)


def _mapped(f: Any) -> mmap.mmap | None:
    """A read-only map of the open file, None where the system gives none (then the bytes are read)."""
    try:
        return mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
    except (OSError, ValueError):
        return None


def _unmap(mapped: mmap.mmap) -> None:
    try:
        mapped.close()
    except BufferError:  # a view on it still alive: the map goes with its last view
        pass
