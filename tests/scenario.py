"""The degradation scenarios, shared by the tests that need them (``degradation`` fixture).

200 landings of the 737 (JSBSim touchdown, oleo models, the airframe's default accelerometer noise),
sink rates drawn from U(1, 3) m/s with a fixed seed, the other struts healthy, the left main strut's
damper health falling linearly from 1.0 at the first landing

* to 0.5 at the last (issue 5's scenario: the top-level keys of each landing), and
* to 0.05 at the last (issue 12's: a damper that fails outright, under ``"failure"``), on the same
  JSBSim runs (the oleo models do not feed back into JSBSim) with its own noise.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from typing import Any

import numpy as np

LANDINGS = 200
SEED = 2026
WEARING = "left_main"


#: The wearing strut's health at the last landing, in issue 5's scenario and in issue 12's. [-]
LAST_HEALTH = 0.5
FAILED_HEALTH = 0.05


def scenario_truth(last: float = LAST_HEALTH) -> tuple[np.ndarray, np.ndarray]:
    """Sink rates [m/s] drawn from U(1, 3) (seeded) and the wearing strut's true health [-] per landing,
    linear from 1.0 to ``last``."""
    rng = np.random.default_rng(SEED)
    return rng.uniform(1.0, 3.0, LANDINGS), 1.0 - (1.0 - last) * np.arange(LANDINGS) / (LANDINGS - 1)


def one_landing(i: int) -> dict[str, Any]:
    """Simulate landing ``i`` and assess every strut: landing figures and per-strut assessments (SI),
    for issue 5's wear at the top level and issue 12's under ``"failure"``."""
    from gearmon.sim.airframe import load_airframe
    from gearmon.sim.landing import assess_landing, simulate_landing

    frame = load_airframe("737")
    sink, truth = scenario_truth()
    _, failing = scenario_truth(FAILED_HEALTH)
    landing = simulate_landing(
        frame, sink_rate=float(sink[i]), health={WEARING: float(truth[i])}, noise=frame.noise_rms, seed=SEED + i
    )
    failed = simulate_landing(
        frame,
        sink_rate=float(sink[i]),
        health={WEARING: float(failing[i])},
        noise=frame.noise_rms,
        seed=SEED + LANDINGS + i,
        run=landing.run,
    )
    return {
        "sink_rate": landing.sink_rate,
        "peak_load_factor": landing.peak_load_factor,
        "hard_landing_reasons": landing.hard_landing_reasons(),
        "struts": {a.name: a.to_dict() for a in assess_landing(landing)},
        "failure": {
            "hard_landing_reasons": failed.hard_landing_reasons(),
            "struts": {a.name: a.to_dict() for a in assess_landing(failed)},
        },
    }


def run_scenario() -> list[dict[str, Any]]:
    """All landings, on two processes (about 70 s on two idle cores)."""
    with ProcessPoolExecutor(max_workers=2, mp_context=get_context("spawn")) as pool:
        return list(pool.map(one_landing, range(LANDINGS), chunksize=10))


#: Issue 13's wear shapes of the wearing strut beside the slow one (the scenario's own): the true health
#: per landing. fast: 1.0 for 10 landings, 1.0 -> 0.5 over the next 10, 0.5 for 20; step: 1.0 for 20
#: landings, then 0.45 (a seal failure) for 20. [-]
SHAPES: dict[str, np.ndarray] = {
    "fast": np.concatenate([np.ones(10), 1.0 - 0.5 * np.arange(1, 11) / 10, np.full(20, 0.5)]),
    "step": np.concatenate([np.ones(20), np.full(20, 0.45)]),
}


def shape_readings(
    scenario: list[dict[str, Any]], truth: np.ndarray, sources: tuple[str, ...] = ("wear", "failure")
) -> list[tuple[float, float]]:
    """The wearing strut's readings (health, standard error) [-] for a series of true healths, from the scenario.

    Each landing of ``truth`` takes the unused reading of the two scenarios (wear to 0.5 and failure
    to 0.05, 400 JSBSim landings) whose simulated health is nearest its own, and keeps that
    reading's error and standard error: ``(truth + (h - h_true), sigma_h)``. The readings are the
    identification's, with its real errors; only their truth is moved. ``sources``: the scenarios whose
    readings are drawn (``"wear"``, ``"failure"``).
    """
    _, wear = scenario_truth()
    _, failure = scenario_truth(FAILED_HEALTH)
    pool = []
    if "wear" in sources:
        pool += [(float(wear[i]), m["struts"][WEARING]) for i, m in enumerate(scenario)]
    if "failure" in sources:
        pool += [(float(failure[i]), m["failure"]["struts"][WEARING]) for i, m in enumerate(scenario)]
    used: set[int] = set()
    out = []
    for t in truth:
        order = sorted(range(len(pool)), key=lambda k: (abs(pool[k][0] - t), k))
        k = next(k for k in order if k not in used and pool[k][1]["assessable"])
        used.add(k)
        simulated, reading = pool[k]
        out.append((float(t) + reading["health"] - simulated, reading["health_sigma"]))
    return out
