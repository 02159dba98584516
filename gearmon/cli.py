"""The ``gearmon`` command: parse, call the library, format, map errors to exit codes.

Sub-commands:

* ``gearmon reproduce [--json] [--plots DIR]``: recompute the paper (Table 1, eq. 19 and 21, Figs. 6-12);
* ``gearmon calibrate``: the ``Id -> zeta2`` calibration of a strut given by its ratios.

Every :class:`gearmon.errors.GearmonError` becomes a one-line message on stderr and its class's
exit code; nothing else is caught.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from gearmon import __version__
from gearmon.errors import GearmonError


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from gearmon.reproduce import format_report, reproduce

    result = reproduce(plots_dir=args.plots)
    print(json.dumps(result, indent=2) if args.json else format_report(result))
    return 0


def _cmd_calibrate(args: argparse.Namespace) -> int:
    from gearmon.calibration import calibrate_linear
    from gearmon.shock import GaussianPulse

    shocks = [GaussianPulse(V0=args.shock_velocity, sigma=s, tc=max(0.05, 5 * s)) for s in args.shock_sigma]
    cal = calibrate_linear(
        args.mu,
        2 * math.pi * args.tire_frequency,
        2 * math.pi * args.strut_frequency,
        fs=args.fs,
        duration=args.duration,
        shocks=shocks,
    )
    start, stop = cal.branch
    index = cal.mean_index[start:stop]
    spread = cal.estimate(index).sigma
    if args.json:
        doc: dict[str, Any] = cal.to_dict()
        doc["polynomial_cubic"] = cal.polynomial(3).tolist()
        print(json.dumps(doc, indent=2))
        return 0
    print(
        f"Id -> zeta2 calibration: mu = {args.mu:g}, f1 = {args.tire_frequency:g} Hz, f_c = {args.strut_frequency:g} Hz, "
        f"{args.fs:g} Hz x {args.duration:g} s, {cal.index.shape[0]} nuisance cases"
    )
    print(f"{'zeta2':>7} {'Id mean':>8} {'Id min':>8} {'Id max':>8} {'sigma(zeta2)':>12}")
    for i, (z, s) in enumerate(zip(cal.grid[start:stop], spread, strict=True)):
        col = cal.index[:, start + i]
        if i % args.every == 0:
            print(f"{z:7.3f} {index[i]:8.4f} {col.min():8.4f} {col.max():8.4f} {s:12.4f}")
    coef = ", ".join(f"{c:+.5f}" for c in cal.polynomial(3))
    print(f"cubic fit zeta2(Id), c0..c3: {coef}")
    print(f"invertible for Id in [{cal.valid_index_range[0]:.4f}, {cal.valid_index_range[1]:.4f}]")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``gearmon`` (shared by ``main`` and the docs)."""
    parser = argparse.ArgumentParser(
        prog="gearmon",
        description="Landing-gear shock-absorber health from touchdown accelerations (damping efficiency index).",
    )
    parser.add_argument("--version", action="version", version=f"gearmon {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    rep = sub.add_parser("reproduce", help="recompute the paper's Table 1, eq. (19) and (21) beside the published values")
    rep.add_argument("--json", action="store_true", help="print one JSON object instead of the text report")
    rep.add_argument("--plots", metavar="DIR", help="also draw Figs. 6-12 of the paper as PNG files into DIR")
    rep.set_defaults(func=_cmd_reproduce)

    cal = sub.add_parser("calibrate", help="print the Id -> zeta2 calibration curve of a linear strut")
    cal.add_argument("--mu", type=_positive_float, default=10.0, help="mass ratio M/m, sprung over unsprung [-] (default 10)")
    cal.add_argument("--tire-frequency", type=_positive_float, default=10.0, help="tire natural frequency f1 [Hz] (default 10)")
    cal.add_argument(
        "--strut-frequency", type=_positive_float, default=1.0, help="suspension frequency f_c = omega2 / 2 pi [Hz] (default 1)"
    )
    cal.add_argument("--fs", type=_positive_float, default=1000.0, help="sampling rate of the accelerometers [Hz] (default 1000)")
    cal.add_argument("--duration", type=_positive_float, default=15.0, help="record length after touchdown [s] (default 15)")
    cal.add_argument("--shock-velocity", type=_positive_float, default=1.0, help="shock velocity V0 [m/s] (default 1)")
    cal.add_argument(
        "--shock-sigma",
        type=_positive_float,
        nargs="+",
        default=[0.01, 0.02],
        help="Gaussian shock widths sigma spanned [s] (default 0.01 0.02)",
    )
    cal.add_argument("--every", type=int, default=5, help="print every N-th grid row (default 5)")
    cal.add_argument("--json", action="store_true", help="print the whole calibration as one JSON object")
    cal.set_defaults(func=_cmd_calibrate)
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


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
