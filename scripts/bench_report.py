#!/usr/bin/env python
"""Time ``gearmon report`` (issue 6): the maintenance report of one airframe with 1,000 landings.

This is a benchmark, not a test: it prints timings, the ratio to the target and a pass/fail verdict,
and exits 0 whatever the figures are (non-zero only on an error).

Workload (built before the clock starts, in a temporary folder):

* ``--landings`` - 1 synthetic 737 landings of one tail (default 1,000 in all), one per log, UTC
  rising by a day per landing: per strut a true health starting near 1 and drifting (the left main
  down to about 0.6), measured with N(0, 0.035) noise, 2 % of the assessments not assessable, 1 %
  hard landings (:func:`build_landings`); their logs do not exist (the report says so for them);
* the last landing is a real one: a JSBSim landing of the 737 at 2 m/s written as a MAVLink log,
  analysed and ingested, so that the report re-reads its records from the log (Fig. 9).

Timed (``time.perf_counter``), ``--repeat`` runs, median and max:

* ``html``: ``python -m gearmon.cli report TAIL --out FILE.html`` as a subprocess (interpreter
  start-up, imports, store reads, the log re-read, 10 plots, the template). Target: at most 10 s.
* ``html in-process``: :func:`gearmon.report.airframe_report` with the modules imported, split into
  ``collect`` (store, calibrations, the log) and ``render`` (plots and template).
* ``pdf``: the same report printed with WeasyPrint (no target; reported).

Baseline in the same run: ``python -m gearmon.cli status TAIL`` (start-up and the store read alone).

Usage::

    python scripts/bench_report.py                      # table on stdout
    python scripts/bench_report.py --json bench_report.json
    python scripts/bench_report.py --landings 200 --repeat 1    # smoke run
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gearmon.core.assess import StrutAssessment
from gearmon.core.rules import verdict
from gearmon.fleet.store import file_digest, open_store
from gearmon.pipeline.analyze import LandingResult, LogAnalysis, StrutResult, analyze_log
from gearmon.pipeline.cache import CalibrationCache
from gearmon.pipeline.detect import Touchdown
from gearmon.sim.airframe import Airframe, load_airframe
from gearmon.sim.landing import simulate_landing
from gearmon.telemetry.readers import LogData

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench  # scripts/bench.py, beside this file: the shared machine block

AIRCRAFT = "737"
TAIL = "N1000R"
DEFAULT_LANDINGS = 1000
DEFAULT_REPEAT = 3
SEED = 6
#: The acceptance of issue 6. [s]
TARGET_SECONDS = 10.0
TARGET_LANDINGS = 1000
#: First synthetic landing (2023-01-01T00:00:00Z) and the step between landings. [s]
START_UTC = 1_672_531_200.0
SPACING_S = 86_400.0
HEALTH_NOISE = 0.035
HARD_FRACTION = 0.01
NOT_ASSESSED_FRACTION = 0.02


def build_landings(count: int, frame: Airframe, seed: int = SEED) -> list[tuple[LogAnalysis, str]]:
    """``count`` one-landing synthetic logs of one tail in UTC order, with their digests (see the module notes)."""
    rng = np.random.default_rng(seed)
    names = [s.name for s in frame.struts]
    start = {n: rng.uniform(0.95, 1.02) for n in names}
    wear = {n: (-0.4 if n == "left_main" else rng.uniform(-0.05, 0.0)) / max(count, 1) for n in names}
    thresholds = {"sink_rate": frame.sink_rate_limit, "load_factor": frame.load_factor_limit, "source": frame.name}
    out = []
    for i in range(count):
        hard = rng.random() < HARD_FRACTION
        sink = float(rng.uniform(3.1, 3.5) if hard else rng.uniform(1.0, 3.0))
        peak = float(1.0 + 0.35 * sink + rng.normal(0.0, 0.05))
        reasons = [f"sink rate {sink:.2f} m/s > {frame.sink_rate_limit:g} m/s"] if sink > frame.sink_rate_limit else []
        struts = []
        for strut in frame.struts:
            h = float(start[strut.name] + wear[strut.name] * i + rng.normal(0.0, HEALTH_NOISE))
            if rng.random() < NOT_ASSESSED_FRACTION:
                a = StrutAssessment(strut.name, False, reason="no impact in the gear accelerometer near the touchdown")
            else:
                zeta2 = 0.7 * h
                a = StrutAssessment(
                    strut.name, True, damping_index=0.45 + 0.5 * zeta2, zeta2=zeta2, zeta2_sigma=0.01, health=h,
                    health_sigma=float(rng.uniform(0.01, 0.02)), a2=h * strut.damper_a2, paper_zeta2=zeta2, paper_in_range=True,
                    stiffness_ratio=1.0, stiffness_ratio_sigma=0.01, fit_quality=0.999, fc=1.0,
                )  # fmt: skip
            struts.append(StrutResult(a, verdict(a, frame.service_health), contact_time=60.0, rate=200.0))
        td = Touchdown(60.0, 0, "impact", confirmed_by=("EXTENDED_SYS_STATE", "impact"))
        landing = LandingResult(td, START_UTC + i * SPACING_S, sink, peak, tuple(reasons), tuple(struts))
        path = Path(f"/fleet/{TAIL}/{i:05d}.tlog")
        out.append((LogAnalysis(path, LogData(path, "tlog", 85.0), (landing,), frame, thresholds), f"{seed}-{i}"))
    return out


def real_landing(folder: Path, frame: Airframe) -> Path:
    """A JSBSim landing of the airframe at 2 m/s written as a MAVLink log in ``folder``."""
    from gearmon.sim.synthetic import flight_record
    from gearmon.telemetry.writer import write_tlog

    landing = simulate_landing(frame, sink_rate=2.0, health={"left_main": 0.62}, noise=frame.noise_rms, seed=SEED)
    path = folder / "latest.tlog"
    write_tlog(path, flight_record(landing))
    return path


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _timed(cmd: Sequence[str], repeat: int, env: dict[str, str]) -> dict[str, Any]:
    """Wall time (and the child's CPU time, user + system) of ``repeat`` runs of a command."""
    times, cpu = [], []
    for _ in range(repeat):
        c0, t0 = _children_cpu(), time.perf_counter()
        proc = subprocess.run(list(cmd), capture_output=True, text=True, check=False, env=env)
        times.append(time.perf_counter() - t0)
        cpu.append(_children_cpu() - c0)
        if proc.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}: {proc.stderr.strip()}")
    return {
        "seconds": statistics.median(times),
        "seconds_max": max(times),
        "seconds_all": times,
        "cpu_seconds": statistics.median(cpu),
        "command": " ".join(cmd),
    }


