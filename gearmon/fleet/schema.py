"""The fleet database's schema: the tables and the numbered forward migrations.

One schema for both backends, written in SQLite's dialect; :meth:`gearmon.fleet.backends.Dialect.ddl`
translates each statement for PostgreSQL. ``MIGRATIONS[n]`` takes a database from version ``n`` to
``n + 1``; :func:`gearmon.fleet.store.open_store` runs them, each in its own write transaction.
"""

from __future__ import annotations

from collections.abc import Callable

from gearmon.core.errors import StoreError
from gearmon.fleet import backends as bk
from gearmon.fleet import tracking as hl
from gearmon.fleet.backends import APPLICATION_ID, Connection
from gearmon.fleet.rows import unix
from gearmon.fleet.tails import canonical_tail
from gearmon.fleet.tracks import rebuild

#: The tables of the schema, parents before children (``gearmon db copy`` copies them in this order).
TABLES = ("airframes", "logs", "landings", "assessments", "tracks", "inspections", "maintenance", "removals")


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
        [(utc if utc is not None else unix(ingested) + t, i) for i, utc, t, ingested in rows],
    )
    db.execute("CREATE INDEX landings_order ON landings(airframe_id, order_utc, id)")
    for (airframe_id,) in db.execute("SELECT id FROM airframes").fetchall():
        rebuild(db, airframe_id)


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
        rebuild(db, airframe_id)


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
        rebuild(db, airframe_id)


def _migration_5(db: Connection) -> None:
    """Version 5: tail numbers by the one rule of :mod:`gearmon.fleet.tails`; removals that can be restored.

    Each stored tail becomes :func:`gearmon.fleet.tails.canonical_tail` of itself (trimmed, upper
    case). Tails that then coincide (`` N28PA``, ``n28pa``, ``N28PA``) were one airframe typed three
    ways: their logs, landings, inspections, maintenance actions and removals move to the oldest
    row (lowest id), the others are deleted and the tracks rebuilt. Tails of different aircraft
    types that coincide are refused (:class:`StoreError`, nothing changed: the migration's
    transaction rolls back). ``removals`` gains ``restored_utc`` (``gearmon restore``).
    """
    rows = db.execute("SELECT id, tail, aircraft FROM airframes ORDER BY id").fetchall()
    groups: dict[str, list[tuple[int, str, str]]] = {}
    for airframe_id, tail, aircraft in rows:
        groups.setdefault(canonical_tail(str(tail)), []).append((int(airframe_id), str(tail), str(aircraft)))
    for tail, members in groups.items():
        keep, kinds = members[0][0], {m[2] for m in members}
        if len(kinds) > 1:
            names = ", ".join(repr(m[1]) for m in members)
            raise StoreError(
                f"the tails {names} are one tail {tail!r} by gearmon 0.2's rule but of different types "
                f"({', '.join(sorted(kinds))}): rename one (gearmon 0.1) before upgrading"
            )
        for other, _, _ in members[1:]:
            for table in ("logs", "landings", "inspections", "maintenance", "removals"):
                db.execute(f"UPDATE {table} SET airframe_id = ? WHERE airframe_id = ?", (keep, other))
            db.execute("DELETE FROM airframes WHERE id = ?", (other,))
        if members[0][1] != tail:
            db.execute("UPDATE airframes SET tail = ? WHERE id = ?", (tail, keep))
        if len(members) > 1:
            rebuild(db, keep)
    _script(db, "ALTER TABLE removals ADD COLUMN restored_utc TEXT")


#: Forward migrations; ``MIGRATIONS[n]`` takes a database from version ``n`` to ``n + 1``.
MIGRATIONS: tuple[Callable[[Connection], None], ...] = (_migration_1, _migration_2, _migration_3, _migration_4, _migration_5)
#: The schema version this gearmon writes.
SCHEMA_VERSION = len(MIGRATIONS)
