#!/usr/bin/env python
"""Time the end-to-end analysis of a DataFlash log of at least 100 MB against pymavlink.

This is a benchmark, not a test: it reports timings, the ratio to the baseline and whether the
target is met, and exits 0 whatever the figures are (non-zero only on an error).

Workload
--------
A DataFlash log built in a temporary folder by :func:`build_dataflash` from a real one
(``../shared/logs/beastayyg_sample.bin``, ArduCopter 3.6.4, 781 s, two landings): its FMT records
once, then its records repeated until the file reaches ``--size-mb`` MiB (default 100), each
repeat's TimeUS/TimeMS shifted by (the source's clock span + 1 s) so that the clock keeps rising
(one boot). On it, each timed as the median of ``--repeat`` runs (``time.perf_counter``):

* ``read_log``: ``gearmon.telemetry.readers.read_log(path)`` with its default messages;
* ``analyze``: ``gearmon.pipeline.analyze.analyze_log(path)`` end to end, no airframe (landings and
  hard-landing figures only). Target: at most 10 s on at least 100 MB.

With ``--memory``, each of the two also runs once in a fresh process for its peak resident set
(``bench_common.peak_rss``: ``ru_maxrss``, the interpreter and imports included, and that peak over
the resident set just before the call; issue 28 asks for at most 1.5x the file).

Baseline: pymavlink's ``mavutil.mavlink_connection(path)`` and a ``recv_match(type=[IMU, IMU2,
CTUN, EV, BARO, ATT])`` loop over the real source log, scaled by bytes to the built log's size (its
cost is linear in the bytes: ``--baseline-on-built`` also times one pass over the built log itself
to check the scaling).

Check: the built log must hold two EV records with Id 18 (LAND_COMPLETE) per repeat, as read by
``read_log``, and ``analyze_log`` must find two landings per repeat.

Usage::

    python scripts/bench_analyze.py            # table on stdout
    python scripts/bench_analyze.py --json     # one JSON object on stdout (progress on stderr)
    python scripts/bench_analyze.py --quick    # smoke run: 5 MiB, 1 repeat
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.errors import GearmonError
from gearmon.telemetry.readers import _DF_FMT_LENGTH, _DF_FMT_TYPE, _df_column, _df_time_column, _walk_dataflash, read_log

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench  # scripts/bench.py, beside this file: the shared machine block
from bench_common import peak_rss, time_median  # the shared timer and memory probe, beside this file

LOGS = Path(__file__).resolve().parents[1].parent / "shared" / "logs"
SOURCE = LOGS / "beastayyg_sample.bin"
#: Landings in the source log, each followed by EV 17, 18 (LAND_COMPLETE), 11 (README of ../shared/logs). [-]
SOURCE_LANDINGS = 2
LAND_COMPLETE = 18

MIB = 1 << 20
DEFAULT_SIZE_MB = 100.0
QUICK_SIZE_MB = 5.0
#: The acceptance: a log of at least this many bytes analysed end to end in at most TARGET_SECONDS. [B]
TARGET_BYTES = 100_000_000
TARGET_SECONDS = 10.0
#: Clock gap between the last record of one repeat and the first of the next. [us]
REPEAT_GAP_US = 1_000_000
#: Ticks of the time columns: TimeUS in microseconds, TimeMS in milliseconds. [us]
TICK_US = {"TimeUS": 1, "TimeMS": 1000}
#: Record types of the pymavlink baseline: what the analysis needs (IMU2 is the old second instance).
BASELINE_TYPES = ["IMU", "IMU2", "CTUN", "EV", "BARO", "ATT"]
#: The baseline's pass over the 1 MB source takes about 0.1 s and is scaled ~100x: its median takes at
#: least this many runs, whatever ``--repeat`` (3 runs varied by 50 % on the 2-core VM). [-]
BASELINE_MIN_RUNS = 9


# -- the builder ----------------------------------------------------------------------------------
def _gather(buf: NDArray[np.uint8], starts: NDArray[np.int64], lengths: NDArray[np.int64]) -> NDArray[np.uint8]:
    """The bytes of the records at ``starts`` (each ``lengths`` long), one after the other."""
    out_starts = np.cumsum(lengths) - lengths
    index = np.arange(int(lengths.sum()), dtype=np.int64) + np.repeat(starts - out_starts, lengths)
    return buf[index]


def _record_chain(data: bytes, source: Path) -> tuple[Any, ...]:
    """Every record of a DataFlash log's chain in file order: ``(buf, formats, starts, types, lengths,
    time_col, timed_types)``, with each type's time column (None: untimed) and the timed types.

    Raises ValueError without an FMT record or a timed record.
    """
    offsets, formats, _skips, _unknown, _truncated = _walk_dataflash(data)
    if _DF_FMT_TYPE not in offsets:
        raise ValueError(f"{source} holds no DataFlash FMT record")
    buf = np.frombuffer(data, dtype=np.uint8)

    # every record of the chain in file order: start, type, length, time column
    types = sorted(offsets)
    starts = np.concatenate([offsets[t] for t in types])
    typ = np.concatenate([np.full(offsets[t].size, t, dtype=np.int64) for t in types])
    order = np.argsort(starts, kind="stable")
    starts, typ = starts[order], typ[order]
    length_of = {t: _DF_FMT_LENGTH if t == _DF_FMT_TYPE else formats[t].length for t in types}
    time_col = {t: _df_time_column(formats[t]) for t in types if t != _DF_FMT_TYPE}
    lengths = np.array([length_of[t] for t in types], dtype=np.int64)[np.searchsorted(types, typ)]
    timed_types = [t for t, c in time_col.items() if c]
    if not np.isin(typ, timed_types).any():
        raise ValueError(f"{source} holds no record with a TimeUS or TimeMS clock")
    return buf, formats, starts, typ, lengths, time_col, timed_types


def _time_groups(
    buf: NDArray[np.uint8],
    formats: Any,
    time_col: dict[int, str | None],
    timed_types: list[int],
    body_typ: NDArray[np.int64],
    body_starts: NDArray[np.int64],
    body_at: NDArray[np.int64],
    source: Path,
) -> tuple[dict[tuple[str, int], list[tuple[NDArray[np.int64], NDArray[np.int64]]]], int, int]:
    """The time columns of one repeat grouped by numpy type and tick (byte offsets within the repeat and
    values), the source's clock span and the period between repeats. [-], [us], [us]"""
    groups: dict[tuple[str, int], list[tuple[NDArray[np.int64], NDArray[np.int64]]]] = {}
    lo, hi = math.inf, -math.inf
    for t in timed_types:
        fmt, col = formats[t], time_col[t]
        assert col is not None and fmt.dtype.fields is not None
        kind, col_offset = fmt.dtype.fields[col][:2]
        if kind.kind not in "iu":
            raise ValueError(f"{source}: {fmt.name}.{col} is not an integer column ({fmt.formats})")
        sel = body_typ == t
        values = _df_column(buf, body_starts[sel], fmt, col).astype(np.int64)
        if not values.size:
            continue
        tick = TICK_US[col]
        lo, hi = min(lo, int(values.min()) * tick), max(hi, int(values.max()) * tick)
        groups.setdefault((kind.str, tick), []).append((body_at[sel] + 3 + col_offset, values))
    span_us = int(hi - lo)
    period_us = span_us + REPEAT_GAP_US
    if any(tick > 1 for _, tick in groups):  # TimeMS columns shift by whole milliseconds
        period_us = -(-period_us // 1000) * 1000
    return groups, span_us, period_us


def _repeat_block(
    body: NDArray[np.uint8],
    groups: dict[tuple[str, int], list[tuple[NDArray[np.int64], NDArray[np.int64]]]],
    repeats: int,
    period_us: int,
    source: Path,
) -> NDArray[np.uint8]:
    """``repeats`` copies of one repeat's bytes, repeat ``j``'s time columns raised by ``j x period_us``."""
    block = np.tile(body, (repeats, 1))  # (repeats, bytes of one repeat)
    j = np.arange(repeats, dtype=np.int64)[:, None]
    for (dtype_str, tick), parts in groups.items():
        kind = np.dtype(dtype_str)
        at = np.concatenate([p[0] for p in parts])
        values = np.concatenate([p[1] for p in parts])
        step = period_us // tick
        top = int(values.max()) + (repeats - 1) * step
        if top > np.iinfo(kind).max:
            raise ValueError(f"{repeats} repeats overflow a {kind} time column of {source} (reaches {top})")
        shifted = (values[None, :] + j * step).astype(kind).view(np.uint8).reshape(repeats, at.size, kind.itemsize)
        block[:, at[:, None] + np.arange(kind.itemsize)] = shifted
    return block


def _write_atomic(out: Path, head_bytes: NDArray[np.uint8], block: NDArray[np.uint8]) -> None:
    """The header bytes then the block, into a temporary file beside ``out`` then ``os.replace``."""
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=out.parent, prefix=f".{out.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(head_bytes.tobytes())
            fh.write(block.reshape(-1).data)  # a view: no copy of the 100 MB
        os.replace(tmp, out)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def build_dataflash(source: str | Path, out: str | Path, target_bytes: int) -> dict[str, Any]:
    """Write a DataFlash log of at least ``target_bytes`` by repeating a real log's records.

    The output holds the source's FMT records (all of them, first, in their order) and the records
    before its first timed record, once; then the rest of its records in file order ``repeats``
    times, repeat ``j`` with every record's time column (``TimeUS``, or ``TimeMS`` except in old
    GPS records where it is GPS time of week: the column ``readers._df_time_column`` picks) raised
    by ``j x period``, ``period`` = the span of the source's clock + 1 s, so that the clock keeps
    rising through one boot. Records of a type with no FMT and skipped bytes of the source are
    left out. The file is written atomically (a temporary file beside ``out``, then ``os.replace``).

    Parameters
    ----------
    source
        A DataFlash ``.bin`` log with at least one timed record; read only. [-]
    out
        The log to write (replaced if present). [-]
    target_bytes
        The smallest size wanted; one repeat at least. [B]

    Returns
    -------
    dict
        ``repeats`` [-], ``bytes`` written [B], ``records`` written [-], ``seconds`` (build time) [s],
        ``span_s`` (the source's clock span, last minus first time of its timed records) [s],
        ``period_s`` (the shift between repeats) [s], ``header_records`` (written once) [-],
        ``repeat_records`` and ``repeat_bytes`` (one repeat) [-, B], ``source_bytes`` [B].

    Raises
    ------
    ValueError
        If the source holds no FMT or no timed record, or a shifted time overflows its column.
    """
    t0 = time.perf_counter()
    source, out = Path(source), Path(out)
    data = source.read_bytes()
    buf, formats, starts, typ, lengths, time_col, timed_types = _record_chain(data, source)
    first_timed = int(np.argmax(np.isin(typ, timed_types)))
    header = (typ == _DF_FMT_TYPE) | (np.arange(typ.size) < first_timed)
    head_bytes = _gather(buf, starts[header], lengths[header])
    body_starts, body_lengths, body_typ = starts[~header], lengths[~header], typ[~header]
    body = _gather(buf, body_starts, body_lengths)
    body_at = np.cumsum(body_lengths) - body_lengths  # each record's start within one repeat
    groups, span_us, period_us = _time_groups(buf, formats, time_col, timed_types, body_typ, body_starts, body_at, source)
    repeats = max(1, -(-(target_bytes - head_bytes.size) // body.size))
    block = _repeat_block(body, groups, repeats, period_us, source)
    _write_atomic(out, head_bytes, block)
    return {
        "repeats": int(repeats),
        "bytes": int(head_bytes.size + block.size),
        "records": int(header.sum() + repeats * body_typ.size),
        "seconds": time.perf_counter() - t0,
        "span_s": span_us * 1e-6,
        "period_s": period_us * 1e-6,
        "header_records": int(header.sum()),
        "repeat_records": int(body_typ.size),
        "repeat_bytes": int(body.size),
        "source_bytes": len(data),
    }


# -- timing (time_median: bench_common) -----------------------------------------------------------


def recv_match_loop(path: Path, types: Sequence[str]) -> tuple[int, int]:
    """pymavlink's typed reading of a DataFlash log: (messages of ``types``, EV records with Id 18)."""
    from pymavlink import mavutil

    log = mavutil.mavlink_connection(str(path))
    count = landed = 0
    while (msg := log.recv_match(type=list(types))) is not None:
        count += 1
        if msg.get_type() == "EV" and msg.Id == LAND_COMPLETE:
            landed += 1
    log.close()
    return count, landed


def machine_info() -> dict[str, Any]:
    """``scripts/bench.py``'s machine block, plus the pymavlink version (the baseline's library)."""
    try:
        from importlib.metadata import version

        pymavlink_version: str | None = version("pymavlink")
    except Exception:  # pragma: no cover - pymavlink is a dependency
        pymavlink_version = None
    return bench.machine_info() | {"pymavlink": pymavlink_version}


# -- the benchmark --------------------------------------------------------------------------------
def _time_read_log(path: Path, repeat: int, expected: int, log: Callable[[str], None]) -> tuple[dict[str, Any], int, bool]:
    """``read_log`` of the built log, timed: its figures, the EV Id 18 records read, whether they are the expected."""
    log(f"read_log: {repeat} run(s)")
    r_seconds, r_times, data = time_median(lambda: read_log(path), repeat)
    ev = data.streams.get("EV")
    ev18 = int(np.sum(ev.fields["Id"] == LAND_COMPLETE)) if ev is not None else 0
    events_ok = ev18 == expected
    log(f"  {r_seconds:.3f} s; EV Id 18: {ev18} read, {expected} expected -> {'ok' if events_ok else 'MISMATCH'}")
    reader = {
        "seconds": r_seconds,
        "seconds_all": r_times,
        "repeat": repeat,
        "records": sum(len(s) for s in data.streams.values()),
        "duration_s": data.duration,
        "segments": data.segments,
        "bad_packets": data.bad_packets,
        "warnings": len(data.warnings),
    }
    return reader, ev18, events_ok


def _time_analyze(
    path: Path, repeat: int, expected: int, log: Callable[[str], None]
) -> tuple[dict[str, Any] | None, str | None, bool]:
    """``analyze_log`` of the built log, timed: its figures (None when it cannot run), why not, whether it raised."""
    try:
        from gearmon.pipeline.analyze import analyze_log
    except ImportError as exc:
        reason = f"gearmon.pipeline.analyze.analyze_log cannot be imported: {exc}"
        log(f"analyze: skipped ({reason})")
        return None, reason, False
    log(f"analyze: {repeat} run(s)")
    try:
        a_seconds, a_times, result = time_median(lambda: analyze_log(path), repeat)
    except Exception as exc:  # the analysis is being written: report its failure, not a traceback
        reason = f"analyze_log raised {type(exc).__name__}: {exc}"
        log(f"  {reason}")
        return None, reason, True
    landings = len(result.landings)
    log(f"  {a_seconds:.3f} s; landings: {landings} found, {expected} expected")
    return (
        {
            "seconds": a_seconds,
            "seconds_all": a_times,
            "repeat": repeat,
            "landings": landings,
            "landings_expected": expected,
            "landings_ok": landings == expected,
        },
        None,
        False,
    )


def _time_baseline(
    source: Path, built: dict[str, Any], repeat: int, on_built: dict[str, Any] | None, log: Callable[[str], None]
) -> dict[str, Any]:
    """pymavlink's ``recv_match`` loop over the source log, timed and scaled by bytes to the built log."""
    b_runs = max(repeat, BASELINE_MIN_RUNS)
    log(f"baseline: pymavlink recv_match over {source.name}, {b_runs} run(s)")
    b_seconds, b_times, (b_count, b_ev18) = time_median(lambda: recv_match_loop(source, BASELINE_TYPES), b_runs)
    scale = built["bytes"] / built["source_bytes"]
    baseline = {
        "seconds": b_seconds * scale,
        "seconds_timed": b_seconds,
        "seconds_timed_all": b_times,
        "repeat": b_runs,
        "messages_timed": b_count,
        "ev18_timed": b_ev18,
        "types": BASELINE_TYPES,
        "scaled": f"median time over the source log ({built['source_bytes']} B) x {scale:.2f} "
        "(bytes of the built log / bytes of the source)",
        "what": "pymavlink mavutil.mavlink_connection(path) + recv_match(type=[...]) until None",
        "on_built": on_built,
    }
    log(f"  {b_seconds:.3f} s over the source, {baseline['seconds']:.2f} s scaled to the built log")
    return baseline


def bench_analyze(
    source: Path,
    target_bytes: int,
    repeat: int,
    log: Callable[[str], None],
    baseline_on_built: bool = False,
    memory: bool = False,
) -> dict[str, Any]:
    """Build the big log in a temporary folder, time read_log, analyze_log and the baseline on it;
    with ``memory`` also their peak resident sets in fresh processes (``bench_common.peak_rss``)."""
    from pymavlink import mavutil  # noqa: F401 - imported before any clock starts, as gearmon is

    with tempfile.TemporaryDirectory(prefix="gearmon-bench-") as folder:
        path = Path(folder) / "big.bin"
        log(f"building {target_bytes / MIB:.0f} MiB from {source.name}")
        built = build_dataflash(source, path, target_bytes)
        expected = SOURCE_LANDINGS * built["repeats"]
        log(
            f"  {built['bytes'] / 1e6:.1f} MB, {built['records']} records, {built['repeats']} repeats of "
            f"{built['span_s']:.1f} s (period {built['period_s']:.1f} s), built in {built['seconds']:.2f} s"
        )
        reader, ev18, events_ok = _time_read_log(path, repeat, expected, log)
        analyze, analyze_reason, analyze_error = _time_analyze(path, repeat, expected, log)
        rss = {what: peak_rss(path, what) for what in ("read", "analyze")} if memory else None
        for what, m in (rss or {}).items():
            peak = f"{m['peak_bytes'] / 1e6:.1f} MB (x{m['peak_ratio']:.2f} the file)"
            over = f"{m['increment_bytes'] / 1e6:.1f} MB over its {m['baseline_bytes'] / 1e6:.1f} MB baseline"
            log(f"peak RSS of {what} in a fresh process: {peak}, {over} (x{m['increment_ratio']:.2f})")
        on_built: dict[str, Any] | None = None
        if baseline_on_built:
            log("baseline check: pymavlink recv_match over the built log, 1 run")
            t0 = time.perf_counter()
            count, landed = recv_match_loop(path, BASELINE_TYPES)
            on_built = {"seconds": time.perf_counter() - t0, "messages": count, "ev18": landed}
            log(f"  {on_built['seconds']:.2f} s, {count} messages, EV Id 18: {landed}")
    baseline = _time_baseline(source, built, repeat, on_built, log)

    seconds = analyze["seconds"] if analyze else None
    meets_bytes = built["bytes"] >= TARGET_BYTES
    meets_seconds = seconds is not None and seconds <= TARGET_SECONDS
    return {
        "source": str(source),
        "log": built,
        "read_log": reader,
        "analyze": analyze,
        "analyze_unavailable": analyze_reason,
        "analyze_error": analyze_error,
        "memory": rss,
        "baseline": baseline,
        "ratio": baseline["seconds"] / seconds if seconds else None,
        "ratio_read_log": baseline["seconds"] / reader["seconds"],
        "ev18_read_log": ev18,
        "ev18_expected": expected,
        "events_ok": bool(events_ok),
        "target_seconds": TARGET_SECONDS,
        "target_bytes": TARGET_BYTES,
        "meets_bytes": bool(meets_bytes),
        "meets_seconds": bool(meets_seconds),
        "meets_target": bool(meets_bytes and meets_seconds),
    }


def print_report(r: dict[str, Any], quick: bool) -> None:
    m = machine_info()
    b = r["log"]
    print()
    print(
        f"{m['date_utc']}  {m['cpu_model']}  cpus={m['cpu_count']}  python {m['python']}  numpy {m['numpy']}  "
        f"pymavlink {m['pymavlink']}{'  (quick)' if quick else ''}"
    )
    print(
        f"log: {b['bytes'] / 1e6:.1f} MB ({b['bytes']} B), {b['records']} records, {b['repeats']} repeats, "
        f"built in {b['seconds']:.2f} s"
    )
    header = f"{'case':<10} {'seconds':>9} {'baseline_s':>11} {'ratio':>8}"
    print(header)
    print("-" * len(header))
    print(f"{'read_log':<10} {r['read_log']['seconds']:>9.3f} {r['baseline']['seconds']:>11.2f} {r['ratio_read_log']:>7.1f}x")
    if r["analyze"]:
        print(f"{'analyze':<10} {r['analyze']['seconds']:>9.3f} {r['baseline']['seconds']:>11.2f} {r['ratio']:>7.1f}x")
    else:
        print(f"{'analyze':<10} {'-':>9}  ({r['analyze_unavailable']})")
    on_built = r["baseline"]["on_built"]
    if on_built:
        print(f"baseline check: pymavlink over the built log itself took {on_built['seconds']:.2f} s (one run)")
    print(f"EV Id 18: {r['ev18_read_log']} read, {r['ev18_expected']} expected: {'ok' if r['events_ok'] else 'MISMATCH'}")
    if r["analyze"]:
        a = r["analyze"]
        print(f"landings: {a['landings']} found, {a['landings_expected']} expected: {'ok' if a['landings_ok'] else 'MISMATCH'}")
    verdict = "pass" if r["meets_target"] else "FAIL"
    print(f"target: analyze <= {r['target_seconds']:g} s on >= {r['target_bytes'] / 1e6:g} MB: {verdict}", end="")
    misses = []
    if not r["meets_bytes"]:
        misses.append(f"the log is {b['bytes'] / 1e6:.1f} MB")
    if r["analyze"] and not r["meets_seconds"]:
        misses.append(f"{r['analyze']['seconds']:.2f} s is {r['analyze']['seconds'] / r['target_seconds']:.2f}x the limit")
    if not r["analyze"]:
        misses.append("no analysis timed")
    print(f" ({'; '.join(misses)})" if misses else "")
    print("seconds: median of the runs on the built log; baseline_s: pymavlink recv_match over the source, scaled by bytes.")


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description=(
            "Build a DataFlash log of at least 100 MB from a real one (its records repeated, the clock shifted) in a "
            "temporary folder, time read_log and analyze_log on it end to end, and compare with pymavlink's recv_match "
            "loop (timed on the real log, scaled by bytes). Always exits 0 unless an error occurs."
        ),
        epilog="Example: python scripts/bench_analyze.py --json > bench_analyze.json",
    )
    parser.add_argument(
        "--json", action="store_true", help="print one JSON object (machine info and figures) instead of the table"
    )
    parser.add_argument(
        "--size-mb",
        type=float,
        default=None,
        metavar="MIB",
        help=f"size of the built log in MiB (default {DEFAULT_SIZE_MB:g}; {QUICK_SIZE_MB:g} with --quick)",
    )
    parser.add_argument(
        "--repeat",
        type=int,
        default=None,
        metavar="N",
        help="timed runs per workload, median reported (default 3; 1 with --quick)",
    )
    parser.add_argument(
        "--baseline-on-built",
        action="store_true",
        help="also time one pymavlink pass over the built log itself, to check the scaling by bytes",
    )
    parser.add_argument("--quick", action="store_true", help=f"fast smoke run: a {QUICK_SIZE_MB:g} MiB log, 1 repeat")
    parser.add_argument(
        "--memory",
        action="store_true",
        help="also the peak resident set of read_log and analyze_log on the built log, each in a fresh process",
    )
    parser.add_argument(
        "--source",
        type=Path,
        default=SOURCE,
        metavar="LOG",
        help="the real DataFlash log repeated (default ../shared/logs/beastayyg_sample.bin)",
    )
    args = parser.parse_args(argv)
    if args.size_mb is None:
        args.size_mb = QUICK_SIZE_MB if args.quick else DEFAULT_SIZE_MB
    if args.repeat is None:
        args.repeat = 1 if args.quick else 3
    if args.repeat < 1:
        parser.error("--repeat must be at least 1")
    if not args.size_mb > 0:
        parser.error("--size-mb must be positive")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)

    def log(msg: str) -> None:
        # progress: stderr under --json so that stdout holds only the JSON
        print(msg, file=sys.stderr if args.json else sys.stdout, flush=True)

    if not args.source.is_file():
        print(f"bench_analyze.py: error: the source log {args.source} is not there (../shared/logs)", file=sys.stderr)
        return 1
    try:
        result = bench_analyze(args.source, round(args.size_mb * MIB), args.repeat, log, args.baseline_on_built, args.memory)
    except (GearmonError, ValueError, OSError) as exc:
        print(f"bench_analyze.py: error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps({"machine": machine_info(), "quick": bool(args.quick), "size_mb": args.size_mb, **result}, indent=2))
    else:
        print_report(result, args.quick)
    return 1 if result["analyze_error"] else 0


if __name__ == "__main__":
    sys.exit(main())
