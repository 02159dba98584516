"""The fleet store: airframes (tail numbers), their logs, landings and per-strut assessments.

One database: a SQLite file, by default ``$GEARMON_DB``, else ``$XDG_DATA_HOME/gearmon/fleet.db``,
else ``~/.local/share/gearmon/fleet.db`` (``%LOCALAPPDATA%\\gearmon\\fleet.db`` on Windows), or a
PostgreSQL database when ``$GEARMON_DB`` or the CLI's ``--db`` is a ``postgresql://`` URL
(:func:`database`). The schema and every query are written once, here; what differs between the
two backends (placeholders, ids, types, schema version, locking, errors) is in
:mod:`gearmon.fleet.backends`. Layout and the migration rules are in ``docs/fleet.md``.

* The schema is versioned (SQLite: ``PRAGMA user_version``; PostgreSQL: the ``gearmon_schema``
  table); :data:`MIGRATIONS` holds the numbered forward steps, each run in its own write
  transaction that also sets the version, so a database is always at one version and two
  processes never both migrate it.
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

import datetime as dt
import functools
import hashlib
import json
import math
import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from gearmon.core.errors import StoreError
from gearmon.core.jsonable import clean
from gearmon.fleet import backends as bk
from gearmon.fleet import baseline as bl
from gearmon.fleet import tracking as hl
from gearmon.fleet.backends import APPLICATION_ID, BUSY_TIMEOUT, GEARMON_TABLES, Connection  # noqa: F401  # re-exported

if TYPE_CHECKING:  # gearmon.pipeline.analyze imports scipy.signal (about 0.8 s), which `gearmon status` never needs
    from gearmon.pipeline.analyze import LogAnalysis

#: The tables of the schema, parents before children (``gearmon db copy`` copies them in this order).
TABLES = ("airframes", "logs", "landings", "assessments", "tracks", "inspections", "maintenance", "removals")


def default_path() -> Path:
    """The fleet database of this user (see the module notes)."""
    explicit = os.environ.get("GEARMON_DB")
    if explicit:
        return Path(explicit).expanduser()
    if os.name == "nt" and os.environ.get("LOCALAPPDATA"):
        return Path(os.environ["LOCALAPPDATA"]) / "gearmon" / "fleet.db"
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "gearmon" / "fleet.db"


def database(location: str | Path | None = None) -> str | Path:
    """The fleet database a ``--db`` value names: a ``postgresql://`` URL as given, else a file path.

    Parameters
    ----------
    location : str or pathlib.Path, optional
        ``--db``'s value; None: ``$GEARMON_DB`` (a URL or a path), else :func:`default_path`.
    """
    if location is None:
        explicit = os.environ.get("GEARMON_DB", "")
        return explicit.strip() if bk.is_url(explicit) else default_path()
    if bk.is_url(location):
        return str(location).strip()
    return Path(location)


def file_digest(path: str | Path) -> tuple[str, int]:
    """SHA-256 (hex) and size of a file's bytes. [-, bytes]"""
    h = hashlib.sha256()
    size = 0
    with open(path, "rb") as f:
        while chunk := f.read(1 << 20):
            h.update(chunk)
            size += len(chunk)
    return h.hexdigest(), size


def _utc_now() -> str:
    return dt.datetime.now(dt.UTC).isoformat(timespec="milliseconds")


def _unix(iso: str) -> float:
    return dt.datetime.fromisoformat(iso).timestamp()


def _num(value: Any) -> float | None:
    """A finite float, or None (SQL NULL)."""
    if value is None:
        return None
    v = float(value)
    return v if math.isfinite(v) else None


# ============================================================================================
# schema


def _script(db: Connection, sql: str) -> None:
    """Run ``;``-separated statements inside the caller's transaction.

    ``sqlite3.Connection.executescript`` would first commit it, which a migration must not do. The
    statements are SQLite's; :meth:`gearmon.fleet.backends.Dialect.ddl` gives them in the database's dialect.
    """
    dialect = bk.dialect_of(db)
    for statement in sql.split(";"):
        translated = dialect.ddl(statement) if statement.strip() else None
        if translated:
            db.execute(translated)


def _migration_1(db: Connection) -> None:
    """Version 1: airframes, logs, landings, per-strut assessments."""
    _script(
        db,
        """
        CREATE TABLE airframes (
            id INTEGER PRIMARY KEY,
            tail TEXT NOT NULL UNIQUE,
            aircraft TEXT NOT NULL,
            service_health REAL NOT NULL,
            created_utc TEXT NOT NULL
        );
        CREATE TABLE logs (
            id INTEGER PRIMARY KEY,
            airframe_id INTEGER NOT NULL REFERENCES airframes(id),
            sha256 TEXT NOT NULL UNIQUE,
            path TEXT NOT NULL,
            size_bytes INTEGER NOT NULL,
            format TEXT NOT NULL,
            duration_s REAL,
            bad_packets INTEGER NOT NULL,
            segments INTEGER NOT NULL,
            warnings TEXT NOT NULL,
            ingested_utc TEXT NOT NULL
        );
        CREATE TABLE landings (
            id INTEGER PRIMARY KEY,
            log_id INTEGER NOT NULL REFERENCES logs(id) ON DELETE CASCADE,
            airframe_id INTEGER NOT NULL REFERENCES airframes(id),
            touchdown_time_s REAL NOT NULL,
            touchdown_utc REAL,
            sink_rate REAL,
            peak_load_factor REAL,
            hard_landing INTEGER NOT NULL,
            detail TEXT NOT NULL
        );
        CREATE INDEX landings_log ON landings(log_id);
        CREATE TABLE assessments (
            id INTEGER PRIMARY KEY,
            landing_id INTEGER NOT NULL REFERENCES landings(id) ON DELETE CASCADE,
            strut TEXT NOT NULL,
            verdict TEXT NOT NULL,
            damping_index REAL,
            zeta2 REAL,
            zeta2_sigma REAL,
            health REAL,
            health_sigma REAL,
            detail TEXT NOT NULL,
            UNIQUE (landing_id, strut)
        );
        """,
    )


