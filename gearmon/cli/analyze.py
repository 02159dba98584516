"""``gearmon analyze``: every landing in flight logs, each strut assessed.

The sub-parser and the handler, which reads each log with :func:`gearmon.pipeline.analyze.analyze_log`
(imported when the command runs; it never loads JSBSim), prints one report per log or one JSON
document, and gives one error line for a log that cannot be read while the others go on.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from gearmon.cli.format import analyze_text
from gearmon.cli.options import calibration_cache, load_airframe
from gearmon.cli.progress import FileProgress
from gearmon.core.errors import GearmonError


def _cmd_analyze(args: argparse.Namespace) -> int:
    """``gearmon analyze LOG...``: every log analysed, one error line for a log that cannot be read."""
    from gearmon.core.errors import TelemetryError
    from gearmon.fleet.location import check_log_file
    from gearmon.pipeline.analyze import analyze_log

    frame = load_airframe(args.aircraft) if args.aircraft else None
    columns = None
    if args.columns:
        from gearmon.telemetry.columns import parse_columns

        columns = parse_columns(args.columns)  # a bad map: one error line, exit 8, before any log
    cache = calibration_cache(args) if frame else None
    docs: list[dict[str, Any]] = []
    failed = 0
    progress = FileProgress(args, args.logs)
    for path in progress:
        try:
            try:
                check_log_file(path)
            except OSError as exc:
                raise TelemetryError(f"cannot read the log {path}: {exc.strerror or exc}") from None
            doc = analyze_log(
                path,
                frame,
                cache=cache,
                progress=progress,
                cg_only=args.cg_only,
                columns=columns,
                airframe_model=args.airframe_model,
            ).to_dict()
        except GearmonError as exc:
            failed += 1
            doc = {"path": str(path), "error": str(exc)}
            progress.clear()
            print(f"gearmon analyze: error: {exc}", file=sys.stderr)
        docs.append(doc)
        if not args.json and "error" not in doc:
            progress.clear()
            print(analyze_text(doc))
    if args.json:
        print(json.dumps({"aircraft": frame.name if frame else None, "logs": docs}, indent=2))
    if failed:
        return TelemetryError.exit_code
    return 0


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``analyze`` to the sub-commands ``sub``."""
    ana = sub.add_parser(
        "analyze",
        help="find every landing in flight logs and assess each strut",
        description="Reads MAVLink .tlog, ArduPilot DataFlash .bin, PX4 .ulg logs and gearmon CSV tables (the format is "
        "recognised from the content), finds every touchdown (the impact, confirmed by the log's land, arm and disarm "
        "events), reports its sink rate, peak load factor and hard-landing verdict and, with --aircraft, each strut's "
        "damping index, zeta2, health and suspension frequency. A log that cannot be read gets one error line; the "
        "others are still analyzed (exit code 8 when any failed). JSON keys: docs/analyze.md.",
    )
    ana.add_argument("logs", nargs="+", metavar="LOG", help="flight log(s)")
    ana.add_argument(
        "--aircraft",
        metavar="NAME|PATH",
        help="airframe (shipped name or folder holding gearmon.toml): gear streams, strut models, thresholds; "
        "without it only landings and hard-landing figures (generic thresholds)",
    )
    ana.add_argument("--json", action="store_true", help="print one JSON object (docs/analyze.md) instead of the report")
    ana.add_argument(
        "--cg-only",
        action="store_true",
        help="identify every strut from the CG IMU alone, ignoring gear streams (struts whose gear stream is not in "
        "the log are identified so anyway; docs/cg_only.md)",
    )
    ana.add_argument(
        "--airframe-model",
        choices=("quarter-car", "rigid"),
        default="quarter-car",
        help="two-accelerometer path: each strut its own quarter car on its static share (default), or the rigid "
        "airframe (the struts' forces from its motion, the inertias of the airframe file or its JSBSim model, the "
        "log's attitude; still being validated: docs/identification.md, 'The rigid airframe')",
    )
    ana.add_argument(
        "--columns",
        metavar="MAP|FILE",
        help="read the logs as CSV exports of another tool through a column map, units per column: "
        "time=COL:s|ms|us,nz=COL:g (or az=, body z down),q=COL:deg/s,p=COL:deg/s,height=COL:ft[,climb=COL:ft/min,...], "
        "or a TOML file with a [columns] table (docs/readers.md)",
    )
    ana.add_argument("--quiet", action="store_true", help="no progress bar")
    ana.add_argument("--no-cache", action="store_true", help="neither read nor write the calibration cache")
    ana.set_defaults(func=_cmd_analyze)
