"""The results of a log's analysis: per strut, per landing and per log, each with ``to_dict()``.

:class:`StrutResult` (one strut in one landing: its assessment, contact time [s], fitted shock and
its sink rate [m/s], suspension frequencies [Hz], record rate [Hz]), :class:`LandingResult` (one
landing: touchdown time [s], sink rate [m/s], peak load factor [g], hard-landing reasons, struts)
and :class:`LogAnalysis` (one log: its landings, the thresholds used, the warnings). Their JSON
views are the ``gearmon analyze --json`` entries (keys in ``docs/analyze.md``; NaN becomes null).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearmon.core.assess import StrutAssessment
from gearmon.core.clock_offset import ClockOffset
from gearmon.core.hard_landing import KPV_NAMES, HardLandingVerdict
from gearmon.core.jsonable import clean
from gearmon.core.rules import ATA_HARD_LANDING, ata_chapter
from gearmon.pipeline.detect import Touchdown
from gearmon.pipeline.impact import ShockFit
from gearmon.sim.airframe import Airframe
from gearmon.telemetry.readers import LogData


@dataclass(frozen=True)
class StrutResult:
    """One strut in one landing: the assessment and what led to it.

    Attributes
    ----------
    assessment : StrutAssessment
        Index, zeta2, health (see :class:`gearmon.core.assess.StrutAssessment`).
    verdict : str
        OK / WATCH / SERVICE / NOT ASSESSED.
    contact_time : float
        The strut's first contact, autopilot clock (NaN when not found). [s]
    shock : ShockFit or None
        The fitted shock (``V0`` = the strut's contact sink rate). [m/s]
    linearization_velocity : float
        Power-law damper: the stroke velocity at which the linear equivalent ``zeta2`` holds (eq. 20). [m/s]
    frequency, frequency_nominal : float
        Suspension frequency from the records' transmissibility (:func:`suspension_frequency`), and
        the airframe's. The identified one is the assessment's ``frequency_identified``;
        ``frequency_shift`` is ``frequency_identified / frequency_nominal - 1`` (a spring that has
        lost gas charge shows as a negative shift). [Hz]
    rate : float
        Rate of the records (the slower of gear and fuselage source). [Hz]
    fuselage_source : str
        The fuselage stream, or ``"CG IMU transfer (<stream>)"``.
    imu_source : str or None
        CG-only: the IMU stream identified from, its kind, rate [Hz] and filter
        (``"BAT_ACC[0] (batch sampler, 1000 Hz, unfiltered; rates from IMU[0], INS_GYRO_FILTER 20 Hz)"``).
    coverage : str
        CG-only: which high-rate stream covered the touchdown's window and when, or why none did.
    ata : str
        The strut's ATA chapter (``32-10`` main, ``32-20`` nose gear; the airframe's ``[ata]``).
    clock_offset : ClockOffset or None
        The rigid airframe's path: the gear stream's clock offset against the CG IMU's
        (:mod:`gearmon.core.clock_offset`) [s], None where it was not estimated.
    clock_streams : tuple of str
        The two streams it relates: the gear stream, the fuselage record's source.
    """

    assessment: StrutAssessment
    verdict: str
    contact_time: float = math.nan
    shock: ShockFit | None = None
    linearization_velocity: float = math.nan
    frequency: float = math.nan
    frequency_nominal: float = math.nan
    rate: float = math.nan
    fuselage_source: str | None = None
    imu_source: str | None = None
    coverage: str = ""
    ata: str = ""
    clock_offset: ClockOffset | None = None
    clock_streams: tuple[str, str] = ("", "")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view (keys in ``docs/analyze.md``; NaN becomes None)."""
        out = self.assessment.to_dict()
        ident, ref = self.assessment.frequency_identified, self.frequency_nominal
        shift = ident / ref - 1.0 if math.isfinite(ident) and math.isfinite(ref) and ref > 0 else math.nan
        method = self.assessment.identification_method
        out.update(
            {
                "method": None if method is None else ("cg_only" if method == "cg_only" else "two_accelerometers"),
                "verdict": self.verdict,
                "contact_time": self.contact_time,
                "contact_sink_rate": self.shock.sink_rate if self.shock else math.nan,
                "shock_sigma": float(np.asarray(self.shock.pulse.sigma)) if self.shock else math.nan,
                "shock_fit_residual": self.shock.residual if self.shock else math.nan,
                "linearization_velocity": self.linearization_velocity,
                "frequency": self.frequency,
                "frequency_nominal": self.frequency_nominal,
                "frequency_shift": shift,
                "rate": self.rate,
                "fuselage_source": self.fuselage_source,
                "imu_source": self.imu_source,
                "coverage": self.coverage or None,
                "ata": self.ata or ata_chapter(self.assessment.name),
                "clock_offset": self._clock_offset(),
            }
        )
        return clean(out)

    def _clock_offset(self) -> dict[str, Any] | None:
        """The ``clock_offset`` object of the JSON (``docs/analyze.md``), None where not estimated."""
        c = self.clock_offset
        if c is None:
            return None
        return {
            "offset": c.offset,
            "sigma": c.sigma,
            "streams": list(self.clock_streams),
            "samples": c.samples,
            "sample_period": 1.0 / c.fs,
            "resolved": c.resolved,
            "corrected": c.corrected,
            "beyond_one_sample": c.beyond_one_sample,
        }