def _migration_2(db: Connection) -> None:
    """Version 2: landing order, tracked health per assessment, inspections (``gearmon ack``)."""
    _script(
        db,
        """
        ALTER TABLE landings ADD COLUMN order_utc REAL;
        CREATE TABLE tracks (
            assessment_id INTEGER PRIMARY KEY REFERENCES assessments(id) ON DELETE CASCADE,
            health REAL NOT NULL,
            drift REAL NOT NULL,
            p_hh REAL NOT NULL,
            p_hd REAL NOT NULL,
            p_dd REAL NOT NULL,
            landings INTEGER NOT NULL,
            assessed INTEGER NOT NULL
        );
        CREATE TABLE inspections (
            id INTEGER PRIMARY KEY,
            airframe_id INTEGER NOT NULL REFERENCES airframes(id),
            utc TEXT NOT NULL,
            landing_upto INTEGER NOT NULL,
            note TEXT
        );
        """,
    )
    rows = db.execute(
        "SELECT landings.id, landings.touchdown_utc, landings.touchdown_time_s, logs.ingested_utc "
        "FROM landings JOIN logs ON logs.id = landings.log_id"
    ).fetchall()
    db.executemany(
        "UPDATE landings SET order_utc = ? WHERE id = ?",
        [(utc if utc is not None else _unix(ingested) + t, i) for i, utc, t, ingested in rows],
    )
    db.execute("CREATE INDEX landings_order ON landings(airframe_id, order_utc, id)")
    for (airframe_id,) in db.execute("SELECT id FROM airframes").fetchall():
        _rebuild(db, airframe_id)


def _migration_3(db: Connection) -> None:
    """Version 3: the identified strut beside the paper's index.

    ``zeta2`` and ``health`` now hold the physical identification (``gearmon.core.identify``); the
    paper's reading gets columns of its own. Rows stored before hold only the paper's reading,
    whose health inverted the rising branch of ``Id`` alone (a worn damper could read healthy):
    their ``zeta2`` and ``health`` move to ``paper_zeta2`` and ``paper_health`` (nothing is
    dropped; ``detail`` keeps the original JSON), ``method`` says ``index``, and the tracks are
    rebuilt from identified readings only.
    """
    _script(
        db,
        """
        ALTER TABLE assessments ADD COLUMN method TEXT NOT NULL DEFAULT 'index';
        ALTER TABLE assessments ADD COLUMN paper_zeta2 REAL;
        ALTER TABLE assessments ADD COLUMN paper_zeta2_sigma REAL;
        ALTER TABLE assessments ADD COLUMN paper_health REAL;
        ALTER TABLE assessments ADD COLUMN paper_health_sigma REAL;
        ALTER TABLE assessments ADD COLUMN stiffness_ratio REAL;
        ALTER TABLE assessments ADD COLUMN stiffness_ratio_sigma REAL;
        ALTER TABLE assessments ADD COLUMN fit_quality REAL;
        UPDATE assessments SET paper_zeta2 = zeta2, paper_zeta2_sigma = zeta2_sigma, paper_health = health,
            paper_health_sigma = health_sigma, zeta2 = NULL, zeta2_sigma = NULL, health = NULL, health_sigma = NULL
        """,
    )
    for (airframe_id,) in db.execute("SELECT id FROM airframes").fetchall():
        _rebuild(db, airframe_id)


