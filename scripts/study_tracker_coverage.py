"""The tracker's 90 % interval on fresh noise (docs/fleet.md, "Held-out coverage"): the failure scenario
rerun on seeds the tracker's constants were never set or checked on.

Per seed ``S``: 200 JSBSim landings of the 737 with sink rates drawn from U(1, 3) m/s (``numpy``
generator seeded ``S``), the left main's damper health falling linearly from 1.0 to 0.05, the nose and
right main healthy, the airframe's default accelerometer noise (landing ``i`` seeded ``S + i``). Each
strut's readings go through ``gearmon.fleet.tracking.track`` and the script prints the share of
landings whose interval ``health +- 1.645 sigma`` covers the true health, per strut and pooled, and
the true health at the misses. The tests' series use seeds 2026 (wear) and 2226 (failure); the noise
study 7001 and 7201; this study was first run on 9001, 9201 and 9401.

Run: ``python scripts/study_tracker_coverage.py [--seeds 9001 9201 9401] [--readings DIR]`` (about 2.5 min
per seed on two idle cores; ``--readings`` keeps each series' readings in ``DIR/seed-S.json`` and reads
them from there next time, so that the tracker alone can be rerun over them).
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

LANDINGS = 200
FAILED_HEALTH = 0.05
WEARING = "left_main"


def truth(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Sink rates [m/s] and the failing strut's true health [-] per landing of the series ``seed``."""
    sink = np.random.default_rng(seed).uniform(1.0, 3.0, LANDINGS)
    return sink, 1.0 - (1.0 - FAILED_HEALTH) * np.arange(LANDINGS) / (LANDINGS - 1)


def one_landing(job: tuple[int, int]) -> dict[str, dict[str, Any]]:
    """Landing ``i`` of series ``seed``: every strut's assessment as a dict (health [-], sigma [-], ...)."""
    from gearmon.sim.airframe import load_airframe
    from gearmon.sim.landing import assess_landing, simulate_landing

    seed, i = job
    frame = load_airframe("737")
    sink, health = truth(seed)
    landing = simulate_landing(
        frame, sink_rate=float(sink[i]), health={WEARING: float(health[i])}, noise=frame.noise_rms, seed=seed + i
    )
    return {a.name: a.to_dict() for a in assess_landing(landing)}


def coverage(seed: int, rows: list[dict[str, dict[str, Any]]]) -> dict[str, np.ndarray]:
    """Per strut, whether each landing's tracked 90 % interval covers the truth [bool]."""
    from gearmon.fleet import tracking

    _, failing = truth(seed)
    hits = {}
    for strut in rows[0]:
        readings = [(r[strut]["health"] if r[strut]["assessable"] else None, r[strut]["health_sigma"]) for r in rows]
        states = tracking.track(readings)
        h = np.array([s.health for s in states])
        sd = np.array([s.health_sigma for s in states])
        true = failing if strut == WEARING else np.ones(LANDINGS)
        hits[strut] = np.abs(h - true) <= tracking.FORECAST_Z * sd
        missed = ", ".join(f"{t:.2f}" for t in true[~hits[strut]][:12])
        print(f"  {strut:<11} {hits[strut].mean():.3f} of {LANDINGS}   misses at truth: {missed or '-'}")
    return hits


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[9001, 9201, 9401], help="series seeds (default 9001 9201 9401)")
    parser.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    parser.add_argument(
        "--readings",
        type=Path,
        help="folder of the series' readings as JSON (seed-S.json): read where present, else simulated and written there",
    )
    args = parser.parse_args(argv)
    pooled = []
    with ProcessPoolExecutor(max_workers=args.workers, mp_context=get_context("spawn")) as pool:
        for seed in args.seeds:
            saved = args.readings / f"seed-{seed}.json" if args.readings else None
            if saved is not None and saved.is_file():
                rows = json.loads(saved.read_text())
            else:
                print(f"seed {seed}: {LANDINGS} landings ...", file=sys.stderr, flush=True)
                rows = list(pool.map(one_landing, [(seed, i) for i in range(LANDINGS)], chunksize=10))
                if saved is not None:
                    saved.parent.mkdir(parents=True, exist_ok=True)
                    saved.write_text(json.dumps(rows))
            print(f"seed {seed}")
            hits = coverage(seed, rows)
            pooled += list(hits.values())
            print(f"  pooled      {np.mean(np.concatenate(list(hits.values()))):.3f}")
    print(f"all seeds pooled {np.mean(np.concatenate(pooled)):.3f} of {sum(h.size for h in pooled)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
