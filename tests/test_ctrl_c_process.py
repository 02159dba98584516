"""Issue 27: Ctrl-C as a terminal sends it, a SIGINT to a running ``gearmon`` process, in the middle of its work.

``tests/test_user_input.py`` raises the KeyboardInterrupt in-process for every command and sends the signal
to ``ingest`` (serial and on workers); here the signal goes to ``simulate --series`` (writing one tlog per
landing) once its second log appears, to ``analyze`` of several logs at its first result line, and to ``report``
once it has opened the fleet database: exit 130,
gearmon's one line on stderr and no traceback, every result printed before it complete, and no file
half-written (each tlog kept is byte for byte the one an uninterrupted run writes; no temporary left).
"""

from __future__ import annotations

import contextlib
import os
import queue
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from child_process import ROOT, gearmon_child

#: A limit on a hang (the process starting, or exiting after its Ctrl-C), not a timing check. [s]
RUN = 180.0
LANDINGS = 6
#: Runs tried until one is interrupted: on a loaded machine the signal can land after the last landing. [-]
ATTEMPTS = 3
SIMULATE = ["simulate", "--aircraft", "uav20", "--sink-rate", "1.5", "--duration", "3", "--noise", "--seed", "5"]
SIMULATE += ["--series", str(LANDINGS), "--utc", "2026-03-01T06:00Z"]


def _interrupted(argv: list[str], cwd: Path, after: Any) -> tuple[int, list[str], list[str]]:
    """``gearmon ARGV`` as its own process in ``cwd``; SIGINT as soon as ``after(lines printed so far)`` holds
    (polled every 10 ms). Its exit code, its stdout lines and its stderr lines (empty lines left out)."""
    printed: list[str] = []
    with gearmon_child(argv, cwd, RUN) as child:
        deadline = time.monotonic() + RUN
        while child.proc.poll() is None and time.monotonic() < deadline:
            with contextlib.suppress(queue.Empty):
                if (line := child.lines.get(timeout=0.01)) is not None:
                    printed.append(line)
            if after(printed):
                child.proc.send_signal(signal.SIGINT)
                break
        code = child.proc.wait(RUN)
    printed += [line for line in iter(child.lines.get_nowait, None)]
    return code, printed, child.stderr()


def _one_line(command: str) -> list[str]:
    return [f"gearmon {command}: interrupted (Ctrl-C); work completed before it is kept, nothing half-written"]


