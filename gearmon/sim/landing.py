"""A simulated landing: a JSBSim touchdown drives each strut's oleo model, which yields sensor records.

For each strut of the airframe:

1. **Shock input from the JSBSim run.** ``x0''(t) = V0 p(t; t_c, sigma)``, the paper's G model
   (eq. 10, ``A0 = 0``), with ``V0`` the strut's own vertical velocity at its first contact in the
   run (CG sink speed plus pitch and roll rates times the lever arms), ``sigma`` one third of the
   run's contact-force rise time (first contact to first force peak), the pulse starting at the
   first contact (``t_c = t_contact + 3 sigma``). The lift deficit after touchdown,
   ``A0(t) = g (1 - L(t)/W)``, is left out of the shock: it settles the airframe onto its struts over
   seconds, not as a shock, and with it the JSBSim 737's nose-down rotation (lift falling as the
   nose wheel touches) becomes the nose strut's main input, which no shock calibration describes
   (the measured figures: docs/simulate.md).
   Consistently, lift is taken equal to weight throughout the record in the sensors and the load
   factor.
2. **Oleo model.** The strut's quarter-car (gearmon.core.strut) with its power-law damper scaled by the
   health (``a2 = health * a2_nominal``), simulated at the JSBSim rate over a record that starts
   ``PRE_CONTACT`` before the contact and lasts ``duration``.
3. **Sensor records.** The accelerometers measure specific force: ``x'' + g`` vertically (up
   positive; 1 g in the steady approach), sampled at the airframe file's rates (every k-th sample
   of the simulation when the rate divides it, linear interpolation otherwise), with optional white
   noise of ``noise`` m/s^2 RMS from a seeded generator.

The airframe's heave, pitch and roll accelerations are fitted to the struts' sprung accelerations
(a rigid airframe; exact for three legs); the vertical load factor at the CG is ``n = 1 + a/g``,
and a hard landing exceeds the airframe's sink-rate or load-factor limit.

The truths are physical, never computed through an estimator: ``zeta2_true`` is
``c2 / (2 sqrt(k2 M))`` for a linear damper and, for a power law, eq. (8)'s equivalent linear
coefficient at the landing's actual peak stroke velocity over ``2 sqrt(k2 M)``
(:func:`gearmon.core.damping.equivalent_zeta2`); ``stiffness_true`` is the spring's stiffness relative
to nominal as simulated. A strut whose stroke exceeds its travel is flagged ``bottomed`` (the
quarter-car has no end stop: its response past the travel is not physical, the flag says so).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, MutableMapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np

from gearmon.core import assess, damping, dsp
from gearmon.core.arrays import FloatArray
from gearmon.core.assess import PRE_CONTACT, StrutAssessment
from gearmon.core.calibration import Calibration
from gearmon.core.errors import ParameterError, SimulationError
from gearmon.core.rules import DEFAULT_DURATION, LATE_CONTACT_MARGIN, verdict
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, StrutResponse, simulate
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.sim.airframe import Airframe, StrutDefinition
from gearmon.sim.touchdown import TouchdownRun, run_touchdown

#: The JSBSim rate. [Hz]
DEFAULT_RATE = 1000.0
#: Health and stiffness fractions ``gearmon simulate`` accepts. [-]
FRACTION_RANGE = (0.02, 2.0)


@dataclass(frozen=True)
class StrutLanding:
    """One strut in one simulated landing.

    Attributes
    ----------
    definition : StrutDefinition
        The strut as the airframe file gives it.
    health : float
        True damper coefficient relative to nominal. [-]
    contact_time : float
        First contact, time since release (NaN if it never touched). [s]
    contact_sink_rate : float
        The strut's vertical velocity at contact. [m/s]
    record_start : float
        Start of the record, ``contact_time - PRE_CONTACT``. [s]
    shock : GaussianPulse or None
        The pulse part of the shock input, on the record's time base. [m/s^2]
    car : QuarterCar or None
        The true strut model.
    response : StrutResponse or None
        The noise-free oleo response at the simulation rate.
    fs : float
        Rate of ``gear`` and ``fuselage``. [Hz]
    gear, fuselage : numpy.ndarray or None
        Measured vertical specific force of the gear and of the fuselage above the strut, up
        positive (``x'' + g``), noise included. [m/s^2]
    damping_index : float
        Noise-free index at the simulation rate. [-]
    stiffness : float
        True spring stiffness relative to nominal. [-]
    zeta2_true : float
        The strut's physical damping ratio in this landing: ``c2 / (2 sqrt(k2 M))``, or eq. (8) at
        the peak stroke velocity for a power-law damper. [-]
    peak_stroke_velocity : float
        Largest stroke velocity of the oleo model. [m/s]
    bottomed : bool
        True when the stroke exceeded the strut's travel.
    travel : float
        The strut's usable stroke from static at this landing's mass (:meth:`Airframe.travel`). [m]
    peak_force : float
        Largest strut force, spring plus damper, from the oleo model. [N]
    max_stroke : float
        Largest strut compression from its extended position. [m]
    gains : tuple of float
        The gear and fuselage accelerometers' scale errors (coupled world's ``gain``; 1: none), applied
        to the records and, by :func:`gearmon.sim.synthetic.flight_record`, to the approach before them. [-]
    """

    definition: StrutDefinition
    health: float
    contact_time: float
    contact_sink_rate: float
    record_start: float = math.nan
    shock: GaussianPulse | None = None
    car: QuarterCar | None = None
    response: StrutResponse | None = None
    fs: float = math.nan
    gear: FloatArray | None = None
    fuselage: FloatArray | None = None
    damping_index: float = math.nan
    zeta2_true: float = math.nan
    peak_force: float = math.nan
    max_stroke: float = math.nan
    stiffness: float = 1.0
    peak_stroke_velocity: float = math.nan
    bottomed: bool = False
    travel: float = math.nan
    gains: tuple[float, float] = (1.0, 1.0)

    @property
    def name(self) -> str:
        """The strut's name."""
        return self.definition.name

    @property
    def touched(self) -> bool:
        """Whether the strut touched the runway during the run."""
        return math.isfinite(self.contact_time)


