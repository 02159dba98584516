"""Tests of ``gearmon watch`` and of the MAVProxy module, on a live link over loopback UDP.

The link carries a synthetic flight (``gearmon simulate --sink-rate 2 --tlog``, 737) replayed
from its tlog faster than real time: the frames as pymavlink reads them from the file (not
gearmon's reader), paced by their tlog stamps, packed a few to a datagram as autopilots do over
UDP. The truth is ``gearmon analyze --aircraft 737 --json`` of the same file. The test of one
landing from the watch and the post-flight log flies the short uav20 landing the same way.

The live analysis runs in a ``gearmon watch`` process started later than this one: both must run
the same gearmon (the child gets this process's first on its PYTHONPATH: a worktree's tests run
the worktree's watch, not an editable install's). A tree edited during the run (live and
post-flight then differ by the edit, e.g. a change of :mod:`gearmon.core.identify`) fails with
that said, not with a numeric mismatch.
"""

from __future__ import annotations

import contextlib
import datetime
import hashlib
import io
import json
import os
import queue
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fleet_rows import sql_rows

import gearmon
from gearmon.cli import main

#: Replay speed over the tlog's own stamps (about 8000 frames/s; MAVProxy, slower per frame,
#: keeps up because the module enlarges its socket's receive buffer). [-]
SPEED = 20.0
#: Equality of the live and the post-flight numbers. [-]
EXACT = 1e-6
#: Longest wait for any one event before a test fails. [s]
WAIT = 60.0
#: Autopilot time at which the interrupted replay of the reconnect test stops (before the 60 s touchdown). [s]
CUT = 40.0
#: Per strut, what the live report must repeat: the paper's index and the identified strut. [-]
STRUT_NUMBERS = ("damping_index", "zeta2", "health", "stiffness_ratio")


def source_digest() -> str:
    """SHA-256 over gearmon's files and the shipped airframes: what a process importing gearmon now runs."""
    import gearmon
    from gearmon.sim.airframe import shipped_root

    h = hashlib.sha256()
    for root in (Path(gearmon.__file__).resolve().parent, shipped_root().resolve()):
        for path in sorted(p for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts):
            h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes())
    return h.hexdigest()


#: The folder holding the gearmon package this process imports: put first on the children's PYTHONPATH.
GEARMON_ROOT = str(Path(gearmon.__file__).resolve().parent.parent)
#: The sources when this module was collected (this process imports gearmon lazily, the watch when it starts).
SOURCES = source_digest()


def assert_sources_unchanged() -> None:
    assert source_digest() == SOURCES, (
        "gearmon's sources (or the shipped airframes) changed during this test run: the post-flight truth and the "
        "live watch ran different code, so their numbers need not agree; rerun on a tree nobody is editing"
    )


# --------------------------------------------------------------------------------------------
# fixtures: the flight, its post-flight analysis, its frames


def _run_main(argv: list[str]) -> dict[str, Any]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        rc = main(argv)
    assert rc == 0, argv
    return dict(json.loads(out.getvalue()))


