"""A landing in the coupled world: the record of :func:`gearmon.sim.coupled.run_coupled` as a
:class:`gearmon.sim.landing.SimulatedLanding`, with the sensors as the autopilot has them.

The world (``gearmon simulate --world coupled``) is one rigid airframe on gearmon's legs
(docs/simulate.md, "Two worlds"). From its record:

* **Legs.** Each strut's leg (:class:`gearmon.core.leg.Leg`) is built from the airframe file: its
  unsprung mass and tire, its gas spring compressed polytropically from the charge at full
  extension (or its linear spring from zero load), its damper ``health x a2`` with an optional
  rebound coefficient, optional seal friction as a fraction of the strut's static load, stops at
  full extension and at full stroke (the static compression plus the file's travel).
* **CG IMU.** The airframe's specific force at the IMU (the CG unless the airframe file's
  ``[sensors] imu_position`` says otherwise): ``F / m + w' x r + w x (w x r)`` with JSBSim's total non-gravitational force, its
  angular accelerations and rates, body axes; the gyros are JSBSim's body rates. Where the file
  names an accelerometer low-pass (``imu_lowpass``), a second-order Butterworth at the simulation
  rate, as the autopilot's. JSBSim reports the forces of a step after stepping; they are put back
  at the step's start.
* **Gear and fuselage accelerometers.** The unsprung mass's specific force ``(F_tire - F_strut) / m``
  and the airframe's, up, at the point above the strut.
* **Height and vertical speed** as the autopilot logs them: a third-order barometer/accelerometer
  complementary filter (``ESTIMATE_TIME_CONSTANT``), the barometer at ``BARO_RATE`` with
  ``BARO_NOISE`` when the landing has noise.
* **Faults on demand.** ``skew`` (a stream's clock late by the given time: the value at ``t - skew``
  is stamped ``t``) and ``gain`` (a scale error) per stream: ``imu``, ``gear`` (every gear
  accelerometer), ``fuselage`` (every fuselage accelerometer and the CG IMU) or a strut's name
  (its gear accelerometer).

Units: SI (m, m/s, m/s^2, N, kg, s, rad).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from gearmon.core import damping, dsp
from gearmon.core.arrays import FloatArray
from gearmon.core.assess_calibration import PRE_CONTACT
from gearmon.core.errors import GearmonError, ParameterError, SimulationError
from gearmon.core.leg import Leg
from gearmon.core.rules import LATE_CONTACT_MARGIN
from gearmon.core.units import FPS_TO_MPS, FT_TO_M, LBF_TO_N, STANDARD_GRAVITY
from gearmon.sim.airframe import Airframe, StrutDefinition
from gearmon.sim.coupled import COUPLED_PROPERTIES, LEG_COLUMNS, CoupledRaw, run_coupled
from gearmon.sim.landing import DEFAULT_RATE, SimulatedLanding, StrutLanding, check_landing, sensor_samples
from gearmon.sim.touchdown_run import (
    _H,
    _HSL,
    _LAT,
    _LIFT,
    _LON,
    _NZ,
    _P,
    _PHI,
    _PSI,
    _Q,
    _R,
    _THETA,
    _THR,
    _VD,
    _VG,
    _VT,
    ContactRun,
    TouchdownRun,
    _contact,
    _first_peak,
)

__all__ = [
    "BARO_NOISE",
    "BARO_RATE",
    "ESTIMATE_TIME_CONSTANT",
    "STREAM_GROUPS",
    "coupled_landing",
    "landing_from_raw",
    "legs_of",
    "vertical_estimate",
]

#: Time constant of the autopilot's height complementary filter (ArduPilot's inertial nav: a few s). [s]
ESTIMATE_TIME_CONSTANT = 2.0
#: Barometer sample rate and noise (1 sigma) of the height estimate. [Hz], [m]
BARO_RATE = 50.0
BARO_NOISE = 0.1
#: Stream names ``skew`` and ``gain`` accept besides a strut's name.
STREAM_GROUPS = ("imu", "gear", "fuselage")
#: Range of ``friction`` (fraction of the static load) and ``rebound`` (ratio). [-]
FRICTION_RANGE = (0.0, 0.5)
REBOUND_RANGE = (0.1, 10.0)


def legs_of(
    frame: Airframe,
    mass: float,
    health: Mapping[str, float],
    stiffness: Mapping[str, float],
    friction: float = 0.0,
    rebound: float = 1.0,
) -> list[Leg]:
    """The airframe's legs at landing mass ``mass`` [kg] (see the module notes); fractions [-]."""
    legs = []
    for s in frame.struts:
        sprung = frame.sprung_mass(s, mass)
        c1 = 2.0 * s.tire_damping_ratio * math.sqrt(s.tire_stiffness * s.unsprung_mass)
        leg = functools.partial(
            Leg,
            name=s.name,
            m=s.unsprung_mass,
            k1=s.tire_stiffness,
            c1=c1,
            a2=health.get(s.name, 1.0) * s.damper_a2,
            alpha=s.damper_alpha,
            stiffness=stiffness.get(s.name, 1.0),
            rebound=rebound,
            friction=friction * sprung * STANDARD_GRAVITY,
        )
        gas = frame.gas_spring(s, mass)
        if gas is not None and s.gas_precharge and s.gas_area and s.gas_volume and s.gas_exponent:
            stroke_max = gas.static_compression + frame.travel(s, mass)
            legs.append(
                leg(
                    stroke_max=stroke_max,
                    gas_force0=s.gas_precharge * s.gas_area,
                    gas_length0=s.gas_volume / s.gas_area,
                    gas_exponent=s.gas_exponent,
                )
            )
        else:
            k2 = float(s.strut_stiffness or math.nan)
            legs.append(leg(stroke_max=sprung * STANDARD_GRAVITY / k2 + frame.travel(s, mass), k2=k2))
    return legs


