"""The record of a JSBSim touchdown run, in SI: :class:`TouchdownRun`, :class:`ContactRun` and their conversion.

A run is stored raw while JSBSim steps (one row of JSBSim-unit samples per step, laid out by
``_STATE_PROPERTIES`` and ``_PER_CONTACT``: ft, ft/s, lbf, rad, deg and g as JSBSim reports them)
and converted to SI once, in :func:`convert_record`, with the factors of :mod:`gearmon.core.units`:
heights and compressions in m, speeds in m/s, forces in N, angles in rad, rates in rad/s,
latitude and longitude in deg, the load factor in g. Contact positions are body axes relative to
the CG (x forward, y right, z down) in m. This module does not import :mod:`jsbsim`; the session
that fills the record is :mod:`gearmon.sim.jsbsim_session`.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import SimulationError
from gearmon.core.jsonable import clean
from gearmon.core.units import FPS_TO_MPS, FT_TO_M, LBF_TO_N, STANDARD_GRAVITY

BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class ContactRun:
    """One JSBSim contact (landing gear or structural point) through a touchdown run.

    Parameters
    ----------
    name : str
        JSBSim contact name, e.g. ``"LEFT_MAIN"`` or ``"Left Main Gear"``. [-]
    position : tuple of float
        Contact point in body axes relative to the CG at the release loading: x forward,
        y right, z down. [m]
    wow : numpy.ndarray
        Weight on wheel per sample. [-]
    force : numpy.ndarray
        Vertical ground reaction on this contact, upward positive. [N]
    compression : numpy.ndarray
        Strut compression reported by JSBSim. [m]
    first_contact_time : float
        Time of the first sample with weight on this contact, since release; nan if it never
        touched. [s]
    contact_sink_rate : float
        Downward vertical velocity of the contact point at first contact: the CG vertical speed
        plus the down component of (p, q, r) x position; nan if no contact. [m/s]
    force_rise_time : float
        Time from first contact to the first peak of ``force``; nan if no contact or no
        peak in the record. [s]
    """

    name: str
    position: tuple[float, float, float]
    wow: BoolArray
    force: FloatArray
    compression: FloatArray
    first_contact_time: float
    contact_sink_rate: float
    force_rise_time: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary: scalars only, nan as ``None``.

        Returns
        -------
        dict
            ``name``, ``position`` [m], ``first_contact_time`` [s], ``contact_sink_rate`` [m/s],
            ``force_rise_time`` [s], ``peak_force`` [N], ``max_compression`` [m].
        """
        return {
            "name": self.name,
            "position": [float(c) for c in self.position],
            "first_contact_time": clean(self.first_contact_time),
            "contact_sink_rate": clean(self.contact_sink_rate),
            "force_rise_time": clean(self.force_rise_time),
            "peak_force": float(np.max(self.force)) if self.force.size else None,
            "max_compression": float(np.max(self.compression)) if self.compression.size else None,
        }


