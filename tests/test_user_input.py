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
import os
import signal
import sqlite3
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gearmon.cli import main

LOGS = 8
TRIALS = 10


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
        if db.exists():  # the signal may come before the database is created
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
    assert interrupted >= TRIALS // 2, interrupted
