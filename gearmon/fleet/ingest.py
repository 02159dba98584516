"""Ingesting flight logs into the fleet store: the tail check, de-duplication, analysis and storing.

:func:`open_tail` opens the store for a tail's landings and settles the tail's aircraft type before
any slow work; :func:`ingest_logs` analyses the logs here, :func:`ingest_on_cluster` on Dask workers
(:mod:`gearmon.fleet.distributed`, imported only then), both storing them in input order and
yielding one :class:`Ingested` per log, which :class:`IngestTotals` counts. Nothing here prints: the
command line (``gearmon ingest``, ``gearmon watch --tail``) says what became of each log.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, MutableMapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

from gearmon.core.errors import ClusterError, GearmonError, StoreError

if TYPE_CHECKING:
    from gearmon.core.calibration import Calibration
    from gearmon.fleet.store import IngestResult, Store
    from gearmon.sim.airframe import Airframe
    from gearmon.telemetry.columns import ColumnMap


@dataclass(frozen=True)
class Ingested:
    """What became of one input log.

    Attributes
    ----------
    path : str
        The log as given. [-]
    result : IngestResult or None
        What storing it did (``new`` or ``duplicate``); None when it failed.
    error : str or None
        One line: why the log was neither stored nor a duplicate. [-]
    """

    path: str
    result: IngestResult | None = None
    error: str | None = None


@dataclass
class IngestTotals:
    """Running counts over the logs of one ingest.

    Attributes
    ----------
    new, duplicate, removed, failed : int
        Logs stored, already stored (same SHA-256), refused as removed (``gearmon restore`` lifts it) and failed. [-]
    landings, hard_landings : int
        Landings the new logs stored, and of those the hard ones. [-]
    """

    new: int = 0
    duplicate: int = 0
    removed: int = 0
    failed: int = 0
    landings: int = 0
    hard_landings: int = 0

    def add(self, outcome: Ingested) -> None:
        """Count one log's outcome."""
        if outcome.result is None:
            self.failed += 1
        elif outcome.result.status == "duplicate":
            self.duplicate += 1
        elif outcome.result.status == "removed":
            self.removed += 1
        else:
            self.new += 1
            self.landings += outcome.result.landings
            self.hard_landings += outcome.result.hard_landings


def open_tail(db: str | None, tail: str, aircraft: str | None) -> tuple[Store, str]:
    """The fleet store, open to store a tail's landings, and the tail's aircraft type.

    Checked before any slow work: a new tail needs ``aircraft`` (and then no database is created
    without it), a stored tail keeps its type, and the database must be writable.

    Parameters
    ----------
    db : str or None
        The fleet database, a SQLite path or a ``postgresql://`` URL; None for the default. [-]
    tail : str
        The tail number the landings belong to. [-]
    aircraft : str or None
        The type of a new tail (airframe name or folder); None to use the stored type. [-]

    Returns
    -------
    store : Store
        Open; the caller closes it.
    aircraft : str
        The tail's type. [-]
    """
    from gearmon.fleet.store import database, open_store
    from gearmon.fleet.tails import normalize_tail

    tail = normalize_tail(tail)
    db_path = database(db)
    if aircraft is None and isinstance(db_path, Path) and not db_path.exists():
        raise StoreError(f"tail {tail} is not in {db_path} (no database yet): give its type with --aircraft NAME|PATH")
    store = open_store(db_path)
    try:
        store.check_writable()
        stored = store.aircraft_of(tail)
        if stored is not None and aircraft is not None and aircraft != stored:
            raise StoreError(f"tail {tail} is a {stored} in {store.path}, not a {aircraft}")
        aircraft = aircraft or stored
        if aircraft is None:
            raise StoreError(f"tail {tail} is not in {store.path} yet: give its type with --aircraft NAME|PATH")
    except BaseException:
        store.close()
        raise
    return store, aircraft


