"""Rows of a fleet database read with plain sqlite3, not gearmon's store: the tests' independent reading
of what the commands stored."""

from __future__ import annotations

import sqlite3
from pathlib import Path
from typing import Any


def sql_rows(db: Path, query: str, params: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Rows of ``query`` on the fleet database ``db``."""
    con = sqlite3.connect(db)
    try:
        return con.execute(query, params).fetchall()
    finally:
        con.close()
