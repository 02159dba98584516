"""gearmon: landing-gear shock-absorber health from touchdown accelerations.

The method is that of Sireteanu et al., *Condition monitoring of vehicle dampers using shock
excitation*: a quarter-car model of each strut, band-pass filtered sprung and unsprung accelerations,
and the damping efficiency index (eq. 16) calibrated against the strut damping ratio.
"""

from __future__ import annotations

__version__ = "0.2.0"

import importlib
import importlib.abc
import importlib.util
import sys
import warnings
from types import ModuleType

from gearmon.core.errors import (
    AirframeError,
    CalibrationRangeError,
    GearmonError,
    ParameterError,
    SamplingError,
    SignalError,
    SimulationError,
    TelemetryError,
)


def init(mpstate: object) -> object:
    """MAVProxy's entry point: ``module load gearmon`` imports this package and calls ``init``.

    The module itself is :mod:`gearmon.live.mavproxy` (imported here only when MAVProxy asks, so that
    gearmon does not need MAVProxy); ``docs/watch.md`` tells how MAVProxy finds it.

    Parameters
    ----------
    mpstate : MAVProxy MPState
        MAVProxy's state.
    """
    from gearmon.live.mavproxy import init as _init

    return _init(mpstate)


#: The flat module paths of gearmon 0.1 and where each now lives (docs/architecture.md). Importing
#: an old path still works for one release: it gives the new module, with a DeprecationWarning.
MOVED = {
    "gearmon.units": "gearmon.core.units",
    "gearmon.errors": "gearmon.core.errors",
    "gearmon.shock": "gearmon.core.shock",
    "gearmon.strut": "gearmon.core.strut",
    "gearmon.damping": "gearmon.core.damping",
    "gearmon.dsp": "gearmon.core.dsp",
    "gearmon.calibration": "gearmon.core.calibration",
    "gearmon.identify": "gearmon.core.identify",
    "gearmon.cg_only": "gearmon.core.cg_only",
    "gearmon.kinematics": "gearmon.core.kinematics",
    "gearmon.jsonable": "gearmon.core.jsonable",
    "gearmon.assess": "gearmon.core.assess",
    "gearmon.paper": "gearmon.core.paper",
    "gearmon.outputs": "gearmon.core.outputs",
    "gearmon.airframe": "gearmon.sim.airframe",
    "gearmon.touchdown": "gearmon.sim.touchdown",
    "gearmon.landing": "gearmon.sim.landing",
    "gearmon.telemetry.synthetic": "gearmon.sim.synthetic",
    "gearmon.detect": "gearmon.pipeline.detect",
    "gearmon.impact": "gearmon.pipeline.impact",
    "gearmon.gates": "gearmon.pipeline.gates",
    "gearmon.analyze": "gearmon.pipeline.analyze",
    "gearmon.cache": "gearmon.pipeline.cache",
    "gearmon.store": "gearmon.fleet.store",
    "gearmon.backends": "gearmon.fleet.backends",
    "gearmon.baseline": "gearmon.fleet.baseline",
    "gearmon.health": "gearmon.fleet.tracking",
    "gearmon.distributed": "gearmon.fleet.distributed",
    "gearmon.plots": "gearmon.report.plots",
    "gearmon.reproduce": "gearmon.report.reproduce",
    "gearmon.watch": "gearmon.live.watch",
    "gearmon.mavproxy": "gearmon.live.mavproxy",
}


class _MovedFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an old module path of :data:`MOVED` and loads it as the module it moved to."""

    def find_spec(self, name: str, path: object = None, target: object = None) -> importlib.machinery.ModuleSpec | None:
        if name not in MOVED:
            return None
        return importlib.util.spec_from_loader(name, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        new = MOVED[spec.name]
        warnings.warn(f"{spec.name} moved to {new}; the old path goes in the next release", DeprecationWarning, stacklevel=2)
        module = importlib.import_module(new)
        sys.modules[spec.name] = module
        return module

    def exec_module(self, module: ModuleType) -> None:
        """Nothing to run: the module it moved to is imported already."""


if not any(isinstance(f, _MovedFinder) for f in sys.meta_path):
    sys.meta_path.append(_MovedFinder())


__all__ = [
    "AirframeError",
    "CalibrationRangeError",
    "GearmonError",
    "ParameterError",
    "SamplingError",
    "SignalError",
    "SimulationError",
    "TelemetryError",
    "__version__",
]