def ingest_logs(
    store: Store,
    paths: Iterable[str],
    frame: Airframe,
    *,
    tail: str,
    aircraft: str,
    cache: MutableMapping[str, Calibration] | None = None,
    progress: Callable[[str], None] | None = None,
    columns: ColumnMap | None = None,
) -> Iterator[Ingested]:
    """Analyse and store logs one after the other, skipping those already stored (same SHA-256).

    Parameters
    ----------
    store : Store
        From :func:`open_tail`.
    paths : iterable of str
        The logs, read one at a time as the iteration asks for them. [-]
    frame : Airframe
        The tail's airframe.
    tail, aircraft : str
        The tail number and its type, as :func:`open_tail` settled them. [-]
    cache : mapping, optional
        The calibration cache (:class:`gearmon.pipeline.cache.CalibrationCache`).
    progress : callable, optional
        ``progress(text)`` during a log's analysis and before storing it. [-]
    columns : ColumnMap, optional
        Read every log as a CSV export through this column map (:mod:`gearmon.telemetry.columns`).

    Yields
    ------
    Ingested
        One per log, once it is stored, found a duplicate or failed.
    """
    from gearmon.fleet.store import IngestResult, file_digest
    from gearmon.pipeline.analyze import analyze_log

    for path in paths:
        try:
            digest, size = file_digest(path)
        except OSError as exc:
            yield Ingested(path, error=f"cannot read the log {path}: {exc.strerror or exc}")
            continue
        owner = store.find_log(digest)
        if owner is not None:
            yield Ingested(path, IngestResult("duplicate", owner))
            continue
        gone = store.find_removed(digest)
        if gone is not None:  # refused before its analysis (Store.ingest refuses it too)
            yield Ingested(path, IngestResult("removed", gone[0], notes=(f"removed at {gone[1]}",)))
            continue
        try:
            analysis = analyze_log(path, frame, cache=cache, progress=progress, columns=columns)
        except GearmonError as exc:
            yield Ingested(path, error=str(exc))
            continue
        if progress is not None:
            progress("storing")
        yield Ingested(path, store.ingest(analysis, tail=tail, aircraft=aircraft, digest=digest, size=size))


def _distributed() -> ModuleType:
    """:mod:`gearmon.fleet.distributed`, or a :class:`ClusterError` when Dask is not installed."""
    try:
        from gearmon.fleet import distributed
    except ImportError as exc:
        raise ClusterError(f"distributed analysis needs Dask ({exc}): pip install 'gearmon[scale]'") from None
    return distributed


def check_cluster(workers: int | None, scheduler: str | None) -> None:
    """Refuse a distributed ingest without Dask, or with an impossible choice of cluster, before any work.

    Parameters
    ----------
    workers : int or None
        Worker processes of a local cluster. [-]
    scheduler : str or None
        Address of a running cluster's scheduler. [-]
    """
    _distributed().check_options(workers, scheduler)


def ingest_on_cluster(
    store: Store,
    paths: Sequence[str],
    frame: Airframe,
    *,
    tail: str,
    aircraft: str,
    workers: int | None = None,
    scheduler: str | None = None,
    timeout: float = 10.0,
    use_cache: bool = True,
    send_bytes: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> Iterator[Ingested]:
    """Analyse logs on a Dask cluster and store them here, in input order.

    Parameters
    ----------
    store : Store
        From :func:`open_tail`.
    paths : sequence of str
        The logs. [-]
    frame : Airframe
        The tail's airframe (sent to the workers).
    tail, aircraft : str
        The tail number and its type, as :func:`open_tail` settled them. [-]
    workers, scheduler : int or str, optional
        A local cluster of ``workers`` processes, or the running one at ``scheduler`` (:func:`check_cluster`).
    timeout : float
        Wait this long for the scheduler and a worker. [s]
    use_cache : bool
        The workers use their calibration caches. [-]
    send_bytes : bool
        Send each log's bytes with its task (workers without the logs' filesystem). [-]
    progress : callable, optional
        ``progress(index, count)`` once the log at ``index`` is back, ``count`` logs so far. [-]

    Yields
    ------
    Ingested
        One per log, in input order; the cluster is shut down once the last is yielded.
    """
    from gearmon.fleet.store import IngestResult

    distributed = _distributed()
    with distributed.cluster_client(workers=workers, scheduler=scheduler, timeout=timeout) as client:
        outcomes = distributed.analyse_logs(
            client, paths, frame, known=store.find_log, use_cache=use_cache, send_bytes=send_bytes, progress=progress
        )
        for outcome in outcomes:
            if outcome.error is not None:
                yield Ingested(outcome.path, error=outcome.error)
            elif outcome.analysis is None:
                yield Ingested(outcome.path, IngestResult("duplicate", str(outcome.duplicate_of)))
            else:
                assert outcome.digest is not None
                result = store.ingest(outcome.analysis, tail=tail, aircraft=aircraft, digest=outcome.digest, size=outcome.size)
                yield Ingested(outcome.path, result)
