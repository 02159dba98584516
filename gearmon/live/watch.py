"""Live monitoring: every landing of a MAVLink stream, assessed one record length after it happens.

Two layers (``docs/watch.md``):

* :class:`LiveMonitor` takes decoded MAVLink messages one by one (from a pymavlink connection, or
  from MAVProxy's ``mavlink_packet``), keeps the raw frames of each boot of the autopilot (at most
  ``buffer_span`` of its clock), and watches for cheap triggers: a land event, a disarm, an impact
  on the CG IMU. ``HOLD`` after a trigger on the autopilot clock (sooner when the link falls
  silent, at a reboot, at the end, or at a disarm with no trigger waiting) it hands a copy of the
  boot's frames, as a ``.tlog``, to a worker thread
  that runs the very analysis of ``gearmon analyze`` (:func:`gearmon.pipeline.analyze.analyze_data` of
  :func:`gearmon.telemetry.readers.read_log`) and reports each landing once. Receiving never waits on
  the analysis.
* :func:`watch` runs a monitor on a pymavlink connection (``udpin:``, ``udp:``, ``tcp:``, serial):
  it counts the frames pymavlink rejects (``BAD_DATA``: runs of bytes without a frame, CRC
  failures), notices silence (no frame for ``silence`` seconds), says so, reopens the link and says
  when frames flow again.

Units: SI (s, m/s^2), load factors in g; the autopilot clock is ``time_boot_ms`` [s].
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import queue
import struct
import tempfile
import threading
import time
from collections import deque
from collections.abc import Generator, MutableMapping, Sequence
from concurrent.futures import Future
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gearmon.core.calibration import Calibration
from gearmon.core.errors import GearmonError, TelemetryError
from gearmon.core.rules import DEFAULT_DURATION, LATE_CONTACT_MARGIN
from gearmon.core.units import MS_TO_S, STANDARD_GRAVITY
from gearmon.pipeline.analyze import LandingResult, LogAnalysis, analyze_data
from gearmon.pipeline.detect import BOUNCE_GAP, REFERENCE_SPAN, SIGNATURE_HEIGHT, SIGNATURE_MIN
from gearmon.sim.airframe import Airframe
from gearmon.telemetry.readers import MAVLINK_SI, REBOOT_CONFIRM, REBOOT_DROP, read_log
from gearmon.telemetry.records import LAND_COMPLETE_TEXT, LANDED_STATE_ON_GROUND

#: An analysis runs this long (autopilot clock) after a trigger: a strut may touch down up to
#: ``LATE_CONTACT_MARGIN`` after the first, and its record lasts ``DEFAULT_DURATION``; 1 s margin. [s]
HOLD = LATE_CONTACT_MARGIN + DEFAULT_DURATION + 1.0
#: Frames kept per boot: at most this span of the autopilot clock ... [s]
BUFFER_SPAN = 600.0
#: ... and at most this many bytes. [bytes]
BUFFER_BYTES = 256 * 2**20
#: Default silence after which the link counts as lost, and the pause between reopening attempts. [s]
SILENCE = 5.0
RETRY = 1.0
#: Receive buffer asked for on UDP links (Linux caps it at ``net.core.rmem_max``). [bytes]
RECEIVE_BUFFER = 4 * 2**20
#: HEARTBEAT of a ground station or of no autopilot (not the vehicle's), and the armed bit.
_GCS_TYPE = 6
_AUTOPILOT_INVALID = 8
_ARMED_FLAG = 128


# ============================================================================================
# results


@dataclass(frozen=True)
class LandingReport:
    """One landing seen live.

    Attributes
    ----------
    landing : LandingResult
        The landing as ``gearmon analyze`` reports it.
    analysis : LogAnalysis
        The analysis of the frames it was found in (its ``path`` names the link).
    digest : str
        SHA-256 (hex) of those frames as a ``.tlog`` (8-byte big-endian receive time [us], then the
        frame, as sent).
    size : int
        Their size. [bytes]
    boot : int
        Boot of the autopilot since the monitor started (0, then 1 after a reboot, ...). [-]
    bad_packets : int
        Frames rejected on the link so far. [-]
    """

    landing: LandingResult
    analysis: LogAnalysis
    digest: str
    size: int
    boot: int
    bad_packets: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view (keys in ``docs/watch.md``; the landing's as in ``docs/analyze.md``)."""
        return {
            "event": "landing",
            "source": str(self.analysis.path),
            "aircraft": self.analysis.airframe.name if self.analysis.airframe else None,
            "boot": self.boot,
            "bad_packets": self.bad_packets,
            "analysed_bytes": self.size,
            "sha256": self.digest,
            "thresholds": self.analysis.thresholds,
            "landing": self.landing.to_dict(),
        }