@dataclass(frozen=True)
class SimulatedLanding:
    """A JSBSim touchdown with every strut's oleo response and sensor records.

    Attributes
    ----------
    airframe : Airframe
        The airframe.
    run : TouchdownRun
        The JSBSim run (SI).
    struts : tuple of StrutLanding
        Per strut, in the airframe file's order.
    mass : float
        Gross mass. [kg]
    noise : float
        Accelerometer noise RMS applied (0: noise-free). [m/s^2]
    seed : int
        Seed of the noise generator.
    duration : float
        Record length after each contact. [s]
    rigid_body : numpy.ndarray, shape (3, N)
        Heave [m/s^2], pitch and roll accelerations [rad/s^2] the struts imply, on the run's grid
        (:func:`_rigid_body`); in the coupled world, JSBSim's airframe's.
    world : str
        ``quarter-car`` (this module) or ``coupled`` (:mod:`gearmon.sim.coupled_landing`). [-]
    imu : dict of str to numpy.ndarray, optional
        Coupled world: the CG IMU on the run's grid, ``xacc``, ``yacc``, ``zacc`` (body specific
        force, z down) [m/s^2] and ``xgyro``, ``ygyro``, ``zgyro`` [rad/s], faults applied.
    estimate : dict of str to numpy.ndarray, optional
        Coupled world: the autopilot's ``height`` [m] and ``vertical_speed`` (down) [m/s] on the run's grid.
    imu_gain : float
        The CG IMU accelerometers' scale error (coupled world's ``gain``; 1: none), applied to ``imu``
        and, by :func:`gearmon.sim.synthetic.flight_record`, to the approach before it. [-]
    """

    airframe: Airframe
    run: TouchdownRun
    struts: tuple[StrutLanding, ...]
    mass: float
    noise: float
    seed: int
    duration: float
    rigid_body: FloatArray = field(repr=False)
    world: str = "quarter-car"
    imu: dict[str, FloatArray] | None = field(default=None, repr=False)
    estimate: dict[str, FloatArray] | None = field(default=None, repr=False)
    imu_gain: float = 1.0

    @property
    def load_factor(self) -> FloatArray:
        """Vertical load factor at the CG over the run, ``1 + a/g`` (lift taken equal to weight). [g]"""
        return np.asarray(1.0 + self.rigid_body[0] / STANDARD_GRAVITY)

    @property
    def sink_rate(self) -> float:
        """CG sink speed at the first gear contact (nose or main, whichever touches first). [m/s]"""
        return float(self.run.sink_rate)

    @property
    def peak_load_factor(self) -> float:
        """Largest vertical load factor at the CG after touchdown. [g]"""
        after = self.run.t >= self.run.touchdown_time
        return float(np.max(self.load_factor[after]))

    def hard_landing_reasons(self) -> list[str]:
        """Which airframe limits were exceeded (empty: not a hard landing)."""
        from gearmon.core.hard_landing import judge_record
        from gearmon.sim.manual import manual_of

        run = self.run
        after = run.t >= run.touchdown_time
        rate = 1.0 / float(np.median(np.diff(run.t)))
        roll = math.degrees(float(np.interp(run.touchdown_time, run.t, run.roll)))  # [rad] -> [deg]
        # the airframe's rule (gearmon.sim.manual), as gearmon analyze judges it
        rule = manual_of(self.airframe).rule
        reasons = list(judge_record(rule, self.sink_rate, self.load_factor[after], rate, roll_deg=roll).reasons)
        for s in self.struts:
            if s.bottomed:
                reasons.append(f"{s.name} bottomed out: stroke {s.max_stroke:.3f} m > its {s.travel:.3f} m travel")
        return reasons

    @property
    def hard_landing(self) -> bool:
        """True when a hard-landing threshold of the airframe is exceeded."""
        return bool(self.hard_landing_reasons())