@pytest.fixture(scope="session")
def flight_tlog(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``gearmon simulate --sink-rate 2 --aircraft 737 --tlog``: one landing at about 60 s, 85 s of log."""
    path = tmp_path_factory.mktemp("watch") / "landing_737.tlog"
    _run_main(["simulate", "--sink-rate", "2", "--aircraft", "737", "--tlog", str(path), "--json"])
    return path


@pytest.fixture(scope="session")
def analyzed(flight_tlog: Path) -> dict[str, Any]:
    """The landing as ``gearmon analyze --aircraft 737 --json`` reports it from the file."""
    assert_sources_unchanged()
    doc = _run_main(["analyze", str(flight_tlog), "--aircraft", "737", "--json"])
    assert_sources_unchanged()
    (landing,) = doc["logs"][0]["landings"]
    return dict(landing)


@pytest.fixture(scope="session")
def frames(flight_tlog: Path) -> list[tuple[float, bytes]]:
    """(tlog stamp [s], frame) of every frame, read by pymavlink."""
    return tlog_frames(flight_tlog)


def tlog_frames(path: Path) -> list[tuple[float, bytes]]:
    """(tlog stamp [s], frame) of every frame of the tlog at ``path``, read by pymavlink (not gearmon's reader)."""
    from pymavlink import mavutil

    log = mavutil.mavlink_connection(str(path))
    out = []
    while (msg := log.recv_match()) is not None:
        assert msg.get_type() != "BAD_DATA"
        out.append((float(msg._timestamp), bytes(msg.get_msgbuf())))
    log.close()
    return out


# --------------------------------------------------------------------------------------------
# helpers: free port, replayer, event reader


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def datagrams(frames: list[tuple[float, bytes]], limit: int = 1024, tick: float = 0.1) -> list[tuple[float, bytes]]:
    """Frames packed into datagrams of at most ``limit`` bytes, one per ``tick`` of the stamps at most. [s, bytes]"""
    out: list[tuple[float, bytes]] = []
    t0 = frames[0][0]
    due, buf = t0, b""
    for stamp, frame in frames:
        if buf and (len(buf) + len(frame) > limit or stamp - due >= tick):
            out.append((due - t0, buf))
            buf = b""
        if not buf:
            due = stamp
        buf += frame
    out.append((due - t0, buf))
    return out


def replay(port: int, packets: list[tuple[float, bytes]], speed: float) -> None:
    """Send the datagrams to 127.0.0.1:port from a fresh socket, at ``speed`` times their pace."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        start = time.monotonic()
        for when, data in packets:
            delay = start + when / speed - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            s.sendto(data, ("127.0.0.1", port))


def _sigint_default() -> None:
    """In the child before exec: SIGINT at its default, as a terminal starts a program (a SIGINT left
    ignored in the test process, which two full runs found, would be inherited: tests/conftest.py)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


class Process:
    """A child process whose stdout lines are read in a thread; waits have a timeout and say what failed."""

    def __init__(self, argv: list[str], cwd: Path, env: dict[str, str] | None = None) -> None:
        # the child imports the gearmon this process tests (a worktree's, not the editable install's)
        path = os.pathsep.join(p for p in (GEARMON_ROOT, os.environ.get("PYTHONPATH")) if p)
        full_env = dict(os.environ, PYTHONUNBUFFERED="1", PYTHONPATH=path, **(env or {}))
        self.proc = subprocess.Popen(
            argv,
            cwd=cwd,
            env=full_env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            preexec_fn=_sigint_default,
        )
        self.lines: queue.Queue[str | None] = queue.Queue()
        self.seen: list[str] = []
        self.err: list[str] = []
        self.err_done = threading.Event()
        threading.Thread(target=self._pump, args=(self.proc.stdout, self.lines.put), daemon=True).start()
        threading.Thread(target=self._pump, args=(self.proc.stderr, self.err.append, self.err_done), daemon=True).start()

    @staticmethod
    def _pump(stream: Any, put: Callable[[Any], None], done: threading.Event | None = None) -> None:
        for line in stream:
            put(line.rstrip("\n"))
        put(None)
        if done is not None:
            done.set()

    def wait_line(self, pred: Callable[[str], bool], what: str, timeout: float = WAIT) -> str:
        deadline = time.monotonic() + timeout
        while True:
            try:
                line = self.lines.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                pytest.fail(f"no {what} within {timeout:g} s; stdout: {self.seen[-20:]}, stderr: {self.err[-20:]}")
            if line is None:
                self.proc.wait(5)
                pytest.fail(f"exited ({self.proc.returncode}) before {what}; stdout: {self.seen[-20:]}, stderr: {self.err[-20:]}")
            self.seen.append(line)
            if pred(line):
                return line

    def wait_event(self, kind: str, timeout: float = WAIT) -> dict[str, Any]:
        def is_kind(line: str) -> bool:
            return line.startswith("{") and json.loads(line).get("event") == kind

        return dict(json.loads(self.wait_line(is_kind, f"{kind!r} event", timeout)))

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)


@contextlib.contextmanager
def watching(tmp_path: Path, port: int, *extra: str) -> Iterator[Process]:
    argv = [sys.executable, "-m", "gearmon.cli", "watch", f"udpin:127.0.0.1:{port}", "--aircraft", "737", "--json"]
    p = Process([*argv, "--timeout", str(2 * WAIT), "--silence", "1", *extra], cwd=tmp_path)
    try:
        p.wait_event("connected")
        yield p
    finally:
        p.stop()


def assert_same_landing(live: dict[str, Any], post: dict[str, Any]) -> None:
    """Touchdown, sink rate, load factor, and each strut's Id and identified zeta2, health and
    stiffness ratio equal within ``EXACT``: the same frames give the same records, bit for bit."""
    assert_sources_unchanged()
    for key in ("touchdown_time", "sink_rate", "peak_load_factor"):
        np.testing.assert_allclose(live[key], post[key], rtol=0, atol=EXACT, err_msg=key)
    assert [s["name"] for s in live["struts"]] == [s["name"] for s in post["struts"]]
    for a, b in zip(live["struts"], post["struts"], strict=True):
        assert a["assessable"] and b["assessable"], (a["reason"], b["reason"])
        for key in STRUT_NUMBERS:
            np.testing.assert_allclose(a[key], b[key], rtol=0, atol=EXACT, err_msg=f"{a['name']} {key}")
        assert a["verdict"] == b["verdict"]


# --------------------------------------------------------------------------------------------
# acceptance


def test_watch_reports_the_landing_as_analyze_does_and_stores_it(
    tmp_path: Path, flight_tlog: Path, frames: list[tuple[float, bytes]], analyzed: dict
) -> None:
    port = free_udp_port()
    db = tmp_path / "fleet.db"
    with watching(tmp_path, port, "--max-landings", "1", "--tail", "N737GM", "--db", str(db)) as w:
        replay(port, datagrams(frames), SPEED)
        report = w.wait_event("landing")
        end = w.wait_event("end")
        assert w.proc.wait(10) == 0
    assert_same_landing(report["landing"], analyzed)
    assert report["aircraft"] == "737" and report["boot"] == 0
    # every frame sent was received and none was rejected; the landing's HOLD reaches past the
    # log's end, so the analysis ran at the silence on every frame: as many bytes as the file
    assert end["packets"] == len(frames) and end["bad_packets"] == 0
    assert report["analysed_bytes"] == flight_tlog.stat().st_size
    # the fleet store holds the landing (read back through the store, not the watch's output)
    assert report["ingest"]["status"] == "new" and report["ingest"]["landings"] == 1
    from gearmon.fleet.store import open_store

    with open_store(db, create=False) as store:
        history = store.history("N737GM")
    assert history["aircraft"] == "737"
    (stored,) = history["landings"]
    assert stored["log"] == f"watch:udpin:127.0.0.1:{port}"
    np.testing.assert_allclose(stored["touchdown_time"], analyzed["touchdown_time"], rtol=0, atol=EXACT)
    for strut in analyzed["struts"]:
        for key in ("zeta2", "health", "stiffness_ratio"):
            np.testing.assert_allclose(stored["struts"][strut["name"]][key], strut[key], rtol=0, atol=EXACT, err_msg=key)


def test_watch_reconnects_and_reports_the_next_landing(tmp_path: Path, frames: list[tuple[float, bytes]], analyzed: dict) -> None:
    """The replay stops at 40 s (before the touchdown) and falls silent; a new sender then
    replays the flight from its boot: a lost link, its return, a reboot, the landing."""
    port = free_udp_port()
    packets = datagrams(frames)
    with watching(tmp_path, port, "--max-landings", "1") as w:
        replay(port, [p for p in packets if p[0] < CUT], SPEED)
        lost = w.wait_event("link_lost", timeout=10)
        replay(port, packets, SPEED)
        back = w.wait_event("link_back", timeout=10)
        report = w.wait_event("landing")
        assert w.proc.wait(10) == 0
        assert w.err_done.wait(5), "stderr not closed"
    assert lost["silence"] == 1.0 and back["connection"] == f"udpin:127.0.0.1:{port}"
    assert report["boot"] == 1  # the clock restarted: a new boot of the autopilot
    assert_same_landing(report["landing"], analyzed)
    assert any("link lost" in (line or "") for line in w.err) and any("link back" in (line or "") for line in w.err)


def test_watch_over_tcp_reconnects_when_the_peer_closes(
    tmp_path: Path, frames: list[tuple[float, bytes]], analyzed: dict
) -> None:
    """``tcp:``: the vehicle end (a server here) closes after 40 s of the flight and listens again
    a moment later; the watch says the peer closed, connects again, and reports the landing."""
    listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    listener.bind(("127.0.0.1", 0))
    port = int(listener.getsockname()[1])
    listener.listen(1)
    listener.settimeout(WAIT)
    first = [f for f in frames if f[0] - frames[0][0] < CUT]

    def serve(server: socket.socket, part: list[tuple[float, bytes]]) -> None:
        peer, _ = server.accept()
        with peer:
            start, t0 = time.monotonic(), part[0][0]
            for stamp, frame in part:
                delay = start + (stamp - t0) / SPEED - time.monotonic()
                if delay > 0.002:
                    time.sleep(delay)
                peer.sendall(frame)
        server.close()

    sender = threading.Thread(target=serve, args=(listener, first), daemon=True)
    sender.start()
    argv = [sys.executable, "-m", "gearmon.cli", "watch", f"tcp:127.0.0.1:{port}", "--aircraft", "737", "--json"]
    w = Process([*argv, "--timeout", str(2 * WAIT), "--silence", "1", "--max-landings", "1"], cwd=tmp_path)
    try:
        w.wait_event("connected")
        lost = w.wait_event("link_lost", timeout=20)
        again = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        again.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        again.bind(("127.0.0.1", port))
        again.listen(1)
        again.settimeout(WAIT)
        sender = threading.Thread(target=serve, args=(again, frames), daemon=True)
        sender.start()
        w.wait_event("link_back", timeout=20)
        report = w.wait_event("landing")
        assert w.proc.wait(10) == 0
    finally:
        w.stop()
    assert "peer closed the connection" in lost["message"]
    assert report["boot"] == 1
    assert_same_landing(report["landing"], analyzed)


def test_garbage_datagrams_are_counted_and_ignored(tmp_path: Path, frames: list[tuple[float, bytes]], analyzed: dict) -> None:
    """Random datagrams without a frame magic (pymavlink: one bad-prefix run each) and copies of
    frames with one payload byte flipped (a CRC failure each), never two in a row."""
    rng = np.random.default_rng(7)
    packets = datagrams(frames)
    before_disarm = [i for i, p in enumerate(packets) if p[0] < 80.0]  # all received before the landing's report
    at = sorted(rng.choice(before_disarm, size=40, replace=False).tolist())
    allowed = np.array([b for b in range(256) if b not in (0xFD, 0xFE)], dtype=np.uint8)
    mixed, garbage, corrupted = [], 0, 0
    for i, (when, data) in enumerate(packets):
        mixed.append((when, data))
        if i in at:
            if rng.random() < 0.6:
                noise = rng.choice(allowed, size=int(rng.integers(1, 300))).tobytes()
                mixed.append((when, noise))
                garbage += 1
            else:
                frame = bytearray(frames[int(rng.integers(len(frames)))][1])
                assert frame[0] == 0xFD and frame[1] > 0  # MAVLink 2, payload at bytes 10 .. 10 + len
                k = 10 + int(rng.integers(frame[1]))
                frame[k] ^= 1 << int(rng.integers(8))
                mixed.append((when, bytes(frame)))
                corrupted += 1
    assert garbage > 0 and corrupted > 0
    port = free_udp_port()
    with watching(tmp_path, port, "--max-landings", "1") as w:
        replay(port, mixed, SPEED)
        report = w.wait_event("landing")
        end = w.wait_event("end")
    assert end["bad_packets"] == garbage + corrupted
    assert end["packets"] == len(frames)
    assert_same_landing(report["landing"], analyzed)


def test_ctrl_c_stops_cleanly(tmp_path: Path) -> None:
    port = free_udp_port()
    with watching(tmp_path, port) as w:
        w.proc.send_signal(signal.SIGINT)
        rc = w.proc.wait(10)
        assert w.err_done.wait(5), "stderr not closed"
    assert rc == 130
    assert "gearmon watch: interrupted" in w.err
    assert not any("Traceback" in line for line in w.err if line), w.err


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--db", "DB"], "--db is the fleet database for --tail"),
        (["--tail", "N1", "--db", "DB"], "give its type with --aircraft"),
    ],
    ids=["db-without-tail", "new-tail-without-aircraft"],
)
def test_store_options_are_checked_before_listening(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], message: str
) -> None:
    from gearmon.core.errors import StoreError

    argv = ["watch", "udpin:127.0.0.1:9", *[str(tmp_path / "fleet.db") if a == "DB" else a for a in extra]]
    assert main(argv) == StoreError.exit_code
    err = capsys.readouterr().err
    assert message in err and "listening" not in err
    assert not (tmp_path / "fleet.db").exists()