@dataclass(frozen=True)
class WatchEvent:
    """Something :func:`watch` reports: ``connected``, ``link_lost``, ``link_back``, ``landing``, ``error``, ``end``.

    Attributes
    ----------
    kind : str
        What happened.
    message : str
        One line for a person.
    report : LandingReport or None
        The landing (``landing`` events only).
    data : dict
        Machine-readable details (counts, times).
    """

    kind: str
    message: str
    report: LandingReport | None = None
    data: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view: the report's for ``landing`` (and ``ingest``), else ``event``, ``message`` and the details."""
        if self.report is not None:
            return {**self.report.to_dict(), **self.data}
        return {"event": self.kind, "message": self.message, **self.data}


# ============================================================================================
# the monitor


@dataclass
class _Boot:
    """The frames of one boot of the autopilot, oldest first, with the autopilot clock of each. [s]"""

    index: int
    frames: deque[tuple[float, bytes]] = field(default_factory=deque)
    size: int = 0
    peak: float = -math.inf
    now: float = -math.inf

    def tick(self, t: float) -> None:
        """The clock reads ``t``: frames kept before the first clocked one take its time."""
        if not math.isfinite(self.now):
            self.frames = deque((t, f) for _, f in self.frames)
        self.now, self.peak = t, max(self.peak, t)

    def add(self, t: float, frame: bytes, span: float, limit: int) -> None:
        self.frames.append((t, frame))
        self.size += len(frame)
        while self.frames and (self.frames[0][0] < self.now - span or self.size > limit):
            self.size -= len(self.frames.popleft()[1])


@dataclass
class _Job:
    boot: int
    final: bool
    end: float
    future: Future[tuple[LogAnalysis, str, int]]