def sensor_samples(x: FloatArray, fs_in: float, fs_out: float) -> FloatArray:
    """The sensor's samples at ``fs_out`` of a signal simulated at ``fs_in`` (time on the last axis).

    Like a real accelerometer's digital output: an anti-aliasing low-pass then decimation, by
    :func:`gearmon.core.dsp.resample_poly` (``scipy.signal.resample_poly``'s zero-phase
    Kaiser-windowed FIR, cut-off at the output's Nyquist frequency, without scipy.signal's import
    cost) for a rational rate ratio. Without it the strut's sharp stroke-velocity
    reversals alias into the band (docs/identification.md, "Figures behind the constants").
    """
    frac = Fraction(fs_out / fs_in).limit_denominator(1000)
    if frac == 1:
        return np.asarray(x)
    # every output instant k / fs_out up to the last input's (n - 1) / fs_in, counted in integers: the
    # float (n - 1) / fs_in * fs_out can fall just below a whole number and drop the last sample
    n_out = (x.shape[-1] - 1) * frac.numerator // frac.denominator + 1
    y = dsp.resample_poly(x, frac.numerator, frac.denominator)
    return np.asarray(y[..., :n_out])


def check_landing(
    frame: Airframe, sink_rate: float, noise: float, health: Mapping[str, float], stiffness: Mapping[str, float]
) -> None:
    """:class:`ParameterError` unless the sink rate [m/s] is positive, the noise [m/s^2] a finite
    RMS >= 0, and every health and stiffness fraction [-] names a strut of ``frame`` and lies in
    ``FRACTION_RANGE`` (both worlds' landings)."""
    if not (math.isfinite(sink_rate) and sink_rate > 0):
        raise ParameterError(f"sink rate must be a positive number of m/s, got {sink_rate!r}")
    if noise < 0 or not math.isfinite(noise):
        raise ParameterError(f"noise must be a non-negative RMS in m/s^2, got {noise!r}")
    names = {s.name for s in frame.struts}
    lo, hi = FRACTION_RANGE
    for what, table in (("health", health), ("stiffness", stiffness)):
        for name, value in table.items():
            if name not in names:
                raise ParameterError(f"{frame.name} has no strut {name!r}; struts are {', '.join(sorted(names))}")
            if not (math.isfinite(value) and lo <= value <= hi):
                raise ParameterError(f"{what} of {name} must be in [{lo:g}, {hi:g}], got {value!r}")