def vertical_estimate(
    t: FloatArray, height: FloatArray, accel_up: FloatArray, v0: float, noise: float, rng: np.random.Generator
) -> tuple[FloatArray, FloatArray]:
    """The autopilot's height [m] and climb rate [m/s] from a barometer and the vertical acceleration.

    Third-order complementary filter (gains ``3/T, 3/T^2, 1/T^3``, ``T = ESTIMATE_TIME_CONSTANT``),
    started converged on the steady approach (height ``height[0]``, climb ``v0`` [m/s]); the
    barometer is ``height`` sampled at ``BARO_RATE`` and held, with white noise of ``noise`` [m].
    ``t`` [s] is the uniform grid of ``height`` [m] and ``accel_up`` (kinematic, up) [m/s^2].
    """
    dt = float(t[1] - t[0])
    hold = max(1, round(1.0 / (BARO_RATE * dt)))
    baro = np.repeat(height[::hold], hold)[: t.size].copy()
    if noise > 0:
        baro += np.repeat(rng.normal(0.0, noise, math.ceil(t.size / hold)), hold)[: t.size]
    k1, k2, k3 = 3.0 / ESTIMATE_TIME_CONSTANT, 3.0 / ESTIMATE_TIME_CONSTANT**2, 1.0 / ESTIMATE_TIME_CONSTANT**3
    h_est, v_est, bias = float(height[0]), float(v0), 0.0
    hs, vs = np.empty(t.size), np.empty(t.size)
    for k, (b, a) in enumerate(zip(baro.tolist(), accel_up.tolist(), strict=True)):
        hs[k], vs[k] = h_est, v_est
        err = b - h_est
        bias += err * k3 * dt
        v_est += (a + bias + err * k2) * dt
        h_est += (v_est + err * k1) * dt
    return hs, vs


@dataclass(frozen=True)
class CoupledColumns:
    """The raw record as named SI arrays (the JSBSim-force columns put back one step)."""

    base: FloatArray
    props: dict[str, FloatArray]
    legs: FloatArray  # (n_legs, n_columns, N)


def coupled_columns(raw: CoupledRaw) -> CoupledColumns:
    d = np.frombuffer(raw.data, dtype=np.float64).reshape(-1, raw.width)
    nb, nl = raw.base_width, len(raw.legs)
    props = {name: d[:, nb + j].copy() for j, name in enumerate(COUPLED_PROPERTIES)}
    base = d[:, :nb].copy()
    legs = d[:, nb + len(COUPLED_PROPERTIES) :].reshape(-1, nl, len(LEG_COLUMNS)).transpose(1, 2, 0).copy()
    return CoupledColumns(base, props, legs)


