"""Issue 14, distributed analysis (``gearmon.fleet.distributed``) on real Dask clusters on loopback.

Every check compares with the serial path: the same logs ingested by ``gearmon ingest`` without a
cluster into SQLite give the reference output lines, ``status --json`` and ``history --json``; the
stored logs are counted with plain ``sqlite3`` / ``psycopg`` queries. The clusters are real: a
``LocalCluster`` started by ``--workers 2``, or a ``dask scheduler`` process and two ``dask worker``
processes (one thread each, ``--no-nanny`` so that a killed worker stays dead) started here, their
ports chosen by the system (``--port 0``, the address read from ``--scheduler-file``), so the tests
also run under pytest-xdist.

Inputs: two tails of the ``uav20`` (short JSBSim landings, 5 s records): A, a 12-landing wear
series as MAVLink ``.tlog`` files; B, three landings as gearmon CSV tables.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import distributed  # required, not skipped: the test extra installs Dask (missing, the collection fails)
import pytest

from gearmon.cli import main
from gearmon.core.errors import ClusterError
from gearmon.fleet.store import file_digest

#: Worker processes of every cluster here. [-]
WORKERS = 2
#: How long a cluster may take to come up or a subprocess ingest to finish. [s]
STARTUP = 60.0
RUN = 120.0
#: The scheduler and worker processes: loopback, ports chosen by the system, no dashboard, one thread per
#: worker; ``--no-nanny``, so that a killed worker stays dead and its pid is the one the scheduler knows.
SCHEDULER = [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard"]
WORKER = [sys.executable, "-m", "distributed.cli.dask_worker", "--host", "127.0.0.1", "--no-dashboard", "--no-nanny"]
WORKER += ["--nthreads", "1", "--nworkers", "1"]
#: Tail A: 12 landings, the left main wearing from 1.0 to 0.6; tail B: 3 landings, the right main at 0.8.
SERIES_A = ["--series", "12", "--wear", "left_main=1.0:0.6", "--seed", "14", "--utc", "2026-03-01T06:00Z"]
SERIES_B = ["--series", "3", "--health", "right_main=0.8", "--seed", "15", "--utc", "2026-04-01T06:00Z"]


def run(*argv: str | Path) -> tuple[int, str, str]:
    """``gearmon ARGV`` in this process: exit code, stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in argv])
    return rc, out.getvalue(), err.getvalue()


def gearmon_process(*argv: str | Path) -> subprocess.Popen[str]:
    """``gearmon ARGV`` as a separate process, its output unbuffered (read line by line)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen(
        [sys.executable, "-m", "gearmon.cli", *(str(a) for a in argv)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def without(doc: Any, keys: tuple[str, ...]) -> Any:
    """``doc`` with every mapping's ``keys`` dropped, recursively."""
    if isinstance(doc, dict):
        return {k: without(v, keys) for k, v in doc.items() if k not in keys}
    if isinstance(doc, list):
        return [without(v, keys) for v in doc]
    return doc


def exports(db: str | Path, tails: tuple[str, ...]) -> dict[str, Any]:
    """``status --json`` and ``history TAIL --json`` of every tail, the database-path fields dropped."""
    doc: dict[str, Any] = {}
    for name, argv in [("status", ("status", "--json"))] + [(f"history {t}", ("history", t, "--json")) for t in tails]:
        rc, out, err = run(*argv, "--db", db)
        assert rc == 0, err
        doc[name] = without(json.loads(out), ("database",))
    return doc


def reference(logs: dict[str, Any], tail: str) -> dict[str, Any]:
    """The serial exports of one tail alone (``status --json`` listing only it)."""
    doc = {"status": dict(logs["exports"]["status"]), f"history {tail}": logs["exports"][f"history {tail}"]}
    doc["status"]["airframes"] = [f for f in doc["status"]["airframes"] if f["tail"] == tail]
    return doc