def _migration_4(db: Connection) -> None:
    """Version 4: maintenance actions, removed logs, the tracker's innovation checks, gearmon's mark.

    ``maintenance`` holds ``gearmon service`` (a strut's track restarts from it); ``removals``
    audits ``gearmon remove`` (the log's row, landings and assessments as they were, in JSON);
    ``tracks`` gain the normalised innovation squared and the jump flag of each landing and are
    rebuilt with the tracker of this version; ``PRAGMA application_id`` marks the file as gearmon's.
    """
    _script(
        db,
        f"""
        CREATE TABLE maintenance (
            id INTEGER PRIMARY KEY,
            airframe_id INTEGER NOT NULL REFERENCES airframes(id),
            strut TEXT NOT NULL,
            kind TEXT NOT NULL,
            utc TEXT NOT NULL,
            order_utc REAL NOT NULL,
            health REAL NOT NULL,
            note TEXT,
            recorded_utc TEXT NOT NULL
        );
        CREATE INDEX maintenance_order ON maintenance(airframe_id, order_utc, id);
        CREATE TABLE removals (
            id INTEGER PRIMARY KEY,
            airframe_id INTEGER NOT NULL REFERENCES airframes(id),
            utc TEXT NOT NULL,
            sha256 TEXT NOT NULL,
            path TEXT NOT NULL,
            landings INTEGER NOT NULL,
            note TEXT,
            detail TEXT NOT NULL
        );
        ALTER TABLE tracks ADD COLUMN nis REAL;
        ALTER TABLE tracks ADD COLUMN jump INTEGER NOT NULL DEFAULT 0;
        ALTER TABLE tracks ADD COLUMN scale_num REAL NOT NULL DEFAULT {hl.SCALE_PRIOR};
        ALTER TABLE tracks ADD COLUMN scale_den REAL NOT NULL DEFAULT {hl.SCALE_PRIOR};
        PRAGMA application_id = {APPLICATION_ID}
        """,
    )
    for (airframe_id,) in db.execute("SELECT id FROM airframes").fetchall():
        _rebuild(db, airframe_id)


#: Forward migrations; ``MIGRATIONS[n]`` takes a database from version ``n`` to ``n + 1``.
MIGRATIONS: tuple[Callable[[Connection], None], ...] = (_migration_1, _migration_2, _migration_3, _migration_4)
#: The schema version this gearmon writes.
SCHEMA_VERSION = len(MIGRATIONS)


# ============================================================================================
# results


@dataclass(frozen=True)
class IngestResult:
    """What ingesting one log did.

    Attributes
    ----------
    status : str
        ``new`` or ``duplicate``.
    tail : str
        The airframe the log is stored under (for a duplicate: the one it was first ingested for).
    landings : int
        Landings stored (0 for a duplicate). [-]
    hard_landings : int
        Of those, hard landings (the airframe is then INSPECT until ``gearmon ack``). [-]
    log_id : int
        Row id of the log.
    """

    status: str
    tail: str
    landings: int = 0
    hard_landings: int = 0
    log_id: int = 0


