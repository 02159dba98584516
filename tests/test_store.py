"""Acceptance tests of the fleet store (issue 5): ``gearmon.fleet.store`` and ``gearmon ingest / status / ack``.

Every check compares the store against a source of its own: what was fed in (each synthetic log holds
exactly one touchdown; its SHA-256 computed here), SQLite's ``PRAGMA integrity_check`` and
``foreign_key_check``, SQL counts on a plain ``sqlite3`` connection, and the tracked health
recomputed here with :func:`gearmon.fleet.tracking.track` from the stored measurements in landing order.

The synthetic 737 logs are written once per session, in-process (a JSBSim touchdown, then
``flight_record`` with the boot moved by whole days so that each log has its own UTC and bytes).
"""

from __future__ import annotations

import ctypes
import dataclasses
import datetime as dt
import hashlib
import json
import math
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import textwrap
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from gearmon.cli import main
from gearmon.fleet import tracking as hl
from gearmon.fleet.store import MIGRATIONS, SCHEMA_VERSION, open_store
from gearmon.fleet.tracks import update_tracks as _update_tracks
from gearmon.pipeline.analyze import LogAnalysis, analyze_log
from gearmon.pipeline.cache import CalibrationCache
from gearmon.sim.airframe import load_airframe
from gearmon.sim.landing import simulate_landing
from gearmon.sim.synthetic import BOOT_TIME_UTC, flight_record
from gearmon.telemetry.writer import write_tlog

#: ``scripts/make_fleet_v1_fixture.py`` wrote it: four logs of two 737 tails at schema version 1.
FIXTURE_V1 = Path(__file__).resolve().parent / "data" / "fleet-v1.sqlite"
#: The tables of schema version 1 (``MIGRATIONS[0]``), parents first.
V1_TABLES = ("airframes", "logs", "landings", "assessments")
#: The 737's struts (``aircraft/737``): one assessment row each per landing.
STRUTS_737 = 3
DAY = 86400.0  # [s]


# --------------------------------------------------------------------------------------------
# the synthetic logs, once per session


class SyntheticLogs:
    """Tlogs of simulated 737 landings, each booted ``days`` after ``BOOT_TIME_UTC``.

    ``day1`` .. ``day6``: 2 m/s touchdowns, the left main at health 0.7, each with its own IMU noise,
    booted 1 .. 6 days after ``BOOT_TIME_UTC``; ``hard1``, ``hard2``: 3.5 m/s touchdowns (above the
    737's 3.048 m/s limit: hard landings) booted 10 and 11 days after it. Every log holds exactly one
    touchdown (:data:`LANDINGS_PER_LOG`).
    """

    def __init__(self, folder: Path) -> None:
        self.frame = load_airframe("737")
        noise = self.frame.noise_rms
        soft = simulate_landing(self.frame, sink_rate=2.0, health={"left_main": 0.7}, noise=noise, seed=1)
        hard = simulate_landing(self.frame, sink_rate=3.5, noise=noise, seed=2)
        self.paths: dict[str, Path] = {}
        plan = {f"day{k}": (soft, 100 + k, k) for k in range(1, 7)} | {"hard1": (hard, 201, 10), "hard2": (hard, 202, 11)}
        for name, (landing, seed, days) in plan.items():
            record = flight_record(dataclasses.replace(landing, seed=seed))
            path = folder / f"{name}.tlog"
            write_tlog(path, dataclasses.replace(record, boot_time_utc=BOOT_TIME_UTC + days * DAY))
            self.paths[name] = path
        self._analyses: dict[str, LogAnalysis] = {}

    def __getitem__(self, name: str) -> str:
        return str(self.paths[name])

    def sha256(self, name: str) -> str:
        return hashlib.sha256(self.paths[name].read_bytes()).hexdigest()

    def analysis(self, name: str) -> LogAnalysis:
        """The log analysed with the 737 as ``gearmon ingest`` does (kept: the tests driving ``Store.ingest`` share it)."""
        if name not in self._analyses:
            self._analyses[name] = analyze_log(self.paths[name], self.frame, cache=CalibrationCache())
        return self._analyses[name]


#: A simulated flight has one touchdown, so each synthetic log one landing.
LANDINGS_PER_LOG = 1


@pytest.fixture(scope="session")
def logs(tmp_path_factory: pytest.TempPathFactory) -> SyntheticLogs:
    return SyntheticLogs(tmp_path_factory.mktemp("synthetic-logs"))


def store_ingest(db_path: Path, logs: SyntheticLogs, tail: str, names: list[str]) -> None:
    """Ingest logs through the library (``Store.ingest``), as ``gearmon ingest`` does."""
    with open_store(db_path) as store:
        for name in names:
            path = logs.paths[name]
            store.ingest(logs.analysis(name), tail=tail, aircraft="737", digest=logs.sha256(name), size=path.stat().st_size)