def specific_force(cols: CoupledColumns, raw: CoupledRaw, r: tuple[float, float, float]) -> FloatArray:
    """The airframe's specific force at body point ``r`` [m], body axes (x fwd, y right, z down), (3, N):
    ``F / m + w' x r + w x (w x r)`` with JSBSim's non-gravitational force and its inertial angular
    rates and accelerations (the Earth's rotation included, as an accelerometer feels it). [m/s^2]"""
    p = cols.props
    f = np.stack([p[f"forces/fb{a}-total-lbs"] for a in "xyz"]) * LBF_TO_N / raw.mass
    w = np.stack([p[f"velocities/{a}i-rad_sec"] for a in "pqr"])
    wd = np.stack([p[f"accelerations/{a}idot-rad_sec2"] for a in "pqr"])
    rr = np.asarray(r, dtype=float)[:, None]
    return np.asarray(f + np.cross(wd, rr, axis=0) + np.cross(w, np.cross(w, rr, axis=0), axis=0))


def gear_reading(f_point: FloatArray, ydot: FloatArray, pitch: FloatArray, roll: FloatArray, fs: float) -> FloatArray:
    """The gear accelerometer's reading: specific force along the strut (body z, up), as a sensor fixed
    to the lower strut reads it. [m/s^2]

    The leg moves vertically under its attachment point, whose body specific force is ``f_point``
    (3, N) [m/s^2]; the leg's vertical specific force is its velocity ``ydot`` [m/s] differentiated
    (centred, so that its integral is the leg's velocity through the topped-out leg's snaps onto its
    attachment, :func:`gearmon.core.leg.advance`) plus g. Along the body z axis the two share the
    attachment's horizontal motion, and differ by the vertical stroke acceleration times
    ``cos(roll) cos(pitch)`` [rad]."""
    theta, phi = np.asarray(pitch), np.asarray(roll)
    up = np.stack([np.sin(theta), -np.sin(phi) * np.cos(theta), -np.cos(phi) * np.cos(theta)])
    vertical_point = np.sum(up * f_point, axis=0)
    vertical_leg = np.gradient(np.asarray(ydot), 1.0 / fs) + STANDARD_GRAVITY
    return np.asarray(-f_point[2] - (vertical_point - vertical_leg) * np.cos(phi) * np.cos(theta))


def _leg_contact(raw: CoupledRaw, cols: CoupledColumns, i: int, name: str) -> tuple[ContactRun, int]:
    legs = cols.legs[i]
    tire = legs[LEG_COLUMNS.index("tire_force")]
    hits = np.flatnonzero(tire > 0.0)
    k0 = int(hits[0]) if hits.size else -1
    rise = _first_peak(tire[k0:]) if k0 >= 0 else -1
    contact = ContactRun(
        name=name,
        position=tuple(float(c) for c in raw.positions[i]),  # type: ignore[arg-type]
        wow=tire > 0.0,
        force=tire,
        compression=legs[LEG_COLUMNS.index("stroke")],
        first_contact_time=k0 / raw.fs if k0 >= 0 else math.nan,
        contact_sink_rate=float(-legs[LEG_COLUMNS.index("v_a")][k0]) if k0 >= 0 else math.nan,
        force_rise_time=rise / raw.fs if rise >= 0 else math.nan,
    )
    return contact, k0


def _touchdown_run(raw: CoupledRaw, cols: CoupledColumns, frame: Airframe, mass: float) -> TouchdownRun:
    b = cols.base
    n = b.shape[0]
    contacts: dict[str, ContactRun] = {}
    first = n
    for i, strut in enumerate(frame.struts):
        contacts[strut.contact], k0 = _leg_contact(raw, cols, i, strut.contact)
        if k0 >= 0:
            first = min(first, k0)
    vd = b[:, _VD] * FPS_TO_MPS
    for i, name in enumerate(raw.contact_names):  # the structural contacts JSBSim kept
        contacts[name], _ = _contact(
            b, i, name, raw.contact_positions[i], raw.fs, b[:, _PHI], b[:, _THETA], b[:, _P], b[:, _Q], b[:, _R], vd
        )
    if first >= n:
        raise SimulationError(f"JSBSim model {raw.model!r}: no tire touched in the coupled run")
    return TouchdownRun(
        model=raw.model,
        fs=raw.fs,
        t=np.arange(n) / raw.fs,
        mass=mass,
        weight=mass * STANDARD_GRAVITY,
        cg_height=b[:, _H] * FT_TO_M,
        vertical_speed=vd,
        airspeed=b[:, _VT] * FPS_TO_MPS,
        groundspeed=b[:, _VG] * FPS_TO_MPS,
        roll=b[:, _PHI].copy(),
        pitch=b[:, _THETA].copy(),
        heading=b[:, _PSI].copy(),
        p=b[:, _P].copy(),
        q=b[:, _Q].copy(),
        r=b[:, _R].copy(),
        nz=b[:, _NZ].copy(),
        lift=b[:, _LIFT] * LBF_TO_N,
        latitude=b[:, _LAT].copy(),
        longitude=b[:, _LON].copy(),
        altitude_msl=b[:, _HSL] * FT_TO_M,
        throttle=b[:, _THR].copy(),
        contacts=contacts,
        touchdown_time=first / raw.fs,
        sink_rate=float(vd[first]),
    )