class LiveMonitor:
    """Landings of one MAVLink stream, from its messages as they arrive (see the module notes).

    Parameters
    ----------
    airframe : Airframe, optional
        Streams, strut models and thresholds, as ``gearmon analyze --aircraft``; without it the
        landings are reported without strut assessment.
    source : str
        Names the stream in the reports (``path`` of the analyses). [-]
    cache : mutable mapping, optional
        Calibration cache shared by the analyses.
    buffer_span : float
        Frames kept per boot: this span of the autopilot clock. [s]
    buffer_bytes : int
        ... and at most this many bytes. [bytes]
    """

    def __init__(
        self,
        airframe: Airframe | None = None,
        *,
        source: str = "mavlink",
        cache: MutableMapping[str, Calibration] | None = None,
        buffer_span: float = BUFFER_SPAN,
        buffer_bytes: int = BUFFER_BYTES,
    ) -> None:
        self.airframe = airframe
        self.source = source
        self.cache: MutableMapping[str, Calibration] = cache if cache is not None else {}
        self.buffer_span = buffer_span
        self.buffer_bytes = buffer_bytes
        self.packets = 0
        self.bad_packets = 0
        self.landings = 0
        self.last_report: LandingReport | None = None  # the latest only: a report holds its analysis
        self.errors: list[str] = []
        self._boot = _Boot(0)
        self._candidate: _Boot | None = None  # frames after a clock drop, until the reboot is confirmed
        self._below = 0
        self._deadlines: list[float] = []
        self._dirty = False  # a trigger since the last final analysis
        self._armed: bool | None = None
        self._landed: int | None = None
        self._imu = airframe.imu_message if airframe else None
        self._imu_window: deque[tuple[float, float]] = deque()
        self._imu_sum = 0.0
        self._last_impact = -math.inf
        self._height = math.nan  # GLOBAL_POSITION_INT.relative_alt, and its lowest in this boot [m]
        self._lowest = math.inf
        self._jobs: deque[_Job] = deque()
        self._reported: list[tuple[int, int, float]] = []
        # one daemon thread runs the analyses in turn: receiving never waits on them, and an
        # interrupted watch does not wait for one at exit
        self._queue: queue.Queue[tuple[Future[tuple[LogAnalysis, str, int]], list[bytes]] | None] = queue.Queue()
        self._worker = threading.Thread(target=self._work, name="gearmon-analysis", daemon=True)
        self._worker.start()

    def set_airframe(self, airframe: Airframe | None) -> None:
        """Use this airframe from the next analysis on (its CG IMU for the impact trigger too).

        Parameters
        ----------
        airframe : Airframe or None
            The airframe, or none (landings without strut assessment).
        """
        self.airframe = airframe
        self._imu = airframe.imu_message if airframe else None
        self._imu_window.clear()
        self._imu_sum = 0.0

    # ---------------------------------------------------------------------------------------
    # input

    def feed(self, msg: Any) -> None:
        """Take one decoded message (a pymavlink ``MAVLink_message``); ``BAD_DATA`` is counted.

        Parameters
        ----------
        msg : pymavlink MAVLink_message
            As received (its ``get_msgbuf()`` is the frame as sent).
        """
        kind = msg.get_type()
        if kind == "BAD_DATA":
            self.bad_packets += 1
            return
        self.packets += 1
        frame = struct.pack(">Q", int(time.time() * 1e6)) + bytes(msg.get_msgbuf())
        ms = getattr(msg, "time_boot_ms", None)
        if ms is not None:
            self._clock(float(ms) * MS_TO_S)
        boot = self._candidate or self._boot
        boot.add(boot.now, frame, self.buffer_span, self.buffer_bytes)
        if self._candidate is None:  # frames after a clock drop trigger nothing until the reboot is confirmed
            self._triggers(kind, msg, boot.now)
        if self._deadlines and self._boot.now >= min(self._deadlines) and self._backlog() < 2:
            self._deadlines = [d for d in self._deadlines if d > self._boot.now]
            self._submit(final=False)

    def _clock(self, t: float) -> None:
        """Follow the autopilot clock; a drop of ``REBOOT_DROP`` held for ``REBOOT_CONFIRM`` frames is a reboot."""
        if not math.isfinite(t):
            return
        boot = self._boot
        if t >= boot.peak - REBOOT_DROP:
            if self._candidate is not None:  # a stray frame, not a reboot: its frames go back
                for item in self._candidate.frames:
                    boot.add(item[0], item[1], self.buffer_span, self.buffer_bytes)
                self._candidate, self._below = None, 0
            boot.tick(t)
            return
        if self._candidate is None:
            self._candidate = _Boot(boot.index + 1)
        self._candidate.tick(t)
        self._below += 1
        if self._below >= REBOOT_CONFIRM:
            if self._dirty or self._deadlines:
                self._submit(final=True)
            self._boot, self._candidate, self._below = self._candidate, None, 0
            self._deadlines, self._dirty, self._armed, self._landed = [], False, None, None
            self._height, self._lowest = math.nan, math.inf
            self._imu_window.clear()
            self._imu_sum = 0.0

    def _trigger(self, t: float) -> None:
        self._dirty = True
        self._deadlines.append(t + HOLD)

    def _triggers(self, kind: str, msg: Any, t: float) -> None:
        """Land events, disarms and CG impacts: when to analyse (cheap, per message)."""
        if kind == "HEARTBEAT":
            if msg.type == _GCS_TYPE or msg.autopilot == _AUTOPILOT_INVALID:
                return
            armed = bool(msg.base_mode & _ARMED_FLAG)
            if self._armed and not armed and not self._deadlines:
                # disarmed with no trigger waiting (a landing the triggers missed?): analyse the flight
                # now; a waiting trigger keeps its time (the gear accelerometers go on after a disarm)
                self._dirty = True
                self._submit(final=True)
            self._armed = armed
        elif kind == "EXTENDED_SYS_STATE":
            if msg.landed_state == LANDED_STATE_ON_GROUND and self._landed not in (None, LANDED_STATE_ON_GROUND):
                self._trigger(t)
            self._landed = msg.landed_state
        elif kind == "STATUSTEXT":
            text = msg.text if isinstance(msg.text, str) else bytes(msg.text).decode("latin-1")
            if LAND_COMPLETE_TEXT in text.lower():
                self._trigger(t)
        elif kind == "GLOBAL_POSITION_INT":
            self._height = msg.relative_alt * MAVLINK_SI["GLOBAL_POSITION_INT"]["relative_alt"]
            self._lowest = min(self._lowest, self._height)
        elif kind == (self._imu or "HIGHRES_IMU"):
            # the CG IMU (the airframe's, else HIGHRES_IMU): zacc to m/s^2 as read_log converts it, body z down
            n = -float(msg.zacc) * MAVLINK_SI.get(kind, {}).get("zacc", 1.0) / STANDARD_GRAVITY
            window = self._imu_window
            while window and window[0][0] < t - REFERENCE_SPAN:
                self._imu_sum -= window.popleft()[1]
            if window and window[-1][0] - window[0][0] > 0.5 * REFERENCE_SPAN:
                near_ground = self._height - self._lowest <= SIGNATURE_HEIGHT  # NaN (no height yet): no
                if (
                    abs(n - self._imu_sum / len(window)) >= SIGNATURE_MIN
                    and t - self._last_impact > BOUNCE_GAP
                    and (near_ground or not math.isfinite(self._height))
                ):
                    self._last_impact = t
                    self._trigger(t)
            window.append((t, n))
            self._imu_sum += n

    def link_lost(self) -> None:
        """The link went silent: analyse now what a trigger was waiting for."""
        if self._dirty or self._deadlines:
            self._deadlines = []
            self._submit(final=True)

    def finish(self, wait: bool = True) -> list[LandingReport]:
        """End of the stream: analyse what is pending, wait for the worker, return the new reports.

        Parameters
        ----------
        wait : bool
            Wait for the analyses running (else drop them).
        """
        if not self._worker.is_alive():
            return []
        if wait:
            self.link_lost()
        self._queue.put(None)
        if not wait:
            return []
        self._worker.join()
        return self.poll()

    # ---------------------------------------------------------------------------------------
    # analysis

    def _submit(self, final: bool) -> None:
        boot = self._boot
        if not boot.frames:
            return
        if final:
            self._dirty = False
        future: Future[tuple[LogAnalysis, str, int]] = Future()
        self._queue.put((future, [f for _, f in boot.frames]))
        self._jobs.append(_Job(boot.index, final, boot.now, future))

    def _work(self) -> None:
        while (job := self._queue.get()) is not None:
            future, frames = job
            try:
                future.set_result(self._analyse(frames))
            except BaseException as exc:  # handed to poll(), raised there
                future.set_exception(exc)

    def _analyse(self, frames: list[bytes]) -> tuple[LogAnalysis, str, int]:
        """Worker thread: the frames as a tlog, read and analysed as ``gearmon analyze`` does; their SHA-256 and size."""
        data = b"".join(frames)
        fd, name = tempfile.mkstemp(prefix="gearmon-watch-", suffix=".tlog")
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            log = read_log(name)
        finally:
            os.unlink(name)
        log.path = Path(self.source)
        return analyze_data(log, self.airframe, cache=self.cache), hashlib.sha256(data).hexdigest(), len(data)

    def _backlog(self) -> int:
        """Analyses queued or running."""
        return sum(not job.future.done() for job in self._jobs)

    def poll(self) -> list[LandingReport]:
        """The landings of the analyses finished since the last call, each reported once.

        A landing is reported when its records are complete: ``HOLD`` of the autopilot clock
        after its touchdown is in the frames analysed, or the analysis was final (disarm, link
        lost, reboot, end). A landing is known by its boot, segment and touchdown time (within
        ``BOUNCE_GAP``).

        An analysis that failed (a :class:`gearmon.core.errors.GearmonError`) reports nothing; its
        message is appended to :attr:`errors`.
        """
        out: list[LandingReport] = []
        while self._jobs and self._jobs[0].future.done():
            job = self._jobs.popleft()
            try:
                analysis, digest, size = job.future.result()
            except GearmonError as exc:
                self.errors.append(f"analysis of boot {job.boot} failed: {exc}")
                continue
            for landing in analysis.landings:
                td = landing.touchdown
                if not job.final and td.time + HOLD > job.end:
                    continue
                if any(b == job.boot and s == td.segment and abs(t - td.time) < BOUNCE_GAP for b, s, t in self._reported):
                    continue
                self._reported.append((job.boot, td.segment, td.time))
                report = LandingReport(landing, analysis, digest, size, job.boot, self.bad_packets)
                self.landings += 1
                self.last_report = report
                out.append(report)
        return out

    def status(self) -> dict[str, Any]:
        """Counts and state: frames, bad frames, boot, frames kept, analyses pending, landings reported."""
        boot = self._boot
        return {
            "packets": self.packets,
            "bad_packets": self.bad_packets,
            "boot": boot.index,
            "autopilot_time": boot.now if math.isfinite(boot.now) else None,
            "buffer_bytes": boot.size,
            "buffer_span": (boot.now - boot.frames[0][0]) if boot.frames and math.isfinite(boot.frames[0][0]) else 0.0,
            "armed": self._armed,
            "analyses_pending": len(self._jobs) + (1 if self._deadlines else 0),
            "landings": self.landings,
        }


