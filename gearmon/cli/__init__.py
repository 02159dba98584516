"""The ``gearmon`` command: parse, call the library, format, map errors to exit codes.

Sub-commands:

* ``gearmon reproduce [--json] [--plots DIR]``: recompute the paper (Table 1, eq. 19 and 21, Figs. 6-12);
* ``gearmon calibrate``: the ``Id -> zeta2`` calibration of a strut given by its ratios, or of every
  strut of an airframe (``--aircraft``);
* ``gearmon simulate --sink-rate 2``: a JSBSim landing with every strut assessed;
* ``gearmon analyze LOG... [--aircraft NAME|PATH] [--json]``: every landing in flight logs, each strut assessed;
* ``gearmon ingest LOG... --tail ID``, ``gearmon status [TAIL]``, ``gearmon history TAIL``, ``gearmon ack TAIL``:
  the fleet history (``gearmon.fleet.store``) and each strut's tracked health (``gearmon.fleet.tracking``);
* ``gearmon watch CONNECTION [--aircraft NAME|PATH] [--json]``: every landing of a live MAVLink link, as it happens;
* ``gearmon report TAIL --out FILE.html [--pdf FILE.pdf]``, ``gearmon report --fleet``: the maintenance report
  (``gearmon.report``);
* ``gearmon aircraft list`` / ``gearmon aircraft show NAME``: the airframe definitions.

Every :class:`gearmon.core.errors.GearmonError` becomes a one-line message on stderr and its class's
exit code; nothing else is caught.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gearmon import __version__
from gearmon.core.errors import GearmonError


def _load_airframe(name: str) -> Any:
    """``airframe.load_airframe``, with a definition that is not UTF-8 text one ``AirframeError`` naming its file."""
    from gearmon.core.errors import AirframeError
    from gearmon.sim.airframe import DEFINITION_FILE, load_airframe

    try:
        return load_airframe(name)
    except UnicodeDecodeError as exc:
        path = Path(name) / DEFINITION_FILE if Path(name).is_dir() else Path(name)
        raise AirframeError(
            f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start}); expected a TOML airframe definition"
        ) from None


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def _nonnegative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}")
    return value


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive whole number, got {text!r}")
    return value


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from gearmon.report.reproduce import format_report, reproduce

    result = reproduce(plots_dir=args.plots)
    print(json.dumps(result, indent=2) if args.json else format_report(result))
    return 0


def _cmd_calibrate_aircraft(args: argparse.Namespace) -> int:
    from gearmon.core import assess

    frame = _load_airframe(args.aircraft)
    _check_plot(args, [("the airframe definition", str(frame.path))] if frame.path is not None else [])
    cache = _cache(args)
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


def _progress(args: argparse.Namespace, message: str) -> None:
    if getattr(args, "json", False) or not sys.stderr.isatty():
        return
    print(f"gearmon: {message}", file=sys.stderr, flush=True)


def _cache(args: argparse.Namespace) -> Any:
    from gearmon.pipeline.cache import CalibrationCache

    return None if getattr(args, "no_cache", False) else CalibrationCache()


def _fmt(value: Any, spec: str) -> str:
    return "-" if value is None or (isinstance(value, float) and not math.isfinite(value)) else format(value, spec)


def _pm(value: Any, sigma: Any, spec: str) -> str:
    """``value+-sigma`` in ``spec``, ``-`` for a missing value."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{format(value, spec)}+-{_fmt(sigma, spec)}"


def _strut_warnings(struts: Sequence[dict[str, Any]], indent: str) -> list[str]:
    return [f"{indent}{s['name']}: {w}" for s in struts for w in s.get("warnings") or []]


def _paper_clipped(s: dict[str, Any]) -> bool:
    """The strut's paper zeta2 is the end of its calibration's range, not a reading (``paper_in_range`` false)."""
    return s.get("paper_zeta2") is not None and s.get("paper_in_range") is False


def _paper_cell(s: dict[str, Any], width: int) -> str:
    """The paper's zeta2 in a table cell: ``0.280*`` when clipped to its calibration's range (:func:`_clipped_notes`)."""
    if _paper_clipped(s):
        return f"{s['paper_zeta2']:.3f}*".rjust(width)
    return _fmt(s.get("paper_zeta2"), f"{width}.3f")


def _clipped_notes(struts: Sequence[dict[str, Any]], indent: str) -> list[str]:
    """One line per strut whose paper zeta2 the table marks ``*``: its Id outside the calibration's range."""
    return [
        f"{indent}* {s['name']}: Id {_fmt(s.get('damping_index'), '.3f')} is out of range of the paper's calibration "
        f"(paper_in_range false): the paper zeta2 {s['paper_zeta2']:.3f} is clipped to the range's end, not a reading"
        for s in struts
        if _paper_clipped(s)
    ]


def _simulate_table(doc: dict[str, Any]) -> str:
    rows = [
        f"gearmon simulate: {doc['aircraft']} (JSBSim {doc['jsbsim_model']}), {doc['mass']:.0f} kg, "
        f"noise {doc['noise']:g} m/s^2 RMS, record {doc['duration']:g} s",
        "",
        f"{'strut':<11} {'contact':>7} {'force':>6} {'stroke':>6} {'Id':>6} {'paper':>6} {'zeta2 est':>13} {'zeta2':>6} "
        f"{'health est':>11} {'health':>6} {'stiff est':>11} {'stiff':>5}  verdict",
        f"{'':<11} {'[m/s]':>7} {'[kN]':>6} {'[m]':>6} {'[-]':>6} {'zeta2':>6} {'[-]':>13} {'true':>6} "
        f"{'[-]':>11} {'true':>6} {'[-]':>11} {'true':>5}",
    ]
    for s in doc["struts"]:
        force = None if s["peak_strut_force"] is None else s["peak_strut_force"] / 1000.0
        verdict = s["verdict"] + ("" if s["assessable"] else f" ({s['reason']})")
        rows.append(
            f"{s['name']:<11} {_fmt(s['contact_sink_rate'], '7.2f')} {_fmt(force, '6.1f')} {_fmt(s['max_stroke'], '6.3f')} "
            f"{_fmt(s['damping_index'], '6.3f')} {_paper_cell(s, 6)} {_pm(s['zeta2'], s['zeta2_sigma'], '.3f'):>13} "
            f"{_fmt(s['zeta2_true'], '6.3f')} {_pm(s['health'], s['health_sigma'], '.2f'):>11} {_fmt(s['health_true'], '6.2f')} "
            f"{_pm(s['stiffness_ratio'], s['stiffness_ratio_sigma'], '.2f'):>11} {_fmt(s['stiffness_true'], '5.2f')}  {verdict}"
        )
    limits = doc["thresholds"]
    warnings = _strut_warnings(doc["struts"], "  ")
    rows += [
        "",
        "zeta2 est, health and stiffness: identified from the two accelerometers (docs/identification.md); "
        "paper zeta2: the paper's index through its calibration",
        f"sink rate at touchdown: {doc['sink_rate']:.2f} m/s (limit {limits['sink_rate']:g} m/s)",
        f"peak load factor at the CG: {doc['peak_load_factor']:.2f} g (limit {limits['load_factor']:g} g)",
        "hard landing: " + ("YES - " + "; ".join(doc["hard_landing_reasons"]) if doc["hard_landing"] else "no"),
    ]
    rows += _clipped_notes(doc["struts"], "")
    if warnings:
        rows += ["warnings:", *warnings]
    return "\n".join(rows)


