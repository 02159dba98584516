"""Issue 27, acceptance 4: Ctrl-C (SIGINT) at 10 random moments of an 8-log ingest.

Each time: no traceback, one line and exit code 130 (or 0 when the signal came after the last log),
the database consistent with whole logs only (each stored log holds all its landings, SQLite's
integrity and foreign-key checks pass), and the same ingest run again completes the database to
exactly the 8 logs, with the tracked health an uninterrupted ingest gives.

The 8 logs are 3 s uav20 landings of one ``gearmon simulate --series 8`` (one touchdown each). The
ingests run in processes forked from this one after gearmon and scipy are imported (the moments fall
in the ingest, not in Python's start-up), each with a SIGINT sent by ``os.kill`` at a moment drawn
with a seeded generator, uniformly over the measured length of the uninterrupted ingest.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import shutil
import signal
import sqlite3
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from child_process import gearmon_child

from gearmon.cli import main

LOGS = 8
TRIALS = 10
#: How long the ``ingest --workers`` process may take to store its first log (a local cluster starts in
#: about 7 s on the loaded 2-core machine) or to exit after its Ctrl-C. A limit on a hang, not a timing check. [s]
RUN = 120.0


def _forked(argv: list[str], out: Path, delay: float | None) -> tuple[int, str]:
    """``gearmon ARGV`` in a forked child (stdout and stderr to files); SIGINT after ``delay`` [s]. Exit code, stderr."""
    import gearmon.pipeline.analyze  # noqa: F401  # imported here once, so that the child starts at the ingest

    err = out.with_suffix(".err")
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        code = 99
        try:
            signal.signal(signal.SIGINT, signal.default_int_handler)
            fd_out = os.open(out, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            fd_err = os.open(err, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            os.dup2(fd_out, 1)
            os.dup2(fd_err, 2)
            import sys

            sys.stdout = io.TextIOWrapper(os.fdopen(1, "wb", closefd=False), line_buffering=True)
            sys.stderr = io.TextIOWrapper(os.fdopen(2, "wb", closefd=False), line_buffering=True)
            code = main(argv)
        except BaseException:
            import traceback

            traceback.print_exc()
        finally:
            with contextlib.suppress(BaseException):
                sys.stdout.flush()
                sys.stderr.flush()
            os._exit(code)
    if delay is not None:
        time.sleep(delay)
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGINT)
    _, status = os.waitpid(pid, 0)
    return os.waitstatus_to_exitcode(status), err.read_text(encoding="utf-8", errors="replace")


def _tables(db: Path) -> set[str]:
    """The tables of a SQLite database file."""
    con = sqlite3.connect(db)
    try:
        return {name for (name,) in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
    finally:
        con.close()


def _db_rows(db: Path) -> dict[str, Any]:
    """Read with plain sqlite3: the logs' SHA-256, landings per log, the checks, and the tracked health in order."""
    con = sqlite3.connect(db)
    try:
        return {
            "logs": {sha for (sha,) in con.execute("SELECT sha256 FROM logs")},
            "per_log": dict(
                con.execute("SELECT g.sha256, COUNT(l.id) FROM logs g LEFT JOIN landings l ON l.log_id = g.id GROUP BY g.id")
            ),
            "integrity": con.execute("PRAGMA integrity_check").fetchone()[0],
            "foreign_keys": con.execute("PRAGMA foreign_key_check").fetchall(),
            "tracks": con.execute(
                "SELECT l.touchdown_utc, a.strut, t.health, t.p_hh FROM tracks t JOIN assessments a ON a.id = t.assessment_id "
                "JOIN landings l ON l.id = a.landing_id ORDER BY l.order_utc, a.strut"
            ).fetchall(),
        }
    finally:
        con.close()