# ============================================================================================
# the fleet store


def ingest_reports(store: Any, reports: Sequence[LandingReport], *, tail: str, aircraft: str) -> list[dict[str, Any]]:
    """Store reported landings in the fleet store: one stored log per analysis they came from.

    The landings of one analysis go in together, as one log whose identity is the SHA-256 of the
    frames analysed (:attr:`LandingReport.digest`), with only those landings (the ones reported
    before from the same boot are already stored with their own analysis).

    Parameters
    ----------
    store : gearmon.fleet.store.Store
        The open fleet store.
    reports : sequence of LandingReport
        As :meth:`LiveMonitor.poll` returns them.
    tail : str
        Tail number. [-]
    aircraft : str
        Aircraft type (the name or folder of the airframe), as ``gearmon ingest --aircraft``. [-]

    Returns
    -------
    list of dict
        Per report: ``status`` (``new`` / ``duplicate``), ``tail``, ``log_id``, ``landings`` (of its log).
    """
    out: list[dict[str, Any]] = []
    groups: dict[int, list[LandingReport]] = {}
    for r in reports:
        groups.setdefault(id(r.analysis), []).append(r)
    done: dict[int, dict[str, Any]] = {}
    for key, group in groups.items():
        first = group[0]
        analysis = dataclasses.replace(first.analysis, landings=tuple(r.landing for r in group))
        result = store.ingest(
            analysis, tail=tail, aircraft=aircraft, digest=first.digest, size=first.size, source=str(first.analysis.path)
        )
        done[key] = {"status": result.status, "tail": result.tail, "log_id": result.log_id, "landings": result.landings}
    for r in reports:
        out.append(done[id(r.analysis)])
    return out