def run(landings: int, repeat: int, log: Any, pdf: bool = True) -> dict[str, Any]:
    from gearmon.report import collect, render_report, write_pdf

    frame = load_airframe(AIRCRAFT)
    with tempfile.TemporaryDirectory(prefix="gearmon-bench-report-") as tmp:
        folder = Path(tmp)
        env = dict(os.environ, GEARMON_CACHE=os.environ.get("GEARMON_CACHE", str(folder / "cache")))
        os.environ["GEARMON_CACHE"] = env["GEARMON_CACHE"]
        db = folder / "fleet.db"
        log(f"building {landings - 1} synthetic landings and one JSBSim landing of a {AIRCRAFT} ({TAIL})")
        t0 = time.perf_counter()
        synthetic = build_landings(landings - 1, frame)
        tlog = real_landing(folder, frame)
        cache = CalibrationCache()
        analysis = analyze_log(tlog, frame, cache=cache)
        with open_store(db) as store:
            for item, key in synthetic:
                store.ingest(item, tail=TAIL, aircraft=AIRCRAFT, digest=hashlib.sha256(key.encode()).hexdigest(), size=1)
            digest, size = file_digest(tlog)
            store.ingest(analysis, tail=TAIL, aircraft=AIRCRAFT, digest=digest, size=size)
            stored = store.status(TAIL).landings
        build_s = time.perf_counter() - t0
        log(f"  {stored} landings stored in {build_s:.1f} s")

        cli = [sys.executable, "-m", "gearmon.cli"]
        log("warm-up: one report (fills the calibration cache)")
        html = folder / "report.html"
        _timed([*cli, "report", TAIL, "--db", str(db), "--out", str(html)], 1, env)
        log(f"html: {repeat} run(s) of gearmon report; baseline gearmon status")
        report = _timed([*cli, "report", TAIL, "--db", str(db), "--out", str(html)], repeat, env)
        baseline = _timed([*cli, "status", TAIL, "--db", str(db)], repeat, env)
        size_html = html.stat().st_size

        collect_s, render_s = [], []
        with open_store(db) as store:
            for _ in range(repeat):
                t1 = time.perf_counter()
                data = collect(store, TAIL, cache=cache)
                t2 = time.perf_counter()
                doc = render_report(data)
                t3 = time.perf_counter()
                collect_s.append(t2 - t1)
                render_s.append(t3 - t2)
        pdf_s = pdf_cpu = size_pdf = math.nan
        if pdf:
            log("pdf: WeasyPrint, one run")
            c1, t1 = time.process_time(), time.perf_counter()
            write_pdf(doc, folder / "report.pdf")
            pdf_s, pdf_cpu = time.perf_counter() - t1, time.process_time() - c1
            size_pdf = (folder / "report.pdf").stat().st_size
        rows = doc.count('<tr data-landing="')
        images = doc.count("<img ")

    target = TARGET_SECONDS * landings / TARGET_LANDINGS
    return {
        "workload": {"aircraft": AIRCRAFT, "tail": TAIL, "landings": stored, "build_seconds": build_s, "seed": SEED},
        "html": report
        | {
            "target_seconds": target,
            "ratio_to_target": report["seconds"] / target,
            "meets_target": report["seconds"] <= target,
            "bytes": size_html,
            "baseline_status_seconds": baseline["seconds"],
            "baseline_status_cpu_seconds": baseline["cpu_seconds"],
        },
        "in_process": {"collect_seconds": statistics.median(collect_s), "render_seconds": statistics.median(render_s)},
        "pdf": {"seconds": pdf_s, "cpu_seconds": pdf_cpu, "bytes": size_pdf},
        "checks": {"table_rows": rows, "rows_ok": rows >= stored, "images": images},
    }


