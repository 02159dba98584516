#!/usr/bin/env python
"""Derive each strut's nominal damper coefficient a2 for an airframe file (a design aid).

The airframe files give every strut a power-law damper ``F = a2 |v|^alpha sgn v``. Its nominal
``a2`` is chosen here, not guessed: the one for which a landing at the reference sink rate gives
the strut an equivalent linear damping ratio (section 5 of the paper: the linear strut with the
same damping index, tire and shock) equal to the target. A well-damped oleo is near critical; the
target 1.0 also keeps degraded dampers (health 0.35-1) on the rising branch of the index curve,
where the method can tell them apart. The script prints ``a2`` and, as a check, the equivalent
damping ratio, index and peak stroke for several sink rates and health values.

    python scripts/derive_dampers.py 737 --alpha 1.5 --target 1.0 --sink-rate 1.5
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from scipy.optimize import brentq

from gearmon.core import assess, dsp
from gearmon.core.errors import GearmonError
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import simulate
from gearmon.sim import airframe

FS = 500.0  # [Hz]
DURATION = 15.0  # [s]


def equivalent(
    frame: airframe.Airframe, strut: airframe.StrutDefinition, a2: float, alpha: float, v0: float
) -> tuple[float, float, float]:
    """(equivalent zeta2 [-], damping index [-], peak stroke [m]) of one landing at shock velocity v0 [m/s]."""
    sigma = float(np.mean(frame.calibration_sigma))
    car = frame.quarter_car(strut).replace(a2=a2, alpha=alpha)
    u = GaussianPulse(v0, sigma, assess.PRE_CONTACT + 3 * sigma).sample(FS, DURATION)
    r = simulate(car, u, FS)
    index = float(dsp.damping_index(r.x1dd, r.x2dd, FS, float(car.fc)))
    return assess.equivalent_damping_ratio(car, u, FS, index), index, float(np.abs(r.stroke).max())


def miss(a2: float, frame: airframe.Airframe, strut: airframe.StrutDefinition, args: argparse.Namespace) -> float:
    """Equivalent damping ratio at the reference sink rate minus the target. [-]"""
    return equivalent(frame, strut, a2, args.alpha, args.sink_rate)[0] - args.target


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("aircraft", help="airframe name or folder")
    parser.add_argument("--alpha", type=float, default=1.5, help="damper exponent [-] (default 1.5)")
    parser.add_argument(
        "--target", type=float, default=1.0, help="equivalent damping ratio at the reference sink rate [-] (default 1.0)"
    )
    parser.add_argument("--sink-rate", type=float, default=1.5, help="reference contact sink rate [m/s] (default 1.5)")
    args = parser.parse_args(argv)
    try:
        frame = airframe.load_airframe(args.aircraft)
        for strut in frame.struts:
            car = frame.quarter_car(strut)
            guess = args.target * (args.alpha + 1) * float(car.omega2) * float(car.M)  # eq. (20) at 1 m/s
            a2 = brentq(miss, 0.2 * guess, 5 * guess, args=(frame, strut, args), xtol=1e-4 * guess)
            print(
                f"{strut.name}: damper_a2 = {a2:.4g}  (alpha {args.alpha:g}, f_c {float(car.fc):.2f} Hz, mu {float(car.mu):.1f})"
            )
            for v0 in (0.5, 1.0, 2.0, 3.0):
                cells = []
                for health in (1.0, 0.7, 0.5, 0.35):
                    z, index, stroke = equivalent(frame, strut, a2 * health, args.alpha, v0)
                    cells.append(f"h {health:.2f}: zeta2e {z:.3f} Id {index:.3f} stroke {stroke:.3f} m")
                print(f"  V0 {v0:.1f} m/s  " + " | ".join(cells))
    except GearmonError as exc:
        print(f"derive_dampers.py: error: {exc}", file=sys.stderr)
        return exc.exit_code
    return 0


if __name__ == "__main__":
    sys.exit(main())