def log_lines(out: str) -> list[str]:
    """The per-log lines of an ingest's stdout and its summary, the database named there taken out."""
    lines = [line for line in out.splitlines() if not line.startswith(" ")]
    return [line.split("; database ")[0] for line in lines]


def stored_digests_sqlite(db: Path) -> Counter[str]:
    """SHA-256 of every stored log, with its count, read with plain sqlite3."""
    with contextlib.closing(sqlite3.connect(db)) as con:
        return Counter(row[0] for row in con.execute("SELECT sha256 FROM logs"))


def stored_digests(db: str | Path) -> Counter[str]:
    """As :func:`stored_digests_sqlite`, for a SQLite file or a PostgreSQL URL (plain psycopg)."""
    if str(db).startswith("postgresql://"):
        import psycopg

        with psycopg.connect(str(db)) as con:
            return Counter(row[0] for row in con.execute("SELECT sha256 FROM logs"))
    return stored_digests_sqlite(Path(db))


def free_port() -> int:
    """A loopback port nobody listens on (bound, then released). [-]"""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class DaskCluster:
    """A ``dask scheduler`` process and ``dask worker`` processes on loopback, ports chosen by the system."""

    def __init__(self, folder: Path, workers: int = WORKERS) -> None:
        self.folder = folder
        self.file = folder / "scheduler.json"
        self.env = dict(os.environ, DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="2")
        self.started = 0
        self.outputs: list[Any] = []
        self.scheduler = self._spawn([*SCHEDULER, "--scheduler-file", str(self.file)], "scheduler")
        self.workers: list[subprocess.Popen[bytes]] = []
        self.names: list[str] = []
        deadline = time.monotonic() + STARTUP
        while not self.file.exists() or not self.file.read_text().strip().endswith("}"):
            if time.monotonic() > deadline or self.scheduler.poll() is not None:
                self.stop()
                raise RuntimeError(f"the dask scheduler did not start: {(folder / 'scheduler.log').read_text()}")
            time.sleep(0.1)
        self.address = str(json.loads(self.file.read_text())["address"])
        for _ in range(workers):
            self.add_worker()
        self.wait_for(workers)

    def _spawn(self, argv: list[str], name: str) -> subprocess.Popen[bytes]:
        out = open(self.folder / f"{name}.log", "w")  # closed in stop()
        self.outputs.append(out)
        return subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT, env=self.env)

    def add_worker(self) -> None:
        """One more worker process (one thread), named ``w0``, ``w1``, ... in start order."""
        name = f"w{self.started}"
        self.started += 1
        self.workers.append(self._spawn([*WORKER, "--scheduler-file", str(self.file), "--name", name], name))
        self.names.append(name)

    def wait_for(self, workers: int) -> None:
        """Until the scheduler has exactly ``workers`` workers. [-]"""
        with distributed.Client(self.address, timeout=f"{STARTUP}s") as client:
            deadline = time.monotonic() + STARTUP
            while len(client.scheduler_info()["workers"]) != workers:
                assert time.monotonic() < deadline, f"the scheduler does not have {workers} worker(s)"
                time.sleep(0.05)

    def stop(self) -> None:
        for proc in [*self.workers, self.scheduler]:
            if proc.poll() is None:
                proc.terminate()
        for proc in [*self.workers, self.scheduler]:
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for f in self.outputs:
            f.close()


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Tails A (12 .tlog, the left main wearing) and B (3 CSV), and their serial ingest into SQLite:
    the paths, each ingest's output lines and the fleet exports."""
    folder = tmp_path_factory.mktemp("distributed")
    for argv in (
        [*SERIES_A, "--tlog", str(folder / "a-{n}.tlog")],
        [*SERIES_B, "--csv", str(folder / "b-{n}.csv")],
    ):
        rc, _, err = run("simulate", "--aircraft", "uav20", "--sink-rate", "1.8", "--noise", "--duration", "5", *argv)
        assert rc == 0, err
    tails = {"A": sorted(str(p) for p in folder.glob("a-*.tlog")), "B": sorted(str(p) for p in folder.glob("b-*.csv"))}
    assert [len(v) for v in tails.values()] == [12, 3]
    db = folder / "serial.db"
    lines = {}
    for tail, paths in tails.items():
        rc, out, err = run("ingest", *paths, "--tail", tail, "--aircraft", "uav20", "--db", db)
        assert rc == 0, err
        lines[tail] = log_lines(out)
    return {"folder": folder, "tails": tails, "lines": lines, "exports": exports(db, ("A", "B")), "db": db}


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """A scheduler process and two worker processes for this module's tests (one thread each)."""
    c = DaskCluster(tmp_path_factory.mktemp("dask"))
    yield c
    c.stop()


