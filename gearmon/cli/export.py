"""``gearmon export``: the fleet store's findings for a maintenance system (:mod:`gearmon.fleet.export`)."""

from __future__ import annotations

import argparse
import sys

from gearmon.cli.options import db_parent, tail_option, utc_option


def _cmd_export(args: argparse.Namespace) -> int:
    """``gearmon export TAIL|--fleet --format csv|json [--since ISO8601] [--out FILE]``."""
    from gearmon.core.errors import OutputError
    from gearmon.core.outputs import atomic_write, check_outputs
    from gearmon.fleet.export import findings, render
    from gearmon.fleet.store import open_store

    if (args.tail is None) == (not args.fleet):
        raise OutputError("give one TAIL or --fleet (every airframe), not both and not neither")
    with open_store(args.db, create=False) as store:
        if args.out is not None:
            inputs = [("the fleet database", str(store.path))] + [("a stored log", p) for p in store.log_paths()]
            check_outputs({"--out": args.out}, inputs=inputs)
        tails = store.tails() if args.fleet else [args.tail]
        records = findings(store, tails, since=args.since, organization=args.organization)
    content = render(records, args.format)
    if args.out is None:
        sys.stdout.write(content.decode())
        return 0
    atomic_write(args.out, lambda f: f.write(content), "the export")
    print(f"{args.out}: {len(records)} finding(s) of {len(tails)} airframe(s), {args.format}", file=sys.stderr)
    return 0


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``export`` to the sub-commands ``sub``."""
    exp = sub.add_parser(
        "export",
        parents=[db_parent()],
        help="findings (hard landings, struts to service or inspect) as ATA Spec 2000 ch. 11-style records",
        description="One record per finding of the fleet store: airframe, date, landing, strut, ATA chapter, finding, "
        "value with its interval, rule, recommended action and the source log's SHA-256, in the layout of ATA Spec "
        "2000 chapter 11's logbook and event records. Stable column names (docs/fleet.md, 'Export'); the same database "
        "exports the same bytes. --out is written atomically and never onto the database or a stored log.",
    )
    exp.add_argument("tail", nargs="?", type=tail_option, metavar="TAIL", help="one airframe (trimmed, upper case)")
    exp.add_argument("--fleet", action="store_true", help="every airframe of the database")
    exp.add_argument("--format", choices=("csv", "json"), default="csv", help="csv (default) or json")
    exp.add_argument("--since", type=utc_option, metavar="ISO8601", help="only landings at or after this UTC")
    exp.add_argument("--organization", default="ZZZZZ", metavar="CODE", help="reporting organisation code (default ZZZZZ: none)")
    exp.add_argument("--out", metavar="FILE", help="write here (atomically) instead of standard output")
    exp.set_defaults(func=_cmd_export)