@dataclass(frozen=True)
class AirframeStatus:
    """One airframe of the fleet: its struts' health and whether it needs inspection.

    Attributes
    ----------
    tail, aircraft : str
        Tail number and aircraft type (the name or folder given to ``--aircraft``).
    service_health : float
        The airframe's service threshold. [-]
    logs, landings : int
        Stored logs and landings. [-]
    first_utc, last_utc : float or None
        Order time of the first and latest landing (UNIX). [s]
    struts : list of StrutHealth
        Per strut, after the latest landing.
    inspect : list of dict
        Hard landings not yet acknowledged (``landing_id``, ``utc``, ``log``, ``reasons``).
    last_inspection : str or None
        UTC (ISO 8601) of the latest ``gearmon ack``.
    baselines : dict of str to Baseline
        Struts without a nominal damper: the baseline their health is relative to (:mod:`gearmon.fleet.baseline`).
    """

    tail: str
    aircraft: str
    service_health: float
    logs: int
    landings: int
    first_utc: float | None
    last_utc: float | None
    struts: list[hl.StrutHealth] = field(default_factory=list)
    inspect: list[dict[str, Any]] = field(default_factory=list)
    last_inspection: str | None = None
    baselines: dict[str, bl.Baseline] = field(default_factory=dict)

    @property
    def status(self) -> str:
        """INSPECT after an unacknowledged hard landing, else the worst strut's status."""
        if self.inspect:
            return "INSPECT"
        return hl.worst([s.status for s in self.struts])

    def sort_key(self) -> tuple[int, float, float, str]:
        """Worst first: status, then the soonest forecast, then the lowest health."""
        soonest = min((s.forecast.landings for s in self.struts if math.isfinite(s.forecast.landings)), default=math.inf)
        lowest = min((s.state.health for s in self.struts if s.state.assessed), default=math.inf)
        return hl.STATUS_ORDER.index(self.status), soonest, lowest, self.tail

    def actions(self) -> list[str]:
        """What to do, most urgent first."""
        out = []
        for event in self.inspect:
            out.append(f"inspect the gear: hard landing ({'; '.join(event['reasons'])}), then `gearmon ack {self.tail}`")
        ranked = sorted(self.struts, key=lambda s: (hl.STATUS_ORDER.index(s.status), s.forecast.landings))
        out.extend(s.action() for s in ranked if s.status in ("SERVICE", "WATCH") or s.state.jump)
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view (keys in ``docs/fleet.md``)."""
        return clean(
            {
                "tail": self.tail,
                "aircraft": self.aircraft,
                "status": self.status,
                "service_health": self.service_health,
                "logs": self.logs,
                "landings": self.landings,
                "first_utc": self.first_utc,
                "last_utc": self.last_utc,
                "last_inspection": self.last_inspection,
                "inspect": self.inspect,
                "actions": self.actions(),
                "struts": [s.to_dict() for s in self.struts],
                "baselines": {name: b.to_dict() for name, b in sorted(self.baselines.items())},
            }
        )


# ============================================================================================
# tracking (derived rows)


def _track_rows(db: Connection, airframe_id: int, after: tuple[float, int] | None = None) -> list[tuple[Any, ...]]:
    """(landing_id, order_utc, assessment_id, strut, health, health_sigma) in landing order."""
    sql = (
        "SELECT l.id, l.order_utc, a.id, a.strut, a.health, a.health_sigma FROM landings l "
        "JOIN assessments a ON a.landing_id = l.id WHERE l.airframe_id = ?"
    )
    args: list[Any] = [airframe_id]
    if after is not None:
        sql += " AND (l.order_utc > ? OR (l.order_utc = ? AND l.id > ?))"
        args += [after[0], after[0], after[1]]
    return db.execute(sql + " ORDER BY l.order_utc, l.id, a.strut", args).fetchall()


#: How an assessment whose health is relative to the strut's own baseline shows in its ``detail``.
_BASELINE_DETAIL = '%"health_reference": "baseline"%'


def _baseline_readings(db: Connection, airframe_id: int) -> dict[str, list[tuple[int, bl.Reading]]]:
    """Per strut without a nominal damper: (assessment_id, reading) in landing order (empty for none)."""
    out: dict[str, list[tuple[int, bl.Reading]]] = {}
    for assessment_id, strut, order, detail in db.execute(
        "SELECT a.id, a.strut, l.order_utc, a.detail FROM assessments a JOIN landings l ON l.id = a.landing_id "
        "WHERE l.airframe_id = ? AND a.detail LIKE ? ORDER BY l.order_utc, l.id",
        (airframe_id, _BASELINE_DETAIL),
    ):
        d = json.loads(detail)
        reading = bl.Reading(float(order), _num(d.get("a2")), _num(d.get("a2_sigma")), int(d.get("baseline_landings") or 0))
        out.setdefault(str(strut), []).append((int(assessment_id), reading))
    return out


def _baselines(db: Connection, airframe_id: int) -> tuple[dict[int, tuple[float | None, float | None]], dict[str, bl.Baseline]]:
    """Relative health per assessment_id of the airframe's struts without a nominal damper, and each one's baseline.

    Each ``gearmon service`` of such a strut starts its baseline again (:func:`gearmon.fleet.baseline.relative_health`).
    """
    readings = _baseline_readings(db, airframe_id)
    if not readings:
        return {}, {}
    actions = _maintenance(db, airframe_id, None)
    health: dict[int, tuple[float | None, float | None]] = {}
    current: dict[str, bl.Baseline] = {}
    for strut, rows in readings.items():
        values, current[strut] = bl.relative_health([r for _, r in rows], [o for o, n, _ in actions if n == strut])
        health.update(zip((i for i, _ in rows), values, strict=True))
    return health, current


def _with_baselines(db: Connection, airframe_id: int, rows: list[tuple[Any, ...]]) -> list[tuple[Any, ...]]:
    """``_track_rows`` with the health of struts without a nominal damper made relative to their baselines."""
    health, _ = _baselines(db, airframe_id)
    if not health:
        return rows
    return [r[:4] + health[r[2]] if r[2] in health else r for r in rows]


def _maintenance(db: Connection, airframe_id: int, after: float | None) -> list[tuple[float, str, float]]:
    """(order_utc, strut, health) of the airframe's maintenance actions after ``after`` (all for None), in order."""
    if _before_v4(db):
        return []
    sql = "SELECT order_utc, strut, health FROM maintenance WHERE airframe_id = ?"
    args: list[Any] = [airframe_id]
    if after is not None:
        sql += " AND order_utc > ?"
        args.append(after)
    return [(float(o), str(n), float(h)) for o, n, h in db.execute(sql + " ORDER BY order_utc, id", args)]


def _apply(actions: list[tuple[float, str, float]], upto: float, states: dict[str, hl.TrackState]) -> None:
    """Restart the struts of the actions done before ``upto`` (removed from ``actions``). [s]"""
    while actions and actions[0][0] < upto:
        _, strut, health = actions.pop(0)
        states[strut] = hl.restart(states.get(strut, hl.TrackState.prior()), health)


def _write_tracks(
    db: Connection,
    rows: list[tuple[Any, ...]],
    states: dict[str, hl.TrackState],
    actions: list[tuple[float, str, float]],
) -> None:
    out = []
    for _landing, order, assessment_id, strut, health, sigma in rows:
        _apply(actions, float(order), states)
        state = hl.step(states.get(strut, hl.TrackState.prior()), health, sigma)
        states[strut] = state
        out.append(
            (
                assessment_id,
                state.health,
                state.drift,
                state.p_hh,
                state.p_hd,
                state.p_dd,
                state.landings,
                state.assessed,
                _num(state.nis),
                int(state.jump),
                state.scale_num,
                state.scale_den,
            )
        )
    if _before_v4(db):  # a migration to version 2 or 3 on its way to this one: that version's columns
        db.executemany(_upsert_tracks(_TRACK_COLUMNS[:8]), [r[:8] for r in out])
        return
    db.executemany(_upsert_tracks(_TRACK_COLUMNS), out)


