"""Time :func:`gearmon.telemetry.readers.read_log` against pymavlink's ``recv_match`` loop.

Usage: ``python scripts/bench_readers.py [LOG ...]`` (default: the .tlog and .bin files in
``../shared/logs``). For each log, both sides extract the same message types: ``read_log`` with its
default set, pymavlink with ``mavutil.mavlink_connection(path).recv_match(type=[...])`` over the
names of those types (DataFlash: also the old ``IMU2``/``IMU3``/``ACC1``.. names). Each side is
timed as the best of ``repeat`` runs (wall clock, warm file cache).

With ``--memory`` each log is also read once in a fresh process and the reader's working set is
given: the peak resident set during ``read_log`` minus the resident set before it [bytes] (the
file's own bytes, read whole, count in it), and its ratio to the file's size (issue 25 asks for at
most 1.5).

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

LOGS = Path(__file__).resolve().parents[1].parent / "shared" / "logs"
#: DataFlash record names pymavlink needs for the instances read_log gathers under one name.
OLD_INSTANCES = {"IMU": ("IMU2", "IMU3"), "ACC": ("ACC1", "ACC2", "ACC3"), "GYR": ("GYR1", "GYR2", "GYR3")}
#: ``--memory``: one read in a fresh process, the high-water mark of its resident set (VmHWM) after
#: it minus the resident set before it (Linux /proc; the high-water mark reset first).
#: The code the readers load lazily (pymavlink's dialect, pyulog) is imported first: its pages are
#: the program's, not the log's working set (a cold process reading a 2.7 MB tlog adds 15 MB of
#: them). Then the peak of Python's allocations (tracemalloc) over the same read.
_MEMORY_PROBE = """
import sys, tracemalloc
from pathlib import Path
from gearmon.telemetry.readers import read_log
from gearmon.telemetry.tlog import _mav_defs
import pyulog
_mav_defs()
def kb(key):
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith(key))
with open("/proc/self/clear_refs", "w") as f:
    f.write("5")
before = kb("VmRSS")
log = read_log(Path(sys.argv[1]))
rss = (kb("VmHWM") - before) * 1024
del log
tracemalloc.start()
log = read_log(Path(sys.argv[1]))
print(rss, tracemalloc.get_traced_memory()[1])
"""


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


def working_set(path: Path) -> tuple[int, int]:
    """One ``read_log`` of ``path`` in a fresh process (the readers' code imported first): the peak
    resident set minus the set before it, and the peak of Python's allocations in a second read
    (tracemalloc; a mapped file's pages are not allocations). [bytes]"""
    import subprocess

    out = subprocess.run([sys.executable, "-c", _MEMORY_PROBE, str(path)], capture_output=True, text=True, check=True)
    rss, traced = out.stdout.strip().splitlines()[-1].split()
    return int(rss), int(traced)


def bench_readers(
    paths: Sequence[str | Path] | None = None, repeat: int = 3, damaged: bool = False, memory: bool = False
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
        Also measure the reader's working set (:func:`working_set`). [-]

    Returns
    -------
    list of dict
        Per log: ``log``, ``format``, ``read_log_s`` [s], ``recv_match_s`` [s], ``speedup`` [-],
        ``read_log_records`` and ``recv_match_records`` (records of the types asked for) [-];
        with ``damaged``, ``damaged_read_log_s`` [s] and ``damaged_records`` [-]; with ``memory``,
        ``working_set_bytes`` and ``traced_peak_bytes`` [bytes], ``working_set_ratio`` and
        ``traced_peak_ratio`` (to the file's size) [-].
    """
    if paths is None:
        paths = sorted(p for p in LOGS.glob("*") if p.suffix in (".tlog", ".bin"))
    rows = []
    for path in map(Path, paths):
        t_ours, data = _best(repeat, read_log, path)
        types = _pymavlink_types(data.format)
        t_theirs, count = _best(repeat, _recv_match, path, types)
        ours = sum(len(s) for s in data.streams.values())
        row: dict[str, Any] = {
            "log": path.name,
            "format": data.format,
            "read_log_s": t_ours,
            "recv_match_s": t_theirs,
            "speedup": t_theirs / t_ours,
            "read_log_records": ours,
            "recv_match_records": count,
        }
        if damaged:
            with tempfile.TemporaryDirectory() as tmp:
                copy = Path(tmp) / path.name
                copy.write_bytes(damaged_copy(path.read_bytes(), data.format))
                t_damaged, read = _best(repeat, read_log, copy)
            row["damaged_read_log_s"] = t_damaged
            row["damaged_records"] = sum(len(s) for s in read.streams.values())
        if memory:
            row["working_set_bytes"], row["traced_peak_bytes"] = working_set(path)
            row["working_set_ratio"] = row["working_set_bytes"] / path.stat().st_size
            row["traced_peak_ratio"] = row["traced_peak_bytes"] / path.stat().st_size
        rows.append(row)
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    """Print one row per log (or, with ``--json``, one JSON list); exit 1 with a message on a bad log."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument(
        "logs", nargs="*", metavar="LOG", help="logs to time (default: the .tlog and .bin files in ../shared/logs)"
    )
    parser.add_argument("--repeat", type=int, default=3, help="runs per side, the fastest counts (default 3)")
    parser.add_argument("--json", action="store_true", help="print the rows as one JSON list")
    parser.add_argument("--damaged", action="store_true", help="also time read_log on a damaged copy of each log")
    parser.add_argument("--memory", action="store_true", help="also measure read_log's working set in a fresh process")
    args = parser.parse_args(argv)
    try:
        rows = bench_readers(args.logs or None, args.repeat, args.damaged, args.memory)
    except GearmonError as exc:
        print(f"bench_readers.py: error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    for row in rows:
        print(
            f"{row['log']:45s} {row['format']:9s} read_log {row['read_log_s'] * 1e3:8.1f} ms   "
            f"recv_match {row['recv_match_s'] * 1e3:8.1f} ms   x{row['speedup']:6.1f}   "
            f"records {row['read_log_records']} / {row['recv_match_records']}"
            + (
                f"   damaged {row['damaged_read_log_s'] * 1e3:8.1f} ms, {row['damaged_records']} records"
                if "damaged_read_log_s" in row
                else ""
            )
            + (
                f"   working set x{row['working_set_ratio']:.2f} the file (allocations x{row['traced_peak_ratio']:.2f})"
                if "working_set_ratio" in row
                else ""
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
