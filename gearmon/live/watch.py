"""``gearmon watch``: a :class:`gearmon.live.monitor.LiveMonitor` on a live pymavlink link.

:func:`watch` opens the link (:mod:`gearmon.telemetry.link`: ``udpin:``, ``udp:``, ``tcp:``,
serial), feeds every message to the monitor, counts the frames pymavlink rejects (``BAD_DATA``:
runs of bytes without a frame, CRC failures), notices silence (no frame for ``silence`` [s]), says
so, reopens the link and says when frames flow again; it yields each of these as a
:class:`WatchEvent`, with every landing the monitor reports (stored first in the fleet store when
given one, :func:`ingest_reports`). :func:`format_landing` is the text of one landing (sink rate
[m/s], peak load factor [g], each strut's verdict). The monitor's names (``LiveMonitor``,
``LandingReport``, ``HOLD``) and ``raise_receive_buffer`` import from here too (``docs/watch.md``).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Generator, Iterator, MutableMapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from gearmon.core.calibration import Calibration
from gearmon.core.errors import GearmonError
from gearmon.live.monitor import BUFFER_BYTES, BUFFER_SPAN, HOLD, LandingReport, LiveMonitor
from gearmon.sim.airframe import Airframe
from gearmon.telemetry.link import RECEIVE_BUFFER, close_link, open_link, raise_receive_buffer, reopen_link

#: Default silence after which the link counts as lost, and the pause between reopening attempts. [s]
SILENCE = 5.0
RETRY = 1.0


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
# the link


class _Link:
    """The pymavlink link of :func:`watch`: received from, reopened when broken or silent (``silence``
    [s]; at most every ``retry`` [s]), and whether frames flow; what the link does goes to the monitor."""

    def __init__(self, connection: str, monitor: LiveMonitor, silence: float, retry: float) -> None:
        self.connection, self.monitor, self.silence, self.retry = connection, monitor, silence, retry
        self.conn: Any = open_link(connection)
        self.up = False  # frames are flowing
        self.last = self.retry_at = 0.0  # the last frame's time, the next reopening's (start()) [s]

    def start(self) -> float:
        """The watch starts now: its time on the monotonic clock. [s]"""
        started = self.last = time.monotonic()
        self.retry_at = started
        return started

    def receive(self, now: float) -> Iterator[WatchEvent]:
        """One message received (or the link reopened) and fed to the monitor: ``link_lost``, ``link_back``."""
        connection, monitor = self.connection, self.monitor
        msg = None
        # lost: reopen, every `retry` s (a socket rebinds at once; a TCP peer or a device may take a while)
        if self.conn is None and now >= self.retry_at:
            self.conn = reopen_link(connection)
            self.retry_at = now + self.retry
        if self.conn is None:
            time.sleep(0.05)
        else:
            try:
                msg = self.conn.recv_match(blocking=True, timeout=0.05)
            except Exception as exc:  # a broken link (peer gone, socket error, device unplugged): reopen it
                close_link(self.conn)
                self.conn = None
                if self.up:
                    self.up = False
                    monitor.link_lost()
                    text = f"link lost on {connection}: {exc}; reopening"
                    yield WatchEvent("link_lost", text, data={"connection": connection})
        if msg is not None:
            self.last = time.monotonic()
            if not self.up and msg.get_type() != "BAD_DATA":
                self.up = True
                if monitor.packets:
                    yield WatchEvent("link_back", f"link back on {connection}", data={"connection": connection})
            monitor.feed(msg)
        elif self.up and time.monotonic() - self.last > self.silence:
            self.up = False
            monitor.link_lost()
            close_link(self.conn)  # reopened before it is said, so that a sender told of it finds the link open
            self.conn = reopen_link(connection)
            self.retry_at = time.monotonic() + self.retry
            state = "reopened, waiting for frames" if self.conn is not None else "reopening"
            yield WatchEvent(
                "link_lost",
                f"link lost: no frame for {self.silence:g} s on {connection}; {state}",
                data={"connection": connection, "silence": self.silence},
            )

    def close(self) -> None:
        """Close the connection, if open."""
        if self.conn is not None:
            close_link(self.conn)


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
    link = _Link(connection, monitor, silence, retry)
    yield WatchEvent("connected", f"listening on {connection}", data={"connection": connection})
    started = link.start()
    landings = errors = 0
    try:
        while max_landings is None or landings < max_landings:
            now = time.monotonic()
            if timeout is not None and now - started >= timeout:
                # the end: what a trigger waits for is analysed now
                for event in _landings(monitor.finish(wait=True), store, tail, aircraft)[: _room(max_landings, landings)]:
                    landings += 1
                    yield event
                break
            yield from link.receive(now)
            for event in _landings(monitor.poll(), store, tail, aircraft)[: _room(max_landings, landings)]:
                landings += 1
                yield event
            while errors < len(monitor.errors):
                yield WatchEvent("error", monitor.errors[errors])
                errors += 1
    finally:
        monitor.finish(wait=False)
        link.close()
    status = monitor.status()
    yield WatchEvent(
        "end", f"{status['landings']} landing(s), {status['packets']} frames, {status['bad_packets']} bad frame(s)", data=status
    )


def _room(max_landings: int | None, landings: int) -> int | None:
    """How many more landings :func:`watch` may yield (None: no limit). [-]"""
    return None if max_landings is None else max(max_landings - landings, 0)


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
        + (
            "unknown (frames lost around it)"
            if report.hard_landing is None and report.frame_gaps
            else "cannot be judged: " + str((doc.get("hard_landing_verdict") or {}).get("reason"))
            if report.hard_landing is None
            else "YES - " + "; ".join(doc["hard_landing_reasons"])
            if doc["hard_landing"]
            else "no"
        )
    ]
    rows += [
        f"  frames lost: no CG IMU sample for {length:.2f} s from t = {start:.2f} s (the impact may be among them)"
        for start, length in report.frame_gaps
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
    "BUFFER_BYTES",
    "BUFFER_SPAN",
    "HOLD",
    "RECEIVE_BUFFER",
    "LandingReport",
    "LiveMonitor",
    "WatchEvent",
    "format_landing",
    "ingest_reports",
    "raise_receive_buffer",
    "watch",
]
