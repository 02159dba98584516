"""``gearmon report``: the maintenance report of an airframe or of the fleet, as HTML and/or PDF.

The sub-parser and the handler; the report itself (:mod:`gearmon.report`, with matplotlib) is
imported only when the command runs, and a missing plotting extra becomes one error line.
"""

from __future__ import annotations

import argparse

from gearmon.cli.options import calibration_cache, db_parent, tail_option
from gearmon.core.errors import GearmonError


def _cmd_report(args: argparse.Namespace) -> int:
    """``gearmon report TAIL | --fleet``: the maintenance report as HTML and/or PDF."""
    try:
        from gearmon.report import airframe_report, fleet_report
    except ImportError as exc:
        raise GearmonError(f"gearmon report needs its plotting extra ({exc}); pip install 'gearmon[report]'") from None
    from gearmon.fleet.store import open_store

    if not args.out and not args.pdf:
        raise GearmonError("nothing to write: give --out FILE.html and/or --pdf FILE.pdf")
    with open_store(args.db, create=False) as store:
        if args.fleet:
            fleet = fleet_report(store, html=args.out, pdf=args.pdf, page_size=args.paper)
            what = f"fleet overview of {len(fleet.airframes)} airframe(s)"
        else:
            data = airframe_report(
                store, args.tail, html=args.out, pdf=args.pdf, page_size=args.paper, cache=calibration_cache(args)
            )
            what = f"{args.tail}: {data.status.status}, {data.status.landings} landing(s)"
    print(f"{what} -> {', '.join(str(p) for p in (args.out, args.pdf) if p)}")
    return 0


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``report`` to the sub-commands ``sub``."""
    db = db_parent()
    rpt = sub.add_parser(
        "report",
        parents=[db],
        help="maintenance report of an airframe (or the fleet) as a self-contained HTML file and/or PDF",
        description="One airframe's maintenance report: status and recommended action per strut, the health trend with "
        "the Kalman 1-sigma band, service threshold and forecast, the latest landing's raw and band-pass filtered "
        "accelerations (re-read from its log), the calibration curve with the airframe's landings, the landings "
        "table, hard landings and data-quality notes. Plots are embedded: the HTML needs no network and prints on "
        "A4 and Letter. With --fleet: every airframe, worst first. Exit 9 for an unknown tail or a missing "
        "database (docs/report.md).",
    )
    which = rpt.add_mutually_exclusive_group(required=True)
    which.add_argument("tail", nargs="?", type=tail_option, metavar="TAIL", help="the airframe (trimmed, upper case)")
    which.add_argument("--fleet", action="store_true", help="an overview of every airframe instead of one")
    rpt.add_argument("--out", metavar="FILE.html", help="write the HTML report to FILE.html")
    rpt.add_argument("--pdf", metavar="FILE.pdf", help="also (or only) write it as a PDF (needs WeasyPrint: gearmon[report])")
    rpt.add_argument("--paper", choices=("a4", "letter"), default="a4", help="page size of the PDF (default a4)")
    rpt.add_argument("--no-cache", action="store_true", help="neither read nor write the calibration cache")
    rpt.set_defaults(func=_cmd_report)