# --------------------------------------------------------------------------------------------
# the MAVProxy module


def test_mavproxy_module_reports_the_landing(tmp_path: Path, frames: list[tuple[float, bytes]], analyzed: dict) -> None:
    pytest.importorskip("MAVProxy", reason="MAVProxy is not installed (pip install gearmon[mavproxy])")
    port = free_udp_port()
    out = tmp_path / "landings.jsonl"
    cmds = f"module load gearmon; gearmon aircraft 737; gearmon silence 1; gearmon jsonl {out}"
    argv = [sys.executable, "-m", "MAVProxy.mavproxy", f"--master=udpin:127.0.0.1:{port}", "--non-interactive"]
    argv += ["--no-state", "--default-modules=", f"--cmd={cmds}"]
    p = Process(argv, cwd=tmp_path, env={"HOME": str(tmp_path)})
    try:
        p.wait_line(lambda line: "landings also go to" in line, "the gearmon module's start")
        replay(port, datagrams(frames), SPEED)
        # the module writes the JSON line, then prints the landing
        p.wait_line(lambda line: line.startswith("gearmon: landing at"), "a landing on MAVProxy's console")
        (line,) = out.read_text().splitlines()
    finally:
        p.stop()
    report = json.loads(line)
    assert report["aircraft"] == "737" and report["bad_packets"] == 0
    assert_same_landing(report["landing"], analyzed)