# ============================================================================================
# the same results as the serial path


def test_local_workers_match_serial(logs: dict[str, Any], tmp_path: Path) -> None:
    """``--workers 2`` (a LocalCluster) into SQLite, tail A: the serial path's lines, rows and exports."""
    db = tmp_path / "cluster.db"
    paths = logs["tails"]["A"]
    rc, out, err = run("ingest", *paths, "--tail", "A", "--aircraft", "uav20", "--db", db, "--workers", WORKERS)
    assert rc == 0, err
    assert log_lines(out) == logs["lines"]["A"]
    assert stored_digests_sqlite(db) == Counter(file_digest(p)[0] for p in paths)
    assert exports(db, ("A",)) == reference(logs, "A")


def test_scheduler_into_postgresql_matches_serial_sqlite(logs: dict[str, Any], cluster: DaskCluster, pg_url: str) -> None:
    """A separate scheduler process (``--scheduler tcp://127.0.0.1:PORT``) into PostgreSQL, tail B's
    bytes sent with the tasks: the serial SQLite ingest's lines and exports, each log stored once."""
    for tail, paths in logs["tails"].items():
        extra = ["--send-bytes"] if tail == "B" else []
        argv = ["ingest", *paths, "--tail", tail, "--aircraft", "uav20", "--db", pg_url, "--scheduler", cluster.address, *extra]
        rc, out, err = run(*argv)
        assert rc == 0, err
        assert log_lines(out) == logs["lines"][tail]
    assert stored_digests(pg_url) == stored_digests_sqlite(logs["db"])
    assert exports(pg_url, ("A", "B")) == logs["exports"]


def test_failing_and_repeated_logs_as_the_serial_path(logs: dict[str, Any], cluster: DaskCluster, tmp_path: Path) -> None:
    """A corrupt file, a missing one and a log given twice: each reported by name as the serial path
    reports it, the others stored, exit 8; with and without --send-bytes."""
    corrupt = tmp_path / "corrupt.tlog"
    corrupt.write_bytes(bytes(range(256)) * 40)
    a = logs["tails"]["A"]
    inputs = [a[0], str(corrupt), a[1], str(tmp_path / "missing.tlog"), a[0], a[2]]
    serial_db = tmp_path / "serial.db"
    rc, out, err = run("ingest", *inputs, "--tail", "A", "--aircraft", "uav20", "--db", serial_db)
    assert rc == 8
    assert "corrupt.tlog" in err and "missing.tlog" in err and len(err.splitlines()) == 2
    assert stored_digests_sqlite(serial_db) == Counter(file_digest(p)[0] for p in a[:3])
    for mode in ([], ["--send-bytes"]):
        db = tmp_path / f"cluster{len(mode)}.db"
        rc_c, out_c, err_c = run(
            "ingest", *inputs, "--tail", "A", "--aircraft", "uav20", "--db", db, "--scheduler", cluster.address, *mode
        )
        assert rc_c == rc
        assert err_c == err  # the same one line per failed log, naming it as given
        assert log_lines(out_c) == log_lines(out)
        assert stored_digests_sqlite(db) == stored_digests_sqlite(serial_db)
        assert exports(db, ("A",)) == exports(serial_db, ("A",))


# ============================================================================================
# a worker killed mid-run


