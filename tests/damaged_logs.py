"""Damaged copies of real logs, and what an independent reader says they hold (shared by the tests).

The damage is what real download and transfer tools do to logs: a recording that starts in the
middle of a frame, garbage or damaged frames before the first good one, a foreign header and
foreign blocks inserted into a DataFlash log (a transfer tool's framing). Every expectation comes
from pymavlink's own reading of the clean file (where each record or frame starts and ends, and
its type) and the known insertion offsets: a record or frame that an insertion falls inside is
destroyed, every other one must be read. Nothing here imports gearmon's readers.
"""

from __future__ import annotations

import collections
from collections.abc import Iterable, Mapping, Sequence, Sized
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Size of the foreign header and of each foreign block, and the block spacing, of the transfer
#: framing the issue describes (44-byte blocks every 4 KiB after a 64-byte header). [bytes]
FOREIGN_HEADER = 64
FOREIGN_BLOCK = 44
FOREIGN_EVERY = 4096


@dataclass(frozen=True)
class Unit:
    """One record (DataFlash) or stamped frame (tlog) as pymavlink reads it from a clean file.

    Attributes
    ----------
    start, end : int
        Byte offsets: the record's first byte (tlog: the stamp's) and one past its last. [bytes]
    kind : str
        pymavlink's message type; ``HEARTBEAT(GCS)`` for a ground station's heartbeat. [-]
    defines : str or None
        For a DataFlash FMT record, the name of the type it defines. [-]
    """

    start: int
    end: int
    kind: str
    defines: str | None = None


def dataflash_units(path: Path) -> list[Unit]:
    """pymavlink's unfiltered reading of a clean DataFlash log, record by record, with offsets."""
    from pymavlink import DFReader

    reader = DFReader.DFReader_binary(str(path), zero_time_base=True)
    out = []
    while True:
        start = reader.offset
        msg = reader.recv_msg()
        if msg is None:
            break
        kind = msg.get_type()
        out.append(Unit(start, reader.offset, kind, getattr(msg, "Name", None) if kind == "FMT" else None))
    return out


def tlog_units(path: Path) -> list[Unit]:
    """pymavlink's unfiltered reading of a clean tlog, frame by frame (each after its 8-byte stamp)."""
    from pymavlink import mavutil

    conn = mavutil.mavlink_connection(str(path))
    out, start = [], 0
    while (msg := conn.recv_msg()) is not None:
        end = conn.f.tell()
        kind = msg.get_type()
        if kind == "HEARTBEAT" and (msg.type == 6 or msg.autopilot == 8):
            kind = "HEARTBEAT(GCS)"
        out.append(Unit(start, end, kind))
        start = end
    conn.close()
    return out


def pymavlink_counts(path: Path) -> collections.Counter[str] | None:
    """Messages per type in pymavlink's unfiltered reading of any file (damaged ones included);
    None where pymavlink itself fails on the damage (it raises on a foreign block that its
    DataFlash reader takes for an FMT record with an unknown format character)."""
    from pymavlink import mavutil

    counts: collections.Counter[str] = collections.Counter()
    try:
        conn = mavutil.mavlink_connection(str(path))
        while (msg := conn.recv_msg()) is not None:
            kind = msg.get_type()
            if kind == "HEARTBEAT" and (msg.type == 6 or msg.autopilot == 8):
                kind = "HEARTBEAT(GCS)"
            counts[kind] += 1
        conn.close()
    except Exception:  # pymavlink raises bare Exception and KeyError on damaged FMT records
        return None
    return counts


def insert(data: bytes, blocks: Iterable[tuple[int, bytes]]) -> bytes:
    """``data`` with each ``(offset, block)`` inserted at that offset of the original bytes."""
    out = bytearray()
    last = 0
    for at, block in sorted(blocks, key=lambda b: b[0]):
        out += data[last:at] + block
        last = at
    return bytes(out + data[last:])


def random_bytes(seed: int, size: int) -> bytes:
    """``size`` seeded uniformly random bytes. [-]"""
    return np.random.default_rng(seed).integers(0, 256, size, dtype=np.uint8).tobytes()


def transfer_framing(data: bytes, seed: int) -> tuple[bytes, list[int]]:
    """A DataFlash log as a transfer tool frames it: a foreign header, then a foreign block after
    every ``FOREIGN_EVERY`` bytes of the log. Returns the framed bytes and the insertion offsets
    (in the original log) of the header and each block."""
    offsets = [0, *range(FOREIGN_EVERY, len(data), FOREIGN_EVERY)]
    blocks = [(at, random_bytes(seed + i, FOREIGN_HEADER if at == 0 else FOREIGN_BLOCK)) for i, at in enumerate(offsets)]
    return insert(data, blocks), offsets


def hit(unit: Unit, offsets: Sequence[int], boundary_counts: bool) -> bool:
    """Whether an insertion destroys ``unit``: it falls inside it, or (``boundary_counts``) right at
    its end or one byte on (between the next record's two head bytes ``A3 95``): no record then
    starts where this one ends, and without a CRC a reader cannot tell whether the foreign bytes
    began inside it."""
    return any(unit.start < at < unit.end or (boundary_counts and unit.end <= at <= unit.end + 1) for at in offsets)


def expected_counts(
    units: Sequence[Unit], offsets: Sequence[int], surviving: Mapping[str, int] | None, dataflash: bool
) -> collections.Counter[str]:
    """Records per type a reader must keep from the damaged file: every clean unit not destroyed.

    DataFlash has no CRC, so a record followed directly by foreign bytes counts as destroyed too;
    a type whose FMT record was destroyed is lost altogether, as pymavlink's own reading of the
    damaged file shows (``surviving``: its counts there; None where pymavlink failed: then the
    types whose FMT record no insertion hit).
    """
    if dataflash and surviving is None:
        surviving = {u.defines: 1 for u in units if u.kind == "FMT" and u.defines and not hit(u, offsets, True)}
        surviving |= {"IMU2": surviving.get("IMU2", 0), "FMT": 1}
    out: collections.Counter[str] = collections.Counter()
    for unit in units:
        if unit.kind == "BAD_DATA" or hit(unit, offsets, boundary_counts=dataflash):
            continue
        if dataflash and surviving is not None and not surviving.get(unit.kind):
            continue
        out[unit.kind] += 1
    return out


def gearmon_counts(streams: Mapping[str, Sized], old_instances: bool) -> collections.Counter[str]:
    """Records per pymavlink type of gearmon's streams (``IMU[1]`` is ``IMU2`` in old DataFlash
    logs, ``NAMED_VALUE_FLOAT:<name>`` is ``NAMED_VALUE_FLOAT``)."""
    out: collections.Counter[str] = collections.Counter()
    for name, stream in streams.items():
        base = name.split("[", 1)[0].split(":", 1)[0]
        if base == "IMU" and old_instances:
            base = {"IMU[0]": "IMU", "IMU[1]": "IMU2", "IMU[2]": "IMU3"}[name]
        out[base] += len(stream)
    return out
