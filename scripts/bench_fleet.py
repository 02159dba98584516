#!/usr/bin/env python
"""Time the fleet store of issue 5: ingest and tracking of 10,000 landings, and ``gearmon status`` on them.

This is a benchmark, not a test: it reports timings, ratios to the targets and a pass/fail verdict
per target, and exits 0 whatever the figures are (non-zero only on an error).

Workload
--------
A synthetic fleet built in memory by :func:`build_fleet` (not timed): ``--airframes`` 737 tails
(default 100), ``--landings`` landings in all (default 10,000), one landing per log, the landings
dealt round-robin to the tails with the UTC rising by ``LANDING_SPACING_S`` per landing (each tail
lands every ``airframes x LANDING_SPACING_S`` seconds). Each landing is a
:class:`gearmon.pipeline.analyze.LogAnalysis` built directly (``LogData``, ``Touchdown``, ``StrutResult``,
``StrutAssessment``, ``LandingResult``) for the 737's three struts:

* per tail and strut a true health that starts in ``[0.92, 1.02]`` and drifts linearly, slowly for
  most struts, fast (down to about the 0.7 service threshold within the run) for one strut of
  ``DEGRADING_FRACTION`` of the tails; the measured health is the truth plus N(0, 0.035), its
  reported spread U(0.01, 0.02); ``NOT_ASSESSED_FRACTION`` of the strut assessments are not
  assessable (no health);
* sink rate U(1, 3) m/s, and for ``HARD_FRACTION`` of the landings U(3.1, 3.6) m/s (hard); peak load
  factor ``1 + 0.35 sink + N(0, 0.05)`` g; hard-landing reasons as ``analyze_log`` words them.

Timed (``time.perf_counter``):

* ``ingest``: ``Store.ingest`` of every log, in landing order, into a fresh database in a temporary
  folder (one transaction per log, including the Kalman tracking); one run. filterpy's one-off
  import is done and timed before the clock starts and is reported apart.
  Target: at most 30 s for 10,000 landings.
  Baseline in the same run: ``gearmon.fleet.tracking.track`` over the same measurements (per tail and
  strut, no SQL); the ratio ingest / track is the cost of the store around the filter.
* ``status``: ``python -m gearmon.cli status --db PATH`` as a subprocess, ``--repeat`` runs (median
  and max); also ``status --json`` and ``status TAIL`` (the worst tail), and ``Store.fleet()`` in
  this process. Target: at most 1 s (median) for 100 airframes with 10,000 landings.
  Baseline in the same run: ``python -c "import gearmon.cli"`` (interpreter start-up and the CLI's
  imports).

Checks (reported, not asserted): the stored landings count equals the built count, every tail's
tracked strut states equal ``gearmon.fleet.tracking.track`` over its measurements, and ``status --json``
lists every tail.

The fleet builder and the constants live in ``bench_fleet_data.py`` and the PostgreSQL run in
``bench_fleet_pg.py``, beside this file; their names stay importable from here.

Usage::

    python scripts/bench_fleet.py                                   # table on stdout
    python scripts/bench_fleet.py --json bench_fleet.json           # also write the JSON summary
    python scripts/bench_fleet.py --landings 300 --airframes 6 --repeat 1   # smoke run
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from gearmon.fleet import tracking as hl
from gearmon.fleet.copy import table_counts
from gearmon.fleet.store import open_store
from gearmon.sim.airframe import Airframe, load_airframe

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench  # scripts/bench.py, beside this file: the shared machine block
from bench_fleet_data import (  # the builder and the constants, re-exported (tests use bench_fleet.build_fleet)
    AIRCRAFT,
    DEFAULT_AIRFRAMES,
    DEFAULT_LANDINGS,
    DEFAULT_REPEAT,
    DEGRADING_FRACTION,
    FREQUENCY_HZ,
    HARD_FRACTION,
    HEALTH_NOISE,
    HEALTH_SIGMA,
    INGEST_TARGET_LANDINGS,
    INGEST_TARGET_SECONDS,
    LANDING_SPACING_S,
    LOG_DURATION_S,
    LOG_SIZE_BYTES,
    NOT_ASSESSED_FRACTION,
    PG_INGEST_TARGET_SECONDS,
    SEED,
    START_UTC,
    STATUS_TARGET_AIRFRAMES,
    STATUS_TARGET_SECONDS,
    TOUCHDOWN_TIME_S,
    FleetLog,
    build_fleet,
    ingest_fleet,
    measurements,
    states_equal,
    tail_name,
)
from bench_fleet_pg import bench_postgres, print_postgres

__all__ = [
    "AIRCRAFT",
    "DEFAULT_AIRFRAMES",
    "DEFAULT_LANDINGS",
    "DEFAULT_REPEAT",
    "DEGRADING_FRACTION",
    "FREQUENCY_HZ",
    "HARD_FRACTION",
    "HEALTH_NOISE",
    "HEALTH_SIGMA",
    "INGEST_TARGET_LANDINGS",
    "INGEST_TARGET_SECONDS",
    "LANDING_SPACING_S",
    "LOG_DURATION_S",
    "LOG_SIZE_BYTES",
    "NOT_ASSESSED_FRACTION",
    "PG_INGEST_TARGET_SECONDS",
    "SEED",
    "START_UTC",
    "STATUS_TARGET_AIRFRAMES",
    "STATUS_TARGET_SECONDS",
    "TOUCHDOWN_TIME_S",
    "FleetLog",
    "bench_fleet",
    "bench_postgres",
    "build_fleet",
    "ingest_fleet",
    "main",
    "measurements",
    "print_postgres",
    "states_equal",
    "tail_name",
]


# -- timing ---------------------------------------------------------------------------------------
def _run(cmd: Sequence[str], repeat: int) -> dict[str, Any]:
    """Wall time of ``repeat`` runs of a command (perf_counter around ``subprocess.run``), its last output."""
    times = []
    proc = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        proc = subprocess.run(list(cmd), capture_output=True, text=True, check=False)
        times.append(time.perf_counter() - t0)
        if proc.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}: {proc.stderr.strip()}")
    assert proc is not None
    return {
        "seconds": statistics.median(times),
        "seconds_max": max(times),
        "seconds_all": times,
        "repeat": repeat,
        "command": " ".join(cmd),
        "stdout": proc.stdout,
    }


def _ingest(path: Path, fleet: Sequence[FleetLog], synchronous: str | None = None) -> tuple[Any, dict[str, Any]]:
    """Open a fresh store at ``path`` and ingest every log, timed; the open store and the figures.

    ``synchronous`` sets ``PRAGMA synchronous`` on the store's connection first (None: the store's own setting).
    """
    t0 = time.perf_counter()
    store = open_store(path)
    open_s = time.perf_counter() - t0
    if synchronous is not None:
        store.db.execute(f"PRAGMA synchronous = {synchronous}")
    mode = {0: "OFF", 1: "NORMAL", 2: "FULL", 3: "EXTRA"}[store.db.execute("PRAGMA synchronous").fetchone()[0]]
    seconds, stored, new = ingest_fleet(store, fleet)
    return store, {"seconds": seconds, "open_store_seconds": open_s, "synchronous": mode, "stored": stored, "new": new}


def bench_fleet(
    landings: int,
    airframes: int,
    repeat: int,
    log: Callable[[str], None],
    db: Path | None = None,
    sync_variant: bool = True,
) -> dict[str, Any]:
    """Build the fleet, time ingest (and the bare filter), then status; into ``db`` or a temporary folder."""
    with tempfile.TemporaryDirectory(prefix="gearmon-bench-fleet-") as folder:
        path = Path(folder) / "fleet.db" if db is None else Path(db)
        if path.exists():
            raise FileExistsError(f"{path} exists; the benchmark needs a fresh database")
        variant = Path(folder) / "fleet-sync-full.db" if sync_variant else None
        return _bench(path, variant, landings, airframes, repeat, log)


def _build(landings: int, airframes: int, log: Callable[[str], None]) -> tuple[Airframe, list[FleetLog], float]:
    """The synthetic fleet, built and timed (not part of any timed figure): airframe, logs, seconds. [-], [-], [s]"""
    frame = load_airframe(AIRCRAFT)
    log(f"building {landings} landings over {airframes} airframes ({AIRCRAFT}, {len(frame.struts)} struts)")
    t0 = time.perf_counter()
    fleet = build_fleet(landings, airframes, frame=frame)
    return frame, fleet, time.perf_counter() - t0


def _track_baseline(per: dict[str, Any], log: Callable[[str], None]) -> tuple[float, dict[str, Any], float, int]:
    """filterpy's import (timed apart), then bare ``tracking.track`` per tail and strut: import seconds,
    the expected final states, track seconds and filter steps. [s], [-], [s], [-]"""
    t0 = time.perf_counter()
    hl._kalman()  # filterpy's import, once per process
    import_s = time.perf_counter() - t0

    log("baseline: gearmon.fleet.tracking.track per tail and strut (no SQL)")
    t0 = time.perf_counter()
    expected = {tail: {name: hl.track(m)[-1] for name, m in struts.items()} for tail, struts in per.items()}
    track_s = time.perf_counter() - t0
    steps = sum(len(m) for struts in per.values() for m in struts.values())
    log(f"  {track_s:.2f} s for {steps} filter steps")
    return import_s, expected, track_s, steps


def _check_store(store: Any, expected: dict[str, Any], repeat: int) -> dict[str, Any]:
    """What the store holds after the ingest (rows, mismatched tails) and ``Store.fleet()`` timed ``repeat`` times."""
    with store:
        rows = store.db.execute("SELECT COUNT(*) FROM landings").fetchone()[0]
        tracks = store.db.execute("SELECT COUNT(*) FROM tracks").fetchone()[0]
        store_rows = sum(table_counts(store).values())
        mismatched = []
        for tail, struts in expected.items():
            got = {s.strut: s.state for s in store.status(tail).struts}
            if set(got) != set(struts) or not all(states_equal(got[n], st) for n, st in struts.items()):
                mismatched.append(tail)

        fleet_times = []
        for _ in range(repeat):
            t1 = time.perf_counter()
            statuses = store.fleet()
            fleet_times.append(time.perf_counter() - t1)
        worst = statuses[0].tail
        counts: dict[str, int] = {}
        for st in statuses:
            counts[st.status] = counts.get(st.status, 0) + 1
    return {
        "rows": rows,
        "tracks": tracks,
        "store_rows": store_rows,
        "mismatched": mismatched,
        "fleet_times": fleet_times,
        "worst": worst,
        "counts": counts,
    }


def _time_status(path: Path, worst: str, repeat: int, log: Callable[[str], None]) -> dict[str, Any]:
    """``gearmon status`` (table, ``--json``, the worst tail) and the import baseline as subprocesses, with
    the tails ``--json`` listed and the table's line count."""
    cli = [sys.executable, "-m", "gearmon.cli"]
    log(f"status: {repeat} run(s) each of status, status --json, status {worst}, and the import baseline")
    startup = _run([sys.executable, "-c", "import gearmon.cli"], repeat)
    status = _run([*cli, "status", "--db", str(path)], repeat)
    status_json = _run([*cli, "status", "--json", "--db", str(path)], repeat)
    status_tail = _run([*cli, "status", worst, "--db", str(path)], repeat)
    listed = [a["tail"] for a in json.loads(status_json.pop("stdout"))["airframes"]]
    table_lines = len(status.pop("stdout").splitlines())
    status_tail.pop("stdout")
    startup.pop("stdout")
    log(f"  status {status['seconds']:.3f} s (max {status['seconds_max']:.3f}); start-up {startup['seconds']:.3f} s")
    return {
        "startup": startup,
        "status": status,
        "status_json": status_json,
        "status_tail": status_tail,
        "listed": listed,
        "table_lines": table_lines,
    }


