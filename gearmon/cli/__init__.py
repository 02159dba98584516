"""The ``gearmon`` command: parse, call the library, format, map errors to exit codes.

Sub-commands, one module each beside its sub-parser:

* ``gearmon reproduce [--json] [--plots DIR]``: recompute the paper (Table 1, eq. 19 and 21, Figs. 6-12);
* ``gearmon calibrate``: the ``Id -> zeta2`` calibration of a strut given by its ratios, or of every
  strut of an airframe (``--aircraft``) (both :mod:`gearmon.cli.paper`);
* ``gearmon simulate --sink-rate 2``: a JSBSim landing with every strut assessed (:mod:`gearmon.cli.simulate`);
* ``gearmon analyze LOG... [--aircraft NAME|PATH] [--json]``: every landing in flight logs, each strut assessed
  (:mod:`gearmon.cli.analyze`);
* ``gearmon ingest LOG... --tail ID`` (:mod:`gearmon.cli.ingest`), ``gearmon status [TAIL]``, ``gearmon history TAIL``,
  ``gearmon ack TAIL``, ``service``, ``remove``, ``db copy`` (:mod:`gearmon.cli.fleet`): the fleet history
  (``gearmon.fleet.store``) and each strut's tracked health (``gearmon.fleet.tracking``);
* ``gearmon watch CONNECTION [--aircraft NAME|PATH] [--json]``: every landing of a live MAVLink link, as it happens
  (:mod:`gearmon.cli.watch`);
* ``gearmon report TAIL --out FILE.html [--pdf FILE.pdf]``, ``gearmon report --fleet``: the maintenance report
  (``gearmon.report``, :mod:`gearmon.cli.report`);
* ``gearmon aircraft list`` / ``gearmon aircraft show NAME``: the airframe definitions (:mod:`gearmon.cli.aircraft`);
* ``gearmon docs [TOPIC]``: where the documentation is (:mod:`gearmon.cli.docs`).

Text formatting shared by the commands is in :mod:`gearmon.cli.format`, option types in
:mod:`gearmon.cli.options`, the progress bars in :mod:`gearmon.cli.progress`. Building the parser
imports no library module beyond :mod:`gearmon.core.errors`: each handler imports what it needs.

Every :class:`gearmon.core.errors.GearmonError` becomes a one-line message on stderr and its class's
exit code; nothing else is caught.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np

from gearmon import __version__
from gearmon.cli import aircraft, analyze, docs, fleet, ingest, paper, report, simulate, watch
from gearmon.cli.progress import PROGRESS_BYTES
from gearmon.core.errors import GearmonError

__all__ = ["PROGRESS_BYTES", "build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``gearmon`` (shared by ``main`` and the docs)."""
    parser = argparse.ArgumentParser(
        prog="gearmon",
        description="Landing-gear shock-absorber health from touchdown accelerations (damping efficiency index).",
    )
    parser.add_argument("--version", action="version", version=f"gearmon {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    paper.add_parser(sub)  # reproduce, calibrate
    simulate.add_parser(sub)
    analyze.add_parser(sub)
    ingest.add_parser(sub)
    fleet.add_parser(sub)  # status, history, ack, service, remove
    watch.add_parser(sub)
    report.add_parser(sub)
    aircraft.add_parser(sub)
    fleet.add_db_parser(sub)  # db copy
    docs.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``gearmon``; returns the exit code (0 on success)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    np.seterr(all="ignore")
    try:
        return int(args.func(args))
    except GearmonError as exc:
        print(f"gearmon {args.command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except BrokenPipeError:  # `gearmon history TAIL | head`: the reader left; no traceback, no further output
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141  # 128 + SIGPIPE, as a shell reports a command ended by it


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