def _faulted(x: FloatArray, fs: float, skew: float, gain: float) -> FloatArray:
    """``x`` [any unit] on a ``fs`` [Hz] grid as a stream ``skew`` [s] late with gain ``gain`` [-] records it."""
    if skew:
        t = np.arange(x.shape[-1]) / fs
        x = np.interp(t - skew, t, x)
    return np.asarray(x * gain)


def _fault(table: Mapping[str, float], stream: str, strut: str | None, default: float) -> float:
    """The fault of ``stream`` (``imu``, ``gear`` or ``fuselage``) of ``strut``: the strut's own entry first."""
    if stream == "gear" and strut is not None and strut in table:
        return table[strut]
    if stream in table:
        return table[stream]
    if stream == "imu" and "fuselage" in table:
        return table["fuselage"]
    return default


def _check(frame: Airframe, tables: Mapping[str, Mapping[str, float]], friction: float, rebound: float) -> None:
    """The coupled world's own arguments: ``skew`` [s] and ``gain`` [-] per stream, ``friction``
    and ``rebound`` [-] (the health and stiffness fractions: :func:`gearmon.sim.landing.check_landing`)."""
    allowed = {s.name for s in frame.struts} | set(STREAM_GROUPS)
    for what, limit in (("skew", (-1.0, 1.0)), ("gain", (0.1, 10.0))):
        for name, value in tables[what].items():
            if name not in allowed:
                raise ParameterError(
                    f"{what}: {frame.name} has no stream or strut {name!r}; give one of {', '.join(sorted(allowed))}"
                )
            if not (math.isfinite(value) and limit[0] <= value <= limit[1]):
                unit = " s" if what == "skew" else ""
                raise ParameterError(f"{what} of {name} must be in [{limit[0]:g}, {limit[1]:g}]{unit}, got {value!r}")
    if not FRICTION_RANGE[0] <= friction <= FRICTION_RANGE[1]:
        raise ParameterError(f"friction must be a fraction of the static load in {list(FRICTION_RANGE)}, got {friction!r}")
    if not REBOUND_RANGE[0] <= rebound <= REBOUND_RANGE[1]:
        raise ParameterError(f"rebound must be a ratio in {list(REBOUND_RANGE)}, got {rebound!r}")


