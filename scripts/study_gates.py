"""The data-quality gates' study (docs/analyze.md, "Data-quality gates"): saturation and fuselage-vs-gear consistency.

Every shipped airframe (``aircraft/*``: 737, pa28, uav20 and the two templates, whose struts have no
gear stream and are identified from the CG IMU alone), sink rates 1, 2 and 3 m/s, every strut's
damper at health 1.0, 0.5 and 0.05 (healthy, worn, failed), with the airframe's default noise and
without noise. Each landing goes the way a user's does: ``gearmon simulate --tlog`` (one JSBSim run
per airframe and sink rate), read back and analysed (``gearmon.pipeline.analyze.analyze_data``, which runs the
gates). The script prints, over the valid landings, the figures the gates' thresholds rest on:

* saturation (``gearmon.pipeline.gates.flat_top``): the longest run of samples exactly at a record's extreme
  and the step into and out of it (in the record's resolution), per accelerometer (gear streams and
  the CG IMU), and whether any landing was flagged;
* consistency (``gearmon.pipeline.gates.consistency``): the fuselage-over-gear velocity-change ratio and
  the lag of the fuselage's half velocity change behind the gear's, per strut with a gear stream.

Then, on the same landings, the faults: each gear record (and the CG IMU) clipped at 60 % of its peak
deviation from its median (and at 90 %); the gear record's sign flipped, scaled by 1/g (a record in g read as m/s^2) and by g,
dead (held at 1 g), swapped with the fuselage record above the strut, the left main's gear stream
given the nose's record (mislabelled), and a fuselage record from another landing (the next sink
rate's). It prints how many of each are caught, and by which gate.

Run: ``python scripts/study_gates.py [--workers 2]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import tempfile
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

AIRFRAMES = ("737", "pa28", "uav20", "template_ga", "template_uav")
SINK_RATES = (1.0, 2.0, 3.0)
HEALTHS = (1.0, 0.5, 0.05)
#: Which gate a reason names: (gate, text of its reason).
GATE_NAMES = (
    ("saturation", "saturated:"),
    ("dead channel", "dead channel:"),
    ("noise", "accelerometer noise"),
    ("lag", "half its velocity change"),
    ("velocity ratio", "its velocity change over the impact"),
    ("gap", "a gap of"),
)
#: Clip levels of the fault study, as fractions of the record's peak. [-]
CLIP_LEVELS = (0.6, 0.9)


def _stream_key(log: Any, spec: Any) -> tuple[str, str]:
    """The LogData stream name and field of an accelerometer spec (as ``gearmon.pipeline.analyze.gear_stream`` reads it)."""
    from gearmon.telemetry.records import StreamSpec

    if log.format == "csv":
        return f"gear:{spec.label}", "acc"
    if spec.message == StreamSpec.NAMED:
        return f"{spec.message}:{spec.field}", "value"
    return spec.message, spec.field


def with_field(log: Any, name: str, key: str, values: np.ndarray) -> Any:
    """A copy of ``log`` whose stream ``name`` has ``values`` in field ``key`` (raw, as read)."""
    stream = log.streams[name]
    streams = dict(log.streams)
    streams[name] = dataclasses.replace(stream, fields={**stream.fields, key: values})
    return dataclasses.replace(log, streams=streams)


def clip_at(raw: np.ndarray, fraction: float) -> np.ndarray:
    """``raw`` clipped at ``fraction`` of its largest deviation from its median (the level at rest), both ways."""
    level = float(np.median(raw))
    dev = raw - level
    peak = float(np.max(np.abs(dev)))
    return level + np.clip(dev, -fraction * peak, fraction * peak)


def faults(log: Any, frame: Any, analysis: Any, other: Any | None) -> list[tuple[str, str, str | None]]:
    """(fault, strut, the gate's reason or None) for every fault applied to one analysed landing."""
    from gearmon.pipeline import gates
    from gearmon.pipeline.analyze import cg_imu
    from gearmon.telemetry.records import StreamSpec

    out: list[tuple[str, str, str | None]] = []
    landing = analysis.landings[0]

    def check(variant: Any, result: Any) -> str | None:
        sources = gates._Sources(variant, frame, landing.touchdown)
        strut = frame.strut(result.assessment.name)
        return gates.strut_fault(sources, strut, result, math.inf)

    imu = cg_imu(log, 0, frame)
    for result in landing.struts:
        strut = frame.strut(result.assessment.name)
        if strut.gear_stream and result.assessment.identification_method != "cg_only":
            spec = StreamSpec.parse(strut.gear_stream, strut.gear_rate or 1.0)
            name, key = _stream_key(log, spec)
            raw = np.asarray(log.streams[name].fields[key], dtype=float)
            for fraction in CLIP_LEVELS:
                variant = with_field(log, name, key, clip_at(raw, fraction))
                top = gates.flat_top(
                    log.streams[name].t, -variant.streams[name].fields[key], landing.touchdown.time - 2.0, math.inf
                )
                out.append((f"gear clipped at {fraction:.0%}", strut.name, check(variant, result)))
                out.append((f"flat top {fraction:.0%}", strut.name, f"{top.length} {top.drop}"))
            g0 = 9.80665
            variants = {
                "gear sign flipped": -raw,
                "gear in g": raw / g0,
                "gear scaled by g": raw * g0,
                "gear dead (1 g)": np.full_like(raw, float(np.median(raw))),
            }
            for what, values in variants.items():
                out.append((what, strut.name, check(with_field(log, name, key, values), result)))
            # swapped: the gear stream carries the fuselage above the strut (CG IMU moved there), and the CG IMU the gear
            if imu is not None and imu.p is not None and imu.q is not None:
                from gearmon.core.kinematics import vertical_at_point

                above = vertical_at_point(imu.t, imu.f_up, imu.p, imu.q, strut.position)
                t_g = log.streams[name].t
                swapped = with_field(log, name, key, -np.interp(t_g, imu.t, above))
                imu_name = imu.name
                t_i = log.streams[imu_name].t
                g_up = -raw
                # the CG IMU then reads the gear; its rates are kept (zero lever effect at the CG)
                swapped = with_field(swapped, imu_name, "zacc", -np.interp(t_i, t_g, g_up))
                out.append(("gear and fuselage swapped", strut.name, check(swapped, result)))
            if strut.name == "left_main":
                nose = frame.strut("nose")
                if nose.gear_stream:
                    nspec = StreamSpec.parse(nose.gear_stream, nose.gear_rate or 1.0)
                    nname, nkey = _stream_key(log, nspec)
                    values = np.interp(log.streams[name].t, log.streams[nname].t, log.streams[nname].fields[nkey])
                    out.append(
                        ("left main given the nose's gear record", strut.name, check(with_field(log, name, key, values), result))
                    )
            if other is not None:
                # another landing's CG IMU (the next sink rate's, same airframe and health) on this log's clock
                oname = imu.name if imu is not None else None
                if oname and oname in other.streams:
                    o = other.streams[oname]
                    mixed = log
                    for k in ("zacc", "xgyro", "ygyro"):
                        mixed = with_field(mixed, oname, k, np.interp(log.streams[oname].t, o.t, o.fields[k]))
                    out.append(("fuselage from another landing", strut.name, check(mixed, result)))
    if imu is not None:
        raw = np.asarray(log.streams[imu.name].fields["zacc"], dtype=float)
        for fraction in CLIP_LEVELS:
            clipped = clip_at(raw, fraction)
            variant = with_field(log, imu.name, "zacc", clipped)
            for result in landing.struts:
                out.append((f"CG IMU clipped at {fraction:.0%} of its deviation", result.assessment.name, check(variant, result)))
    return out


def _valid_figures(log: Any, frame: Any, ld: Any) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """One valid landing's figures: per strut its assessment, flat top and consistency; the CG IMU's flat top."""
    from gearmon.pipeline import gates
    from gearmon.pipeline.analyze import cg_imu
    from gearmon.telemetry.records import StreamSpec

    imu = cg_imu(log, 0, frame)
    tops = {}
    if imu is not None:
        tops["CG IMU"] = gates.flat_top(imu.t, imu.f_up, ld.touchdown.time - 2.0, ld.touchdown.time + 15.0)
    struts = []
    for result in ld.struts:
        strut = frame.strut(result.assessment.name)
        entry: dict[str, Any] = {
            "name": strut.name,
            "assessable": result.assessment.assessable,
            "reason": result.assessment.reason,
        }
        if strut.gear_stream and result.assessment.identification_method != "cg_only":
            spec = StreamSpec.parse(strut.gear_stream, strut.gear_rate or 1.0)
            sources = gates._Sources(log, frame, ld.touchdown)
            g = sources.stream(spec)
            c = result.contact_time
            if g is not None:
                entry["top"] = gates.flat_top(g[0], g[1], ld.touchdown.time - 2.0, c + 15.0)
            fus = gates._fuselage(sources, strut)
            if g is not None and fus is not None:
                fc = float(frame.quarter_car(strut).fc)
                c = gates.strut_consistency(g, fus[1], fus[3], fc, c, math.inf)
                if c is not None:
                    entry["consistency"] = c
        struts.append(entry)
    return struts, tops


def _other_log(frame: Any, sink: float, health: float, noise: float, seed: int, other_run: Any, path: Path) -> tuple[Any, Any]:
    """Another landing of the same airframe and health at the next sink rate, written to ``path`` and read
    back: the JSBSim run (reused across healths) and the log."""
    from gearmon.sim.landing import simulate_landing
    from gearmon.sim.synthetic import flight_record
    from gearmon.telemetry.readers import read_log
    from gearmon.telemetry.writer import write_tlog

    next_sink = SINK_RATES[(SINK_RATES.index(sink) + 1) % len(SINK_RATES)]
    if other_run is None:
        other_run = simulate_landing(frame, sink_rate=next_sink, noise=noise, seed=seed + 1).run
    other = simulate_landing(
        frame,
        sink_rate=next_sink,
        health=dict.fromkeys((s.name for s in frame.struts), health),
        noise=noise,
        seed=seed + 1,
        run=other_run,
    )
    write_tlog(path, flight_record(other))
    return other_run, read_log(path)


def one_case(frame_name: str, sink: float) -> list[dict[str, Any]]:
    """Every health and noise of one airframe and sink rate: the valid figures and the faults."""
    from gearmon.pipeline.analyze import analyze_data
    from gearmon.pipeline.cache import CalibrationCache
    from gearmon.sim.airframe import load_airframe
    from gearmon.sim.landing import simulate_landing
    from gearmon.sim.synthetic import flight_record
    from gearmon.telemetry.readers import read_log
    from gearmon.telemetry.writer import write_tlog

    frame = load_airframe(frame_name)
    cache = CalibrationCache()
    rows: list[dict[str, Any]] = []
    folder = Path(tempfile.mkdtemp(prefix="gates-"))
    run = None
    other_run = None
    for health in HEALTHS:
        for noisy in (True, False):
            noise = frame.noise_rms if noisy else 0.0
            seed = int(100 * sink + 10 * health) + (0 if noisy else 7)
            landing = simulate_landing(
                frame,
                sink_rate=sink,
                health=dict.fromkeys((s.name for s in frame.struts), health),
                noise=noise,
                seed=seed,
                run=run,
            )
            run = landing.run
            path = folder / f"{frame_name}-{sink}-{health}-{noisy}.tlog"
            write_tlog(path, flight_record(landing))
            log = read_log(path)
            analysis = analyze_data(log, frame, cache=cache)
            row: dict[str, Any] = {
                "airframe": frame_name,
                "sink": sink,
                "health": health,
                "noisy": noisy,
                "struts": [],
                "faults": [],
            }
            if len(analysis.landings) != 1:
                row["error"] = f"{len(analysis.landings)} landings"
                rows.append(row)
                continue
            ld = analysis.landings[0]
            row["notes"] = [n for n in ld.notes if n.startswith("data quality")]
            row["struts"], row["tops"] = _valid_figures(log, frame, ld)
            if noisy:
                opath = folder / f"other-{frame_name}-{sink}-{health}.tlog"
                other_run, other_log = _other_log(frame, sink, health, noise, seed, other_run, opath)
                row["faults"] = faults(log, frame, analysis, other_log)
            rows.append(row)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    cases = [(a, s) for a in AIRFRAMES for s in SINK_RATES]
    with ProcessPoolExecutor(max_workers=args.workers, mp_context=get_context("spawn")) as pool:
        rows = [r for rs in pool.map(one_case, *zip(*cases, strict=True)) for r in rs]
    print(f"{len(rows)} landings; errors: {[r for r in rows if 'error' in r]}")
    flagged = [(r["airframe"], r["sink"], r["health"], r["noisy"], r["notes"]) for r in rows if r.get("notes")]
    print(f"valid landings with a data-quality note: {len(flagged)}")
    for f in flagged:
        print("   ", f)
    for noisy in (True, False):
        sel = [r for r in rows if r["noisy"] == noisy and "error" not in r]
        print(f"\n== {'default noise' if noisy else 'noise-free'}: {len(sel)} landings")
        tops = [(r["airframe"], s["name"], s["top"]) for r in sel for s in r["struts"] if "top" in s]
        tops += [(r["airframe"], k, v) for r in sel for k, v in r["tops"].items()]
        longest = max(tops, key=lambda x: (x[2].length, x[2].drop if math.isfinite(x[2].drop) else 0))
        print(f"flat tops: {len(tops)} records; run lengths {sorted({t[2].length for t in tops})}; longest {longest}")
        runs = [t for t in tops if t[2].length >= 2]
        if runs:
            print(f"  runs >= 2: {len(runs)}, largest drop among them {max(t[2].drop for t in runs):.2f} resolutions")
            for t in sorted(runs, key=lambda x: -x[2].length)[:8]:
                print("   ", t[0], t[1], t[2])
        cons = [
            (r["airframe"], r["sink"], r["health"], s["name"], s["consistency"])
            for r in sel
            for s in r["struts"]
            if "consistency" in s
        ]
        if cons:
            vr = np.array([c[4].velocity_ratio for c in cons])
            lag = np.array([c[4].lag for c in cons])
            print(
                f"consistency: {len(cons)} struts; velocity ratio {vr.min():.3f}-{vr.max():.3f} (median {np.median(vr):.3f}); "
                f"lag {lag.min() * 1000:.1f}-{lag.max() * 1000:.1f} ms"
            )
            for c in sorted(cons, key=lambda c: c[4].lag)[:4]:
                print(f"    lag: {c[0]} {c[1]} m/s h={c[2]} {c[3]}: {c[4].lag * 1000:.1f} ms")
            for c in sorted(cons, key=lambda c: c[4].velocity_ratio)[:3] + sorted(cons, key=lambda c: c[4].velocity_ratio)[-3:]:
                print(
                    f"    {c[0]} {c[1]} m/s h={c[2]} {c[3]}: ratio {c[4].velocity_ratio:.3f} "
                    f"({c[4].fuselage_dv:.3f}/{c[4].gear_dv:.3f})"
                )
    print("\n== faults (default noise)")
    table: dict[str, list[str | None]] = {}
    for r in rows:
        for what, _strut, reason in r.get("faults", []):
            table.setdefault(what, []).append(reason)
    for what in [w for w in table if w.startswith("flat top")]:
        pairs = [tuple(float(v) for v in str(x).split()) for x in table.pop(what)]
        finite = [p for p in pairs if math.isfinite(p[1])]
        print(
            f"gear {what} (the clip run): length {min(p[0] for p in pairs):.0f}-{max(p[0] for p in pairs):.0f} samples, "
            f"drop >= {min(p[1] for p in finite):.1f} resolutions; {len(pairs) - len(finite)} records clipped flat throughout"
        )
    for what, reasons in table.items():
        caught = [x for x in reasons if x]
        kinds: dict[str, int] = {}
        for x in caught:
            key = next((k for k, text in GATE_NAMES if text in x), x.split(" ")[0] + " " + x.split(" ")[1] if " " in x else x)
            kinds[key] = kinds.get(key, 0) + 1
        print(f"{what:<45} caught {len(caught)}/{len(reasons)}  {kinds}")
    missed = [(r["airframe"], r["sink"], r["health"], w, s) for r in rows for w, s, x in r.get("faults", []) if not x]
    for m in missed[:60]:
        print("   missed:", m)


if __name__ == "__main__":
    main()
