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

from gearmon import __version__
from gearmon.cli import aircraft, analyze, docs, export, fleet, ingest, paper, report, simulate, watch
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
    export.add_parser(sub)
    docs.add_parser(sub)
    return parser


#: Options whose value is a file the command writes: their folder is checked before any work.
OUTPUT_OPTIONS = {"out": "--out", "pdf": "--pdf", "tlog": "--tlog", "csv": "--csv", "plot": "--plot"}


def _undecodable(argv: Sequence[str]) -> str | None:
    """One error line for the first argument that is not valid UTF-8 (Python keeps its bytes as lone surrogates)."""
    for i, arg in enumerate(argv, 1):
        try:
            arg.encode("utf-8")
        except UnicodeEncodeError as exc:
            raw = arg.encode("utf-8", "surrogateescape")[exc.start : exc.start + 1]
            byte = f"0x{raw[0]:02x}" if raw else "?"
            return (
                f"gearmon: error: argument {i} is not valid UTF-8 text (byte {byte} at character {exc.start}); give it in UTF-8"
            )
    return None


def _check_output_folders(args: argparse.Namespace) -> None:
    """Refuse an output whose folder does not exist or is not a folder, before the work (``--tlog``, ``--out`` ...)."""
    from pathlib import Path

    from gearmon.core.errors import OutputError

    for dest, option in OUTPUT_OPTIONS.items():
        value = getattr(args, dest, None)
        if not isinstance(value, str) or not value:
            continue
        folder = Path(value).expanduser().parent
        if "{" in str(folder):  # --tlog 'day-{n}/x.tlog': the series numbers folders as well; checked when written
            continue
        if not folder.exists():
            raise OutputError(f"{option} {value}: the folder {folder} does not exist; create it first")
        if not folder.is_dir():
            raise OutputError(f"{option} {value}: {folder} is not a folder")


def _interrupted(command: str) -> int:
    """Ctrl-C: one line on stderr; what was committed before stays (each log and output is written whole or not at all)."""
    if sys.stderr.isatty():
        print(file=sys.stderr)  # end a progress bar's line
    print(f"gearmon {command}: interrupted (Ctrl-C); work completed before it is kept, nothing half-written", file=sys.stderr)
    return 130  # 128 + SIGINT, as a shell reports a command ended by it


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``gearmon``; returns the exit code (0 on success, 130 after Ctrl-C)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    command = next((a for a in argv if not a.startswith("-")), "")
    try:
        bad = _undecodable(argv)
        if bad is not None:
            print(bad, file=sys.stderr)
            return 2
        args = build_parser().parse_args(argv)
        command = args.command
        import numpy as np

        np.seterr(all="ignore")
        _check_output_folders(args)
        return int(args.func(args))
    except GearmonError as exc:
        print(f"gearmon {command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        return _interrupted(command)
    except BrokenPipeError:  # `gearmon history TAIL | head`: the reader left; no traceback, no further output
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141  # 128 + SIGPIPE, as a shell reports a command ended by it


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