def _ingest_summary(
    ingest: dict[str, Any],
    sync_full: dict[str, Any] | None,
    track_s: float,
    store_rows: int,
    landings: int,
    logs: int,
    full: bool,
) -> dict[str, Any]:
    """The JSON of the ingest: its time against the (scaled) target and the bare filter, and the FULL variant."""
    ingest_s = ingest["seconds"]
    target_ingest = INGEST_TARGET_SECONDS * landings / INGEST_TARGET_LANDINGS
    return {
        "seconds": ingest_s,
        "ms_per_landing": 1e3 * ingest_s / landings,
        "open_store_seconds": ingest["open_store_seconds"],
        "target_seconds": INGEST_TARGET_SECONDS,
        "target_seconds_scaled": target_ingest,
        "ratio_to_target": ingest_s / target_ingest,
        "full_size": full,
        "meets_target": ingest_s <= target_ingest,
        "baseline_track_seconds": track_s,
        "baseline_ms_per_landing": 1e3 * track_s / landings,
        "ratio_to_baseline": ingest_s / track_s if track_s else None,
        "synchronous": ingest["synchronous"],
        "store_rows": store_rows,
        "store_rows_per_second": store_rows / ingest_s,
        "variant_synchronous_full": None
        if sync_full is None
        else sync_full
        | {
            "ms_per_landing": 1e3 * sync_full["seconds"] / landings,
            "ratio_to_target": sync_full["seconds"] / target_ingest,
            "meets_target": sync_full["seconds"] <= target_ingest,
            "commit_sync_ms_per_log": 1e3 * (sync_full["seconds"] - ingest_s) / logs,
        },
    }