@pytest.fixture(scope="session")
def fleet_db(tmp_path_factory: pytest.TempPathFactory, logs: SyntheticLogs) -> Path:
    """A fleet database holding tail N1 with ``day1`` and ``day2`` (closed: no ``-wal`` beside it)."""
    path = tmp_path_factory.mktemp("fleet") / "fleet.db"
    store_ingest(path, logs, "N1", ["day1", "day2"])
    assert not Path(f"{path}-wal").exists()
    return path


# --------------------------------------------------------------------------------------------
# independent readings of a database


def connect(path: Path) -> sqlite3.Connection:
    """A plain ``sqlite3`` connection, none of gearmon's code in between."""
    return sqlite3.connect(path, isolation_level=None)


def counts(path: Path) -> dict[str, int]:
    """Rows per table."""
    db = connect(path)
    try:
        tables = [t for (t,) in db.execute("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name")]
        return {t: db.execute(f"SELECT COUNT(*) FROM {t}").fetchone()[0] for t in tables}
    finally:
        db.close()


def landings_per_log(path: Path) -> dict[str, int]:
    """Stored landings per log SHA-256 (logs without landings count 0)."""
    db = connect(path)
    try:
        sql = "SELECT g.sha256, COUNT(l.id) FROM logs g LEFT JOIN landings l ON l.log_id = g.id GROUP BY g.id"
        return dict(db.execute(sql).fetchall())
    finally:
        db.close()


def assert_consistent(path: Path) -> None:
    """SQLite's own checks, and no row without its parent or landing without its assessments or tracks."""
    db = connect(path)
    try:
        assert db.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        assert db.execute("PRAGMA foreign_key_check").fetchall() == []
        orphans = {
            "log without its airframe": "SELECT COUNT(*) FROM logs WHERE airframe_id NOT IN (SELECT id FROM airframes)",
            "landing without its log": "SELECT COUNT(*) FROM landings WHERE log_id NOT IN (SELECT id FROM logs)",
            "log without landings": "SELECT COUNT(*) FROM logs WHERE id NOT IN (SELECT log_id FROM landings)",
            "assessment without its landing": (
                "SELECT COUNT(*) FROM assessments WHERE landing_id NOT IN (SELECT id FROM landings)"
            ),
            "landing without assessments": "SELECT COUNT(*) FROM landings WHERE id NOT IN (SELECT landing_id FROM assessments)",
            "track without its assessment": "SELECT COUNT(*) FROM tracks WHERE assessment_id NOT IN (SELECT id FROM assessments)",
            "assessment without its track": "SELECT COUNT(*) FROM assessments WHERE id NOT IN (SELECT assessment_id FROM tracks)",
        }
        found = {what: db.execute(sql).fetchone()[0] for what, sql in orphans.items()}
        assert found == dict.fromkeys(orphans, 0)
    finally:
        db.close()


def expected_tracks(path: Path) -> dict[int, hl.TrackState]:
    """Per assessment id, ``gearmon.fleet.tracking.track`` run over its strut's stored measurements in landing
    order (``order_utc``, then ingest order), one airframe at a time."""
    db = connect(path)
    try:
        rows = db.execute(
            "SELECT l.airframe_id, l.order_utc, l.id, a.id, a.strut, a.health, a.health_sigma "
            "FROM landings l JOIN assessments a ON a.landing_id = l.id"
        ).fetchall()
    finally:
        db.close()
    series: dict[tuple[int, str], list[tuple[float, int, int, float | None, float | None]]] = {}
    for airframe, order, landing, assessment, strut, health, sigma in rows:
        series.setdefault((airframe, strut), []).append((order, landing, assessment, health, sigma))
    out: dict[int, hl.TrackState] = {}
    for items in series.values():
        items.sort(key=lambda r: (r[0], r[1]))
        for (_, _, assessment, _, _), state in zip(items, hl.track([(h, s) for *_, h, s in items]), strict=True):
            out[assessment] = state
    return out


def stored_tracks(path: Path) -> dict[int, hl.TrackState]:
    db = connect(path)
    try:
        rows = db.execute(
            "SELECT assessment_id, health, drift, p_hh, p_hd, p_dd, landings, assessed, nis, jump, scale_num, scale_den "
            "FROM tracks"
        )
        return {row[0]: hl.TrackState(*row[1:8], math.nan if row[8] is None else row[8], bool(row[9]), *row[10:]) for row in rows}
    finally:
        db.close()


def assert_same_states(got: dict[Any, hl.TrackState], want: dict[Any, hl.TrackState]) -> None:
    """Equal keys; equal filter states (the same arithmetic: to 1e-12 relative)."""
    assert sorted(got) == sorted(want)
    for key in want:
        g, w = got[key], want[key]
        assert (g.landings, g.assessed, g.jump) == (w.landings, w.assessed, w.jump), key
        assert_allclose(
            [g.health, g.drift, g.p_hh, g.p_hd, g.p_dd, g.nis, g.scale_num, g.scale_den],
            [w.health, w.drift, w.p_hh, w.p_hd, w.p_dd, w.nis, w.scale_num, w.scale_den],
            rtol=1e-12,
            atol=1e-18,
        )


def assert_tracks_recomputed(path: Path) -> None:
    assert_same_states(stored_tracks(path), expected_tracks(path))