def test_mavproxy_console_command(tmp_path: Path, flight_tlog: Path, analyzed: dict, capsys: pytest.CaptureFixture[str]) -> None:
    """The module in-process on a stand-in for MAVProxy's state: fed the flight's messages, it
    reports the landing, ``gearmon`` prints each strut's verdict and zeta2 and the counts, and
    ``gearmon tail`` stores it."""
    pytest.importorskip("MAVProxy", reason="MAVProxy is not installed (pip install gearmon[mavproxy])")
    from types import SimpleNamespace

    from pymavlink import mavutil

    import gearmon
    from gearmon.fleet.store import open_store

    mpstate = SimpleNamespace(command_map={}, completions={}, public_modules={}, master=lambda: None)
    module = gearmon.init(mpstate)  # what `module load gearmon` calls
    assert "gearmon" in mpstate.command_map
    command = mpstate.command_map["gearmon"][0]
    command(["aircraft", "737"])
    command(["tail", "N737MP", str(tmp_path / "fleet.db")])
    command(["last"])
    assert "no landing yet" in capsys.readouterr().out
    log = mavutil.mavlink_connection(str(flight_tlog))
    count = 0
    while (msg := log.recv_match()) is not None:
        module.mavlink_packet(msg)
        count += 1
    log.close()
    module.monitor.link_lost()  # what the idle task does after `silence` without frames
    deadline = time.monotonic() + WAIT
    while module.monitor.last_report is None and time.monotonic() < deadline:
        module.idle_task()
        time.sleep(0.05)
    assert module.monitor.last_report is not None, "no landing within the wait"
    capsys.readouterr()
    command([])
    status = capsys.readouterr().out
    assert f"{count} frames" in status and "1 landing(s)" in status
    for strut in analyzed["struts"]:
        assert f"{strut['name']:<11} {strut['verdict']:<8} zeta2 {strut['zeta2']:.3f}" in status, status
    command(["last"])
    assert f"landing at t = {analyzed['touchdown_time']:.2f} s" in capsys.readouterr().out
    module.unload()
    with open_store(tmp_path / "fleet.db", create=False) as store:
        (stored,) = store.history("N737MP")["landings"]
    np.testing.assert_allclose(stored["touchdown_time"], analyzed["touchdown_time"], rtol=0, atol=EXACT)


