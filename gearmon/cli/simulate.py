"""``gearmon simulate``: a JSBSim landing (or a series of them) with every strut assessed.

The sub-parser, its option types (``STRUT=FRACTION``, ``STRUT=FROM:TO``, the noise seed), the
per-strut choices of ``--health``, ``--stiffness`` and ``--wear``, the checked output files of a
series and the handler. JSBSim (:mod:`gearmon.sim.landing`) is imported only when a landing is
simulated or an option's range is checked.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from gearmon.cli.format import series_table, simulate_table
from gearmon.cli.options import (
    calibration_cache,
    duration_option,
    load_airframe,
    nonnegative_float,
    positive_float,
    positive_int,
    progress_message,
    series_option,
    utc_option,
)
from gearmon.core.errors import GearmonError


def _fraction_pair(text: str) -> tuple[str, float]:
    """``STRUT=FRACTION`` of ``--health`` / ``--stiffness``, the fraction in ``landing.FRACTION_RANGE``."""
    from gearmon.sim.landing import FRACTION_RANGE

    lo, hi = FRACTION_RANGE
    name, sep, value = text.partition("=")
    try:
        fraction = float(value)
    except ValueError:
        fraction = math.nan
    if not sep or not name or not (math.isfinite(fraction) and lo <= fraction <= hi):
        raise argparse.ArgumentTypeError(f"expected STRUT=FRACTION with {lo:g} <= FRACTION <= {hi:g}, got {text!r}")
    return name, fraction


def _per_strut(frame: Any, pairs: Sequence[tuple[str, float]] | None, option: str) -> dict[str, float]:
    """Strut fractions from ``--health`` / ``--stiffness`` pairs; ``main`` (any name ending ``_main``,
    or whatever suffix is given) and ``all`` name several struts."""
    from gearmon.core.errors import ParameterError

    names = [s.name for s in frame.struts]
    out: dict[str, float] = {}
    for name, value in pairs or []:
        if name in names:
            chosen = [name]
        elif name == "all":
            chosen = names
        else:
            chosen = [n for n in names if n.endswith("_" + name)]
        if not chosen:
            raise ParameterError(
                f"{option} {name}={value:g}: {frame.name} has no strut {name!r}; struts are {', '.join(names)} "
                "(or 'all', or a suffix such as 'main')"
            )
        out.update(dict.fromkeys(chosen, value))
    return out


def _wear_option(text: str) -> tuple[str, float, float]:
    """``STRUT=FROM:TO`` of ``--wear``, both healths in ``landing.FRACTION_RANGE``."""
    from gearmon.sim.landing import FRACTION_RANGE

    lo, hi = FRACTION_RANGE
    name, sep, span = text.partition("=")
    first, colon, last = span.partition(":")
    try:
        a, b = float(first), float(last)
    except ValueError:
        a = b = math.nan
    if not (sep and colon and name and all(math.isfinite(v) and lo <= v <= hi for v in (a, b))):
        raise argparse.ArgumentTypeError(f"expected STRUT=FROM:TO with {lo:g} <= FROM, TO <= {hi:g}, got {text!r}")
    return name, a, b


def _stream_value(text: str) -> tuple[str, float]:
    """``STREAM=VALUE`` of ``--skew`` (milliseconds) and ``--gain`` (a factor): a finite number."""
    name, sep, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = math.nan
    if not sep or not name or not math.isfinite(number):
        raise argparse.ArgumentTypeError(f"expected STREAM=NUMBER (STREAM: imu, gear, fuselage or a strut), got {text!r}")
    return name, number


def _coupled_options(args: argparse.Namespace) -> dict[str, Any]:
    """The coupled world's keyword arguments from ``--skew``, ``--gain``, ``--friction``, ``--rebound``;
    those options given in the quarter-car world are an error (its struts do not move the airframe)."""
    given = [
        o
        for o, v in (("--skew", args.skew), ("--gain", args.gain), ("--friction", args.friction), ("--rebound", args.rebound))
        if v
    ]
    if args.world != "coupled":
        if given:
            names = ", ".join(given)
            raise GearmonError(f"{names}: only with --world coupled (the quarter-car world has no such sensors or seals)")
        return {}
    return {
        "skew": {name: ms * 1e-3 for name, ms in args.skew or []},
        "gain": dict(args.gain or []),
        "friction": args.friction or 0.0,
        "rebound": args.rebound or 1.0,
    }


def _seed_option(text: str) -> int:
    """``type=`` of ``--seed``: a whole number from 0 to 2^32 - 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 0 <= value < 2**32:
        raise argparse.ArgumentTypeError(f"expected a seed from 0 to {2**32 - 1}, got {text!r}")
    return value


