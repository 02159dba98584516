"""The fleet store's two database backends, SQLite and PostgreSQL: every SQL dialect difference in one place.

:mod:`gearmon.fleet.store` writes its SQL once, in the dialect both servers share (``?`` placeholders,
``INSERT ... ON CONFLICT (...) DO UPDATE``, ``CREATE TABLE`` with SQLite's type names), and calls a
:class:`Dialect` for what differs:

==========================  =========================================  ===============================================
what                        SQLite (:data:`SQLITE`)                    PostgreSQL (:data:`POSTGRES`, psycopg 3)
==========================  =========================================  ===============================================
database                    a file path                                a ``postgresql://`` URL
placeholders                ``?``                                      ``%s`` (translated by :class:`PgConnection`)
NaN parameters              stored as NULL by sqlite3                  sent as NULL too (the same rows)
new row id                  ``cursor.lastrowid``                       ``INSERT ... RETURNING id``
schema DDL                  as written                                 ``id`` an identity column, ``INTEGER`` ->
                                                                       ``BIGINT``, ``REAL`` -> ``DOUBLE PRECISION``,
                                                                       ``TEXT`` sorted bytewise (``COLLATE "C"``)
schema version              ``PRAGMA user_version``                    table ``gearmon_schema`` (one row)
gearmon's mark              ``PRAGMA application_id`` = ``gmon``       the ``gearmon_schema`` table
writers                     ``BEGIN IMMEDIATE``: one writer at a       ``BEGIN`` (READ COMMITTED) and transaction-level
                            time per file (WAL, busy timeout)          advisory locks: one per log's SHA-256, one per
                                                                       tail, one for migrations
errors                      :class:`sqlite3.Error`                     :class:`psycopg.Error`
==========================  =========================================  ===============================================

Both map their errors to one-line :class:`gearmon.core.errors.StoreError` messages here. psycopg is
imported only when a ``postgresql://`` database is opened (``pip install 'gearmon[scale]'``).
"""

from __future__ import annotations

import contextlib
import os
import re
import sqlite3
import urllib.parse
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, ClassVar, Union, cast

from gearmon.core.errors import StoreError
from gearmon.core.outputs import SQLITE_MAGIC

#: Seconds a writer waits for another writer's transaction (SQLite) or lock (PostgreSQL). [s]
BUSY_TIMEOUT = 60.0
#: Seconds to wait for a PostgreSQL server to accept the connection. [s]
CONNECT_TIMEOUT = 10
#: ``PRAGMA application_id`` of a gearmon SQLite fleet database (the bytes ``gmon``; set from schema version 4).
APPLICATION_ID = int.from_bytes(b"gmon", "big")
#: The tables every gearmon schema has had since version 1: an unmarked SQLite database holding them
#: is a gearmon database written before version 4 (which stamps ``APPLICATION_ID``).
GEARMON_TABLES = frozenset({"airframes", "logs", "landings", "assessments"})
#: The PostgreSQL table holding the schema version (PostgreSQL has no ``user_version``) and gearmon's mark.
PG_SCHEMA_TABLE = "gearmon_schema"
#: URL schemes of a PostgreSQL database.
PG_SCHEMES = ("postgresql://", "postgres://")
#: The URL forms a PostgreSQL ``--db`` takes (for error messages).
PG_FORMS = "postgresql://USER[:PASSWORD]@HOST[:PORT]/DBNAME or postgresql:///DBNAME?host=/SOCKET/DIR"


def is_url(location: str | os.PathLike[str] | None) -> bool:
    """Whether a ``--db`` value names a PostgreSQL database (``postgresql://`` or ``postgres://``)."""
    return isinstance(location, str) and location.strip().lower().startswith(PG_SCHEMES)


