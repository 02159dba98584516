"""The fleet store: airframes (tail numbers), their logs, landings and per-strut assessments.

One database: a SQLite file, by default ``$GEARMON_DB``, else ``$XDG_DATA_HOME/gearmon/fleet.db``,
else ``~/.local/share/gearmon/fleet.db`` (``%LOCALAPPDATA%\\gearmon\\fleet.db`` on Windows), or a
PostgreSQL database when ``$GEARMON_DB`` or the CLI's ``--db`` is a ``postgresql://`` URL
(:func:`database`). The queries are written once, for both backends: here (ingest, status,
history), in :mod:`gearmon.fleet.tracks` (the tracked health), :mod:`gearmon.fleet.maintenance`
(ack, service, remove) and :mod:`gearmon.fleet.copy` (``gearmon db copy``); the schema and its
migrations are :mod:`gearmon.fleet.schema`; what differs between the two backends (placeholders,
ids, types, schema version, locking, errors) is in :mod:`gearmon.fleet.backends`. Layout and the
migration rules are in ``docs/fleet.md``.

* The schema is versioned (SQLite: ``PRAGMA user_version``; PostgreSQL: the ``gearmon_schema``
  table); :data:`MIGRATIONS` holds the numbered forward steps, all pending ones run in one write
  transaction that also sets the version, so a database is always at one version (an interrupted
  open leaves the old one) and two processes never both migrate it.
* On PostgreSQL many ingests may run at once: each log's transaction takes an advisory lock on its
  SHA-256, then one on its tail, before it reads anything (:meth:`Store._lock`).
* Foreign keys are on; WAL journal and a busy timeout (:data:`BUSY_TIMEOUT`) let two ingests run
  at once: analysis happens outside any transaction, and each log is then written in one
  transaction that first re-checks its SHA-256, so a log ingested twice, even concurrently, is
  stored once.
* The tracked health (``tracks``) is derived data: :meth:`Store.rebuild` recomputes it from the stored
  assessments, and ingest does so whenever landings arrive out of order.

Landing order: by the touchdown's UTC when the log carries it, else by the ingest time plus the
touchdown's time in the log (a log without UTC is taken as flown just before it was ingested); ties
by ingest order.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from gearmon.core.errors import StoreError
from gearmon.core.jsonable import clean
from gearmon.fleet import backends as bk
from gearmon.fleet import duplicates as dup
from gearmon.fleet import maintenance as mt
from gearmon.fleet import tracking as hl
from gearmon.fleet import tracks as tk
from gearmon.fleet.backends import APPLICATION_ID, BUSY_TIMEOUT, GEARMON_TABLES, Connection  # noqa: F401  # re-exported
from gearmon.fleet.location import database, default_path, file_digest
from gearmon.fleet.results import AirframeStatus, IngestResult
from gearmon.fleet.rows import num, unix, utc_now
from gearmon.fleet.schema import MIGRATIONS, SCHEMA_VERSION, TABLES  # TABLES re-exported
from gearmon.fleet.tails import normalize_tail

if TYPE_CHECKING:  # gearmon.pipeline.analyze imports scipy.signal (about 0.8 s), which `gearmon status` never needs
    from gearmon.pipeline.analyze import LogAnalysis


_F = TypeVar("_F", bound=Callable[..., Any])


def _guarded(method: _F) -> _F:
    """A :class:`Store` method whose database errors (a damaged page, a lost file or server) become one :class:`StoreError`."""

    @functools.wraps(method)
    def wrapper(self: Store, *args: Any, **kwargs: Any) -> Any:
        try:
            return method(self, *args, **kwargs)
        except self.dialect.errors() as exc:
            raise self.dialect.store_error(self.path, exc, "cannot read") from exc

    return wrapper  # type: ignore[return-value]


class Store:
    """An open fleet database (use :func:`open_store`).

    Attributes
    ----------
    path : pathlib.Path or str
        The database file, or a PostgreSQL database's URL (password masked).
    db : sqlite3.Connection or gearmon.fleet.backends.PgConnection
        The connection, in autocommit mode; writes go through :meth:`transaction`. Both take
        sqlite3's calls (``execute`` with ``?`` placeholders, ``executemany``).
    dialect : gearmon.fleet.backends.Dialect
        What differs between the backends (:data:`gearmon.fleet.backends.SQLITE` or ``POSTGRES``).
    """

    def __init__(self, path: Path | str, db: Connection) -> None:
        self.path = path
        self.db = db
        self.dialect = bk.dialect_of(db)

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the connection."""
        self.db.close()

    @contextmanager
    def reading(self) -> Iterator[Connection]:
        """The connection, for reads outside the store's methods; database errors become one :class:`StoreError`."""
        try:
            yield self.db
        except self.dialect.errors() as exc:
            raise self.dialect.store_error(self.path, exc, "cannot read") from exc

    @contextmanager
    def transaction(self) -> Iterator[Connection]:
        """``BEGIN IMMEDIATE`` (SQLite) or ``BEGIN`` (PostgreSQL) ... ``COMMIT``; rolled back on any exception."""
        errors = self.dialect.errors()
        try:
            self.dialect.begin(self.db)
        except errors as exc:
            raise self.dialect.store_error(self.path, exc, "cannot write") from exc
        try:
            with self.dialect.batch(self.db):
                yield self.db
        except BaseException as exc:
            try:
                if self.db.in_transaction:
                    self.db.execute("ROLLBACK")
            except errors:
                pass  # the connection is gone: the server rolls the transaction back itself
            if isinstance(exc, errors):
                raise self.dialect.store_error(self.path, exc, "cannot write") from exc
            raise
        try:
            self.db.execute("COMMIT")
        except errors as exc:
            raise self.dialect.store_error(self.path, exc, "cannot write") from exc

    def _lock(self, scope: str, key: str) -> None:
        """Serialise this transaction with other writers of the same log (``log``) or airframe (``tail``).

        SQLite: nothing to do (``BEGIN IMMEDIATE`` already admits one writer per file); PostgreSQL: an
        advisory lock held until the transaction ends (:meth:`gearmon.fleet.backends.Dialect.lock`).
        """
        self.dialect.lock(self.db, scope, key)

    # ------------------------------------------------------------------ reading

    @_guarded
    def tails(self) -> list[str]:
        """Every tail number in the store, sorted."""
        return [t for (t,) in self.db.execute("SELECT tail FROM airframes ORDER BY tail")]

    def _airframe(self, tail: str) -> tuple[int, str, float]:
        tail = normalize_tail(tail)
        row = self.db.execute("SELECT id, aircraft, service_health FROM airframes WHERE tail = ?", (tail,)).fetchone()
        if row is None:
            known = self.tails()
            listed = ", ".join(known[:10]) + (" ..." if len(known) > 10 else "") if known else "none yet"
            raise StoreError(f"unknown tail {tail!r} in {self.path} (tails stored: {listed})")
        return int(row[0]), str(row[1]), float(row[2])

    @_guarded
    def aircraft_of(self, tail: str) -> str | None:
        """The aircraft type stored for a tail, or None when the tail is new."""
        row = self.db.execute("SELECT aircraft FROM airframes WHERE tail = ?", (normalize_tail(tail),)).fetchone()
        return None if row is None else str(row[0])

    @_guarded
    def log_paths(self) -> list[str]:
        """The recorded path of every stored log (what a report must not overwrite)."""
        return [p for (p,) in self.db.execute("SELECT path FROM logs")]

    @_guarded
    def find_log(self, digest: str) -> str | None:
        """The tail a log (by SHA-256 hex) was ingested for, or None."""
        row = self.db.execute(
            "SELECT a.tail FROM logs JOIN airframes a ON a.id = logs.airframe_id WHERE logs.sha256 = ?", (digest,)
        ).fetchone()
        return None if row is None else str(row[0])

    @_guarded
    def find_removed(self, digest: str) -> tuple[str, str] | None:
        """(tail, UTC of the removal) of a log (by SHA-256 hex) taken out by ``gearmon remove`` and not restored, or None."""
        row = self.db.execute(mt.REMOVED_SQL, (digest,)).fetchone()
        return None if row is None else (str(row[0]), str(row[1]))

    @_guarded
    def status(self, tail: str) -> AirframeStatus:
        """One airframe's status (raises :class:`StoreError` for an unknown tail)."""
        return self._status(normalize_tail(tail), *self._airframe(tail))

    @_guarded
    def fleet(self) -> list[AirframeStatus]:
        """Every airframe's status, worst first."""
        rows = self.db.execute("SELECT tail, id, aircraft, service_health FROM airframes").fetchall()
        return sorted((self._status(*row) for row in rows), key=AirframeStatus.sort_key)

    def _status(self, tail: str, airframe_id: int, aircraft: str, threshold: float) -> AirframeStatus:
        db = self.db
        logs = db.execute("SELECT COUNT(*) FROM logs WHERE airframe_id = ?", (airframe_id,)).fetchone()[0]
        count, first, last = db.execute(
            "SELECT COUNT(*), MIN(order_utc), MAX(order_utc) FROM landings WHERE airframe_id = ?", (airframe_id,)
        ).fetchone()
        states = tk.current_states(db, airframe_id)
        struts = [hl.summarize(name, state, threshold) for name, state in sorted(states.items())]
        ack = db.execute("SELECT MAX(landing_upto), MAX(utc) FROM inspections WHERE airframe_id = ?", (airframe_id,)).fetchone()
        inspect = [
            {"landing_id": i, "utc": utc, "log": path, "reasons": json.loads(detail).get("hard_landing_reasons", [])}
            for i, utc, path, detail in db.execute(
                "SELECT l.id, l.order_utc, g.path, l.detail FROM landings l JOIN logs g ON g.id = l.log_id "
                "WHERE l.airframe_id = ? AND l.hard_landing <> 0 AND l.id > ? ORDER BY l.order_utc, l.id",
                (airframe_id, ack[0] or 0),
            )
        ]
        baselines = tk.baselines(db, airframe_id)[1]
        return AirframeStatus(tail, aircraft, threshold, logs, count, first, last, struts, inspect, ack[1], baselines)

    @_guarded
    def history(self, tail: str, strut: str | None = None) -> dict[str, Any]:
        """Every landing of an airframe in order with each strut's assessment and tracked state.

        Raises
        ------
        StoreError
            For an unknown tail or a strut the airframe's landings do not have.
        """
        airframe_id, aircraft, threshold = self._airframe(tail)
        tail = normalize_tail(tail)
        names = [
            n
            for (n,) in self.db.execute(
                "SELECT DISTINCT a.strut FROM assessments a JOIN landings l ON l.id = a.landing_id WHERE l.airframe_id = ? "
                "ORDER BY a.strut",
                (airframe_id,),
            )
        ]
        if strut is not None and strut not in names:
            raise StoreError(f"{tail} has no strut {strut!r} in {self.path} (struts: {', '.join(names) or 'none yet'})")
        landings: dict[int, dict[str, Any]] = {}
        relative, baselines = tk.baselines(self.db, airframe_id)
        for row in self.db.execute(
            "SELECT l.id, l.order_utc, l.touchdown_utc, l.touchdown_time_s, g.path, l.sink_rate, l.peak_load_factor, "
            "l.hard_landing, l.detail, a.strut, a.verdict, a.damping_index, a.zeta2, a.zeta2_sigma, a.health, "
            "a.health_sigma, t.health, t.p_hh, t.drift, t.p_dd, a.method, a.paper_zeta2, a.paper_zeta2_sigma, "
            "a.stiffness_ratio, a.stiffness_ratio_sigma, a.fit_quality, t.nis, t.jump, g.sha256, a.id "
            "FROM landings l JOIN logs g ON g.id = l.log_id LEFT JOIN assessments a ON a.landing_id = l.id "
            "LEFT JOIN tracks t ON t.assessment_id = a.id WHERE l.airframe_id = ? ORDER BY l.order_utc, l.id, a.strut",
            (airframe_id,),
        ):
            (lid, order, utc, t, path, sink, peak, hard, detail, name, verdict, index, z, zs, h, hs, th, thh, td, tdd) = row[:20]
            method, pz, pzs, k, ks, quality, nis, jump, sha, assessment_id = row[20:]
            reference = "baseline" if assessment_id in relative else "nominal"
            if reference == "baseline":
                h, hs = relative[assessment_id]
            entry = landings.get(lid)
            if entry is None:
                extra = json.loads(detail)
                entry = landings[lid] = {
                    "landing_id": lid,
                    "order_utc": order,
                    "touchdown_utc": utc,
                    "touchdown_time": t,
                    "log": path,
                    "log_sha256": sha,
                    "sink_rate": sink,
                    "peak_load_factor": peak,
                    "hard_landing": bool(hard),
                    "hard_landing_reasons": extra.get("hard_landing_reasons", []),
                    "hard_landing_verdict": extra.get("hard_landing_verdict"),
                    "struts": {},
                }
            if name is not None and (strut is None or name == strut):
                entry["struts"][name] = {
                    "verdict": verdict,
                    "damping_index": index,
                    "zeta2": z,
                    "zeta2_sigma": zs,
                    "health": h,
                    "health_sigma": hs,
                    "health_reference": reference,
                    "method": method,
                    "paper_zeta2": pz,
                    "paper_zeta2_sigma": pzs,
                    "stiffness_ratio": k,
                    "stiffness_ratio_sigma": ks,
                    "fit_quality": quality,
                    "tracked_health": th,
                    "tracked_health_sigma": math.sqrt(thh) if thh is not None else None,
                    "drift_per_100": 100.0 * td if td is not None else None,
                    "drift_per_100_sigma": 100.0 * math.sqrt(tdd) if tdd is not None else None,
                    "innovation_sigmas": math.sqrt(nis) if nis is not None else None,
                    "jump": bool(jump),
                }
        doc = {"tail": tail, "aircraft": aircraft, "service_health": threshold, "struts": names}
        if baselines:
            doc["baselines"] = {n: b.to_dict() for n, b in sorted(baselines.items()) if strut is None or n == strut}
        return clean(doc | {"landings": list(landings.values())} | self._audit(airframe_id))

    def _audit(self, airframe_id: int) -> dict[str, list[dict[str, Any]]]:
        """The airframe's maintenance actions and removed logs, in order."""
        maintenance = [
            {"id": i, "strut": n, "kind": k, "utc": u, "order_utc": o, "health": h, "note": note, "recorded_utc": r}
            for i, n, k, u, o, h, note, r in self.db.execute(
                "SELECT id, strut, kind, utc, order_utc, health, note, recorded_utc FROM maintenance WHERE airframe_id = ? "
                "ORDER BY order_utc, id",
                (airframe_id,),
            )
        ]
        removals = [
            {"id": i, "utc": u, "sha256": sha, "path": path, "landings": n, "note": note, "restored_utc": back}
            for i, u, sha, path, n, note, back in self.db.execute(
                "SELECT id, utc, sha256, path, landings, note, restored_utc FROM removals WHERE airframe_id = ? ORDER BY id",
                (airframe_id,),
            )
        ]
        return {"maintenance": maintenance, "removals": removals}

    # ------------------------------------------------------------------ writing

    @_guarded
    def check_writable(self) -> None:
        """Raise :class:`StoreError` now if the database cannot be written (before any slow analysis)."""
        with self.transaction():
            pass

    @_guarded
    def ingest(
        self, analysis: LogAnalysis, *, tail: str, aircraft: str, digest: str, size: int, source: str | None = None
    ) -> IngestResult:
        """Store one analysed log and advance the airframe's health tracks, in one transaction.

        Parameters
        ----------
        analysis : LogAnalysis
            The log analysed with the airframe (``analysis.airframe`` must be set).
        tail : str
            Tail number; created on its first log with ``aircraft`` as its type.
        aircraft : str
            Aircraft type (the name or folder given to ``--aircraft``); must match a stored tail's.
        digest : str
            SHA-256 (hex) of the log's bytes: the log's identity.
        size : int
            Size of the log. [bytes]
        source : str, optional
            What to record as the log's path (default ``analysis.path``).

        Returns
        -------
        IngestResult
            ``duplicate`` (nothing written) when a log with this digest is already stored.
        """
        frame = analysis.airframe
        if frame is None:
            raise StoreError(f"{analysis.path}: analysed without an airframe; the store needs per-strut assessments")
        tail = normalize_tail(tail)
        landings = analysis.landings
        with self.transaction() as db:
            # concurrent ingests (PostgreSQL): one at a time per log, then per tail (always in this order)
            self._lock("log", digest)
            self._lock("tail", tail)
            stored = db.execute(
                "SELECT logs.id, a.tail FROM logs JOIN airframes a ON a.id = logs.airframe_id WHERE logs.sha256 = ?", (digest,)
            )
            found = db.execute("SELECT id, aircraft FROM airframes WHERE tail = ?", (tail,))  # one round trip with the above
            removed = db.execute(mt.REMOVED_SQL, (digest,))
            span = dup.window(landings)  # the stored landings a new one may be (read in the same round trip)
            near = db.execute(dup.NEAR_SQL, (tail, *span)) if span is not None else None
            row = stored.fetchone()
            if row is not None:
                return IngestResult("duplicate", str(row[1]), log_id=int(row[0]))
            gone = removed.fetchone()
            if gone is not None:  # `gearmon remove` is remembered until `gearmon restore`
                return IngestResult("removed", str(gone[0]), notes=(f"removed at {gone[1]}",))
            airframe_id = self._ingest_airframe(db, found.fetchone(), tail, aircraft, frame.service_health)
            now = utc_now()
            same = dup.resolve(db, near.fetchall() if near is not None else [], landings)
            log_id = self._insert_log(db, analysis, airframe_id, digest, size, source, now, same.skipped)
            orders = [self._insert_landing(db, landing, digest, airframe_id, frame, now, notes) for landing, notes in same.keep]
            if same.replaced:
                tk.rebuild(db, airframe_id)
            elif orders:
                tk.update_tracks(db, airframe_id, orders, relative=not all(s.damper_known for s in frame.struts))
            stored_id = log_id()
        hard = sum(1 for landing, _ in same.keep if landing.hard_landing)
        notes = tuple(same.skipped) + tuple(n for _, notes in same.keep for n in notes)
        return IngestResult("new", tail, len(same.keep), hard, stored_id, notes=notes)

    def _ingest_airframe(self, db: Connection, found: Any, tail: str, aircraft: str, service_health: float) -> int:
        """The airframe's id (created on its first log); its service threshold updated to the file's. [-]"""
        if found is None:
            return self.dialect.insert_id(
                db,
                "INSERT INTO airframes (tail, aircraft, service_health, created_utc) VALUES (?, ?, ?, ?)",
                (tail, aircraft, service_health, utc_now()),
            )
        if found[1] != aircraft:
            raise StoreError(f"tail {tail} is a {found[1]} in {self.path}, not a {aircraft}")
        db.execute("UPDATE airframes SET service_health = ? WHERE id = ?", (service_health, int(found[0])))
        return int(found[0])

    def _insert_log(
        self,
        db: Connection,
        analysis: LogAnalysis,
        airframe_id: int,
        digest: str,
        size: int,
        source: str | None,
        now: str,
        notes: list[str],
    ) -> Callable[[], int]:
        """Queue the log's row, ``notes`` added to its warnings; the returned function gives its id."""
        log = analysis.log
        return self.dialect.insert_later(
            db,
            "INSERT INTO logs (airframe_id, sha256, path, size_bytes, format, duration_s, bad_packets, segments, "
            "warnings, ingested_utc) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            (
                airframe_id,
                digest,
                source or str(Path(analysis.path).resolve()),
                size,
                log.format,
                num(log.duration),
                log.bad_packets,
                log.segments,
                json.dumps([*analysis.warnings, *notes]),
                now,
            ),
        )

    def _insert_landing(
        self, db: Connection, landing: Any, digest: str, airframe_id: int, frame: Any, now: str, notes: list[str]
    ) -> float:
        """Store one landing of the log ``digest`` and its struts' assessments; return its order key. [s]

        The order key is the touchdown's UTC, else the ingest time plus its time in the log. The log's
        id comes from the database (no round trip for it on PostgreSQL).
        """
        doc = landing.to_dict()
        doc["notes"] = [*doc.get("notes", []), *notes]
        struts = doc.pop("struts")
        utc = num(landing.touchdown_utc)
        order = utc if utc is not None else unix(now) + landing.touchdown.time
        landing_id = self.dialect.insert_id(
            db,
            "INSERT INTO landings (log_id, airframe_id, touchdown_time_s, touchdown_utc, sink_rate, peak_load_factor, "
            "hard_landing, detail, order_utc) VALUES ((SELECT id FROM logs WHERE sha256 = ?), ?, ?, ?, ?, ?, ?, ?, ?)",
            (
                digest,
                airframe_id,
                landing.touchdown.time,
                utc,
                num(landing.sink_rate),
                num(landing.peak_load_factor),
                int(landing.hard_landing),
                json.dumps(doc),
                order,
            ),
        )
        db.executemany(
            "INSERT INTO assessments (landing_id, strut, verdict, damping_index, zeta2, zeta2_sigma, health, "
            "health_sigma, detail, method, paper_zeta2, paper_zeta2_sigma, stiffness_ratio, stiffness_ratio_sigma, "
            "fit_quality) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, 'identification', ?, ?, ?, ?, ?)",
            [tk.assessment_row(landing_id, s, frame) for s in struts],
        )
        return order

    @_guarded
    def ack(self, tail: str, note: str | None = None) -> int:
        """Record an inspection of the airframe; the hard landings it acknowledged (:func:`.maintenance.ack`). [-]"""
        return mt.ack(self, tail, note)

    @_guarded
    def service(
        self, tail: str, strut: str, *, health: float = 1.0, note: str | None = None, utc: float | None = None
    ) -> dict[str, Any]:
        """Record a maintenance action: the strut's track restarts from ``health`` [-] at ``utc`` [s].

        See :func:`gearmon.fleet.maintenance.service`.
        """
        return mt.service(self, tail, strut, health=health, note=note, utc=utc)

    @_guarded
    def remove(self, tail: str, log: str, note: str | None = None) -> dict[str, Any]:
        """Take a log out of an airframe's history, audited (:func:`.maintenance.remove`)."""
        return mt.remove(self, tail, log, note)

    @_guarded
    def restore(self, tail: str, log: str, note: str | None = None) -> dict[str, Any]:
        """Lift a removal: the log may be ingested again (:func:`.maintenance.restore`)."""
        return mt.restore(self, tail, log, note)

    @_guarded
    def rebuild(self, tail: str | None = None) -> None:
        """Recompute the tracked health of one airframe (or all) from the stored assessments."""
        tails = [normalize_tail(tail)] if tail is not None else self.tails()
        ids = [self._airframe(t)[0] for t in tails]
        with self.transaction() as db:
            for name, airframe_id in zip(tails, ids, strict=True):
                self._lock("tail", name)  # in tail order, as every writer holding several would
                tk.rebuild(db, airframe_id)


