"""``gearmon watch``: every landing of a live MAVLink link, assessed as it happens.

The sub-parser and the handler: with ``--tail`` the fleet store is opened and checked before
listening (:func:`gearmon.fleet.ingest.open_tail`), then :func:`gearmon.live.watch.watch` (imported
when the command runs) yields the link's events, printed as text lines or JSON lines.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from gearmon.cli.options import calibration_cache, db_parent, load_airframe, positive_float, positive_int, tail_option


def _cmd_watch(args: argparse.Namespace) -> int:
    """``gearmon watch CONNECTION``: with ``--tail``, the store is opened and checked before listening."""
    import contextlib

    from gearmon.core.errors import StoreError
    from gearmon.fleet.ingest import open_tail
    from gearmon.live.watch import watch

    if args.columns:
        return _follow(args)
    with contextlib.ExitStack() as stack:
        store: Any = None
        aircraft = args.aircraft
        if args.tail:
            store, aircraft = open_tail(args.db, args.tail, aircraft)  # before listening, not at the first landing
            stack.enter_context(store)
        elif args.db:
            raise StoreError("--db is the fleet database for --tail: give --tail ID too")
        frame = load_airframe(aircraft) if aircraft else None
        events = watch(
            args.connection,
            frame,
            silence=args.silence,
            timeout=args.timeout,
            max_landings=args.max_landings,
            cache=calibration_cache(args) if frame else None,
            buffer_span=args.buffer,
            store=store,
            tail=args.tail,
            aircraft=aircraft,
        )
        return _watch_output(args, events)


def _follow(args: argparse.Namespace) -> int:
    """``gearmon watch --columns MAP FILE``: follow a growing CSV export (:mod:`gearmon.live.follow`)."""
    from gearmon.core.errors import ParameterError
    from gearmon.live.follow import follow
    from gearmon.telemetry.columns import parse_columns

    if args.tail or args.db:
        raise ParameterError("--columns follows a CSV export: store it afterwards with `gearmon ingest --columns`, not --tail")
    columns = parse_columns(args.columns)
    frame = load_airframe(args.aircraft) if args.aircraft else None
    events = follow(
        args.connection,
        columns,
        frame,
        timeout=args.timeout,
        max_landings=args.max_landings,
        cache=calibration_cache(args) if frame else None,
    )
    return _watch_output(args, events)


def _watch_output(args: argparse.Namespace, events: Any) -> int:
    """Print the events of the link as they come; Ctrl-C ends with exit code 130."""
    try:
        for event in events:
            if event.kind in ("connected", "link_lost", "link_back", "error"):
                print(f"gearmon watch: {event.message}", file=sys.stderr, flush=True)
            elif event.kind == "end" and not args.json:
                print(f"gearmon watch: {event.message}", file=sys.stderr, flush=True)
            if args.json:
                print(json.dumps(event.to_dict()), flush=True)
            elif event.kind == "landing":
                print(event.message, flush=True)
    except KeyboardInterrupt:
        events.close()
        print("gearmon watch: interrupted", file=sys.stderr)
        return 130
    return 0


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``watch`` to the sub-commands ``sub``."""
    db = db_parent()
    wat = sub.add_parser(
        "watch",
        parents=[db],
        help="assess every landing of a live MAVLink link as it happens",
        description="Listens to a MAVLink link (pymavlink connection string), keeps the frames of the current boot of "
        "the autopilot and, one record length after each touchdown (land event, disarm or CG impact), prints the "
        "landing's assessment: the numbers gearmon analyze gives for the same frames. Link loss (no frame for "
        "--silence s) and its return are said on stderr; the link is reopened. Rejected frames are counted. "
        "Ctrl-C stops (exit 130). JSON lines: docs/watch.md.",
    )
    wat.add_argument("connection", metavar="CONNECTION", help="udpin:HOST:PORT, udp:HOST:PORT, tcp:HOST:PORT or a serial device")
    wat.add_argument(
        "--aircraft",
        metavar="NAME|PATH",
        help="airframe (shipped name or folder holding gearmon.toml), as for analyze; without it no strut is assessed",
    )
    wat.add_argument("--json", action="store_true", help="print one JSON object per line and event (docs/watch.md)")
    wat.add_argument("--max-landings", type=positive_int, metavar="N", help="stop after N landings")
    wat.add_argument(
        "--timeout", type=positive_float, metavar="S", help="stop after S seconds [s], analysing what is pending first"
    )
    wat.add_argument(
        "--silence", type=positive_float, default=5.0, metavar="S", help="no frame for S s: link lost [s] (default 5)"
    )
    wat.add_argument(
        "--buffer", type=positive_float, default=600.0, metavar="S", help="autopilot clock kept per boot [s] (default 600)"
    )
    wat.add_argument(
        "--tail",
        type=tail_option,
        metavar="ID",
        help="ingest each landing into the fleet store under this tail number (trimmed, upper case)",
    )
    wat.add_argument(
        "--columns",
        metavar="MAP",
        help="CONNECTION is a CSV flight-data export being written: follow it through this column map (as for "
        "`analyze --columns`, docs/readers.md) and report each landing once its record is in",
    )
    wat.add_argument("--no-cache", action="store_true", help="neither read nor write the calibration cache")
    wat.set_defaults(func=_cmd_watch)
