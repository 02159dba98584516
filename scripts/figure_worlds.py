#!/usr/bin/env python3
"""docs/img/worlds.png: one 737 landing at 2 m/s in the quarter-car and in the coupled world.

Top: the left main's and the nose's load (the quarter car's strut force, its dynamic load with
lift taken equal to weight; the coupled world's tire load). Bottom: the vertical load factor at the CG. In
the quarter-car world each strut is its own quarter car on its static mass share, lift taken equal
to weight; in the coupled world JSBSim's airframe sits on gearmon's legs, the gas springs topped
out against their preload until the tire's load exceeds it.

    python scripts/figure_worlds.py [--out docs/img/worlds.png]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/img/worlds.png"), help="the PNG written")
    args = parser.parse_args()
    from gearmon.sim.airframe import load_airframe
    from gearmon.sim.coupled_landing import coupled_landing
    from gearmon.sim.landing import simulate_landing

    frame = load_airframe("737")
    landings = {
        "quarter-car world": simulate_landing(frame, sink_rate=2.0, duration=8.0),
        "coupled world": coupled_landing(frame, sink_rate=2.0, duration=8.0),
    }
    fig, (ax_force, ax_nz) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for (label, landing), style in zip(landings.items(), ("--", "-"), strict=True):
        run = landing.run
        t = run.t - run.touchdown_time
        for s in landing.struts:
            if s.name not in ("left_main", "nose") or not s.touched:
                continue
            if landing.world == "coupled":
                force = run.contacts[s.definition.contact].force  # the tire's load, from the legs
            else:  # the quarter car's strut force (its dynamic load: lift = weight) on the run's grid
                assert s.response is not None and s.car is not None
                force = np.full(t.size, np.nan)
                start = round(s.record_start * run.fs)
                values = s.car.spring_force(-s.response.stroke) - s.response.damper_force
                stop = min(start + values.size, t.size)
                force[max(start, 0) : stop] = values[max(-start, 0) : stop - start]
            ax_force.plot(t, force / 1e3, style, label=f"{s.name}, {label}")
        ax_nz.plot(t, landing.load_factor, style, label=label)
    ax_force.set_ylabel("load [kN]: quarter car's strut force\n(lift = weight), coupled tire load")
    ax_force.legend(fontsize=8, ncol=2)
    ax_force.grid(alpha=0.3)
    ax_nz.set_ylabel("CG load factor [g]")
    ax_nz.set_xlabel("time since the first gear contact [s]")
    ax_nz.set_xlim(-0.5, 9.0)
    ax_nz.legend(fontsize=8)
    ax_nz.grid(alpha=0.3)
    fig.suptitle("737 at 2 m/s: the same touchdown in the two worlds (gearmon simulate --world)")
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