@dataclass(frozen=True)
class LandingResult:
    """One landing.

    Attributes
    ----------
    touchdown : Touchdown
        Time (autopilot clock), segment, method, confirming events, bounces, touch-and-go.
    touchdown_utc : float
        UNIX time of the touchdown when the log carries UTC (NaN otherwise). [s]
    sink_rate : float
        CG sink speed at touchdown (the first gear contact). [m/s]
    peak_load_factor : float
        Largest CG vertical load factor of the landing. [g]
    hard_landing_reasons : tuple of str
        Thresholds exceeded (empty: not a hard landing), each naming rule, value, threshold and rate.
    struts : tuple of StrutResult
        Per strut of the airframe (empty without one).
    notes : tuple of str
        What no event confirmed, why no damping was assessed.
    sink_rate_source : str
        What gave the sink rate: the log's vertical speed (``"VFR_HUD.climb"``, ``"CTUN.CRt"``) or
        the height's rate (``"height rate (CTUN.Alt)"``).
    verdict : HardLandingVerdict or None
        The hard-landing verdict under the airframe's rule (:mod:`gearmon.pipeline.hard_landing`).
    """

    touchdown: Touchdown
    touchdown_utc: float
    sink_rate: float
    peak_load_factor: float
    hard_landing_reasons: tuple[str, ...]
    struts: tuple[StrutResult, ...] = ()
    notes: tuple[str, ...] = ()
    sink_rate_source: str = ""
    verdict: HardLandingVerdict | None = None

    @property
    def hard_landing(self) -> bool:
        """True when a threshold was exceeded (False also when no verdict could be made: see :attr:`hard_landing_known`)."""
        if self.verdict is not None:
            return bool(self.verdict.hard)
        return bool(self.hard_landing_reasons)

    @property
    def hard_landing_known(self) -> bool | None:
        """True / False for a hard landing or none; None when the verdict cannot be made (a gap over the touchdown)."""
        return self.verdict.hard if self.verdict is not None else bool(self.hard_landing_reasons)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view (keys in ``docs/analyze.md``)."""
        td = self.touchdown
        return clean(
            {
                "touchdown_time": td.time,
                "touchdown_utc": self.touchdown_utc,
                "segment": td.segment,
                "method": td.method,
                "confirmed_by": list(td.confirmed_by),
                "bounces": list(td.bounces),
                "touch_and_go": td.touch_and_go,
                "sink_rate": self.sink_rate,
                "sink_rate_source": self.sink_rate_source or None,
                "peak_load_factor": self.peak_load_factor,
                "hard_landing": self.hard_landing_known,
                "hard_landing_reasons": list(self.hard_landing_reasons),
                "hard_landing_verdict": self.verdict.to_dict() if self.verdict else None,
                "ata": ATA_HARD_LANDING if self.hard_landing else None,
                "kpv": {KPV_NAMES["peak_load_factor"]: self.peak_load_factor, KPV_NAMES["sink_rate"]: self.sink_rate},
                "struts": [s.to_dict() for s in self.struts],
                "notes": list(self.notes),
            }
        )


@dataclass(frozen=True)
class LogAnalysis:
    """The analysis of one log.

    Attributes
    ----------
    path : pathlib.Path
        The log.
    log : LogData
        What the reader found (format, duration, bad packets, warnings).
    landings : tuple of LandingResult
        In time order.
    airframe : Airframe or None
        The airframe the struts were assessed with.
    thresholds : dict
        Hard-landing thresholds used: ``sink_rate`` [m/s], ``load_factor`` [g], ``source``.
    warnings : tuple of str
        The reader's warnings, then the analysis's own.
    """

    path: Path
    log: LogData
    landings: tuple[LandingResult, ...]
    airframe: Airframe | None
    thresholds: dict[str, Any]
    warnings: tuple[str, ...] = field(default_factory=tuple)

    def to_dict(self) -> dict[str, Any]:
        """The ``gearmon analyze --json`` entry of this log (keys in ``docs/analyze.md``)."""
        return clean(
            {
                "path": str(self.path),
                "format": self.log.format,
                "duration": self.log.duration,
                "bad_packets": self.log.bad_packets,
                "segments": self.log.segments,
                "warnings": list(self.warnings),
                "aircraft": self.airframe.name if self.airframe else None,
                "thresholds": self.thresholds,
                "landings": [landing.to_dict() for landing in self.landings],
            }
        )


__all__ = ["LandingResult", "LogAnalysis", "StrutResult"]
