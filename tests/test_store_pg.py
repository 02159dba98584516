"""The fleet store on PostgreSQL (issue 14), against a real throw-away server (``tests/pgserver.py``).

The reference for every check is the SQLite backend, which the rest of the suite tests on its own
(``tests/test_store.py``, ``test_fleet_series.py``): the same logs stored in SQLite and in
PostgreSQL must give the same ``status --json`` and ``history --json``, the same tracks and, through
``gearmon db copy``, the same table contents. Counts and uniqueness are read with plain SQL on
psycopg or sqlite3 connections, none of gearmon's code in between.

The logs are the synthetic fleet of ``scripts/bench_fleet.py`` (:func:`build_fleet`: one landing per
log, :class:`gearmon.pipeline.analyze.LogAnalysis` built directly, no log file), small: 60 landings of 3 tails;
one real tlog (a JSBSim touchdown) goes through ``gearmon ingest --db URL``.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import io
import json
import multiprocessing
import os
import queue
import random
import signal
import sqlite3
import subprocess
import sys
import time
from collections.abc import Sequence
from contextlib import closing, redirect_stderr, redirect_stdout
from pathlib import Path
from types import ModuleType
from typing import Any

import psycopg
import pytest
from numpy.testing import assert_allclose

from gearmon.cli import main
from gearmon.core.errors import StoreError
from gearmon.fleet.store import SCHEMA_VERSION, TABLES, open_store

ROOT = Path(__file__).resolve().parents[1]
LANDINGS, AIRFRAMES = 60, 3
#: build_fleet's seed: this one deals two hard landings and three unassessable struts into the 60
SEED = 9
AIRCRAFT = "737"
#: Tracks recomputed in another order (an out-of-order ingest rebuilds them) run the same filter steps;
#: the tolerance only allows for a different order of floating-point operations. [-]
TRACK_RTOL = 1e-12
TRACK_KEYS = ("health", "tracked_health", "tracked_health_sigma", "drift_per_100", "drift_per_100_sigma", "innovation_sigmas")


def _bench_fleet() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_fleet", ROOT / "scripts" / "bench_fleet.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(spec.name, module)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def fleet() -> list[Any]:
    """60 one-landing logs of 3 tails in UTC order, two of them hard landings."""
    logs = _bench_fleet().build_fleet(LANDINGS, AIRFRAMES, seed=SEED)
    assert sum(f.analysis.landings[0].hard_landing for f in logs) == 2
    return logs


def ingest(location: str | Path, items: Sequence[Any]) -> list[str]:
    """Store the logs through the library, as ``gearmon ingest`` does; the status of each."""
    with open_store(location) as store:
        return [store.ingest(f.analysis, tail=f.tail, aircraft=AIRCRAFT, digest=f.digest, size=f.size).status for f in items]


def run(argv: Sequence[str | Path]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        rc = main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue()


#: Keys whose value is the wall clock of the run (set when the command runs) or the database's name.
VOLATILE = {"database", "recorded_utc", "last_inspection"}


def _strip(doc: Any) -> Any:
    if isinstance(doc, dict):
        return {k: _strip(v) for k, v in doc.items() if k not in VOLATILE}
    if isinstance(doc, list):
        return [_strip(v) for v in doc]
    return doc


def exports(location: str | Path, tails: Sequence[str]) -> dict[str, Any]:
    """``status --json`` of the fleet and of each tail, ``history --json`` of each tail (wall-clock keys removed)."""
    doc: dict[str, Any] = {}
    for argv in (["status", "--json"], *(["status", t, "--json"] for t in tails), *(["history", t, "--json"] for t in tails)):
        rc, out, err = run([*argv, "--db", location])
        assert rc == 0, (argv, err)
        doc[" ".join(argv)] = _strip(json.loads(out))
    for t in tails:  # the removals' time is the wall clock too
        for r in doc[f"history {t} --json"]["removals"]:
            r.pop("utc")
    return doc


def tails_of(items: Sequence[Any]) -> list[str]:
    return sorted({f.tail for f in items})


def pg_rows(url: str, sql: str) -> list[tuple[Any, ...]]:
    with psycopg.connect(url) as conn:
        return list(conn.execute(sql).fetchall())  # type: ignore[arg-type]


def tracks_by_log(location: str | Path, tails: Sequence[str]) -> dict[tuple[str, str], list[float | None]]:
    """Per (log path, strut), the measured and tracked values of ``history``: comparable across ingest orders."""
    out = {}
    with open_store(location, create=False) as store:
        for t in tails:
            for landing in store.history(t)["landings"]:
                for name, s in landing["struts"].items():
                    out[(landing["log"], name)] = [s[k] for k in TRACK_KEYS]
    return out


def assert_same_tracks(got: dict[tuple[str, str], list[Any]], want: dict[tuple[str, str], list[Any]]) -> None:
    assert sorted(got) == sorted(want)
    for key, w in want.items():
        g = got[key]
        assert [v is None for v in g] == [v is None for v in w], key
        assert_allclose(
            [v for v in g if v is not None], [v for v in w if v is not None], rtol=TRACK_RTOL, atol=0, err_msg=str(key)
        )


# --------------------------------------------------------------------------------------------
# 1. the same exports as SQLite


def test_same_logs_give_the_same_exports_as_sqlite(tmp_path: Path, pg_url: str, fleet: list[Any]) -> None:
    """In order, then ack, service and remove on one tail: status and history JSON identical on both backends."""
    lite = tmp_path / "fleet.db"
    tails = tails_of(fleet)
    for location in (lite, pg_url):
        assert ingest(location, fleet) == ["new"] * LANDINGS
        assert run(["ack", tails[0], "--note", "checked", "--db", location])[0] == 0
        rc, _, err = run(["service", tails[1], "left_main", "--utc", "2026-01-02T12:00Z", "--note", "seals", "--db", location])
        assert rc == 0, err
        removed = next(f for f in fleet if f.tail == tails[2])
        rc, _, err = run(["remove", tails[2], removed.digest[:12], "--note", "bad log", "--db", location])
        assert rc == 0, err
    want, got = exports(lite, tails), exports(pg_url, tails)
    assert got == want
    # the exports are not trivially equal: every tail, landing, maintenance action and removal is in them
    assert [a["tail"] for a in want["status --json"]["airframes"]] != []
    assert sum(len(want[f"history {t} --json"]["landings"]) for t in tails) == LANDINGS - 1
    assert len(want[f"history {tails[1]} --json"]["maintenance"]) == 1
    assert len(want[f"history {tails[2]} --json"]["removals"]) == 1


def test_out_of_order_ingest_gives_the_in_order_tracks(tmp_path: Path, pg_url: str, fleet: list[Any]) -> None:
    lite = tmp_path / "in-order.db"
    ingest(lite, fleet)
    shuffled = list(fleet)
    random.Random(14).shuffle(shuffled)
    assert shuffled != fleet
    ingest(pg_url, shuffled)
    tails = tails_of(fleet)
    assert_same_tracks(tracks_by_log(pg_url, tails), tracks_by_log(lite, tails))
    # and the landings are listed in flight order, not ingest order
    with open_store(pg_url, create=False) as store:
        for t in tails:
            orders = [landing["order_utc"] for landing in store.history(t)["landings"]]
            assert orders == sorted(orders) and len(orders) == LANDINGS // AIRFRAMES


def test_a_log_is_stored_once_by_its_sha256(pg_url: str, fleet: list[Any]) -> None:
    first = fleet[:10]
    assert ingest(pg_url, first) == ["new"] * 10
    assert ingest(pg_url, first) == ["duplicate"] * 10
    # the same bytes under another tail: still the first tail's log
    other = dataclasses.replace(first[0], tail="N999XX")
    with open_store(pg_url) as store:
        result = store.ingest(other.analysis, tail=other.tail, aircraft=AIRCRAFT, digest=other.digest, size=other.size)
        assert (result.status, result.tail) == ("duplicate", first[0].tail)
        # a refusal inside the transaction (the tail is a 737) rolls back what it wrote before it
        with pytest.raises(StoreError, match="is a 737"):
            store.ingest(fleet[10].analysis, tail="N999XX", aircraft=AIRCRAFT, digest=fleet[10].digest, size=1)
            store.ingest(fleet[11].analysis, tail="N999XX", aircraft="pa28", digest=fleet[11].digest, size=1)
        assert store.find_log(fleet[10].digest) == "N999XX" and store.find_log(fleet[11].digest) is None
    assert pg_rows(pg_url, "SELECT COUNT(*), COUNT(DISTINCT sha256) FROM logs") == [(11, 11)]
    assert pg_rows(pg_url, "SELECT COUNT(*) FROM landings") == [(11,)]
    assert pg_rows(pg_url, "SELECT COUNT(*) FROM airframes WHERE tail = 'N999XX'") == [(1,)]


# --------------------------------------------------------------------------------------------
# 2. concurrent ingests and a killed client


def _ingest_worker(url: str, items: Sequence[Any], barrier: Any, out: Any) -> None:
    barrier.wait(timeout=60)  # every process opens the empty database (and migrates it) at once
    statuses = ingest(url, items)
    out.put([(f.digest, s) for f, s in zip(items, statuses, strict=True)])


def test_concurrent_ingests_store_each_log_once_with_the_serial_tracks(tmp_path: Path, pg_url: str, fleet: list[Any]) -> None:
    """4 processes, overlapping log sets in different orders, into one fresh database at the same moment."""
    ctx = multiprocessing.get_context("fork")
    rng = random.Random(1414)
    sets = []
    for k in range(4):
        part = [f for i, f in enumerate(fleet) if i % 4 != k]  # each log in 3 of the 4 sets
        rng.shuffle(part)
        sets.append(part)
    barrier, out = ctx.Barrier(len(sets)), ctx.Queue()
    procs = [ctx.Process(target=_ingest_worker, args=(pg_url, part, barrier, out)) for part in sets]
    for p in procs:
        p.start()
    results: list[Any] = []
    deadline = time.monotonic() + 120
    while len(results) < len(procs):
        assert time.monotonic() < deadline, "the ingests did not finish in 120 s"
        assert all(p.exitcode in (None, 0) for p in procs), [p.exitcode for p in procs]  # a failed ingest fails here
        try:
            results.append(out.get(timeout=0.5))
        except queue.Empty:
            pass
    for p in procs:
        p.join(timeout=60)
        assert p.exitcode == 0
    new = [d for r in results for d, s in r if s == "new"]
    assert sorted(new) == sorted(f.digest for f in fleet)  # each log stored by exactly one process
    assert sum(len(r) for r in results) - len(new) == 2 * LANDINGS  # the others said duplicate
    assert pg_rows(pg_url, "SELECT COUNT(*), COUNT(DISTINCT sha256) FROM logs") == [(LANDINGS, LANDINGS)]
    assert pg_rows(pg_url, "SELECT COUNT(*) FROM airframes") == [(AIRFRAMES,)]
    assert pg_rows(pg_url, "SELECT version, application FROM gearmon_schema") == [(SCHEMA_VERSION, "gearmon")]
    lite = tmp_path / "serial.db"
    ingest(lite, fleet)
    tails = tails_of(fleet)
    assert_same_tracks(tracks_by_log(pg_url, tails), tracks_by_log(lite, tails))


def _stalled_worker(url: str, items: Sequence[Any], stall_at: int, marker: str) -> None:
    """Ingest ``items``; in the transaction of log ``stall_at`` (1-based), after its tracks are written: stall."""
    import gearmon.fleet.tracks as gs

    update, calls = gs.update_tracks, []

    def stalled(db: Any, airframe_id: int, orders: Any, relative: bool = False) -> None:
        update(db, airframe_id, orders, relative)
        calls.append(airframe_id)
        if len(calls) == stall_at:
            pid = db.execute("SELECT pg_backend_pid()").fetchone()[0]  # a read: every write before it reached the server
            Path(marker).write_text(str(pid))
            time.sleep(300)

    gs.update_tracks = stalled
    ingest(url, items)


def test_a_client_killed_mid_ingest_leaves_no_half_written_log(tmp_path: Path, pg_url: str, fleet: list[Any]) -> None:
    items, stall_at = fleet[:8], 6
    marker = tmp_path / "stalled"
    proc = multiprocessing.get_context("fork").Process(target=_stalled_worker, args=(pg_url, items, stall_at, str(marker)))
    proc.start()
    try:
        deadline = time.monotonic() + 60
        while not marker.exists() or not marker.read_text():
            assert proc.is_alive() and time.monotonic() < deadline, "the child never reached the stalled transaction"
            time.sleep(0.02)
        backend = int(marker.read_text())
        # the child's transaction holds written rows (INSERT's RowExclusiveLock) that nobody else sees yet
        held = pg_rows(pg_url, f"SELECT COUNT(*) FROM pg_locks WHERE pid = {backend} AND mode = 'RowExclusiveLock'")
        assert held[0][0] >= 4  # logs, landings, assessments, tracks
        assert pg_rows(pg_url, "SELECT COUNT(*) FROM logs") == [(stall_at - 1,)]
        os.kill(proc.pid, signal.SIGKILL)
        proc.join(timeout=30)
    finally:
        if proc.is_alive():
            proc.kill()
            proc.join()
    assert proc.exitcode == -signal.SIGKILL
    deadline = time.monotonic() + 30
    while pg_rows(pg_url, f"SELECT COUNT(*) FROM pg_stat_activity WHERE pid = {backend}") != [(0,)]:
        assert time.monotonic() < deadline, "the server kept the killed client's session"
        time.sleep(0.05)
    # committed logs whole, the stalled one absent, nothing orphaned
    digests = {d for (d,) in pg_rows(pg_url, "SELECT sha256 FROM logs")}
    assert digests == {f.digest for f in items[: stall_at - 1]}
    assert pg_rows(pg_url, "SELECT COUNT(*) FROM landings") == [(stall_at - 1,)]
    assert pg_rows(pg_url, "SELECT COUNT(*) FROM assessments") == [(3 * (stall_at - 1),)]
    assert pg_rows(pg_url, "SELECT COUNT(*) FROM tracks") == [(3 * (stall_at - 1),)]
    tails = tails_of(items)
    lite = tmp_path / "committed.db"
    ingest(lite, items[: stall_at - 1])
    assert_same_tracks(tracks_by_log(pg_url, tails), tracks_by_log(lite, tails))
    # the same ingest again completes it (the killed client's locks went with its session)
    assert ingest(pg_url, items) == ["duplicate"] * (stall_at - 1) + ["new"] * (len(items) - stall_at + 1)
    ingest(lite, items)
    assert_same_tracks(tracks_by_log(pg_url, tails), tracks_by_log(lite, tails))


# --------------------------------------------------------------------------------------------
# 3. gearmon db copy


def table_contents(location: str | Path) -> dict[str, list[tuple[Any, ...]]]:
    """Every row of every table, ordered by its key, read with plain SQL (columns by name, in one order)."""
    out: dict[str, list[tuple[Any, ...]]] = {}
    if isinstance(location, Path):
        conn: Any = sqlite3.connect(location)
    else:
        conn = psycopg.connect(location)
    try:
        for t in TABLES:
            key = "assessment_id" if t == "tracks" else "id"
            cur = conn.execute(f"SELECT * FROM {t} ORDER BY {key}")
            names = sorted(c[0] for c in cur.description)
            cur = conn.execute(f"SELECT {', '.join(names)} FROM {t} ORDER BY {key}")
            out[t] = [tuple(r) for r in cur.fetchall()]
    finally:
        conn.close()
    return out


def test_db_copy_round_trip_sqlite_postgresql_sqlite_is_identical(tmp_path: Path, pg_url: str, fleet: list[Any]) -> None:
    src, back = tmp_path / "src.db", tmp_path / "back.db"
    tails = tails_of(fleet)
    ingest(src, fleet)
    assert run(["ack", tails[0], "--db", src])[0] == 0
    assert run(["service", tails[1], "nose", "--utc", "2026-01-03T00:00Z", "--db", src])[0] == 0
    assert run(["remove", tails[2], fleet[2].digest, "--db", src])[0] == 0
    original = table_contents(src)
    assert all(original[t] for t in TABLES), {t: len(v) for t, v in original.items()}  # every table holds rows

    rc, out, err = run(["db", "copy", src, pg_url])
    assert rc == 0, err
    for t in TABLES:  # the printed counts are the tables' own
        assert f"{t:<12} {len(original[t]):>9} {len(original[t]):>9}" in out
    assert table_contents(pg_url) == original
    rc, _, err = run(["db", "copy", pg_url, back])
    assert rc == 0, err
    assert table_contents(back) == original
    assert exports(back, tails) == exports(src, tails) == exports(pg_url, tails)
    # ids go on after the copied ones: a new log on PostgreSQL gets the next ids
    extra = dataclasses.replace(fleet[0], digest="f" * 64)
    assert ingest(pg_url, [extra]) == ["new"]
    with closing(sqlite3.connect(src)) as con:
        last_copied = con.execute("SELECT MAX(id) FROM logs").fetchone()[0]
    assert pg_rows(pg_url, "SELECT MAX(id) FROM logs") == [(last_copied + 1,)]
    assert pg_rows(pg_url, "SELECT COUNT(*) FROM logs") == [(len(original["logs"]) + 1,)]

    # a target holding a fleet is refused (one line, exit 9), and left as it was; --replace overwrites it
    before = table_contents(back)
    rc, _, err = run(["db", "copy", pg_url, back])
    assert rc == 9 and err.count("\n") == 1 and "already holds a fleet" in err and "--replace" in err, err
    assert table_contents(back) == before
    rc, _, err = run(["db", "copy", pg_url, back, "--replace"])
    assert rc == 0, err
    assert table_contents(back) == table_contents(pg_url)
    rc, _, err = run(["db", "copy", back, back])
    assert rc == 9 and "same database" in err


# --------------------------------------------------------------------------------------------
# 4. the command line on a PostgreSQL URL, and its errors


@pytest.fixture(scope="module")
def tlog(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One simulated 737 touchdown written as a tlog (JSBSim, as ``tests/test_store.py`` makes them)."""
    from gearmon.sim.airframe import load_airframe
    from gearmon.sim.landing import simulate_landing
    from gearmon.sim.synthetic import flight_record
    from gearmon.telemetry.writer import write_tlog

    frame = load_airframe(AIRCRAFT)
    landing = simulate_landing(frame, sink_rate=2.0, health={"left_main": 0.7}, noise=frame.noise_rms, seed=1)
    path = tmp_path_factory.mktemp("pg-tlog") / "landing.tlog"
    write_tlog(path, flight_record(landing))
    return path