def print_report(r: dict[str, Any], machine: dict[str, Any]) -> None:
    w, h, p, c, ip = r["workload"], r["html"], r["pdf"], r["checks"], r["in_process"]
    print()
    print(f"{machine['date_utc']}  {machine['cpu_model']}  cpus={machine['cpu_count']}  python {machine['python']}")
    print(f"airframe {w['tail']} ({w['aircraft']}), {w['landings']} landings; built in {w['build_seconds']:.1f} s (not timed)")
    header = f"{'case':<28} {'median_s':>9} {'max_s':>8} {'cpu_s':>7} {'ratio':>7} {'target':>8} {'result':>6}"
    print(header)
    print("-" * len(header))
    print(
        f"{'gearmon report --out html':<28} {h['seconds']:>9.2f} {h['seconds_max']:>8.2f} {h['cpu_seconds']:>7.2f} "
        f"{h['ratio_to_target']:>7.2f} {'<=' + format(h['target_seconds'], 'g') + ' s':>8} "
        f"{'pass' if h['meets_target'] else 'FAIL':>6}"
    )
    print(
        f"{'  baseline: gearmon status':<28} {h['baseline_status_seconds']:>9.2f} {'':>8} "
        f"{h['baseline_status_cpu_seconds']:>7.2f}"
    )
    print(f"{'  in-process collect':<28} {ip['collect_seconds']:>9.2f}")
    print(f"{'  in-process render':<28} {ip['render_seconds']:>9.2f}")
    print(f"{'WeasyPrint PDF (1 run)':<28} {p['seconds']:>9.2f} {'':>8} {p['cpu_seconds']:>7.2f}")
    print("wall times on a shared machine can exceed the CPU times; cpu_s = the child's user + system time")
    print(
        f"html {h['bytes'] / 1e6:.2f} MB, pdf {p['bytes'] / 1e6:.2f} MB; landings table rows {c['table_rows']} "
        f"({'ok' if c['rows_ok'] else 'MISMATCH'}), {c['images']} images"
    )


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="Time `gearmon report` on one 737 airframe with --landings landings (the last a real JSBSim log) "
        "against the 10 s target; also the in-process split and the WeasyPrint PDF. Always exits 0 unless an error occurs.",
        epilog="Example: python scripts/bench_report.py --json bench_report.json",
    )
    parser.add_argument("--landings", type=int, default=DEFAULT_LANDINGS, help=f"landings in all (default {DEFAULT_LANDINGS})")
    parser.add_argument("--repeat", type=int, default=DEFAULT_REPEAT, help=f"timed runs (default {DEFAULT_REPEAT})")
    parser.add_argument("--json", metavar="OUT", help="also write the JSON summary (with the machine) to OUT")
    parser.add_argument("--no-pdf", dest="pdf", action="store_false", help="skip the WeasyPrint PDF (about 20 s CPU)")
    args = parser.parse_args(argv)
    if args.landings < 2 or args.repeat < 1:
        parser.error("--landings must be at least 2 and --repeat at least 1")

    def log(text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    result = run(args.landings, args.repeat, log, args.pdf)
    machine = bench.machine_info()
    if args.json:
        Path(args.json).write_text(json.dumps({"machine": machine} | result, indent=2) + "\n")
    print_report(result, machine)
    return 0


if __name__ == "__main__":
    sys.exit(main())
