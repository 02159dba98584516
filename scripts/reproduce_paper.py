#!/usr/bin/env python
"""Recompute the seed paper (Table 1, eq. 19, eq. 21, Fig. 11) with gearmon and compare with it.

A thin command line over :func:`gearmon.report.reproduce.reproduce`: parse, call, format, map library errors
to a clean exit.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from gearmon.core.errors import GearmonError

DESCRIPTION = """\
Recompute the numerical results of Sireteanu, Mitu & Ghita, "Condition monitoring of vehicle
dampers using shock excitation", with the gearmon library and set them beside the published values:
Table 1 (damping efficiency index Id, eq. 16), the cubic eq. (19) zeta2(Id~), the quadratics of
eq. (21) for damper exponents alpha = 1, 0.5, 2, and the Fig. 11 linearization velocity.

By default a text report is printed; --json prints the same results as one JSON object instead.
--plots DIR also writes Figs. 6-12 as PNG files into DIR (created if missing). Takes a few seconds.
"""

EPILOG = """\
exit status: 0 on success; on a gearmon error the message is printed to stderr and the exit code is
that of the error class (1 GearmonError, 2 ParameterError, 3 SignalError, 4 SamplingError,
5 CalibrationRangeError); 1 when the figure directory cannot be written.

examples:
  scripts/reproduce_paper.py
  scripts/reproduce_paper.py --json > paper.json
  scripts/reproduce_paper.py --plots /tmp/figs
"""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the command."""
    parser = argparse.ArgumentParser(
        prog="reproduce_paper.py",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object (the results) on stdout and nothing else")
    parser.add_argument("--plots", metavar="DIR", help="write the PNG figures (Figs. 6-12) into DIR, creating it")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        from gearmon.report.reproduce import format_report, reproduce

        result = reproduce(plots_dir=args.plots)
        text = json.dumps(result, allow_nan=False) if args.json else format_report(result)
    except GearmonError as exc:
        print(f"reproduce_paper.py: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except OSError as exc:
        print(f"reproduce_paper.py: error: cannot write the figures: {exc}", file=sys.stderr)
        return 1
    except ValueError as exc:  # json.dumps(allow_nan=False) on a non-finite result
        print(f"reproduce_paper.py: error: the results are not valid JSON: {exc}", file=sys.stderr)
        return 1
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