def simulate_landing(
    frame: Airframe,
    *,
    sink_rate: float,
    speed: float | None = None,
    mass: float | None = None,
    health: Mapping[str, float] | None = None,
    stiffness: Mapping[str, float] | None = None,
    noise: float = 0.0,
    seed: int = 0,
    duration: float = DEFAULT_DURATION,
    rate: float = DEFAULT_RATE,
    run: TouchdownRun | None = None,
) -> SimulatedLanding:
    """Simulate one landing of ``frame`` (see the module notes for the method).

    Parameters
    ----------
    frame : Airframe
        The airframe.
    sink_rate : float
        CG sink speed at the first gear contact asked of the JSBSim run. [m/s]
    speed : float, optional
        Approach true airspeed (default: the airframe's, times ``sqrt(mass / airframe mass)``). [m/s]
    mass : float, optional
        Gross mass (default: the airframe's landing mass). [kg]
    health : mapping of str to float, optional
        Damper health per strut name, ``a2`` relative to nominal, in ``FRACTION_RANGE`` (default 1.0). [-]
    stiffness : mapping of str to float, optional
        Spring stiffness per strut name relative to nominal (a low gas charge), in ``FRACTION_RANGE``. [-]
    noise : float
        Accelerometer noise RMS (0 for none). [m/s^2]
    seed : int
        Seed of the noise generator.
    duration : float
        Record length after each contact. [s]
    rate : float
        JSBSim and oleo-model rate. [Hz]
    run : TouchdownRun, optional
        A JSBSim run of this airframe already made (e.g. one per sink rate reused over many strut
        conditions): ``sink_rate``, ``speed``, ``mass`` and ``rate`` must be the ones it was run with.
    """
    health = dict(health or {})
    stiffness = dict(stiffness or {})
    check_landing(frame, sink_rate, noise, health, stiffness)
    gross = frame.mass if mass is None else float(mass)
    if run is None:
        run = _touchdown(frame, sink_rate=sink_rate, speed=speed, gross=gross, duration=duration, rate=rate)
    n_record = round(duration * run.fs)
    return _landing(frame, run, gross, health, stiffness, noise, seed, duration, n_record)


def _touchdown(
    frame: Airframe, *, sink_rate: float, speed: float | None, gross: float, duration: float, rate: float
) -> TouchdownRun:
    """The JSBSim run of one landing (see :func:`simulate_landing`)."""
    return run_touchdown(
        frame.jsbsim_model,
        sink_rate=sink_rate,
        # the same lift coefficient at another mass: speed scales with sqrt(mass)
        speed=frame.approach_speed * math.sqrt(gross / frame.mass) if speed is None else speed,
        mass=gross,
        main_contacts=frame.main_contacts,
        gear_contacts=[s.contact for s in frame.struts],
        aircraft_path=frame.jsbsim_root,
        duration=duration + LATE_CONTACT_MARGIN,
        rate=rate,
    )


#: One strut that touched, before its oleo simulation: definition, health, stiffness, record
#: start [s], contact sink rate [m/s], quarter-car, shock and the shock's samples [m/s^2].
_Pending = tuple[StrutDefinition, float, float, float, float, QuarterCar, GaussianPulse, FloatArray]