_TRACK_COLUMNS = (
    "assessment_id", "health", "drift", "p_hh", "p_hd", "p_dd", "landings", "assessed", "nis", "jump", "scale_num", "scale_den"
)  # fmt: skip


def _upsert_tracks(columns: Sequence[str]) -> str:
    """Insert or replace a landing's tracked state (the upsert both SQLite and PostgreSQL understand)."""
    update = ", ".join(f"{c} = excluded.{c}" for c in columns[1:])
    return (
        f"INSERT INTO tracks ({', '.join(columns)}) VALUES ({', '.join('?' * len(columns))}) "
        f"ON CONFLICT (assessment_id) DO UPDATE SET {update}"
    )


def _before_v4(db: Connection) -> bool:
    """Whether the database is still short of version 4's tables (inside a migration)."""
    return not bk.dialect_of(db).has_table(db, "maintenance")


def _rebuild(db: Connection, airframe_id: int) -> None:
    """Recompute every tracked state of an airframe from its stored assessments."""
    db.execute(
        "DELETE FROM tracks WHERE assessment_id IN (SELECT a.id FROM assessments a JOIN landings l ON l.id = a.landing_id "
        "WHERE l.airframe_id = ?)",
        (airframe_id,),
    )
    _write_tracks(db, _with_baselines(db, airframe_id, _track_rows(db, airframe_id)), {}, _maintenance(db, airframe_id, None))


def _latest_states(db: Connection, airframe_id: int) -> tuple[tuple[float, int] | None, dict[str, hl.TrackState]]:
    """The order key of the airframe's latest tracked landing and each strut's state after it."""
    row = db.execute(
        "SELECT l.id, l.order_utc FROM landings l WHERE l.airframe_id = ? "
        "AND EXISTS (SELECT 1 FROM assessments a JOIN tracks t ON t.assessment_id = a.id WHERE a.landing_id = l.id) "
        "ORDER BY l.order_utc DESC, l.id DESC LIMIT 1",
        (airframe_id,),
    ).fetchone()
    if row is None:
        return None, {}
    states = {
        strut: hl.TrackState(h, d, phh, phd, pdd, n, k, math.nan if nis is None else float(nis), bool(jump), sn, sd)
        for strut, h, d, phh, phd, pdd, n, k, nis, jump, sn, sd in db.execute(
            "SELECT a.strut, t.health, t.drift, t.p_hh, t.p_hd, t.p_dd, t.landings, t.assessed, t.nis, t.jump, "
            "t.scale_num, t.scale_den "
            "FROM assessments a JOIN tracks t ON t.assessment_id = a.id WHERE a.landing_id = ?",
            (row[0],),
        )
    }
    return (row[1], row[0]), states


def _current_states(db: Connection, airframe_id: int) -> dict[str, hl.TrackState]:
    """Each strut's state now: after the latest tracked landing and any maintenance action since."""
    last, states = _latest_states(db, airframe_id)
    if db.execute("SELECT 1 FROM maintenance WHERE airframe_id = ? LIMIT 1", (airframe_id,)).fetchone() is None:
        return states
    if last is None:  # no tracked landing: every action applies to the prior
        states = {}
    _apply(_maintenance(db, airframe_id, None if last is None else last[0]), math.inf, states)
    return states


def _baseline_size(strut: dict[str, Any], frame: Any) -> dict[str, int]:
    """``baseline_landings`` for the ``detail`` of a strut assessed without a nominal damper."""
    return {"baseline_landings": frame.baseline_landings} if strut.get("health_reference") == "baseline" else {}


def _row_dict(db: Connection, sql: str, *args: Any) -> list[dict[str, Any]]:
    """The rows of a query as column -> value dicts."""
    cur = db.execute(sql, args)
    rows = cur.fetchall()  # first: PostgreSQL's pipeline mode gives the description with the rows
    names = [c[0] for c in cur.description]
    return [dict(zip(names, row, strict=True)) for row in rows]


def _update_tracks(db: Connection, airframe_id: int, new_orders: Sequence[float], relative: bool = False) -> None:
    """Continue the airframe's tracks over newly stored landings, or rebuild them if any is out of order
    or ``relative`` (the new landings hold struts without a nominal damper: their earlier landings
    enter the track once the baseline is formed, relative to it)."""
    last, states = _latest_states(db, airframe_id)
    if relative or (last is not None and min(new_orders, default=math.inf) < last[0]):
        _rebuild(db, airframe_id)
        return
    pending = _maintenance(db, airframe_id, None if last is None else last[0])
    _write_tracks(db, _track_rows(db, airframe_id, last), states, pending)


