"""Where the fleet database is (a file path or a ``postgresql://`` URL), and a log's identity (SHA-256)."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from gearmon.fleet import backends as bk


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


# ============================================================================================
# the store
