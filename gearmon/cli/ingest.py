"""``gearmon ingest``: flight logs analysed and stored in the fleet history of a tail number.

The sub-parser and a thin handler over :mod:`gearmon.fleet.ingest` (imported when the command runs),
which checks the tail, skips logs already stored and analyses the others here or on a Dask cluster;
the handler draws the progress bar, prints one line per log, the totals and the tail's status.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable
from typing import TYPE_CHECKING

from gearmon.cli.format import status_text
from gearmon.cli.options import calibration_cache, db_parent, load_airframe, positive_float, tail_option, workers_option
from gearmon.cli.progress import ClusterProgress, FileProgress

if TYPE_CHECKING:
    from gearmon.fleet.ingest import Ingested, IngestTotals


def _cmd_ingest(args: argparse.Namespace) -> int:
    """``gearmon ingest LOG... --tail ID``: analysed here, or on Dask with ``--workers N | --scheduler ADDRESS``."""
    from gearmon.core.errors import ParameterError, StoreError, TelemetryError
    from gearmon.fleet import ingest

    on_cluster = args.workers is not None or args.scheduler is not None
    columns = None
    if args.columns:
        from gearmon.telemetry.columns import parse_columns

        if on_cluster:
            raise ParameterError("--columns reads CSV exports here: not with --workers or --scheduler")
        columns = parse_columns(args.columns)  # a bad map: one error line, exit 8, before any log
    if on_cluster:
        ingest.check_cluster(args.workers, args.scheduler)
    elif args.send_bytes:
        raise ParameterError("--send-bytes sends the logs to Dask workers: give --workers N or --scheduler ADDRESS too")
    store, aircraft = ingest.open_tail(args.db, args.tail, args.aircraft)
    with store:
        frame = load_airframe(aircraft)
        progress: FileProgress
        if on_cluster:
            progress = bar = ClusterProgress(args, args.logs)
            outcomes = ingest.ingest_on_cluster(
                store,
                args.logs,
                frame,
                tail=args.tail,
                aircraft=aircraft,
                workers=args.workers,
                scheduler=args.scheduler,
                timeout=args.connect_timeout,
                use_cache=not args.no_cache,
                send_bytes=args.send_bytes,
                progress=bar.analysed,
            )
        else:
            cache = calibration_cache(args)
            progress = FileProgress(args, args.logs)
            outcomes = ingest.ingest_logs(
                store, progress, frame, tail=args.tail, aircraft=aircraft, cache=cache, progress=progress, columns=columns
            )
        totals = _print_outcomes(args.tail, outcomes, progress)
        if isinstance(progress, ClusterProgress):
            progress.finish()
        print(
            f"gearmon ingest: {args.tail} ({aircraft}): {totals.new} new log(s) with {totals.landings} landing(s), "
            f"{totals.duplicate} duplicate(s), {totals.failed} failed"
            + (f", {totals.removed} removed before (refused)" if totals.removed else "")
            + f"; database {store.path}"
        )
        if totals.new:
            print(status_text(store.status(args.tail)))
    if totals.removed and not totals.failed:
        return StoreError.exit_code
    return TelemetryError.exit_code if totals.failed else 0


def _print_outcomes(tail: str, outcomes: Iterable[Ingested], progress: FileProgress) -> IngestTotals:
    """One line per log as it is stored (stdout) or fails (stderr); the totals."""
    from gearmon.fleet.ingest import IngestTotals

    totals = IngestTotals()
    for outcome in outcomes:
        progress.clear()
        totals.add(outcome)
        result = outcome.result
        if result is None:
            print(f"gearmon ingest: error: {outcome.error}", file=sys.stderr)
        elif result.status == "duplicate":
            print(f"{outcome.path}: already ingested for {result.tail} (same SHA-256); nothing added")
        elif result.status == "removed":
            print(
                f"gearmon ingest: error: {outcome.path} was removed from {result.tail} ({'; '.join(result.notes)}); "
                f"not ingested again: `gearmon restore {result.tail} {outcome.path}` first to take it back",
                file=sys.stderr,
            )
        else:
            flag = f", {result.hard_landings} hard: {tail} needs INSPECT" if result.hard_landings else ""
            print(f"{outcome.path}: {result.landings} landing(s){flag}")
            for note in result.notes:
                print(f"  note: {note}")
    return totals


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``ingest`` to the sub-commands ``sub``."""
    db = db_parent()
    ing = sub.add_parser(
        "ingest",
        parents=[db],
        help="analyze flight logs and store their landings in the fleet history of a tail number",
        description="Analyzes each log as `gearmon analyze --aircraft` does and stores its landings and per-strut "
        "assessments under the tail number, one transaction per log, then advances each strut's tracked health "
        "(Kalman filter). A log already stored (same SHA-256) is skipped and said so; a log that cannot be read gets "
        "one error line and the others are still ingested (exit code 8 when any failed).",
    )
    ing.add_argument("logs", nargs="+", metavar="LOG", help="flight log(s): .tlog, .bin, .ulg or gearmon CSV")
    ing.add_argument(
        "--tail",
        required=True,
        type=tail_option,
        metavar="ID",
        help="tail number (airframe identity) the logs belong to; trimmed and upper-cased (n28pa is N28PA), at most 32 "
        "characters, no control characters",
    )
    ing.add_argument(
        "--aircraft", metavar="NAME|PATH", help="type of a new tail (shipped name or folder); a stored tail keeps its type"
    )
    ing.add_argument(
        "--columns",
        metavar="MAP",
        help="read the logs as CSV exports of another tool through a column map: QUANTITY=COLUMN:UNIT,... "
        "(time, az|nz, p, q, height, climb, armed, ground[:inverted], roll, utc) or a TOML file (docs/readers.md)",
    )
    ing.add_argument("--quiet", action="store_true", help="no progress bar")
    ing.add_argument("--no-cache", action="store_true", help="neither read nor write the calibration cache")
    cluster = ing.add_mutually_exclusive_group()
    cluster.add_argument(
        "--workers",
        type=workers_option,
        metavar="N",
        help="analyse on a local Dask cluster of N worker processes, at most 64 (needs gearmon[scale]; docs/fleet.md)",
    )
    cluster.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="analyse on the running Dask cluster whose scheduler is at ADDRESS, e.g. tcp://HOST:8786 (docs/fleet.md)",
    )
    ing.add_argument(
        "--send-bytes",
        action="store_true",
        help="with --workers/--scheduler: send each log's bytes to its worker (workers without the logs' filesystem)",
    )
    ing.add_argument(
        "--connect-timeout",
        type=positive_float,
        default=10.0,
        metavar="S",
        help="with --scheduler: wait this long for the scheduler and a worker [s] (default 10)",
    )
    ing.set_defaults(func=_cmd_ingest)