# --------------------------------------------------------------------------------------------
# issue 27: frames lost around the touchdown make the hard-landing verdict unknown


def _fed_monitor(flight_tlog: Path, drop: tuple[float, float] | None) -> Any:
    """A LiveMonitor (737) fed the flight's messages in-process, those whose autopilot clock is in ``drop`` left out
    (as a replay faster than the link drops them); its reports once the link is lost."""
    from pymavlink import mavutil

    from gearmon.live.monitor import LiveMonitor
    from gearmon.sim.airframe import load_airframe

    monitor = LiveMonitor(load_airframe("737"))
    log = mavutil.mavlink_connection(str(flight_tlog))
    while (msg := log.recv_match()) is not None:
        clock = getattr(msg, "time_boot_ms", None)
        t = clock / 1000.0 if clock is not None else getattr(msg, "time_usec", None)
        t = t / 1e6 if t is not None and clock is None else t
        if drop is not None and t is not None and drop[0] <= t <= drop[1]:
            continue
        monitor.feed(msg)
    log.close()
    return monitor.finish(wait=True)


def test_frames_lost_at_the_touchdown_make_the_verdict_unknown(flight_tlog: Path, analyzed: dict) -> None:
    from gearmon.live.watch import format_landing

    td = analyzed["touchdown_time"]
    (whole,) = _fed_monitor(flight_tlog, None)
    # with every frame the live verdict is analyze's of the file (the 737 file's rule: its AMM 05-51-01 figures)
    assert whole.frame_gaps == () and whole.hard_landing is analyzed["hard_landing"] is not None
    verdict = "hard landing: YES" if analyzed["hard_landing"] else "hard landing: no"
    assert verdict in format_landing(whole) and "frames lost" not in format_landing(whole)
    reports = _fed_monitor(flight_tlog, (td - 1.0, td + 1.0))
    assert reports, "the landing is still reported (elsewhere, or at the bounce)"
    for report in reports:
        gaps = report.frame_gaps
        # the 2 s dropped, seen as one gap of at least 1.9 s (the IMU's samples on either side) covering the touchdown
        assert any(start <= td - 0.9 and start + length >= td + 0.9 and length >= 1.9 for start, length in gaps), gaps
        assert report.hard_landing is None and report.to_dict()["hard_landing"] is None
        text = format_landing(report)
        assert "hard landing: unknown" in text and "hard landing: no" not in text
        assert "frames lost: no CG IMU sample for" in text