def _landing(
    frame: Airframe,
    run: TouchdownRun,
    gross: float,
    health: Mapping[str, float],
    stiffness: Mapping[str, float],
    noise: float,
    seed: int,
    duration: float,
    n_record: int,
) -> SimulatedLanding:
    """Every strut's oleo response and sensor records on a JSBSim run (see :func:`simulate_landing`)."""
    rng = np.random.default_rng(seed)
    struts: list[StrutLanding] = []
    pending = _shock_inputs(frame, run, gross, health, stiffness, duration, n_record, struts)

    if pending:
        batch = QuarterCar.stack([p[5] for p in pending])
        response = simulate(batch, np.stack([p[7] for p in pending]), run.fs)
    for i, pend in enumerate(pending):
        resp = StrutResponse(
            fs=response.fs,
            x0dd=response.x0dd[i],
            x1dd=response.x1dd[i],
            x2dd=response.x2dd[i],
            stroke=response.stroke[i],
            stroke_rate=response.stroke_rate[i],
            damper_force=response.damper_force[i],
        )
        struts.append(_strut_landing(frame, run, gross, noise, rng, pend, resp))
    order = {s.name: i for i, s in enumerate(frame.struts)}
    struts.sort(key=lambda s: order[s.name])
    return SimulatedLanding(
        airframe=frame,
        run=run,
        struts=tuple(struts),
        mass=gross,
        noise=float(noise),
        seed=int(seed),
        duration=float(duration),
        rigid_body=_rigid_body(run, struts),
    )


def _shock_inputs(
    frame: Airframe,
    run: TouchdownRun,
    gross: float,
    health: Mapping[str, float],
    stiffness: Mapping[str, float],
    duration: float,
    n_record: int,
    struts: list[StrutLanding],
) -> list[_Pending]:
    """Each touching strut's quarter-car and shock input; a strut without a full record goes to ``struts``."""
    pending: list[_Pending] = []
    for strut in frame.struts:
        contact = run.contacts.get(strut.contact)
        if contact is None:
            raise SimulationError(f"{frame.path}: JSBSim model {frame.jsbsim_model} has no contact {strut.contact!r}")
        h = float(health.get(strut.name, 1.0))
        kf = float(stiffness.get(strut.name, 1.0))
        t_contact = float(contact.first_contact_time)
        # the record may start before the release (the strut at rest, the shock not yet begun)
        start = round((t_contact - PRE_CONTACT) * run.fs) if math.isfinite(t_contact) else run.t.size
        if start + n_record > run.t.size:
            struts.append(
                StrutLanding(definition=strut, health=h, contact_time=math.nan, contact_sink_rate=math.nan, stiffness=kf)
            )
            continue
        v0 = float(contact.contact_sink_rate)
        rise = float(contact.force_rise_time)
        # no force peak within the run (a strut still loading at the end): the airframe's mid width
        sigma = max(rise / 3.0, 2.0 / run.fs) if math.isfinite(rise) else float(np.mean(frame.calibration_sigma))
        pulse = GaussianPulse(V0=v0, sigma=sigma, tc=(t_contact - start / run.fs) + 3.0 * sigma)
        x0dd = pulse.sample(run.fs, duration)
        car = frame.quarter_car(strut, mass=gross, health=h, stiffness=kf)
        pending.append((strut, h, kf, start / run.fs, v0, car, pulse, x0dd))
    return pending