def display_url(url: str) -> str:
    """The URL with its password (if any) replaced by ``***``, for messages and ``status --json``."""
    try:
        parts = urllib.parse.urlsplit(url)
    except ValueError:
        return url
    if parts.password is None:
        return url
    netloc = parts.netloc.replace(f":{parts.password}@", ":***@", 1)
    query = re.sub(r"(?i)(password=)[^&]*", r"\1***", parts.query)
    return urllib.parse.urlunsplit(parts._replace(netloc=netloc, query=query))


def _first_line(exc: BaseException) -> str:
    lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
    return lines[0] if lines else type(exc).__name__


# ============================================================================================
# PostgreSQL connection: the sqlite3 calls the store makes, on psycopg


class PgConnection:
    """A psycopg connection (autocommit; the store issues ``BEGIN``/``COMMIT``) with sqlite3's calls.

    ``execute(sql, params)`` and ``executemany`` take the store's ``?`` placeholders and return the
    psycopg cursor (``fetchone``, ``fetchall``, iteration and ``description`` as sqlite3's).

    Parameters
    ----------
    conn : psycopg.Connection
        An open connection in autocommit mode.
    location : str
        The database as shown in messages (password masked).
    """

    def __init__(self, conn: Any, location: str) -> None:
        self.conn = conn
        self.location = location
        self._tables: set[str] = set()

    @staticmethod
    def _sql(sql: str) -> str:
        return sql.replace("%", "%%").replace("?", "%s")

    @staticmethod
    def _params(params: Iterable[Any]) -> tuple[Any, ...]:
        # sqlite3 stores a float NaN as NULL; do the same so both backends hold the same rows
        return tuple(None if isinstance(p, float) and p != p else p for p in params)

    def execute(self, sql: str, params: Sequence[Any] = ()) -> Any:
        """Run one statement; returns the cursor."""
        cur = self.conn.cursor()
        if params:
            cur.execute(self._sql(sql), self._params(params))
        else:
            cur.execute(sql)
        return cur

    def executemany(self, sql: str, rows: Iterable[Sequence[Any]]) -> Any:
        """Run one statement for each parameter row; returns the cursor."""
        cur = self.conn.cursor()
        batch = [self._params(r) for r in rows]
        if batch:
            cur.executemany(self._sql(sql), batch)
        return cur

    def pipeline(self) -> Any:
        """psycopg's pipeline mode: statements whose results are not read go out without waiting for them."""
        return self.conn.pipeline()

    @property
    def in_transaction(self) -> bool:
        """Whether a transaction is open (also one that failed and awaits ROLLBACK)."""
        from psycopg.pq import TransactionStatus

        return bool(self.conn.info.transaction_status in (TransactionStatus.INTRANS, TransactionStatus.INERROR))

    def close(self) -> None:
        """Close the connection (an open transaction is rolled back by the server)."""
        self.conn.close()


#: What :class:`gearmon.fleet.store.Store` holds as its ``db``.
Connection = Union[sqlite3.Connection, PgConnection]  # noqa: UP007  # a runtime alias, read by mypy


# ============================================================================================
# dialects


