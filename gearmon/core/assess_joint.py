"""One strut of a rigid airframe assessed from its own force: health, spring scale and their intervals.

The strut's force comes from the airframe's motion (:mod:`gearmon.core.rigid_body`), its stroke
from its two accelerometers; :func:`gearmon.core.identify.identify_target` fits its force law where
it works (:mod:`gearmon.core.identify_joint`). What the recovered force still holds besides the
struts is the airframe's aerodynamics: lift and moments that change within the struts' band with the
heave velocity, the attitude and its rates (the fit's nuisance columns), and with the height over
the runway (ground effect), which moves with the stroke itself. Measured on the coupled world
(JSBSim's aerodynamics over a landing, from 0.5 s before the touchdown to 3 s after): lift changes
by 8-29 % of the weight (rms), and a linear model in the angle of attack (heave velocity and pitch)
and pitch rate leaves 0.1-1.4 %, with the height 0.03-0.4 %. So the fit is made on the aerodynamic
states ``AERO_STATES`` and the hanging samples (:func:`gearmon.core.identify_joint.fit_working`),
then again with the height added, and again without the hanging samples (``AERO_VARIANTS``): the
health readings' spread is the aerodynamic model's share of its uncertainty, added in quadrature to
the fit's own (HAC) standard error. A fit without aerodynamic states, which an earlier version
also spread over, is a model known to be wrong (the lift's 8-29 %), and widened every interval
past use (most healthy mains refused as imprecise). The spring scale shares its columns with the
lift's dependence on the height and the attitude, so its spread also takes the fits with the rates
alone and with no aerodynamic states (``STIFFNESS_VARIANTS``): on the coupled world its readings
move by 0.3-1 between them (a healthy pa28 main: 1.14 with every state, 0.29 with the rates
alone), and spread over the health's fits alone it read a healthy pa28 nose 0.67 +- 0.07
(SERVICE). A spring scale whose interval is wider than ``STIFFNESS_PRECISION`` is not reported
(NaN, with a warning): the verdict's stiffness rule must not act on it. SI: [m/s^2], [m], [Hz], fractions [-].
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from gearmon.core import damping, dsp
from gearmon.core import identify as ident_mod
from gearmon.core.arrays import FloatArray
from gearmon.core.assess import StrutAssessment
from gearmon.core.errors import SamplingError, SignalError
from gearmon.core.identify_joint import fit_working_nested
from gearmon.core.identify_result import Identification
from gearmon.core.identify_signals import StrokeSignals
from gearmon.core.sensor_checks import hanging_gain
from gearmon.core.strut import QuarterCar

#: The aerodynamic states the nuisance columns are made of, in the rows of ``states``: heave
#: velocity [m/s], pitch [rad], pitch rate [rad/s], roll [rad], roll rate [rad/s]. [-]
AERO_STATES = ("heave_velocity", "pitch", "pitch_rate", "roll", "roll_rate")
#: The fits whose spread is the aerodynamic model's uncertainty of the health, the reported one
#: first: (row indices into ``states`` and the height, 5, the heave velocity integrated over the
#: record; whether the hanging samples are fitted). [-]
AERO_VARIANTS: tuple[tuple[tuple[int, ...], bool], ...] = (
    ((0, 1, 2, 3, 4), True),
    ((0, 1, 2, 3, 4, 5), True),
    ((0, 1, 2, 3, 4), False),
)
#: ... and of the spring scale, besides those. [-]
STIFFNESS_VARIANTS: tuple[tuple[tuple[int, ...], bool], ...] = (((0, 2, 4), False), ((), False))
#: A spring scale read to no better than this (one standard deviation) is not reported. [-]
STIFFNESS_PRECISION = 0.10
#: The two-sided 90 % normal quantile. [-]
Z90 = 1.645
#: The method's name in results. [-]
METHOD = "rigid body"
#: The gear accelerometer's gain is read against the fuselage record over this leading fraction of
#: the rest samples (the leg hanging topped out; the last ones may hold the tire's first touch). [-]
HANGING_FRACTION = 0.8


def assess_strut_joint(
    name: str,
    gear: FloatArray,
    fuselage: FloatArray,
    force: FloatArray,
    states: FloatArray,
    fs: float,
    car: QuarterCar,
    *,
    nominal_a2: float,
    spring_law: Callable[[FloatArray], FloatArray],
    static_compression: float,
    travel: float,
    rest_samples: int,
    precision: float = math.inf,
    mass_share: tuple[FloatArray, float, float] | None = None,
) -> StrutAssessment:
    """Assess one strut from its records and its own force (see the module notes).

    ``gear``, ``fuselage``: the gear and fuselage-above-it records, up specific force, one grid at
    ``fs`` [Hz] from ``rest_samples`` before the contact (the leg hanging topped out) [m/s^2];
    ``force``: the strut's upward force on the airframe over its nominal sprung mass, same grid
    [m/s^2]; ``states``: ``AERO_STATES`` (5, n) [m/s], [rad], [rad/s]; ``car``: the strut's nominal
    model (its sprung mass, tangent stiffness, exponent); ``nominal_a2``: the damper coefficient at
    health 1 [N (s/m)^alpha]; ``spring_law``: the nominal spring force over the nominal tangent
    stiffness, of the compression from full extension [m] -> [m]; ``static_compression``: that
    compression at rest under the static load [m]; ``travel``: the usable stroke from static [m];
    ``precision``: a health whose 90 % interval is wider than this either side is refused as
    imprecise, an interval spanning OK and SERVICE saying nothing a maintainer can act on [-].
    ``mass_share``: the part of ``force`` that the airframe's mass gives (the heave row, same grid,
    [m/s^2]; the rest is the inertias'), with the landing mass's and the inertias' relative standard
    deviations [-]: the health's standard error takes both (:func:`_mass_sigma`).
    A gear accelerometer whose gain over the fuselage record's, while the leg hangs, is off
    (:func:`gearmon.core.sensor_checks.hanging_gain`) is refused as a sensor fault: its stroke would
    be read as a damper change.
    """
    fc = float(np.asarray(car.fc))
    M = float(np.asarray(car.M))
    alpha = float(np.asarray(car.alpha))
    gain_nominal, stiffness_nominal = nominal_a2 / M, float(np.asarray(car.k2)) / M
    try:
        index = float(dsp.damping_index(gear, fuselage, fs, fc))
    except (SamplingError, SignalError):
        index = math.nan
    hanging = hanging_gain(gear[: int(HANGING_FRACTION * rest_samples)], fuselage[: int(HANGING_FRACTION * rest_samples)], fs)
    if hanging is not None and hanging.faulty:
        return _refused(name, f"sensor fault: {hanging.describe('the gear accelerometer')}", fc, index)
    # the stroke, its drift and the working samples once; the three fits differ in their nuisance rows
    ident_mod.check_options(alpha, math.inf, math.nan)
    base = ident_mod.with_target(
        ident_mod.stroke_signals(gear, fuselage, fs, fc, rest_samples, highpass=False), force, None, spring_law, fc
    )
    fits, from_mass = _variant_fits(base, states, fs, fc, alpha, None if mass_share is None else mass_share[0])
    main = fits[0]
    if not main.identified:
        return _refused(name, f"not identified: {main.reason}", fc, index)
    (health, health_sigma), (kappa, kappa_sigma) = _with_spread(fits, len(AERO_VARIANTS), gain_nominal, stiffness_nominal)
    if mass_share is not None:
        mass_part = _mass_sigma(from_mass, mass_share, gain_nominal, health)
        health_sigma = math.hypot(health_sigma, mass_part)
    if not Z90 * health_sigma <= precision:
        why = f"90 % interval wider than +-{precision:.2f}; the strut worked for {main.samples / fs:.2f} s of the record"
        return _refused(name, f"imprecise: health {health:.2f} +- {health_sigma:.2f} ({why})", fc, index)
    warnings: list[str] = []
    stiffness, stiffness_sigma, frequency = kappa, kappa_sigma, main.frequency
    if not kappa_sigma <= STIFFNESS_PRECISION:
        warnings.append(
            f"spring scale not resolved: {kappa:.2f} +- {kappa_sigma:.2f} (the airframe's lift and ground effect "
            "move with the stroke and take part of it); not used for the verdict"
        )
        stiffness, stiffness_sigma, frequency = math.nan, math.nan, math.nan
    assert base.in_contact is not None
    working = base.in_contact > 0
    peak = float(np.max(-base.stroke[working])) if np.any(working) else 0.0
    peak_stroke = peak - static_compression
    bottomed = bool(peak_stroke > travel)
    if bottomed:
        warnings.append(f"bottomed out: peak stroke {peak_stroke:.3f} m beyond the {travel:g} m travel; inspect the strut")
    return _assessment(name, main, (health, health_sigma), (stiffness, stiffness_sigma, frequency), nominal_a2, alpha,
                       (peak_stroke, bottomed), warnings, fc, index)  # fmt: skip


def _variant_fits(
    base: StrokeSignals, states: FloatArray, fs: float, fc: float, alpha: float, part: FloatArray | None
) -> tuple[list[Identification], float]:
    """The fits of ``AERO_VARIANTS`` then ``STIFFNESS_VARIANTS``: ``states`` (``AERO_STATES``) and the
    height, the heave velocity integrated over the record (ground effect) [m], as nuisance rows; at
    ``fs`` [Hz], nominal frequency ``fc`` [Hz], damper exponent ``alpha`` [-]; with the damper
    coefficient per sprung mass the first fit gives for the target ``part`` (the force's part from
    the airframe's mass, [m/s^2]; NaN: none) [m/s^2 (s/m)^alpha]."""
    rows = np.vstack([states, np.cumsum(states[0]) / fs])
    return fit_working_nested(base, rows, (*AERO_VARIANTS, *STIFFNESS_VARIANTS), fc, alpha, part)


def _mass_sigma(from_mass_gain: float, mass_share: tuple[FloatArray, float, float], gain_nominal: float, health: float) -> float:
    """The health's standard error from the mass properties [-]. The recovered force is the heave row's
    part, proportional to the landing mass, plus the pitch and roll rows', proportional to the
    inertias; the fit is linear in its target, so each part carries its part of the health
    (``from_mass_gain``: the damper coefficient the first fit gives for the heave row's part,
    :func:`_variant_fits`), and a relative error of the mass or of the inertias moves the health by
    that part times it."""
    _, mass_sigma, inertia_sigma = mass_share
    from_mass = from_mass_gain / gain_nominal
    if not math.isfinite(from_mass):
        return 0.0
    return math.hypot(mass_sigma * from_mass, inertia_sigma * (health - from_mass))


def _equivalent_zeta2(main: Identification, fc: float, stiffness: float) -> float:
    """Eq. (8)'s equivalent damping ratio of the fitted damper (``a2/M``, exponent, peak stroke velocity)
    on the strut's own spring: the nominal ``omega2 = 2 pi fc`` [rad/s] times the square root of the
    identified spring scale, or the nominal alone where that scale is not resolved (NaN), as the
    verdict takes it. The fit's own ``k2/M`` is not used: on the rigid airframe the lift and ground
    effect take part of it (healthy coupled-world mains at 1.5-2.5 m/s read 0.8-2.4 times the nominal,
    and the zeta2 on it 0.33 low to 0.14 high; tests/test_rigid_landing.py). [-]"""
    omega2 = 2.0 * math.pi * fc * (math.sqrt(stiffness) if math.isfinite(stiffness) and stiffness > 0 else 1.0)
    return float(damping.equivalent_zeta2(main.damping_per_mass, main.alpha, main.peak_stroke_velocity, omega2, 1.0))


def _assessment(
    name: str,
    main: Identification,
    health: tuple[float, float],
    spring: tuple[float, float, float],
    nominal_a2: float,
    alpha: float,
    stroke: tuple[float, bool],
    warnings: list[str],
    fc: float,
    index: float,
) -> StrutAssessment:
    """The assessable :class:`StrutAssessment`: health and its sigma [-], spring scale, its sigma [-]
    and frequency [Hz] (NaN: not resolved), peak stroke from static [m] and bottoming."""
    (health_value, health_sigma), (stiffness, stiffness_sigma, frequency) = health, spring
    peak_stroke, bottomed = stroke
    relative = health_sigma / health_value if health_value > 0 else math.nan
    zeta2 = _equivalent_zeta2(main, fc, stiffness)
    return StrutAssessment(
        name=name,
        assessable=True,
        damping_index=index,
        zeta2=zeta2,
        zeta2_sigma=zeta2 * relative,
        frequency_identified=frequency,
        frequency_identified_sigma=0.5 * frequency * stiffness_sigma / stiffness if math.isfinite(stiffness) else math.nan,
        stiffness_ratio=stiffness,
        stiffness_ratio_sigma=stiffness_sigma,
        health=health_value,
        health_sigma=health_sigma,
        a2=health_value * nominal_a2,
        a2_sigma=health_sigma * nominal_a2,
        alpha=alpha,
        alpha_sigma=0.0,
        fit_quality=main.fit_quality,
        identification_method=METHOD,
        peak_stroke_velocity=main.peak_stroke_velocity,
        peak_stroke=peak_stroke,
        bottomed=bottomed,
        warnings=tuple(warnings),
        fc=fc,
    )


def _refused(name: str, reason: str, fc: float, index: float) -> StrutAssessment:
    """A strut the rigid path cannot read, with the reason (its nominal frequency [Hz] and the paper's index [-] kept)."""
    return StrutAssessment(name=name, assessable=False, reason=reason, fc=fc, damping_index=index, identification_method=METHOD)


def _with_spread(
    fits: list[Identification], n_health: int, gain_nominal: float, stiffness_nominal: float
) -> tuple[tuple[float, float], ...]:
    """Health and spring scale of the first fit, each with its standard error: the fit's own (HAC)
    and the spread of the other fits' readings, in quadrature (see the module notes): the health's
    over the first ``n_health`` fits, the spring scale's over all. [-]"""
    main, others = fits[0], [f for f in fits[1:] if f.identified]
    health_others = [f for f in fits[1:n_health] if f.identified]
    health = main.damping_per_mass / gain_nominal
    kappa = main.omega2_squared / stiffness_nominal
    spread_h = max((abs(f.damping_per_mass / gain_nominal - health) for f in health_others), default=0.0)
    spread_k = max((abs(f.omega2_squared / stiffness_nominal - kappa) for f in others), default=0.0)
    return (
        (health, math.hypot(main.damping_per_mass_sigma / gain_nominal, spread_h)),
        (kappa, math.hypot(main.omega2_squared_sigma / stiffness_nominal, spread_k)),
    )


__all__ = [
    "AERO_STATES",
    "AERO_VARIANTS",
    "METHOD",
    "STIFFNESS_PRECISION",
    "STIFFNESS_VARIANTS",
    "Z90",
    "assess_strut_joint",
]