@pytest.fixture(scope="module")
def series(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    folder = tmp_path_factory.mktemp("interrupt")
    argv = ["simulate", "--sink-rate", "1.5", "--aircraft", "uav20", "--duration", "3", "--noise", "--seed", "3"]
    argv += ["--series", str(LOGS), "--utc", "2026-03-01T06:00Z", "--tlog", str(folder / "u-{n}.tlog")]
    argv += ["--csv", str(folder / "u-{n}.csv")]  # the same flights exported as CSV (duplicate landings)
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(argv) == 0
    paths = sorted(folder.glob("u-*.tlog"))
    assert len(paths) == LOGS
    return paths


def test_sigint_at_random_moments_of_an_ingest(tmp_path: Path, series: list[Path]) -> None:
    digests = {hashlib.sha256(p.read_bytes()).hexdigest() for p in series}
    assert len(digests) == LOGS

    def ingest(db: Path, name: str, delay: float | None) -> tuple[int, str]:
        argv = ["ingest", *map(str, series), "--tail", "U1", "--aircraft", "uav20", "--db", str(db), "--quiet"]
        return _forked(argv, tmp_path / f"{name}.out", delay)

    reference = tmp_path / "reference.db"
    start = time.monotonic()
    code, err = ingest(reference, "reference", None)
    length = time.monotonic() - start
    assert code == 0, err
    want = _db_rows(reference)
    assert want["logs"] == digests
    assert set(want["per_log"].values()) == {1}  # one touchdown per simulated flight
    rng = np.random.default_rng(27)
    interrupted = 0
    for trial, moment in enumerate(rng.uniform(0.0, length, TRIALS)):
        db = tmp_path / f"trial{trial}.db"
        code, err = ingest(db, f"trial{trial}", float(moment))
        assert "Traceback" not in err, (moment, err)
        assert code in (0, 130), (moment, code, err)
        if code == 130:
            interrupted += 1
            lines = [line for line in err.splitlines() if line.strip()]
            assert lines and "interrupted (Ctrl-C)" in lines[-1], err
            assert sum("interrupted" in line for line in lines) == 1, err
        tables = _tables(db) if db.exists() else set()
        # the signal may come before the database is created, or between sqlite creating its empty
        # file and the schema's one transaction committing: then no table at all, never part of one
        if tables:
            assert {"logs", "landings", "assessments", "tracks"} <= tables, tables
            got = _db_rows(db)
            assert got["integrity"] == "ok" and got["foreign_keys"] == []
            assert got["logs"] <= digests
            assert set(got["per_log"].values()) <= {1}  # whole logs only
        code, err = ingest(db, f"rerun{trial}", None)
        assert code == 0, err
        got = _db_rows(db)
        assert got["logs"] == digests and got["per_log"] == want["per_log"]
        assert got["integrity"] == "ok" and got["foreign_keys"] == []
        # the tracks as the uninterrupted ingest made them (same landings, same order: same filter steps)
        assert [r[:2] for r in got["tracks"]] == [r[:2] for r in want["tracks"]]
        np.testing.assert_allclose([r[2:] for r in got["tracks"]], [r[2:] for r in want["tracks"]], rtol=1e-12)
    # the moments fall inside the ingest: most trials were interrupted (0 only when the signal came after the end)
    print(f"{interrupted} of {TRIALS} ingests interrupted (uninterrupted ingest {length:.2f} s); each completed to {LOGS} logs")
    assert interrupted >= TRIALS // 2, interrupted


def _ingest_on_workers_interrupted(db: Path, series: list[Path]) -> tuple[int, str, list[str]]:
    """``gearmon ingest --workers 2`` of ``series`` into ``db`` as its own process, SIGINT as soon as its first
    log's line is printed: its exit code, its stderr and the lines it printed."""
    ingest = ["ingest", *map(str, series), "--tail", "U1", "--aircraft", "uav20", "--db", str(db), "--quiet"]
    with gearmon_child([*ingest, "--workers", "2"], db.parent, RUN) as child:
        first = child.lines.get(timeout=RUN)
        assert first is not None and first.startswith(f"{series[0]}: 1 landing"), (first, child.err)
        child.proc.send_signal(signal.SIGINT)
        code = child.proc.wait(RUN)
    printed = [first, *iter(child.lines.get_nowait, None)]
    return code, "\n".join(child.stderr()), printed


def test_sigint_mid_ingest_on_local_workers(tmp_path: Path, series: list[Path]) -> None:
    """``gearmon ingest --workers 2`` of the 8 logs as its own process, SIGINT as soon as its first log is stored
    (the log's line printed; logs are stored in input order, one transaction each): one line on stderr, no
    traceback, exit 130; the database holds whole logs only, the first ones of the input, every one printed;
    the same ingest run again (here in this process, serially) completes it to the 8 logs with the tracks of an
    uninterrupted ingest. On a loaded machine the signal can land after the last log: such a run (exit 0,
    nothing on stderr, all 8 stored) did not test an interruption and is repeated, up to 3 runs in all."""
    ingest = ["ingest", *map(str, series), "--tail", "U1", "--aircraft", "uav20", "--quiet"]
    for attempt in range(3):
        db = tmp_path / f"fleet-{attempt}.db"
        code, stderr, printed = _ingest_on_workers_interrupted(db, series)
        if not (code == 0 and not stderr and len(_db_rows(db)["logs"]) == LOGS):
            break
    ingest += ["--db", str(db)]
    assert "Traceback" not in stderr, stderr
    assert stderr.splitlines() == ["gearmon ingest: interrupted (Ctrl-C); work completed before it is kept, nothing half-written"]
    assert code == 130, (code, stderr)
    got = _db_rows(db)
    assert got["integrity"] == "ok" and got["foreign_keys"] == []
    stored = len(got["logs"])
    assert 1 <= stored < LOGS, stored  # the first log's line came before the signal; the signal came before the last
    digests = [hashlib.sha256(p.read_bytes()).hexdigest() for p in series]
    assert got["logs"] == set(digests[:stored])  # in input order, whole logs only
    assert set(got["per_log"].values()) == {1}  # one touchdown per simulated flight
    assert [line.split(":")[0] for line in printed] == [str(p) for p in series[: len(printed)]]
    assert len(printed) <= stored  # every log said stored is in the database
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(ingest) == 0  # the re-run
        assert main([*ingest[:-3], "--db", str(tmp_path / "reference.db"), "--quiet"]) == 0  # uninterrupted
    got, want = _db_rows(db), _db_rows(tmp_path / "reference.db")
    assert got["logs"] == set(digests) and got["per_log"] == want["per_log"]
    assert [r[:2] for r in got["tracks"]] == [r[:2] for r in want["tracks"]]
    # the same landings in the same order: the same filter steps, to rounding
    np.testing.assert_allclose([r[2:] for r in got["tracks"]], [r[2:] for r in want["tracks"]], rtol=1e-12)


# --------------------------------------------------------------------------------------------
# tails: one rule at the edge, stored rows migrated


def _run(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str, str]:
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse: exit 2 after its usage line
        code = exc.code if isinstance(exc.code, int) else 1
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _airframes(db: Path) -> list[tuple[str, int]]:
    """(tail, logs) per stored airframe, read with plain sqlite3."""
    con = sqlite3.connect(db)
    try:
        return con.execute(
            "SELECT a.tail, COUNT(g.id) FROM airframes a LEFT JOIN logs g ON g.airframe_id = a.id GROUP BY a.id ORDER BY a.tail"
        ).fetchall()
    finally:
        con.close()


def test_a_tail_typed_three_ways_is_one_airframe(tmp_path: Path, series: list[Path], capsys: pytest.CaptureFixture[str]) -> None:
    db = str(tmp_path / "fleet.db")
    for path, tail in zip(series[:3], (" n28pa", "N28PA ", "n28Pa")):
        code, out, err = _run(capsys, ["ingest", str(path), "--tail", tail, "--aircraft", "uav20", "--db", db, "--quiet"])
        assert code == 0, err
        assert "gearmon ingest: N28PA (uav20): 1 new log(s)" in out
    assert _airframes(Path(db)) == [("N28PA", 3)]
    code, out, err = _run(capsys, ["status", "n28pa", "--db", db, "--json"])
    assert code == 0, err
    doc = json.loads(out)
    assert (doc["tail"], doc["logs"], doc["landings"]) == ("N28PA", 3, 3)
    # the rule's bounds: 32 characters pass it (an unknown tail then: exit 9), 33 do not (exit 2)
    assert _run(capsys, ["status", "x" * 32, "--db", db])[0] == 9
    code, _, err = _run(capsys, ["status", "x" * 33, "--db", db])
    assert code == 2 and "at most 32" in err


def _to_schema_4(db: Path, tails: dict[str, str], aircraft: dict[str, str] | None = None) -> None:
    """Rename stored tails and take the file back to schema version 4 (as gearmon 0.1 left it), with plain sqlite3."""
    con = sqlite3.connect(db)
    try:
        for old, new in tails.items():
            con.execute("UPDATE airframes SET tail = ? WHERE tail = ?", (new, old))
        for tail, kind in (aircraft or {}).items():
            con.execute("UPDATE airframes SET aircraft = ? WHERE tail = ?", (kind, tail))
        con.execute("ALTER TABLE removals DROP COLUMN restored_utc")
        con.execute("PRAGMA user_version = 4")
        con.commit()
    finally:
        con.close()


def test_migration_5_merges_tails_typed_several_ways(
    tmp_path: Path, series: list[Path], capsys: pytest.CaptureFixture[str]
) -> None:
    """Three airframes ' N28PA', 'n28pa', 'N28PA' of gearmon 0.1 become one, tracked as if ingested under one tail."""
    one, three = str(tmp_path / "one.db"), tmp_path / "three.db"
    logs = [str(p) for p in series[:3]]
    assert _run(capsys, ["ingest", *logs, "--tail", "N28PA", "--aircraft", "uav20", "--db", one, "--quiet"])[0] == 0
    for path, tail in zip(logs, ("A", "B", "C")):
        assert _run(capsys, ["ingest", path, "--tail", tail, "--aircraft", "uav20", "--db", str(three), "--quiet"])[0] == 0
    _to_schema_4(three, {"A": " N28PA", "B": "n28pa", "C": "N28PA"})
    assert len(_airframes(three)) == 3
    code, out, err = _run(capsys, ["status", "n28pa", "--db", str(three), "--json"])
    assert code == 0, err
    assert _airframes(three) == [("N28PA", 3)]
    assert json.loads(out)["landings"] == 3
    want, got = _db_rows(Path(one)), _db_rows(three)
    assert got["integrity"] == "ok" and got["foreign_keys"] == []
    assert [r[:2] for r in got["tracks"]] == [r[:2] for r in want["tracks"]]
    np.testing.assert_allclose([r[2:] for r in got["tracks"]], [r[2:] for r in want["tracks"]], rtol=1e-12)


def test_migration_5_refuses_one_tail_of_two_types(
    tmp_path: Path, series: list[Path], capsys: pytest.CaptureFixture[str]
) -> None:
    db = tmp_path / "fleet.db"
    for path, tail in zip(series[:2], ("A", "B")):
        assert _run(capsys, ["ingest", str(path), "--tail", tail, "--aircraft", "uav20", "--db", str(db), "--quiet"])[0] == 0
    _to_schema_4(db, {"A": "n7", "B": "N7"}, aircraft={"N7": "pa28"})
    code, out, err = _run(capsys, ["status", "--db", str(db)])
    assert code == 9 and out == ""
    assert "'n7', 'N7'" in err and "different types" in err and len(err.strip().splitlines()) == 1
    con = sqlite3.connect(db)
    try:  # nothing changed: the migration's transaction rolled back
        assert con.execute("PRAGMA user_version").fetchone()[0] == 4
        assert sorted(con.execute("SELECT tail, aircraft FROM airframes")) == [("N7", "pa28"), ("n7", "uav20")]
    finally:
        con.close()


# --------------------------------------------------------------------------------------------
# NO DATA is no number


def test_no_data_shows_no_health(tmp_path: Path, shared_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The PX4 sample has one landing and no gear accelerometer the uav20 could use: every strut NO DATA, 0 of 1 assessed."""
    db = str(tmp_path / "fleet.db")
    log = str(shared_dir / "logs" / "pyulog_sample_px4_events.ulg")
    assert _run(capsys, ["ingest", log, "--tail", "X1", "--aircraft", "uav20", "--db", db, "--quiet"])[0] == 0
    code, out, err = _run(capsys, ["status", "X1", "--db", db])
    assert code == 0, err
    rows = [line.split() for line in out.splitlines() if "NO DATA" in line and line.startswith("  ")]
    assert len(rows) == 3
    for row in rows:  # strut, NO, DATA, health, drift, service in, assessed
        assert row[3:] == ["-", "-", "-", "0/1"], row
    assert "1.000" not in out and "0.300" not in out  # the filter's prior
    doc = json.loads(_run(capsys, ["status", "X1", "--db", db, "--json"])[1])
    for strut in doc["struts"]:
        assert strut["status"] == "NO DATA"
        assert [strut[k] for k in ("health", "health_sigma", "drift_per_100", "drift_per_100_sigma")] == [None] * 4


# --------------------------------------------------------------------------------------------
# Ctrl-C in every command, and outputs' folders checked before the work


def _interrupt(*_: Any, **__: Any) -> Any:
    raise KeyboardInterrupt


@pytest.fixture(scope="module")
def one_log_db(tmp_path_factory: pytest.TempPathFactory, series: list[Path]) -> Path:
    """A fleet database holding series[0] under N1 (closed: copied whole by the tests that need one)."""
    db = tmp_path_factory.mktemp("one-log") / "fleet.db"
    argv = ["ingest", str(series[0]), "--tail", "N1", "--aircraft", "uav20", "--db", str(db), "--quiet"]
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(argv) == 0
    return db


@pytest.mark.parametrize(
    ("command", "target"),
    [
        (["simulate", "--sink-rate", "2"], "gearmon.sim.landing.simulate_landing"),
        (["analyze", "{log}", "--aircraft", "uav20"], "gearmon.pipeline.analyze.analyze_log"),
        (["ingest", "{log}", "--tail", "N1", "--aircraft", "uav20", "--db", "{db}"], "gearmon.pipeline.analyze.analyze_log"),
        (["report", "N1", "--out", "{tmp}/r.html", "--db", "{db}"], "gearmon.report.airframe_report"),
        (["calibrate"], "gearmon.core.calibration.calibrate_linear"),
        (["status", "--db", "{db}"], "gearmon.fleet.store.Store.fleet"),
    ],
    ids=lambda v: v[0] if isinstance(v, list) else None,
)
def test_ctrl_c_is_one_line_and_exit_130(
    command: list[str],
    target: str,
    tmp_path: Path,
    series: list[Path],
    one_log_db: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    db = tmp_path / "fleet.db"
    shutil.copyfile(one_log_db, db)
    before = _db_rows(db)
    monkeypatch.setattr(target, _interrupt)
    argv = [a.format(log=series[1], db=db, tmp=tmp_path) for a in command]
    code, _, err = _run(capsys, argv)
    assert code == 130, (code, err)
    assert "Traceback" not in err
    assert err.strip().splitlines() == [
        f"gearmon {command[0]}: interrupted (Ctrl-C); work completed before it is kept, nothing half-written"
    ]
    assert _db_rows(db) == before  # the stored log kept, nothing added
    assert not (tmp_path / "r.html").exists()


@pytest.mark.parametrize(
    ("command", "target"),
    [
        (["simulate", "--sink-rate", "2", "--tlog", "{tmp}/no-such-folder/x.tlog"], "gearmon.sim.landing.simulate_landing"),
        (["simulate", "--sink-rate", "2", "--csv", "{tmp}/a-file/x.csv"], "gearmon.sim.landing.simulate_landing"),
        (["report", "N1", "--out", "{tmp}/no-such-folder/r.html", "--db", "{tmp}/fleet.db"], "gearmon.report.airframe_report"),
        (["calibrate", "--plot", "{tmp}/no-such-folder/c.png"], "gearmon.core.calibration.calibrate_linear"),
    ],
    ids=lambda v: " ".join(v[:1] + v[-2:-1]) if isinstance(v, list) else None,
)
def test_an_output_folder_is_checked_before_the_work(
    command: list[str], target: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "a-file").write_text("not a folder\n", encoding="utf-8")

    def work(*_: Any, **__: Any) -> Any:
        raise AssertionError("the work started before the output's folder was checked")

    monkeypatch.setattr(target, work)
    code, out, err = _run(capsys, [a.format(tmp=tmp_path) for a in command])
    assert code == 10, err
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    assert "does not exist" in err or "is not a folder" in err


# --------------------------------------------------------------------------------------------
# one landing from several sources; a removed log stays out until restored


def _landings(db: Path) -> list[tuple[str, str, list[str]]]:
    """(log file name, its warnings as JSON, the landing's notes) per stored landing, with plain sqlite3."""
    con = sqlite3.connect(db)
    try:
        rows = con.execute(
            "SELECT g.path, g.warnings, l.detail FROM landings l JOIN logs g ON g.id = l.log_id ORDER BY l.order_utc"
        ).fetchall()
    finally:
        con.close()
    return [(Path(p).name, w, json.loads(d)["notes"]) for p, w, d in rows]


def test_one_landing_from_three_sources_is_stored_once(
    tmp_path: Path, series: list[Path], capsys: pytest.CaptureFixture[str]
) -> None:
    """A CSV export without the nose's gear accelerometer (nose from the CG IMU alone), the tlog, the full CSV:
    one landing, from the tlog (all three struts from their own gear stream); the tracks hold one reading."""
    tlog, csv = series[0], series[0].with_suffix(".csv")
    rows = csv.read_text(encoding="utf-8").splitlines()
    drop = rows[0].split(",").index("gear_GEAR_N_mps2")
    poor = tmp_path / "no-nose-gear.csv"
    poor.write_text(
        "\n".join(",".join(c for i, c in enumerate(r.split(",")) if i != drop) for r in rows) + "\n", encoding="utf-8"
    )
    db, alone = str(tmp_path / "fleet.db"), str(tmp_path / "tlog-alone.db")
    for path in (poor, tlog, csv, series[1]):
        code, _, err = _run(capsys, ["ingest", str(path), "--tail", "D1", "--aircraft", "uav20", "--db", db, "--quiet"])
        assert code == 0, err
    stored = _landings(Path(db))
    assert [name for name, _, _ in stored] == [tlog.name, series[1].name]  # the next day's landing is another one
    assert len(stored[0][2]) == 1 and "no-nose-gear.csv" in stored[0][2][0] and "richer" in stored[0][2][0]
    assert stored[1][2] == []
    con = sqlite3.connect(db)
    try:
        warnings = dict(con.execute("SELECT path, warnings FROM logs"))
        assessed = con.execute("SELECT a.strut, t.assessed FROM tracks t JOIN assessments a ON a.id = t.assessment_id").fetchall()
    finally:
        con.close()
    csv_notes = json.loads(warnings[str(csv.resolve())])
    assert any(tlog.name in n and "not stored twice" in n for n in csv_notes), csv_notes
    assert sorted(assessed) == sorted(
        [(s, 1) for s in ("left_main", "nose", "right_main")] + [(s, 2) for s in ("left_main", "nose", "right_main")]
    )
    # the tracked health and its sigma are those of the tlog's landing alone (no reading counted twice)
    for path in (tlog, series[1]):
        assert _run(capsys, ["ingest", str(path), "--tail", "D1", "--aircraft", "uav20", "--db", alone, "--quiet"])[0] == 0
    got = json.loads(_run(capsys, ["status", "D1", "--db", db, "--json"])[1])["struts"]
    want = json.loads(_run(capsys, ["status", "D1", "--db", alone, "--json"])[1])["struts"]
    for g, w in zip(got, want, strict=True):
        assert g["strut"] == w["strut"]
        np.testing.assert_allclose([g["health"], g["health_sigma"]], [w["health"], w["health_sigma"]], rtol=1e-12)


def test_a_removed_log_is_refused_until_restored(tmp_path: Path, series: list[Path], capsys: pytest.CaptureFixture[str]) -> None:
    db = str(tmp_path / "fleet.db")
    logs = [str(p) for p in series[:2]]
    ingest = ["ingest", *logs, "--tail", "R1", "--aircraft", "uav20", "--db", db, "--quiet"]
    assert _run(capsys, ingest)[0] == 0
    assert _run(capsys, ["remove", "R1", logs[1], "--db", db])[0] == 0
    code, out, err = _run(capsys, ingest)  # the bulk re-ingest
    assert code == 9
    errors = [line for line in err.splitlines() if "error:" in line]
    assert len(errors) == 1 and series[1].name in errors[0] and "gearmon restore R1" in errors[0]
    assert "0 new log(s)" in out and "1 duplicate(s)" in out and "1 removed before (refused)" in out
    assert len(_db_rows(Path(db))["logs"]) == 1
    code, out, err = _run(capsys, ["restore", "r1", logs[1], "--note", "log was fine", "--db", db])
    assert code == 0, err
    assert _run(capsys, ["restore", "R1", logs[1], "--db", db])[0] == 9  # restored already: nothing to lift
    assert _run(capsys, ingest)[0] == 0
    assert _db_rows(Path(db))["logs"] == {hashlib.sha256(p.read_bytes()).hexdigest() for p in series[:2]}
    doc = json.loads(_run(capsys, ["history", "R1", "--db", db, "--json"])[1])
    assert len(doc["removals"]) == 1 and doc["removals"][0]["restored_utc"] is not None
    assert "log was fine" in doc["removals"][0]["note"]


def test_a_touchdown_time_says_its_clock_and_utc(
    shared_dir: Path, series: list[Path], capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """The PX4 sample's touchdown on the log's clock with the UTC of its GPS (a SITL log: its clock is
    UNIX time already); the same log with its GPS topics renamed carries no UTC, said so; a
    simulated tlog's has its UTC."""
    sample = shared_dir / "logs" / "pyulog_sample_px4_events.ulg"
    code, out, err = _run(capsys, ["analyze", str(sample)])
    assert code == 0, err
    (line,) = [line for line in out.splitlines() if line.startswith("  landing 1:")]
    assert "t = 1710773376.35 s on the log's clock (2024-03-18 14:49:36.350 UTC)" in line
    no_gps = tmp_path / "no_gps.ulg"  # the same length: every name of the topics' formats and subscriptions
    no_gps.write_bytes(
        sample.read_bytes().replace(b"vehicle_gps_position", b"vehicle_gps_pos1tion").replace(b"sensor_gps", b"sensor_gp5")
    )
    code, out, err = _run(capsys, ["analyze", str(no_gps)])
    assert code == 0, err
    (line,) = [line for line in out.splitlines() if line.startswith("  landing 1:")]
    assert "s on the log's clock (the log carries no UTC)" in line
    code, out, err = _run(capsys, ["analyze", str(series[0])])
    assert code == 0, err
    (line,) = [line for line in out.splitlines() if line.startswith("  landing 1:")]
    assert "s on the log's clock (2026-03-01 06:01:" in line and " UTC)" in line  # booted 06:00 UTC, landing 60 s in


def test_history_lists_services_where_they_fall(tmp_path: Path, series: list[Path], capsys: pytest.CaptureFixture[str]) -> None:
    """Three daily landings (2026-03-01..03, 06:01 UTC), a service on 03-02 at 12:00: listed between landings 2 and 3;
    the jump legend only when a row has a jump (none here: one healthy strut)."""
    db = str(tmp_path / "fleet.db")
    assert _run(capsys, ["ingest", *map(str, series[:3]), "--tail", "H1", "--aircraft", "uav20", "--db", db, "--quiet"])[0] == 0
    argv = ["service", "H1", "left_main", "--utc", "2026-03-02T12:00Z", "--note", "seals", "--db", db]
    assert _run(capsys, argv)[0] == 0
    code, out, err = _run(capsys, ["history", "H1", "--db", db])
    assert code == 0, err
    lines = out.splitlines()
    rows = [i for i, line in enumerate(lines) if line[:4].strip() in ("1", "2", "3")]
    (service,) = [i for i, line in enumerate(lines) if "left_main serviced" in line]
    assert rows[1] < service < rows[2], out
    assert "2026-03-02 12:00" in lines[service]
    doc = json.loads(_run(capsys, ["history", "H1", "--db", db, "--json"])[1])
    jumps = any(s["jump"] for landing in doc["landings"] for s in landing["struts"].values())
    assert ("a jump:" in lines[0]) == jumps