class Dialect:
    """What differs between the backends (see the module table). Subclasses: SQLite, PostgreSQL."""

    name = ""
    #: the label of a database in messages
    kind = ""

    def errors(self) -> tuple[type[BaseException], ...]:
        """The driver's error classes (mapped to :class:`StoreError` by :meth:`store_error`)."""
        raise NotImplementedError

    def store_error(self, location: str | Path, exc: BaseException, doing: str) -> StoreError:
        """One-line :class:`StoreError` for a driver error while ``doing`` (``cannot read``, ...)."""
        raise NotImplementedError

    def ddl(self, statement: str) -> str | None:
        """A schema statement written for SQLite, in this dialect (None: nothing to run here)."""
        return statement

    def insert_id(self, db: Connection, sql: str, params: Sequence[Any]) -> int:
        """Run an ``INSERT`` into a table with an ``id`` key and return the new row's id."""
        raise NotImplementedError

    def insert_later(self, db: Connection, sql: str, params: Sequence[Any]) -> Callable[[], int]:
        """:meth:`insert_id` whose id is read when the returned function is called.

        PostgreSQL's pipeline then sends the ``INSERT`` with the statements after it, in one round
        trip; SQLite knows the id at once.
        """
        row_id = self.insert_id(db, sql, params)
        return lambda: row_id

    def has_table(self, db: Connection, name: str) -> bool:
        """Whether the database has the table (in its current schema)."""
        raise NotImplementedError

    def begin(self, db: Connection) -> None:
        """Open a write transaction."""
        db.execute("BEGIN")

    def batch(self, db: Connection) -> contextlib.AbstractContextManager[Any]:
        """Around a transaction's statements: PostgreSQL sends them pipelined (fewer round trips)."""
        return contextlib.nullcontext()

    def lock(self, db: Connection, scope: str, key: str) -> None:
        """Serialise writers of one ``scope`` (``log``, ``tail``, ``schema``) and ``key`` until the transaction ends."""

    def schema_version(self, db: Connection) -> int:
        """The database's schema version (0: no gearmon schema yet)."""
        raise NotImplementedError

    def set_schema_version(self, db: Connection, version: int) -> None:
        """Record the schema version (inside the migration's transaction)."""
        raise NotImplementedError

    def reset_ids(self, db: Connection, table: str) -> None:
        """After rows were inserted with explicit ids: the next generated id follows the largest."""


