"""Error hierarchy of gearmon.

Every error gearmon raises on bad input is a :class:`GearmonError`; the command line maps each
subclass to its own exit code (``EXIT_CODES``) and prints the message without a traceback.
"""

from __future__ import annotations


class GearmonError(Exception):
    """Base class of every error gearmon raises on purpose."""

    exit_code = 1


class ParameterError(GearmonError, ValueError):
    """A physical parameter is out of its domain (non-positive mass or stiffness, alpha <= 0, ...)."""

    exit_code = 2


class SignalError(GearmonError, ValueError):
    """A signal cannot be analysed: NaNs, too short a record, mismatched lengths."""

    exit_code = 3


class SamplingError(SignalError):
    """The sampling rate cannot resolve the analysis band (f_s too low for f_c + 0.35 f_c)."""

    exit_code = 4


class AirframeError(GearmonError, ValueError):
    """An airframe definition is missing, unreadable, or holds a missing or out-of-range value."""

    exit_code = 6


class SimulationError(GearmonError):
    """A simulation could not be run as asked (JSBSim failed to trim, the strut bottomed out, ...)."""

    exit_code = 7


class TelemetryError(GearmonError):
    """A telemetry log cannot be written or read as asked."""

    exit_code = 8


class StoreError(GearmonError):
    """The fleet database cannot be opened, read or written as asked, or holds no such tail or strut."""

    exit_code = 9


class CalibrationRangeError(GearmonError, ValueError):
    """A damping index lies outside the range a calibration curve covers."""

    exit_code = 5


class OutputError(GearmonError):
    """An output file would overwrite an input, a database or another output, or cannot be written."""

    exit_code = 10


class ClusterError(GearmonError):
    """The Dask cluster for distributed analysis cannot be started or reached (``gearmon.fleet.distributed``)."""

    exit_code = 11
