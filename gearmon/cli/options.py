"""Option types and helpers shared by the ``gearmon`` sub-commands.

The ``type=`` converters of argparse (positive numbers, whole numbers, ISO 8601 times), the ``--db``
option that the fleet commands share, the airframe loader that turns an undecodable definition into
one error, the calibration cache and the one-line progress messages. All of it is cheap to import:
the library modules it needs are imported when an option is converted or a helper is called.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any


def load_airframe(name: str) -> Any:
    """``airframe.load_airframe``, with a definition that is not UTF-8 text one ``AirframeError`` naming its file."""
    from gearmon.core.errors import AirframeError
    from gearmon.sim.airframe import DEFINITION_FILE, load_airframe

    try:
        return load_airframe(name)
    except UnicodeDecodeError as exc:
        path = Path(name) / DEFINITION_FILE if Path(name).is_dir() else Path(name)
        raise AirframeError(
            f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start}); expected a TOML airframe definition"
        ) from None


def positive_float(text: str) -> float:
    """``type=`` of an option taking a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def nonnegative_float(text: str) -> float:
    """``type=`` of an option taking a finite number >= 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """``type=`` of an option taking a whole number >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive whole number, got {text!r}")
    return value


#: The longest record a simulation or calibration computes after a contact (``--duration``). [s]
MAX_DURATION = 120.0
#: The most landings one ``simulate --series`` writes. [-]
MAX_SERIES = 1000
#: The most worker processes of a local Dask cluster (``ingest --workers``). [-]
MAX_WORKERS = 64


def duration_option(text: str) -> float:
    """``type=`` of ``--duration``: a record length, > 0 and at most :data:`MAX_DURATION`. [s]"""
    value = positive_float(text)
    if value > MAX_DURATION:
        raise argparse.ArgumentTypeError(f"expected at most {MAX_DURATION:g} s, got {text!r}")
    return value


def series_option(text: str) -> int:
    """``type=`` of ``--series``: 1 to :data:`MAX_SERIES` landings. [-]"""
    value = positive_int(text)
    if value > MAX_SERIES:
        raise argparse.ArgumentTypeError(f"expected at most {MAX_SERIES} landings, got {text!r}")
    return value


def workers_option(text: str) -> int:
    """``type=`` of ``--workers``: 1 to :data:`MAX_WORKERS` processes. [-]"""
    value = positive_int(text)
    if value > MAX_WORKERS:
        raise argparse.ArgumentTypeError(f"expected at most {MAX_WORKERS} worker processes, got {text!r}")
    return value


def tail_option(text: str) -> str:
    """``type=`` of a tail number: the rule of :mod:`gearmon.fleet.tails` (trimmed, upper case; control characters,
    an empty tail and more than 32 characters refused)."""
    from gearmon.core.errors import StoreError
    from gearmon.fleet.tails import normalize_tail

    try:
        return normalize_tail(text)
    except StoreError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def utc_option(text: str) -> float:
    """``--utc ISO8601`` (``2026-03-01T08:00:00Z``; no zone: UTC) as UNIX seconds, 1970-2099. [s]"""
    import datetime

    try:
        when = datetime.datetime.fromisoformat(text.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an ISO 8601 time such as 2026-03-01T08:00:00Z, got {text!r}") from None
    if when.tzinfo is None:
        when = when.replace(tzinfo=datetime.UTC)
    if not 1970 <= when.astimezone(datetime.UTC).year <= 2099:
        raise argparse.ArgumentTypeError(f"expected a time from 1970 to 2099, got {text!r}")
    return when.timestamp()


def db_parent() -> argparse.ArgumentParser:
    """The parent parser holding ``--db``, shared by the commands that open the fleet database."""
    db = argparse.ArgumentParser(add_help=False)
    db.add_argument(
        "--db",
        metavar="PATH|URL",
        help="fleet database: a SQLite file or a postgresql://USER@HOST:PORT/DB URL (default $GEARMON_DB, else "
        "~/.local/share/gearmon/fleet.db; docs/fleet.md)",
    )
    return db


def calibration_cache(args: argparse.Namespace) -> Any:
    """The calibration cache, or None with ``--no-cache``."""
    from gearmon.pipeline.cache import CalibrationCache

    return None if getattr(args, "no_cache", False) else CalibrationCache()


def progress_message(args: argparse.Namespace, message: str) -> None:
    """``gearmon: MESSAGE`` on stderr, only on a terminal and without ``--json``."""
    if getattr(args, "json", False) or not sys.stderr.isatty():
        return
    print(f"gearmon: {message}", file=sys.stderr, flush=True)