class SqliteDialect(Dialect):
    """SQLite through the standard library (the default backend)."""

    name = "sqlite"
    kind = "SQLite"

    def errors(self) -> tuple[type[BaseException], ...]:
        return (sqlite3.Error,)

    def store_error(self, location: str | Path, exc: BaseException, doing: str) -> StoreError:
        text = str(exc)
        if "readonly" in text or "read-only" in text:
            return StoreError(f"{doing} the fleet database {location}: it is read-only ({text}); give a writable --db PATH")
        if "malformed" in text or "corrupt" in text:
            return StoreError(
                f"{doing} the fleet database {location}: it is damaged ({text}); copy out what it still holds with "
                f"`sqlite3 {location} .recover | sqlite3 recovered.db` and use --db recovered.db"
            )
        if "not a database" in text:
            return StoreError(f"{location} is not a SQLite database ({text}); expected a gearmon fleet database")
        if "locked" in text or "busy" in text:
            return StoreError(
                f"{doing} the fleet database {location}: still locked by another process after {BUSY_TIMEOUT:g} s ({text})"
            )
        return StoreError(f"{doing} the fleet database {location}: {text}")

    def insert_id(self, db: Connection, sql: str, params: Sequence[Any]) -> int:
        return int(db.execute(sql, params).lastrowid or 0)

    def has_table(self, db: Connection, name: str) -> bool:
        return db.execute("SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?", (name,)).fetchone() is not None

    def begin(self, db: Connection) -> None:
        db.execute("BEGIN IMMEDIATE")  # the write lock now: one writer per file, the others wait BUSY_TIMEOUT

    def schema_version(self, db: Connection) -> int:
        return int(db.execute("PRAGMA user_version").fetchone()[0])

    def set_schema_version(self, db: Connection, version: int) -> None:
        db.execute(f"PRAGMA user_version = {int(version)}")

    # -- opening ------------------------------------------------------------------------------------
    def check_ours(self, path: Path, db: sqlite3.Connection, create: bool) -> None:
        """Refuse a SQLite file that is not a gearmon fleet database, reading only (it is left byte-identical).

        Ours: ``application_id`` is :data:`APPLICATION_ID`; or it is 0 and the file holds the
        :data:`GEARMON_TABLES` (written before version 4); or (with ``create``) it holds no table yet,
        as a new or 0-byte file does.
        """
        app = int(db.execute("PRAGMA application_id").fetchone()[0])
        if app == APPLICATION_ID:
            return
        tables = sorted(
            name for (name,) in db.execute("SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%'")
        )
        if app != 0:
            raise StoreError(
                f"{path} is the SQLite database of another program (application_id {app:#010x}, not gearmon's "
                f"{APPLICATION_ID:#010x}); it was left untouched: give a fleet database with --db PATH"
            )
        if not tables:
            if create:
                return
            raise StoreError(f"{path} holds no fleet data yet (an empty file); ingest a log first (gearmon ingest LOG --tail ID)")
        if GEARMON_TABLES <= set(tables):
            return
        listed = ", ".join(tables[:8]) + (" ..." if len(tables) > 8 else "")
        raise StoreError(
            f"{path} is a SQLite database of another program (tables: {listed}; no gearmon application_id); gearmon adds no "
            "tables to it; it was left untouched: give a fleet database with --db PATH"
        )

    def connect(self, path: Path, create: bool, schema_version: int) -> sqlite3.Connection:
        """Open the file (with ``create``, create it), refuse what is not ours, set WAL; not yet migrated.

        ``schema_version`` is this gearmon's: a newer file is left as it is (the migration refuses it).
        """
        if path.is_dir():
            raise StoreError(f"{path} is a directory; expected a fleet database file")
        if path.exists():
            try:
                with open(path, "rb") as f:
                    head = f.read(len(SQLITE_MAGIC))
            except OSError as exc:
                raise StoreError(f"cannot read the fleet database {path}: {exc.strerror or exc}") from exc
            if head and head != SQLITE_MAGIC:
                raise StoreError(f"{path} is not a SQLite database (it starts {head[:8]!r}); expected a gearmon fleet database")
        elif not create:
            raise StoreError(f"no fleet database at {path}; ingest a log first (gearmon ingest LOG --tail ID) or give --db PATH")
        else:
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise StoreError(f"cannot create the folder of the fleet database {path}: {exc.strerror or exc}") from exc
        try:
            db = sqlite3.connect(path, timeout=BUSY_TIMEOUT, isolation_level=None)
        except sqlite3.Error as exc:
            raise self.store_error(path, exc, "cannot open") from exc
        try:
            db.execute("PRAGMA foreign_keys = ON")
            try:
                mode = db.execute("PRAGMA journal_mode").fetchone()[0]
            except sqlite3.OperationalError as exc:
                # a WAL database in a folder this user cannot write, its -wal and -shm gone with its last
                # writer: SQLite reads it only as immutable (https://sqlite.org/wal.html#readonly)
                if "readonly" not in str(exc) or os.path.exists(f"{path}-wal") or os.access(path.parent, os.W_OK):
                    raise
                db.close()
                db = sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro&immutable=1", uri=True, isolation_level=None)
                db.execute("PRAGMA foreign_keys = ON")
                mode = db.execute("PRAGMA journal_mode").fetchone()[0]
            self.check_ours(path, db, create)  # before anything that writes (the journal mode, a migration)
            newer = self.schema_version(db) > schema_version  # refused by the migration, left as it is
            if mode != "wal" and os.access(path, os.W_OK) and not newer:
                db.execute("PRAGMA journal_mode = WAL")
            # in WAL mode, NORMAL syncs at checkpoints only: a killed process loses nothing committed, a
            # power cut may lose the last commits (a rerun of the ingest restores them, logs being
            # de-duplicated) and never corrupts; FULL costs one disk sync per log (docs/fleet.md)
            db.execute("PRAGMA synchronous = NORMAL")
        except sqlite3.Error as exc:
            db.close()
            raise self.store_error(path, exc, "cannot open") from exc
        except BaseException:
            db.close()
            raise
        return db


