"""How the Kalman filter's process noise trades tracking against forecast quality (docs/fleet.md).

Synthetic health measurements of a strut wearing linearly from 1.0 to 0.5 over 200 landings, with
Gaussian noise of a given RMS, are tracked by ``gearmon.health`` for several values of
``PROCESS_VARIANCE``; over 200 seeds each, the script counts the runs that miss each of issue 5's
criteria (tracked health within 0.05 after landing 20; SERVICE within 10 landings of the true
crossing; the forecast 50 landings ahead within 15 %).

Run: ``python scripts/study_process_noise.py`` (about a minute).
"""

from __future__ import annotations

import argparse

import numpy as np

from gearmon import health as hl


def study(variance: float, noise: float, seeds: int, threshold: float = 0.7, landings: int = 200) -> dict[str, float]:
    """Miss counts of the three criteria over ``seeds`` runs at one process variance and noise RMS. [-]"""
    hl.PROCESS_VARIANCE = variance
    hl._kalman.cache_clear()
    truth = 1.0 - 0.5 * np.arange(landings) / (landings - 1)
    crossing = int(np.argmax(truth < threshold))
    exact = (1.0 - threshold) / 0.5 * (landings - 1)
    misses = {"health": 0, "service": 0, "forecast": 0}
    errors = []
    for seed in range(seeds):
        z = truth + np.random.default_rng(seed).normal(0.0, noise, landings)
        states = hl.track((float(h), 0.0) for h in z)
        h = np.array([s.health for s in states])
        misses["health"] += int(np.abs(h - truth)[20:].max() >= 0.05)
        raised = int(np.argmax(h < threshold))
        misses["service"] += int(not crossing - 10 <= raised <= crossing + 10)
        at = round(exact) - 50
        fc = hl.forecast(states[at], threshold).landings
        errors.append(fc / (exact - at) - 1.0)
        misses["forecast"] += int(not abs(errors[-1]) <= 0.15)
    return {**misses, "forecast_sd": float(np.nanstd(errors))}


def main() -> None:
    """Print the table of docs/fleet.md."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=200, help="runs per cell (default 200)")
    args = parser.parse_args()
    print(f"{'variance':>9} {'noise':>6} {'health miss':>11} {'service miss':>12} {'forecast miss':>13} {'forecast sd':>11}")
    for variance in (0.0, 1e-8, 1e-7, 1e-6):
        for noise in (0.01, 0.035, 0.06):
            r = study(variance, noise, args.seeds)
            print(
                f"{variance:>9.0e} {noise:>6.3f} {r['health']:>7}/{args.seeds} {r['service']:>8}/{args.seeds} "
                f"{r['forecast']:>9}/{args.seeds} {r['forecast_sd']:>11.3f}"
            )


if __name__ == "__main__":
    main()