@dataclass(frozen=True)
class TouchdownRun:
    """A JSBSim touchdown and rollout, sampled at the JSBSim rate, in SI.

    Parameters
    ----------
    model : str
        JSBSim model name. [-]
    fs : float
        Sample rate of every array (the JSBSim rate). [Hz]
    t : numpy.ndarray
        Time since release. [s]
    mass : float
        Gross mass (fuel frozen during the run). [kg]
    weight : float
        ``mass`` times standard gravity. [N]
    cg_height : numpy.ndarray
        CG height above the runway. [m]
    vertical_speed : numpy.ndarray
        CG sink speed, downward positive. [m/s]
    airspeed : numpy.ndarray
        True airspeed. [m/s]
    groundspeed : numpy.ndarray
        Ground speed. [m/s]
    roll, pitch, heading : numpy.ndarray
        Euler angles. [rad]
    p, q, r : numpy.ndarray
        Body rates. [rad/s]
    nz : numpy.ndarray
        Vertical load factor at the CG, positive up: minus the body-z specific force over
        standard gravity (JSBSim ``accelerations/Nz``); 1.0 in steady level flight. [g]
    lift : numpy.ndarray
        Aerodynamic lift (JSBSim LIFT axis). [N]
    latitude, longitude : numpy.ndarray
        Geodetic latitude and longitude. [deg]
    altitude_msl : numpy.ndarray
        CG altitude above sea level. [m]
    throttle : numpy.ndarray
        Throttle position of the first engine (0 for an unpowered model). [0..1]
    contacts : dict of str to ContactRun
        Every JSBSim contact of the model, by name. [-]
    touchdown_time : float
        First contact of any landing gear (``gear_contacts`` of :func:`run_touchdown`: nose or
        main, whichever touches first). [s]
    sink_rate : float
        CG sink speed at ``touchdown_time``: the landing's sink rate. [m/s]
    """

    model: str
    fs: float
    t: FloatArray
    mass: float
    weight: float
    cg_height: FloatArray
    vertical_speed: FloatArray
    airspeed: FloatArray
    groundspeed: FloatArray
    roll: FloatArray
    pitch: FloatArray
    heading: FloatArray
    p: FloatArray
    q: FloatArray
    r: FloatArray
    nz: FloatArray
    lift: FloatArray
    latitude: FloatArray
    longitude: FloatArray
    altitude_msl: FloatArray
    throttle: FloatArray
    contacts: dict[str, ContactRun]
    touchdown_time: float
    sink_rate: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary: scalars and per-contact scalars, no arrays, nan as ``None``.

        Returns
        -------
        dict
            ``model``, ``fs`` [Hz], ``n_samples``, ``duration`` [s], ``mass`` [kg], ``weight`` [N],
            ``touchdown_time`` [s], ``sink_rate`` [m/s], ``airspeed_at_touchdown`` [m/s],
            ``pitch_at_touchdown`` [rad], ``roll_at_touchdown`` [rad], ``peak_nz`` [g] and
            ``contacts`` (name -> :meth:`ContactRun.to_dict`).
        """
        k = self.touchdown_index
        return {
            "model": self.model,
            "fs": float(self.fs),
            "n_samples": int(self.t.size),
            "duration": float(self.t[-1]) if self.t.size else 0.0,
            "mass": float(self.mass),
            "weight": float(self.weight),
            "touchdown_time": clean(self.touchdown_time),
            "sink_rate": clean(self.sink_rate),
            "airspeed_at_touchdown": float(self.airspeed[k]),
            "pitch_at_touchdown": float(self.pitch[k]),
            "roll_at_touchdown": float(self.roll[k]),
            "peak_nz": float(np.max(self.nz)),
            "contacts": {name: c.to_dict() for name, c in self.contacts.items()},
        }

    @property
    def touchdown_index(self) -> int:
        """Index of the first sample with weight on a landing gear. [-]"""
        return round(self.touchdown_time * self.fs)


#: Aircraft-level properties read every step, in record order.
_STATE_PROPERTIES = (
    "position/h-agl-ft",
    "velocities/v-down-fps",
    "velocities/vtrue-fps",
    "velocities/vg-fps",
    "attitude/phi-rad",
    "attitude/theta-rad",
    "attitude/psi-rad",
    "velocities/p-rad_sec",
    "velocities/q-rad_sec",
    "velocities/r-rad_sec",
    "accelerations/Nz",
    "forces/fwz-aero-lbs",
    "position/lat-geod-deg",
    "position/long-gc-deg",
    "position/h-sl-ft",
)
(_H, _VD, _VT, _VG, _PHI, _THETA, _PSI, _P, _Q, _R, _NZ, _LIFT, _LAT, _LON, _HSL, _THR) = range(16)
_N_STATE = 16  # the properties above and the throttle
_PER_CONTACT = 5  # WOW, compression, body x, y, z force


def _down_component(phi: Any, theta: Any, x: Any, y: Any, z: Any) -> Any:
    """Down (NED) component of a body-axis vector (x forward, y right, z down)."""
    return -np.sin(theta) * x + np.sin(phi) * np.cos(theta) * y + np.cos(phi) * np.cos(theta) * z


def convert_record(
    data: array[float],
    width: int,
    *,
    model: str,
    fs: float,
    contact_names: list[str],
    positions: FloatArray,
    mains: list[int],
    gear: list[int],
    mass: float,
) -> TouchdownRun:
    """A raw record (rows of ``width`` JSBSim-unit samples) as a :class:`TouchdownRun` in SI.

    Parameters
    ----------
    data : array.array of float
        The samples, row after row, laid out by ``_STATE_PROPERTIES`` and ``_PER_CONTACT``. [JSBSim units]
    width : int
        Samples per row. [-]
    model : str
        JSBSim model name. [-]
    fs : float
        Sample rate (the JSBSim rate). [Hz]
    contact_names : list of str
        The model's contacts in unit order. [-]
    positions : numpy.ndarray, shape (n, 3)
        Contact points relative to the CG, body axes (x fwd, y right, z down). [m]
    mains, gear : list of int
        Indices of the main-gear contacts and of every gear contact (the touchdown). [-]
    mass : float
        Gross mass. [kg]
    """
    raw = np.frombuffer(data, dtype=np.float64).reshape(-1, width)
    n = raw.shape[0]
    t = np.arange(n) / fs
    phi, theta = raw[:, _PHI], raw[:, _THETA]
    p, q, r = raw[:, _P], raw[:, _Q], raw[:, _R]
    vd = raw[:, _VD] * FPS_TO_MPS

    contacts: dict[str, ContactRun] = {}
    first_main = first_gear = n
    for i, name in enumerate(contact_names):
        contacts[name], k0 = _contact(raw, i, name, positions[i], fs, phi, theta, p, q, r, vd)
        if k0 >= 0:
            if i in mains:
                first_main = min(first_main, k0)
            if i in gear:
                first_gear = min(first_gear, k0)
    if first_main >= n:  # pragma: no cover - land() only records after a main contact
        raise SimulationError(f"JSBSim model {model!r}: no main-wheel contact in the record")
    return TouchdownRun(
        model=model,
        fs=fs,
        t=t,
        mass=mass,
        weight=mass * STANDARD_GRAVITY,
        cg_height=raw[:, _H] * FT_TO_M,
        vertical_speed=vd,
        airspeed=raw[:, _VT] * FPS_TO_MPS,
        groundspeed=raw[:, _VG] * FPS_TO_MPS,
        roll=phi.copy(),
        pitch=theta.copy(),
        heading=raw[:, _PSI].copy(),
        p=p.copy(),
        q=q.copy(),
        r=r.copy(),
        nz=raw[:, _NZ].copy(),
        lift=raw[:, _LIFT] * LBF_TO_N,
        latitude=raw[:, _LAT].copy(),
        longitude=raw[:, _LON].copy(),
        altitude_msl=raw[:, _HSL] * FT_TO_M,
        throttle=raw[:, _THR].copy(),
        contacts=contacts,
        touchdown_time=first_gear / fs,
        sink_rate=float(vd[first_gear]),
    )


def _contact(
    raw: FloatArray,
    i: int,
    name: str,
    position: FloatArray,
    fs: float,
    phi: FloatArray,
    theta: FloatArray,
    p: FloatArray,
    q: FloatArray,
    r: FloatArray,
    vd: FloatArray,
) -> tuple[ContactRun, int]:
    """Contact ``i`` of the raw record in SI and its first sample with weight on it (-1: none).

    ``phi``, ``theta`` [rad], ``p``, ``q``, ``r`` [rad/s] and ``vd`` (CG sink speed, [m/s]) are the
    record's columns; ``position`` is the contact point relative to the CG in body axes. [m]
    """
    c0 = _N_STATE + _PER_CONTACT * i
    wow = raw[:, c0] != 0.0
    fx, fy, fz = (raw[:, c0 + j] * LBF_TO_N for j in (2, 3, 4))
    force = -_down_component(phi, theta, fx, fy, fz)
    x, y, z = position
    hits = np.flatnonzero(wow)
    k0 = -1
    if hits.size:
        k0 = int(hits[0])
        # body velocity of the contact point relative to the CG: (p, q, r) x (x, y, z)
        vx, vy, vz = q[k0] * z - r[k0] * y, r[k0] * x - p[k0] * z, p[k0] * y - q[k0] * x
        contact_sink = float(vd[k0] + _down_component(phi[k0], theta[k0], vx, vy, vz))
        first_time = k0 / fs
        rise = _first_peak(force[k0:])
        rise_time = rise / fs if rise >= 0 else math.nan
    else:
        contact_sink, first_time, rise_time = math.nan, math.nan, math.nan
    contact = ContactRun(
        name=name,
        position=(float(x), float(y), float(z)),
        wow=wow,
        force=force,
        compression=raw[:, c0 + 1] * FT_TO_M,
        first_contact_time=first_time,
        contact_sink_rate=contact_sink,
        force_rise_time=rise_time,
    )
    return contact, k0


def _first_peak(force: FloatArray) -> int:
    """Index of the first local maximum of ``force`` (the first sample followed by a drop), or -1."""
    drops = np.flatnonzero(np.diff(force) < 0.0)
    return int(drops[0]) if drops.size else -1