class PostgresDialect(Dialect):
    """PostgreSQL through psycopg 3 (``pip install 'gearmon[scale]'``)."""

    name = "postgresql"
    kind = "PostgreSQL"

    #: advisory-lock namespaces (the first key of ``pg_advisory_xact_lock(int, int)``)
    LOCK_SCOPES: ClassVar[dict[str, int]] = {"schema": 0x676D0001, "log": 0x676D0002, "tail": 0x676D0003}

    def errors(self) -> tuple[type[BaseException], ...]:
        import psycopg

        return (psycopg.Error,)

    def store_error(self, location: str | Path, exc: BaseException, doing: str) -> StoreError:
        import psycopg

        text = _first_line(exc)
        state = getattr(exc, "sqlstate", None) or ""
        if isinstance(exc, psycopg.OperationalError) and not state:
            if "password authentication failed" in text or "no password supplied" in text:
                why = f"{text}; expected the user's password in the URL (postgresql://USER:PASSWORD@HOST/DB) or ~/.pgpass"
                return StoreError(f"{doing} the PostgreSQL fleet database {location}: {why}")
            if "does not exist" in text and "database" in text:
                return StoreError(
                    f"{doing} the PostgreSQL fleet database {location}: {text}; create it first (createdb NAME) or give "
                    "an existing database"
                )
            return StoreError(
                f"{doing} the PostgreSQL fleet database {location}: {text}; expected a reachable server ({PG_FORMS})"
            )
        if state.startswith("42501") or "permission denied" in text:
            return StoreError(f"{doing} the PostgreSQL fleet database {location}: {text}; the user needs write access to it")
        if state in ("40001", "40P01", "55P03", "57014"):
            return StoreError(f"{doing} the PostgreSQL fleet database {location}: {text} (after {BUSY_TIMEOUT:g} s)")
        return StoreError(f"{doing} the PostgreSQL fleet database {location}: {text}")

    _ID = re.compile(r"\bid INTEGER PRIMARY KEY\b")
    _INTEGER = re.compile(r"\bINTEGER\b")
    _REAL = re.compile(r"\bREAL\b")
    _TEXT = re.compile(r"\bTEXT\b")

    def ddl(self, statement: str) -> str | None:
        if statement.strip().upper().startswith("PRAGMA"):
            return None  # application_id: the gearmon_schema table is the mark here
        sql = self._ID.sub("id BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY", statement)
        sql = self._INTEGER.sub("BIGINT", sql)
        sql = self._REAL.sub("DOUBLE PRECISION", sql)  # PostgreSQL's REAL is 4 bytes; SQLite's is 8
        return self._TEXT.sub('TEXT COLLATE "C"', sql)  # ORDER BY tail / strut as SQLite does: bytewise

    def insert_id(self, db: Connection, sql: str, params: Sequence[Any]) -> int:
        return int(db.execute(f"{sql} RETURNING id", params).fetchone()[0])

    def insert_later(self, db: Connection, sql: str, params: Sequence[Any]) -> Callable[[], int]:
        cur = db.execute(f"{sql} RETURNING id", params)
        return lambda: int(cur.fetchone()[0])

    def has_table(self, db: Connection, name: str) -> bool:
        assert isinstance(db, PgConnection)
        if name in db._tables:  # tables are never dropped: cache what was seen
            return True
        found = (
            db.execute(
                "SELECT 1 FROM information_schema.tables WHERE table_schema = current_schema() AND table_name = ?", (name,)
            ).fetchone()
            is not None
        )
        if found:
            db._tables.add(name)
        return found

    def batch(self, db: Connection) -> contextlib.AbstractContextManager[Any]:
        assert isinstance(db, PgConnection)
        return cast(contextlib.AbstractContextManager[Any], db.pipeline())

    def lock(self, db: Connection, scope: str, key: str) -> None:
        # held until COMMIT/ROLLBACK; READ COMMITTED: the statements after it see what the holder committed
        db.execute("SELECT pg_advisory_xact_lock(?::integer, hashtext(?))", (self.LOCK_SCOPES[scope], key))

    def schema_version(self, db: Connection) -> int:
        if not self.has_table(db, PG_SCHEMA_TABLE):
            return 0
        row = db.execute(f"SELECT version FROM {PG_SCHEMA_TABLE}").fetchone()
        return 0 if row is None else int(row[0])

    def set_schema_version(self, db: Connection, version: int) -> None:
        db.execute(
            f"CREATE TABLE IF NOT EXISTS {PG_SCHEMA_TABLE} (one INTEGER PRIMARY KEY CHECK (one = 1), "
            "application TEXT NOT NULL, version INTEGER NOT NULL)"
        )
        db.execute(
            f"INSERT INTO {PG_SCHEMA_TABLE} (one, application, version) VALUES (1, 'gearmon', ?) "
            "ON CONFLICT (one) DO UPDATE SET version = excluded.version",
            (int(version),),
        )

    def reset_ids(self, db: Connection, table: str) -> None:
        db.execute(f"SELECT setval(pg_get_serial_sequence('{table}', 'id'), COALESCE(MAX(id), 0) + 1, false) FROM {table}")

    # -- opening ------------------------------------------------------------------------------------
    def check_ours(self, location: str, db: PgConnection, create: bool) -> None:
        """Refuse a PostgreSQL database (its current schema) that holds another program's tables."""
        tables = sorted(
            name
            for (name,) in db.execute(
                "SELECT table_name FROM information_schema.tables WHERE table_schema = current_schema()"
            ).fetchall()
        )
        if PG_SCHEMA_TABLE in tables:
            row = db.execute(f"SELECT application FROM {PG_SCHEMA_TABLE}").fetchone()
            if row is not None and row[0] == "gearmon":
                return
        if not tables:
            if create:
                return
            raise StoreError(
                f"{location} holds no fleet data yet (an empty database); ingest a log first (gearmon ingest LOG --tail ID)"
            )
        listed = ", ".join(tables[:8]) + (" ..." if len(tables) > 8 else "")
        raise StoreError(
            f"{location} is a PostgreSQL database of another program (tables: {listed}; no gearmon_schema table); gearmon "
            "adds no tables to it; it was left untouched: give an empty database or a gearmon fleet database"
        )

    def connect(self, url: str, create: bool) -> PgConnection:
        """Connect (autocommit), refuse what is not ours; not yet migrated."""
        location = display_url(url)
        try:
            import psycopg
            from psycopg.conninfo import conninfo_to_dict
        except ImportError:
            raise StoreError(f"{location}: a PostgreSQL fleet database needs psycopg 3: pip install 'gearmon[scale]'") from None
        try:
            conninfo_to_dict(url)
        except psycopg.Error as exc:
            raise StoreError(f"{location} is not a valid PostgreSQL URL ({_first_line(exc)}); expected {PG_FORMS}") from None
        try:
            conn = psycopg.connect(url, autocommit=True, connect_timeout=CONNECT_TIMEOUT, application_name="gearmon")
        except psycopg.Error as exc:
            raise self.store_error(location, exc, "cannot connect to") from None
        db = PgConnection(conn, location)
        try:
            # a writer waits for another's lock this long at most, then fails with one error line
            db.execute(f"SET lock_timeout = '{int(BUSY_TIMEOUT * 1000)}ms'")
            self.check_ours(location, db, create)
        except psycopg.Error as exc:
            db.close()
            raise self.store_error(location, exc, "cannot open") from None
        except BaseException:
            db.close()
            raise
        return db


SQLITE = SqliteDialect()
POSTGRES = PostgresDialect()


def dialect_of(db: Connection) -> Dialect:
    """The dialect of an open connection."""
    return POSTGRES if isinstance(db, PgConnection) else SQLITE


__all__ = [
    "APPLICATION_ID",
    "BUSY_TIMEOUT",
    "GEARMON_TABLES",
    "POSTGRES",
    "SQLITE",
    "Connection",
    "Dialect",
    "PgConnection",
    "dialect_of",
    "display_url",
    "is_url",
]