# ============================================================================================
# a pymavlink link


def _open(connection: str) -> Any:
    """The pymavlink connection (receive buffer of UDP sockets raised, see :func:`raise_receive_buffer`)."""
    from pymavlink import mavutil

    try:
        conn = mavutil.mavlink_connection(connection, autoreconnect=False, retries=0)
    except (OSError, ValueError, OverflowError) as exc:  # OverflowError: a port outside 0-65535
        raise TelemetryError(f"cannot open the MAVLink link {connection!r}: {exc}") from exc
    if hasattr(conn, "handle_eof"):  # TCP: pymavlink prints and spins on a closed peer; make it an error
        conn.handle_eof = conn.handle_disconnect = _peer_closed
    raise_receive_buffer(conn)
    return conn


def raise_receive_buffer(conn: Any, size: int = RECEIVE_BUFFER) -> None:
    """Ask for a receive buffer of ``size`` on a pymavlink UDP connection (the system may cap it).

    A burst of frames that the receiver cannot take at once then waits in the kernel instead of
    being dropped. Other connections are left as they are.

    Parameters
    ----------
    conn : pymavlink mavfile
        The connection.
    size : int
        Buffer asked for. [bytes]
    """
    import socket

    port = getattr(conn, "port", None)
    if isinstance(port, socket.socket) and port.type == socket.SOCK_DGRAM:
        try:
            port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, size)
        except OSError:
            pass


