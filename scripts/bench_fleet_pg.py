"""The PostgreSQL run of scripts/bench_fleet.py: the same synthetic fleet ingested into a throw-away server.

:func:`bench_postgres` starts a server with the tests' ``tests/pgserver.py``, ingests the fleet of
``bench_fleet_data.build_fleet`` with ``synchronous_commit`` off (and on, beside it), counts the
client's and the server's CPU time and checks the tracked states as the SQLite run does;
:func:`print_postgres` prints its table beside the SQLite ingest.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from bench_fleet_data import (
    AIRCRAFT,
    INGEST_TARGET_LANDINGS,
    PG_INGEST_TARGET_SECONDS,
    build_fleet,
    ingest_fleet,
    measurements,
    states_equal,
)

from gearmon.fleet import tracking as hl
from gearmon.fleet.copy import table_counts
from gearmon.fleet.store import open_store
from gearmon.sim.airframe import load_airframe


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
            seconds, stored, new = ingest_fleet(store, fleet)
            client_cpu, server_cpu = time.process_time() - cpu0, _server_cpu_seconds(server) - server0
            with store:
                rows = sum(table_counts(store).values())
                mismatched = [
                    tail
                    for tail, struts in expected.items()
                    if not (
                        set(got := {s.strut: s.state for s in store.status(tail).struts}) == set(struts)
                        and all(states_equal(got[n], st) for n, st in struts.items())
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