def test_cli_ingest_into_postgresql_as_into_sqlite(tmp_path: Path, pg_url: str, tlog: Path) -> None:
    lite = tmp_path / "fleet.db"
    for location in (lite, pg_url):
        rc, out, err = run(["ingest", tlog, "--tail", "N737PG", "--aircraft", AIRCRAFT, "--db", location, "--quiet"])
        assert rc == 0 and "1 new log(s) with 1 landing(s)" in out, err
        rc, out, err = run(["ingest", tlog, "--tail", "N737PG", "--db", location, "--quiet"])
        assert rc == 0 and "already ingested for N737PG" in out, err
    assert exports(pg_url, ["N737PG"]) == exports(lite, ["N737PG"])


def test_gearmon_db_names_a_postgresql_url(pg_url: str, fleet: list[Any], monkeypatch: pytest.MonkeyPatch) -> None:
    ingest(pg_url, fleet[:3])
    monkeypatch.setenv("GEARMON_DB", pg_url)
    rc, out, err = run(["status", "--json"])
    assert rc == 0, err
    assert json.loads(out)["database"] == pg_url
    assert sorted(a["tail"] for a in json.loads(out)["airframes"]) == tails_of(fleet[:3])


def test_the_unix_socket_url_form(pg_server: Any, fleet: list[Any]) -> None:
    tcp = pg_server.create_database()
    ingest(tcp, fleet[:3])
    socket_url = pg_server.socket_url(tcp.rsplit("/", 1)[1])
    assert "host=/" in socket_url
    assert exports(socket_url, tails_of(fleet[:3])) == exports(tcp, tails_of(fleet[:3]))