def _peer_closed() -> None:
    raise TelemetryError("the peer closed the connection")


def _reopen(connection: str) -> Any:
    """The connection opened again, None if it cannot be now."""
    try:
        return _open(connection)
    except TelemetryError:
        return None


def _close(conn: Any) -> None:
    try:
        conn.close()
    except Exception:  # closing a broken link must not end the watch
        pass


def watch(
    connection: str,
    airframe: Airframe | None = None,
    *,
    silence: float = SILENCE,
    retry: float = RETRY,
    timeout: float | None = None,
    max_landings: int | None = None,
    cache: MutableMapping[str, Calibration] | None = None,
    buffer_span: float = BUFFER_SPAN,
    store: Any = None,
    tail: str | None = None,
    aircraft: str | None = None,
) -> Generator[WatchEvent, None, None]:
    """Watch a MAVLink link and yield what happens on it (see the module notes).

    Parameters
    ----------
    connection : str
        pymavlink connection string: ``udpin:HOST:PORT``, ``udp:HOST:PORT``, ``tcp:HOST:PORT``,
        a serial device (``/dev/ttyUSB0,57600``). [-]
    airframe : Airframe, optional
        As ``gearmon analyze --aircraft``.
    silence : float
        No frame for this long: the link is lost (said, pending analyses run, the link reopened). [s]
    retry : float
        Pause between attempts to reopen a link that cannot be opened. [s]
    timeout : float, optional
        Stop after this long (wall clock), analysing what is pending. [s]
    max_landings : int, optional
        Stop after this many landings. [-]
    cache : mutable mapping, optional
        Calibration cache.
    buffer_span : float
        Autopilot clock kept per boot. [s]
    store : gearmon.fleet.store.Store, optional
        Fleet store: each landing is ingested (:func:`ingest_reports`) under ``tail`` as ``aircraft``
        before it is yielded; its event then carries ``ingest``.
    tail, aircraft : str, optional
        Tail number and aircraft type for ``store``. [-]

    Yields
    ------
    WatchEvent
        ``connected``, ``link_lost``, ``link_back``, ``landing``, then ``end`` (with the counts).

    Raises
    ------
    TelemetryError
        If the connection string cannot be opened at all the first time.
    """
    monitor = LiveMonitor(airframe, source=f"watch:{connection}", cache=cache, buffer_span=buffer_span)
    conn: Any = _open(connection)
    yield WatchEvent("connected", f"listening on {connection}", data={"connection": connection})
    started = last = time.monotonic()
    up = False  # frames are flowing
    retry_at = started
    landings = errors = 0
    try:
        while max_landings is None or landings < max_landings:
            now = time.monotonic()
            if timeout is not None and now - started >= timeout:
                # the end: what a trigger waits for is analysed now
                for event in _landings(monitor.finish(wait=True), store, tail, aircraft):
                    if max_landings is None or landings < max_landings:
                        landings += 1
                        yield event
                break
            msg = None
            # lost: reopen, every `retry` s (a socket rebinds at once; a TCP peer or a device may take a while)
            if conn is None and now >= retry_at:
                conn = _reopen(connection)
                retry_at = now + retry
            if conn is None:
                time.sleep(0.05)
            else:
                try:
                    msg = conn.recv_match(blocking=True, timeout=0.05)
                except Exception as exc:  # a broken link (peer gone, socket error, device unplugged): reopen it
                    _close(conn)
                    conn = None
                    if up:
                        up = False
                        monitor.link_lost()
                        text = f"link lost on {connection}: {exc}; reopening"
                        yield WatchEvent("link_lost", text, data={"connection": connection})
            if msg is not None:
                last = time.monotonic()
                if not up and msg.get_type() != "BAD_DATA":
                    up = True
                    if monitor.packets:
                        yield WatchEvent("link_back", f"link back on {connection}", data={"connection": connection})
                monitor.feed(msg)
            elif up and time.monotonic() - last > silence:
                up = False
                monitor.link_lost()
                _close(conn)  # reopened before it is said, so that a sender told of it finds the link open
                conn = _reopen(connection)
                retry_at = time.monotonic() + retry
                state = "reopened, waiting for frames" if conn is not None else "reopening"
                yield WatchEvent(
                    "link_lost",
                    f"link lost: no frame for {silence:g} s on {connection}; {state}",
                    data={"connection": connection, "silence": silence},
                )
            for event in _landings(monitor.poll(), store, tail, aircraft):
                if max_landings is None or landings < max_landings:
                    landings += 1
                    yield event
            while errors < len(monitor.errors):
                yield WatchEvent("error", monitor.errors[errors])
                errors += 1
    finally:
        monitor.finish(wait=False)
        if conn is not None:
            _close(conn)
    status = monitor.status()
    yield WatchEvent(
        "end", f"{status['landings']} landing(s), {status['packets']} frames, {status['bad_packets']} bad frame(s)", data=status
    )