# ============================================================================================
# the store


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
        row = self.db.execute("SELECT id, aircraft, service_health FROM airframes WHERE tail = ?", (tail,)).fetchone()
        if row is None:
            known = self.tails()
            listed = ", ".join(known[:10]) + (" ..." if len(known) > 10 else "") if known else "none yet"
            raise StoreError(f"unknown tail {tail!r} in {self.path} (tails stored: {listed})")
        return int(row[0]), str(row[1]), float(row[2])

    @_guarded
    def aircraft_of(self, tail: str) -> str | None:
        """The aircraft type stored for a tail, or None when the tail is new."""
        row = self.db.execute("SELECT aircraft FROM airframes WHERE tail = ?", (tail,)).fetchone()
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
    def status(self, tail: str) -> AirframeStatus:
        """One airframe's status (raises :class:`StoreError` for an unknown tail)."""
        return self._status(tail, *self._airframe(tail))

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
        states = _current_states(db, airframe_id)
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
        baselines = _baselines(db, airframe_id)[1]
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
        relative, baselines = _baselines(self.db, airframe_id)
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
            {"id": i, "utc": u, "sha256": sha, "path": path, "landings": n, "note": note}
            for i, u, sha, path, n, note in self.db.execute(
                "SELECT id, utc, sha256, path, landings, note FROM removals WHERE airframe_id = ? ORDER BY id", (airframe_id,)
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
        if not tail.strip():
            raise StoreError("the tail number must not be empty")
        landings = analysis.landings
        with self.transaction() as db:
            # concurrent ingests (PostgreSQL): one at a time per log, then per tail (always in this order)
            self._lock("log", digest)
            row = db.execute(
                "SELECT logs.id, a.tail FROM logs JOIN airframes a ON a.id = logs.airframe_id WHERE logs.sha256 = ?", (digest,)
            ).fetchone()
            if row is not None:
                return IngestResult("duplicate", str(row[1]), log_id=int(row[0]))
            self._lock("tail", tail)
            found = db.execute("SELECT id, aircraft FROM airframes WHERE tail = ?", (tail,)).fetchone()
            if found is None:
                airframe_id = self.dialect.insert_id(
                    db,
                    "INSERT INTO airframes (tail, aircraft, service_health, created_utc) VALUES (?, ?, ?, ?)",
                    (tail, aircraft, frame.service_health, _utc_now()),
                )
            else:
                airframe_id = int(found[0])
                if found[1] != aircraft:
                    raise StoreError(f"tail {tail} is a {found[1]} in {self.path}, not a {aircraft}")
                db.execute("UPDATE airframes SET service_health = ? WHERE id = ?", (frame.service_health, airframe_id))
            now = _utc_now()
            log = analysis.log
            log_id = self.dialect.insert_id(
                db,
                "INSERT INTO logs (airframe_id, sha256, path, size_bytes, format, duration_s, bad_packets, segments, "
                "warnings, ingested_utc) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    airframe_id,
                    digest,
                    source or str(Path(analysis.path).resolve()),
                    size,
                    log.format,
                    _num(log.duration),
                    log.bad_packets,
                    log.segments,
                    json.dumps(list(analysis.warnings)),
                    now,
                ),
            )
            orders = []
            for landing in landings:
                doc = landing.to_dict()
                struts = doc.pop("struts")
                utc = _num(landing.touchdown_utc)
                order = utc if utc is not None else _unix(now) + landing.touchdown.time
                orders.append(order)
                landing_id = self.dialect.insert_id(
                    db,
                    "INSERT INTO landings (log_id, airframe_id, touchdown_time_s, touchdown_utc, sink_rate, peak_load_factor, "
                    "hard_landing, detail, order_utc) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    (
                        log_id,
                        airframe_id,
                        landing.touchdown.time,
                        utc,
                        _num(landing.sink_rate),
                        _num(landing.peak_load_factor),
                        int(landing.hard_landing),
                        json.dumps(doc),
                        order,
                    ),
                )
                db.executemany(
                    "INSERT INTO assessments (landing_id, strut, verdict, damping_index, zeta2, zeta2_sigma, health, "
                    "health_sigma, detail, method, paper_zeta2, paper_zeta2_sigma, stiffness_ratio, stiffness_ratio_sigma, "
                    "fit_quality) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, 'identification', ?, ?, ?, ?, ?)",
                    [
                        (
                            landing_id,
                            s["name"],
                            s["verdict"],
                            s["damping_index"],
                            s["zeta2"] if s["assessable"] else None,
                            s["zeta2_sigma"] if s["assessable"] else None,
                            # only an identified reading enters the track (health.step skips None)
                            s["health"] if s["assessable"] else None,
                            s["health_sigma"] if s["assessable"] else None,
                            json.dumps(s | _baseline_size(s, frame)),
                            s.get("paper_zeta2"),
                            s.get("paper_zeta2_sigma"),
                            s.get("stiffness_ratio") if s["assessable"] else None,
                            s.get("stiffness_ratio_sigma") if s["assessable"] else None,
                            s.get("fit_quality") if s["assessable"] else None,
                        )
                        for s in struts
                    ],
                )
            if orders:
                _update_tracks(db, airframe_id, orders, relative=not all(s.damper_known for s in frame.struts))
        hard = sum(1 for landing in landings if landing.hard_landing)
        return IngestResult("new", tail, len(landings), hard, log_id)

    @_guarded
    def ack(self, tail: str, note: str | None = None) -> int:
        """Record an inspection of the airframe: its hard landings so far are acknowledged.

        Returns
        -------
        int
            The number of hard landings this acknowledged.
        """
        airframe_id, _, _ = self._airframe(tail)
        with self.transaction() as db:
            self._lock("tail", tail)
            sql = "SELECT MAX(landing_upto) FROM inspections WHERE airframe_id = ?"
            upto_before = db.execute(sql, (airframe_id,)).fetchone()[0]
            upto = db.execute("SELECT MAX(id) FROM landings WHERE airframe_id = ?", (airframe_id,)).fetchone()[0] or 0
            count = db.execute(
                "SELECT COUNT(*) FROM landings WHERE airframe_id = ? AND hard_landing <> 0 AND id > ?",
                (airframe_id, upto_before or 0),
            ).fetchone()[0]
            db.execute(
                "INSERT INTO inspections (airframe_id, utc, landing_upto, note) VALUES (?, ?, ?, ?)",
                (airframe_id, _utc_now(), upto, note),
            )
        return int(count)

    @_guarded
    def service(
        self, tail: str, strut: str, *, health: float = 1.0, note: str | None = None, utc: float | None = None
    ) -> dict[str, Any]:
        """Record a maintenance action on a strut: its track restarts from ``health`` at ``utc``.

        Parameters
        ----------
        tail, strut : str
            The airframe and one of its assessed struts.
        health : float
            The strut's health as serviced (1.0: as new). [-]
        note : str, optional
            What was done.
        utc : float, optional
            When (UNIX); default now. Landings ordered after it start from the restarted state. [s]

        Returns
        -------
        dict
            The stored action (the keys of ``history``'s ``maintenance``).
        """
        airframe_id, _, _ = self._airframe(tail)
        names = [
            n
            for (n,) in self.db.execute(
                "SELECT DISTINCT a.strut FROM assessments a JOIN landings l ON l.id = a.landing_id WHERE l.airframe_id = ?",
                (airframe_id,),
            )
        ]
        if strut not in names:
            raise StoreError(f"{tail} has no strut {strut!r} in {self.path} (struts: {', '.join(sorted(names)) or 'none yet'})")
        hl.restart(hl.TrackState.prior(), health)  # the health's domain, checked before anything is written
        now = _utc_now()
        when = _unix(now) if utc is None else float(utc)
        if not math.isfinite(when):
            raise StoreError(f"the time of the action must be a finite UTC, got {utc!r}")
        iso = dt.datetime.fromtimestamp(when, dt.UTC).isoformat(timespec="seconds")
        with self.transaction() as db:
            self._lock("tail", tail)
            action_id = self.dialect.insert_id(
                db,
                "INSERT INTO maintenance (airframe_id, strut, kind, utc, order_utc, health, note, recorded_utc) "
                "VALUES (?, ?, 'service', ?, ?, ?, ?, ?)",
                (airframe_id, strut, iso, when, health, note, now),
            )
            _rebuild(db, airframe_id)
        row = {"id": action_id, "strut": strut, "kind": "service", "utc": iso, "order_utc": when, "health": health}
        return row | {"note": note, "recorded_utc": now}

    @_guarded
    def remove(self, tail: str, log: str, note: str | None = None) -> dict[str, Any]:
        """Take a log out of an airframe's history and recompute its tracks; the removal is audited.

        Parameters
        ----------
        tail : str
            The airframe.
        log : str
            The log's SHA-256 (hex, or a unique prefix of at least 8 digits), or its path (as stored,
            or a file whose SHA-256 is stored).
        note : str, optional
            Why.

        Returns
        -------
        dict
            The audit row: ``sha256``, ``path``, ``landings`` (the count removed), ``utc``.

        Raises
        ------
        StoreError
            No such log of this tail, or a prefix that several logs share.
        """
        airframe_id, _, _ = self._airframe(tail)
        rows = self.db.execute("SELECT id, sha256, path FROM logs WHERE airframe_id = ?", (airframe_id,)).fetchall()
        text = log.strip().lower()
        found = [r for r in rows if len(text) >= 8 and all(c in "0123456789abcdef" for c in text) and r[1].startswith(text)]
        if not found:
            resolved = str(Path(log).expanduser().resolve())
            found = [r for r in rows if r[2] in (log, resolved)]
        if not found and Path(log).is_file():
            digest = file_digest(log)[0]
            found = [r for r in rows if r[1] == digest]
        if len(found) > 1:
            raise StoreError(f"{log!r} matches {len(found)} logs of {tail} in {self.path}: give more of the SHA-256")
        if not found:
            raise StoreError(f"{tail} has no log {log!r} in {self.path} (give its SHA-256, as `gearmon history` lists, or path)")
        log_id, digest, path = found[0]
        now = _utc_now()
        with self.transaction() as db:
            self._lock("tail", tail)
            if db.execute("SELECT 1 FROM logs WHERE id = ?", (log_id,)).fetchone() is None:
                raise StoreError(f"{tail}'s log {path} was removed by another process meanwhile; nothing done")
            detail = {
                "log": _row_dict(db, "SELECT * FROM logs WHERE id = ?", log_id)[0],
                "landings": _row_dict(db, "SELECT * FROM landings WHERE log_id = ?", log_id),
                "assessments": _row_dict(
                    db, "SELECT * FROM assessments WHERE landing_id IN (SELECT id FROM landings WHERE log_id = ?)", log_id
                ),
            }
            count = len(detail["landings"])
            db.execute(
                "INSERT INTO removals (airframe_id, utc, sha256, path, landings, note, detail) VALUES (?, ?, ?, ?, ?, ?, ?)",
                (airframe_id, now, digest, path, count, note, json.dumps(clean(detail))),
            )
            db.execute("DELETE FROM logs WHERE id = ?", (log_id,))
            _rebuild(db, airframe_id)
        return {"sha256": digest, "path": path, "landings": count, "utc": now, "note": note}

    @_guarded
    def rebuild(self, tail: str | None = None) -> None:
        """Recompute the tracked health of one airframe (or all) from the stored assessments."""
        tails = [tail] if tail is not None else self.tails()
        ids = [self._airframe(t)[0] for t in tails]
        with self.transaction() as db:
            for name, airframe_id in zip(tails, ids, strict=True):
                self._lock("tail", name)  # in tail order, as every writer holding several would
                _rebuild(db, airframe_id)


