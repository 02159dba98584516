"""The tracker's noise study (docs/fleet.md): the measurement floor, the process noise, the jump check.

Part 1, the measurement floor: issue 5's JSBSim degradation scenario (``tests/scenario.py``: 200
landings of the 737, the left main wearing from 1.0 to 0.5, the others healthy, default noise) gives
per landing and strut the identified health ``h``, its standard error ``sigma_h`` and the truth. For
each floor ``f`` the script prints, per strut, the share of landings with
``|h - truth| <= 1.645 sqrt(sigma_h^2 + f^2)`` (90 % if the error is honest) and the RMS of the
standardised error (1 if honest), and the error's spread per sink-rate band.

Part 2, the tracker on the three wear shapes of issue 13 with the identification's real readings:
slow (the scenario's left main), fast (1.0 for 10 landings, 1.0 -> 0.5 over the next 10, then 0.5
for 20) and step (1.0 for 20 landings, then 0.45 for 20), the last two from the scenario's readings
at the nearest simulated health (``scenario.shape_readings``). For several ``HEALTH_WALK``,
``PROCESS_VARIANCE`` and the lower bound of ``SCALE_RANGE``: the share of landings whose 90 %
interval ``h +- 1.645 sigma`` covers the truth and the mean NEES of the health (1 if honest), per shape.

Part 3, forecast quality: synthetic readings (the slow shape plus Gaussian noise of 0.006, the left
main's typical standard error, which the filter is told), 100 seeds: misses of issue 5's criteria
(tracked health within 0.05 after landing 20; SERVICE within 10 landings of the true crossing of
0.7; the forecast 50 landings ahead within 15 %).

Part 4, the systematic error (``--noise-free``): noise-free JSBSim landings of the 737 at 1, 2 and 3
m/s, the left main at health 1.0, 0.7, 0.4, 0.1 and 0.05: the identification's health error per
strut, the part of every reading's error that no number of landings averages away
(``tracking.SYSTEMATIC_ERROR``). About 25 CPU s.

Run: ``python scripts/study_process_noise.py [--seeds 100] [--scenario-json FILE] [--noise-free]`` (parts 1 and 2
run the JSBSim scenario, 200 landings, about 70 s on two idle cores, unless ``--scenario-json``
gives its saved output; ``--save-scenario FILE`` saves it).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from gearmon.fleet import tracking as hl

FLOORS = (0.0, 0.002, 0.005, 0.01, 0.02, 0.03)
#: Two-sided 90 % normal quantile. [-]
Z90 = 1.6449


@contextmanager
def tracker(walk: float, variance: float, scale_low: float, floor: float | None = None) -> Iterator[None]:
    """``gearmon.fleet.tracking`` with other noise constants for the block."""
    names = ("HEALTH_WALK", "PROCESS_VARIANCE", "SCALE_RANGE", "MEASUREMENT_FLOOR")
    saved = [getattr(hl, n) for n in names]
    hl.HEALTH_WALK, hl.PROCESS_VARIANCE = walk, variance
    hl.SCALE_RANGE = (scale_low, hl.SCALE_RANGE[1])
    if floor is not None:
        hl.MEASUREMENT_FLOOR = floor
    hl._kalman.cache_clear()
    try:
        yield
    finally:
        for n, v in zip(names, saved, strict=True):
            setattr(hl, n, v)
        hl._kalman.cache_clear()


def floor_table(scenario: list[dict[str, Any]]) -> list[str]:
    """Part 1: per floor and strut, 90 % coverage of the measurement and the RMS standardised error."""
    _tests_dir()
    from scenario import WEARING, scenario_truth

    _, wearing = scenario_truth()
    names = list(scenario[0]["struts"])
    rows = [f"{'floor':>6} " + " ".join(f"{n + ' cover/rms':>22}" for n in names)]
    for floor in FLOORS:
        cells = []
        for name in names:
            truth = wearing if name == WEARING else np.ones(len(scenario))
            h = np.array([m["struts"][name]["health"] for m in scenario], dtype=float)
            s = np.array([m["struts"][name]["health_sigma"] for m in scenario], dtype=float)
            z = (h - truth) / np.sqrt(s**2 + floor**2)
            ok = np.isfinite(z)
            cells.append(f"{np.mean(np.abs(z[ok]) <= Z90):>14.3f} {np.sqrt(np.mean(z[ok] ** 2)):>7.2f}")
        rows.append(f"{floor:>6.3f} " + " ".join(f"{c:>22}" for c in cells))
    errors = {
        n: np.array([m["struts"][n]["health"] for m in scenario]) - (wearing if n == WEARING else np.ones(len(scenario)))
        for n in names
    }
    sigmas = {n: np.array([m["struts"][n]["health_sigma"] for m in scenario]) for n in names}
    sink = np.array([m["sink_rate"] for m in scenario])
    for lo, hi in ((1.0, 1.5), (1.5, 2.0), (2.0, 2.5), (2.5, 3.0)):
        band = (sink >= lo) & (sink < hi)
        rows.append(
            f"sink {lo:g}-{hi:g} m/s, error mean/sd: "
            + ", ".join(f"{n} {errors[n][band].mean():+.4f}/{errors[n][band].std():.4f}" for n in names)
        )
    rows.append(
        "error RMS / median sigma_h: "
        + ", ".join(f"{n} {np.sqrt(np.mean(errors[n] ** 2)):.4f} / {np.median(sigmas[n]):.4f}" for n in names)
    )
    return rows


def _tests_dir() -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))


def shape_series(scenario: list[dict[str, Any]]) -> dict[str, tuple[np.ndarray, list[tuple[float, float]]]]:
    """Truth [-] and (health, sigma) readings [-] of the three shapes (as ``tests/test_health.py`` builds them)."""
    _tests_dir()
    from scenario import SHAPES, WEARING, scenario_truth, shape_readings

    _, slow = scenario_truth()
    out = {"slow": (slow, [(m["struts"][WEARING]["health"], m["struts"][WEARING]["health_sigma"]) for m in scenario])}
    return out | {name: (truth, shape_readings(scenario, truth)) for name, truth in SHAPES.items()}


def coverage(truth: np.ndarray, readings: list[tuple[float, float]]) -> tuple[float, float]:
    """90 % coverage and mean NEES of the tracked health over one series. [-]"""
    states = hl.track(readings)
    h = np.array([s.health for s in states])
    sd = np.array([s.health_sigma for s in states])
    return float(np.mean(np.abs(h - truth) <= Z90 * sd)), float(np.mean(((h - truth) / sd) ** 2))


def issue5(noise: float, seeds: int, threshold: float = 0.7) -> dict[str, int]:
    """Misses of issue 5's three criteria on the slow shape, out of ``seeds`` synthetic runs. [-]"""
    truth = 1.0 - 0.5 * np.arange(200) / 199
    crossing = int(np.argmax(truth < threshold))
    exact = (1.0 - threshold) / 0.5 * (truth.size - 1)
    misses = {"health": 0, "service": 0, "forecast": 0}
    for seed in range(seeds):
        z = truth + np.random.default_rng(seed).normal(0.0, noise, truth.size)
        states = hl.track((float(h), noise) for h in z)
        h = np.array([s.health for s in states])
        misses["health"] += int(np.abs(h - truth)[20:].max() >= 0.05)
        raised = int(np.argmax(h < threshold))
        misses["service"] += int(not crossing - 10 <= raised <= crossing + 10)
        at = round(exact) - 50
        fc = hl.forecast(states[at], threshold).landings
        misses["forecast"] += int(not abs(fc / (exact - at) - 1.0) <= 0.15)
    return misses