def test_ctrl_c_mid_simulate_series_keeps_whole_logs(tmp_path: Path) -> None:
    """SIGINT while the series' second log is being written (the table of the series is printed at its end):
    exit 130, one line; the tlogs kept are the first ones of the series, each byte for byte the uninterrupted
    run's; nothing else in the folder (no temporary, no half-written log)."""
    full = tmp_path / "full"
    full.mkdir()
    done = subprocess.run(
        [sys.executable, "-m", "gearmon.cli", *SIMULATE, "--tlog", "s-{n}.tlog"],
        cwd=full, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True, text=True, timeout=RUN,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert len(list(full.glob("s-*.tlog"))) == LANDINGS

    for attempt in range(ATTEMPTS):
        cut = tmp_path / f"cut-{attempt}"
        cut.mkdir()
        # the signal once the second log is in the folder (written atomically): the third is being made
        second = cut / "s-2.tlog"
        code, _, err = _interrupted([*SIMULATE, "--tlog", "s-{n}.tlog"], cut, lambda _, f=second: f.exists())
        kept = sorted(p.name for p in cut.iterdir())
        if code != 0 or kept != sorted(p.name for p in full.iterdir()):
            break  # an interrupted run (else the signal came after the last landing: nothing was interrupted)
    assert err == _one_line("simulate"), err
    assert code == 130, (code, err)
    assert 1 <= len(kept) < LANDINGS, kept
    assert kept == [f"s-{n}.tlog" for n in range(1, len(kept) + 1)]  # the first ones, nothing else
    for name in kept:
        assert (cut / name).read_bytes() == (full / name).read_bytes(), name


def test_ctrl_c_mid_analyze_of_several_logs(tmp_path: Path) -> None:
    """``analyze`` of six logs, SIGINT at its first log's result: exit 130, one line on stderr, no traceback;
    the lines printed before it name the first logs in input order."""
    done = subprocess.run(
        [sys.executable, "-m", "gearmon.cli", *SIMULATE, "--tlog", "s-{n}.tlog"],
        cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True, text=True, timeout=RUN,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    logs = [str(tmp_path / f"s-{n}.tlog") for n in range(1, LANDINGS + 1)]

    def names_a_log(printed: list[str]) -> bool:
        return any(line.startswith(log) for line in printed for log in logs)

    for _ in range(ATTEMPTS):
        code, printed, err = _interrupted(["analyze", *logs, "--aircraft", "uav20"], tmp_path, names_a_log)
        named = [log for line in printed for log in logs if line.startswith(log)]
        if code != 0 or named != logs:
            break  # an interrupted run (else the signal came after the last log: nothing was interrupted)
    assert "Traceback" not in "\n".join(err)
    assert err == _one_line("analyze"), err
    assert code == 130, (code, err)
    assert 1 <= len(named) < LANDINGS and named == logs[: len(named)], named


def _opened(pid: int, path: Path) -> bool:
    """Whether the process ``pid`` holds ``path`` open (its file descriptors, as Linux's /proc lists them)."""
    with contextlib.suppress(OSError):
        for fd in os.listdir(f"/proc/{pid}/fd"):
            with contextlib.suppress(OSError):
                if os.readlink(f"/proc/{pid}/fd/{fd}") == str(path):
                    return True
    return False


def _dump(db: Path) -> list[str]:
    """The database's rows and schema as SQL, read with plain sqlite3."""
    import sqlite3

    con = sqlite3.connect(db)
    try:
        return list(con.iterdump())
    finally:
        con.close()


def test_ctrl_c_mid_report(tmp_path: Path) -> None:
    """``report`` of a six-landing airframe (``simulate --series`` and ``ingest``), SIGINT once the report has opened
    the fleet database (its matplotlib imported, the report's queries and figures to come): exit 130, one line on
    stderr, no traceback; no report and no temporary in its folder; the database's rows (sqlite3) unchanged."""
    run = {"cwd": tmp_path, "env": dict(os.environ, PYTHONPATH=str(ROOT)), "capture_output": True, "text": True, "timeout": RUN}
    done = subprocess.run([sys.executable, "-m", "gearmon.cli", *SIMULATE, "--tlog", "s-{n}.tlog"], **run)  # type: ignore[call-overload]
    assert done.returncode == 0, done.stderr
    db = tmp_path / "fleet.db"
    logs = [str(tmp_path / f"s-{n}.tlog") for n in range(1, LANDINGS + 1)]
    argv = ["ingest", *logs, "--tail", "R1", "--aircraft", "uav20", "--db", str(db), "--quiet"]
    done = subprocess.run([sys.executable, "-m", "gearmon.cli", *argv], **run)  # type: ignore[call-overload]
    assert done.returncode == 0, done.stderr
    rows = _dump(db)
    assert sum(line.startswith('INSERT INTO "landings"') for line in rows) == LANDINGS

    for attempt in range(ATTEMPTS):
        out = tmp_path / f"out-{attempt}"
        out.mkdir()
        argv = ["report", "R1", "--db", str(db), "--out", str(out / "r.html"), "--no-cache"]
        with gearmon_child(argv, tmp_path, RUN) as child:
            deadline = time.monotonic() + RUN
            while child.proc.poll() is None and not _opened(child.proc.pid, db) and time.monotonic() < deadline:
                time.sleep(0.01)
            child.proc.send_signal(signal.SIGINT)
            code = child.proc.wait(RUN)
        err = child.stderr()
        if code != 0:
            break  # an interrupted run (else the signal came after the report was written: nothing was interrupted)
    assert "Traceback" not in "\n".join(err)
    assert err == _one_line("report"), err
    assert code == 130, (code, err)
    assert list(out.iterdir()) == []  # no report, no temporary beside it
    assert _dump(db) == rows
