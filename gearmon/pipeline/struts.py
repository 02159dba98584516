"""One strut in one landing of a log: from the log's streams to its :class:`StrutResult`.

The gear accelerometer's contact [s] near the touchdown, the shock fitted there (its ``V0`` [m/s]),
the gear and fuselage records (specific force up [m/s^2]) from ``PRE_CONTACT`` before the contact
on one grid [Hz], then the identification (:func:`gearmon.core.assess.assess_strut`); or, without a
gear stream, the CG IMU alone moved above the strut (:func:`gearmon.core.assess.assess_strut_cg_only`).
Also the suspension frequency from the two records' transmissibility [Hz]
(:func:`suspension_frequency`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, MutableMapping
from typing import Any

import numpy as np

from gearmon.core import cg_only, dsp
from gearmon.core.arrays import FloatArray
from gearmon.core.assess import PRE_CONTACT, StrutAssessment, assess_strut, assess_strut_cg_only
from gearmon.core.assess_joint import METHOD, assess_strut_joint
from gearmon.core.calibration import Calibration
from gearmon.core.clock_offset import ClockOffset, delayed, estimate_offset
from gearmon.core.errors import SamplingError, SignalError
from gearmon.core.identify_signals import MIN_REST_SAMPLES
from gearmon.core.kinematics import vertical_at_point
from gearmon.core.rules import DEFAULT_DURATION, LATE_CONTACT_MARGIN, verdict
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar
from gearmon.pipeline.coverage import choose_imu, filter_refusal, rate_advice, unfilter
from gearmon.pipeline.detect import Touchdown
from gearmon.pipeline.impact import ShockFit, find_contact, fit_shock
from gearmon.pipeline.results import StrutResult
from gearmon.pipeline.rigid import RigidSegment, spring_law
from gearmon.pipeline.streams import RECORD_STEP, CgImu, gear_stream, on_grid
from gearmon.sim.airframe import Airframe, StrutDefinition
from gearmon.telemetry.readers import LogData
from gearmon.telemetry.records import StreamSpec

#: A strut's gear contact is searched from this long before the touchdown ... [s]
CONTACT_BEFORE = 1.0
#: A nonlinear strut whose identified health or stiffness is this far from nominal has its shock
#: refitted on the identified model (the nominal one misreads its V0). [-]
REFIT_CHANGE = 0.1
#: A CG-only record starts this long before the strut's contact: the noise and offset reference. [s]
CG_ONLY_PRE_CONTACT = 0.5
#: The rigid airframe's joint path starts its records this long before the strut's contact (the
#: leg hanging topped out: the records' relative offset and noise), or as long as the log allows. [s]
JOINT_PRE_CONTACT = 0.5
#: The joint path refuses a reading whose 90 % interval is wider than this either side: +-0.25 on a
#: main (wider spans OK to SERVICE), +-0.15 on a nose (issue 24's allowance for a strut that carries
#: a few percent of the weight and meets the runway slowly). [-]
MAIN_PRECISION, NOSE_PRECISION = 0.25, 0.15


def suspension_frequency(gear: FloatArray, fuselage: FloatArray, fs: float, fc: float) -> float:
    """Suspension frequency from the fuselage/gear transmissibility. [Hz]

    For the strut alone (base excitation of the sprung mass by the gear), ``|X2/X1| = 1`` exactly at
    ``sqrt(2) f_c`` whatever the damping; the crossing of the spectra's ratio through 1 between
    ``f_c / 2`` and ``2 sqrt(2) f_c`` (nominal) is found by linear interpolation of the ratio
    smoothed over 5 bins, and divided by ``sqrt(2)``. NaN when the ratio does not cross.

    Parameters
    ----------
    gear, fuselage : numpy.ndarray
        The records. [m/s^2]
    fs : float
        Rate. [Hz]
    fc : float
        Nominal suspension frequency (where to look). [Hz]
    """
    x1 = np.abs(np.fft.rfft(gear - np.mean(gear)))
    x2 = np.abs(np.fft.rfft(fuselage - np.mean(fuselage)))
    f = np.fft.rfftfreq(gear.size, 1.0 / fs)
    kernel = np.ones(5) / 5.0
    ratio = np.convolve(x2, kernel, "same") / np.maximum(np.convolve(x1, kernel, "same"), 1e-300)
    m = np.flatnonzero((f >= 0.5 * fc) & (f <= 2.0 * math.sqrt(2.0) * fc))
    if m.size < 2:
        return math.nan
    r = ratio[m] - 1.0
    cross = np.flatnonzero((r[:-1] > 0) & (r[1:] <= 0))
    if cross.size == 0:
        return math.nan
    i = cross[np.argmin(np.abs(f[m][cross] - math.sqrt(2.0) * fc))]
    f0, f1, r0, r1 = f[m][i], f[m][i + 1], r[i], r[i + 1]
    return float((f0 + (f1 - f0) * r0 / (r0 - r1)) / math.sqrt(2.0))


def assess_landing_strut(
    log: LogData,
    airframe: Airframe,
    strut: StrutDefinition,
    td: Touchdown,
    until: float,
    imu: CgImu | None,
    cache: MutableMapping[str, Calibration] | None,
    *,
    sink_rate: float = math.nan,
    cg_only: bool = False,
    model_filter: bool = True,
    rigid: RigidSegment | str | None = None,
) -> StrutResult:
    """One strut in one landing (``docs/analyze.md``, "Per strut"): its gear accelerometer's contact,
    the shock fitted there, the records from ``PRE_CONTACT`` before it on one grid, then
    :func:`gearmon.core.assess.assess_strut`; from the CG IMU alone (:func:`_assess_strut_cg_only`)
    when the log has no gear stream for it or ``cg_only``. ``until`` ends the records (the next
    landing) [s]; ``sink_rate`` is the CG sink rate at the touchdown [m/s]. A strut that cannot be
    assessed is ``NOT ASSESSED`` with the reason. ``rigid``: the segment's strut forces from the
    airframe's motion (:func:`gearmon.pipeline.rigid.rigid_segment`), for the rigid airframe's joint
    path (:func:`_rigid_choice`); a string (why not) or None keeps the quarter-car path."""
    car = airframe.quarter_car(strut)
    fc = float(car.fc)

    def refuse(reason: str, **kw: Any) -> StrutResult:
        return StrutResult(
            StrutAssessment(name=strut.name, assessable=False, reason=reason, fc=fc), "NOT ASSESSED", frequency_nominal=fc, **kw
        )

    gear = None
    if strut.gear_stream and not cg_only:
        gear_spec = StreamSpec.parse(strut.gear_stream, strut.gear_rate or 1.0)
        gear = gear_stream(log, gear_spec, td.segment)
    if gear is None:
        # no accelerometer on the leg in this log (or --cg-only): the fuselage's response alone
        return _assess_strut_cg_only(airframe, strut, td, until, imu, sink_rate, refuse, log.format, model_filter)
    t_g, up_g, rate_g = gear
    fus = _fuselage(log, strut, td, imu)
    if isinstance(fus, str):
        return refuse(fus)
    t_f, up_f, rate_f, source = fus
    rate = min(rate_g, rate_f)
    for what, r in (("gear stream " + str(gear_spec), rate_g), (source, rate_f)):
        try:
            dsp.check_sampling(r, 10**9, fc, name=what)
        except SamplingError as exc:
            return refuse(str(exc).split(": ", 1)[-1] + f" ({what})", rate=r, fuselage_source=source)
    fs = rate_g
    contact = find_contact(t_g, up_g, td.time - CONTACT_BEFORE, min(td.time + LATE_CONTACT_MARGIN, until))
    if contact is None:
        return refuse("no impact in the gear accelerometer near the touchdown", rate=rate, fuselage_source=source)
    stop = min(float(t_g[-1]), float(t_f[-1]), until)
    try:
        start = contact - PRE_CONTACT
        head = on_grid(t_g, up_g, start, fs, round(fs * (PRE_CONTACT + 1.0)))
        fit = fit_shock(car, head, fs, pre_contact=PRE_CONTACT, sigmas=airframe.calibration_sigma)
        contact = start + float(np.asarray(fit.pulse.tc)) - 3.0 * float(np.asarray(fit.pulse.sigma))
        start = contact - PRE_CONTACT
        available = min(DEFAULT_DURATION, stop - start)
        duration = math.floor(available / RECORD_STEP + 1e-9) * RECORD_STEP
        n = round(duration * fs)
        dsp.check_sampling(fs, n, fc, name=strut.name)
    except (SignalError, SamplingError) as exc:
        return refuse(str(exc), contact_time=contact, rate=rate, fuselage_source=source)
    g = on_grid(t_g, up_g, start, fs, n)
    f = on_grid(t_f, up_f, start, fs, n)
    if isinstance(rigid, RigidSegment):
        joint = _rigid_result(airframe, strut, rigid, (t_g, up_g, t_f, up_f), (contact, stop, fs), (fit, g, f, rate, source))
        if joint is not None:
            return joint
    return _assessed(airframe, strut, car, head, fit, g, f, fs, contact, rate, source, cache)


def _rigid_result(
    airframe: Airframe,
    strut: StrutDefinition,
    rigid: RigidSegment,
    records: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    timing: tuple[float, float, float],
    quarter: tuple[ShockFit, FloatArray, FloatArray, float, str],
) -> StrutResult | None:
    """The strut by the rigid airframe's joint path (:func:`gearmon.core.assess_joint.assess_strut_joint`):
    its records (gear and fuselage, time and up specific force [s], [m/s^2]) from ``JOINT_PRE_CONTACT``
    before the contact (``timing``: contact and end [s], rate [Hz]), as far as the log allows; with
    the quarter car's shock fit, records on its grid, rate [Hz] and fuselage source (``quarter``).
    None (the quarter car's path instead) when the log holds too little before the contact (no
    hanging reference) or after it. A joint path that cannot read the strut says why: the quarter
    car's reading of a rigid airframe's strut is not one to give instead."""
    contact, stop, fs = timing
    fit, g, f, rate, source = quarter
    found = _rigid_assessment(airframe, strut, rigid, records, contact, stop, fs)
    if found is None:
        return None
    joint, clock = found
    fc = float(np.asarray(airframe.quarter_car(strut).fc))
    v_lin = joint.peak_stroke_velocity if joint.assessable and strut.damper_alpha != 1.0 else math.nan
    return StrutResult(
        joint,
        verdict(joint, airframe.service_health),
        contact_time=contact,
        shock=fit,
        linearization_velocity=v_lin,
        frequency=suspension_frequency(g, f, fs, fc),
        frequency_nominal=fc,
        rate=rate,
        fuselage_source=source,
        clock_offset=clock,
        clock_streams=(str(strut.gear_stream), source),
    )


def _rigid_assessment(
    airframe: Airframe,
    strut: StrutDefinition,
    rigid: RigidSegment,
    records: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    contact: float,
    stop: float,
    fs: float,
) -> tuple[StrutAssessment, ClockOffset | None] | None:
    """:func:`_rigid_result`'s assessment and the gear stream's clock offset against the CG IMU's
    (:func:`gearmon.core.clock_offset.estimate_offset`; the IMU's records moved onto the gear's clock by it
    before the identification where it is resolved and significant, ``ClockOffset.corrected``); None: too little
    log before or after the contact. Called by its module name, so that ``scripts/bench_rigid.py`` times what
    the analysis does."""
    t_g, up_g, t_f, up_f = records
    i = airframe.struts.index(strut)
    lead = min(JOINT_PRE_CONTACT, contact - max(float(t_g[0]), float(t_f[0]), float(rigid.t[0])))
    rest = round(lead * fs)
    if rest < MIN_REST_SAMPLES:
        return None
    start = contact - rest / fs
    n = math.floor((min(stop, float(rigid.t[-1])) - start) * fs)
    if n < 4 * rest:
        return None
    if rigid.imu_gain is not None and rigid.imu_gain.faulty:
        fc = float(np.asarray(airframe.quarter_car(strut).fc))
        why = f"sensor fault: {rigid.imu_gain.describe(f'the CG IMU ({airframe.imu_message})')}"
        return StrutAssessment(name=strut.name, assessable=False, reason=why, fc=fc, identification_method=METHOD), None
    law, static = spring_law(airframe, i)
    mp = rigid.mass
    car = airframe.quarter_car(strut)
    gear, fuselage = on_grid(t_g, up_g, start, fs, n), on_grid(t_f, up_f, start, fs, n)
    force = on_grid(rigid.t, rigid.forces[i], start, fs, n)
    states = np.stack([on_grid(rigid.t, row, start, fs, n) for row in rigid.states])
    mass_part = on_grid(rigid.t, rigid.mass_part[i], start, fs, n)
    clock = estimate_offset(gear, fuselage, force, states, fs, float(car.fc), float(np.asarray(car.alpha)), law, rest)
    if clock is not None and clock.corrected:
        # the IMU's records delayed onto the gear's clock, not the gear's advanced: the grid starts from the
        # gear's contact, so the records then start where they would without the offset (the joint fit reads
        # its topped-out stretches from the record's start: a uav20 main's health moved 0.2 with a one-sample shift)
        d = clock.offset
        fuselage, force, mass_part = (delayed(x, d, fs) for x in (fuselage, force, mass_part))
        states = np.stack([delayed(row, d, fs) for row in states])
    joint = assess_strut_joint(
        strut.name,
        gear,
        fuselage,
        force,
        states,
        fs,
        car,
        nominal_a2=strut.damper_a2,
        spring_law=law,
        static_compression=static,
        travel=airframe.travel(strut),
        rest_samples=rest,
        precision=MAIN_PRECISION if strut.contact in airframe.main_contacts else NOSE_PRECISION,
        mass_share=(mass_part, mp.mass_uncertainty, mp.inertia_uncertainty),
    )
    if clock is not None and clock.corrected and clock.beyond_one_sample:
        note = clock.describe(f"the gear accelerometer ({strut.gear_stream})", f"the CG IMU ({airframe.imu_message})")
        joint = dataclasses.replace(joint, warnings=(*joint.warnings, note))
    return _health_reference(joint, strut), clock


def _fuselage(
    log: LogData, strut: StrutDefinition, td: Touchdown, imu: CgImu | None
) -> tuple[FloatArray, FloatArray, float, str] | str:
    """The fuselage record above the strut: its own stream, else the CG IMU moved there by
    rigid-body transfer; (t [s], up specific force [m/s^2], rate [Hz], source), or why not."""
    if strut.fuselage_stream:
        fus_spec = StreamSpec.parse(strut.fuselage_stream, strut.fuselage_rate or strut.gear_rate or 1.0)
        fus = gear_stream(log, fus_spec, td.segment)
        if fus is None:
            return f"fuselage stream {fus_spec} is not in the log"
        t_f, up_f, rate_f = fus
        source = str(fus_spec)
    else:
        if imu is None or imu.p is None or imu.q is None:
            return "no fuselage stream and no CG IMU with gyros to derive it from"
        t_f = imu.t
        rate_f = 1.0 / float(np.median(np.diff(imu.t)))
        try:
            up_f = vertical_at_point(imu.t, imu.f_up, imu.p, imu.q, strut.position)
        except SignalError as exc:
            return f"cannot move the CG IMU to the strut: {exc}"
        source = f"CG IMU transfer ({imu.name})"
    return t_f, up_f, rate_f, source


def _assessed(
    airframe: Airframe,
    strut: StrutDefinition,
    car: QuarterCar,
    head: FloatArray,
    fit: ShockFit,
    g: FloatArray,
    f: FloatArray,
    fs: float,
    contact: float,
    rate: float,
    source: str,
    cache: MutableMapping[str, Calibration] | None,
) -> StrutResult:
    """The strut assessed from its gear and fuselage records ``g``, ``f`` at ``fs`` [Hz] on the
    grid, its shock refitted on the identified strut where that changed it (``REFIT_CHANGE``)."""
    fc = float(car.fc)
    a = assess_strut(
        strut.name,
        g,
        f,
        fs,
        airframe.quarter_car(strut),
        nominal_a2=strut.damper_a2,
        zeta1=airframe.calibration_zeta1,
        sigmas=airframe.calibration_sigma,
        travel=airframe.travel(strut),
        cache=cache,
    )
    changed = abs(a.health - 1.0) > REFIT_CHANGE or abs(a.stiffness_ratio - 1.0) > REFIT_CHANGE
    if a.assessable and changed and (strut.damper_alpha != 1.0 or strut.has_gas_spring):
        # the shock's V0 read again on the strut as identified: a worn orifice damper changes the
        # gear's response to the same shock (the nominal model read a 737 main at health 0.6 7 % low)
        identified = airframe.quarter_car(strut, health=a.health, stiffness=a.stiffness_ratio)
        fit = fit_shock(identified, head, fs, pre_contact=PRE_CONTACT, sigmas=airframe.calibration_sigma)
    # eq. (8) linearises at the landing's peak stroke velocity (the identification measures it)
    v_lin = a.peak_stroke_velocity if a.assessable and strut.damper_alpha != 1.0 else math.nan
    a = _health_reference(a, strut)
    return StrutResult(
        a,
        verdict(a, airframe.service_health),
        contact_time=contact,
        shock=fit,
        linearization_velocity=v_lin,
        frequency=suspension_frequency(g, f, fs, fc),
        frequency_nominal=fc,
        rate=rate,
        fuselage_source=source,
    )


def _onset(t: FloatArray, up: FloatArray, fc: float, t_from: float, t_to: float) -> float | str:
    """The strut's contact in the CG IMU moved above it (:func:`gearmon.core.cg_only.find_onset`) [s],
    or why the record gives none."""
    try:
        contact, snr = cg_only.find_onset(t, up, fc, t_from, t_to)
    except SignalError as exc:
        return f"the CG IMU moved to the strut: {exc}"
    if contact is None:
        return (
            f"no response above the noise at the strut (peak {snr:.1f} noise deviations, needs {cg_only.ONSET_SNR:g}): "
            "the CG IMU cannot resolve it (a quieter or faster IMU, or a gear accelerometer, would)"
        )
    return contact


def _health_reference(a: StrutAssessment, strut: StrutDefinition) -> StrutAssessment:
    """A strut without ``damper_a2``: its health against the placeholder means nothing, so it goes
    (NaN) and ``health_reference`` says ``baseline``; ``a2`` stays, the fleet store's baseline
    divides it (:mod:`gearmon.fleet.baseline`)."""
    if strut.damper_known or not a.assessable:
        return a
    return dataclasses.replace(a, health=math.nan, health_sigma=math.nan, health_reference="baseline")


def _assess_strut_cg_only(
    airframe: Airframe,
    strut: StrutDefinition,
    td: Touchdown,
    until: float,
    imu: CgImu | None,
    sink_rate: float,
    refuse: Callable[..., StrutResult],
    log_format: str = "",
    model_filter: bool = True,
) -> StrutResult:
    """One strut from the CG IMU alone (:func:`gearmon.core.assess.assess_strut_cg_only`), moved above the strut, from
    the high-rate stream covering its window (:func:`~gearmon.pipeline.coverage.choose_imu`; never one behind a filter):
    its contact the first impact there, the record from ``CG_ONLY_PRE_CONTACT`` before it (noise and offset reference)."""
    car = airframe.quarter_car(strut)
    fc = float(car.fc)
    if imu is None or imu.p is None or imu.q is None:
        return refuse("no gear stream and no CG IMU with gyros to identify the strut from")
    imu, coverage = choose_imu(imu, td.time, fc)  # its fast streams' rates come from it where not their own
    until, rate, source = min(until, float(imu.t[-1])), imu.rate, f"CG IMU transfer ({imu.name})"  # coverage: in the notes
    said = dict(rate=rate, fuselage_source=source, imu_source=imu.source, coverage=coverage)
    needed = cg_only.min_rate(fc)
    if rate < needed:
        return refuse(
            f"not assessable at {rate:.0f} Hz, needs {needed:.0f} Hz: log the IMU faster ({rate_advice(log_format)})",
            **said,
        )
    unmodelled = filter_refusal(imu, fc)
    modelled = unfilter(imu, fc) if unmodelled and model_filter else None
    if modelled is not None:
        imu, unmodelled = modelled, None
        said["imu_source"] = imu.source
    if unmodelled or imu.p is None or imu.q is None:
        return refuse(unmodelled or "the chosen IMU stream has no gyros", **said)
    try:
        up_f = vertical_at_point(imu.t, imu.f_up, imu.p, imu.q, strut.position)
    except SignalError as exc:
        return refuse(f"cannot move the CG IMU to the strut: {exc}", **said)
    onset = _onset(imu.t, up_f, fc, td.time - CONTACT_BEFORE, min(td.time + LATE_CONTACT_MARGIN, until))
    if isinstance(onset, str):
        return refuse(onset, **said)
    contact = onset
    start = contact - CG_ONLY_PRE_CONTACT
    stop = min(float(imu.t[-1]), until)
    available = min(DEFAULT_DURATION, stop - contact)
    if available < 2.0 / fc:
        return refuse(f"only {max(available, 0.0):.1f} s of the log after the contact", **said)
    n = round((CG_ONLY_PRE_CONTACT + available) * rate)
    f = on_grid(imu.t, up_f, start, rate, n)
    a, fit = assess_strut_cg_only(
        strut.name,
        f,
        rate,
        car,
        pre_contact=CG_ONLY_PRE_CONTACT,
        sink_rate=sink_rate,
        sigmas=airframe.calibration_sigma,
        travel=airframe.travel(strut),
    )
    if not a.assessable:
        return refuse(a.reason or "not identified", **said)
    # the shock the fit found; its residual relative, as the gear fit's
    pulse = GaussianPulse(V0=fit.v0, sigma=fit.sigma, tc=fit.contact + 3.0 * fit.sigma)
    shock = ShockFit(pulse=pulse, residual=math.sqrt(max(1.0 - fit.fit_quality, 0.0)))
    a = _health_reference(a, strut)
    return StrutResult(
        a,
        verdict(a, airframe.service_health),
        contact_time=start + fit.contact,
        shock=shock,
        linearization_velocity=a.peak_stroke_velocity if strut.damper_alpha != 1.0 else math.nan,
        frequency_nominal=fc,
        rate=rate,
        fuselage_source=source,
        imu_source=imu.source,
        coverage=coverage,
    )


__all__ = ["CG_ONLY_PRE_CONTACT", "CONTACT_BEFORE", "REFIT_CHANGE", "assess_landing_strut", "suspension_frequency"]