def _status_summary(timed: dict[str, Any], worst: str, fleet_times: list[float], repeat: int, full: bool) -> dict[str, Any]:
    """The JSON of ``gearmon status``: the three commands, ``Store.fleet()`` in this process, the target."""
    status = timed["status"]
    return {
        "table": status,
        "json": timed["status_json"],
        "tail": timed["status_tail"] | {"tail": worst},
        "fleet_in_process": {
            "seconds": statistics.median(fleet_times),
            "seconds_max": max(fleet_times),
            "seconds_all": fleet_times,
            "repeat": repeat,
        },
        "baseline_startup": timed["startup"],
        "target_seconds": STATUS_TARGET_SECONDS,
        "ratio_to_target": status["seconds"] / STATUS_TARGET_SECONDS,
        "full_size": full,
        "meets_target": status["seconds"] <= STATUS_TARGET_SECONDS,
    }


def _bench(
    path: Path, variant: Path | None, landings: int, airframes: int, repeat: int, log: Callable[[str], None]
) -> dict[str, Any]:
    load_before = os.getloadavg()
    frame, fleet, build_s = _build(landings, airframes, log)
    per = measurements(fleet)
    hard = sum(1 for f in fleet if f.analysis.landings[0].hard_landing)
    log(f"  built in {build_s:.2f} s; {hard} hard landings")
    import_s, expected, track_s, steps = _track_baseline(per, log)

    log(f"ingest: {len(fleet)} logs into {path}")
    store, ingest = _ingest(path, fleet)
    ingest_s, stored, new = ingest["seconds"], ingest["stored"], ingest["new"]
    log(f"  {ingest_s:.2f} s ({1e3 * ingest_s / landings:.2f} ms per landing), synchronous = {ingest['synchronous']}")
    held = _check_store(store, expected, repeat)
    db_bytes = sum(p.stat().st_size for p in path.parent.glob(path.name + "*"))

    sync_full: dict[str, Any] | None = None
    if variant is not None:
        log(f"variant: ingest with PRAGMA synchronous = FULL into {variant}")
        other, sync_full = _ingest(variant, fleet, "FULL")
        other.close()
        log(f"  {sync_full['seconds']:.2f} s ({1e3 * sync_full['seconds'] / landings:.2f} ms per landing)")

    timed = _time_status(path, held["worst"], repeat, log)
    full = landings >= INGEST_TARGET_LANDINGS and airframes >= STATUS_TARGET_AIRFRAMES
    rows, listed = held["rows"], timed["listed"]
    checks = {
        "landings_built": landings,
        "landings_stored": int(rows),
        "landings_reported": stored,
        "new_logs": new,
        "tracks_stored": int(held["tracks"]),
        "landings_ok": rows == landings == stored == new,
        "tails_mismatched": held["mismatched"],
        "states_ok": not held["mismatched"],
        "status_json_tails": len(listed),
        "status_json_ok": sorted(listed) == sorted(per),
        "status_table_lines": timed["table_lines"],
    }
    return {
        "workload": {
            "aircraft": AIRCRAFT,
            "struts": [s.name for s in frame.struts],
            "landings": landings,
            "airframes": airframes,
            "logs": len(fleet),
            "landings_per_log": 1,
            "hard_landings": hard,
            "filter_steps": steps,
            "seed": SEED,
            "build_seconds": build_s,
            "database_bytes": db_bytes,
            "statuses": held["counts"],
        },
        "filterpy_import_seconds": import_s,
        "loadavg_before": list(load_before),
        "loadavg_after": list(os.getloadavg()),
        "ingest": _ingest_summary(ingest, sync_full, track_s, held["store_rows"], landings, len(fleet), full),
        "status": _status_summary(timed, held["worst"], held["fleet_times"], repeat, full),
        "checks": checks,
    }


