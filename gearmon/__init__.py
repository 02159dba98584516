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