def test_worker_killed_mid_ingest_loses_no_log(logs: dict[str, Any], cluster: DaskCluster, tmp_path: Path) -> None:
    """SIGKILL to a worker process while it holds a log's task, after the first log is stored and
    before the ingest ends: the task runs again on the other worker, every log is stored exactly
    once and the exports are the serial path's."""
    paths = logs["tails"]["A"]
    by_digest = {file_digest(p)[0]: p for p in paths}
    db = tmp_path / "killed.db"
    victim, name = cluster.workers[0], cluster.names[0]
    try:
        proc = gearmon_process("ingest", *paths, "--tail", "A", "--aircraft", "uav20", "--db", db, "--scheduler", cluster.address)
        assert proc.stdout is not None
        seen = [proc.stdout.readline()]  # the first log's line: results are coming back
        assert seen[0].endswith("landing(s)\n"), seen
        with distributed.Client(cluster.address, timeout=f"{STARTUP}s") as client:
            address = next(a for a, w in client.scheduler_info()["workers"].items() if w["name"] == name)
            deadline = time.monotonic() + RUN
            while not (held := [k for k in client.processing().get(address, ()) if str(k).startswith("gearmon-analyse-")]):
                assert time.monotonic() < deadline and proc.poll() is None, "the victim never held a task"
                time.sleep(0.002)
            os.kill(victim.pid, signal.SIGKILL)
            running_at_kill = proc.poll() is None
        out = proc.stdout.read()  # the same buffered reader as readline: nothing it read ahead is lost
        err = proc.communicate(timeout=RUN)[1]
    finally:  # the module's cluster gets its second worker back
        victim.wait()
        cluster.workers.pop(0), cluster.names.pop(0)
        cluster.wait_for(WORKERS - 1)
        cluster.add_worker()
        cluster.wait_for(WORKERS)
    assert running_at_kill
    assert proc.returncode == 0, err
    lines = log_lines("".join(seen) + out)
    assert lines == logs["lines"]["A"], (lines, err)
    assert len(seen) < len(paths)  # killed before the end: the other logs' lines came after the kill
    lost = [by_digest[str(k).split("-")[2]] for k in held]  # the logs whose task died with the worker
    counts = stored_digests_sqlite(db)
    assert all(counts[file_digest(p)[0]] == 1 for p in lost)
    assert counts == stored_digests_sqlite(logs["db"]) - Counter(file_digest(p)[0] for p in logs["tails"]["B"])
    assert exports(db, ("A",)) == reference(logs, "A")


# ============================================================================================
# concurrent ingests into one store


