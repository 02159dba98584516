"""``gearmon reproduce`` and ``gearmon calibrate``: the paper's figures and the Id -> zeta2 calibration curves.

Each command's sub-parser sits beside its handler. ``reproduce`` recomputes the paper's quarter-car
results (:mod:`gearmon.report.reproduce`); ``calibrate`` prints the calibration of a linear strut
given by its ratios, or of every strut of an airframe, and can draw it (:mod:`gearmon.report.plots`,
imported only for ``--plot``).
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from gearmon.cli.options import calibration_cache, duration_option, load_airframe, positive_float, positive_int


def _cmd_reproduce(args: argparse.Namespace) -> int:
    """``gearmon reproduce``: the paper's results beside the published values."""
    from gearmon.report.reproduce import format_report, reproduce

    result = reproduce(plots_dir=args.plots)
    print(json.dumps(result, indent=2) if args.json else format_report(result))
    return 0


def _cmd_calibrate_aircraft(args: argparse.Namespace) -> int:
    """``gearmon calibrate --aircraft NAME|PATH``: the calibration of every strut of an airframe."""
    from gearmon.core import assess

    frame = load_airframe(args.aircraft)
    _check_plot(args, [("the airframe definition", str(frame.path))] if frame.path is not None else [])
    cache = calibration_cache(args)
    curves = {}
    for strut in frame.struts:
        car = frame.quarter_car(strut)
        curves[strut.name] = assess.linear_calibration(
            car, duration=args.duration, zeta1=frame.calibration_zeta1, sigmas=frame.calibration_sigma, cache=cache
        )
    if args.plot:
        from gearmon.report.plots import plot_calibrations

        plot_calibrations(curves, args.plot, title=f"{frame.name}: Id -> zeta2 per strut")
    if args.json:
        print(json.dumps({name: cal.to_dict() for name, cal in curves.items()}, indent=2))
        return 0
    for name, cal in curves.items():
        print(f"{name}: mu {cal.mu:.1f}, f_c {cal.omega2 / (2 * math.pi):.2f} Hz, {cal.index.shape[0]} nuisance cases")
        _print_curve(cal, args.every)
    return 0


def _print_curve(cal: Any, every: int) -> None:
    """Print every ``every``-th row of a calibration curve, its cubic fit and its invertible range."""
    start, stop = cal.branch
    index = cal.mean_index[start:stop]
    spread = cal.estimate(index).sigma
    print(f"{'zeta2':>7} {'Id mean':>8} {'Id min':>8} {'Id max':>8} {'sigma(zeta2)':>12}")
    for i, (z, s) in enumerate(zip(cal.grid[start:stop], spread, strict=True)):
        col = cal.index[:, start + i]
        if i % every == 0:
            print(f"{z:7.3f} {index[i]:8.4f} {col.min():8.4f} {col.max():8.4f} {s:12.4f}")
    coef = ", ".join(f"{c:+.5f}" for c in cal.polynomial(3))
    print(f"cubic fit zeta2(Id), c0..c3: {coef}")
    print(f"invertible for Id in [{cal.valid_index_range[0]:.4f}, {cal.valid_index_range[1]:.4f}]")


def _check_plot(args: argparse.Namespace, kept: list[tuple[str, str]]) -> None:
    """``--plot FILE`` may not be the fleet database, the airframe file or any SQLite database."""
    from gearmon.core.outputs import check_outputs
    from gearmon.fleet.store import default_path

    check_outputs({"--plot": args.plot}, inputs=[("the fleet database", str(default_path())), *kept])


