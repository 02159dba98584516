#!/usr/bin/env python3
"""The coupled world's cost (issue 23, acceptance 5): one 737 landing as a process, both worlds.

Runs ``gearmon simulate --sink-rate 2`` (the default airframe, the 737) as a subprocess in the
quarter-car world (today's default) and with ``--world coupled``, alternately, ``--repeat`` times
each, with an empty calibration cache per run, and reports the median CPU time (user + system of
the child, so the figure does not depend on what else the machine runs) and wall time of each, the
machine's 1-minute load average before and after, and the ratio coupled / quarter-car. Target:
the coupled landing within 2x the quarter-car one.

    python scripts/bench_world.py [--repeat 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Any

TARGET_RATIO = 2.0


def once(world: str) -> tuple[float, float]:
    """CPU [s] and wall [s] of one ``gearmon simulate --sink-rate 2`` process in ``world``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, GEARMON_CACHE=cache)
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "gearmon", "simulate", "--sink-rate", "2", "--world", world, "--json"],
            check=True, env=env, stdout=subprocess.DEVNULL,
        )  # fmt: skip
        wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), wall


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per world (default 3)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    runs: dict[str, list[tuple[float, float]]] = {"quarter-car": [], "coupled": []}
    for _ in range(args.repeat):
        for world in runs:
            runs[world].append(once(world))
    load_after = os.getloadavg()[0]
    out: dict[str, Any] = {"load_1min": [load_before, load_after], "repeat": args.repeat}
    for world, values in runs.items():
        cpu, wall = [c for c, _ in values], [w for _, w in values]
        out[world] = {"cpu_median": statistics.median(cpu), "wall_median": statistics.median(wall), "cpu_all": cpu}
    ratio = out["coupled"]["cpu_median"] / out["quarter-car"]["cpu_median"]
    out["ratio_cpu"] = ratio
    out["pass"] = ratio <= TARGET_RATIO
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        for world in runs:
            w = out[world]
            print(f"{world:12s} CPU {w['cpu_median']:.2f} s (wall {w['wall_median']:.2f} s), runs {w['cpu_all']}")
        print(f"coupled / quarter-car CPU: {ratio:.2f} (target <= {TARGET_RATIO:g}); load {load_before:.1f} -> {load_after:.1f}")
    return 0 if out["pass"] else 1


if __name__ == "__main__":
    sys.exit(main())