# ============================================================================================
# opening


def _migrate(store: Store) -> None:
    db, dialect = store.db, store.dialect
    version = dialect.schema_version(db)
    if version > SCHEMA_VERSION:
        raise StoreError(
            f"{store.path} has schema version {version}, newer than this gearmon's {SCHEMA_VERSION}; upgrade gearmon"
        )
    if version < SCHEMA_VERSION:
        # every pending step in one transaction: an interrupted open (Ctrl-C, a kill) leaves the
        # database at its old version or the new one, never a new file with half a schema
        with store.transaction():
            store._lock("schema", "gearmon")  # PostgreSQL: one migrating client at a time (SQLite: BEGIN IMMEDIATE)
            # another process may have migrated while this one waited for the lock
            version = dialect.schema_version(db)
            while version < SCHEMA_VERSION:
                MIGRATIONS[version](db)
                version += 1
                dialect.set_schema_version(db, version)


def open_store(path: str | Path | None = None, *, create: bool = True) -> Store:
    """Open (with ``create``, create) the fleet database and migrate it to :data:`SCHEMA_VERSION`.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        The database: a file (SQLite) or a ``postgresql://`` URL (PostgreSQL, psycopg 3; the
        database must exist, empty or gearmon's); default :func:`database` (``$GEARMON_DB``, else
        :func:`default_path`).
    create : bool
        Create the file (and its folder) when missing, or the schema in an empty PostgreSQL
        database; without, a missing file or an empty database is an error.

    Raises
    ------
    StoreError
        The file is not SQLite, is another program's SQLite database (left untouched), is from a
        newer gearmon, cannot be created, or (``create=False``) does not exist or is empty; or it
        needs migrating and cannot be written; or it is damaged (the message names ``sqlite3 .recover``).
        The URL is malformed, the server cannot be reached, the password is wrong, the database
        does not exist or holds another program's tables (left untouched), or psycopg is missing.
    """
    location = database(path)
    if isinstance(location, str):
        pg = bk.POSTGRES.connect(location, create)
        store = Store(pg.location, pg)
    else:
        store = Store(location, bk.SQLITE.connect(location, create, SCHEMA_VERSION))
    try:
        _migrate(store)
    except store.dialect.errors() as exc:
        store.close()
        raise store.dialect.store_error(store.path, exc, "cannot open") from exc
    except BaseException:
        store.close()
        raise
    return store


__all__ = [
    "APPLICATION_ID",
    "BUSY_TIMEOUT",
    "MIGRATIONS",
    "SCHEMA_VERSION",
    "TABLES",
    "AirframeStatus",
    "IngestResult",
    "Store",
    "database",
    "default_path",
    "file_digest",
    "open_store",
]