def coupled_landing(
    frame: Airframe,
    *,
    sink_rate: float,
    speed: float | None = None,
    mass: float | None = None,
    health: Mapping[str, float] | None = None,
    stiffness: Mapping[str, float] | None = None,
    noise: float = 0.0,
    seed: int = 0,
    duration: float = 15.0,
    rate: float = DEFAULT_RATE,
    friction: float = 0.0,
    rebound: float = 1.0,
    skew: Mapping[str, float] | None = None,
    gain: Mapping[str, float] | None = None,
) -> SimulatedLanding:
    """One landing of ``frame`` in the coupled world (see the module notes).

    Parameters
    ----------
    frame : Airframe
        The airframe.
    sink_rate : float
        CG sink speed at the first tire contact. [m/s]
    speed : float, optional
        Approach true airspeed (default: the airframe's, times ``sqrt(mass / airframe mass)``). [m/s]
    mass : float, optional
        Landing mass, unsprung masses included (default: the airframe file's). [kg]
    health, stiffness : mapping of str to float, optional
        Per strut: damper coefficient and spring force relative to nominal, in ``FRACTION_RANGE``. [-]
    noise : float
        Accelerometer noise RMS (0: none; also switches the barometer's noise on). [m/s^2]
    seed : int
        Seed of the noise generators. [-]
    duration : float
        Record length after each strut's contact. [s]
    rate : float
        JSBSim and coupling rate. [Hz]
    friction : float
        Seal friction of every strut, a fraction of its static load, in [0, 0.5]. [-]
    rebound : float
        Every damper's coefficient in extension relative to compression, in [0.1, 10]. [-]
    skew, gain : mapping of str to float, optional
        Per stream (``imu``, ``gear``, ``fuselage`` or a strut's name): clock late by [s], scale [-].
    """
    tables = {
        "health": dict(health or {}),
        "stiffness": dict(stiffness or {}),
        "skew": dict(skew or {}),
        "gain": dict(gain or {}),
    }
    check_landing(frame, sink_rate, noise, tables["health"], tables["stiffness"])
    _check(frame, tables, friction, rebound)
    gross = frame.mass if mass is None else float(mass)
    legs = legs_of(frame, gross, tables["health"], tables["stiffness"], friction, rebound)
    raw = run_coupled(
        frame.jsbsim_model,
        legs=legs,
        strut_contacts=[s.contact for s in frame.struts],
        main_contacts=frame.main_contacts,
        sink_rate=sink_rate,
        mass=gross,
        speed=frame.approach_speed * math.sqrt(gross / frame.mass) if speed is None else speed,
        aircraft_path=frame.jsbsim_root,
        duration=duration,
        rate=rate,
        late_margin=LATE_CONTACT_MARGIN,
    )
    return landing_from_raw(frame, raw, gross, tables, noise, seed, duration)


def landing_from_raw(
    frame: Airframe,
    raw: CoupledRaw,
    gross: float,
    tables: Mapping[str, Mapping[str, float]],
    noise: float,
    seed: int,
    duration: float,
) -> SimulatedLanding:
    """The landing of a coupled record (see :func:`coupled_landing`): ``tables`` holds the
    ``health``, ``stiffness``, ``skew`` [s] and ``gain`` mappings (the last two may differ from the
    run's: the sensors are built here, so one run serves several sensor faults); ``gross`` [kg],
    ``noise`` [m/s^2] and ``duration`` [s] as for :func:`coupled_landing`."""
    cols = coupled_columns(raw)
    run = _touchdown_run(raw, cols, frame, gross)
    rng = np.random.default_rng(seed)
    skew, gain = tables["skew"], tables["gain"]
    struts = [_strut(frame, raw, cols, run, i, s, tables, noise, rng, duration, gross) for i, s in enumerate(frame.struts)]
    f_imu = specific_force(cols, raw, frame.imu_position)
    imu = {"xacc": f_imu[0], "yacc": f_imu[1], "zacc": f_imu[2]}
    if frame.imu_lowpass is not None:  # the autopilot's accelerometer filter, started at rest on the approach
        sos = dsp.butter_sos(2, frame.imu_lowpass, "lowpass", raw.fs)
        zi = dsp.sosfilt_zi(sos)
        imu = {k: dsp.sosfilt(sos, v, zi=zi * v[0]) for k, v in imu.items()}
    imu_skew, imu_gain = _fault(skew, "imu", None, 0.0), _fault(gain, "imu", None, 1.0)
    imu = {k: _faulted(v, raw.fs, imu_skew, imu_gain) for k, v in imu.items()}
    # the gyros: inertial rates (the Earth's 7.3e-5 rad/s included), on the IMU's clock
    for key, rate in (("xgyro", "pi"), ("ygyro", "qi"), ("zgyro", "ri")):
        imu[key] = _faulted(cols.props[f"velocities/{rate}-rad_sec"], raw.fs, imu_skew, 1.0)
    # the autopilot's height: the IMU's vertical kinematic acceleration and a barometer
    phi, theta = run.roll, run.pitch
    f_down = -np.sin(theta) * f_imu[0] + np.sin(phi) * np.cos(theta) * f_imu[1] + np.cos(phi) * np.cos(theta) * f_imu[2]
    h_est, climb = vertical_estimate(
        run.t,
        run.cg_height,
        -f_down - STANDARD_GRAVITY,
        -float(run.vertical_speed[0]),
        BARO_NOISE if noise > 0 else 0.0,
        np.random.default_rng(seed + 2),
    )
    g = STANDARD_GRAVITY
    rigid = np.stack([(run.nz - 1.0) * g, cols.props["accelerations/qdot-rad_sec2"], cols.props["accelerations/pdot-rad_sec2"]])
    return SimulatedLanding(
        airframe=frame,
        run=run,
        struts=tuple(struts),
        mass=gross,
        noise=float(noise),
        seed=int(seed),
        duration=float(duration),
        rigid_body=rigid,
        world="coupled",
        imu=imu,
        estimate={"height": h_est, "vertical_speed": -climb},
        imu_gain=imu_gain,
    )