@pytest.mark.parametrize("backend", ["sqlite", "postgresql"])
def test_two_concurrent_ingests_store_each_log_once(
    logs: dict[str, Any], cluster: DaskCluster, tmp_path: Path, backend: str, request: pytest.FixtureRequest
) -> None:
    """Two ingests on the cluster at once, overlapping log sets, one store: every log stored once;
    the tracks are the serial path's (the landing ids follow the store's order of arrival)."""
    db: str | Path = request.getfixturevalue("pg_url") if backend == "postgresql" else tmp_path / "shared.db"
    a = logs["tails"]["A"]
    sets = (a[:8], a[4:])
    run("ingest", a[0], "--tail", "A", "--aircraft", "uav20", "--db", db)  # the tail exists: neither ingest creates it
    procs = [gearmon_process("ingest", *s, "--tail", "A", "--db", db, "--scheduler", cluster.address) for s in sets]
    outs = [p.communicate(timeout=RUN) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [e for _, e in outs]
    new = [sum(line.endswith("landing(s)") for line in out.splitlines()) for out, _ in outs]
    assert sum(new) == len(a) - 1  # the first log was stored before; each other one by exactly one ingest
    assert stored_digests(db) == Counter(file_digest(p)[0] for p in a)
    assert without(exports(db, ("A",)), ("landing_id",)) == without(reference(logs, "A"), ("landing_id",))


# ============================================================================================
# errors


def test_cluster_option_errors(logs: dict[str, Any], tmp_path: Path) -> None:
    """An unreachable scheduler: one line naming its address, exit 11, nothing stored; --workers 0,
    --workers with --scheduler, --send-bytes alone: argument errors (exit 2)."""
    log = logs["tails"]["A"][0]
    db = tmp_path / "fleet.db"
    address = f"tcp://127.0.0.1:{free_port()}"
    rc, _, err = run(
        "ingest", log, "--tail", "A", "--aircraft", "uav20", "--db", db, "--scheduler", address, "--connect-timeout", 1
    )
    assert rc == ClusterError.exit_code
    assert len(err.splitlines()) == 1 and address in err and err.startswith("gearmon ingest: error: "), err
    assert stored_digests_sqlite(db) == Counter()
    for bad in (["--workers", "0"], ["--workers", "-1"], ["--workers", "2", "--scheduler", address], ["--send-bytes"]):
        with contextlib.redirect_stderr(io.StringIO()) as e:
            try:
                code = main(["ingest", log, "--tail", "A", "--aircraft", "uav20", "--db", str(db), *bad])
            except SystemExit as exc:  # argparse
                code = int(exc.code or 0)
        assert code == 2, (bad, e.getvalue())
        assert e.getvalue().strip().splitlines()[-1].startswith("gearmon ingest: error: "), (bad, e.getvalue())


def _child_sigint(out: Any) -> None:
    import signal as _signal

    out.put(_signal.getsignal(_signal.SIGINT) == _signal.SIG_IGN)


def test_local_cluster_workers_start_with_sigint_ignored() -> None:
    """Issue 27: Ctrl-C in ``ingest --workers`` is gearmon's alone (one line, exit 130): the worker processes of
    a local cluster are started while SIGINT is ignored, which a spawned process inherits, so they raise no
    KeyboardInterrupt (with a traceback each) of their own; gearmon's own handler is back afterwards."""
    import multiprocessing

    from gearmon.fleet.distributed import _children_ignore_sigint

    ctx = multiprocessing.get_context("spawn")
    # the premise, as in a terminal: Python's own Ctrl-C handler (two full runs found SIGINT left ignored
    # by something earlier in the test process, which every child then inherits; tests/conftest.py warns
    # where, and restores the table after this test)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    before = signal.getsignal(signal.SIGINT)
    results = []
    for ignored in (True, False):
        q = ctx.Queue()
        with _children_ignore_sigint() if ignored else contextlib.nullcontext():
            p = ctx.Process(target=_child_sigint, args=(q,))
            p.start()
        results.append(q.get(timeout=STARTUP))
        p.join(timeout=STARTUP)
    assert results == [True, False]  # a child started outside the context would raise KeyboardInterrupt
    assert signal.getsignal(signal.SIGINT) is before


def test_a_cluster_closed_after_an_error_logs_nothing(caplog: pytest.LogCaptureFixture) -> None:
    """Issue 27: Ctrl-C in ``ingest --workers`` prints gearmon's one line only. A cluster shut down while futures
    are being gathered has its scheduler log ERRORs ("Couldn't gather keys ... forgotten": seen once in a loaded
    run of test_user_input's SIGINT test); the cluster's exit stack closes with logging off when its block raised,
    and logs as usual when it did not. The scheduler's log line is played by an ERROR logged as the stack closes."""
    import logging

    from gearmon.fleet.distributed import _quiet_after_an_error

    def closing(stack: contextlib.ExitStack) -> None:
        stack.callback(logging.getLogger("distributed.scheduler").error, "Couldn't gather keys")

    before = logging.root.manager.disable
    with caplog.at_level(logging.ERROR, logger="distributed.scheduler"):
        with pytest.raises(KeyboardInterrupt), _quiet_after_an_error() as stack:
            closing(stack)
            raise KeyboardInterrupt
        assert [r.getMessage() for r in caplog.records] == []
        assert logging.root.manager.disable == before  # logging is back once the stack is closed
        with _quiet_after_an_error() as stack:
            closing(stack)
        assert [r.getMessage() for r in caplog.records] == ["Couldn't gather keys"]
