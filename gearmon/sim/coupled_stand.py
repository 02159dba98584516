"""The airframe at rest on gearmon's legs: :func:`stand_coupled`, the coupled world's statics check.

The coupled model of :mod:`gearmon.sim.coupled_model` let down level, at zero airspeed with its
engines off, onto its legs and left to settle; the record is a :class:`gearmon.sim.coupled.CoupledRaw`.
With the other ``coupled`` modules, one of the modules of gearmon that import :mod:`jsbsim`.
Units: SI (m, kg, s).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from gearmon.core.leg import Leg
from gearmon.core.units import FT_TO_M, IN_TO_M
from gearmon.sim.coupled import CoupledRaw, _CoupledRecorder, coupled_session

__all__ = ["stand_coupled"]


def stand_coupled(
    model: str,
    *,
    legs: Sequence[Leg],
    strut_contacts: Sequence[str],
    mass: float,
    aircraft_path: str | Path | None = None,
    duration: float = 10.0,
    rate: float = 1000.0,
    drop: float = 0.02,
) -> CoupledRaw:
    """The airframe let down onto its legs at rest (zero airspeed, engines off, level): the record
    of it settling for ``duration`` [s] at ``rate`` [Hz], from the lowest wheel ``drop`` [m] above the
    runway; ``mass`` [kg] includes the unsprung masses (see :func:`run_coupled`)."""
    with coupled_session(model, aircraft_path, strut_contacts, rate, legs) as sim:
        sim.configure(flaps=0.0, speedbrake=0.0)
        sim.set_mass(mass - sum(leg.m for leg in legs))
        sim.ready()
        sim.set("ic/h-agl-ft", (drop + float(np.max(sim.positions[:, 2]))) / FT_TO_M)
        for name in (
            "ic/u-fps",
            "ic/v-fps",
            "ic/w-fps",
            "ic/phi-rad",
            "ic/theta-rad",
            "ic/p-rad_sec",
            "ic/q-rad_sec",
            "ic/r-rad_sec",
        ):
            sim.set(name, 0.0)
        sim._run_ic()
        recorder = _CoupledRecorder(sim, list(range(len(legs))))
        recorder.start()
        recorder.run_to(round(duration * rate) + 1)
        raw = CoupledRaw(
            recorder.data,
            recorder.width,
            recorder.base_width,
            sim.legs,
            sim.positions,
            sim,
            sim.mass,
            sim.inertia(),
            0,
            tuple(sim.contact_names),
        )
        raw.cg_structure = tuple(sim.get(f"inertia/cg-{a}-in") * IN_TO_M for a in "xyz")  # type: ignore[assignment]
        return raw
