"""The live monitor: every landing of a MAVLink stream, assessed one record length after it happens.

:class:`LiveMonitor` takes decoded MAVLink messages one by one (from a pymavlink connection, or
from MAVProxy's ``mavlink_packet``), keeps the raw frames of each boot of the autopilot (at most
``buffer_span`` [s] of its clock and ``buffer_bytes`` [bytes]), and watches for cheap triggers: a
land event, a disarm, an impact on the CG IMU (load factor [g]). ``HOLD`` [s] after a trigger on
the autopilot clock (sooner when the link falls silent, at a reboot, at the end, or at a disarm
with no trigger waiting) it hands a copy of the boot's frames, as a ``.tlog``, to a worker thread
that runs the very analysis of ``gearmon analyze`` (:func:`gearmon.pipeline.analyze.analyze_data`
of :func:`gearmon.telemetry.readers.read_log`) and reports each landing once, as a
:class:`LandingReport`. Receiving never waits on the analysis. The autopilot clock is
``time_boot_ms`` [s] (``docs/watch.md``).
"""

from __future__ import annotations

import hashlib
import math
import os
import queue
import struct
import tempfile
import threading
import time
from collections import deque
from collections.abc import MutableMapping
from concurrent.futures import Future
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearmon.core.calibration import Calibration
from gearmon.core.errors import GearmonError
from gearmon.core.rules import DEFAULT_DURATION, LATE_CONTACT_MARGIN
from gearmon.core.units import MS_TO_S, STANDARD_GRAVITY
from gearmon.pipeline.analyze import LandingResult, LogAnalysis, analyze_data
from gearmon.pipeline.detect import BOUNCE_GAP, REFERENCE_SPAN, SIGNATURE_HEIGHT, SIGNATURE_MIN
from gearmon.pipeline.gates import GAP_FACTOR, GAP_MIN, GAP_RATE_MIN
from gearmon.pipeline.streams import cg_imu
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
#: HEARTBEAT of a ground station or of no autopilot (not the vehicle's), and the armed bit.
_GCS_TYPE = 6
_AUTOPILOT_INVALID = 8
_ARMED_FLAG = 128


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
    frame_gaps: tuple[tuple[float, float], ...] = ()

    @property
    def hard_landing(self) -> bool | None:
        """The landing's hard-landing verdict; None (unknown) when frames were lost around it (:data:`frame_gaps`):
        the impact may be among them, and the touchdown found another moment."""
        return None if self.frame_gaps else self.landing.hard_landing_known

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view (keys in ``docs/watch.md``; the landing's as in ``docs/analyze.md``)."""
        return {
            "event": "landing",
            "hard_landing": self.hard_landing,
            "frame_gaps": [{"start": start, "length": length} for start, length in self.frame_gaps],
            "source": str(self.analysis.path),
            "aircraft": self.analysis.airframe.name if self.analysis.airframe else None,
            "boot": self.boot,
            "bad_packets": self.bad_packets,
            "analysed_bytes": self.size,
            "sha256": self.digest,
            "thresholds": self.analysis.thresholds,
            "landing": self.landing.to_dict(),
        }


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


#: Frames lost this long before a landing's touchdown up to its record's end (``HOLD``) touch the landing:
#: the impact may have been among them and the touchdown found elsewhere (a reference span and more). [s]
GAP_BEFORE = 30.0


def frame_gaps(log: Any, segment: int, touchdown: float, airframe: Airframe | None) -> tuple[tuple[float, float], ...]:
    """Gaps in the CG IMU's samples from ``GAP_BEFORE`` before the touchdown to ``HOLD`` after it: (start, length). [s]

    A gap is an interval longer than ``GAP_FACTOR`` median intervals and ``GAP_MIN``, as the data-quality
    gates of ``gearmon analyze`` count them (:mod:`gearmon.pipeline.gates`); a CG IMU slower than
    ``GAP_RATE_MIN`` is not judged. No CG IMU at all is one gap over the whole window.
    """
    imu = cg_imu(log, segment, airframe)
    start, stop = touchdown - GAP_BEFORE, touchdown + HOLD
    if imu is None or imu.t.size < 2:
        return ((start, stop - start),)
    t = np.sort(imu.t[np.isfinite(imu.t)])
    steps = np.diff(t)
    steps = steps[steps > 0]
    if not steps.size:
        return ((start, stop - start),)
    dt = float(np.median(steps))
    if 1.0 / dt < GAP_RATE_MIN:
        return ()
    limit = max(GAP_FACTOR * dt, GAP_MIN)
    inside = t[(t >= start) & (t <= stop)]
    edges = np.concatenate(([max(start, t[0])], inside, [min(stop, t[-1])]))
    d = np.diff(edges)
    return tuple((float(edges[i]), float(d[i])) for i in np.flatnonzero(d > limit))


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
                gaps = frame_gaps(analysis.log, td.segment, td.time, self.airframe)
                report = LandingReport(landing, analysis, digest, size, job.boot, self.bad_packets, gaps)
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


__all__ = ["BUFFER_BYTES", "BUFFER_SPAN", "GAP_BEFORE", "HOLD", "LandingReport", "LiveMonitor", "frame_gaps"]
