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
  import (about 1 s) is done and timed before the clock starts and is reported apart.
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

Usage::

    python scripts/bench_fleet.py                                   # table on stdout
    python scripts/bench_fleet.py --json bench_fleet.json           # also write the JSON summary
    python scripts/bench_fleet.py --landings 300 --airframes 6 --repeat 1   # smoke run
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gearmon.core.assess import StrutAssessment
from gearmon.core.rules import verdict
from gearmon.fleet import tracking as hl
from gearmon.fleet.store import open_store, table_counts
from gearmon.pipeline.analyze import LandingResult, LogAnalysis, StrutResult
from gearmon.pipeline.detect import Touchdown
from gearmon.sim.airframe import Airframe, load_airframe
from gearmon.telemetry.readers import LogData

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench  # scripts/bench.py, beside this file: the shared machine block

AIRCRAFT = "737"
DEFAULT_LANDINGS = 10_000
DEFAULT_AIRFRAMES = 100
DEFAULT_REPEAT = 5
SEED = 20261213
#: The acceptance of issue 5. [s]
INGEST_TARGET_SECONDS = 30.0
INGEST_TARGET_LANDINGS = 10_000
STATUS_TARGET_SECONDS = 1.0
STATUS_TARGET_AIRFRAMES = 100
#: First landing (2026-01-01T00:00:00Z) and the UTC step between consecutive landings of the fleet. [s]
START_UTC = 1_767_225_600.0
LANDING_SPACING_S = 180.0
#: Touchdown on the autopilot clock (the log's own time) and the log's duration. [s]
TOUCHDOWN_TIME_S = 540.0
LOG_DURATION_S = 600.0
#: Stated size of each log (nothing is read: the store only records it). [bytes]
LOG_SIZE_BYTES = 2_000_000
#: Measurement noise of the assessed health and the range of its reported spread. [-]
HEALTH_NOISE = 0.035
HEALTH_SIGMA = (0.01, 0.02)
#: Share of tails with one fast-degrading strut, of hard landings, of strut assessments not assessable. [-]
DEGRADING_FRACTION = 0.2
HARD_FRACTION = 0.01
NOT_ASSESSED_FRACTION = 0.02
#: Nominal suspension frequency written into the results (not used by the store). [Hz]
FREQUENCY_HZ = 1.6


@dataclass(frozen=True)
class FleetLog:
    """One built log: its tail, the analysis and its identity."""

    tail: str
    analysis: LogAnalysis
    digest: str
    size: int


# -- the builder ----------------------------------------------------------------------------------
def tail_name(k: int) -> str:
    """Tail number of the k-th airframe of the synthetic fleet."""
    return f"N{k:03d}BF"


def _strut(frame: Airframe, name: str, h: float, sigma: float, assessable: bool, contact: float) -> StrutResult:
    if not assessable:
        a = StrutAssessment(name, False, reason="gear record too short after contact (synthetic)")
    else:
        zeta2 = 0.3 * h
        a = StrutAssessment(
            name,
            True,
            damping_index=0.35 + 0.4 * zeta2,
            zeta2=zeta2,
            zeta2_sigma=0.3 * sigma,
            health=h,
            health_sigma=sigma,
            a2=h * next(s.damper_a2 for s in frame.struts if s.name == name),
            paper_zeta2=zeta2,
            paper_in_range=True,
            stiffness_ratio=1.0,
            stiffness_ratio_sigma=sigma,
            fit_quality=0.999,
            fc=FREQUENCY_HZ,
        )
    return StrutResult(
        a,
        verdict(a, frame.service_health),
        contact_time=contact,
        frequency=FREQUENCY_HZ if assessable else math.nan,
        frequency_nominal=FREQUENCY_HZ,
        rate=200.0,
        fuselage_source="CG IMU transfer (SCALED_IMU)",
    )