def _index(gear: FloatArray, fuselage: FloatArray, fs: float, fc: float) -> float:
    """The paper's index of the noise-free records (eq. 16) [-]; NaN for a record too short for it."""
    try:
        return float(dsp.damping_index(gear, fuselage, fs, fc))
    except GearmonError:
        return math.nan


def _strut(
    frame: Airframe,
    raw: CoupledRaw,
    cols: CoupledColumns,
    run: TouchdownRun,
    i: int,
    strut: StrutDefinition,
    tables: Mapping[str, Mapping[str, float]],
    noise: float,
    rng: np.random.Generator,
    duration: float,
    gross: float,
) -> StrutLanding:
    """Strut ``i``'s records and truths in the coupled record."""
    h = float(tables["health"].get(strut.name, 1.0))
    kf = float(tables["stiffness"].get(strut.name, 1.0))
    contact = run.contacts[strut.contact]
    n_record = round(duration * raw.fs)
    t_contact = contact.first_contact_time
    start = round((t_contact - PRE_CONTACT) * raw.fs) if math.isfinite(t_contact) else run.t.size
    if start + n_record > run.t.size:
        return StrutLanding(definition=strut, health=h, contact_time=math.nan, contact_sink_rate=math.nan, stiffness=kf)
    legs = cols.legs[i]
    col = LEG_COLUMNS.index
    window = slice(max(start, 0), start + n_record)
    pad = max(0, -start)  # a record starting before the release: the released state held

    def record(x: FloatArray) -> FloatArray:
        return np.concatenate([np.full(pad, x[0]), x[window]])

    x, y, z = (float(c) for c in raw.positions[i])
    f_point = specific_force(cols, raw, (x, y, z))
    fus_true = -f_point[2]
    gear_true = gear_reading(f_point, legs[col("ydot")], run.pitch, run.roll, raw.fs)
    fs_out = strut.gear_rate or frame.imu_rate
    skew, gain = tables["skew"], tables["gain"]
    gains = (_fault(gain, "gear", strut.name, 1.0), _fault(gain, "fuselage", None, 1.0))
    gear = sensor_samples(record(_faulted(gear_true, raw.fs, _fault(skew, "gear", strut.name, 0.0), gains[0])), raw.fs, fs_out)
    fus = sensor_samples(record(_faulted(fus_true, raw.fs, _fault(skew, "fuselage", None, 0.0), gains[1])), raw.fs, fs_out)
    if noise > 0:
        gear = gear + rng.normal(0.0, noise, gear.shape)
        fus = fus + rng.normal(0.0, noise, fus.shape)
    car = frame.quarter_car(strut, mass=gross, health=h, stiffness=kf)
    stroke, rate = record(legs[col("stroke")]), record(legs[col("stroke_rate")])
    peak_velocity = float(np.max(np.abs(rate)))
    leg = raw.legs[i]
    return StrutLanding(
        definition=strut,
        health=h,
        contact_time=float(t_contact),
        contact_sink_rate=float(contact.contact_sink_rate),
        record_start=start / raw.fs,
        car=car,
        fs=fs_out,
        gear=gear,
        fuselage=fus,
        damping_index=_index(record(gear_true) - STANDARD_GRAVITY, record(fus_true) - STANDARD_GRAVITY, raw.fs, float(car.fc)),
        zeta2_true=float(damping.equivalent_zeta2(car.a2, car.alpha, peak_velocity, float(car.omega2), float(np.asarray(car.M)))),
        peak_force=float(np.max(legs[col("strut_force")])),
        max_stroke=float(np.max(stroke)),
        stiffness=kf,
        peak_stroke_velocity=peak_velocity,
        bottomed=bool(np.max(stroke) > leg.stroke_max),
        travel=frame.travel(strut, gross),
        gains=gains,
    )
