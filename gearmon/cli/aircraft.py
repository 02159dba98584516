"""``gearmon aircraft list`` and ``gearmon aircraft show``: the airframe definitions.

The sub-parsers and their handlers, printing the shipped definitions (:mod:`gearmon.sim.airframe`)
as a list, one definition in detail, or JSON.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from gearmon.cli.options import load_airframe
from gearmon.sim.airframe import Airframe


def _cmd_aircraft_list(args: argparse.Namespace) -> int:
    """``gearmon aircraft list``: the shipped airframes."""
    from gearmon.sim.airframe import DEFAULT_AIRFRAME, list_airframes

    names = list_airframes()
    if args.json:
        print(json.dumps([load_airframe(n).to_dict() for n in names], indent=2))
        return 0
    for name in names:
        frame = load_airframe(name)
        default = " (default)" if name == DEFAULT_AIRFRAME else ""
        print(f"{name:<{max(8, *map(len, names))}} {frame.description}{default}")
    return 0


def _mass_properties_line(frame: Airframe) -> str:
    """The inertias the rigid-body recovery uses and where they come from (:mod:`gearmon.sim.mass_properties`)."""
    from gearmon.sim.mass_properties import mass_properties

    mp = mass_properties(frame)
    if mp is None:
        return "inertias: none (give [mass_properties] ixx, iyy in the file, docs/airframe.md)"
    cg = (
        "" if not any(mp.cg) else f"; landing CG ({mp.cg[0]:+.3f}, {mp.cg[1]:+.3f}, {mp.cg[2]:+.3f}) m from the positions' origin"
    )
    return (
        f"inertias ixx {mp.ixx:.4g}, iyy {mp.iyy:.4g}, izz {mp.izz:.4g}, ixz {mp.ixz:.4g} kg m^2 "
        f"(+- {mp.inertia_uncertainty:.0%}; mass +- {mp.mass_uncertainty:.0%}): {mp.source}{cg}"
    )


def _cmd_aircraft_show(args: argparse.Namespace) -> int:
    """``gearmon aircraft show NAME|PATH``: one airframe's definition."""
    frame = load_airframe(args.name)
    if args.json:
        from gearmon.sim.mass_properties import mass_properties

        mp = mass_properties(frame)
        print(json.dumps({**frame.to_dict(), "mass_properties": None if mp is None else mp.to_dict()}, indent=2))
        return 0
    print(f"{frame.name}: {frame.description}")
    print(f"  definition: {frame.path}")
    print(f"  JSBSim model: {frame.jsbsim_model} ({'bundled with jsbsim' if frame.jsbsim_root is None else frame.jsbsim_root})")
    print(f"  landing mass {frame.mass:g} kg, approach speed {frame.approach_speed:g} m/s")
    print(
        f"  hard landing above {frame.sink_rate_limit:g} m/s sink or {frame.load_factor_limit:g} g; "
        f"service below health {frame.service_health:g}"
    )
    noise = f"noise {frame.noise_rms:g} m/s^2, gyro noise {frame.gyro_noise_rms:g} rad/s"
    print(f"  CG IMU {frame.imu_message} at {frame.imu_rate:g} Hz, {noise}")
    print(f"  {_mass_properties_line(frame)}")
    shares = frame.load_shares()
    for s in frame.struts:
        car = frame.quarter_car(s)
        print(
            f"  {s.name:<11} contact {s.contact!r}, at ({s.position[0]:+.3f}, {s.position[1]:+.3f}, {s.position[2]:+.3f}) m, "
            f"share {shares[s.name]:.3f}, m {s.unsprung_mass:g} kg, M {float(np.asarray(car.M)):.0f} kg, "
            f"f1 {float(np.asarray(car.omega1)) / (2 * math.pi):.1f} Hz, f_c {float(np.asarray(car.fc)):.2f} Hz, "
            + (
                f"a2 {s.damper_a2:g} N (s/m)^{s.damper_alpha:g}, "
                if s.damper_known
                else f"a2 unknown (alpha {s.damper_alpha:g}; health from its first {frame.baseline_landings} landings), "
            )
            + f"travel {s.travel:g} m, "
            + (f"gear {s.gear_stream} at {s.gear_rate:g} Hz" if s.gear_stream else "no gear stream (CG IMU only)")
        )
    return 0


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``aircraft`` (``list``, ``show``) to the sub-commands ``sub``."""
    air = sub.add_parser(
        "aircraft",
        help="list or show the airframe definitions",
        description="The shipped airframe definitions (aircraft/*/gearmon.toml), or one given by name or folder "
        "(docs/airframe.md).",
    )
    air_sub = air.add_subparsers(dest="aircraft_command", metavar="ACTION", required=True)
    air_list = air_sub.add_parser("list", help="the shipped airframes", description="The shipped airframes, one a line.")
    air_list.add_argument("--json", action="store_true", help="print the definitions as JSON")
    air_list.set_defaults(func=_cmd_aircraft_list)
    air_show = air_sub.add_parser(
        "show", help="one airframe's definition", description="One airframe's definition: masses, thresholds, struts."
    )
    air_show.add_argument("name", metavar="NAME|PATH", help="shipped airframe name or a folder holding gearmon.toml")
    air_show.add_argument("--json", action="store_true", help="print the definition as JSON")
    air_show.set_defaults(func=_cmd_aircraft_show)
