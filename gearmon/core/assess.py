"""One landing, one strut: gear and fuselage accelerations -> the paper's index and the identified strut.

The orchestrator for a strut described by an airframe file, two readings side by side:

1. **The paper's.** The damping efficiency index ``Id`` of the measured records (eq. 16, brick-wall
   band around the strut's nominal ``f_c``), refused with "not assessable at N Hz, needs M Hz" where
   the sampling rate cannot resolve the band, and ``paper_zeta2``: ``Id`` read off the strut's
   *linear* calibration (nuisance: the airframe's tire damping ratios, tire stiffness +-10 %, its
   shock widths) with the nuisance spread as ``paper_zeta2_sigma``. ``Id`` has a minimum over
   zeta2 and the calibration inverts only its rising branch, so for aircraft mass ratios a worn
   damper can read healthy here.
2. **The identification** (:mod:`gearmon.core.identify`): the restoring-force fit of the sprung mass's
   equation of motion gives ``a2/M`` and ``k2/M`` with standard errors, hence ``health`` (``a2``
   relative to nominal), ``stiffness_ratio``, the identified ``zeta2`` (eq. 8 at the landing's peak
   stroke velocity) and frequency. Verdicts and tracks use these.

Where the two disagree beyond their uncertainties the assessment carries a warning. Calibrations
(:mod:`gearmon.core.assess_calibration`, re-exported here) are pure functions of their parameters;
``cache`` (any mutable mapping, e.g. :class:`gearmon.pipeline.cache.CalibrationCache`) keeps them
between calls.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import MutableMapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from gearmon.core import cg_only, dsp, identify
from gearmon.core.arrays import FloatArray
from gearmon.core.assess_calibration import (
    CALIBRATION_RATE,
    HEALTH_GRID,
    PRE_CONTACT,
    SINK_RATE_STEP,
    TIRE_STIFFNESS_FACTORS,
    ZETA2_GRID,
    equivalent_damping_ratio,
    health_calibration,
    linear_calibration,
    shocks_for,
)
from gearmon.core.calibration import Calibration
from gearmon.core.errors import CalibrationRangeError, SamplingError, SignalError
from gearmon.core.identify import Identification
from gearmon.core.jsonable import clean
from gearmon.core.strut import QuarterCar

__all__ = [
    "CALIBRATION_RATE",
    "CG_ONLY_HEALTH_PRECISION",
    "CG_ONLY_Z",
    "CG_ONLY_ZETA2_PRECISION",
    "DISAGREEMENT_SIGMAS",
    "HEALTH_GRID",
    "MODEL_ERROR",
    "POOR_FIT_QUALITY",
    "PRE_CONTACT",
    "SINK_RATE_STEP",
    "TIRE_STIFFNESS_FACTORS",
    "ZETA2_GRID",
    "StrutAssessment",
    "assess_strut",
    "assess_strut_cg_only",
    "equivalent_damping_ratio",
    "health_calibration",
    "linear_calibration",
    "shocks_for",
]


@dataclass(frozen=True)
class StrutAssessment:
    """The damping assessment of one strut in one landing: the paper's index and the identification.

    Attributes
    ----------
    name : str
        Strut name.
    assessable : bool
        True when the strut was identified (its ``health`` is a measurement); ``reason`` says why not.
    reason : str or None
        Why the strut was not assessed.
    damping_index : float
        The paper's ``Id`` of eq. (16). [-]
    paper_zeta2, paper_zeta2_sigma : float
        The paper's reading: ``Id`` through the strut's linear ``Id -> zeta2`` calibration (rising
        branch only) and its nuisance spread. [-]
    paper_in_range : bool
        False when ``Id`` fell outside the calibration's range (``paper_zeta2`` is clipped to it).
    zeta2, zeta2_sigma : float
        Identified equivalent linear damping ratio at this landing's peak stroke velocity (eq. 8 and
        15; the damping ratio itself for a linear damper) and its standard error. [-]
    frequency_identified, frequency_identified_sigma : float
        Identified suspension frequency ``sqrt(k2/M) / 2 pi``. [Hz]
    stiffness_ratio, stiffness_ratio_sigma : float
        Identified tangent spring stiffness relative to nominal (a low gas charge lowers it). [-]
    health, health_sigma : float
        Identified damper coefficient relative to nominal, ``a2 / a2_nominal``; NaN when
        ``health_reference`` is ``baseline``. [-]
    health_reference : str
        ``nominal`` (the airframe file's ``damper_a2``) or ``baseline``: the file gives none, and
        health is ``a2`` relative to the strut's own first landings, which only the fleet store
        holds (:mod:`gearmon.fleet.baseline`). [-]
    a2, a2_sigma : float
        Identified damper coefficient at the airframe's sprung mass. [N (s/m)^alpha]
    alpha, alpha_sigma : float
        Damper exponent fitted freely (a diagnostic: ``health`` uses the airframe's exponent). [-]
    fit_quality : float
        Fraction of the band-limited fuselage acceleration the strut model explains. [-]
    identification_method : str
        ``equation error`` (the restoring-force fit), ``output error`` (a linear strut whose
        fuselage record is too noisy for it, fitted from the gear record) or ``simulation`` (a
        strut at or above critical damping, its stroke simulated from the gear record). [-]
    peak_stroke_velocity : float
        Largest stroke velocity of the landing (eq. 8's ``ydot_max``). [m/s]
    peak_stroke : float
        Largest compression from the static position, from the integrated records. [m]
    bottomed : bool
        True when ``peak_stroke`` exceeds the strut's travel: the strut bottomed out.
    warnings : tuple of str
        Disagreements worth a look (the paper's index on its descending branch, a poor fit).
    fc : float
        Band centre used, the strut's nominal suspension frequency. [Hz]
    """

    name: str
    assessable: bool
    reason: str | None = None
    damping_index: float = math.nan
    paper_zeta2: float = math.nan
    paper_zeta2_sigma: float = math.nan
    paper_in_range: bool = False
    zeta2: float = math.nan
    zeta2_sigma: float = math.nan
    frequency_identified: float = math.nan
    frequency_identified_sigma: float = math.nan
    stiffness_ratio: float = math.nan
    stiffness_ratio_sigma: float = math.nan
    health: float = math.nan
    health_sigma: float = math.nan
    health_reference: str = "nominal"
    a2: float = math.nan
    a2_sigma: float = math.nan
    alpha: float = math.nan
    alpha_sigma: float = math.nan
    fit_quality: float = math.nan
    identification_method: str | None = None
    peak_stroke_velocity: float = math.nan
    peak_stroke: float = math.nan
    bottomed: bool = False
    warnings: tuple[str, ...] = ()
    fc: float = math.nan

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view (NaN becomes None, the warnings a list: :func:`gearmon.core.jsonable.clean`)."""
        out: dict[str, Any] = clean(self.__dict__)
        return out


#: The paper's zeta2 and the identified one disagree when they differ by more than this many
#: combined standard errors (two-sided 99 %); the identified strut is on the index's descending
#: branch when its zeta2 is this many standard errors below the index minimum. [-]
DISAGREEMENT_SIGMAS = 2.58
#: Relative standard error added in quadrature to every identified value, for what the fit's
#: residual cannot show: the records' sampling, anti-alias filtering and integration; the 90th
#: percentile of the noise-free health error over 1.645, a 90 % interval's half-width in standard
#: errors (the figures: docs/identification.md, step 5). An equation-error fit adds
#: ``1 - fit_quality`` too: the fuselage motion the fit leaves unexplained is noise or model error, and
#: the same noise reaches its regressors through the stroke integration (errors in variables), biasing
#: the coefficients by up to about that fraction. [-]
MODEL_ERROR = 0.003
#: An identification explaining less than this fraction of the band-limited fuselage motion is
#: reported with a warning (the strut model does not describe the records well). [-]
POOR_FIT_QUALITY = 0.9
#: A strut identified from the CG IMU alone is reported only when the two-sided 90 % intervals
#: (``CG_ONLY_Z`` standard errors) of its health and its zeta2 are narrower than +- these: the
#: accuracy the CG-only reading promises (issue 16). Wider, the verdict could not rest on it: the
#: strut is not assessable, with the interval it reached (what it refuses on the shipped airframes:
#: docs/cg_only.md; ``tests/test_cg_only.py`` holds it to issue 24's 20 % of noses, never a failed
#: strut). [-]
CG_ONLY_HEALTH_PRECISION = 0.15
CG_ONLY_ZETA2_PRECISION = 0.05
CG_ONLY_Z = 1.6449


def assess_strut(
    name: str,
    gear: FloatArray,
    fuselage: FloatArray,
    fs: float,
    car: QuarterCar,
    *,
    nominal_a2: float,
    zeta1: Sequence[float],
    sigmas: Sequence[float],
    travel: float = math.inf,
    cache: MutableMapping[str, Calibration] | None = None,
) -> StrutAssessment:
    """Assess one strut from its records, which start ``PRE_CONTACT`` before its first contact.

    Two readings side by side: the paper's (``Id`` and its linear calibration, ``paper_zeta2``)
    and the physical identification (:func:`gearmon.core.identify.identify` with the airframe's damper
    exponent, plus a free-exponent fit for ``alpha``), from which ``zeta2``, ``health`` and the
    stiffness ratio come.

    Parameters
    ----------
    name : str
        Strut name.
    gear, fuselage : numpy.ndarray
        Gear (unsprung) and fuselage-above-the-strut (sprung) vertical accelerations, same length. [m/s^2]
    fs : float
        Their sampling rate. [Hz]
    car : QuarterCar
        The strut's nominal model (health 1, nominal stiffness, the sprung mass the airframe gives).
    nominal_a2 : float
        Damper coefficient at health 1. [N (s/m)^alpha]
    zeta1, sigmas : sequence of float
        Tire damping ratios and shock widths the paper's calibration spans. [-], [s]
    travel : float
        Usable stroke from the static position: a larger peak compression is a bottoming. [m]
    cache : mutable mapping, optional
        Calibration cache.
    """
    fc = float(car.fc)
    duration = gear.shape[-1] / fs
    try:
        index = float(dsp.damping_index(gear, fuselage, fs, fc))
    except SamplingError as exc:
        return StrutAssessment(name=name, assessable=False, reason=str(exc).split(": ", 1)[-1], fc=fc)
    except SignalError as exc:
        return StrutAssessment(name=name, assessable=False, reason=str(exc), fc=fc)
    warnings: list[str] = []
    paper, lin = _paper_reading(index, car, duration, zeta1, sigmas, cache, warnings)
    alpha = float(np.asarray(car.alpha))
    rest = round(PRE_CONTACT * fs)
    gas = {"gas_length": float(np.asarray(car.gas_length)), "gas_exponent": float(np.asarray(car.gas_exponent))}
    M = float(np.asarray(car.M))
    nominal = (M, nominal_a2 / M, float(np.asarray(car.k2)) / M)
    ident = _identified(gear, fuselage, fs, fc, car, alpha, rest, gas, nominal, warnings)
    if not ident.identified:
        return StrutAssessment(name=name, assessable=False, reason=f"not identified: {ident.reason}", fc=fc, **paper)
    free = identify.identify(gear, fuselage, fs, fc, alpha=None, rest_samples=rest, **gas)
    stroke = identify.stroke_signals(gear, fuselage, fs, fc, rest)
    peak_stroke = float(-np.min(stroke.stroke))
    bottomed = bool(peak_stroke > travel)
    if bottomed:
        warnings.append(_bottomed(peak_stroke, travel))
    if ident.fit_quality < POOR_FIT_QUALITY and ident.method == "equation error":
        warnings.append(f"poor fit: the strut model explains only {ident.fit_quality:.0%} of the fuselage motion in the band")
    warnings.extend(_paper_warnings(paper, lin, ident, alpha))
    return _assessment(name, ident, free, nominal, (peak_stroke, bottomed), warnings, fc, paper)


def _paper_reading(
    index: float,
    car: QuarterCar,
    duration: float,
    zeta1: Sequence[float],
    sigmas: Sequence[float],
    cache: MutableMapping[str, Calibration] | None,
    warnings: list[str],
) -> tuple[dict[str, Any], Calibration | None]:
    """The paper's reading of ``index``: the :class:`StrutAssessment` fields it fills and the linear
    calibration (None, with a warning appended, when the calibration cannot read it)."""
    paper: dict[str, Any] = {"damping_index": index}
    lin: Calibration | None = None
    try:
        lin = linear_calibration(car, duration=duration, zeta1=zeta1, sigmas=sigmas, cache=cache)
        zeta = lin.estimate(index)
        paper.update(paper_zeta2=float(zeta.value), paper_zeta2_sigma=float(zeta.sigma), paper_in_range=bool(zeta.in_range))
    except CalibrationRangeError as exc:
        warnings.append(f"paper's calibration failed: it cannot read this index ({exc})")
    return paper, lin


def _identified(
    gear: FloatArray,
    fuselage: FloatArray,
    fs: float,
    fc: float,
    car: QuarterCar,
    alpha: float,
    rest: int,
    gas: dict[str, float],
    nominal: tuple[float, float, float],
    warnings: list[str],
) -> Identification:
    """The identification with the airframe's exponent; for a linear strut whose equation-error fit is
    poor or failed, the output-error fit from the gear record instead (with a warning appended).
    ``nominal``: the sprung mass and the nominal ``a2/M`` and ``k2/M``. [kg], [model units]"""
    ident = identify.identify(gear, fuselage, fs, fc, alpha=alpha, rest_samples=rest, **gas)
    _, gain_nominal, stiffness_nominal = nominal
    linear = alpha == 1.0 and not car.has_gas_spring
    if linear and not (ident.identified and ident.fit_quality >= POOR_FIT_QUALITY):
        # a noisy fuselage record (a CG IMU moved far from the CG) biases the equation-error fit, whose
        # stroke comes from it; a linear strut is then fitted by output error from the gear record
        first = (ident.damping_per_mass, ident.omega2_squared) if ident.identified else (gain_nominal, stiffness_nominal)
        output = identify.identify_output_error(gear, fuselage, fs, fc, start=first)
        if output.identified:
            what = f"{ident.fit_quality:.0%}" if ident.identified else f"none ({ident.reason})"
            warnings.append(
                f"noisy fuselage record: the equation-error fit explained {what} of its band; identified by output "
                f"error from the gear record instead (fit quality {output.fit_quality:.0%})"
            )
            peak = ident.peak_stroke_velocity if ident.identified else math.nan
            ident = dataclasses.replace(output, peak_stroke_velocity=peak)
    return ident


def _paper_warnings(paper: dict[str, Any], lin: Calibration | None, ident: Identification, alpha: float) -> list[str]:
    """Where the paper's reading and the identification disagree: the index on its descending branch,
    or (for a linear damper) beyond ``DISAGREEMENT_SIGMAS`` combined standard errors."""
    warnings: list[str] = []
    pz, ps = paper.get("paper_zeta2", math.nan), paper.get("paper_zeta2_sigma", math.nan)
    if math.isfinite(pz) and lin is not None:
        turn = float(lin.valid_grid_range[0])
        spread = math.hypot(ps if math.isfinite(ps) else 0.0, ident.zeta2_sigma)
        if ident.zeta2 + DISAGREEMENT_SIGMAS * ident.zeta2_sigma < turn:
            # wherever Id lands, the calibration can only answer from the rising branch: wrong
            warnings.append(
                f"paper's index on its descending branch: the strut identifies as zeta2 {ident.zeta2:.3f} +- "
                f"{ident.zeta2_sigma:.3f}, below the index minimum at {turn:.2f} where Id rises again as the damping "
                f"falls; the paper's reading {pz:.3f} is the rising branch's"
            )
        elif alpha == 1.0 and abs(pz - ident.zeta2) > DISAGREEMENT_SIGMAS * spread:
            # (for a power law the paper's zeta2 is the linear strut with the same index, the identified one
            # eq. 8 at the peak stroke velocity: two definitions, not comparable one to one)
            warnings.append(
                f"paper's index disagrees: it reads zeta2 {pz:.3f} +- {ps:.3f}, the strut identifies as "
                f"{ident.zeta2:.3f} +- {ident.zeta2_sigma:.3f}"
            )
    return warnings


def _allow(value: float, sigma: float, eiv: float, power: float = 1.0) -> float:
    """The fit's standard error with what its residual cannot show (``MODEL_ERROR``, ``eiv``);
    ``power`` is the quantity's power of the coefficients (a frequency: 1/2). [same unit]"""
    return math.sqrt(sigma**2 + (power * math.hypot(MODEL_ERROR, max(eiv, 0.0)) * value) ** 2)


def _assessment(
    name: str,
    ident: Identification,
    free: Identification,
    nominal: tuple[float, float, float],
    stroke: tuple[float, bool],
    warnings: list[str],
    fc: float,
    paper: dict[str, Any],
) -> StrutAssessment:
    """The assessable :class:`StrutAssessment` of an identified strut: its values relative to the
    ``nominal`` (sprung mass, ``a2/M``, ``k2/M``) with their allowances (:func:`_allow`), the free
    exponent's fit, the peak stroke and whether it bottomed, the warnings and the paper's reading."""
    M, gain_nominal, stiffness_nominal = nominal
    peak_stroke, bottomed = stroke
    eiv = (1.0 - ident.fit_quality) if ident.method == "equation error" else 0.0
    return StrutAssessment(
        name=name,
        assessable=True,
        zeta2=ident.zeta2,
        zeta2_sigma=_allow(ident.zeta2, ident.zeta2_sigma, eiv),
        frequency_identified=ident.frequency,
        frequency_identified_sigma=_allow(ident.frequency, ident.frequency_sigma, eiv, 0.5),
        stiffness_ratio=ident.omega2_squared / stiffness_nominal,
        stiffness_ratio_sigma=_allow(ident.omega2_squared, ident.omega2_squared_sigma, eiv) / stiffness_nominal,
        health=ident.damping_per_mass / gain_nominal,
        health_sigma=_allow(ident.damping_per_mass, ident.damping_per_mass_sigma, eiv) / gain_nominal,
        a2=ident.damping_per_mass * M,
        a2_sigma=_allow(ident.damping_per_mass, ident.damping_per_mass_sigma, eiv) * M,
        alpha=free.alpha if free.identified else math.nan,
        alpha_sigma=free.alpha_sigma if free.identified else math.nan,
        fit_quality=ident.fit_quality,
        identification_method=ident.method,
        peak_stroke_velocity=ident.peak_stroke_velocity,
        peak_stroke=peak_stroke,
        bottomed=bottomed,
        warnings=tuple(warnings),
        fc=fc,
        **paper,
    )


def _bottomed(peak_stroke: float, travel: float) -> str:
    """The warning of a strut whose peak compression went beyond its travel (both in m)."""
    return f"bottomed out: peak stroke {peak_stroke:.3f} m beyond the {travel:g} m travel; inspect the strut"


def assess_strut_cg_only(
    name: str,
    fuselage: FloatArray,
    fs: float,
    car: QuarterCar,
    *,
    pre_contact: float,
    sink_rate: float,
    sigmas: Sequence[float],
    travel: float,
) -> tuple[StrutAssessment, cg_only.CgOnlyFit]:
    """Assess one strut from the fuselage's response above it alone (:mod:`gearmon.core.cg_only`), and the fit.

    The paper's index needs the gear record, so ``damping_index`` and ``paper_zeta2`` stay NaN;
    ``identification_method`` is ``cg_only``. Standard errors carry ``MODEL_ERROR`` of the value
    besides the noise, as the two-accelerometer fit's.

    Parameters
    ----------
    name : str
        Strut name.
    fuselage : numpy.ndarray
        Vertical specific force above the strut (the CG IMU moved there), up positive, from
        ``pre_contact`` before the contact guess. [m/s^2]
    fs : float
        Its rate. [Hz]
    car : QuarterCar
        The strut's nominal model.
    pre_contact : float
        Record start to the contact guess. [s]
    sink_rate : float
        The log's sink rate at the touchdown. [m/s]
    sigmas : sequence of float
        The airframe's calibration shock widths. [s]
    travel : float
        Usable stroke from the static position. [m]
    """
    fc = float(car.fc)
    fit = cg_only.identify_cg_only(fuselage, fs, car, pre_contact=pre_contact, sink_rate=sink_rate, sigmas=sigmas)
    if not fit.identified:
        return StrutAssessment(name=name, assessable=False, reason=fit.reason, identification_method="cg_only", fc=fc), fit
    health_sigma, zeta2_sigma = _allow_cg_only(fit.health, fit.health_sigma), _allow_cg_only(fit.zeta2, fit.zeta2_sigma)
    reason = _imprecise(fit, health_sigma, zeta2_sigma)
    if reason is not None:
        return StrutAssessment(name=name, assessable=False, reason=reason, identification_method="cg_only", fc=fc), fit
    warnings: list[str] = []
    bottomed = bool(fit.peak_stroke > travel)
    if bottomed:
        warnings.append(_bottomed(fit.peak_stroke, travel))
    if fit.fit_quality < POOR_FIT_QUALITY:
        warnings.append(f"poor fit: the strut model explains only {fit.fit_quality:.0%} of the fuselage response")
    if math.isfinite(sink_rate) and sink_rate > 0 and abs(fit.v0 / sink_rate - 1.0) > 0.5:
        warnings.append(f"the fitted contact velocity {fit.v0:.2f} m/s is far from the log's sink rate {sink_rate:.2f} m/s")
    a2 = float(np.asarray(car.a2))
    return StrutAssessment(
        name=name,
        assessable=True,
        zeta2=fit.zeta2,
        zeta2_sigma=zeta2_sigma,
        frequency_identified=fit.frequency,
        frequency_identified_sigma=_allow_cg_only(fit.frequency, fit.frequency_sigma, 0.5),
        stiffness_ratio=fit.stiffness_ratio,
        stiffness_ratio_sigma=_allow_cg_only(fit.stiffness_ratio, fit.stiffness_ratio_sigma),
        health=fit.health,
        health_sigma=health_sigma,
        a2=fit.health * a2,
        a2_sigma=_allow_cg_only(fit.health, fit.health_sigma) * a2,
        fit_quality=fit.fit_quality,
        identification_method="cg_only",
        peak_stroke_velocity=fit.peak_stroke_velocity,
        peak_stroke=fit.peak_stroke,
        bottomed=bottomed,
        warnings=tuple(warnings),
        fc=fc,
    ), fit


def _allow_cg_only(value: float, sigma: float, power: float = 1.0) -> float:
    """A CG-only standard error with ``MODEL_ERROR`` of the value added (``power`` as for :func:`_allow`). [same unit]"""
    return math.sqrt(sigma**2 + (power * MODEL_ERROR * value) ** 2)


def _imprecise(fit: cg_only.CgOnlyFit, health_sigma: float, zeta2_sigma: float) -> str | None:
    """Why a CG-only reading is refused: its 90 % intervals wider than the promised precision (None: precise)."""
    if CG_ONLY_Z * health_sigma > CG_ONLY_HEALTH_PRECISION or CG_ONLY_Z * zeta2_sigma > CG_ONLY_ZETA2_PRECISION:
        return (
            f"imprecise from the CG IMU alone: health {fit.health:.2f} +- {CG_ONLY_Z * health_sigma:.2f}, zeta2 "
            f"{fit.zeta2:.2f} +- {CG_ONLY_Z * zeta2_sigma:.2f} (90 %), needs +- {CG_ONLY_HEALTH_PRECISION:g} and +- "
            f"{CG_ONLY_ZETA2_PRECISION:g}: too little response above the strut (contact at {fit.v0:.2f} m/s); a gear "
            "accelerometer on the leg would resolve it"
        )
    return None
