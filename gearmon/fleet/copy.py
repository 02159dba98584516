"""Copying a whole fleet history between databases (SQLite and PostgreSQL, either way): ``gearmon db copy``."""

from __future__ import annotations

import os
from pathlib import Path

from gearmon.core.errors import StoreError
from gearmon.fleet.schema import TABLES
from gearmon.fleet.store import Store, database, open_store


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


__all__ = ["copy_store", "table_counts"]
