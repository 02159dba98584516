"""The struts' forces of one log segment from the rigid airframe's motion (``docs/identification.md``).

The CG IMU's vertical specific force and gyros, the attitude, the airframe's mass properties
(:mod:`gearmon.sim.mass_properties`) and its strut positions about the landing CG give every strut's
upward force on the airframe (:mod:`gearmon.core.rigid_body`), per the strut's nominal sprung mass
[m/s^2], on the IMU's clock [s]; with them the aerodynamic states the joint fit takes as nuisance
terms (:data:`gearmon.core.assess_joint.AERO_STATES`). A segment without gyros, attitude or inertias
gives the reason instead, and its struts keep the quarter-car path.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import SignalError
from gearmon.core.kinematics import vertical_at_point
from gearmon.core.rigid_body import body_loads, force_rows, strut_forces, strut_forces_tricycle, up_direction
from gearmon.core.sensor_checks import GainCheck, steady_gain, steady_windows
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.pipeline.streams import CgImu, in_segment
from gearmon.sim.airframe import Airframe
from gearmon.sim.mass_properties import MassProperties, jsbsim_model_file, mass_properties
from gearmon.telemetry.readers import LogData

#: Attitude streams by format: (stream, roll field, pitch field) in radians, or a ULog quaternion.
_ATTITUDE = {
    "tlog": ("ATTITUDE", "roll", "pitch"),
    "dataflash": ("ATT", "Roll", "Pitch"),
    "csv": ("ATTITUDE", "roll", "pitch"),
    "ulog": ("vehicle_attitude", "q[0]", "q[1]"),
}


@dataclass(frozen=True)
class RigidSegment:
    """One segment's strut forces and aerodynamic states on the CG IMU's clock.

    Attributes
    ----------
    t : numpy.ndarray
        The CG IMU's clock. [s]
    forces : numpy.ndarray, shape (n_struts, N)
        Each strut's upward force on the airframe over its nominal sprung mass, in the airframe
        file's order. [m/s^2]
    states : numpy.ndarray, shape (5, N)
        Heave velocity (integrated from the segment's start) [m/s], pitch [rad], pitch rate
        [rad/s], roll [rad], roll rate [rad/s].
    mass : MassProperties
        What the forces were computed with.
    mass_part : numpy.ndarray, shape (n_struts, N)
        The part of ``forces`` that the heave row gives (the airframe's mass times its specific
        force); the rest is the inertias' (pitch and roll rows). [m/s^2]
    imu_gain : GainCheck or None
        The CG IMU's gain read where the gyros show the airframe steady
        (:func:`gearmon.core.sensor_checks.steady_gain`); None where the segment has no steady stretch.
    """

    t: FloatArray
    forces: FloatArray
    states: FloatArray
    mass: MassProperties
    mass_part: FloatArray
    imu_gain: GainCheck | None = None


def attitude(log: LogData, segment: int, t: FloatArray) -> tuple[FloatArray, FloatArray] | None:
    """Roll and pitch [rad] of a segment at the times ``t`` [s] (linear interpolation), or None."""
    spec = _ATTITUDE.get(log.format)
    if spec is None or spec[0] not in log.streams:
        return None
    name, a, b = spec
    stream = log.streams[name]
    if log.format == "ulog":
        keys = [f"q[{i}]" for i in range(4)]
        if any(k not in stream.fields for k in keys):
            return None
        ta, f = in_segment(stream, segment)
        q0, q1, q2, q3 = (np.asarray(f[k], dtype=float) for k in keys)
        roll = np.arctan2(2.0 * (q0 * q1 + q2 * q3), 1.0 - 2.0 * (q1 * q1 + q2 * q2))
        pitch = np.arcsin(np.clip(2.0 * (q0 * q2 - q3 * q1), -1.0, 1.0))
    else:
        if a not in stream.fields or b not in stream.fields:
            return None
        ta, f = in_segment(stream, segment)
        roll, pitch = np.asarray(f[a], dtype=float), np.asarray(f[b], dtype=float)
    ok = np.isfinite(ta) & np.isfinite(roll) & np.isfinite(pitch)
    if np.count_nonzero(ok) < 2:
        return None
    if not np.all(ok):
        ta, roll, pitch = ta[ok], roll[ok], pitch[ok]
    if np.any(np.diff(ta) < 0):  # a stable sort leaves records in time order as they are
        order = np.argsort(ta, kind="stable")
        ta, roll, pitch = ta[order], roll[order], pitch[order]
    return np.interp(t, ta, roll), np.interp(t, ta, pitch)


def rigid_segment(log: LogData, airframe: Airframe, segment: int, imu: CgImu | None) -> RigidSegment | str:
    """The segment's strut forces (see the module notes), or why they cannot be had."""
    if len(airframe.struts) < 3:
        return "fewer than three struts: the rigid airframe's forces need heave, pitch and roll"
    mp = _mass_properties(airframe)
    if mp is None:
        return "no inertias: give [mass_properties] ixx, iyy in the airframe file (docs/airframe.md)"
    if imu is None or imu.p is None or imu.q is None:
        return "no CG IMU with gyros"
    att = attitude(log, segment, imu.t)
    if att is None:
        return "no attitude stream"
    roll, pitch = att
    # the struts push the sprung airframe: the landing mass less the legs' unsprung masses
    sprung_airframe = mp.mass - sum(s.unsprung_mass for s in airframe.struts)
    rates = np.stack([imu.p, imu.q, np.zeros_like(imu.p)])
    # the gyros' derivative once for the transfer and the loads; a clock they cannot use leaves it to
    # them to say why
    usable = imu.t.ndim == 1 and imu.t.size >= 3 and rates.shape == (3, imu.t.size) and bool(np.all(np.diff(imu.t) > 0))
    rates_dot = np.gradient(rates, imu.t, axis=1) if usable else None
    try:  # the IMU moved to the CG (the mass properties' point)
        f_up = _at_cg(imu, rates_dot, airframe.imu_position)
        loads = body_loads(-f_up, rates, imu.t, sprung_airframe, mp.tensor(), rates_dot)
    except SignalError as exc:
        return f"cannot use the CG IMU: {exc}"
    up = up_direction(pitch, roll)
    level = -up[2]  # cos(roll) cos(pitch)
    positions = mp.positions(airframe)
    if len(airframe.struts) == 3:  # exact, in one pass (the same arithmetic as the general rows)
        forces, mass_part = strut_forces_tricycle(loads, positions, up)
    else:
        rows = force_rows(positions, pitch, roll)
        forces = strut_forces(loads, rows)
        mass_part = strut_forces(loads * np.array([1.0, 0.0, 0.0]), rows)
    sprung = _sprung_masses(airframe)
    dt = np.diff(imu.t, prepend=imu.t[0])
    heave = np.cumsum((f_up * level - STANDARD_GRAVITY) * dt)
    states = np.stack([heave, pitch, imu.q, roll, imu.p])
    if not (np.all(np.isfinite(forces)) and np.all(np.isfinite(states))):
        return "the CG IMU or the attitude holds NaN or infinite values"
    # imu_gain's, the attitude and its cosines at hand
    gain = steady_gain(imu.t, imu.f_up, pitch, roll, steady_windows(imu.t, imu.p, imu.q), level=level)
    return RigidSegment(imu.t, forces / sprung[:, None], states, mp, mass_part / sprung[:, None], gain)


#: Mass properties read per airframe (:func:`_mass_properties`), with the stamps of the files they came from.
_MASS_PROPERTIES: dict[Airframe, tuple[Path | None, tuple[object, ...], MassProperties | None]] = {}


def _stamps(airframe: Airframe, xml: Path | None) -> tuple[object, ...]:
    """The airframe file's and the JSBSim XML's (None: none) modification times [ns] and sizes
    [bytes], to see either changed; a file that cannot be read stamps as None."""
    out: list[object] = []
    for path in (airframe.path, xml):
        try:
            st = path.stat() if path is not None else None
        except OSError:
            st = None
        out.append(None if st is None else (st.st_mtime_ns, st.st_size))
    return tuple(out)


def _mass_properties(airframe: Airframe) -> MassProperties | None:
    """:func:`gearmon.sim.mass_properties.mass_properties` of ``airframe`` at its file's mass, read
    again only when the airframe file or its JSBSim model's XML changed (each read parses both:
    about 1.5 ms, on every landing of a log)."""
    try:
        cached = _MASS_PROPERTIES.get(airframe)
    except TypeError:  # an airframe built with unhashable fields: not cached
        return mass_properties(airframe)
    if cached is not None and cached[1] == _stamps(airframe, cached[0]):
        return cached[2]
    xml = jsbsim_model_file(airframe)
    stamps = _stamps(airframe, xml)
    found = mass_properties(airframe)
    if len(_MASS_PROPERTIES) >= 16:
        _MASS_PROPERTIES.clear()
    _MASS_PROPERTIES[airframe] = (xml, stamps, found)
    return found


def _sprung_masses(airframe: Airframe) -> FloatArray:
    """Each strut's nominal sprung mass (its quarter car's), in the file's order, once per airframe. [kg]"""
    try:
        return _sprung_masses_cached(airframe)
    except TypeError:  # an airframe built with unhashable fields: not cached
        return _sprung_masses_cached.__wrapped__(airframe)


@functools.lru_cache(maxsize=16)
def _sprung_masses_cached(airframe: Airframe) -> FloatArray:
    """:func:`_sprung_masses`, cached. [kg]"""
    masses = np.array([float(np.asarray(airframe.quarter_car(s).M)) for s in airframe.struts])
    masses.setflags(write=False)
    return masses


def _at_cg(imu: CgImu, rates_dot: FloatArray | None, imu_position: tuple[float, float, float]) -> FloatArray:
    """The CG IMU's up specific force moved from the IMU's position (about the CG, body axes [m]) to
    the CG as :func:`gearmon.core.kinematics.vertical_at_point` moves it (the same expression), with
    the roll and pitch rates' derivative ``rates_dot`` (rows p', q') at hand; None: by that function
    itself (which says why the clock cannot be used). [m/s^2]"""
    x, y, z = (-c for c in imu_position)
    if (-x, -y) == (0.0, 0.0):
        return imu.f_up
    assert imu.p is not None and imu.q is not None  # rigid_segment checked them
    if rates_dot is None:
        return vertical_at_point(imu.t, imu.f_up, imu.p, imu.q, (x, y, z))
    p, q = imu.p, imu.q
    return np.asarray(imu.f_up + x * rates_dot[1] - y * rates_dot[0] + z * (p * p + q * q))


def imu_gain(log: LogData, segment: int, imu: CgImu) -> GainCheck | None:
    """The CG IMU's gain read where the gyros show the airframe steady
    (:func:`gearmon.core.sensor_checks.steady_gain`), or None: no gyros, no attitude stream or no
    steady stretch in the segment. Its load factor and the struts' forces scale with it. [-]"""
    if imu.p is None or imu.q is None:
        return None
    att = attitude(log, segment, imu.t)
    if att is None:
        return None
    roll, pitch = att
    return steady_gain(imu.t, imu.f_up, pitch, roll, steady_windows(imu.t, imu.p, imu.q))


def spring_law(airframe: Airframe, index: int) -> tuple[Callable[[FloatArray], FloatArray], float]:
    """Strut ``index``'s spring force over its nominal tangent stiffness at the static position, of the
    compression from full extension [m] -> [m], and its static compression at the landing mass [m]
    (once per airframe and strut: its quarter car and gas spring are built for it)."""
    try:
        return _spring_law(airframe, index)
    except TypeError:  # an airframe built with unhashable fields: not cached
        return _spring_law.__wrapped__(airframe, index)


@functools.lru_cache(maxsize=64)
def _spring_law(airframe: Airframe, index: int) -> tuple[Callable[[FloatArray], FloatArray], float]:
    """:func:`spring_law`, cached."""
    strut = airframe.struts[index]
    car = airframe.quarter_car(strut)
    k2 = float(np.asarray(car.k2))
    gas = airframe.gas_spring(strut)
    if gas is not None and strut.gas_precharge and strut.gas_area and strut.gas_volume and strut.gas_exponent:
        p0a, length, n = strut.gas_precharge * strut.gas_area, strut.gas_volume / strut.gas_area, strut.gas_exponent

        def law(s: FloatArray) -> FloatArray:
            return np.asarray(p0a * (length / (length - np.minimum(s, 0.95 * length))) ** n / k2)

        return law, float(gas.static_compression)

    def linear(s: FloatArray) -> FloatArray:
        return np.asarray(s, dtype=float)

    return linear, float(np.asarray(car.M)) * STANDARD_GRAVITY / k2 if math.isfinite(k2) and k2 > 0 else math.nan


__all__ = ["RigidSegment", "attitude", "imu_gain", "rigid_segment", "spring_law"]