def build_fleet(landings: int, airframes: int, seed: int = SEED, frame: Airframe | None = None) -> list[FleetLog]:
    """``landings`` one-landing logs dealt round-robin to ``airframes`` tails, in UTC order (see the module notes)."""
    if landings < 1 or airframes < 1:
        raise ValueError("need at least one landing and one airframe")
    frame = load_airframe(AIRCRAFT) if frame is None else frame
    names = [s.name for s in frame.struts]
    rng = np.random.default_rng(seed)
    h0 = rng.uniform(0.92, 1.02, (airframes, len(names)))
    wear = rng.uniform(-5e-4, 0.0, (airframes, len(names)))  # per landing
    per_tail = -(-landings // airframes)
    degrading = rng.random(airframes) < DEGRADING_FRACTION
    for d in np.flatnonzero(degrading):
        # one strut reaches about 0.65 by the tail's last landing
        wear[d, rng.integers(len(names))] = -(h0[d].max() - 0.65) / per_tail * rng.uniform(0.8, 1.2)
    thresholds = {"sink_rate": frame.sink_rate_limit, "load_factor": frame.load_factor_limit, "source": frame.name}
    out = []
    for i in range(landings):
        k, n = i % airframes, i // airframes
        tail = tail_name(k)
        utc = START_UTC + i * LANDING_SPACING_S
        hard = rng.random() < HARD_FRACTION
        sink = float(rng.uniform(3.1, 3.6) if hard else rng.uniform(1.0, 3.0))
        peak = float(1.0 + 0.35 * sink + rng.normal(0.0, 0.05))
        reasons = []
        if sink > frame.sink_rate_limit:
            reasons.append(f"sink rate {sink:.2f} m/s > {frame.sink_rate_limit:g} m/s")
        if peak > frame.load_factor_limit:
            reasons.append(f"peak load factor {peak:.2f} g > {frame.load_factor_limit:g} g")
        struts = []
        for j, name in enumerate(names):
            truth = h0[k, j] + wear[k, j] * n
            h = float(np.clip(truth + rng.normal(0.0, HEALTH_NOISE), 0.05, 2.0))
            sigma = float(rng.uniform(*HEALTH_SIGMA))
            assessable = bool(rng.random() >= NOT_ASSESSED_FRACTION)
            struts.append(_strut(frame, name, h, sigma, assessable, TOUCHDOWN_TIME_S + 0.01 * j))
        td = Touchdown(TOUCHDOWN_TIME_S, 0, "impact", confirmed_by=("EV LAND_COMPLETE",))
        landing = LandingResult(td, utc, sink, peak, tuple(reasons), tuple(struts))
        path = Path(f"/fleet/{tail}/{n:05d}.bin")
        log = LogData(path, "dataflash", LOG_DURATION_S)
        analysis = LogAnalysis(path, log, (landing,), frame, thresholds)
        digest = hashlib.sha256(f"bench_fleet {seed} {i}".encode()).hexdigest()
        out.append(FleetLog(tail, analysis, digest, LOG_SIZE_BYTES))
    return out


def measurements(fleet: Sequence[FleetLog]) -> dict[str, dict[str, list[tuple[float | None, float | None]]]]:
    """Per tail and strut, ``(health, sigma)`` per landing in order (None when not assessed): what the store tracks."""
    out: dict[str, dict[str, list[tuple[float | None, float | None]]]] = {}
    for item in sorted(fleet, key=lambda f: f.analysis.landings[0].touchdown_utc):
        per_strut = out.setdefault(item.tail, {})
        for landing in item.analysis.landings:
            for s in landing.struts:
                a = s.assessment
                per_strut.setdefault(a.name, []).append((a.health, a.health_sigma) if a.assessable else (None, None))
    return out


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


def _states_equal(a: hl.TrackState, b: hl.TrackState) -> bool:
    fields = ("health", "drift", "p_hh", "p_hd", "p_dd")
    close = all(math.isclose(getattr(a, f), getattr(b, f), rel_tol=1e-12, abs_tol=1e-15) for f in fields)
    return close and a.landings == b.landings and a.assessed == b.assessed


def _ingest_fleet(store: Any, fleet: Sequence[FleetLog]) -> tuple[float, int, int]:
    """``Store.ingest`` of every log, timed: (seconds, landings stored, new logs). [s], [-], [-]"""
    stored = new = 0
    t0 = time.perf_counter()
    for item in fleet:
        result = store.ingest(item.analysis, tail=item.tail, aircraft=AIRCRAFT, digest=item.digest, size=item.size)
        new += result.status == "new"
        stored += result.landings
    return time.perf_counter() - t0, stored, new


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
    seconds, stored, new = _ingest_fleet(store, fleet)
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


def _bench(
    path: Path, variant: Path | None, landings: int, airframes: int, repeat: int, log: Callable[[str], None]
) -> dict[str, Any]:
    load_before = os.getloadavg()
    frame = load_airframe(AIRCRAFT)
    log(f"building {landings} landings over {airframes} airframes ({AIRCRAFT}, {len(frame.struts)} struts)")
    t0 = time.perf_counter()
    fleet = build_fleet(landings, airframes, frame=frame)
    build_s = time.perf_counter() - t0
    per = measurements(fleet)
    hard = sum(1 for f in fleet if f.analysis.landings[0].hard_landing)
    log(f"  built in {build_s:.2f} s; {hard} hard landings")

    t0 = time.perf_counter()
    hl._kalman()  # filterpy's import, once per process
    import_s = time.perf_counter() - t0

    log("baseline: gearmon.fleet.tracking.track per tail and strut (no SQL)")
    t0 = time.perf_counter()
    expected = {tail: {name: hl.track(m)[-1] for name, m in struts.items()} for tail, struts in per.items()}
    track_s = time.perf_counter() - t0
    steps = sum(len(m) for struts in per.values() for m in struts.values())
    log(f"  {track_s:.2f} s for {steps} filter steps")

    log(f"ingest: {len(fleet)} logs into {path}")
    store, ingest = _ingest(path, fleet)
    ingest_s, open_s, stored, new = ingest["seconds"], ingest["open_store_seconds"], ingest["stored"], ingest["new"]
    log(f"  {ingest_s:.2f} s ({1e3 * ingest_s / landings:.2f} ms per landing), synchronous = {ingest['synchronous']}")
    with store:
        rows = store.db.execute("SELECT COUNT(*) FROM landings").fetchone()[0]
        tracks = store.db.execute("SELECT COUNT(*) FROM tracks").fetchone()[0]
        store_rows = sum(table_counts(store).values())
        mismatched = []
        for tail, struts in expected.items():
            got = {s.strut: s.state for s in store.status(tail).struts}
            if set(got) != set(struts) or not all(_states_equal(got[n], st) for n, st in struts.items()):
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
    db_bytes = sum(p.stat().st_size for p in path.parent.glob(path.name + "*"))

    sync_full: dict[str, Any] | None = None
    if variant is not None:
        log(f"variant: ingest with PRAGMA synchronous = FULL into {variant}")
        other, sync_full = _ingest(variant, fleet, "FULL")
        other.close()
        log(f"  {sync_full['seconds']:.2f} s ({1e3 * sync_full['seconds'] / landings:.2f} ms per landing)")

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

    target_ingest = INGEST_TARGET_SECONDS * landings / INGEST_TARGET_LANDINGS
    full = landings >= INGEST_TARGET_LANDINGS and airframes >= STATUS_TARGET_AIRFRAMES
    checks = {
        "landings_built": landings,
        "landings_stored": int(rows),
        "landings_reported": stored,
        "new_logs": new,
        "tracks_stored": int(tracks),
        "landings_ok": rows == landings == stored == new,
        "tails_mismatched": mismatched,
        "states_ok": not mismatched,
        "status_json_tails": len(listed),
        "status_json_ok": sorted(listed) == sorted(per),
        "status_table_lines": table_lines,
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
            "statuses": counts,
        },
        "filterpy_import_seconds": import_s,
        "loadavg_before": list(load_before),
        "loadavg_after": list(os.getloadavg()),
        "ingest": {
            "seconds": ingest_s,
            "ms_per_landing": 1e3 * ingest_s / landings,
            "open_store_seconds": open_s,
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
                "commit_sync_ms_per_log": 1e3 * (sync_full["seconds"] - ingest_s) / len(fleet),
            },
        },
        "status": {
            "table": status,
            "json": status_json,
            "tail": status_tail | {"tail": worst},
            "fleet_in_process": {
                "seconds": statistics.median(fleet_times),
                "seconds_max": max(fleet_times),
                "seconds_all": fleet_times,
                "repeat": repeat,
            },
            "baseline_startup": startup,
            "target_seconds": STATUS_TARGET_SECONDS,
            "ratio_to_target": status["seconds"] / STATUS_TARGET_SECONDS,
            "full_size": full,
            "meets_target": status["seconds"] <= STATUS_TARGET_SECONDS,
        },
        "checks": checks,
    }