def print_report(r: dict[str, Any], machine: dict[str, Any]) -> None:
    w, ing, st, c = r["workload"], r["ingest"], r["status"], r["checks"]
    print()
    print(
        f"{machine['date_utc']}  {machine['cpu_model']}  cpus={machine['cpu_count']}  python {machine['python']}  "
        f"load average (1 min) {r['loadavg_before'][0]:.2f} before, {r['loadavg_after'][0]:.2f} after"
    )
    print(
        f"fleet: {w['airframes']} x {w['aircraft']} ({len(w['struts'])} struts), {w['landings']} landings in {w['logs']} logs, "
        f"{w['hard_landings']} hard; built in {w['build_seconds']:.2f} s; db {w['database_bytes'] / 1e6:.1f} MB; "
        f"statuses {w['statuses']}"
    )
    header = f"{'case':<22} {'median_s':>9} {'max_s':>8} {'baseline_s':>11} {'ratio':>8} {'target':>9} {'result':>6}"
    print(header)
    print("-" * len(header))
    verdict_ = "pass" if ing["meets_target"] else "FAIL"
    print(
        f"{'ingest (1 run)':<22} {ing['seconds']:>9.2f} {'':>8} {ing['baseline_track_seconds']:>11.2f} "
        f"{ing['ratio_to_baseline']:>7.1f}x {'<=' + format(ing['target_seconds_scaled'], 'g') + ' s':>9} {verdict_:>6}"
    )
    base = st["baseline_startup"]["seconds"]
    for name, key in (("status", "table"), ("status --json", "json"), (f"status {st['tail']['tail']}", "tail")):
        row = st[key]
        tgt = f"<={st['target_seconds']:g} s" if key == "table" else ""
        res = ("pass" if st["meets_target"] else "FAIL") if key == "table" else ""
        print(
            f"{name:<22} {row['seconds']:>9.3f} {row['seconds_max']:>8.3f} {base:>11.3f} {row['seconds'] / base:>7.2f}x "
            f"{tgt:>9} {res:>6}"
        )
    f = st["fleet_in_process"]
    print(f"{'Store.fleet() in-proc':<22} {f['seconds']:>9.3f} {f['seconds_max']:>8.3f}")
    print(
        f"ingest: {ing['ms_per_landing']:.2f} ms per landing, {ing['store_rows_per_second']:.0f} store rows/s "
        f"({ing['store_rows']} rows), {ing['ratio_to_target']:.2f} of the target; bare track "
        f"{ing['baseline_ms_per_landing']:.2f} ms per landing; filterpy import {r['filterpy_import_seconds']:.2f} s "
        "(not timed in ingest)"
    )
    v = ing["variant_synchronous_full"]
    if v:
        print(
            f"variant, same ingest with PRAGMA synchronous = FULL (store default: {ing['synchronous']}): "
            f"{v['seconds']:.2f} s, {v['ms_per_landing']:.2f} ms per landing, {v['ratio_to_target']:.2f} of the target "
            f"({'pass' if v['meets_target'] else 'FAIL'}); the commit's sync costs {v['commit_sync_ms_per_log']:.2f} ms per log"
        )
    print(f"status: {st['ratio_to_target']:.2f} of the target; baseline = python -c 'import gearmon.cli'")
    if not ing["full_size"]:
        print("(not full size: the ingest target is scaled by landings, the status target is for 100 airframes)")
    ok = c["landings_ok"] and c["states_ok"] and c["status_json_ok"]
    print(
        f"checks: landings stored {c['landings_stored']}/{c['landings_built']}, tracked states equal health.track: "
        f"{'yes' if c['states_ok'] else 'NO ' + ', '.join(c['tails_mismatched'])}, status --json tails "
        f"{c['status_json_tails']}/{w['airframes']}: {'ok' if ok else 'MISMATCH'}"
    )


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description=(
            "Build a synthetic 737 fleet in memory, time Store.ingest of every landing (with the Kalman tracking) into a "
            "fresh database against bare gearmon.fleet.tracking.track, then `gearmon status` as a subprocess against the CLI's "
            "start-up. Reports PASS/FAIL per target and always exits 0 unless an error occurs."
        ),
        epilog="Example: python scripts/bench_fleet.py --json bench_fleet.json",
    )
    parser.add_argument("--landings", type=int, default=DEFAULT_LANDINGS, help=f"landings in all (default {DEFAULT_LANDINGS})")
    parser.add_argument("--airframes", type=int, default=DEFAULT_AIRFRAMES, help=f"tails (default {DEFAULT_AIRFRAMES})")
    parser.add_argument(
        "--repeat", type=int, default=DEFAULT_REPEAT, help=f"runs of each status command (default {DEFAULT_REPEAT})"
    )
    parser.add_argument(
        "--json", metavar="OUT", help="write the JSON summary (with the machine) to OUT; '-': to stdout instead of the table"
    )
    parser.add_argument(
        "--no-sync-variant",
        dest="sync_variant",
        action="store_false",
        help="skip the second ingest (into another fresh database) with PRAGMA synchronous = FULL",
    )
    parser.add_argument("--db", metavar="PATH", type=Path, help="build the database at PATH (must not exist) and keep it")
    parser.add_argument(
        "--no-postgres",
        dest="postgres",
        action="store_false",
        help="skip the PostgreSQL backend (the same ingest into a throw-away server, tests/pgserver.py)",
    )
    parser.add_argument(
        "--cluster",
        action="store_true",
        help="also time distributed analysis: 200 real-size logs on 1 and 2 Dask workers (scripts/bench_cluster.py)",
    )
    args = parser.parse_args(argv)
    if args.landings < 1 or args.airframes < 1 or args.repeat < 1:
        parser.error("--landings, --airframes and --repeat must be at least 1")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)

    def log(text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    result = bench_fleet(args.landings, args.airframes, args.repeat, log, args.db, args.sync_variant)
    if args.postgres:
        result["postgres"] = bench_postgres(args.landings, args.airframes, log)
    if args.cluster:
        import bench_cluster  # scripts/bench_cluster.py, beside this file

        result["cluster"] = bench_cluster.bench_cluster(log=log)
    machine = bench.machine_info()
    doc = json.dumps({"machine": machine} | result, indent=2)
    if args.json == "-":
        print(doc)
        return 0
    if args.json:
        Path(args.json).write_text(doc + "\n")
    print_report(result, machine)
    if "postgres" in result:
        print_postgres(result["postgres"], result["ingest"])
    if "cluster" in result:
        bench_cluster.print_report(result["cluster"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