def noise_free_table() -> list[str]:
    """Part 4: the identification's health error on noise-free 737 landings, per sink rate and left-main health. [-]"""
    from gearmon.sim.airframe import load_airframe
    from gearmon.sim.landing import assess_landing, simulate_landing

    frame = load_airframe("737")
    rows = [f"{'sink':>5} {'health':>6} " + " ".join(f"{s.name:>11}" for s in frame.struts)]
    for sink in (1.0, 2.0, 3.0):
        base = simulate_landing(frame, sink_rate=sink, noise=0.0, seed=1)
        for health in (1.0, 0.7, 0.4, 0.1, 0.05):
            landing = simulate_landing(frame, sink_rate=sink, health={"left_main": health}, noise=0.0, seed=1, run=base.run)
            truth = {s.name: s.health for s in landing.struts}
            cells = [f"{a.health - truth[a.name]:>+11.4f}" for a in assess_landing(landing)]
            rows.append(f"{sink:>5.1f} {health:>6.2f} " + " ".join(cells))
    return rows


#: The grid of parts 2 and 3: HEALTH_WALK [-], PROCESS_VARIANCE [1/landing^2], lower bound of SCALE_RANGE [-].
GRID = [(w, v, lo) for w in (0.0, 0.001, 0.002) for v in (1e-8, 1e-7) for lo in (0.05, 0.3, 0.5, 1.0)]


