"""Files gearmon writes: refused when they would overwrite what must not be lost, written atomically.

:func:`check_outputs` is called by every command that writes a file (``report --out/--pdf``,
``simulate --tlog/--csv``, ``calibrate --plot``) before any slow work: an output may not be the
fleet database, an input (a log, an airframe file), a SQLite database of any program, or the same
file as another output of the same command. :func:`atomic_write` writes through a temporary file
in the output's folder and ``os.replace``, so a reader sees the old file or the new one, never half
of one, and a failed write leaves the old file as it was.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from typing import BinaryIO

from gearmon.core.errors import GearmonError, OutputError

#: The 16 bytes every SQLite 3 database file starts with.
SQLITE_MAGIC = b"SQLite format 3\x00"


def _same(a: Path, b: Path) -> bool:
    """Whether two paths name one file (also through links; by resolved path when one is missing)."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return a.resolve() == b.resolve()


def is_sqlite(path: str | Path) -> bool:
    """Whether the file exists and starts with the SQLite 3 header."""
    try:
        with open(path, "rb") as f:
            return f.read(len(SQLITE_MAGIC)) == SQLITE_MAGIC
    except OSError:
        return False


def check_outputs(
    outputs: Mapping[str, str | os.PathLike[str] | None],
    *,
    inputs: Iterable[tuple[str, str | os.PathLike[str]]] = (),
) -> None:
    """Refuse outputs that would overwrite an input, a database, or each other.

    Parameters
    ----------
    outputs : mapping
        Option name (``--out``) to the path it gives, or None when not given.
    inputs : iterable of (what, path)
        Files the command reads or must keep (``("the fleet database", db)``, ``("the log", path)``).

    Raises
    ------
    OutputError
        An output is a folder, an input, an existing SQLite database, or another output's file.
    """
    given = [(option, Path(path)) for option, path in outputs.items() if path is not None]
    kept = [(what, Path(path)) for what, path in inputs]
    for i, (option, path) in enumerate(given):
        if path.is_dir():
            raise OutputError(f"{option} {path} is a folder; give a file name")
        for what, source in kept:
            if _same(path, source):
                raise OutputError(f"{option} {path} is {what}; it would be overwritten: give another file name")
        if is_sqlite(path):
            raise OutputError(f"{option} {path} is a SQLite database; it would be overwritten: give another file name")
        for other, earlier in given[:i]:
            if _same(path, earlier):
                raise OutputError(f"{other} and {option} name the same file {path}: give each its own")


def _temporary(path: Path) -> tuple[int, Path]:
    """A new empty file beside ``path`` (mode 0666 less the umask, as a plain open makes)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    while True:
        tmp = path.with_name(f".{path.name}.{secrets.token_hex(6)}.tmp")
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:  # pragma: no cover - 48 random bits
            continue


@contextlib.contextmanager
def replacing(path: Path, what: str, error: type[GearmonError] = OutputError) -> Iterator[BinaryIO]:
    """A binary file that becomes ``path`` only if the block completes (written beside it, fsynced,
    then ``os.replace``d); else nothing is left. An OS failure is ``error`` naming ``what`` and the path."""
    tmp: Path | None = None
    try:
        fd, tmp = _temporary(path)
        with os.fdopen(fd, "wb") as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        raise error(f"cannot write {what} {path}: {exc.strerror or exc}") from exc
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                tmp.unlink()


def atomic_write(path: str | os.PathLike[str], write: Callable[[BinaryIO], object], what: str) -> Path:
    """Write a file through a temporary one beside it and ``os.replace``.

    Parameters
    ----------
    path : str or os.PathLike
        The file to (re)place.
    write : callable
        Writes the content to the binary file object it is given.
    what : str
        What the file is, for the error message (``the report``).

    Raises
    ------
    OutputError
        The folder cannot be written; the old file (if any) is left as it was.
    """
    out = Path(path)
    with replacing(out, what) as handle:
        write(handle)
    return out


__all__ = ["SQLITE_MAGIC", "atomic_write", "check_outputs", "is_sqlite"]
