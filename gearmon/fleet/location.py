"""Where the fleet database is (a file path or a ``postgresql://`` URL), and a log's identity (SHA-256)."""

from __future__ import annotations

import hashlib
import os
import stat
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


#: The largest log read (analyze, ingest): a log is read whole into memory. [bytes]
MAX_LOG_BYTES = 2 << 30


def check_log_file(path: str | Path) -> int:
    """The size of a log file, or ``OSError`` when it is not a regular file or is larger than :data:`MAX_LOG_BYTES`.

    A device, a pipe or a folder is refused before it is opened (reading ``/dev/zero`` or a FIFO
    would never end). [bytes]
    """
    info = os.stat(path)
    if not stat.S_ISREG(info.st_mode):
        kind = "a folder" if stat.S_ISDIR(info.st_mode) else "a pipe" if stat.S_ISFIFO(info.st_mode) else "not a regular file"
        raise OSError(f"{path} is {kind}; a log must be a regular file")
    if info.st_size > MAX_LOG_BYTES:
        raise OSError(f"{path} is {info.st_size / 2**30:.1f} GiB; logs of at most {MAX_LOG_BYTES >> 30} GiB are read")
    return info.st_size


def file_digest(path: str | Path) -> tuple[str, int]:
    """SHA-256 (hex) and size of a log's bytes (:func:`check_log_file` first). [-, bytes]"""
    check_log_file(path)
    h = hashlib.sha256()
    size = 0
    with open(path, "rb") as f:
        while size <= MAX_LOG_BYTES and (chunk := f.read(1 << 20)):
            h.update(chunk)
            size += len(chunk)
    return h.hexdigest(), size


# ============================================================================================
# the store