def _cmd_calibrate(args: argparse.Namespace) -> int:
    """``gearmon calibrate``: the calibration of a linear strut given by its ratios."""
    from gearmon.core.calibration import calibrate_linear
    from gearmon.core.shock import GaussianPulse

    if args.aircraft:
        return _cmd_calibrate_aircraft(args)
    _check_plot(args, [])

    shocks = [GaussianPulse(V0=args.shock_velocity, sigma=s, tc=max(0.05, 5 * s)) for s in args.shock_sigma]
    cal = calibrate_linear(
        args.mu,
        2 * math.pi * args.tire_frequency,
        2 * math.pi * args.strut_frequency,
        fs=args.fs,
        duration=args.duration,
        shocks=shocks,
    )
    if args.plot:
        from gearmon.report.plots import plot_calibrations

        plot_calibrations({"strut": cal}, args.plot, title="Id -> zeta2")
    if args.json:
        doc: dict[str, Any] = cal.to_dict()
        doc["polynomial_cubic"] = cal.polynomial(3).tolist()
        print(json.dumps(doc, indent=2))
        return 0
    print(
        f"Id -> zeta2 calibration: mu = {args.mu:g}, f1 = {args.tire_frequency:g} Hz, f_c = {args.strut_frequency:g} Hz, "
        f"{args.fs:g} Hz x {args.duration:g} s, {cal.index.shape[0]} nuisance cases"
    )
    _print_curve(cal, args.every)
    return 0


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``reproduce`` and ``calibrate`` to the sub-commands ``sub``."""
    rep = sub.add_parser(
        "reproduce",
        help="recompute the paper's Table 1, eq. (19) and (21) beside the published values",
        description="Recomputes the damping efficiency index of the paper's quarter-car (Table 1, eq. 19 and 21) and "
        "prints it beside the published values; --plots draws Figs. 6-12 (docs/conventions.md, README).",
    )
    rep.add_argument("--json", action="store_true", help="print one JSON object instead of the text report")
    rep.add_argument("--plots", metavar="DIR", help="also draw Figs. 6-12 of the paper as PNG files into DIR")
    rep.set_defaults(func=_cmd_reproduce)

    cal = sub.add_parser(
        "calibrate",
        help="print the Id -> zeta2 calibration curve of a linear strut",
        description="The calibration of the damping efficiency index Id against the strut damping ratio zeta2 of a "
        "linear quarter-car, over the nuisance parameters (tire, shock width); with --aircraft, of every strut of an "
        "airframe, cached (docs/analyze.md).",
    )
    cal.add_argument("--mu", type=positive_float, default=10.0, help="mass ratio M/m, sprung over unsprung [-] (default 10)")
    cal.add_argument("--tire-frequency", type=positive_float, default=10.0, help="tire natural frequency f1 [Hz] (default 10)")
    cal.add_argument(
        "--strut-frequency", type=positive_float, default=1.0, help="suspension frequency f_c = omega2 / 2 pi [Hz] (default 1)"
    )
    cal.add_argument("--fs", type=positive_float, default=1000.0, help="sampling rate of the accelerometers [Hz] (default 1000)")
    cal.add_argument(
        "--duration", type=duration_option, default=15.0, help="record length after touchdown [s] (default 15, at most 120)"
    )
    cal.add_argument("--shock-velocity", type=positive_float, default=1.0, help="shock velocity V0 [m/s] (default 1)")
    cal.add_argument(
        "--shock-sigma",
        type=positive_float,
        nargs="+",
        default=[0.01, 0.02],
        help="Gaussian shock widths sigma spanned [s] (default 0.01 0.02)",
    )
    cal.add_argument("--every", type=positive_int, default=5, help="print every N-th grid row (default 5)")
    cal.add_argument("--json", action="store_true", help="print the whole calibration as one JSON object")
    cal.add_argument(
        "--aircraft", metavar="NAME|PATH", help="calibrate every strut of this airframe instead (uses its file's values; cached)"
    )
    cal.add_argument("--plot", metavar="FILE", help="also draw the curve(s) as a PNG file")
    cal.add_argument("--no-cache", action="store_true", help="neither read nor write the calibration cache")
    cal.set_defaults(func=_cmd_calibrate)
