"""The coupled world (issue 23): JSBSim flies the airframe on gearmon's legs; physics with no estimator.

Every shipped airframe with a JSBSim model at sink rates 1 and 3 m/s, each landing flown once at
the default coupling rate (1 kHz) and again at twice it from the same release. Every truth here
is computed in the test from the record (Newton's second law, the energy of the bodies, the
statics of a rigid body on three legs, JSBSim's own ``a-pilot`` specific force), never through
the code under test's own bookkeeping of the same quantity. Acceptance points 1-3.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, replace
from pathlib import Path

import jsbsim
import numpy as np
import pytest

from gearmon.core.leg import Leg
from gearmon.core.units import FPS_TO_MPS, FT_TO_M, IN_TO_M, LBF_TO_N, STANDARD_GRAVITY
from gearmon.sim.airframe import Airframe, load_airframe
from gearmon.sim.coupled import LEG_COLUMNS, CoupledRaw, run_coupled
from gearmon.sim.coupled_landing import CoupledColumns, coupled_columns, landing_from_raw, legs_of, specific_force
from gearmon.sim.coupled_stand import stand_coupled
from gearmon.sim.landing import sensor_samples
from gearmon.sim.touchdown_run import _H, _P, _PHI, _PSI, _Q, _R, _THETA, _VD

AIRFRAMES = ("737", "pa28", "uav20")
SINK_RATES = (1.0, 3.0)
#: Record after the first contact: the impacts and the window of the balances below. [s]
RECORD = 2.0
#: The balances' window: from 50 ms before the first contact to 1.5 s after it. [s]
BEFORE, AFTER = 0.05, 1.5
G = STANDARD_GRAVITY  # JSBSim's gravity less the Earth's rotation at the runway's 45 deg N [m/s^2]


@dataclass(frozen=True)
class Flown:
    frame: Airframe
    sink: float
    raw: CoupledRaw
    cols: CoupledColumns
    raw2: CoupledRaw  # the same release at twice the rate
    cols2: CoupledColumns


def _fly(
    frame: Airframe,
    sink: float,
    rate: float = 1000.0,
    release: float | None = None,
    *,
    legs: list[Leg] | None = None,
    mass: float | None = None,
    duration: float = RECORD,
) -> CoupledRaw:
    """One coupled landing (the airframe file's legs unless given), ``duration`` after the first contact."""
    mass = frame.mass if mass is None else mass
    return run_coupled(
        frame.jsbsim_model, legs=legs if legs is not None else legs_of(frame, mass, {}, {}),
        strut_contacts=[s.contact for s in frame.struts], main_contacts=frame.main_contacts, sink_rate=sink, mass=mass,
        speed=frame.approach_speed, aircraft_path=frame.jsbsim_root, duration=duration, rate=rate, release_sink=release,
    )  # fmt: skip


@pytest.fixture(scope="module", params=[(a, s) for a in AIRFRAMES for s in SINK_RATES], ids=lambda p: f"{p[0]}-{p[1]:g}")
def flown(request: pytest.FixtureRequest) -> Flown:
    aircraft, sink = request.param
    frame = load_airframe(aircraft)
    raw = _fly(frame, sink, 1000.0)
    raw2 = _fly(frame, sink, 2000.0, release=raw.release_sink)
    return Flown(frame, sink, raw, coupled_columns(raw), raw2, coupled_columns(raw2))


def _rotation(cols: CoupledColumns) -> np.ndarray:
    """Body -> NED per sample, (3, 3, N), from the recorded Euler angles."""
    b = cols.base
    phi, th, psi = b[:, _PHI], b[:, _THETA], b[:, _PSI]
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th), np.cos(psi), np.sin(psi)
    return np.array([[ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
                     [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
                     [-st, sf * ct, cf * ct]])  # fmt: skip


def _aero_ned(cols: CoupledColumns) -> np.ndarray:
    """Aerodynamic plus propulsive force, NED, (3, N). [N]"""
    p = cols.props
    body = np.stack([p[f"forces/fb{a}-aero-lbs"] + p[f"forces/fb{a}-prop-lbs"] for a in "xyz"]) * LBF_TO_N
    return np.einsum("ijn,jn->in", _rotation(cols), body)


def _window(raw: CoupledRaw) -> tuple[int, int]:
    n = len(raw.data) // raw.width
    return max(raw.touchdown_index - round(BEFORE * raw.fs), 0), min(raw.touchdown_index + round(AFTER * raw.fs), n - 1)


def _leg(cols: CoupledColumns, i: int, name: str) -> np.ndarray:
    return cols.legs[i, LEG_COLUMNS.index(name)]


def test_vertical_momentum_balance(flown: Flown) -> None:
    """The airframe's vertical momentum change equals the impulse of the legs' strut forces (as
    gearmon's legs computed them) plus JSBSim's aerodynamic and propulsive forces minus its weight,
    within 1 % (acceptance 1). A row holds the forces of the step that starts there."""
    raw, cols = flown.raw, flown.cols
    a, z = _window(raw)
    dt = 1.0 / raw.fs
    vd = cols.base[:, _VD] * FPS_TO_MPS
    struts = cols.legs[:, LEG_COLUMNS.index("strut_force"), :].sum(axis=0)
    down = raw.mass * G - struts + _aero_ned(cols)[2]
    change = raw.mass * (vd[z] - vd[a])
    impulse = float(np.sum(down[a:z]) * dt)
    assert abs(change - impulse) <= 0.01 * abs(change), (change, impulse)
    # the struts carried the landing: their impulse is most of the change, not a rounding term
    assert float(np.sum(struts[a:z]) * dt) > 0.5 * abs(change)


def test_energy_balance(flown: Flown) -> None:
    """The energy of airframe and legs changes by the work of the aerodynamic, propulsive and
    rolling-resistance forces less what dampers, tires and stops dissipate, within 2 % of the
    energy the gear dissipates (acceptance 1). Taken in the frame moving with the touchdown's
    horizontal velocity (a Galilean frame: the balance holds there, and the airframe's large
    horizontal kinetic energy drops out). Each body's energy is computed here from its state."""
    raw, cols = flown.raw, flown.cols
    a, z = _window(raw)
    dt = 1.0 / raw.fs
    b, p = cols.base, cols.props
    vn, ve = p["velocities/v-north-fps"] * FPS_TO_MPS, p["velocities/v-east-fps"] * FPS_TO_MPS
    vd = b[:, _VD] * FPS_TO_MPS
    k0 = raw.touchdown_index
    vel = np.stack([vn - vn[k0], ve - ve[k0], vd])
    w = np.stack([b[:, _P], b[:, _Q], b[:, _R]])
    energy = (
        0.5 * raw.mass * (vel**2).sum(0) + 0.5 * np.einsum("in,ij,jn->n", w, raw.inertia, w) + raw.mass * G * b[:, _H] * FT_TO_M
    )
    dissipated = np.zeros(vd.size)
    for i, leg in enumerate(raw.legs):
        y, ydot, s = _leg(cols, i, "y"), _leg(cols, i, "ydot"), _leg(cols, i, "stroke")
        # the spring's energy by quadrature of its force law, the tire's and the stop's as linear springs
        grid = np.linspace(-0.05, leg.stroke_max + 0.05, 4001)
        force = np.array([leg.spring(v) for v in grid])
        stored = np.interp(s, grid, np.concatenate([[0.0], np.cumsum(0.5 * (force[1:] + force[:-1]) * np.diff(grid))]))
        stored -= np.interp(0.0, grid, np.concatenate([[0.0], np.cumsum(0.5 * (force[1:] + force[:-1]) * np.diff(grid))]))
        over = np.where(s < 0, -s, np.maximum(s - leg.stroke_max, 0.0))
        energy += (
            0.5 * leg.m * ydot**2 + leg.m * G * y + stored + 0.5 * leg.k1 * np.minimum(y, 0.0) ** 2 + 0.5 * leg.k_stop * over**2
        )
        dissipated += sum(_leg(cols, i, k) for k in ("damper_work", "friction_work", "tire_work", "stop_work"))
    moments = np.stack([p[f"moments/{m}-aero-lbsft"] + p[f"moments/{m}-prop-lbsft"] for m in "lmn"]) * LBF_TO_N * FT_TO_M
    mid_v, mid_w = 0.5 * (vel[:, :-1] + vel[:, 1:]), 0.5 * (w[:, :-1] + w[:, 1:])
    power = (_aero_ned(cols)[:, :-1] * mid_v).sum(0) + (moments[:, :-1] * mid_w).sum(0)
    for i in range(len(raw.legs)):  # rolling resistance, backward along the runway (north) at the wheel
        power -= _leg(cols, i, "roll_force")[:-1] * (_leg(cols, i, "v_north")[:-1] - vn[k0])
    work = float(np.sum(power[a:z]) * dt)
    lost = float(dissipated[z] - dissipated[a])
    residual = (energy[z] - energy[a]) - work + lost
    assert lost > 0.0
    assert abs(residual) <= 0.02 * lost, (energy[z] - energy[a], work, lost, residual)


def _peaks(raw: CoupledRaw, cols: CoupledColumns) -> tuple[list[float], float]:
    """Each touching strut's peak force in the second after its own first contact [N], and the peak
    CG load factor in the second after touchdown [g]."""
    force = cols.legs[:, LEG_COLUMNS.index("strut_force"), :]
    tire = cols.legs[:, LEG_COLUMNS.index("tire_force"), :]
    peaks = []
    for i in range(force.shape[0]):
        hits = np.flatnonzero(tire[i] > 0)
        if hits.size:
            peaks.append(float(force[i, hits[0] : hits[0] + round(raw.fs)].max()))
    k0 = raw.touchdown_index
    return peaks, float(cols.base[k0 : k0 + round(raw.fs), 10].max())


def test_halving_the_coupling_step(flown: Flown) -> None:
    """The same release flown at 2 kHz moves every touching strut's peak force and the peak CG load
    factor of the touchdown by less than 0.1 % (acceptance 1: the coupling has converged)."""
    f1, n1 = _peaks(flown.raw, flown.cols)
    f2, n2 = _peaks(flown.raw2, flown.cols2)
    assert len(f1) == len(f2) >= 2
    for a, b in zip(f1, f2, strict=True):
        assert abs(b / a - 1.0) < 1e-3, (f1, f2)
    assert abs(n2 / n1 - 1.0) < 1e-3, (n1, n2)


@pytest.mark.parametrize("aircraft", AIRFRAMES)
def test_standing_struts_carry_the_statically_determinate_shares(aircraft: str) -> None:
    """At rest on the runway (zero airspeed, engines off) each strut carries the share of the
    airframe's weight that the statics of a rigid body on three legs gives from the legs' horizontal
    positions at the attitude it settled at, within 1 % (acceptance 1)."""
    frame = load_airframe(aircraft)
    legs = legs_of(frame, frame.mass, {}, {})
    raw = stand_coupled(frame.jsbsim_model, legs=legs, strut_contacts=[s.contact for s in frame.struts], mass=frame.mass,
                        aircraft_path=frame.jsbsim_root, duration=STAND[aircraft])  # fmt: skip
    cols = coupled_columns(raw)
    force = cols.legs[:, LEG_COLUMNS.index("strut_force"), -round(0.5 * raw.fs) :].mean(axis=1)
    horizontal = _rotation(cols)[:, :, -1] @ raw.positions.T  # north, east, down of each leg from the CG
    shares = np.linalg.solve(np.vstack([np.ones(len(legs)), horizontal[0], horizontal[1]]), [raw.mass * G, 0.0, 0.0])
    np.testing.assert_allclose(force, shares, rtol=0.01)


#: How long each airframe is left to settle: its slowest rigid-body mode on the legs (the 737's
#: pitch on its nose strut, about 0.3 Hz and lightly damped) decays to well under 1 %. [s]
STAND = {"737": 15.0, "pa28": 6.0, "uav20": 6.0}


def _eyepoint(model_file: Path) -> tuple[float, float, float]:
    """The model's EYEPOINT, JSBSim's structural frame. [m]"""
    for loc in ET.parse(model_file).getroot().iter("location"):
        if (loc.get("name") or "").upper() == "EYEPOINT":
            assert (loc.get("unit") or "IN").upper() == "IN"
            return tuple(float(loc.findtext(a) or 0.0) * IN_TO_M for a in "xyz")  # type: ignore[return-value]
    raise AssertionError(f"{model_file} has no EYEPOINT")


def test_imu_is_jsbsims_specific_force_at_its_location(tmp_path: Path) -> None:
    """The CG IMU is JSBSim's own specific force at the IMU (its ``a-pilot`` at the EYEPOINT,
    computed by JSBSim) within 1e-6 of a 16 g full scale plus the difference JSBSim's definition of
    a-pilot carries, and the written log holds it within 1e-6 of full scale, noise off
    (acceptance 2): the IMU placed at the 737's EYEPOINT, 13 m ahead of the CG, so the lever arm counts."""
    from gearmon.sim.synthetic import BOOT_LEAD, flight_record
    from gearmon.telemetry.writer import write_tlog

    frame = load_airframe("737")
    model = Path(jsbsim.get_default_root_dir()) / "aircraft" / "737" / "737.xml"
    raw = _fly(frame, 2.0, duration=1.0)
    eye = np.subtract(_eyepoint(model), raw.cg_structure)
    at_eye = (-eye[0], eye[1], -eye[2])  # structural (x aft, z up) -> body (x forward, z down)
    frame = replace(frame, imu_position=at_eye)
    landing = landing_from_raw(frame, raw, frame.mass, {"health": {}, "stiffness": {}, "skew": {}, "gain": {}}, 0.0, 0, 1.0)
    cols = coupled_columns(raw)
    # JSBSim computes a-pilot in its auxiliary model, which runs after stepping the state but before
    # the step's forces: a row reports the forces and angular acceleration of the row before it,
    # with the rates of its own row. The second row's rates in the centripetal term are a
    # difference JSBSim's own definition carries, bounded by |dw| (|w0| + |w1|) |r|.
    pilot = np.stack([cols.props[f"accelerations/a-pilot-{a}-ft_sec2"] for a in "xyz"]) * FT_TO_M
    w = np.stack([cols.props[f"velocities/{a}i-rad_sec"] for a in "pqr"])
    dw = np.linalg.norm(np.diff(w, axis=1), axis=0)
    mixing = dw * (np.linalg.norm(w[:, 1:], axis=0) + np.linalg.norm(w[:, :-1], axis=0)) * float(np.linalg.norm(at_eye))
    full_scale = 16.0 * G
    mine = specific_force(cols, raw, at_eye)
    # gearmon's lever-arm transfer of JSBSim's forces and rates against JSBSim's own, every sample
    gap = np.abs(mine[:, :-1] - pilot[:, 1:]).max(axis=0)
    assert np.all(gap <= 1e-6 * full_scale + mixing), float(np.max(gap - mixing))
    # before the touchdown the rates hardly change and the two agree to rounding
    assert gap[: raw.touchdown_index - 1].max() <= 1e-9 * full_scale

    # the written log, decoded by pymavlink: HIGHRES_IMU is float32 (a relative 6e-8 of 16 g)
    from pymavlink import mavutil

    path = tmp_path / "imu.tlog"
    write_tlog(path, flight_record(landing))
    log = mavutil.mavlink_connection(str(path))
    rows = []
    while (msg := log.recv_match(type="HIGHRES_IMU")) is not None:
        rows.append((msg.time_usec * 1e-6 - BOOT_LEAD, msg.xacc, msg.yacc, msg.zacc))
    written = np.array([r for r in rows if r[0] >= -1e-9])
    expected = np.stack([sensor_samples(mine[j], raw.fs, frame.imu_rate) for j in range(3)])
    n = min(written.shape[0], expected.shape[1])
    assert n >= 0.9 * frame.imu_rate * 1.0
    np.testing.assert_allclose(written[:n, 0], np.arange(n) / frame.imu_rate, atol=1e-6)
    assert np.abs(written[:n, 1:].T - expected[:, :n]).max() <= 1e-6 * full_scale


def test_gear_accelerometer_is_the_unsprung_masss_specific_force(flown: Flown) -> None:
    """Each gear accelerometer reads its unsprung mass's specific force: by Newton's law the mass's
    recorded velocity changes over each step by the trapezoid of ``a - g`` at its ends; the
    differences, summed over the window, stay under 2 % of the velocity's total variation
    (measured 0.1-1.1 %): each sample is the force at the end of the step before it, and JSBSim's
    next state corrects the attachment's predicted velocity by about 1e-4 m/s, which a damper as
    stiff as the pa28 nose's turns into a few 0.01 m/s^2 on an 8 kg wheel. Steps where the leg hangs rigidly topped
    out are left out: there its velocity is the attachment's, re-read from JSBSim at every step; so
    are the steps in which a strut meets its stop, a sub-millisecond spike."""
    raw, cols = flown.raw, flown.cols
    a, z = _window(raw)
    dt = 1.0 / raw.fs
    checked = 0
    for i in range(len(raw.legs)):
        ydot = _leg(cols, i, "ydot")[a:z]
        accel = _leg(cols, i, "acceleration")[a:z] - G
        stroke = _leg(cols, i, "stroke")[a:z]
        on_stop = (stroke < 1e-3) | (stroke > raw.legs[i].stroke_max - 1e-3)
        integrated = (_leg(cols, i, "hanging")[a:z] == 0.0)[:-1]
        if not integrated.any():  # hung topped out through the window (the 737's nose touches later)
            continue
        # a strut reaching its stop (topping out on the rebound) takes a spike shorter than a step,
        # which no 1 kHz sample resolves: those steps are left out too
        integrated &= ~(on_stop[:-1] | on_stop[1:])
        step_error = np.diff(ydot) - 0.5 * (accel[1:] + accel[:-1]) * dt
        variation = np.abs(np.diff(ydot))[integrated].sum()
        assert np.ptp(ydot) > 0.1 * flown.sink and integrated.sum() > 0.1 * raw.fs
        assert np.abs(step_error[integrated]).sum() <= 0.02 * variation
        checked += 1
    assert checked >= 2


def test_the_nose_comes_down_by_the_airframes_own_rotation() -> None:
    """On the 737 and the uav20 the mains touch first and the nose touches later, as the airframe
    pitches down about them (acceptance 2): its contact time and sink come out of the run."""
    for aircraft in ("737", "uav20"):
        frame = load_airframe(aircraft)
        raw = _fly(frame, 2.0, duration=NOSE_WAIT[aircraft])
        cols = coupled_columns(raw)
        tire = cols.legs[:, LEG_COLUMNS.index("tire_force"), :]
        first = {s.name: int(np.flatnonzero(tire[i] > 0)[0]) for i, s in enumerate(frame.struts)}
        nose, mains = first["nose"], max(first["left_main"], first["right_main"])
        assert nose > mains, first
        # the airframe has pitched down about its mains since they touched, and is still rotating so
        assert cols.base[nose, _THETA] < cols.base[mains, _THETA] and cols.base[nose, _Q] < 0.0, first
        sink = -_leg(cols, 0, "v_a")[nose]
        assert 0.0 < sink < flown_sink(raw), sink


NOSE_WAIT = {"737": 9.0, "uav20": 3.0}


def flown_sink(raw: CoupledRaw) -> float:
    return float(np.frombuffer(raw.data).reshape(-1, raw.width)[raw.touchdown_index, _VD] * FPS_TO_MPS)


def test_mass_skew_gain_friction_and_rebound_do_what_they_say() -> None:
    """``mass``: JSBSim's airframe plus the legs' unsprung masses is the landing mass asked.
    ``skew``: the stream's samples are the unskewed stream's one sample (5 ms at 200 Hz) later.
    ``gain``: the fuselage stream is 1.5 times the unfaulted one. ``friction``: the seal friction's
    dissipation is the friction force times the stroke's path length. ``rebound``: the damper's
    dissipation is a2 |v|^(alpha+1) in compression and rebound x that in extension, integrated here
    from the recorded stroke rate (acceptance 3)."""
    frame = load_airframe("pa28")
    mass = 0.9 * frame.mass
    legs = legs_of(frame, mass, {}, {}, 0.05, 0.5)
    raw = _fly(frame, 2.0, legs=legs, mass=mass)
    assert raw.mass + sum(leg.m for leg in legs) == pytest.approx(mass, rel=1e-6)
    tables = {"health": {}, "stiffness": {}, "skew": {}, "gain": {}}
    plain = landing_from_raw(frame, raw, mass, tables, 0.0, 0, 1.0)
    faulted = landing_from_raw(frame, raw, mass, tables | {"skew": {"gear": 0.005}, "gain": {"fuselage": 1.5}}, 0.0, 0, 1.0)
    for p, f in zip(plain.struts, faulted.struts, strict=True):
        if p.gear is None or f.gear is None or p.fuselage is None or f.fuselage is None:
            continue
        assert p.fs == 200.0
        # away from the record's ends, where the anti-alias filter (sensor_samples) sees its edges
        np.testing.assert_allclose(f.gear[20:-20], p.gear[19:-21], atol=1e-9 * G)
        np.testing.assert_allclose(f.fuselage, 1.5 * p.fuselage, rtol=1e-12)
    cols = coupled_columns(raw)
    dt = 1.0 / raw.fs
    for i, leg in enumerate(legs):
        rate = _leg(cols, i, "stroke_rate")
        stroke = _leg(cols, i, "stroke")
        path = float(np.abs(np.diff(stroke)).sum())
        assert leg.friction == pytest.approx(0.05 * frame.sprung_mass(frame.struts[i], mass) * G)
        # tanh(v / 1 cm/s) is the Coulomb force except within a few cm/s of a reversal: 3 %
        assert _leg(cols, i, "friction_work")[-1] == pytest.approx(leg.friction * path, rel=0.03)
        coeff = np.where(rate >= 0, leg.a2, 0.5 * leg.a2)
        damper = float(np.sum((coeff * np.abs(rate) ** (leg.alpha + 1.0))[:-1]) * dt)
        assert _leg(cols, i, "damper_work")[-1] == pytest.approx(damper, rel=0.02)
        # and extension is damped half as much: rebound strokes exist in the record
        assert np.any(rate < -0.05)


def test_the_logs_sink_rate_is_within_5_percent_of_jsbsims(flown: Flown, tmp_path: Path) -> None:
    """The sink rate ``gearmon analyze`` reads from the written log (the autopilot's height estimate,
    its barometer noisy) is within 5 % of JSBSim's CG sink at the first contact, every airframe at 1
    and 3 m/s (acceptance 3). The first landing the log shows: a coupled airframe may bounce."""
    from gearmon.pipeline.analyze import analyze_log
    from gearmon.sim.synthetic import flight_record
    from gearmon.telemetry.writer import write_tlog

    frame = flown.frame
    tables: dict[str, dict[str, float]] = {"health": {}, "stiffness": {}, "skew": {}, "gain": {}}
    landing = landing_from_raw(frame, flown.raw, frame.mass, tables, frame.noise_rms, 41, 1.0)
    path = tmp_path / "sink.tlog"
    write_tlog(path, flight_record(landing))
    landings = analyze_log(path).landings
    assert landings
    assert landings[0].sink_rate == pytest.approx(landing.run.sink_rate, rel=0.05)
    assert landing.run.sink_rate == pytest.approx(flown.sink, rel=0.025)  # the release corrected to it


def test_the_autopilots_accelerometer_filter_and_any_imu_rate(flown: Flown, tmp_path: Path) -> None:
    """Where the airframe file names ``imu_lowpass``, the CG IMU goes through the autopilot's
    second-order Butterworth: at frequencies well below its cut-off it delays the record by its DC
    group delay, sqrt(2) / (2 pi f_c) (11.3 ms at 20 Hz); and an IMU rate that does not divide the
    1 kHz step (16 Hz, a flight recorder's) is resampled, not refused (acceptance of "sensors as the
    autopilot has them")."""
    from gearmon.sim.synthetic import BOOT_LEAD, flight_record
    from gearmon.telemetry.writer import write_tlog

    tables: dict[str, dict[str, float]] = {"health": {}, "stiffness": {}, "skew": {}, "gain": {}}
    plain = landing_from_raw(flown.frame, flown.raw, flown.frame.mass, tables, 0.0, 0, 1.0)
    cutoff = 20.0
    filtered = landing_from_raw(replace(flown.frame, imu_lowpass=cutoff), flown.raw, flown.frame.mass, tables, 0.0, 0, 1.0)
    assert plain.imu is not None and filtered.imu is not None
    a, b = plain.imu["zacc"], filtered.imu["zacc"]
    lags = np.arange(0, 40)
    k0, n = flown.raw.touchdown_index, round(1.0 * flown.raw.fs)
    # the lag that best maps the plain record onto the filtered one, over the second after touchdown
    misfit = [np.sum((b[k0 + lag : k0 + n + lag] - a[k0 : k0 + n]) ** 2) for lag in lags]
    delay = lags[int(np.argmin(misfit))] / flown.raw.fs
    expected = math.sqrt(2.0) / (2.0 * math.pi * cutoff)
    assert abs(delay - expected) <= 2.0 / flown.raw.fs  # the impact's content reaches ~5 Hz: within 2 ms
    recorder = replace(flown.frame, imu_rate=16.0)
    record = flight_record(landing_from_raw(recorder, flown.raw, flown.frame.mass, tables, 0.0, 0, 1.0))
    t = record.imu.t[record.imu.t >= BOOT_LEAD]
    np.testing.assert_allclose(np.diff(t), 1.0 / 16.0, rtol=1e-9)
    write_tlog(tmp_path / "16hz.tlog", record)