# ============================================================================================
# opening


def _migrate(store: Store) -> None:
    db, dialect = store.db, store.dialect
    version = dialect.schema_version(db)
    if version > SCHEMA_VERSION:
        raise StoreError(
            f"{store.path} has schema version {version}, newer than this gearmon's {SCHEMA_VERSION}; upgrade gearmon"
        )
    while version < SCHEMA_VERSION:
        with store.transaction():
            store._lock("schema", "gearmon")  # PostgreSQL: one migrating client at a time (SQLite: BEGIN IMMEDIATE)
            # another process may have migrated while this one waited for the lock
            version = dialect.schema_version(db)
            if version >= SCHEMA_VERSION:
                break
            MIGRATIONS[version](db)
            dialect.set_schema_version(db, version + 1)
        version += 1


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


# ============================================================================================
# copying a fleet between databases


def table_counts(store: Store) -> dict[str, int]:
    """Rows per table of :data:`TABLES`. [-]"""
    with store.reading() as db:
        return {t: int(db.execute(f"SELECT COUNT(*) FROM {t}").fetchone()[0]) for t in TABLES}


def copy_store(source: str | Path, target: str | Path, *, replace: bool = False, batch: int = 2000) -> dict[str, tuple[int, int]]:
    """Copy a whole fleet history from one database to another (SQLite or PostgreSQL, either way).

    Every table of :data:`TABLES` is copied row for row, ids included, in one transaction on the
    target; the rows per table are counted on both sides before it commits, and a difference rolls
    it back. The source is opened as :func:`open_store` opens it (migrated to this version first).

    Parameters
    ----------
    source, target : str or pathlib.Path
        The databases: file paths or ``postgresql://`` URLs. The target is created as
        :func:`open_store` creates one.
    replace : bool
        Delete the target's fleet first; without, a target holding any row is refused.
    batch : int
        Rows per insert batch. [-]

    Returns
    -------
    dict
        Per table, (source rows, target rows). [-]

    Raises
    ------
    StoreError
        Source and target are the same database, the target is not empty (without ``replace``),
        either cannot be opened, or the counts differ after the copy (nothing is then committed).
    """
    src_at, dst_at = database(source), database(target)
    same = src_at == dst_at if isinstance(src_at, str) or isinstance(dst_at, str) else _same_file(src_at, dst_at)
    if same:
        raise StoreError(f"source and target are the same database ({src_at}); give two different databases")
    with open_store(src_at, create=False) as src, open_store(dst_at) as dst:
        before = table_counts(dst)
        if any(before.values()) and not replace:
            filled = ", ".join(f"{t} {n}" for t, n in before.items() if n)
            raise StoreError(
                f"the target {dst.path} already holds a fleet ({filled} rows); give an empty database, or --replace to "
                "overwrite it"
            )
        with src.reading() as sdb, dst.transaction() as ddb:
            if any(before.values()):
                for t in reversed(TABLES):
                    ddb.execute(f"DELETE FROM {t}")
            counts: dict[str, tuple[int, int]] = {}
            for t in TABLES:
                key = "assessment_id" if t == "tracks" else "id"
                cur = sdb.execute(f"SELECT * FROM {t} ORDER BY {key}")
                names = [c[0] for c in cur.description]
                sql = f"INSERT INTO {t} ({', '.join(names)}) VALUES ({', '.join('?' * len(names))})"
                while rows := cur.fetchmany(batch):
                    ddb.executemany(sql, rows)
                if key == "id":
                    dst.dialect.reset_ids(ddb, t)
                n_src = int(sdb.execute(f"SELECT COUNT(*) FROM {t}").fetchone()[0])
                n_dst = int(ddb.execute(f"SELECT COUNT(*) FROM {t}").fetchone()[0])
                if n_src != n_dst:
                    raise StoreError(
                        f"copying {t} from {src.path} to {dst.path}: {n_src} rows read, {n_dst} written; nothing committed"
                    )
                counts[t] = (n_src, n_dst)
    return counts


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


__all__ = [
    "APPLICATION_ID",
    "BUSY_TIMEOUT",
    "MIGRATIONS",
    "SCHEMA_VERSION",
    "TABLES",
    "AirframeStatus",
    "IngestResult",
    "Store",
    "copy_store",
    "database",
    "default_path",
    "file_digest",
    "open_store",
    "table_counts",
]