def test_the_core_does_not_import_the_scale_extra(tmp_path: Path, fleet: list[Any]) -> None:
    """psycopg, dask and distributed stay out of ``import gearmon.cli`` and of a SQLite ``status``."""
    lite = tmp_path / "fleet.db"
    ingest(lite, fleet[:2])
    code = (
        "import sys; from gearmon.cli import main; main(['status', '--db', sys.argv[1]]); "
        "print(sorted({m.split('.')[0] for m in sys.modules} & {'psycopg', 'dask', 'distributed'}))"
    )
    proc = subprocess.run([sys.executable, "-c", code, str(lite)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "[]"


def _closed_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])  # closed again on leaving: nothing listens there


def test_bad_databases_give_one_error_line(pg_server: Any, pg_url: str) -> None:
    from pgserver import PASSWORD_ROLE

    if not pg_rows(pg_url, f"SELECT 1 FROM pg_roles WHERE rolname = '{PASSWORD_ROLE}'"):  # once per server
        pg_server.execute(f"CREATE ROLE {PASSWORD_ROLE} LOGIN PASSWORD 'right'")
    foreign = pg_server.create_database("foreign")
    pg_server.execute("CREATE TABLE notes (id int, body text)", foreign.rsplit("/", 1)[1])
    empty = pg_server.create_database("empty")
    port = pg_server.port
    cases = {
        f"postgresql://postgres@127.0.0.1:{port}/t?no_such_option=1": "not a valid PostgreSQL URL",
        f"postgresql://postgres@127.0.0.1:{_closed_port()}/x": "expected a reachable server",
        f"postgresql://{PASSWORD_ROLE}:wrong@127.0.0.1:{port}/postgres": "password authentication failed",
        f"postgresql://postgres@127.0.0.1:{port}/no_such_db": "does not exist",
        foreign: "another program (tables: notes",
        empty: "holds no fleet data yet",
    }
    for url, expected in cases.items():
        rc, out, err = run(["status", "--db", url])
        assert rc == 9, (url, out, err)
        assert err.count("\n") == 1 and expected in err and "Traceback" not in err, (url, err)
        assert ":wrong@" not in err  # the password is not printed
    # the foreign database was left untouched, the empty one stays empty
    assert pg_rows(foreign, "SELECT table_name FROM information_schema.tables WHERE table_schema = 'public'") == [("notes",)]
    assert pg_rows(empty, "SELECT COUNT(*) FROM information_schema.tables WHERE table_schema = 'public'") == [(0,)]
    # the right password works
    rc, out, err = run(["status", "--db", f"postgresql://{PASSWORD_ROLE}:right@127.0.0.1:{port}/{pg_url.rsplit('/', 1)[1]}"])
    assert rc == 9 and "holds no fleet data yet" in err, err


def test_fleet_report_reads_a_postgresql_store(tmp_path: Path, pg_url: str, fleet: list[Any]) -> None:
    ingest(pg_url, fleet)
    out = tmp_path / "fleet.html"
    rc, _, err = run(["report", "--fleet", "--out", out, "--db", pg_url])
    assert rc == 0, err
    html = out.read_text()
    assert all(t in html for t in tails_of(fleet))