def _numbered(pattern: str | None, number: int, count: int) -> str | None:
    """The file of landing ``number`` of a series: ``{n}`` in ``pattern`` replaced, else ``-NN`` before the suffix."""
    if pattern is None:
        return None
    tag = f"{number:0{len(str(count))}d}"
    if "{n}" in pattern:
        return pattern.replace("{n}", tag)
    path = Path(pattern)
    return str(path.with_name(f"{path.stem}-{tag}{path.suffix}"))


def _simulate_outputs(args: argparse.Namespace, frame: Any, count: int) -> list[tuple[str | None, str | None]]:
    """(tlog, csv) per landing, checked: no output is the fleet database, the airframe file or another output."""
    from gearmon.core.outputs import check_outputs
    from gearmon.fleet.store import default_path

    if not args.series:
        files = [(args.tlog, args.csv)]
    else:
        files = [(_numbered(args.tlog, k, count), _numbered(args.csv, k, count)) for k in range(1, count + 1)]
    if (
        count > 1
        and (args.tlog or args.csv)
        and len({f for pair in files for f in pair if f}) < sum(1 for pair in files for f in pair if f)
    ):
        raise GearmonError("the --series file names collide: put {n} in --tlog/--csv or use different names")
    outputs: dict[str, str | None] = {}
    for k, (tlog, csv) in enumerate(files, 1):
        label = f" (landing {k})" if count > 1 else ""
        outputs[f"--tlog{label}"] = tlog
        outputs[f"--csv{label}"] = csv
    kept = [("the fleet database", str(default_path()))]
    if frame.path is not None:
        kept.append(("the airframe definition", str(frame.path)))
    check_outputs(outputs, inputs=kept)
    return files


