"""Value helpers every fleet module shares: SQL NULLs for non-finite numbers, UTC stamps, row dicts."""

from __future__ import annotations

import datetime as dt
from typing import Any

from gearmon.core.jsonable import clean
from gearmon.fleet.backends import Connection


def utc_now() -> str:
    """Now, as an ISO 8601 UTC stamp to the millisecond."""
    return dt.datetime.now(dt.UTC).isoformat(timespec="milliseconds")


def unix(iso: str) -> float:
    """An ISO 8601 stamp as Unix time. [s]"""
    return dt.datetime.fromisoformat(iso).timestamp()


def num(value: Any) -> float | None:
    """A finite float, or None (SQL NULL) for None, NaN and infinities (:func:`gearmon.core.jsonable.clean`'s rule)."""
    return None if value is None else clean(float(value))


def row_dict(db: Connection, sql: str, *args: Any) -> list[dict[str, Any]]:
    """The rows of a query as column -> value dicts."""
    cur = db.execute(sql, args)
    rows = cur.fetchall()  # first: PostgreSQL's pipeline mode gives the description with the rows
    names = [c[0] for c in cur.description]
    return [dict(zip(names, row, strict=True)) for row in rows]
