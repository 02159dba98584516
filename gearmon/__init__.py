"""gearmon: landing-gear shock-absorber health from touchdown accelerations.

The method is that of Sireteanu et al., *Condition monitoring of vehicle dampers using shock
excitation*: a quarter-car model of each strut, band-pass filtered sprung and unsprung accelerations,
and the damping efficiency index (eq. 16) calibrated against the strut damping ratio.
"""

from __future__ import annotations

__version__ = "0.1.0"

from gearmon.errors import (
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

    The module itself is :mod:`gearmon.mavproxy` (imported here only when MAVProxy asks, so that
    gearmon does not need MAVProxy); ``docs/watch.md`` tells how MAVProxy finds it.

    Parameters
    ----------
    mpstate : MAVProxy MPState
        MAVProxy's state.
    """
    from gearmon.mavproxy import init as _init

    return _init(mpstate)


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