def _cmd_simulate(args: argparse.Namespace) -> int:
    """``gearmon simulate``: one JSBSim landing, or ``--series N`` of them, with every strut assessed."""
    import datetime

    from gearmon.sim.landing import assess_landing, simulate_landing, to_dict

    frame = load_airframe(args.aircraft)
    coupled = _coupled_options(args)
    unknown = [s.name for s in frame.struts if not s.damper_known]
    if unknown:
        raise GearmonError(
            f"{frame.path}: strut(s) {', '.join(unknown)} give no damper_a2: a simulation needs the damper; simulate an "
            "airframe that gives it (analysis learns the health of these struts from their first landings instead)"
        )
    noise = 0.0 if args.noise is None else (frame.noise_rms if args.noise < 0 else args.noise)
    count = args.series or 1
    if args.wear and not args.series:
        raise GearmonError("--wear STRUT=FROM:TO needs --series N (the landings to wear over)")
    files = _simulate_outputs(args, frame, count)
    # now, to the whole second (the boot_utc the JSON gives is then the boot time exactly)
    boot = float(math.floor(datetime.datetime.now(datetime.UTC).timestamp())) if args.utc is None else args.utc
    health = _per_strut(frame, args.health, "--health")
    wear: dict[str, tuple[float, float]] = {}
    for name, a, b in args.wear or []:  # 'main', 'all' and suffixes name several struts, as for --health
        wear.update(dict.fromkeys(_per_strut(frame, [(name, a)], "--wear"), (a, b)))
    stiffness = _per_strut(frame, args.stiffness, "--stiffness")
    cache = calibration_cache(args)
    docs: list[dict[str, Any]] = []
    run = None
    for k in range(count):
        fraction = k / (count - 1) if count > 1 else 0.0
        healths = health | {n: a + (b - a) * fraction for n, (a, b) in wear.items()}
        progress_message(
            args,
            f"JSBSim touchdown of {frame.jsbsim_model} at {args.sink_rate:g} m/s" + (f", {k + 1}/{count}" if count > 1 else ""),
        )
        common = {
            "sink_rate": args.sink_rate,
            "speed": args.speed,
            "mass": args.weight,
            "health": healths,
            "stiffness": stiffness,
            "noise": noise,
            "seed": args.seed + k,
            "duration": args.duration,
        }
        if args.world == "coupled":  # the struts carry the airframe: every landing is flown anew
            from gearmon.sim.coupled_landing import coupled_landing

            landing = coupled_landing(frame, **common, **coupled)
        else:  # one JSBSim run for the series: the oleo models do not feed back into it
            landing = simulate_landing(frame, **common, run=run)
            run = landing.run
        progress_message(args, "assessing the struts (calibrations are cached)")
        doc = to_dict(landing, assess_landing(landing, cache=cache))
        start = boot + k * args.interval
        doc["boot_utc"] = datetime.datetime.fromtimestamp(start, datetime.UTC).isoformat(timespec="microseconds")
        tlog, csv = files[k]
        if tlog or csv or args.bin:
            from gearmon.sim.synthetic import flight_record
            from gearmon.telemetry.writer import write_csv, write_tlog

            record = flight_record(landing, boot_time_utc=start)
            if args.bin:  # issue 25: a DataFlash log as ArduPilot writes it (docs/readers.md)
                from gearmon.telemetry.dataflash_writer import BatchSampler, write_dataflash

                sampler = BatchSampler(count=args.batch_sampler) if args.batch_sampler else None
                path = _numbered(args.bin, k + 1, count) if args.series else args.bin
                doc["bin"] = write_dataflash(str(path), record, batch=sampler, raw_imu=args.raw_imu).to_dict()
            if tlog:
                doc["tlog"] = write_tlog(tlog, record).to_dict()
            if csv:
                doc["csv"] = str(write_csv(csv, record))
        docs.append(doc)
    if args.series:
        print(json.dumps({"series": docs}, indent=2) if args.json else series_table(docs))
    else:
        print(json.dumps(docs[0], indent=2) if args.json else simulate_table(docs[0]))
    return 0


def _add_output_options(sim: argparse.ArgumentParser) -> None:
    """The files a landing is written to: ``--tlog``, ``--csv``, ``--bin`` and its DataFlash options."""
    sim.add_argument("--tlog", metavar="PATH", help="write the flight as a MAVLink 2 telemetry log")
    sim.add_argument("--csv", metavar="PATH", help="write the flight as a CSV table (SI units, documented columns)")
    sim.add_argument("--bin", metavar="PATH", help="write the flight as an ArduPilot DataFlash log (IMU at 400 Hz behind 20 Hz)")
    sim.add_argument("--batch-sampler", type=positive_int, nargs="?", const=1024, metavar="COUNT",
                     help="with --bin: the batch sampler's ISBH/ISBD, COUNT samples per capture (default 1024)")  # fmt: skip
    sim.add_argument("--raw-imu", action="store_true", help="with --bin: raw ACC/GYR for every 1 kHz sensor sample")


