"""Log analysis on a Dask distributed cluster (``gearmon ingest --workers N`` / ``--scheduler ADDRESS``).

The client (the ``gearmon ingest`` process) digests every log (SHA-256), skips the logs the store
already holds, and submits one task per remaining log to the cluster: a :class:`distributed.LocalCluster`
of ``N`` worker processes on loopback (one thread each, no dashboard), or a running cluster
(``dask scheduler`` / ``dask worker``) at a scheduler's address. A worker reads the log by its path
(a shared filesystem) or, with ``send_bytes``, from the bytes the client sends, and runs
:func:`gearmon.pipeline.analyze.analyze_log`; only the result travels back: the :class:`LogAnalysis` with the
log's decoded streams left on the worker (:func:`summarise`). The client yields the outcomes in
input order (buffering the ones that come back early) so that storing them gives the serial path's
rows, ids and tracks; storing stays in the client (``Store.ingest``, one transaction per log, which
checks the digest again).

Failure behaviour: a log the analysis refuses (a :class:`GearmonError`, e.g. a corrupt file) comes
back as its one-line error and the others go on; a worker that dies (killed, out of memory) has its
tasks rescheduled by Dask on the remaining or restarted workers; a task whose workers die more than
:data:`ALLOWED_FAILURES` times is reported as failed (for a remote scheduler its own
``distributed.scheduler.allowed-failures`` applies). A retried task still yields one outcome, and
the store's digest check makes a second store of the same log a duplicate, never a second copy.

This module is the only one that imports Dask; ``gearmon.cli`` imports it lazily, and
``pip install 'gearmon[scale]'`` brings ``dask`` and ``distributed``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import logging
import math
import signal
import tempfile
import threading
import uuid
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from distributed import Client, Future, KilledWorker, LocalCluster, as_completed, get_worker

from gearmon.core.errors import ClusterError, GearmonError, ParameterError
from gearmon.fleet.store import file_digest
from gearmon.pipeline.analyze import LogAnalysis, analyze_log
from gearmon.sim.airframe import Airframe
from gearmon.telemetry.readers import LogData, Stream

#: Worker deaths a task survives on a cluster this module starts (the scheduler's
#: ``allowed_failures``): a log whose worker died three times is reported as failed instead of
#: killing a fourth. [-]
ALLOWED_FAILURES = 2
#: How long to wait for a remote scheduler to answer, and for it to have a worker. [s]
CONNECT_TIMEOUT = 10.0
#: Tasks in flight per worker thread when the bytes travel with them (bounds the client's and the
#: scheduler's memory to a few logs per thread). [-]
IN_FLIGHT_PER_THREAD = 2


@dataclass(frozen=True)
class LogOutcome:
    """What became of one input log, in input order.

    Attributes
    ----------
    index : int
        Position of the log in the input. [-]
    path : str
        The log as given. [-]
    digest : str or None
        SHA-256 (hex) of its bytes; None when the client could not read it. [-]
    size : int
        Its size. [bytes]
    analysis : LogAnalysis or None
        The worker's result (streams left behind, :func:`summarise`); None for a duplicate or a failure.
    duplicate_of : str or None
        The tail that already holds a log with this digest (found before submitting). [-]
    error : str or None
        One line: why the log was neither analysed nor a duplicate. [-]
    """

    index: int
    path: str
    digest: str | None
    size: int
    analysis: LogAnalysis | None = None
    duplicate_of: str | None = None
    error: str | None = None


# ============================================================================================
# the cluster


def check_options(workers: int | None, scheduler: str | None) -> None:
    """Refuse an impossible choice of cluster before any work.

    Parameters
    ----------
    workers : int or None
        Worker processes of a local cluster. [-]
    scheduler : str or None
        Address of a running scheduler (``tcp://HOST:PORT``). [-]

    Raises
    ------
    ParameterError
        Neither or both given, or fewer than one worker.
    """
    if workers is not None and scheduler is not None:
        raise ParameterError("give either --workers N (a local cluster) or --scheduler ADDRESS (a running one), not both")
    if workers is None and scheduler is None:
        raise ParameterError("give --workers N or --scheduler ADDRESS for a distributed analysis")
    if workers is not None and workers < 1:
        raise ParameterError(f"--workers must be a positive whole number, got {workers}")
    if scheduler is not None and not scheduler.strip():
        raise ParameterError("--scheduler needs an address, e.g. tcp://HOST:8786")


@contextlib.contextmanager
def _children_ignore_sigint() -> Iterator[None]:
    """SIGINT ignored while a local cluster starts its worker processes, which inherit that: Ctrl-C then stops
    ``gearmon ingest`` alone (one line, exit 130), which shuts its cluster down, instead of also raising a
    KeyboardInterrupt, with a traceback, in every worker. (A Ctrl-C in those seconds of start-up is lost.)"""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def _quiet_after_an_error() -> Iterator[contextlib.ExitStack]:
    """An exit stack whose closing, when the block raised (Ctrl-C, a failed store), logs nothing: a cluster shut
    down with futures still being gathered has its scheduler log ERRORs ("Couldn't gather keys ... forgotten")
    onto the terminal beside gearmon's one line. Logging is restored to its level after the stack closes."""
    previous = logging.root.manager.disable
    try:
        with contextlib.ExitStack() as stack:
            try:
                yield stack
            except BaseException:
                logging.disable(logging.CRITICAL)
                raise
    finally:
        logging.disable(previous)


@contextlib.contextmanager
def cluster_client(
    *, workers: int | None = None, scheduler: str | None = None, timeout: float = CONNECT_TIMEOUT
) -> Iterator[Client]:
    """A Dask client on a local cluster of ``workers`` processes or on the scheduler at ``scheduler``.

    Parameters
    ----------
    workers : int, optional
        Start a :class:`distributed.LocalCluster` of this many worker processes, one thread each,
        on loopback (``127.0.0.1``, ports chosen by the system), no dashboard; it stops on exit. [-]
    scheduler : str, optional
        Connect to a running scheduler instead (``tcp://HOST:PORT``); it and its workers stay. [-]
    timeout : float
        How long to wait for the scheduler to answer and to have at least one worker. [s]

    Yields
    ------
    distributed.Client

    Raises
    ------
    ParameterError
        See :func:`check_options`.
    ClusterError
        The scheduler cannot be reached or has no worker within ``timeout``; a local cluster cannot start.
    """
    check_options(workers, scheduler)
    with _quiet_after_an_error() as stack:
        if workers is not None:
            try:
                with _children_ignore_sigint():
                    cluster = LocalCluster(
                        n_workers=workers,
                        threads_per_worker=1,
                        processes=True,
                        host="127.0.0.1",
                        scheduler_port=0,
                        dashboard_address=None,
                        silence_logs=logging.ERROR,
                        scheduler_kwargs={"allowed_failures": ALLOWED_FAILURES},
                    )
                stack.enter_context(cluster)
            except (OSError, RuntimeError) as exc:
                raise ClusterError(f"cannot start a local Dask cluster of {workers} worker(s): {_one_line(exc)}") from None
            client = stack.enter_context(Client(cluster))
        else:
            assert scheduler is not None
            try:
                client = stack.enter_context(Client(scheduler, timeout=f"{timeout}s"))
            except (OSError, TimeoutError, ValueError) as exc:
                raise ClusterError(
                    f"cannot reach the Dask scheduler at {scheduler} within {timeout:g} s: {_one_line(exc)}"
                ) from None
            try:
                client.wait_for_workers(1, timeout=timeout)
            except (OSError, TimeoutError) as exc:
                raise ClusterError(
                    f"the Dask scheduler at {scheduler} has no worker after {timeout:g} s (start one: dask worker {scheduler})"
                ) from exc
        yield client


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


# ============================================================================================
# on a worker

_WORKER_CACHE: Any = None


def _worker_cache() -> Any:
    """The calibration cache of this worker process (``gearmon.pipeline.cache``, memory and disk), made once."""
    global _WORKER_CACHE
    if _WORKER_CACHE is None:
        from gearmon.pipeline.cache import CalibrationCache

        _WORKER_CACHE = CalibrationCache()
    return _WORKER_CACHE


def summarise(analysis: LogAnalysis, path: str) -> LogAnalysis:
    """The analysis as it travels back: the log's decoded streams reduced to one record each.

    The store reads the log's format, duration, bad packets, warnings and boot segments and the
    landings; the streams (megabytes per log) stay on the worker. Each stream keeps its record of
    the highest boot segment, so ``log.segments`` is unchanged.

    Parameters
    ----------
    analysis : LogAnalysis
        The worker's analysis.
    path : str
        The log as the user gave it (the path the store records, resolved by the client). [-]
    """
    log = analysis.log
    streams = {}
    for name, stream in log.streams.items():
        if stream.segment.size:
            i = int(np.argmax(stream.segment))
            streams[name] = Stream(t=stream.t[i : i + 1], segment=stream.segment[i : i + 1])
    light = LogData(
        path=Path(path),
        format=log.format,
        duration=log.duration,
        bad_packets=log.bad_packets,
        warnings=list(log.warnings),
        streams=streams,
    )
    return dataclasses.replace(analysis, path=Path(path), log=light)


def analyse_task(name: str, source: str | bytes, frame: Airframe, use_cache: bool) -> LogAnalysis | str:
    """Analyse one log on a worker (the task :func:`analyse_logs` submits).

    Parameters
    ----------
    name : str
        The log as the user gave it: named in errors and recorded as its path. [-]
    source : str or bytes
        The absolute path to read (shared filesystem), or the log's bytes. [-]
    frame : Airframe
        The tail's airframe.
    use_cache : bool
        Use this worker's calibration cache (``gearmon ingest --no-cache`` turns it off). [-]

    Returns
    -------
    LogAnalysis or str
        The summarised analysis (:func:`summarise`), or the one-line error of a log the analysis
        refuses (a :class:`GearmonError`); any other exception propagates to the client.
    """
    cache = _worker_cache() if use_cache else None
    with tempfile.TemporaryDirectory(prefix="gearmon-worker-") as tmp:
        if isinstance(source, bytes):
            read_as = str(Path(tmp) / (Path(name).name or "log"))
            Path(read_as).write_bytes(source)
        else:
            read_as = source
        try:
            analysis = analyze_log(read_as, frame, cache=cache)
        except GearmonError as exc:
            text = str(exc).replace(read_as, name)
            if not isinstance(source, bytes) and text.startswith("cannot read the log"):
                text += f" (on the worker at {get_worker().address}: give --send-bytes when workers do not share the filesystem)"
            return text
    return summarise(analysis, name)


# ============================================================================================
# on the client


def _digests(
    paths: Sequence[str], known: Callable[[str], str | None]
) -> tuple[list[LogOutcome | None], dict[int, LogOutcome], dict[int, int]]:
    """Each log's digest, taken on the client.

    Returns the outcomes settled here (unreadable, already stored; None where still open), the logs
    to analyse by index (digest and size filled in), and the logs repeated in the input (index ->
    the index of its first occurrence, which alone is analysed).
    """
    settled: list[LogOutcome | None] = []
    jobs: dict[int, LogOutcome] = {}
    repeats: dict[int, int] = {}
    first: dict[str, int] = {}
    for index, path in enumerate(paths):
        try:
            digest, size = file_digest(path)
        except OSError as exc:
            settled.append(LogOutcome(index, path, None, 0, error=f"cannot read the log {path}: {exc.strerror or exc}"))
            continue
        settled.append(None)
        if digest in first:
            repeats[index] = first[digest]
            continue
        first[digest] = index
        owner = known(digest)
        if owner is not None:
            settled[index] = LogOutcome(index, path, digest, size, duplicate_of=owner)
        else:
            jobs[index] = LogOutcome(index, path, digest, size)
    return settled, jobs, repeats


def _failure(exc: BaseException) -> str:
    if isinstance(exc, KilledWorker):
        return f"every worker that analysed it died ({ALLOWED_FAILURES + 1} or more; {_one_line(exc)})"
    return f"the analysis failed on a worker: {type(exc).__name__}: {_one_line(exc)}"


def analyse_logs(
    client: Client,
    paths: Sequence[str],
    frame: Airframe,
    *,
    known: Callable[[str], str | None],
    use_cache: bool = True,
    send_bytes: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> Iterator[LogOutcome]:
    """Analyse logs on the cluster; the outcomes in input order, each once it and those before it are back.

    Parameters
    ----------
    client : distributed.Client
        From :func:`cluster_client`.
    paths : sequence of str
        The logs, as the user gave them. [-]
    frame : Airframe
        The tail's airframe (sent to the workers with each task).
    known : callable
        ``known(digest)``: the tail already holding a log of this SHA-256, or None (``Store.find_log``);
        such a log is not submitted.
    use_cache : bool
        The workers use their calibration caches. [-]
    send_bytes : bool
        Send each log's bytes with its task (workers without the file); else workers read the path. [-]
    progress : callable, optional
        ``progress(index, count)`` once the log at ``index`` is settled, ``count`` logs so far. [-]

    Yields
    ------
    LogOutcome
        One per input log, in input order. A log repeated in the input yields its first
        occurrence's analysis again (the store then finds it a duplicate) or its error.
    """
    settled, jobs, repeats = _digests(paths, known)
    count = 0
    for index, outcome in enumerate(settled):
        if outcome is not None or index in repeats:
            count += 1
            if progress:
                progress(index, count)
    dispatch = _Dispatch(client, frame, jobs, settled, use_cache, send_bytes)
    dispatch.submit()
    following = 0
    while following < len(paths):
        if following in repeats:
            first = settled[repeats[following]]
            assert first is not None
            yield dataclasses.replace(first, index=following, path=paths[following])
            following += 1
            continue
        outcome = settled[following]
        if outcome is not None:
            yield outcome
            following += 1
            continue
        index = dispatch.settle_next()
        count += 1
        if progress:
            progress(index, count)
        dispatch.submit()


class _Dispatch:
    """The logs of one :func:`analyse_logs` on their way to the workers and back.

    ``settled[i]`` is the outcome of input ``i`` once known (a read or digest error, an analysis,
    a worker's error); ``jobs`` those still to analyse, submitted in input order. With
    ``send_bytes`` at most ``IN_FLIGHT_PER_THREAD`` logs per worker thread are in flight, so a
    backlog of large logs is not all in memory at once.
    """

    def __init__(
        self,
        client: Client,
        frame: Airframe,
        jobs: dict[int, LogOutcome],
        settled: list[LogOutcome | None],
        use_cache: bool,
        send_bytes: bool,
    ) -> None:
        self.client, self.frame, self.jobs, self.settled = client, frame, jobs, settled
        self.use_cache, self.send_bytes = use_cache, send_bytes
        self.pending = deque(sorted(jobs))
        self.running: dict[Future, int] = {}
        self.done = as_completed()

    def submit(self) -> None:
        """Submit pending logs while the window allows."""
        window = IN_FLIGHT_PER_THREAD * max(1, sum(self.client.nthreads().values())) if self.send_bytes else math.inf
        while self.pending and len(self.running) < window:
            index = self.pending.popleft()
            job = self.jobs[index]
            source: str | bytes = str(Path(job.path).resolve())
            if self.send_bytes:
                try:
                    source = Path(job.path).read_bytes()
                except OSError as exc:
                    self.settled[index] = dataclasses.replace(job, error=f"cannot read the log {job.path}: {exc.strerror or exc}")
                    continue
                if hashlib.sha256(source).hexdigest() != job.digest:
                    self.settled[index] = dataclasses.replace(job, error=f"{job.path} changed while it was being ingested")
                    continue
            key = f"gearmon-analyse-{job.digest}-{uuid.uuid4().hex[:12]}"
            future = self.client.submit(analyse_task, job.path, source, self.frame, self.use_cache, key=key)
            self.running[future] = index
            self.done.add(future)

    def settle_next(self) -> int:
        """Wait for the next finished log, record its outcome and return its input index."""
        future = next(self.done)
        index = self.running.pop(future)
        job = self.jobs[index]
        try:
            result = future.result()
        except Exception as exc:  # a worker-side bug or workers dying on this log: it fails, the rest go on
            self.settled[index] = dataclasses.replace(job, error=f"{job.path}: {_failure(exc)}")
        else:
            field = "error" if isinstance(result, str) else "analysis"
            self.settled[index] = dataclasses.replace(job, **{field: result})
        future.release()
        return index


__all__ = [
    "ALLOWED_FAILURES",
    "CONNECT_TIMEOUT",
    "LogOutcome",
    "analyse_logs",
    "analyse_task",
    "check_options",
    "cluster_client",
    "summarise",
]