def _landings(reports: list[LandingReport], store: Any, tail: str | None, aircraft: str | None) -> list[WatchEvent]:
    """The ``landing`` events of new reports, ingested first when there is a store (a failed ingest: an ``error`` event)."""
    if not reports:
        return []
    if store is None or tail is None or aircraft is None:
        return [WatchEvent("landing", format_landing(r), report=r) for r in reports]
    try:
        results = ingest_reports(store, reports, tail=tail, aircraft=aircraft)
    except GearmonError as exc:
        events = [WatchEvent("landing", format_landing(r), report=r) for r in reports]
        return [*events, WatchEvent("error", f"cannot store the landing(s) under {tail}: {exc}")]
    return [
        WatchEvent(
            "landing", format_landing(r) + f"\n  stored under {res['tail']} ({res['status']})", report=r, data={"ingest": res}
        )
        for r, res in zip(reports, results, strict=True)
    ]


def format_landing(report: LandingReport) -> str:
    """A few lines on one landing: time, sink rate, load factor, hard landing, each strut's verdict."""
    doc = report.landing.to_dict()
    limits = report.analysis.thresholds

    def fmt(value: Any, spec: str) -> str:
        return "-" if value is None else format(value, spec)

    rows = [
        f"landing at t = {doc['touchdown_time']:.2f} s (boot {report.boot}), found by {', '.join(doc['confirmed_by'])}: "
        f"sink rate {fmt(doc['sink_rate'], '.2f')} m/s (limit {limits['sink_rate']:g}), peak load factor "
        f"{fmt(doc['peak_load_factor'], '.2f')} g (limit {limits['load_factor']:g}), hard landing: "
        + ("YES - " + "; ".join(doc["hard_landing_reasons"]) if doc["hard_landing"] else "no")
    ]
    rows += [f"  {note}" for note in doc["notes"]]
    for s in doc["struts"]:
        if s["assessable"]:
            rows.append(
                f"  {s['name']:<11} Id {s['damping_index']:.4f}  zeta2 {s['zeta2']:.3f}+-{s['zeta2_sigma']:.3f}  "
                f"health {fmt(s['health'], '.2f')}  {s['verdict']}"
            )
        else:
            rows.append(f"  {s['name']:<11} {s['verdict']} ({s['reason']})")
    return "\n".join(rows)


__all__ = [
    "HOLD",
    "LandingReport",
    "LiveMonitor",
    "WatchEvent",
    "format_landing",
    "ingest_reports",
    "raise_receive_buffer",
    "watch",
]