# -- the PostgreSQL backend ------------------------------------------------------------------------
#: The acceptance of issue 14: 10,000 landings ingested into PostgreSQL. [s]
PG_INGEST_TARGET_SECONDS = 60.0


def bench_postgres(
    landings: int, airframes: int, log: Callable[[str], None], commits: Sequence[str] = ("off", "on")
) -> dict[str, Any]:
    """The same fleet, ingested into a fresh database on a throw-away PostgreSQL server (``tests/pgserver.py``).

    The server runs with PostgreSQL's crash-safe defaults (``fsync``, ``full_page_writes``) on
    loopback TCP, as a fleet's server would, but for the commit: the store's session sets
    ``synchronous_commit = off``, PostgreSQL's counterpart of the SQLite store's ``synchronous =
    NORMAL`` (a crash of the server's machine may lose the last commits, never corrupts; a rerun of
    the ingest restores them). A second run with ``synchronous_commit = on`` (each commit waits for
    its WAL flush) is reported beside it. One client, one transaction per log; the tracked states
    are checked against ``gearmon.fleet.tracking.track`` as for SQLite.
    """
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from pgserver import PgServer  # the tests' throw-away server

    frame = load_airframe(AIRCRAFT)
    fleet = build_fleet(landings, airframes, frame=frame)
    per = measurements(fleet)
    expected = {tail: {name: hl.track(m)[-1] for name, m in struts.items()} for tail, struts in per.items()}
    hl._kalman()
    server = PgServer(durable=True).start()
    runs: dict[str, dict[str, Any]] = {}
    try:
        log(f"postgresql: server {server.bindir.parent.name} on 127.0.0.1:{server.port} (fsync on)")
        for commit in commits:
            url = server.create_database("bench")
            t0 = time.perf_counter()
            store = open_store(url)
            open_s = time.perf_counter() - t0
            store.db.execute(f"SET synchronous_commit = {commit}")
            server0, cpu0 = _server_cpu_seconds(server), time.process_time()
            seconds, stored, new = _ingest_fleet(store, fleet)
            client_cpu, server_cpu = time.process_time() - cpu0, _server_cpu_seconds(server) - server0
            with store:
                rows = sum(table_counts(store).values())
                mismatched = [
                    tail
                    for tail, struts in expected.items()
                    if not (
                        set(got := {s.strut: s.state for s in store.status(tail).struts}) == set(struts)
                        and all(_states_equal(got[n], st) for n, st in struts.items())
                    )
                ]
                t1 = time.perf_counter()
                store.fleet()
                fleet_s = time.perf_counter() - t1
            target = PG_INGEST_TARGET_SECONDS * landings / INGEST_TARGET_LANDINGS
            runs[commit] = {
                "synchronous_commit": commit,
                "seconds": seconds,
                "ms_per_landing": 1e3 * seconds / landings,
                "client_cpu_seconds": client_cpu,
                "server_cpu_seconds": server_cpu,
                "open_store_seconds": open_s,
                "store_rows": rows,
                "store_rows_per_second": rows / seconds,
                "fleet_in_process_seconds": fleet_s,
                "target_seconds_scaled": target,
                "meets_target": seconds <= target,
                "landings_ok": stored == new == landings,
                "tails_mismatched": mismatched,
                "states_ok": not mismatched,
            }
            log(
                f"  synchronous_commit = {commit}: {seconds:.2f} s ({1e3 * seconds / landings:.2f} ms per landing); "
                f"CPU: client {client_cpu:.2f} s, server {server_cpu:.2f} s"
            )
    finally:
        server.stop()
    return {"server": str(server.bindir), "target_seconds": PG_INGEST_TARGET_SECONDS, "runs": runs}


