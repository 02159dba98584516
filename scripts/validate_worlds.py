#!/usr/bin/env python3
"""Today's estimators in both worlds: the figures of docs/validation.md.

For every shipped airframe with a JSBSim model (737, pa28, uav20), sink rates 1, 2 and 3 m/s, and
the strut conditions "all healthy" and "one strut worn" (each strut in turn at ``--worn``, the
others healthy), one landing is simulated in each world (``quarter-car`` and
``coupled``, the airframe's default noise, one seed per landing), written as a MAVLink log by
``gearmon simulate --tlog``'s writer and analysed by ``gearmon analyze`` twice: from the two
accelerometers (``analyze_log``), from the CG IMU alone (``cg_only=True``) and, in the coupled world,
by the rigid airframe's path (``airframe_model="rigid"``). The truth is the
health each oleo was simulated with. The rows go to ``--out`` (JSON lines, one per strut and
path); ``--markdown`` prints the tables of docs/validation.md from them.

    python scripts/validate_worlds.py --out validation.jsonl            # about 25 CPU minutes
    python scripts/validate_worlds.py --markdown validation.jsonl
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any

AIRFRAMES = ("737", "pa28", "uav20")
SINK_RATES = (1.0, 2.0, 3.0)
WORLDS = ("quarter-car", "coupled")
#: The paths each landing is analysed by: the quarter car's two-accelerometer and CG-only paths, and
#: (coupled world only) the rigid airframe's (``analyze --airframe-model rigid``).
METHODS = ("two-accelerometer", "cg-only", "rigid")


def conditions(struts: list[str], worn: float) -> list[tuple[str, dict[str, float]]]:
    """(label, health per strut) of the sweep: healthy, each strut worn alone, both mains worn. [-]"""
    out = [("healthy", {})]
    out += [(f"{s} worn", {s: worn}) for s in struts]
    return out


def one_case(args: tuple[str, str, float, str, dict[str, float], int]) -> list[dict[str, Any]]:
    """One landing in one world, analysed by both paths: a row per strut and path."""
    aircraft, world, sink, label, health, seed = args
    from gearmon.core.rules import verdict
    from gearmon.pipeline.analyze import analyze_log
    from gearmon.sim.airframe import load_airframe
    from gearmon.sim.coupled_landing import coupled_landing
    from gearmon.sim.landing import simulate_landing
    from gearmon.sim.synthetic import flight_record
    from gearmon.telemetry.writer import write_tlog

    frame = load_airframe(aircraft)
    simulate = coupled_landing if world == "coupled" else simulate_landing
    t0 = time.process_time()
    landing = simulate(frame, sink_rate=sink, health=health, noise=frame.noise_rms, seed=seed)
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "landing.tlog"
        write_tlog(path, flight_record(landing))
        methods = [("two-accelerometer", False, "quarter-car"), ("cg-only", True, "quarter-car")]
        if world == "coupled":  # the rigid airframe's path: its own world only
            methods.append(("rigid", False, "rigid"))
        for method, cg_only, model in methods:
            analysis = analyze_log(path, frame, cg_only=cg_only, airframe_model=model)
            got = {s.assessment.name: s for s in analysis.landings[0].struts} if analysis.landings else {}
            for s in landing.struts:
                a = got.get(s.name)
                d = a.to_dict() if a is not None else {"assessable": False, "reason": "no landing found"}
                rows.append(
                    {
                        "aircraft": aircraft, "world": world, "sink": sink, "condition": label, "strut": s.name,
                        "method": method, "health_true": s.health, "service": frame.service_health,
                        "assessable": bool(d.get("assessable")), "reason": d.get("reason"),
                        "health": d.get("health"), "health_sigma": d.get("health_sigma"),
                        "stiffness": d.get("stiffness_ratio"),
                        "verdict": verdict(a.assessment, frame.service_health) if a is not None else "NOT ASSESSED",
                        "cpu": time.process_time() - t0,
                    }
                )  # fmt: skip
    return rows


def run(out: Path, worn: float, workers: int) -> None:
    from gearmon.sim.airframe import load_airframe

    jobs = []
    seed = 2300
    for aircraft in AIRFRAMES:
        struts = [s.name for s in load_airframe(aircraft).struts]
        for sink in SINK_RATES:
            for label, health in conditions(struts, worn):
                for world in WORLDS:
                    jobs.append((aircraft, world, sink, label, health, seed))
                seed += 1
    with out.open("w") as fh, ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        for k, rows in enumerate(pool.map(one_case, jobs), 1):
            for row in rows:
                fh.write(json.dumps(row) + "\n")
            fh.flush()
            print(
                f"{k}/{len(jobs)} {rows[0]['aircraft']} {rows[0]['world']} {rows[0]['sink']:g} m/s {rows[0]['condition']}",
                file=sys.stderr,
            )


def _cell(rows: list[dict[str, Any]]) -> str:
    """'read health (min-max) / verdicts' of the rows of one table cell."""
    read = [r for r in rows if r["assessable"]]
    refused = len(rows) - len(read)
    if not read:
        return f"refused {refused}/{len(rows)}"
    values = [r["health"] for r in read]
    z = [abs(r["health"] - r["health_true"]) / r["health_sigma"] for r in read if r["health_sigma"]]
    verdicts: dict[str, int] = {}
    for r in read:
        verdicts[r["verdict"]] = verdicts.get(r["verdict"], 0) + 1
    text = f"{min(values):.2f}-{max(values):.2f}" if len(values) > 1 else f"{values[0]:.2f}"
    stiff = [r["stiffness"] for r in read if r.get("stiffness") is not None]
    if stiff:
        text += f", stiffness {min(stiff):.2f}-{max(stiff):.2f}" if len(stiff) > 1 else f", stiffness {stiff[0]:.2f}"
    beyond = sum(1 for v in z if v > 3.0)
    extra = f"; {beyond}/{len(z)} > 3 sigma" if z else ""
    refusals = f"; refused {refused}" if refused else ""
    return f"{text} ({', '.join(f'{v} {n}' for v, n in sorted(verdicts.items()))}{extra}{refusals})"


def markdown(path: Path) -> None:
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    for method in METHODS:
        print(f"\n### {method}\n")
        print("| airframe | condition | strut | truth | quarter-car world | coupled world |")
        print("| --- | --- | --- | ---: | --- | --- |")
        keys = sorted({(r["aircraft"], r["condition"], r["strut"], r["health_true"]) for r in rows if r["method"] == method},
                      key=lambda k: (AIRFRAMES.index(k[0]), k[1] != "healthy", k[1], k[2]))  # fmt: skip
        for aircraft, condition, strut, truth in keys:
            cells = []
            for world in WORLDS:
                sel = [
                    r
                    for r in rows
                    if (r["aircraft"], r["condition"], r["strut"], r["world"], r["method"])
                    == (aircraft, condition, strut, world, method)
                ]
                cells.append(_cell(sel) if sel else "-")
            print(f"| {aircraft} | {condition} | {strut} | {truth:g} | {cells[0]} | {cells[1]} |")
    print("\n### Safety: a strut below its service threshold read OK\n")
    for world in WORLDS:
        for method in METHODS:
            sel = [r for r in rows if r["world"] == world and r["method"] == method and r["health_true"] < r["service"]]
            ok = [r for r in sel if r["verdict"] == "OK"]
            listed = "; ".join(
                f"{r['aircraft']} {r['sink']:g} m/s {r['condition']} {r['strut']} read {r['health']:.2f}" for r in ok
            )
            print(f"- {world}, {method}: {len(ok)} of {len(sel)} worn struts read OK" + (f": {listed}" if ok else ""))
        healthy = [r for r in rows if r["world"] == world and r["health_true"] >= 1.0 and r["assessable"]]
        service = [r for r in healthy if r["verdict"] == "SERVICE"]
        print(f"- {world}: {len(service)} of {len(healthy)} readings of healthy struts (both paths) say SERVICE")
    cpu = {w: [r["cpu"] for r in rows if r["world"] == w] for w in WORLDS}
    print("\nCPU per landing (simulation and both analyses): " + ", ".join(
        f"{w} {sum(v) / len(v):.1f} s" for w, v in cpu.items() if v))  # fmt: skip


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="run the sweep, writing JSON lines here")
    parser.add_argument("--markdown", type=Path, help="print docs/validation.md's tables from a sweep's JSON lines")
    parser.add_argument("--worn", type=float, default=0.3, help="health of a worn strut [-] (default 0.3)")
    parser.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    args = parser.parse_args()
    if args.out:
        run(args.out, args.worn, args.workers)
    if args.markdown:
        markdown(args.markdown)
    return 0


if __name__ == "__main__":
    sys.exit(main())
