"""Time :func:`gearmon.telemetry.readers.read_log` against pymavlink's ``recv_match`` loop.

Usage: ``python scripts/bench_readers.py [LOG ...]`` (default: the .tlog and .bin files in
``../shared/logs``). For each log, both sides extract the same message types: ``read_log`` with its
default set, pymavlink with ``mavutil.mavlink_connection(path).recv_match(type=[...])`` over the
names of those types (DataFlash: also the old ``IMU2``/``IMU3``/``ACC1``.. names). Each side is
timed as the best of ``repeat`` runs (wall clock, warm file cache).

With ``--memory`` each log is also read once in a fresh process (``bench_common.peak_rss``): the
child's peak resident set (``ru_maxrss``, the interpreter and its imports included) and that peak
minus the resident set just before ``read_log`` (the imports and a warm-up read of the file's first
64 KiB done: the read's own working set, the file's mapped pages included), each over the file's
size (issues 25 and 28 ask for at most 1.5); with ``--analyze`` the same for ``analyze_log``.
``--memory-only`` measures without timing (the large built logs: pymavlink takes minutes on them).

With ``--damaged`` each log is also read as a damaged copy in a temporary folder (a tlog after 100
random bytes, a DataFlash log in a 64-byte foreign header with a 44-byte foreign block every
4 KiB: docs/readers.md) and ``read_log``'s time on it is given beside the clean one: the cost of
recognising and resynchronising, which a clean file never pays.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gearmon.core.errors import GearmonError
from gearmon.telemetry.readers import DATAFLASH_DEFAULTS, MAVLINK_DEFAULTS, read_log

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_common import peak_rss  # the shared child-process measure, beside this file

LOGS = Path(__file__).resolve().parents[1].parent / "shared" / "logs"
#: DataFlash record names pymavlink needs for the instances read_log gathers under one name.
OLD_INSTANCES = {"IMU": ("IMU2", "IMU3"), "ACC": ("ACC1", "ACC2", "ACC3"), "GYR": ("GYR1", "GYR2", "GYR3")}


def _pymavlink_types(fmt: str) -> list[str]:
    if fmt == "tlog":
        return list(MAVLINK_DEFAULTS)
    names = list(DATAFLASH_DEFAULTS)
    for base, olds in OLD_INSTANCES.items():
        if base in names:
            names += olds
    return names


def _recv_match(path: Path, types: list[str]) -> int:
    from pymavlink import mavutil

    log = mavutil.mavlink_connection(str(path))
    count = 0
    while log.recv_match(type=types) is not None:
        count += 1
    log.close()
    return count


def _best(repeat: int, fn: Any, *args: Any) -> tuple[float, Any]:
    best, out = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn(*args)
        best = min(best, time.perf_counter() - start)
    return best, out


#: The damaged copies of ``--damaged``: leading garbage (tlog), a transfer framing (DataFlash). [bytes]
GARBAGE = 100
FOREIGN_HEADER, FOREIGN_BLOCK, FOREIGN_EVERY = 64, 44, 4096


def damaged_copy(data: bytes, fmt: str, seed: int = 1) -> bytes:
    """A tlog after ``GARBAGE`` random bytes; a DataFlash log in a foreign header and blocks."""
    rng = np.random.default_rng(seed)
    if fmt != "dataflash":
        return rng.integers(0, 256, GARBAGE, dtype=np.uint8).tobytes() + data
    out = bytearray(rng.integers(0, 256, FOREIGN_HEADER, dtype=np.uint8).tobytes())
    for at in range(0, len(data), FOREIGN_EVERY):
        if at:
            out += rng.integers(0, 256, FOREIGN_BLOCK, dtype=np.uint8).tobytes()
        out += data[at : at + FOREIGN_EVERY]
    return bytes(out)


def memory_rows(path: Path, analyze: bool = False) -> dict[str, Any]:
    """``bench_common.peak_rss`` of ``read_log`` (and of ``analyze_log`` with ``analyze``) on one log,
    warm and cold (no warm-up read: the code numpy loads on first use counts in the increment). [-]"""
    row: dict[str, Any] = {"read_memory": peak_rss(path, "read"), "read_memory_cold": peak_rss(path, "read", warm=0)}
    if analyze:
        row["analyze_memory"] = peak_rss(path, "analyze")
    return row


def bench_readers(
    paths: Sequence[str | Path] | None = None,
    repeat: int = 3,
    damaged: bool = False,
    memory: bool = False,
    analyze: bool = False,
    timing: bool = True,
) -> list[dict[str, Any]]:
    """Time read_log and a pymavlink recv_match loop over the same message types on each log.

    Parameters
    ----------
    paths
        Logs to time; None takes every .tlog and .bin in ``../shared/logs``. [-]
    repeat
        Runs per side; the fastest counts. [-]
    damaged
        Also time ``read_log`` on a damaged copy of each log (:func:`damaged_copy`). [-]
    memory
        Also measure ``read_log``'s peak resident set in a fresh process (:func:`memory_rows`). [-]
    analyze
        With ``memory``, also ``analyze_log``'s. [-]
    timing
        Time the two sides (False: the memory figures only). [-]

    Returns
    -------
    list of dict
        Per log: ``log``, ``format``, ``bytes``; with ``timing`` ``read_log_s`` [s],
        ``recv_match_s`` [s], ``speedup`` [-], ``read_log_records`` and ``recv_match_records``
        (records of the types asked for) [-]; with ``damaged``, ``damaged_read_log_s`` [s] and
        ``damaged_records`` [-]; with ``memory``, ``read_memory`` and ``read_memory_cold`` (and
        ``analyze_memory``): ``bench_common.peak_rss``'s figures [bytes, -].
    """
    if paths is None:
        paths = sorted(p for p in LOGS.glob("*") if p.suffix in (".tlog", ".bin"))
    rows = []
    for path in map(Path, paths):
        row: dict[str, Any] = {"log": path.name, "bytes": path.stat().st_size}
        if timing or damaged:
            t_ours, data = _best(repeat, read_log, path)
            row["format"] = data.format
            row["read_log_s"] = t_ours
            row["read_log_records"] = sum(len(s) for s in data.streams.values())
        if timing:
            t_theirs, count = _best(repeat, _recv_match, path, _pymavlink_types(row["format"]))
            row.update(recv_match_s=t_theirs, speedup=t_theirs / row["read_log_s"], recv_match_records=count)
        if damaged:
            with tempfile.TemporaryDirectory() as tmp:
                copy = Path(tmp) / path.name
                copy.write_bytes(damaged_copy(path.read_bytes(), row["format"]))
                t_damaged, read = _best(repeat, read_log, copy)
            row["damaged_read_log_s"] = t_damaged
            row["damaged_records"] = sum(len(s) for s in read.streams.values())
        if memory:
            row.update(memory_rows(path, analyze))
        rows.append(row)
    return rows


def _memory_text(row: dict[str, Any]) -> str:
    parts = []
    for key, label in (("read_memory", "read"), ("read_memory_cold", "read cold"), ("analyze_memory", "analyze")):
        if key in row:
            m = row[key]
            peak = f"peak {m['peak_bytes'] / 1e6:.1f} MB = x{m['peak_ratio']:.2f}"
            over = f"over the {m['baseline_bytes'] / 1e6:.1f} MB baseline {m['increment_bytes'] / 1e6:.1f} MB"
            parts.append(f"{label}: {peak}, {over} = x{m['increment_ratio']:.2f}")
    return ("   " + "; ".join(parts)) if parts else ""


def main(argv: Sequence[str] | None = None) -> int:
    """Print one row per log (or, with ``--json``, one JSON list); exit 1 with a message on a bad log."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument(
        "logs", nargs="*", metavar="LOG", help="logs to time (default: the .tlog and .bin files in ../shared/logs)"
    )
    parser.add_argument("--repeat", type=int, default=3, help="runs per side, the fastest counts (default 3)")
    parser.add_argument("--json", action="store_true", help="print the rows as one JSON list")
    parser.add_argument("--damaged", action="store_true", help="also time read_log on a damaged copy of each log")
    parser.add_argument("--memory", action="store_true", help="also measure read_log's peak resident set in a fresh process")
    parser.add_argument("--analyze", action="store_true", help="with --memory: also analyze_log's peak resident set")
    parser.add_argument("--memory-only", action="store_true", help="the memory figures only, no timing (implies --memory)")
    args = parser.parse_args(argv)
    try:
        rows = bench_readers(
            args.logs or None, args.repeat, args.damaged, args.memory or args.memory_only, args.analyze, not args.memory_only
        )
    except GearmonError as exc:
        print(f"bench_readers.py: error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    for row in rows:
        timing = (
            f" {row['format']:9s} read_log {row['read_log_s'] * 1e3:8.1f} ms   recv_match {row['recv_match_s'] * 1e3:8.1f} ms"
            f"   x{row['speedup']:6.1f}   records {row['read_log_records']} / {row['recv_match_records']}"
            if "speedup" in row
            else f" {row['bytes'] / 1e6:8.1f} MB"
        )
        damaged = (
            f"   damaged {row['damaged_read_log_s'] * 1e3:8.1f} ms, {row['damaged_records']} records"
            if "damaged_read_log_s" in row
            else ""
        )
        print(f"{row['log']:45s}{timing}{damaged}{_memory_text(row)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