def _server_cpu_seconds(server: Any) -> float:
    """CPU time used so far by the server's processes (the postmaster and its children; Linux /proc). [s]"""
    tick = os.sysconf("SC_CLK_TCK")
    root = int((server.datadir / "postmaster.pid").read_text().split()[0])
    total = 0.0
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue  # the process ended meanwhile
        pid, ppid = int(stat.parent.name), int(fields[1])
        if root in (pid, ppid):
            total += (int(fields[11]) + int(fields[12])) / tick  # utime + stime
    return total


def print_postgres(p: dict[str, Any], sqlite_ingest: dict[str, Any]) -> None:
    print(f"postgresql ({p['server']}, loopback TCP, one client, one transaction per log):")
    print(f"  {'backend':<34} {'ingest_s':>9} {'ms/landing':>11} {'rows/s':>9} {'target':>9} {'result':>6}  cpu, checks")
    print(
        f"  {'sqlite (synchronous ' + sqlite_ingest['synchronous'] + ')':<34} {sqlite_ingest['seconds']:>9.2f} "
        f"{sqlite_ingest['ms_per_landing']:>11.2f} {sqlite_ingest['store_rows_per_second']:>9.0f}"
    )
    for run_ in p["runs"].values():
        ok = run_["landings_ok"] and run_["states_ok"]
        print(
            f"  {'postgresql (synchronous_commit ' + run_['synchronous_commit'] + ')':<34} {run_['seconds']:>9.2f} "
            f"{run_['ms_per_landing']:>11.2f} {run_['store_rows_per_second']:>9.0f} "
            f"{'<=' + format(run_['target_seconds_scaled'], 'g') + ' s':>9} {'pass' if run_['meets_target'] else 'FAIL':>6}  "
            f"client {run_['client_cpu_seconds']:.1f} s + server {run_['server_cpu_seconds']:.1f} s; "
            f"{'states equal health.track' if ok else 'MISMATCH ' + ', '.join(run_['tails_mismatched'])}"
        )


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