def _strut_landing(
    frame: Airframe,
    run: TouchdownRun,
    gross: float,
    noise: float,
    rng: np.random.Generator,
    pend: _Pending,
    resp: StrutResponse,
) -> StrutLanding:
    """One touching strut's sensor records, damping index and truths from its oleo response ``resp``."""
    strut, h, kf, record_start, v0, car, pulse, _x0dd = pend
    max_stroke = float(np.max(resp.stroke))
    peak_velocity = float(np.max(np.abs(resp.stroke_rate)))
    fs_out = strut.gear_rate or frame.imu_rate  # no gear accelerometer declared: records at the IMU's rate
    gear = sensor_samples(resp.x1dd + STANDARD_GRAVITY, run.fs, fs_out)
    fus = sensor_samples(resp.x2dd + STANDARD_GRAVITY, run.fs, fs_out)
    if noise > 0:
        gear = gear + rng.normal(0.0, noise, gear.shape)
        fus = fus + rng.normal(0.0, noise, fus.shape)
    index = float(dsp.damping_index(resp.x1dd, resp.x2dd, run.fs, float(car.fc)))
    strut_force = car.spring_force(-resp.stroke) - resp.damper_force  # upward on the sprung mass
    return StrutLanding(
        definition=strut,
        health=h,
        contact_time=float(run.contacts[strut.contact].first_contact_time),
        contact_sink_rate=v0,
        record_start=record_start,
        shock=pulse,
        car=car,
        response=resp,
        fs=fs_out,
        gear=gear,
        fuselage=fus,
        damping_index=index,
        zeta2_true=float(damping.equivalent_zeta2(car.a2, car.alpha, peak_velocity, float(car.omega2), float(np.asarray(car.M)))),
        peak_force=float(np.max(strut_force)),
        max_stroke=max_stroke,
        stiffness=kf,
        peak_stroke_velocity=peak_velocity,
        bottomed=max_stroke > frame.travel(strut, gross),
        travel=frame.travel(strut, gross),
    )


def quarter_car_rates(run: TouchdownRun, rigid_body: FloatArray, struts: Sequence[StrutLanding]) -> tuple[FloatArray, FloatArray]:
    """The quarter-car world's roll and pitch rates [rad/s]: JSBSim's until the first record starts,
    then the rigid body's accelerations (:func:`_rigid_body`, [rad/s^2]) integrated."""
    _, qdot, pdot = rigid_body
    t = run.t
    first = _first_record(run, struts)
    p = np.array(run.p, dtype=float)
    q = np.array(run.q, dtype=float)
    p[first:] = p[first] + _cumulative_trapezoid(pdot[first:], t[first:])
    q[first:] = q[first] + _cumulative_trapezoid(qdot[first:], t[first:])
    return p, q


def _first_record(run: TouchdownRun, struts: Sequence[StrutLanding]) -> int:
    """The run's sample where the first touching strut's record starts. [-]"""
    return int(np.searchsorted(run.t, min((s.record_start for s in struts if s.touched), default=run.t[-1])))


def _cumulative_trapezoid(y: FloatArray, t: FloatArray) -> FloatArray:
    """``scipy.integrate.cumulative_trapezoid(y, t, initial=0)`` without importing it. [y's unit times s]"""
    out = np.zeros(y.shape)
    out[1:] = np.cumsum(np.diff(t) * (y[1:] + y[:-1]) / 2.0)
    return out