def run(capsys: pytest.CaptureFixture[str], argv: list[str | Path]) -> tuple[int, str, str]:
    """``gearmon ARGV`` in-process: exit code, stdout, stderr."""
    rc = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return rc, captured.out, captured.err


def gearmon_command(*argv: str | Path) -> list[str]:
    """``gearmon ARGV`` as a separate process (``python -m gearmon.cli``)."""
    return [sys.executable, "-m", "gearmon.cli", *map(str, argv)]


def sha256_of(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


# --------------------------------------------------------------------------------------------
# 1. a log ingested twice is stored once


def test_same_log_twice_is_stored_once(tmp_path: Path, logs: SyntheticLogs, capsys: pytest.CaptureFixture[str]) -> None:
    db = tmp_path / "fleet.db"
    rc, out, _ = run(capsys, ["ingest", logs["day1"], "--tail", "N1", "--aircraft", "737", "--db", db, "--quiet"])
    assert rc == 0
    first = counts(db)
    # what was fed in: one log, its one touchdown, the 737's three struts, a tracked state each
    assert {t: first[t] for t in ("airframes", "logs", "landings", "assessments", "tracks")} == {
        "airframes": 1,
        "logs": 1,
        "landings": LANDINGS_PER_LOG,
        "assessments": LANDINGS_PER_LOG * STRUTS_737,
        "tracks": LANDINGS_PER_LOG * STRUTS_737,
    }
    tracks = stored_tracks(db)
    # the same bytes again, and under another name: the identity is the SHA-256, not the path
    renamed = tmp_path / "copy-of-day1.tlog"
    shutil.copyfile(logs["day1"], renamed)
    for path in (logs["day1"], renamed):
        rc, out, err = run(capsys, ["ingest", path, "--tail", "N1", "--db", db, "--quiet"])
        assert rc == 0, err
        assert f"{path}: already ingested for N1 (same SHA-256); nothing added" in out
        assert "0 new log(s) with 0 landing(s), 1 duplicate(s), 0 failed" in out
        assert counts(db) == first
    assert landings_per_log(db) == {logs.sha256("day1"): LANDINGS_PER_LOG}
    assert_same_states(stored_tracks(db), tracks)
    assert_consistent(db)


# --------------------------------------------------------------------------------------------
# 2. two ingest processes at once


def test_two_concurrent_ingests_store_every_landing_once(tmp_path: Path, logs: SyntheticLogs) -> None:
    """Both processes start on a database that does not exist yet (both create and migrate it), both
    create tail N2, and both begin with the same log (``day3``), so that its SHA-256 re-check inside
    the write transaction is what keeps it single."""
    db = tmp_path / "fleet.db"
    sets = [["day3", "day1", "day2"], ["day3", "day4", "day5"]]
    procs = [
        subprocess.Popen(
            gearmon_command("ingest", *[logs[n] for n in names], "--tail", "N2", "--aircraft", "737", "--db", db, "--quiet"),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for names in sets
    ]
    outputs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [err for _, err in outputs]
    fed = sorted({n for names in sets for n in names})
    assert landings_per_log(db) == {logs.sha256(n): LANDINGS_PER_LOG for n in fed}
    assert counts(db)["airframes"] == 1
    stdout = "".join(out for out, _ in outputs)
    # the overlap: stored by one process, reported a duplicate by the other
    assert stdout.count(f"{logs['day3']}: {LANDINGS_PER_LOG} landing(s)") == 1
    assert stdout.count(f"{logs['day3']}: already ingested for N2") == 1
    assert_consistent(db)
    assert_tracks_recomputed(db)


# --------------------------------------------------------------------------------------------
# 3. SIGKILL in the middle of a log's transaction

#: The child: ``gearmon ARGV`` with the second log's transaction stalled after its landings,
#: assessments and tracks are written, before COMMIT; a one-page cache makes SQLite spill the
#: uncommitted pages into the WAL file, so the kill leaves them on disk.
KILLED_CHILD = textwrap.dedent(
    """
    import sqlite3, sys, time
    from pathlib import Path

    import gearmon.fleet.tracks

    marker, argv = Path(sys.argv[1]), sys.argv[2:]
    connect, update_tracks, calls = sqlite3.connect, gearmon.fleet.tracks.update_tracks, []

    def small_cache_connect(*args, **kwargs):
        db = connect(*args, **kwargs)
        db.execute("PRAGMA cache_size = 1")
        return db

    def stalled(db, airframe_id, orders, relative=False):
        update_tracks(db, airframe_id, orders, relative)
        calls.append(airframe_id)
        if len(calls) == 2:
            marker.write_text("in the transaction of the second log")
            time.sleep(300)

    sqlite3.connect = small_cache_connect
    gearmon.fleet.tracks.update_tracks = stalled
    from gearmon.cli import main

    sys.exit(main(argv))
    """
)


def test_sigkill_in_a_transaction_leaves_a_consistent_database(
    tmp_path: Path, logs: SyntheticLogs, capsys: pytest.CaptureFixture[str]
) -> None:
    db, marker, child = tmp_path / "fleet.db", tmp_path / "stalled", tmp_path / "killed_child.py"
    child.write_text(KILLED_CHILD)
    names = ["day1", "day2"]
    argv = ["ingest", *[logs[n] for n in names], "--tail", "N3", "--aircraft", "737", "--db", str(db), "--quiet"]
    proc = subprocess.Popen([sys.executable, str(child), str(marker), *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120.0
        while not marker.exists():
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the child never reached the second log's transaction"
            time.sleep(0.02)
        wal_at_kill = Path(f"{db}-wal").stat().st_size
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.communicate()
    assert proc.returncode == -signal.SIGKILL
    assert wal_at_kill > 0
    # the first log's transaction committed, the second's left nothing
    assert landings_per_log(db) == {logs.sha256("day1"): LANDINGS_PER_LOG}
    assert counts(db)["assessments"] == LANDINGS_PER_LOG * STRUTS_737
    assert_consistent(db)
    assert_tracks_recomputed(db)
    # the same ingest again completes
    rc, out, err = run(capsys, ["ingest", *[logs[n] for n in names], "--tail", "N3", "--db", db, "--quiet"])
    assert rc == 0, err
    assert "1 new log(s) with 1 landing(s), 1 duplicate(s), 0 failed" in out
    assert landings_per_log(db) == {logs.sha256(n): LANDINGS_PER_LOG for n in names}
    assert_consistent(db)
    assert_tracks_recomputed(db)


# --------------------------------------------------------------------------------------------
# 4. a database of schema version 1


def read_v1_rows(db: sqlite3.Connection) -> dict[str, list[tuple[Any, ...]]]:
    """Every row of the version-1 tables, version-1 columns only (as the fixture declares them)."""
    fixture = connect(FIXTURE_V1)
    try:
        columns = {t: [r[1] for r in fixture.execute(f"PRAGMA table_info({t})")] for t in V1_TABLES}
    finally:
        fixture.close()
    return {t: db.execute(f"SELECT {', '.join(columns[t])} FROM {t} ORDER BY id").fetchall() for t in V1_TABLES}


def test_fixture_is_schema_version_1() -> None:
    """The fixture holds what ``MIGRATIONS[0]`` makes, at user_version 1, and real rows."""
    fixture = connect(FIXTURE_V1)
    reference = sqlite3.connect(":memory:", isolation_level=None)
    try:
        MIGRATIONS[0](reference)
        schema = "SELECT type, name, tbl_name, sql FROM sqlite_master ORDER BY name"
        assert fixture.execute(schema).fetchall() == reference.execute(schema).fetchall()
        assert fixture.execute("PRAGMA user_version").fetchone()[0] == 1
        rows = read_v1_rows(fixture)
    finally:
        fixture.close()
        reference.close()
    assert FIXTURE_V1.stat().st_size < 200_000
    # two tails; four logs of one landing each, one of them a CSV table without UTC; the 737's struts
    assert [len(rows[t]) for t in V1_TABLES] == [2, 4, 4, 4 * STRUTS_737]
    landings = {r[0]: r for r in rows["landings"]}
    assert sum(1 for r in landings.values() if r[4] is None) == 1  # touchdown_utc NULL: ordered by ingest time


#: Version 3 (``_migration_3``): the version-1 readings of ``Id`` through its calibration move here ...
PAPER_COLUMNS = ("paper_zeta2", "paper_zeta2_sigma", "paper_health", "paper_health_sigma")
#: ... from these, which now hold only the physical identification (NULL for a pre-v3 row) ...
IDENTIFIED_COLUMNS = ("zeta2", "zeta2_sigma", "health", "health_sigma")
#: ... and these, which a pre-v3 row never had.
IDENTIFIED_ONLY_COLUMNS = ("stiffness_ratio", "stiffness_ratio_sigma", "fit_quality")


def test_schema_version_1_is_migrated_without_loss(tmp_path: Path) -> None:
    """Version 1 to ``SCHEMA_VERSION`` (5): every row and value kept, the old readings moved to the
    paper's columns, the identified ones NULL (none was made), the tracks rebuilt from nothing assessed;
    version 4 adds the empty maintenance and removals tables and gearmon's application_id; version 5
    leaves tails already in the rule's form (N101, N202) as they are and adds ``removals.restored_utc``."""
    assert SCHEMA_VERSION == 5, "a new migration: say here what it promises for version-1 rows"
    db = tmp_path / "fleet-v1.sqlite"
    shutil.copyfile(FIXTURE_V1, db)
    fixture = connect(FIXTURE_V1)
    try:
        before = read_v1_rows(fixture)
        v1_columns = [r[1] for r in fixture.execute("PRAGMA table_info(assessments)")]
    finally:
        fixture.close()
    moved = [v1_columns.index(c) for c in IDENTIFIED_COLUMNS]
    # the fixture's readings are real numbers (else "moved" would prove nothing)
    assert all(row[i] is not None for row in before["assessments"] for i in moved)
    with open_store(db) as store:
        assert store.tails() == ["N101", "N202"]
        statuses = {tail: store.status(tail) for tail in store.tails()}
    migrated = connect(db)
    try:
        assert migrated.execute("PRAGMA user_version").fetchone()[0] == SCHEMA_VERSION
        after = read_v1_rows(migrated)
        v3 = migrated.execute(
            f"SELECT id, method, {', '.join(PAPER_COLUMNS + IDENTIFIED_ONLY_COLUMNS)} FROM assessments ORDER BY id"
        ).fetchall()
        tracks = migrated.execute("SELECT landings, assessed FROM tracks ORDER BY assessment_id").fetchall()
        order = migrated.execute(
            "SELECT l.order_utc, l.touchdown_utc, l.touchdown_time_s, g.ingested_utc "
            "FROM landings l JOIN logs g ON g.id = l.log_id"
        ).fetchall()
        assert migrated.execute("SELECT COUNT(*) FROM inspections").fetchone()[0] == 0
        # version 4: nothing done or removed yet, the file marked as gearmon's
        assert migrated.execute("SELECT COUNT(*) FROM maintenance").fetchone()[0] == 0
        assert migrated.execute("SELECT COUNT(*) FROM removals").fetchone()[0] == 0
        assert migrated.execute("PRAGMA application_id").fetchone()[0] == int.from_bytes(b"gmon", "big")
        assert "restored_utc" in [r[1] for r in migrated.execute("PRAGMA table_info(removals)")]
    finally:
        migrated.close()
    # airframes, logs, landings: every row and column exactly as in version 1
    for table in ("airframes", "logs", "landings"):
        assert after[table] == before[table], table
    # assessments: the same rows; every version-1 column but the four readings unchanged (detail,
    # the original JSON, among them) ...
    assert [r[0] for r in after["assessments"]] == [r[0] for r in before["assessments"]] == [r[0] for r in v3]
    kept = [i for i, c in enumerate(v1_columns) if c not in IDENTIFIED_COLUMNS]
    assert "detail" in [v1_columns[i] for i in kept]
    for old, new in zip(before["assessments"], after["assessments"], strict=True):
        assert [new[i] for i in kept] == [old[i] for i in kept]
        # ... the readings now NULL: no identification was made for these landings ...
        assert [new[i] for i in moved] == [None] * len(moved)
    for old, row in zip(before["assessments"], v3, strict=True):
        method, paper, identified_only = row[1], row[2 : 2 + len(PAPER_COLUMNS)], row[2 + len(PAPER_COLUMNS) :]
        # ... their values, bit for bit, in the paper's columns, marked as the index's
        assert method == "index"
        assert list(paper) == [old[i] for i in moved]
        assert list(identified_only) == [None] * len(IDENTIFIED_ONLY_COLUMNS)
    # the tracks are rebuilt from identified readings only: every landing counted, none assessed
    assert len(tracks) == len(before["assessments"])
    assert {assessed for _, assessed in tracks} == {0}
    for tail, status in statuses.items():
        assert {s.strut for s in status.struts} == {"nose", "left_main", "right_main"}, tail
        for s in status.struts:
            assert (s.state.landings, s.state.assessed, s.status) == (status.landings, 0, "NO DATA"), (tail, s.strut)
    # order_utc: the touchdown's UTC, else the log's ingest time plus the touchdown's time in it
    assert len(order) == len(before["landings"])
    for order_utc, utc, t, ingested in order:
        assert order_utc is not None
        want = utc if utc is not None else dt.datetime.fromisoformat(ingested).timestamp() + t
        assert order_utc == pytest.approx(want, abs=1e-6)
    assert_consistent(db)
    assert_tracks_recomputed(db)


def test_newer_schema_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    db = tmp_path / "fleet-future.sqlite"
    shutil.copyfile(FIXTURE_V1, db)
    future = connect(db)
    future.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
    future.close()
    digest = sha256_of(db)
    for argv in (["status"], ["ingest", "whatever.tlog", "--tail", "N101"]):
        rc, out, err = run(capsys, [*argv, "--db", db])
        assert rc == 9
        assert f"{db} has schema version {SCHEMA_VERSION + 1}, newer than this gearmon's {SCHEMA_VERSION}" in err
        assert "upgrade gearmon" in err
        assert out == ""
    assert sha256_of(db) == digest


# --------------------------------------------------------------------------------------------
# 5. bad input


def test_status_of_an_unknown_tail(tmp_path: Path, fleet_db: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for argv in (["status", "NOPE"], ["history", "NOPE"], ["ack", "NOPE"]):
        rc, out, err = run(capsys, [*argv, "--db", fleet_db])
        assert rc == 9
        assert f"unknown tail 'NOPE' in {fleet_db} (tails stored: N1)" in err
        assert out == ""
    rc, _, err = run(capsys, ["status", "--db", tmp_path / "missing.db"])
    assert rc == 9
    assert f"no fleet database at {tmp_path / 'missing.db'}" in err
    assert not (tmp_path / "missing.db").exists()


def test_a_database_that_is_not_sqlite(tmp_path: Path, logs: SyntheticLogs, capsys: pytest.CaptureFixture[str]) -> None:
    db = tmp_path / "notes.txt"
    db.write_text("tail N1: left main serviced 2026-01-03\n")
    content = db.read_bytes()
    for argv in (["status"], ["status", "N1"], ["ingest", logs["day1"], "--tail", "N1", "--aircraft", "737"], ["ack", "N1"]):
        rc, out, err = run(capsys, [*argv, "--db", db])
        assert rc == 9
        assert f"{db} is not a SQLite database" in err
        assert "expected a gearmon fleet database" in err
        assert out == ""
    assert db.read_bytes() == content
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def _drop_dac_capabilities() -> None:
    """``preexec_fn`` for root: drop CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH and CAP_FOWNER from the
    bounding set, so that the interpreter exec'd as uid 0 has none of them and obeys the files' mode
    bits as any user does."""
    libc = ctypes.CDLL(None, use_errno=True)
    pr_capbset_drop = 24
    for cap in (1, 2, 3):
        if libc.prctl(pr_capbset_drop, cap, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "prctl(PR_CAPBSET_DROP)")


@pytest.fixture
def read_only_dir(tmp_path: Path) -> Iterator[tuple[Path, Any]]:
    """A folder the test's child processes can read but not write, and the ``preexec_fn`` making them such.

    As root, mode bits do not stop writes; the children then run as uid 0 without the capabilities
    that override them (``nobody`` cannot run this interpreter when it lives under ``/root``).
    """
    folder = Path(tempfile.mkdtemp(prefix="read-only-", dir=tmp_path))
    preexec = None
    if os.geteuid() == 0:
        if not sys.platform.startswith("linux"):
            pytest.skip("running as root: dropping capabilities needs Linux")
        preexec = _drop_dac_capabilities
    probe = folder / "probe"
    probe.write_text("")
    probe.chmod(0o444)
    folder.chmod(0o555)
    try:
        try:
            attempt = subprocess.run(
                [sys.executable, "-c", f"open({str(probe)!r}, 'a')"], preexec_fn=preexec, capture_output=True, text=True
            )
        except subprocess.SubprocessError as exc:
            pytest.skip(f"cannot drop the capabilities that override file modes: {exc}")
        if attempt.returncode == 0:
            pytest.skip("the child process can still write a read-only file (capabilities not dropped)")
        assert "PermissionError" in attempt.stderr
        yield folder, preexec
    finally:
        folder.chmod(0o755)


def test_a_read_only_database(
    read_only_dir: tuple[Path, Any], fleet_db: Path, logs: SyntheticLogs, capsys: pytest.CaptureFixture[str]
) -> None:
    """A WAL database in a folder the user cannot write (no ``-wal`` or ``-shm`` beside it): ingest
    refuses with exit 9 and changes nothing; status still reads it."""
    folder, preexec = read_only_dir
    folder.chmod(0o755)
    db = folder / "fleet.db"
    shutil.copyfile(fleet_db, db)
    db.chmod(0o444)
    folder.chmod(0o555)
    digest = sha256_of(db)
    ingest = subprocess.run(
        gearmon_command("ingest", logs["day3"], "--tail", "N1", "--db", db, "--quiet"),
        preexec_fn=preexec,
        capture_output=True,
        text=True,
    )
    assert ingest.returncode == 9, ingest.stderr
    assert f"the fleet database {db}: it is read-only" in ingest.stderr
    assert "give a writable --db PATH" in ingest.stderr
    assert "Traceback" not in ingest.stderr
    assert sha256_of(db) == digest
    assert sorted(p.name for p in folder.iterdir()) == ["fleet.db", "probe"]
    status = subprocess.run(
        gearmon_command("status", "N1", "--json", "--db", db), preexec_fn=preexec, capture_output=True, text=True
    )
    assert status.returncode == 0, status.stderr
    doc = json.loads(status.stdout)
    stored = counts(fleet_db)
    assert (doc["tail"], doc["logs"], doc["landings"]) == ("N1", stored["logs"], stored["landings"])
    assert sha256_of(db) == digest


def test_a_log_that_fails_to_read(tmp_path: Path, logs: SyntheticLogs, capsys: pytest.CaptureFixture[str]) -> None:
    """A corrupt log and a missing one among good ones: the good ones are stored, each bad one named."""
    db = tmp_path / "fleet.db"
    corrupt = tmp_path / "corrupt.tlog"
    corrupt.write_bytes(np.random.default_rng(5).bytes(4096))
    missing = tmp_path / "missing.tlog"
    argv = ["ingest", logs["day1"], corrupt, logs["day2"], missing, "--tail", "N5", "--aircraft", "737", "--db", db, "--quiet"]
    rc, out, err = run(capsys, argv)
    assert rc == 8
    assert f"{corrupt} is not a flight log: expected a MAVLink .tlog" in err
    assert f"cannot read the log {missing}: No such file or directory" in err
    assert "2 new log(s) with 2 landing(s), 0 duplicate(s), 2 failed" in out
    assert landings_per_log(db) == {logs.sha256("day1"): LANDINGS_PER_LOG, logs.sha256("day2"): LANDINGS_PER_LOG}
    assert_consistent(db)


def test_a_new_tail_needs_its_aircraft(
    tmp_path: Path, fleet_db: Path, logs: SyntheticLogs, capsys: pytest.CaptureFixture[str]
) -> None:
    db = tmp_path / "fleet.db"
    shutil.copyfile(fleet_db, db)
    digest, before = sha256_of(db), counts(db)
    rc, out, err = run(capsys, ["ingest", logs["day3"], "--tail", "N9", "--db", db, "--quiet"])
    assert rc == 9
    assert f"tail N9 is not in {db} yet: give its type with --aircraft NAME|PATH" in err
    assert out == ""
    assert counts(db) == before
    assert sha256_of(db) == digest


def test_a_new_tail_without_aircraft_creates_no_database(
    tmp_path: Path, logs: SyntheticLogs, capsys: pytest.CaptureFixture[str]
) -> None:
    db = tmp_path / "new" / "fleet.db"
    rc, out, err = run(capsys, ["ingest", logs["day3"], "--tail", "N9", "--db", db, "--quiet"])
    assert rc == 9
    assert f"tail N9 is not in {db} (no database yet): give its type with --aircraft NAME|PATH" in err
    assert out == ""
    assert not db.parent.exists(), "nothing was done, so nothing is written"


def test_an_aircraft_other_than_the_stored_one(
    tmp_path: Path, fleet_db: Path, logs: SyntheticLogs, capsys: pytest.CaptureFixture[str]
) -> None:
    db = tmp_path / "fleet.db"
    shutil.copyfile(fleet_db, db)
    digest, before = sha256_of(db), counts(db)
    rc, out, err = run(capsys, ["ingest", logs["day3"], "--tail", "N1", "--aircraft", "pa28", "--db", db, "--quiet"])
    assert rc == 9
    assert f"tail N1 is a 737 in {db}, not a pa28" in err
    assert out == ""
    assert counts(db) == before
    assert sha256_of(db) == digest


# --------------------------------------------------------------------------------------------
# 6. landings arriving out of order


def history_by_log(path: Path, tail: str) -> list[tuple[str, dict[str, Any]]]:
    """(log file name, per strut tracked view) in the store's landing order."""
    with open_store(path, create=False) as store:
        doc = store.history(tail)
    return [(Path(landing["log"]).name, landing["struts"]) for landing in doc["landings"]]


def test_out_of_order_landings_give_the_in_order_tracks(tmp_path: Path, logs: SyntheticLogs) -> None:
    """day3 then day1 (earlier), then day2 (between them): the tracks are those of day1, day2, day3."""
    shuffled, in_order = tmp_path / "shuffled.db", tmp_path / "in-order.db"
    store_ingest(shuffled, logs, "N6", ["day3", "day1"])
    store_ingest(shuffled, logs, "N6", ["day2"])
    store_ingest(in_order, logs, "N6", ["day1", "day2", "day3"])
    got, want = history_by_log(shuffled, "N6"), history_by_log(in_order, "N6")
    assert [name for name, _ in got] == [name for name, _ in want] == ["day1.tlog", "day2.tlog", "day3.tlog"]
    for (name, g), (_, w) in zip(got, want, strict=True):
        assert sorted(g) == sorted(w), name
        for strut in w:
            keys = ["health", "tracked_health", "tracked_health_sigma", "drift_per_100", "drift_per_100_sigma"]
            assert_allclose(
                [g[strut][k] for k in keys], [w[strut][k] for k in keys], rtol=1e-12, atol=1e-18, err_msg=f"{name} {strut}"
            )
    # the UTC the logs carry (the boot moved by 1, 2, 3 days) is the order
    db = connect(shuffled)
    try:
        utc = dict(db.execute("SELECT g.path, l.touchdown_utc FROM landings l JOIN logs g ON g.id = l.log_id").fetchall())
    finally:
        db.close()
    days = {Path(p).name: (u - BOOT_TIME_UTC) / DAY for p, u in utc.items()}
    assert days == {name: pytest.approx(float(name[3]), abs=0.01) for name in ("day1.tlog", "day2.tlog", "day3.tlog")}
    assert_tracks_recomputed(shuffled)
    assert_tracks_recomputed(in_order)


# --------------------------------------------------------------------------------------------
# 7. INSPECT after a hard landing until gearmon ack


def status_doc(capsys: pytest.CaptureFixture[str], db: Path, tail: str) -> dict[str, Any]:
    rc, out, err = run(capsys, ["status", tail, "--json", "--db", db])
    assert rc == 0, err
    doc: dict[str, Any] = json.loads(out)
    return doc


def test_ack_clears_inspect_until_the_next_hard_landing(
    tmp_path: Path, logs: SyntheticLogs, capsys: pytest.CaptureFixture[str]
) -> None:
    # 3.5 m/s is above the 737's hard-landing sink rate: the simulation's truth
    assert logs.frame.sink_rate_limit < 3.5
    db = tmp_path / "fleet.db"
    rc, out, err = run(capsys, ["ingest", logs["hard1"], "--tail", "N7", "--aircraft", "737", "--db", db, "--quiet"])
    assert rc == 0, err
    assert f"{logs['hard1']}: 1 landing(s), 1 hard: N7 needs INSPECT" in out
    doc = status_doc(capsys, db, "N7")
    assert doc["status"] == "INSPECT"
    (event,) = doc["inspect"]
    assert any(reason.startswith("sink rate") for reason in event["reasons"])
    assert doc["actions"][0].startswith("inspect the gear: hard landing") and "gearmon ack N7" in doc["actions"][0]

    rc, out, err = run(capsys, ["ack", "N7", "--note", "no damage found", "--db", db])
    assert rc == 0, err
    assert "N7: inspection recorded; 1 hard landing(s) acknowledged" in out
    doc = status_doc(capsys, db, "N7")
    assert doc["inspect"] == []
    assert doc["status"] == hl.worst([s["status"] for s in doc["struts"]]) != "INSPECT"
    assert doc["last_inspection"] is not None
    sql = connect(db)
    try:
        assert sql.execute("SELECT landing_upto, note FROM inspections").fetchall() == [
            (sql.execute("SELECT MAX(id) FROM landings").fetchone()[0], "no damage found")
        ]
    finally:
        sql.close()

    rc, out, err = run(capsys, ["ingest", logs["hard2"], "--tail", "N7", "--db", db, "--quiet"])
    assert rc == 0, err
    doc = status_doc(capsys, db, "N7")
    assert doc["status"] == "INSPECT"
    sql = connect(db)
    try:
        (newest,) = sql.execute(
            "SELECT l.id FROM landings l JOIN logs g ON g.id = l.log_id WHERE g.sha256 = ?", (logs.sha256("hard2"),)
        )
    finally:
        sql.close()
    assert [e["landing_id"] for e in doc["inspect"]] == [newest[0]]


# --------------------------------------------------------------------------------------------
# 8. the store's tracking equals gearmon.fleet.tracking.track (hypothesis)

measurement = st.one_of(
    st.just((None, None)),  # not assessed: stored as NULL health and spread
    st.tuples(st.floats(0.0, 1.5), st.one_of(st.none(), st.floats(0.0, 0.3))),
)
landing = st.tuples(st.integers(0, 12), st.lists(measurement, min_size=2, max_size=2))


@settings(max_examples=20, deadline=None)
@given(batches=st.lists(st.lists(landing, min_size=1, max_size=6), min_size=1, max_size=4))
def test_stored_tracks_equal_health_track(batches: list[list[tuple[int, list[tuple[float | None, float | None]]]]]) -> None:
    """Landings (order time, measurement per strut) arrive in batches, in any order and with ties;
    after each batch ``update_tracks`` runs inside the batch's transaction, as ``Store.ingest`` does.
    The stored states equal ``health.track`` over each strut's measurements sorted by (order time,
    arrival), and ``Store.rebuild`` gives them again."""
    with tempfile.TemporaryDirectory(prefix="gearmon-store-") as tmp:
        path = Path(tmp) / "fleet.db"
        arrivals: list[tuple[float, int, list[int], list[tuple[float | None, float | None]]]] = []
        with open_store(path) as store:
            with store.transaction() as db:
                db.execute("INSERT INTO airframes VALUES (1, 'H1', '737', 0.7, '2026-01-01T00:00:00+00:00')")
                db.execute(
                    "INSERT INTO logs VALUES (1, 1, 'x', 'h1.tlog', 0, 'tlog', NULL, 0, 1, '[]', '2026-01-01T00:00:00+00:00')"
                )
            for batch in batches:
                with store.transaction() as db:
                    for order, pairs in batch:
                        cur = db.execute(
                            "INSERT INTO landings (log_id, airframe_id, touchdown_time_s, hard_landing, detail, order_utc) "
                            "VALUES (1, 1, 0.0, 0, '{}', ?)",
                            (float(order),),
                        )
                        ids = []
                        for strut, (health, sigma) in zip(("left_main", "right_main"), pairs, strict=True):
                            row = (cur.lastrowid, strut, health, sigma)
                            ids.append(
                                db.execute(
                                    "INSERT INTO assessments (landing_id, strut, verdict, health, health_sigma, detail) "
                                    "VALUES (?, ?, 'OK', ?, ?, '{}')",
                                    row,
                                ).lastrowid
                            )
                        arrivals.append((float(order), len(arrivals), ids, pairs))
                    _update_tracks(db, 1, [float(order) for order, _ in batch])
            incremental = stored_tracks(path)
            store.rebuild("H1")
            rebuilt = stored_tracks(path)
        arrivals.sort(key=lambda a: (a[0], a[1]))
        want: dict[int, hl.TrackState] = {}
        for k in range(2):
            states = hl.track([a[3][k] for a in arrivals])
            want.update({a[2][k]: s for a, s in zip(arrivals, states, strict=True)})
        assert_same_states(incremental, want)
        assert_same_states(rebuilt, want)
