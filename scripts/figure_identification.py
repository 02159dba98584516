#!/usr/bin/env python
"""Estimate against truth over zeta2 at three mass ratios: the paper's index and the identification.

For each mass ratio (10: the paper's; 20: a light aircraft; 40: a transport main strut) and each true
damping ratio of a grid from 0.03 to 1.5, a linear quarter-car (tire 10 Hz, zeta1 0.05, suspension
1 Hz) is driven by the paper's Gaussian shock (V0 2 m/s, sigma 0.02 s) and sampled at 200 Hz with
0.05 m/s^2 of seeded white noise on both accelerometers. Each landing is read two ways: the paper's
``Id`` through its linear calibration for that mass ratio (tire damping 0-0.1, tire stiffness
+-10 %, shock widths 0.01-0.035 s), and :func:`gearmon.core.identify.identify`. The truth is the
simulated strut's ``c2 / (2 sqrt(k2 M))``. Writes ``docs/img/identification.png`` (or --out)
and prints the worst errors.

Usage: scripts/figure_identification.py [--out PATH]
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from gearmon.core import calibration, dsp, identify
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, simulate
from gearmon.core.units import STANDARD_GRAVITY

MASS_RATIOS = (10.0, 20.0, 40.0)
ZETA2 = np.round(np.geomspace(0.03, 1.5, 24), 4)
FS = 200.0
DURATION = 15.0
PRE_CONTACT = 0.1
NOISE = 0.05  # [m/s^2]
F1, F2, ZETA1 = 10.0, 1.0, 0.05  # [Hz], [Hz], [-]


def sweep(mu: float, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Truth, the paper's reading and the identification over ``ZETA2`` at mass ratio ``mu``."""
    w1, w2 = 2 * math.pi * F1, 2 * math.pi * F2
    car = QuarterCar.from_ratios(mu=mu, omega1=w1, omega2=w2, zeta1=ZETA1, zeta2=ZETA2, M=1000.0)
    shock = GaussianPulse(V0=2.0, sigma=0.02, tc=PRE_CONTACT + 0.06).sample(FS, DURATION)
    resp = simulate(car, shock, FS)
    cal = calibration.calibrate_linear(
        mu, w1, w2, fs=FS, duration=DURATION, zeta2=np.round(np.arange(0.02, 2.0001, 0.01), 4),
        zeta1=(0.0, 0.05, 0.1),
        shocks=[GaussianPulse(V0=1.0, sigma=s, tc=PRE_CONTACT + 3 * s) for s in (0.01, 0.035)],
    )  # fmt: skip
    paper, ident, sigma = [], [], []
    for i in range(ZETA2.size):
        gear = resp.x1dd[i] + STANDARD_GRAVITY + rng.normal(0.0, NOISE, shock.size)
        fus = resp.x2dd[i] + STANDARD_GRAVITY + rng.normal(0.0, NOISE, shock.size)
        paper.append(float(cal.estimate(float(dsp.damping_index(gear, fus, FS, F2))).value))
        r = identify.identify(gear, fus, FS, F2, alpha=1.0, rest_samples=round(PRE_CONTACT * FS))
        ident.append(r.zeta2)
        sigma.append(r.zeta2_sigma)
    truth = np.asarray(car.zeta2, dtype=float)
    return {
        "truth": truth,
        "paper": np.array(paper),
        "ident": np.array(ident),
        "sigma": np.array(sigma),
        "turn": np.array(cal.valid_grid_range[0]),
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Draw the figure; returns the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="docs/img/identification.png", help="PNG to write")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    rng = np.random.default_rng(12)
    fig = Figure(figsize=(11, 3.8), layout="constrained")
    axes = fig.subplots(1, len(MASS_RATIOS), sharey=True)
    for ax, mu in zip(axes, MASS_RATIOS, strict=True):
        res = sweep(mu, rng)
        t = res["truth"]
        ax.plot([0.02, 1.6], [0.02, 1.6], color="0.6", lw=1, label="truth")
        ax.axvline(res["turn"], color="tab:red", lw=0.8, ls=":", label=f"index minimum (zeta2 {float(res['turn']):.2f})")
        ax.plot(t, res["paper"], "s", ms=4, mfc="none", color="tab:red", label="paper's index + calibration")
        ax.errorbar(t, res["ident"], yerr=res["sigma"], fmt="o", ms=3, color="tab:blue", label="identification +- 1 sigma")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"mass ratio M/m = {mu:g}")
        ax.set_xlabel("true zeta2 [-]")
        worst_p = float(np.max(np.abs(res["paper"] - t)))
        worst_i = float(np.max(np.abs(res["ident"] - t)))
        print(
            f"mu {mu:g}: worst |error| paper {worst_p:.3f}, identification {worst_i:.4f}; "
            f"index minimum at zeta2 {float(res['turn']):.2f}"
        )
    axes[0].set_ylabel("estimated zeta2 [-]")
    axes[0].legend(fontsize=7, loc="upper left")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
