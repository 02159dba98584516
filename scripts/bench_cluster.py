#!/usr/bin/env python
"""Time distributed analysis (issue 14): real-size logs on a local Dask cluster of 1 and of 2 workers.

This is a benchmark, not a test: it reports timings, the 2-worker / 1-worker ratio against the
issue's target (>= 1.7x on a 2-core machine) and a pass/fail verdict, and exits 0 whatever the
figures are (non-zero only on an error). ``scripts/bench_fleet.py --cluster`` runs it after the
store cases; it also runs alone.

Workload
--------
``--distinct`` (default 4) logs simulated once by ``gearmon simulate --aircraft uav20 --series N
--duration 300 --noise --tlog`` (one JSBSim run, the left main wearing from 1.0 to 0.6): each a
MAVLink tlog of about 370 s of autopilot clock (a real flight's length: the real logs of
``../shared/logs`` span 31-1377 s) and about 9.4 MB (the 20 kg UAV's CG IMU and three gear
accelerometers at their airframe rates). ``--logs`` (default 200) files are written from them,
copy ``k`` of base ``k mod distinct`` made distinct by ``k // distinct + 1`` trailing zero bytes
(the reader skips them; every digest differs, so nothing is de-duplicated). Not timed.

Timed (``time.perf_counter``), for each cluster size in ``--workers`` (default 1 then 2), in the
same run: a :class:`distributed.LocalCluster` of that many worker processes, one thread each,
loopback, no dashboard (``gearmon.fleet.distributed.cluster_client``, as ``gearmon ingest --workers N``);
each worker first analyses one log untimed (imports, calibration cache); then the clock runs over
``gearmon.fleet.distributed.analyse_logs`` of every log: the client's SHA-256 of each file, the
submission, the workers reading and analysing by path, the summarised results coming back in
input order. Storing is not included (the store's rate is ``bench_fleet``'s ingest case). Beside
the wall time, the CPU time the worker processes spent meanwhile (``os.times`` on each worker): its
share of ``wall time x workers`` says how much of their cores the workers got (on a machine shared
with other work, below 100 %).

Baseline in the same run: ``analyze_log`` in this process (no Dask) over the distinct logs, after a
warm-up: the serial per-log cost the cluster's one worker is compared with.

Checks (reported): every log analysed, one landing each, its sink rate and every strut's health
equal to the serial analysis of its base log.

Usage::

    python scripts/bench_cluster.py                       # table on stdout
    python scripts/bench_cluster.py --logs 20 --distinct 2 --duration 30   # smoke run
    python scripts/bench_cluster.py --json bench_cluster.json
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

DEFAULT_LOGS = 200
DEFAULT_DISTINCT = 4
#: Record length after the contact given to simulate: a log of about 370 s. [s]
DEFAULT_DURATION = 300.0
DEFAULT_WORKERS = (1, 2)
AIRCRAFT = "uav20"
#: Issue 14's acceptance: 2 workers at least this many times 1 worker's throughput. [-]
TARGET_RATIO = 1.7


def make_logs(folder: Path, count: int, distinct: int, duration: float, log: Callable[[str], None]) -> list[Path]:
    """Simulate ``distinct`` logs and write ``count`` distinct files from them (see the module notes)."""
    pattern = folder / "base-{n}.tlog"
    argv = [sys.executable, "-m", "gearmon.cli", "simulate", "--aircraft", AIRCRAFT, "--sink-rate", "1.8", "--noise"]
    argv += ["--seed", "14", "--utc", "2026-03-01T06:00Z", "--duration", f"{duration:g}", "--tlog", str(pattern)]
    if distinct > 1:
        argv += ["--series", str(distinct), "--wear", "left_main=1.0:0.6"]
    log(f"simulating {distinct} {AIRCRAFT} log(s) with {duration:g} s after the contact")
    subprocess.run(argv, check=True, capture_output=True)
    bases = sorted(folder.glob("base-*.tlog"))
    if len(bases) != distinct:
        raise RuntimeError(f"simulate wrote {len(bases)} logs, expected {distinct}")
    data = [b.read_bytes() for b in bases]
    paths = []
    for k in range(count):
        path = folder / f"log-{k:04d}.tlog"
        path.write_bytes(data[k % distinct] + b"\0" * (k // distinct + 1))
        paths.append(path)
    return paths


def _serial(bases: Sequence[Path], frame: Any) -> tuple[float, dict[int, Any]]:
    """Seconds per log of ``analyze_log`` in this process, after a warm-up; the analyses by base index."""
    from gearmon.pipeline.analyze import analyze_log
    from gearmon.pipeline.cache import CalibrationCache

    cache = CalibrationCache()
    analyze_log(bases[0], frame, cache=cache)
    t0 = time.perf_counter()
    out = {i: analyze_log(b, frame, cache=cache) for i, b in enumerate(bases)}
    return (time.perf_counter() - t0) / len(bases), out


def _fingerprint(analysis: Any) -> list[tuple[Any, ...]]:
    return [
        (landing.sink_rate, tuple((s.assessment.name, s.assessment.health) for s in landing.struts))
        for landing in analysis.landings
    ]


def _cluster_run(workers: int, paths: Sequence[Path], frame: Any) -> tuple[float, float, list[Any]]:
    """Wall time of the analysis on a fresh cluster, the CPU time its workers spent meanwhile, the outcomes. [s, s, -]"""
    from gearmon.fleet.distributed import analyse_logs, analyse_task, cluster_client

    with cluster_client(workers=workers) as client:
        addresses = list(client.scheduler_info()["workers"])
        warm = [
            client.submit(analyse_task, str(paths[0]), str(paths[0]), frame, True, workers=[a], pure=False) for a in addresses
        ]
        client.gather(warm)
        cpu0 = client.run(os.times)  # each worker process's own CPU time
        t0 = time.perf_counter()
        outcomes = list(analyse_logs(client, [str(p) for p in paths], frame, known=lambda digest: None))
        seconds = time.perf_counter() - t0
        cpu1 = client.run(os.times)
    cpu = sum(cpu1[a].user + cpu1[a].system - cpu0[a].user - cpu0[a].system for a in cpu1)
    return seconds, cpu, outcomes


def bench_cluster(
    logs: int = DEFAULT_LOGS,
    distinct: int = DEFAULT_DISTINCT,
    duration: float = DEFAULT_DURATION,
    workers: Sequence[int] = DEFAULT_WORKERS,
    log: Callable[[str], None] = lambda text: None,
) -> dict[str, Any]:
    """Build the logs in a temporary folder, time the serial baseline and each cluster size."""
    from gearmon.sim.airframe import load_airframe

    frame = load_airframe(AIRCRAFT)
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="gearmon-bench-cluster-") as tmp:
        folder = Path(tmp)
        t0 = time.perf_counter()
        paths = make_logs(folder, logs, distinct, duration, log)
        build_s = time.perf_counter() - t0
        sizes = [p.stat().st_size for p in paths]
        bases = sorted(folder.glob("base-*.tlog"))
        log(f"  {len(paths)} logs, {sum(sizes) / 1e9:.2f} GB, built in {build_s:.0f} s")
        serial_s, serial = _serial(bases, frame)
        log(f"baseline: analyze_log in this process, {serial_s:.3f} s per log")
        reference = {i: _fingerprint(a) for i, a in serial.items()}
        runs = []
        for n in workers:
            log(f"cluster: {n} worker process(es), {len(paths)} logs")
            load = os.getloadavg()[0]
            seconds, cpu, outcomes = _cluster_run(n, paths, frame)
            failed = [o.path for o in outcomes if o.analysis is None]
            wrong = [
                o.path for o in outcomes if o.analysis is not None and _fingerprint(o.analysis) != reference[o.index % distinct]
            ]
            per_hour = 3600.0 * len(paths) / seconds
            runs.append(
                {
                    "workers": n,
                    "seconds": seconds,
                    "logs_per_hour": per_hour,
                    "logs_per_hour_per_worker_core": per_hour / n,
                    "megabytes_per_second": sum(sizes) / 1e6 / seconds,
                    "loadavg_1min": [load, os.getloadavg()[0]],
                    "worker_cpu_seconds": cpu,
                    "worker_cpu_seconds_per_log": cpu / len(paths),
                    "worker_cpu_share": cpu / (seconds * n),
                    "failed": failed,
                    "mismatched": wrong,
                }
            )
            log(
                f"  {seconds:.1f} s, {per_hour:.0f} logs/hour, {per_hour / n:.0f} per worker core; the workers had "
                f"{cpu / (seconds * n):.0%} of their cores, {cpu / len(paths):.3f} CPU s per log"
            )
        duration_s = float(serial[0].log.duration)
    by_workers = {r["workers"]: r for r in runs}
    ratio = None
    if 1 in by_workers and 2 in by_workers:
        ratio = by_workers[1]["seconds"] / by_workers[2]["seconds"]
    return {
        "workload": {
            "aircraft": AIRCRAFT,
            "logs": len(paths),
            "distinct": distinct,
            "log_duration_s": duration_s,
            "log_bytes_mean": sum(sizes) / len(sizes),
            "total_bytes": sum(sizes),
            "build_seconds": build_s,
        },
        "serial_seconds_per_log": serial_s,
        "serial_logs_per_hour": 3600.0 / serial_s,
        "runs": runs,
        "ratio_2_to_1": ratio,
        "target_ratio": TARGET_RATIO,
        "meets_target": None if ratio is None else ratio >= TARGET_RATIO,
        "checks_ok": all(not r["failed"] and not r["mismatched"] for r in runs),
        "loadavg_before": list(load_before),
        "loadavg_after": list(os.getloadavg()),
    }


def print_report(r: dict[str, Any]) -> None:
    w = r["workload"]
    print()
    print(
        f"cluster analysis: {w['logs']} {w['aircraft']} tlogs ({w['distinct']} distinct), {w['log_duration_s']:.0f} s and "
        f"{w['log_bytes_mean'] / 1e6:.1f} MB each; load average (1 min) {r['loadavg_before'][0]:.2f} before, "
        f"{r['loadavg_after'][0]:.2f} after"
    )
    header = (
        f"{'case':<24} {'seconds':>9} {'logs/hour':>10} {'per core':>9} {'MB/s':>7} {'CPU s/log':>9} {'CPU share':>9} "
        f"{'checks':>7} {'load 1 min':>12}"
    )
    print(header)
    print("-" * len(header))
    s = r["serial_seconds_per_log"]
    print(
        f"{'serial analyze_log':<24} {s * w['logs']:>9.1f} {r['serial_logs_per_hour']:>10.0f} {r['serial_logs_per_hour']:>9.0f}"
    )
    for run in r["runs"]:
        ok = "ok" if not run["failed"] and not run["mismatched"] else "FAIL"
        print(
            f"{'LocalCluster ' + str(run['workers']) + ' worker(s)':<24} {run['seconds']:>9.1f} {run['logs_per_hour']:>10.0f} "
            f"{run['logs_per_hour_per_worker_core']:>9.0f} {run['megabytes_per_second']:>7.1f} "
            f"{run['worker_cpu_seconds_per_log']:>9.3f} {run['worker_cpu_share']:>9.0%} {ok:>7} "
            f"{run['loadavg_1min'][0]:>5.1f}->{run['loadavg_1min'][1]:<5.1f}"
        )
    if r["ratio_2_to_1"] is not None:
        verdict = "pass" if r["meets_target"] else "FAIL"
        print(f"2 workers / 1 worker: {r['ratio_2_to_1']:.2f}x (target >= {r['target_ratio']:g}x): {verdict}")
    print("(serial: the per-log cost in this process times the logs, no Dask; a cluster run includes the client's SHA-256;")
    print(" CPU share: the workers' CPU time over wall time x workers: below 100 % other processes took the cores)")


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--logs", type=int, default=DEFAULT_LOGS, help=f"logs analysed per cluster size (default {DEFAULT_LOGS})")
    parser.add_argument("--distinct", type=int, default=DEFAULT_DISTINCT, help=f"simulated logs (default {DEFAULT_DISTINCT})")
    parser.add_argument(
        "--duration", type=float, default=DEFAULT_DURATION, help=f"simulate --duration [s] (default {DEFAULT_DURATION:g})"
    )
    parser.add_argument("--workers", type=int, nargs="+", default=list(DEFAULT_WORKERS), help="cluster sizes (default 1 2)")
    parser.add_argument("--json", metavar="OUT", help="also write the JSON summary to OUT")
    args = parser.parse_args(argv)
    if args.logs < 1 or not 1 <= args.distinct <= args.logs or min(args.workers) < 1:
        parser.error("need --logs >= --distinct >= 1 and workers >= 1")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)

    def log(text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    result = bench_cluster(args.logs, args.distinct, args.duration, args.workers, log)
    if args.json:
        import bench  # scripts/bench.py: the shared machine block

        Path(args.json).write_text(json.dumps({"machine": bench.machine_info()} | result, indent=2) + "\n")
    print_report(result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