def _add_world_options(sim: argparse.ArgumentParser) -> None:
    """``--world`` and the coupled world's sensor faults and strut options."""
    sim.add_argument(
        "--world",
        choices=("quarter-car", "coupled"),
        default="quarter-car",
        help="quarter-car: JSBSim's touchdown drives an independent quarter car per strut on its static mass share (the "
        "estimators' own model); coupled: JSBSim flies the airframe on gearmon's struts, one rigid body "
        "(docs/simulate.md; default quarter-car)",
    )
    sim.add_argument(
        "--skew",
        type=_stream_value,
        action="append",
        metavar="STREAM=MS",
        help="coupled world: the stream's clock late by MS milliseconds (STREAM: imu, gear, fuselage or a strut's gear "
        "accelerometer; repeatable)",
    )
    sim.add_argument(
        "--gain",
        type=_stream_value,
        action="append",
        metavar="STREAM=X",
        help="coupled world: the stream reads X times its specific force, 0.1-10 (STREAM as for --skew; repeatable)",
    )
    sim.add_argument(
        "--friction",
        type=nonnegative_float,
        metavar="FRACTION",
        help="coupled world: Coulomb seal friction of every strut, a fraction of its static load, 0-0.5 (default 0)",
    )
    sim.add_argument(
        "--rebound",
        type=positive_float,
        metavar="RATIO",
        help="coupled world: damper coefficient in extension relative to compression, 0.1-10 (default 1)",
    )


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``simulate`` to the sub-commands ``sub``."""
    sim = sub.add_parser(
        "simulate",
        help="simulate a landing with JSBSim and assess every strut",
        description="JSBSim touchdown at the given sink rate; each strut's oleo model is driven by the run's shock; "
        "the struts are then assessed from the simulated accelerometers and compared with the truth.",
    )
    sim.add_argument("--sink-rate", type=positive_float, required=True, help="CG sink rate at touchdown [m/s] (e.g. 2)")
    sim.add_argument(
        "--aircraft",
        metavar="NAME|PATH",
        default="737",
        help="shipped airframe name or a folder holding gearmon.toml (default 737)",
    )
    sim.add_argument("--speed", type=positive_float, help="approach true airspeed [m/s] (default: the airframe's)")
    sim.add_argument(
        "--mass", "--weight", dest="weight", type=positive_float, help="landing mass [kg] (default: the airframe file's)"
    )
    _add_world_options(sim)
    sim.add_argument(
        "--health",
        type=_fraction_pair,
        action="append",
        metavar="STRUT=FRACTION",
        help="damper health of a strut, a2 relative to nominal, 0.02-2 [-] (repeatable; STRUT may be 'all' or a "
        "suffix such as 'main'; default 1.0)",
    )
    sim.add_argument(
        "--stiffness",
        type=_fraction_pair,
        action="append",
        metavar="STRUT=FRACTION",
        help="spring stiffness of a strut relative to nominal, 0.02-2 [-] (a low gas charge; repeatable, as --health)",
    )
    sim.add_argument(
        "--noise",
        type=nonnegative_float,
        nargs="?",
        const=-1.0,
        metavar="RMS",
        help="add accelerometer noise: the airframe's default, or RMS [m/s^2] (default: noise-free)",
    )
    sim.add_argument("--seed", type=_seed_option, default=0, help="seed of the noise generator, 0 to 2^32-1 (default 0)")
    sim.add_argument(
        "--duration", type=duration_option, default=15.0, help="record length after each contact [s] (default 15, at most 120)"
    )
    _add_output_options(sim)
    sim.add_argument(
        "--utc",
        type=utc_option,
        metavar="ISO8601",
        help="UTC of the autopilot boot in the written log, e.g. 2026-03-01T08:00:00Z (no zone: UTC; default now)",
    )
    sim.add_argument(
        "--series",
        type=series_option,
        metavar="N",
        help="simulate N landings, at most 1000 (one JSBSim run), booted --interval apart from --utc; --tlog/--csv then name a "
        "pattern: {n} is the landing number, else -NN goes before the suffix",
    )
    sim.add_argument(
        "--wear",
        type=_wear_option,
        action="append",
        metavar="STRUT=FROM:TO",
        help="with --series: the strut's damper health goes linearly from FROM at the first landing to TO at the last [-] "
        "(repeatable; STRUT as for --health)",
    )
    sim.add_argument(
        "--interval",
        type=positive_float,
        default=86400.0,
        metavar="S",
        help="boot times of a series this far apart [s] (default 86400)",
    )
    sim.add_argument("--json", action="store_true", help="print one JSON object (docs/simulate.md) instead of the table")
    sim.add_argument("--no-cache", action="store_true", help="neither read nor write the calibration cache")
    sim.set_defaults(func=_cmd_simulate)