# --------------------------------------------------------------------------------------------
# issue 27: a landing seen live and its post-flight log ingested later are one landing in the store

#: The boot UTC written into the uav20 flight's SYSTEM_TIME (what both sources' touchdown UTCs derive from).
UAV20_BOOT_UTC = "2026-03-01T06:00:00Z"


@pytest.fixture(scope="session")
def uav20_tlog(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``gearmon simulate --sink-rate 1.5 --aircraft uav20 --duration 3 --utc ... --tlog``: one landing at about 60 s,
    63 s of log (the short uav20 landing of tests/test_user_input.py, noise-free)."""
    path = tmp_path_factory.mktemp("watch-uav20") / "landing_uav20.tlog"
    argv = ["simulate", "--sink-rate", "1.5", "--aircraft", "uav20", "--duration", "3", "--utc", UAV20_BOOT_UTC]
    _run_main([*argv, "--tlog", str(path), "--json"])
    return path


def _cli_json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict[str, Any]:
    """``gearmon ARGV --json`` in-process: its stdout as JSON (exit 0 asserted)."""
    capsys.readouterr()
    code = main([*argv, "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    return dict(json.loads(out))


def test_a_landing_watched_live_then_ingested_from_its_log_is_stored_once(
    tmp_path: Path, uav20_tlog: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``gearmon watch --tail`` stores the landing as the frames arrive; ``gearmon ingest`` of the autopilot's
    own log of that flight (other bytes: other SHA-256) finds it stored (same tail, touchdown UTCs within
    SAME_LANDING, docs/fleet.md "One landing, several sources"): one landing, both logs remembered, the
    post-flight log's warnings saying it was not stored twice, and each strut's track holding one reading."""
    post = _run_main(["analyze", str(uav20_tlog), "--aircraft", "uav20", "--json"])["logs"][0]
    (truth,) = post["landings"]  # the post-flight figures: gearmon analyze of the file
    assert truth["touchdown_utc"] is not None and all(s["assessable"] for s in truth["struts"])
    frames, port, db = tlog_frames(uav20_tlog), free_udp_port(), tmp_path / "fleet.db"
    argv = [sys.executable, "-m", "gearmon.cli", "watch", f"udpin:127.0.0.1:{port}", "--aircraft", "uav20", "--json"]
    argv += ["--timeout", str(2 * WAIT), "--silence", "1", "--max-landings", "1", "--tail", "N20UAV", "--db", str(db)]
    w = Process(argv, cwd=tmp_path)
    try:
        w.wait_event("connected")
        replay(port, datagrams(frames), SPEED)
        live = w.wait_event("landing")
        end = w.wait_event("end")
        assert w.proc.wait(WAIT) == 0, w.err
    finally:
        w.stop()
    # every frame arrived, none rejected: the live analysis read the file's frames (what EXACT below rests on)
    assert end["packets"] == len(frames) and end["bad_packets"] == 0 and live["frame_gaps"] == []
    assert live["ingest"]["status"] == "new" and live["ingest"]["landings"] == 1
    assert live["sha256"] != hashlib.sha256(uav20_tlog.read_bytes()).hexdigest()  # two logs to the store, not one twice
    assert_sources_unchanged()

    capsys.readouterr()
    code = main(["ingest", str(uav20_tlog), "--tail", "N20UAV", "--db", str(db)])
    out, err = capsys.readouterr()
    assert code == 0, err

    # the store, read with plain sqlite3: one landing, two logs, one reading per strut in the tracks
    assert sql_rows(db, "SELECT COUNT(*) FROM landings") == [(1,)]
    assert "1 new log(s) with 0 landing(s)" in out, out  # the log is new, its landing is not
    assert "not stored twice" in out, out
    live_log, post_log = f"watch:udpin:127.0.0.1:{port}", str(uav20_tlog.resolve())
    assert sorted(p for (p,) in sql_rows(db, "SELECT path FROM logs")) == sorted([live_log, post_log])
    (landing,) = sql_rows(db, "SELECT l.touchdown_utc, g.path FROM landings l JOIN logs g ON g.id = l.log_id")
    # a tie in richness (the same frames, every strut from its own gear stream) keeps the landing stored first
    assert landing[1] == live_log
    # the flight's boot UTC (given to simulate) plus the touchdown on the autopilot clock: 1 us, SYSTEM_TIME's
    # resolution (float64 steps 2.4e-7 s at 1.8e9 s)
    boot = datetime.datetime.fromisoformat(UAV20_BOOT_UTC).timestamp()
    np.testing.assert_allclose(landing[0], boot + truth["touchdown_time"], rtol=0, atol=1e-6)
    (warnings,) = sql_rows(db, "SELECT warnings FROM logs WHERE path = ?", (post_log,))
    assert any("watch:udpin" in note and "not stored twice" in note for note in json.loads(warnings[0]))
    query = "SELECT a.strut, COUNT(*) FROM tracks t JOIN assessments a ON a.id = t.assessment_id GROUP BY a.strut"
    readings = sql_rows(db, query)
    assert sorted(readings) == sorted((s["name"], 1) for s in truth["struts"])

    # what a user reads: one landing, with the post-flight figures (the same frames: equal within EXACT)
    status = _cli_json(capsys, ["status", "N20UAV", "--db", str(db)])
    assert (status["logs"], status["landings"]) == (2, 1)
    (shown,) = _cli_json(capsys, ["history", "N20UAV", "--db", str(db)])["landings"]
    for key in ("touchdown_time", "sink_rate", "peak_load_factor"):
        np.testing.assert_allclose(shown[key], truth[key], rtol=0, atol=EXACT, err_msg=key)
    assert shown["hard_landing"] is truth["hard_landing"]
    for strut in truth["struts"]:
        for key in ("zeta2", "health", "stiffness_ratio"):
            np.testing.assert_allclose(shown["struts"][strut["name"]][key], strut[key], rtol=0, atol=EXACT, err_msg=key)


# --------------------------------------------------------------------------------------------
# issue 27, acceptance 1 through the CLI: a `gearmon watch` process fed a link that lost the touchdown's frames

#: Frames dropped on the link each side of the touchdown (autopilot clock), as a replay too fast for the receiver. [s]
LOST = 1.0
#: How long the watch runs before it ends (``--timeout``): the 4.3 s replay, its analysis at link loss, and room. [s]
LOSSY_TIMEOUT = 20.0


def _lossy_packets(frames: list[tuple[float, bytes]], touchdown: float) -> tuple[list[tuple[float, bytes]], int]:
    """The flight's datagrams without the frames sent within ``LOST`` of the touchdown, and how many frames that drops.

    The tlog stamps of the simulated flight are its autopilot clock plus one constant (the boot's UTC): checked here
    on every frame that carries ``time_boot_ms`` (pymavlink's decoding), so a window of stamps is that of the clock."""
    from pymavlink import mavutil

    parser = mavutil.mavlink.MAVLink(None)
    offsets = set()
    for stamp, frame in frames:
        msg = parser.decode(bytearray(frame))
        if (clock := getattr(msg, "time_boot_ms", None)) is not None:
            offsets.add(round(stamp - clock / 1000.0, 3))  # the stamps' 1 ms resolution
    (offset,) = offsets
    kept = [(s, f) for s, f in frames if not touchdown - LOST <= s - offset <= touchdown + LOST]
    return datagrams(kept), len(frames) - len(kept)


def _covers_the_touchdown(gaps: list[dict[str, float]], touchdown: float) -> bool:
    """Whether a gap spans the frames dropped around ``touchdown``: from the CG IMU's last sample before them to its
    first after (at most one 5 ms interval of the 737's 200 Hz IMU more than the 2 s, plus the stamps' 1 ms). [s]"""
    return any(
        g["start"] <= touchdown - LOST and g["start"] + g["length"] >= touchdown + LOST and g["length"] <= 2 * LOST + 0.007
        for g in gaps
    )


def test_watch_process_with_the_touchdown_frames_lost_says_unknown(
    tmp_path: Path, frames: list[tuple[float, bytes]], analyzed: dict
) -> None:
    """Issue 27 ("Live"): ``gearmon watch --json --tail`` as its own process, fed the 737 flight over UDP without the
    frames of the 2 s around the touchdown. The whole frames judge a hard landing (``gearmon analyze`` of the file:
    YES), so another moment taken for the touchdown would read "no": every landing the watch reports names a CG IMU
    gap over the touchdown and says unknown, at the top of its JSON and in the landing's own, and the store's row
    (read with sqlite3) holds the unknown verdict; ``gearmon watch`` in text says "hard landing: unknown" and the
    frames lost, never "hard landing: no"."""
    td = analyzed["touchdown_time"]
    assert analyzed["hard_landing"] is True  # the premise: a touchdown found elsewhere would say "no"
    packets, dropped = _lossy_packets(frames, td)
    assert dropped > 2 * LOST * 200  # the CG IMU alone sends 200 frames/s (the 737 file's imu_rate)
    port, db = free_udp_port(), tmp_path / "fleet.db"
    with watching(tmp_path, port, "--timeout", str(LOSSY_TIMEOUT), "--tail", "N737GM", "--db", str(db)) as w:
        replay(port, packets, SPEED)
        events = []
        while not events or events[-1]["event"] != "end":
            line = w.wait_line(lambda line: line.startswith("{"), "an event before the end", 2 * LOSSY_TIMEOUT)
            events.append(json.loads(line))
        assert w.proc.wait(10) == 0, w.err
    assert events[-1]["packets"] == len(frames) - dropped and events[-1]["bad_packets"] == 0  # exactly the drop, no more
    reports = [e for e in events if e["event"] == "landing"]
    assert reports, "the landing is still reported (at another moment)"
    for report in reports:
        assert _covers_the_touchdown(report["frame_gaps"], td), report["frame_gaps"]
        assert report["hard_landing"] is None and report["landing"]["hard_landing"] is None
        assert report["landing"]["hard_landing_verdict"]["status"] == "unknown"
    stored = sql_rows(db, "SELECT detail FROM landings")
    assert len(stored) == len(reports)
    for (detail,) in stored:
        doc = json.loads(detail)
        assert doc["hard_landing"] is None and doc["hard_landing_verdict"]["status"] == "unknown", doc["hard_landing_verdict"]

    # the text a user reads: the first landing (the JSON run above saw every one)
    argv = [sys.executable, "-m", "gearmon.cli", "watch", f"udpin:127.0.0.1:{port}", "--aircraft", "737"]
    p = Process([*argv, "--timeout", str(LOSSY_TIMEOUT), "--silence", "1", "--max-landings", "1"], cwd=tmp_path)
    try:
        deadline = time.monotonic() + WAIT
        while not any("listening on" in (line or "") for line in p.err) and time.monotonic() < deadline:
            time.sleep(0.05)
        replay(port, packets, SPEED)
        first = p.wait_line(lambda line: line.startswith("landing at t = "), "a landing's text", 2 * LOSSY_TIMEOUT)
        assert p.proc.wait(2 * LOSSY_TIMEOUT) == 0, p.err
        while (line := p.lines.get(timeout=10)) is not None:  # the landing's other lines, to the end of stdout
            p.seen.append(line)
    finally:
        p.stop()
    text = "\n".join(p.seen[p.seen.index(first) :])
    assert "hard landing: unknown" in text and "hard landing: no" not in text, text
    (gap,) = reports[0]["frame_gaps"]
    assert f"frames lost: no CG IMU sample for {gap['length']:.2f} s from t = {gap['start']:.2f} s" in text, text