def main() -> None:
    """Print the tables of docs/fleet.md."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--seeds", type=int, default=100, help="synthetic runs per cell of part 3 (default 100)")
    parser.add_argument("--scenario-json", type=Path, help="the JSBSim scenario's saved output instead of running it")
    parser.add_argument("--save-scenario", type=Path, help="save the JSBSim scenario's output here")
    parser.add_argument("--noise-free", action="store_true", help="only part 4: the noise-free identification error")
    args = parser.parse_args()
    if args.noise_free:
        print("part 4: identification health error on noise-free 737 landings (left main worn)")
        print("\n".join(noise_free_table()))
        return
    if args.scenario_json:
        scenario = json.loads(args.scenario_json.read_text())
    else:
        _tests_dir()
        from scenario import run_scenario

        scenario = run_scenario()
        if args.save_scenario:
            args.save_scenario.write_text(json.dumps(scenario))
    print("part 1: the measurement floor (JSBSim degradation scenario, 200 landings)")
    print("\n".join(floor_table(scenario)))
    print()
    chosen = (hl.HEALTH_WALK, hl.PROCESS_VARIANCE, hl.SCALE_RANGE[0])
    series = shape_series(scenario)
    print("part 2: 90 % coverage / mean NEES of the tracked health, the identification's readings (* this gearmon)")
    print(f"{'walk':>6} {'var':>6} {'scale>=':>7} " + " ".join(f"{n:>13}" for n in series) + f" {'pooled':>7}")
    for walk, variance, low in GRID:
        with tracker(walk, variance, low):
            cells = {n: coverage(t, z) for n, (t, z) in series.items()}
        pooled = sum(c[0] * len(series[n][0]) for n, c in cells.items()) / sum(len(t) for t, _ in series.values())
        mark = "*" if (walk, variance, low) == chosen else " "
        print(
            f"{walk:>6.3f} {variance:>6.0e} {low:>7.2f} "
            + " ".join(f"{c:>6.3f} {e:>6.2f}" for c, e in cells.values())
            + f" {pooled:>7.3f} {mark}"
        )
    print()
    print(f"part 3: issue 5's misses (health / service / forecast) of {args.seeds} synthetic runs, noise 0.006")
    for walk, variance, low in GRID:
        if low != chosen[2]:
            continue
        with tracker(walk, variance, low, floor=0.0):  # the synthetic noise is exactly the one reported
            m = issue5(0.006, args.seeds)
        mark = "*" if (walk, variance, low) == chosen else " "
        print(f"{walk:>6.3f} {variance:>6.0e} {low:>7.2f}  {m['health']:>3}/{m['service']}/{m['forecast']:<4} {mark}")


if __name__ == "__main__":
    main()
