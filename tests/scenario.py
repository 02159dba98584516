"""The degradation scenario of issue 5, shared by the tests that need it (``degradation`` fixture).

200 landings of the 737 (JSBSim touchdown, oleo models, the airframe's default accelerometer noise),
sink rates drawn from U(1, 3) m/s with a fixed seed, the left main strut's damper health falling
linearly from 1.0 at the first landing to 0.5 at the last, the other struts healthy.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from typing import Any

import numpy as np

LANDINGS = 200
SEED = 2026
WEARING = "left_main"


def scenario_truth() -> tuple[np.ndarray, np.ndarray]:
    """Sink rates [m/s] drawn from U(1, 3) (seeded) and the wearing strut's true health [-] per landing."""
    rng = np.random.default_rng(SEED)
    return rng.uniform(1.0, 3.0, LANDINGS), 1.0 - 0.5 * np.arange(LANDINGS) / (LANDINGS - 1)


def one_landing(i: int) -> dict[str, Any]:
    """Simulate landing ``i`` and assess every strut: landing figures and per-strut assessments (SI)."""
    from gearmon.airframe import load_airframe
    from gearmon.landing import assess_landing, simulate_landing

    frame = load_airframe("737")
    sink, truth = scenario_truth()
    landing = simulate_landing(
        frame, sink_rate=float(sink[i]), health={WEARING: float(truth[i])}, noise=frame.noise_rms, seed=SEED + i
    )
    return {
        "sink_rate": landing.sink_rate,
        "peak_load_factor": landing.peak_load_factor,
        "hard_landing_reasons": landing.hard_landing_reasons(),
        "struts": {a.name: a.to_dict() for a in assess_landing(landing)},
    }


def run_scenario() -> list[dict[str, Any]]:
    """All landings, on two processes (about 70 s on two idle cores)."""
    with ProcessPoolExecutor(max_workers=2, mp_context=get_context("spawn")) as pool:
        return list(pool.map(one_landing, range(LANDINGS), chunksize=10))