def _rigid_body(run: TouchdownRun, struts: list[StrutLanding]) -> FloatArray:
    """Heave ``a`` (up) [m/s^2], pitch ``q'`` (up) and roll ``p'`` (right wing down) [rad/s^2] that the
    struts' sprung accelerations imply, (3, N) on the run's grid. The point above strut i (body x_i,
    y_i, z_i) moves vertically by ``a + x_i q' - y_i p' + z_i (p^2 + q^2)`` (:mod:`gearmon.core.kinematics`);
    the linear part is fitted (exactly, for three legs) to the struts' ``x2''_i`` (zero before a
    record, held after it), the rates are its integrals (:func:`quarter_car_rates`). These quarter
    cars are no rigid body (the uav20 pitches at 1.8 rad/s; with a failed damper the centripetal ODE
    blows up), so the term comes off the heave at the struts' mean depth: the moved CG IMU reads
    strut i within ``(z_i - z_mean) (p^2 + q^2)`` (0.10 m/s^2 on the uav20's nose).
    """
    sprung = np.zeros((len(struts), run.t.size))
    for i, s in enumerate(struts):
        if s.response is None:
            continue
        start = round(s.record_start * run.fs)
        skip = max(0, -start)  # record samples before the release
        stop = min(start + s.response.x2dd.size, run.t.size)
        sprung[i, start + skip : stop] = s.response.x2dd[skip : stop - start]
        sprung[i, stop:] = s.response.x2dd[stop - start - 1]
    geometry = np.array([[1.0, s.definition.position[0], -s.definition.position[1]] for s in struts])
    solution, *_ = np.linalg.lstsq(geometry, sprung, rcond=None)
    p, q = quarter_car_rates(run, solution, struts)
    depth, *_ = np.linalg.lstsq(geometry, np.array([s.definition.position[2] for s in struts]), rcond=None)
    first = _first_record(run, struts)
    solution[0, first:] -= depth[0] * (p * p + q * q)[first:]  # before the records: the steady 1 g descent
    return np.asarray(solution)


def assess_landing(landing: SimulatedLanding, cache: MutableMapping[str, Calibration] | None = None) -> list[StrutAssessment]:
    """Assess every strut of a simulated landing from its sensor records, as ``gearmon analyze`` would.

    Parameters
    ----------
    landing : SimulatedLanding
        The landing.
    cache : mutable mapping, optional
        Calibration cache.
    """
    frame = landing.airframe
    out = []
    for s in landing.struts:
        if s.gear is None or s.fuselage is None:
            out.append(StrutAssessment(name=s.name, assessable=False, reason="no contact within the run"))
            continue
        nominal = frame.quarter_car(s.definition, mass=landing.mass)
        out.append(
            assess.assess_strut(
                s.name,
                s.gear,
                s.fuselage,
                s.fs,
                nominal,
                nominal_a2=s.definition.damper_a2,
                zeta1=frame.calibration_zeta1,
                sigmas=frame.calibration_sigma,
                travel=frame.travel(s.definition, landing.mass),
                cache=cache,
            )
        )
    return out


def to_dict(landing: SimulatedLanding, assessments: list[StrutAssessment]) -> dict[str, Any]:
    """The ``gearmon simulate --json`` object (keys documented in ``docs/simulate.md``)."""
    frame = landing.airframe
    struts = []
    for s, a in zip(landing.struts, assessments, strict=True):
        row = a.to_dict()
        row.update(
            {
                "contact_time": s.contact_time if s.touched else None,
                "contact_sink_rate": s.contact_sink_rate if s.touched else None,
                "peak_strut_force": s.peak_force if s.touched else None,
                "max_stroke": s.max_stroke if s.touched else None,
                "sprung_mass": frame.sprung_mass(s.definition, landing.mass),
                "zeta2_true": s.zeta2_true if s.touched else None,
                "stiffness_true": s.stiffness,
                "peak_stroke_velocity_true": s.peak_stroke_velocity if s.touched else None,
                "bottomed_true": s.bottomed if s.touched else None,
                "health_true": s.health,
                "damping_index_noise_free": s.damping_index if s.touched else None,
                "verdict": verdict(a, frame.service_health),
            }
        )
        struts.append(row)
    return {
        "aircraft": frame.name,
        "world": landing.world,
        "jsbsim_model": frame.jsbsim_model,
        "mass": landing.mass,
        "sink_rate": landing.sink_rate,
        "peak_load_factor": landing.peak_load_factor,
        "hard_landing": landing.hard_landing,
        "hard_landing_reasons": landing.hard_landing_reasons(),
        "thresholds": {
            "sink_rate": frame.sink_rate_limit,
            "load_factor": frame.load_factor_limit,
            "service_health": frame.service_health,
        },
        "noise": landing.noise,
        "seed": landing.seed,
        "duration": landing.duration,
        "struts": struts,
    }