def _utc_option(text: str) -> float:
    """``--utc ISO8601`` (``2026-03-01T08:00:00Z``; no zone: UTC) as UNIX seconds, 1970-2099. [s]"""
    import datetime

    try:
        when = datetime.datetime.fromisoformat(text.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an ISO 8601 time such as 2026-03-01T08:00:00Z, got {text!r}") from None
    if when.tzinfo is None:
        when = when.replace(tzinfo=datetime.UTC)
    if not 1970 <= when.astimezone(datetime.UTC).year <= 2099:
        raise argparse.ArgumentTypeError(f"expected a time from 1970 to 2099, got {text!r}")
    return when.timestamp()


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


def _seed_option(text: str) -> int:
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
    import datetime

    from gearmon.sim.landing import assess_landing, simulate_landing, to_dict

    frame = _load_airframe(args.aircraft)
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
    cache = _cache(args)
    docs: list[dict[str, Any]] = []
    run = None
    for k in range(count):
        fraction = k / (count - 1) if count > 1 else 0.0
        healths = health | {n: a + (b - a) * fraction for n, (a, b) in wear.items()}
        _progress(
            args,
            f"JSBSim touchdown of {frame.jsbsim_model} at {args.sink_rate:g} m/s" + (f", {k + 1}/{count}" if count > 1 else ""),
        )
        landing = simulate_landing(
            frame,
            sink_rate=args.sink_rate,
            speed=args.speed,
            mass=args.weight,
            health=healths,
            stiffness=stiffness,
            noise=noise,
            seed=args.seed + k,
            duration=args.duration,
            run=run,  # one JSBSim run for the series: the oleo models do not feed back into it
        )
        run = landing.run
        _progress(args, "assessing the struts (calibrations are cached)")
        doc = to_dict(landing, assess_landing(landing, cache=cache))
        start = boot + k * args.interval
        doc["boot_utc"] = datetime.datetime.fromtimestamp(start, datetime.UTC).isoformat(timespec="microseconds")
        tlog, csv = files[k]
        if tlog or csv:
            from gearmon.sim.synthetic import flight_record
            from gearmon.telemetry.writer import write_csv, write_tlog

            record = flight_record(landing, boot_time_utc=start)
            if tlog:
                doc["tlog"] = write_tlog(tlog, record).to_dict()
            if csv:
                doc["csv"] = str(write_csv(csv, record))
        docs.append(doc)
    if args.series:
        print(json.dumps({"series": docs}, indent=2) if args.json else _series_table(docs))
    else:
        print(json.dumps(docs[0], indent=2) if args.json else _simulate_table(docs[0]))
    return 0


def _series_table(docs: list[dict[str, Any]]) -> str:
    """One line per landing of ``simulate --series``: its boot UTC, files and each strut's health, estimated and true."""
    names = [s["name"] for s in docs[0]["struts"]]
    rows = [
        f"gearmon simulate --series: {len(docs)} landings of {docs[0]['aircraft']} at {docs[0]['sink_rate']:.2f} m/s; "
        "health estimated / true per strut",
        f"{'#':>3} {'boot (UTC)':<20}" + "".join(f" {n:>17}" for n in names) + "  files",
    ]
    for k, doc in enumerate(docs, 1):
        cells = "".join(
            f" {_pm(s['health'], s['health_sigma'], '.3f'):>11} {_fmt(s['health_true'], '5.2f')}" for s in doc["struts"]
        )
        files = ", ".join(f for f in (doc.get("tlog", {}).get("path"), doc.get("csv")) if f)
        rows.append(f"{k:>3} {doc['boot_utc'][:19].replace('T', ' '):<20}{cells}  {files or '-'}")
    return "\n".join(rows)


def _analyze_text(doc: dict[str, Any]) -> str:
    """The human-readable report of one log's ``--json`` entry."""
    limits = doc["thresholds"]
    rows = [
        f"{doc['path']}: {doc['format']}, {_fmt(doc['duration'], '.1f')} s of autopilot clock, "
        f"{doc['segments']} boot segment(s), {doc['bad_packets']} bad packet(s), {len(doc['landings'])} landing(s)"
    ]
    rows += [f"  warning: {w}" for w in doc["warnings"]]
    for i, landing in enumerate(doc["landings"], 1):
        utc = landing["touchdown_utc"]
        when = f"t = {landing['touchdown_time']:.2f} s" + (f" ({_utc_text(utc)})" if utc is not None else "")
        extra = []
        if landing["bounces"]:
            extra.append(f"{len(landing['bounces'])} bounce(s)")
        if landing["touch_and_go"]:
            extra.append("touch-and-go")
        extra.append("found by " + ", ".join(landing["confirmed_by"]))
        rows.append(f"  landing {i}: {when}, {'; '.join(extra)}")
        rows.append(
            f"    sink rate {_fmt(landing['sink_rate'], '.2f')} m/s (limit {limits['sink_rate']:g}), peak load factor "
            f"{_fmt(landing['peak_load_factor'], '.2f')} g (limit {limits['load_factor']:g}), hard landing: "
            + ("YES - " + "; ".join(landing["hard_landing_reasons"]) if landing["hard_landing"] else "no")
        )
        for note in landing["notes"]:
            rows.append(f"    {note}")
        if landing["struts"]:
            rows.append(
                f"    {'strut':<11} {'V0':>5} {'Id':>6} {'paper':>6} {'zeta2':>13} {'health':>11} {'stiffness':>11} "
                f"{'f id':>5} {'fit':>5}  verdict"
            )
            rows.append(
                f"    {'':<11} {'[m/s]':>5} {'[-]':>6} {'zeta2':>6} {'[-]':>13} {'[-]':>11} {'[-]':>11} {'[Hz]':>5} {'[-]':>5}"
            )
        for s in landing["struts"]:
            verdict = s["verdict"] + ("" if s["assessable"] else f" ({s['reason']})")
            if s.get("method") == "cg_only":
                verdict += " (from the CG IMU alone)"
            if s.get("health_reference") == "baseline":
                a2 = f"{_fmt(s['a2'], '.4g')} +- {_fmt(s['a2_sigma'], '.2g')} N (s/m)^alpha"
                verdict += f" (no damper_a2: a2 {a2}; its health is relative to its own first landings: gearmon status)"
            rows.append(
                f"    {s['name']:<11} {_fmt(s['contact_sink_rate'], '5.2f')} {_fmt(s['damping_index'], '6.3f')} "
                f"{_paper_cell(s, 6)} {_pm(s['zeta2'], s['zeta2_sigma'], '.3f'):>13} "
                f"{'baseline' if s.get('health_reference') == 'baseline' else _pm(s['health'], s['health_sigma'], '.2f'):>11} "
                f"{_pm(s['stiffness_ratio'], s['stiffness_ratio_sigma'], '.2f'):>11} "
                f"{_fmt(s['frequency_identified'], '5.2f')} {_fmt(s['fit_quality'], '5.3f')}  {verdict}"
            )
        rows += _clipped_notes(landing["struts"], "    ")
        rows += _strut_warnings(landing["struts"], "    warning: ")
    return "\n".join(rows)


def _utc_text(unix: float) -> str:
    import datetime

    return datetime.datetime.fromtimestamp(unix, datetime.UTC).strftime("%Y-%m-%d %H:%M:%S.%f")[:-3] + " UTC"


#: Above this size (or with several files) ``analyze`` shows its progress on a terminal. [bytes]
PROGRESS_BYTES = 20 * 2**20


class _FileProgress:
    """A one-line progress bar over files on stderr, shown only on a terminal and when worth it."""

    def __init__(self, args: argparse.Namespace, paths: Sequence[str]) -> None:
        import os

        self.paths = list(paths)
        self.sizes = [os.path.getsize(p) if os.path.isfile(p) else 0 for p in self.paths]
        self.show = (
            not getattr(args, "quiet", False)
            and sys.stderr.isatty()
            and (len(self.paths) > 1 or max(self.sizes, default=0) > PROGRESS_BYTES)
        )
        self.total = sum(self.sizes) or 1
        self.done = 0
        self.index = 0

    def __iter__(self) -> Any:
        for index, (path, size) in enumerate(zip(self.paths, self.sizes, strict=True), 1):
            self.index = index
            self(f"reading {size / 2**20:.1f} MB")
            yield path
            self.done += size
            self.clear()
        if self.show:
            print(file=sys.stderr)

    def __call__(self, text: str) -> None:
        import os

        if self.show:
            bar = "#" * int(20 * self.done / self.total)
            name = os.path.basename(self.paths[self.index - 1])
            print(f"\r[{bar:<20}] {self.index}/{len(self.paths)} {name}: {text:<40}", end="", file=sys.stderr, flush=True)

    def clear(self) -> None:
        """Erase the bar before a line of output."""
        if self.show:
            print("\r" + " " * 90 + "\r", end="", file=sys.stderr)


def _cmd_analyze(args: argparse.Namespace) -> int:
    from gearmon.pipeline.analyze import analyze_log

    frame = _load_airframe(args.aircraft) if args.aircraft else None
    columns = None
    if args.columns:
        from gearmon.telemetry.columns import parse_columns

        columns = parse_columns(args.columns)  # a bad map: one error line, exit 8, before any log
    cache = _cache(args) if frame else None
    docs: list[dict[str, Any]] = []
    failed = 0
    progress = _FileProgress(args, args.logs)
    for path in progress:
        try:
            doc = analyze_log(path, frame, cache=cache, progress=progress, cg_only=args.cg_only, columns=columns).to_dict()
        except GearmonError as exc:
            failed += 1
            doc = {"path": str(path), "error": str(exc)}
            progress.clear()
            print(f"gearmon analyze: error: {exc}", file=sys.stderr)
        docs.append(doc)
        if not args.json and "error" not in doc:
            progress.clear()
            print(_analyze_text(doc))
    if args.json:
        print(json.dumps({"aircraft": frame.name if frame else None, "logs": docs}, indent=2))
    if failed:
        from gearmon.core.errors import TelemetryError

        return TelemetryError.exit_code
    return 0


def _open_tail(db: str | None, tail: str, aircraft: str | None) -> tuple[Any, str]:
    """The fleet store, open to store a tail's landings, and the tail's aircraft type (``ingest``, ``watch --tail``).

    Checked before any slow work: a new tail needs ``--aircraft`` (and then no database is created
    without it), a stored tail keeps its type, and the database must be writable.
    """
    from gearmon.core.errors import StoreError
    from gearmon.fleet.store import database, open_store

    if not tail.strip():
        raise StoreError("the tail number must not be empty (--tail ID)")
    db_path = database(db)
    if aircraft is None and isinstance(db_path, Path) and not db_path.exists():
        raise StoreError(f"tail {tail} is not in {db_path} (no database yet): give its type with --aircraft NAME|PATH")
    store = open_store(db_path)
    try:
        store.check_writable()
        stored = store.aircraft_of(tail)
        if stored is not None and aircraft is not None and aircraft != stored:
            raise StoreError(f"tail {tail} is a {stored} in {store.path}, not a {aircraft}")
        aircraft = aircraft or stored
        if aircraft is None:
            raise StoreError(f"tail {tail} is not in {store.path} yet: give its type with --aircraft NAME|PATH")
    except BaseException:
        store.close()
        raise
    return store, aircraft


def _cmd_watch(args: argparse.Namespace) -> int:
    import contextlib

    from gearmon.core.errors import StoreError
    from gearmon.live.watch import watch

    with contextlib.ExitStack() as stack:
        store, aircraft = None, args.aircraft
        if args.tail:
            store, aircraft = _open_tail(args.db, args.tail, aircraft)  # before listening, not at the first landing
            stack.enter_context(store)
        elif args.db:
            raise StoreError("--db is the fleet database for --tail: give --tail ID too")
        frame = _load_airframe(aircraft) if aircraft else None
        events = watch(
            args.connection,
            frame,
            silence=args.silence,
            timeout=args.timeout,
            max_landings=args.max_landings,
            cache=_cache(args) if frame else None,
            buffer_span=args.buffer,
            store=store,
            tail=args.tail,
            aircraft=aircraft,
        )
        return _watch_output(args, events)


def _watch_output(args: argparse.Namespace, events: Any) -> int:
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


def _utc_minutes(unix: float | None) -> str:
    import datetime

    if unix is None or not math.isfinite(unix):
        return "-"
    return datetime.datetime.fromtimestamp(unix, datetime.UTC).strftime("%Y-%m-%d %H:%M")


def _cmd_ingest(args: argparse.Namespace) -> int:
    if args.workers is not None or args.scheduler is not None:
        return _cmd_ingest_cluster(args)
    if args.send_bytes:
        from gearmon.core.errors import ParameterError

        raise ParameterError("--send-bytes sends the logs to Dask workers: give --workers N or --scheduler ADDRESS too")
    from gearmon.core.errors import TelemetryError
    from gearmon.fleet.store import file_digest
    from gearmon.pipeline.analyze import analyze_log

    store, aircraft = _open_tail(args.db, args.tail, args.aircraft)
    with store:
        frame = _load_airframe(aircraft)
        cache = _cache(args)
        new = duplicate = failed = landings = hard = 0
        progress = _FileProgress(args, args.logs)
        for path in progress:
            try:
                digest, size = file_digest(path)
            except OSError as exc:
                failed += 1
                progress.clear()
                print(f"gearmon ingest: error: cannot read the log {path}: {exc.strerror or exc}", file=sys.stderr)
                continue
            owner = store.find_log(digest)
            if owner is None:
                try:
                    analysis = analyze_log(path, frame, cache=cache, progress=progress)
                except GearmonError as exc:
                    failed += 1
                    progress.clear()
                    print(f"gearmon ingest: error: {exc}", file=sys.stderr)
                    continue
                progress("storing")
                result = store.ingest(analysis, tail=args.tail, aircraft=aircraft, digest=digest, size=size)
            else:
                from gearmon.fleet.store import IngestResult

                result = IngestResult("duplicate", owner)
            progress.clear()
            if result.status == "duplicate":
                duplicate += 1
                print(f"{path}: already ingested for {result.tail} (same SHA-256); nothing added")
                continue
            new += 1
            landings += result.landings
            hard += result.hard_landings
            flag = f", {result.hard_landings} hard: {args.tail} needs INSPECT" if result.hard_landings else ""
            print(f"{path}: {result.landings} landing(s){flag}")
        print(
            f"gearmon ingest: {args.tail} ({aircraft}): {new} new log(s) with {landings} landing(s), "
            f"{duplicate} duplicate(s), {failed} failed; database {store.path}"
        )
        if new:
            print(_status_text(store.status(args.tail)))
    return TelemetryError.exit_code if failed else 0


class _ClusterProgress(_FileProgress):
    """The progress bar of a distributed ingest, fed by the futures as they complete (any order)."""

    count = 0

    def analysed(self, index: int, count: int) -> None:
        """The log at ``index`` of the input is back (or settled on the client); ``count`` so far. [-]"""
        import os

        self.done += self.sizes[index]
        self.count = count
        if self.show:
            bar = "#" * int(20 * self.done / self.total)
            name = os.path.basename(self.paths[index])
            text = f"{name}: analysed"
            print(f"\r[{bar:<20}] {count}/{len(self.paths)} {text:<50}", end="", file=sys.stderr, flush=True)

    def finish(self) -> None:
        """End the bar's line."""
        if self.show:
            print(file=sys.stderr)


def _cmd_ingest_cluster(args: argparse.Namespace) -> int:
    """``gearmon ingest --workers N | --scheduler ADDRESS``: analysed on Dask, stored here in input order."""
    from gearmon.core.errors import ClusterError, TelemetryError
    from gearmon.fleet.store import IngestResult

    try:
        from gearmon.fleet.distributed import analyse_logs, check_options, cluster_client
    except ImportError as exc:
        raise ClusterError(f"distributed analysis needs Dask ({exc}): pip install 'gearmon[scale]'") from None
    check_options(args.workers, args.scheduler)
    store, aircraft = _open_tail(args.db, args.tail, args.aircraft)
    with store:
        frame = _load_airframe(aircraft)
        new = duplicate = failed = landings = 0
        progress = _ClusterProgress(args, args.logs)
        with cluster_client(workers=args.workers, scheduler=args.scheduler, timeout=args.connect_timeout) as client:
            outcomes = analyse_logs(
                client,
                args.logs,
                frame,
                known=store.find_log,
                use_cache=not args.no_cache,
                send_bytes=args.send_bytes,
                progress=progress.analysed,
            )
            for outcome in outcomes:
                progress.clear()
                if outcome.error is not None:
                    failed += 1
                    print(f"gearmon ingest: error: {outcome.error}", file=sys.stderr)
                    continue
                if outcome.analysis is None:
                    result = IngestResult("duplicate", str(outcome.duplicate_of))
                else:
                    assert outcome.digest is not None
                    result = store.ingest(
                        outcome.analysis, tail=args.tail, aircraft=aircraft, digest=outcome.digest, size=outcome.size
                    )
                if result.status == "duplicate":
                    duplicate += 1
                    print(f"{outcome.path}: already ingested for {result.tail} (same SHA-256); nothing added")
                    continue
                new += 1
                landings += result.landings
                flag = f", {result.hard_landings} hard: {args.tail} needs INSPECT" if result.hard_landings else ""
                print(f"{outcome.path}: {result.landings} landing(s){flag}")
        progress.finish()
        print(
            f"gearmon ingest: {args.tail} ({aircraft}): {new} new log(s) with {landings} landing(s), "
            f"{duplicate} duplicate(s), {failed} failed; database {store.path}"
        )
        if new:
            print(_status_text(store.status(args.tail)))
    return TelemetryError.exit_code if failed else 0


def _status_text(st: Any) -> str:
    lines = [
        f"{st.tail} ({st.aircraft}): {st.status}, {st.landings} landing(s) in {st.logs} log(s), "
        f"{_utc_minutes(st.first_utc)} to {_utc_minutes(st.last_utc)}; service below health {st.service_health:g}",
    ]
    lines += [f"  ! {a}" for a in st.actions()]
    lines.append(f"  {'strut':<11} {'status':<8} {'health':>14} {'drift/100':>15} {'service in (90 %)':>22} {'assessed':>9}")
    for s in st.struts:
        fc = s.forecast
        when = "-" if not math.isfinite(fc.landings) else f"{fc.landings:.0f} ({_fmt(fc.low, '.0f')}-{_fmt(fc.high, '.0f')})"
        if fc.landings == 0:
            when = "now"
        lines.append(
            f"  {s.strut:<11} {s.status:<8} {s.state.health:>7.3f} +- {s.state.health_sigma:.3f} "
            f"{s.drift_per_100:>+7.3f} +- {100 * s.state.drift_sigma:.3f} {when:>22} {s.state.assessed:>4}/{s.state.landings:<4}"
        )
    if not st.struts:
        lines.append("  no landings stored")
    for name, b in sorted(st.baselines.items()):  # struts without a nominal damper
        since = "its first landing" if b.since is None else f"its service at {_utc_minutes(b.since)}"
        if b.formed:
            lines.append(
                f"  {name}: health relative to its baseline a2 {b.a2:.4g} +- {b.a2_sigma:.2g} N (s/m)^alpha, the mean of "
                f"{b.landings} assessed landings from {since}"
            )
        else:
            lines.append(f"  {name}: learning its baseline: {b.landings} of {b.needed} assessed landings since {since}")
    return "\n".join(lines)


def _cmd_status(args: argparse.Namespace) -> int:
    from gearmon.fleet.store import open_store

    with open_store(args.db, create=False) as store:
        if args.tail:
            st = store.status(args.tail)
            print(json.dumps(st.to_dict(), indent=2) if args.json else _status_text(st))
            return 0
        fleet = store.fleet()
        if args.json:
            print(json.dumps({"database": str(store.path), "airframes": [a.to_dict() for a in fleet]}, indent=2))
            return 0
        print(f"{'tail':<10} {'type':<8} {'status':<8} {'landings':>8} {'last landing (UTC)':>18}  worst strut / action")
        for a in fleet:
            actions = a.actions()
            print(
                f"{a.tail:<10} {a.aircraft:<8} {a.status:<8} {a.landings:>8} {_utc_minutes(a.last_utc):>18}  "
                f"{actions[0] if actions else 'no action'}"
            )
        if not fleet:
            print(f"no airframes in {store.path} yet")
    return 0


def _cmd_history(args: argparse.Namespace) -> int:
    from gearmon.fleet.store import open_store

    with open_store(args.db, create=False) as store:
        doc = store.history(args.tail, args.strut)
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    names = [args.strut] if args.strut else doc["struts"]
    print(
        f"{doc['tail']} ({doc['aircraft']}): {len(doc['landings'])} landing(s); health measured / tracked +- 1 sigma "
        "(! a jump: the innovation check restarted the track there)"
    )
    head = f"{'#':>4} {'time (UTC)':<16} {'sink':>5} {'load':>5} {'hard':<4}"
    print(head + "".join(f" {n:>24}" for n in names))
    print(f"{'':>4} {'':<16} {'[m/s]':>5} {'[g]':>5} {'':<4}" + "".join(f" {'meas   tracked':>24}" for _ in names))
    for i, landing in enumerate(doc["landings"], 1):
        cells = []
        for n in names:
            s = landing["struts"].get(n)
            if s is None:
                cells.append(f" {'':>24}")
                continue
            tracked = f"{_fmt(s['tracked_health'], '.3f'):>7} +- {_fmt(s['tracked_health_sigma'], '.3f'):>5}"
            cells.append(f" {_fmt(s['health'], '6.3f'):>6}{'!' if s.get('jump') else ' '}{tracked[1:]}")
        print(
            f"{i:>4} {_utc_minutes(landing['order_utc']):<16} {_fmt(landing['sink_rate'], '5.2f'):>5} "
            f"{_fmt(landing['peak_load_factor'], '5.2f'):>5} {'yes' if landing['hard_landing'] else '':<4}" + "".join(cells)
        )
    for m in doc.get("maintenance", []):
        print(
            f"  {m['utc']}: {m['strut']} {m['kind']}d, health set to {m['health']:g}" + (f" ({m['note']})" if m["note"] else "")
        )
    for r in doc.get("removals", []):
        print(f"  {r['utc']}: removed {r['path']} ({r['landings']} landing(s))" + (f" ({r['note']})" if r["note"] else ""))
    return 0


def _cmd_ack(args: argparse.Namespace) -> int:
    from gearmon.fleet.store import open_store

    with open_store(args.db, create=False) as store:
        count = store.ack(args.tail, args.note)
        print(f"{args.tail}: inspection recorded; {count} hard landing(s) acknowledged")
        print(_status_text(store.status(args.tail)))
    return 0


def _cmd_service(args: argparse.Namespace) -> int:
    from gearmon.fleet.store import open_store

    with open_store(args.db, create=False) as store:
        done = store.service(args.tail, args.strut, health=args.health, note=args.note, utc=args.utc)
        print(f"{args.tail}: {args.strut} serviced at {done['utc']} (health {done['health']:g}); its track restarts there")
        print(_status_text(store.status(args.tail)))
    return 0


def _cmd_remove(args: argparse.Namespace) -> int:
    from gearmon.fleet.store import open_store

    with open_store(args.db, create=False) as store:
        gone = store.remove(args.tail, args.log, note=args.note)
        print(
            f"{args.tail}: removed log {gone['path']} (SHA-256 {gone['sha256'][:12]}...) with {gone['landings']} landing(s); "
            "recorded in the removals table, tracks recomputed"
        )
        print(_status_text(store.status(args.tail)))
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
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
            data = airframe_report(store, args.tail, html=args.out, pdf=args.pdf, page_size=args.paper, cache=_cache(args))
            what = f"{args.tail}: {data.status.status}, {data.status.landings} landing(s)"
    print(f"{what} -> {', '.join(str(p) for p in (args.out, args.pdf) if p)}")
    return 0


def _cmd_aircraft_list(args: argparse.Namespace) -> int:
    from gearmon.sim.airframe import DEFAULT_AIRFRAME, list_airframes

    names = list_airframes()
    if args.json:
        print(json.dumps([_load_airframe(n).to_dict() for n in names], indent=2))
        return 0
    for name in names:
        frame = _load_airframe(name)
        default = " (default)" if name == DEFAULT_AIRFRAME else ""
        print(f"{name:<{max(8, *map(len, names))}} {frame.description}{default}")
    return 0


def _cmd_aircraft_show(args: argparse.Namespace) -> int:

    frame = _load_airframe(args.name)
    if args.json:
        print(json.dumps(frame.to_dict(), indent=2))
        return 0
    print(f"{frame.name}: {frame.description}")
    print(f"  definition: {frame.path}")
    print(f"  JSBSim model: {frame.jsbsim_model} ({'bundled with jsbsim' if frame.jsbsim_root is None else frame.jsbsim_root})")
    print(f"  landing mass {frame.mass:g} kg, approach speed {frame.approach_speed:g} m/s")
    print(
        f"  hard landing above {frame.sink_rate_limit:g} m/s sink or {frame.load_factor_limit:g} g; "
        f"service below health {frame.service_health:g}"
    )
    noise = f"noise {frame.noise_rms:g} m/s^2, gyro noise {frame.gyro_noise_rms:g} rad/s"
    print(f"  CG IMU {frame.imu_message} at {frame.imu_rate:g} Hz, {noise}")
    shares = frame.load_shares()
    for s in frame.struts:
        car = frame.quarter_car(s)
        print(
            f"  {s.name:<11} contact {s.contact!r}, at ({s.position[0]:+.3f}, {s.position[1]:+.3f}, {s.position[2]:+.3f}) m, "
            f"share {shares[s.name]:.3f}, m {s.unsprung_mass:g} kg, M {float(np.asarray(car.M)):.0f} kg, "
            f"f1 {float(np.asarray(car.omega1)) / (2 * math.pi):.1f} Hz, f_c {float(np.asarray(car.fc)):.2f} Hz, "
            + (
                f"a2 {s.damper_a2:g} N (s/m)^{s.damper_alpha:g}, "
                if s.damper_known
                else f"a2 unknown (alpha {s.damper_alpha:g}; health from its first {frame.baseline_landings} landings), "
            )
            + f"travel {s.travel:g} m, "
            + (f"gear {s.gear_stream} at {s.gear_rate:g} Hz" if s.gear_stream else "no gear stream (CG IMU only)")
        )
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``gearmon`` (shared by ``main`` and the docs)."""
    parser = argparse.ArgumentParser(
        prog="gearmon",
        description="Landing-gear shock-absorber health from touchdown accelerations (damping efficiency index).",
    )
    parser.add_argument("--version", action="version", version=f"gearmon {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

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
    cal.add_argument("--every", type=_positive_int, default=5, help="print every N-th grid row (default 5)")
    cal.add_argument("--json", action="store_true", help="print the whole calibration as one JSON object")
    cal.add_argument(
        "--aircraft", metavar="NAME|PATH", help="calibrate every strut of this airframe instead (uses its file's values; cached)"
    )
    cal.add_argument("--plot", metavar="FILE", help="also draw the curve(s) as a PNG file")
    cal.add_argument("--no-cache", action="store_true", help="neither read nor write the calibration cache")
    cal.set_defaults(func=_cmd_calibrate)

    sim = sub.add_parser(
        "simulate",
        help="simulate a landing with JSBSim and assess every strut",
        description="JSBSim touchdown at the given sink rate; each strut's oleo model is driven by the run's shock; "
        "the struts are then assessed from the simulated accelerometers and compared with the truth.",
    )
    sim.add_argument("--sink-rate", type=_positive_float, required=True, help="CG sink rate at touchdown [m/s] (e.g. 2)")
    sim.add_argument(
        "--aircraft",
        metavar="NAME|PATH",
        default="737",
        help="shipped airframe name or a folder holding gearmon.toml (default 737)",
    )
    sim.add_argument("--speed", type=_positive_float, help="approach true airspeed [m/s] (default: the airframe's)")
    sim.add_argument("--weight", type=_positive_float, help="landing mass [kg] (default: the airframe's)")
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
        type=_nonnegative_float,
        nargs="?",
        const=-1.0,
        metavar="RMS",
        help="add accelerometer noise: the airframe's default, or RMS [m/s^2] (default: noise-free)",
    )
    sim.add_argument("--seed", type=_seed_option, default=0, help="seed of the noise generator, 0 to 2^32-1 (default 0)")
    sim.add_argument("--duration", type=_positive_float, default=15.0, help="record length after each contact [s] (default 15)")
    sim.add_argument("--tlog", metavar="PATH", help="write the flight as a MAVLink 2 telemetry log")
    sim.add_argument("--csv", metavar="PATH", help="write the flight as a CSV table (SI units, documented columns)")
    sim.add_argument(
        "--utc",
        type=_utc_option,
        metavar="ISO8601",
        help="UTC of the autopilot boot in the written log, e.g. 2026-03-01T08:00:00Z (no zone: UTC; default now)",
    )
    sim.add_argument(
        "--series",
        type=_positive_int,
        metavar="N",
        help="simulate N landings (one JSBSim run), booted --interval apart from --utc; --tlog/--csv then name a "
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
        type=_positive_float,
        default=86400.0,
        metavar="S",
        help="boot times of a series this far apart [s] (default 86400)",
    )
    sim.add_argument("--json", action="store_true", help="print one JSON object (docs/simulate.md) instead of the table")
    sim.add_argument("--no-cache", action="store_true", help="neither read nor write the calibration cache")
    sim.set_defaults(func=_cmd_simulate)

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
        "--columns",
        metavar="MAP|FILE",
        help="read the logs as CSV exports of another tool through a column map, units per column: "
        "time=COL:s|ms|us,nz=COL:g (or az=, body z down),q=COL:deg/s,p=COL:deg/s,height=COL:ft[,climb=COL:ft/min,...], "
        "or a TOML file with a [columns] table (docs/readers.md)",
    )
    ana.add_argument("--quiet", action="store_true", help="no progress bar")
    ana.add_argument("--no-cache", action="store_true", help="neither read nor write the calibration cache")
    ana.set_defaults(func=_cmd_analyze)

    db = argparse.ArgumentParser(add_help=False)
    db.add_argument(
        "--db",
        metavar="PATH|URL",
        help="fleet database: a SQLite file or a postgresql://USER@HOST:PORT/DB URL (default $GEARMON_DB, else "
        "~/.local/share/gearmon/fleet.db; docs/fleet.md)",
    )
    ing = sub.add_parser(
        "ingest",
        parents=[db],
        help="analyze flight logs and store their landings in the fleet history of a tail number",
        description="Analyzes each log as `gearmon analyze --aircraft` does and stores its landings and per-strut "
        "assessments under the tail number, one transaction per log, then advances each strut's tracked health "
        "(Kalman filter). A log already stored (same SHA-256) is skipped and said so; a log that cannot be read gets "
        "one error line and the others are still ingested (exit code 8 when any failed).",
    )
    ing.add_argument("logs", nargs="+", metavar="LOG", help="flight log(s): .tlog, .bin, .ulg or gearmon CSV")
    ing.add_argument("--tail", required=True, metavar="ID", help="tail number (airframe identity) the logs belong to")
    ing.add_argument(
        "--aircraft", metavar="NAME|PATH", help="type of a new tail (shipped name or folder); a stored tail keeps its type"
    )
    ing.add_argument("--quiet", action="store_true", help="no progress bar")
    ing.add_argument("--no-cache", action="store_true", help="neither read nor write the calibration cache")
    cluster = ing.add_mutually_exclusive_group()
    cluster.add_argument(
        "--workers",
        type=_positive_int,
        metavar="N",
        help="analyse on a local Dask cluster of N worker processes (needs gearmon[scale]; docs/fleet.md)",
    )
    cluster.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="analyse on the running Dask cluster whose scheduler is at ADDRESS, e.g. tcp://HOST:8786 (docs/fleet.md)",
    )
    ing.add_argument(
        "--send-bytes",
        action="store_true",
        help="with --workers/--scheduler: send each log's bytes to its worker (workers without the logs' filesystem)",
    )
    ing.add_argument(
        "--connect-timeout",
        type=_positive_float,
        default=10.0,
        metavar="S",
        help="with --scheduler: wait this long for the scheduler and a worker [s] (default 10)",
    )
    ing.set_defaults(func=_cmd_ingest)

    sta = sub.add_parser(
        "status",
        parents=[db],
        help="fleet table worst first, or one airframe's struts",
        description="Without TAIL: every airframe, worst first (INSPECT, SERVICE, WATCH, OK, NO DATA). With TAIL: each "
        "strut's tracked health +- 1 sigma, drift per 100 landings, the landings left until the service threshold "
        "(90 % interval) and its status. JSON keys: docs/fleet.md.",
    )
    sta.add_argument("tail", nargs="?", metavar="TAIL", help="one airframe")
    sta.add_argument("--json", action="store_true", help="print JSON (docs/fleet.md)")
    sta.set_defaults(func=_cmd_status)

    his = sub.add_parser(
        "history",
        parents=[db],
        help="every stored landing of an airframe with measured and tracked health per strut",
        description="Every landing of the airframe in flight order (by the touchdown's UTC): sink rate, load factor, "
        "hard flag, and per strut the identified health and the tracked health +- 1 sigma after it. JSON adds the "
        "innovation check, the log's SHA-256, the maintenance actions and removed logs (docs/fleet.md).",
    )
    his.add_argument("tail", metavar="TAIL", help="the airframe")
    his.add_argument("--strut", metavar="NAME", help="only this strut")
    his.add_argument("--json", action="store_true", help="print JSON (docs/fleet.md)")
    his.set_defaults(func=_cmd_history)

    ack = sub.add_parser(
        "ack",
        parents=[db],
        help="record that the airframe was inspected after its hard landing(s): clears INSPECT",
        description="Records an inspection with its UTC and --note; the hard landings stored so far no longer set "
        "INSPECT (a later one, even from an older flight, does again; docs/fleet.md).",
    )
    ack.add_argument("tail", metavar="TAIL", help="the airframe")
    ack.add_argument("--note", help="what the inspection found (stored with it)")
    ack.set_defaults(func=_cmd_ack)

    svc = sub.add_parser(
        "service",
        parents=[db],
        help="record that a strut was serviced or replaced: its tracked health restarts from --health",
        description="Records a maintenance action with its UTC in the fleet database (table maintenance); landings "
        "after it are tracked from the serviced health +- 0.05, landings before it keep their history. The report "
        "lists the actions (docs/fleet.md).",
    )
    svc.add_argument("tail", metavar="TAIL", help="the airframe")
    svc.add_argument("strut", metavar="STRUT", help="the strut serviced (a name as `gearmon status TAIL` lists)")
    svc.add_argument(
        "--health", type=_positive_float, default=1.0, help="damper health as serviced, a2 relative to nominal [-] (default 1.0)"
    )
    svc.add_argument("--note", help="what was done (stored with the action)")
    svc.add_argument("--utc", type=_utc_option, metavar="ISO8601", help="when it was done (default now; no zone: UTC)")
    svc.set_defaults(func=_cmd_service)

    rmv = sub.add_parser(
        "remove",
        parents=[db],
        help="take a log out of an airframe's history and recompute its tracks (audited)",
        description="Deletes the log's landings and assessments from the tracks; the log's rows are kept as JSON in "
        "the removals table with the time and --note. LOG is the SHA-256 (at least 8 leading hex digits, as "
        "`gearmon history TAIL --json` gives it) or the log's path.",
    )
    rmv.add_argument("tail", metavar="TAIL", help="the airframe")
    rmv.add_argument("log", metavar="LOG_SHA_OR_PATH", help="the log: its SHA-256 (or a unique prefix) or its path")
    rmv.add_argument("--note", help="why it is removed (stored with the removal)")
    rmv.set_defaults(func=_cmd_remove)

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
    wat.add_argument("--max-landings", type=_positive_int, metavar="N", help="stop after N landings")
    wat.add_argument(
        "--timeout", type=_positive_float, metavar="S", help="stop after S seconds [s], analysing what is pending first"
    )
    wat.add_argument(
        "--silence", type=_positive_float, default=5.0, metavar="S", help="no frame for S s: link lost [s] (default 5)"
    )
    wat.add_argument(
        "--buffer", type=_positive_float, default=600.0, metavar="S", help="autopilot clock kept per boot [s] (default 600)"
    )
    wat.add_argument("--tail", metavar="ID", help="ingest each landing into the fleet store under this tail number")
    wat.add_argument("--no-cache", action="store_true", help="neither read nor write the calibration cache")
    wat.set_defaults(func=_cmd_watch)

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
    which.add_argument("tail", nargs="?", metavar="TAIL", help="the airframe")
    which.add_argument("--fleet", action="store_true", help="an overview of every airframe instead of one")
    rpt.add_argument("--out", metavar="FILE.html", help="write the HTML report to FILE.html")
    rpt.add_argument("--pdf", metavar="FILE.pdf", help="also (or only) write it as a PDF (needs WeasyPrint: gearmon[report])")
    rpt.add_argument("--paper", choices=("a4", "letter"), default="a4", help="page size of the PDF (default a4)")
    rpt.add_argument("--no-cache", action="store_true", help="neither read nor write the calibration cache")
    rpt.set_defaults(func=_cmd_report)

    air = sub.add_parser(
        "aircraft",
        help="list or show the airframe definitions",
        description="The shipped airframe definitions (aircraft/*/gearmon.toml), or one given by name or folder "
        "(docs/airframe.md).",
    )
    air_sub = air.add_subparsers(dest="aircraft_command", metavar="ACTION", required=True)
    air_list = air_sub.add_parser("list", help="the shipped airframes", description="The shipped airframes, one a line.")
    air_list.add_argument("--json", action="store_true", help="print the definitions as JSON")
    air_list.set_defaults(func=_cmd_aircraft_list)
    air_show = air_sub.add_parser(
        "show", help="one airframe's definition", description="One airframe's definition: masses, thresholds, struts."
    )
    air_show.add_argument("name", metavar="NAME|PATH", help="shipped airframe name or a folder holding gearmon.toml")
    air_show.add_argument("--json", action="store_true", help="print the definition as JSON")
    air_show.set_defaults(func=_cmd_aircraft_show)
    dbs = sub.add_parser(
        "db",
        help="fleet database tools: copy a whole fleet between SQLite and PostgreSQL",
        description="Tools on whole fleet databases (docs/fleet.md).",
    )
    db_sub = dbs.add_subparsers(dest="db_command", required=True, metavar="ACTION")
    dbc = db_sub.add_parser(
        "copy",
        help="copy every table from SRC to DST (SQLite file or postgresql:// URL, either way)",
        description="Copies the whole fleet history (airframes, logs, landings, assessments, tracks, inspections, "
        "maintenance, removals; ids kept) from SRC into DST in one transaction, then checks and prints the rows per "
        "table on both sides. DST is created as `gearmon ingest` creates a database (a PostgreSQL database must "
        "exist, empty); a DST that already holds a fleet is refused unless --replace.",
    )
    dbc.add_argument("src", metavar="SRC", help="source fleet database: a SQLite file or a postgresql:// URL")
    dbc.add_argument("dst", metavar="DST", help="target: a SQLite file (created) or an empty postgresql:// database")
    dbc.add_argument("--replace", action="store_true", help="delete what DST holds first (in the same transaction)")
    dbc.set_defaults(func=_cmd_db_copy)

    doc = sub.add_parser(
        "docs",
        help="where gearmon's documentation is, or the path of one page",
        description="Prints the folder of the documentation (README.md and docs/*.md of the source tree this gearmon "
        "runs from), or with TOPIC the path of docs/TOPIC.md. An installed wheel does not carry it: then the error "
        "says so and where to find it.",
    )
    doc.add_argument("topic", nargs="?", metavar="TOPIC", help="a page: fleet, report, analyze, simulate, ...")
    doc.set_defaults(func=_cmd_docs)
    return parser


def _cmd_db_copy(args: argparse.Namespace) -> int:
    from gearmon.fleet.store import copy_store

    counts = copy_store(args.src, args.dst, replace=args.replace)
    print(f"{'table':<12} {'source':>9} {'target':>9}")
    for table, (src, dst) in counts.items():
        print(f"{table:<12} {src:>9} {dst:>9}")
    total = sum(s for s, _ in counts.values())
    print(f"gearmon db copy: {total} row(s) in {len(counts)} tables copied, counts equal on both sides")
    return 0


def _cmd_docs(args: argparse.Namespace) -> int:
    import gearmon

    root = Path(gearmon.__file__).resolve().parents[1]  # the source tree holding gearmon/ and docs/
    folder = root / "docs"
    if not folder.is_dir():
        raise GearmonError(
            f"the documentation is not installed with gearmon {__version__}: it is README.md and docs/ of the source "
            "distribution; every command's --help describes it"
        )
    pages = sorted(p.stem for p in folder.glob("*.md"))
    if args.topic is None:
        print(f"{root / 'README.md'}")
        print(f"{folder}: {', '.join(pages)}")
        return 0
    if args.topic not in pages:
        raise GearmonError(f"no documentation page {args.topic!r}; pages: {', '.join(pages)}")
    print(folder / f"{args.topic}.md")
    return 0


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
