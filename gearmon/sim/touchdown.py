"""JSBSim touchdown runs: the adapter between JSBSim and gearmon.

This is the only gearmon module that imports :mod:`jsbsim`. :func:`run_touchdown` flies one
aircraft model through a steady descent onto a flat sea-level runway and records the touchdown
and the rollout at the JSBSim rate; everything it returns (:class:`TouchdownRun`,
:class:`ContactRun`) is SI, converted once, here, with the factors of :mod:`gearmon.core.units`.

JSBSim works in its own units (ft, lbf, slug, ft/s, inches in the structural frame: x aft,
y right, z up). The recorder stores the raw JSBSim samples of a run and converts each array once,
in ``_Recorder.result``; a non-SI value elsewhere is converted where it is read or written
(property names carry the JSBSim unit: ``h-agl-ft``, ``fwz-aero-lbs``). Nothing non-SI leaves
the module.

References
----------
J. S. Berndt and the JSBSim team, *JSBSim: an open source flight dynamics model*,
https://jsbsim.sourceforge.net (JSBSim 1.3 Python bindings, ``FGFDMExec``, ``FGTrim``).
T. Sireteanu, A.-M. Mitu, G. Ghita, *Condition monitoring of vehicle dampers using shock
excitation* (the seed paper of gearmon): the touchdown is the shock input of its section 3.
"""

from __future__ import annotations

import math
import numbers
import warnings
import xml.etree.ElementTree as ET
from array import array
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsbsim
import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, SimulationError
from gearmon.core.units import FPS_TO_MPS, FT_TO_M, IN_TO_M, KT_TO_MPS, LBF_TO_N, SLUG_TO_KG, STANDARD_GRAVITY

BoolArray = NDArray[np.bool_]

#: Lowest JSBSim rate accepted: the strut dynamics of the smallest airframes reach ~10 Hz and
#: the damping index needs their band well sampled. [Hz]
MIN_RATE = 500.0

#: Runway: flat, at sea level, at 45 deg N where the effective gravity of JSBSim's rotating Earth
#: equals standard gravity (so nz reads 1.0 in steady level flight), heading north. [deg]
RUNWAY_LATITUDE = 45.0
RUNWAY_LONGITUDE = 0.0
RUNWAY_HEADING = 0.0

#: The released state is corrected until the CG sink speed at the first gear contact is within
#: this fraction of the request. [-]
SINK_RATE_TOLERANCE = 0.01

#: When the corrections run out (the sink at first contact jumps by one sample's deceleration
#: where the first-contact sample changes), the best release is accepted within this fraction. [-]
SINK_RATE_ACCEPTANCE = 0.025

#: Attempts allowed to the sink-rate correction. [-]
MAX_CORRECTIONS = 12

#: The ground effect of the aircraft is trimmed again when the release height estimate used for
#: the first trim is off by more than this. [m]
RETRIM_HEIGHT_ERROR = 0.05

#: Engine run before the trim, so that propellers turn. [s]
SPIN_UP_TIME = 0.5

#: Heights above the release CG height at which a failed trim is retried. [m]
TRIM_HEIGHT_OFFSETS = (0.0, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)


@dataclass(frozen=True)
class LandingConfig:
    """Default landing configuration of a JSBSim model.

    Parameters
    ----------
    speed : float
        Approach true airspeed at the model's default loading; scaled by ``sqrt(mass / default
        mass)`` for another mass (same lift coefficient). [m/s]
    flaps : float
        Flap command ``fcs/flap-cmd-norm``. [0..1]
    speedbrake : float
        Speed-brake command ``fcs/speedbrake-cmd-norm``. [0..1]
    source : str
        Where the figures come from. [-]
    """

    speed: float
    flaps: float
    speedbrake: float = 0.0
    source: str = ""


#: Landing configurations by model name (models by name, not an if/elif ladder).
LANDING_CONFIGS: dict[str, LandingConfig] = {
    "pa28": LandingConfig(
        speed=62.0 * KT_TO_MPS,
        flaps=0.0,
        source=(
            "62 kt, 1.4 x the clean stall speed of the bundled model (43.7 kt from its C_Lmax 1.91 at "
            "1980 lb) and the slowest round speed it trims at with elevator to spare (its full nose-up "
            "elevator, -28 deg, holds about 7.5 deg of alpha); flaps up because with flaps it trims only "
            "faster (15 deg from about 72 kt, 25-40 deg only in steep descents)"
        ),
    ),
    "737": LandingConfig(
        speed=135.0 * KT_TO_MPS,
        flaps=0.875,
        source="flaps 30 (7th of 8 detents of the bundled model) at about Vref30 of a 737-300 near 48 t, ~1.3 x Vs0",
    ),
    "uav20": LandingConfig(
        speed=22.0,
        flaps=0.0,
        speedbrake=1.0,
        source="1.3 x the airbrakes-out stall speed of aircraft/uav20 (C_Lmax 1.25 at 20 kg: 16.9 m/s); no flaps",
    ),
}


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
            "first_contact_time": _json_float(self.first_contact_time),
            "contact_sink_rate": _json_float(self.contact_sink_rate),
            "force_rise_time": _json_float(self.force_rise_time),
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
            "touchdown_time": _json_float(self.touchdown_time),
            "sink_rate": _json_float(self.sink_rate),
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


# ---------------------------------------------------------------------------------------------
# public entry point
# ---------------------------------------------------------------------------------------------


def run_touchdown(
    model: str,
    *,
    sink_rate: float,
    speed: float | None = None,
    mass: float | None = None,
    main_contacts: Sequence[str],
    aircraft_path: str | Path | None = None,
    duration: float = 15.0,
    rate: float = 1000.0,
    release_height: float = 0.5,
    flaps: float | None = None,
    gear_contacts: Sequence[str] | None = None,
) -> TouchdownRun:
    """Fly a JSBSim model through a steady descent onto the runway and record the touchdown.

    Parameters
    ----------
    model : str
        JSBSim model name: ``<aircraft_path>/<model>/<model>.xml`` is loaded. [-]
    sink_rate : float
        Requested CG sink speed at the first gear contact (any of ``gear_contacts``), > 0. [m/s]
    speed : float, optional
        Approach true airspeed. None: the model's entry of :data:`LANDING_CONFIGS` (about 1.3 x
        stall speed, see each entry's ``source``) scaled by ``sqrt(mass / default mass)``; a model
        without an entry then raises :class:`ParameterError`. [m/s]
    mass : float, optional
        Gross mass. None: the model's default loading (empty weight, point masses and fuel of
        its XML). Otherwise fuel is added in proportion to each tank's free space (or removed in
        proportion to its contents), and what the tanks cannot take is put on the point masses,
        scaled together. [kg]
    main_contacts : sequence of str
        JSBSim names of the main-gear contacts, e.g. ``("LEFT_MAIN", "RIGHT_MAIN")``. [-]
    aircraft_path : str or pathlib.Path, optional
        Directory holding ``<model>/<model>.xml`` (a JSBSim aircraft root; engine files are
        looked up in ``<model>/Engines`` and then among JSBSim's bundled engines). None:
        JSBSim's bundled aircraft. [-]
    duration : float
        Record length after touchdown: the run ends at ``touchdown_time + duration``. [s]
    rate : float
        JSBSim integration and sampling rate, >= 500. [Hz]
    release_height : float
        Height of the lowest main wheel above the runway at release. [m]
    flaps : float, optional
        Flap command ``fcs/flap-cmd-norm``. None: the model's landing setting of
        :data:`LANDING_CONFIGS` (0 for a model without an entry). [0..1]
    gear_contacts : sequence of str, optional
        JSBSim names of every landing-gear contact (mains, nose or tail wheel): the touchdown is
        the first weight on any of them. None: the main contacts. [-]

    Returns
    -------
    TouchdownRun
        The run from release to ``touchdown_time + duration``, SI.

    Raises
    ------
    ParameterError
        A non-positive sink rate, speed, mass, duration or release height, a rate below
        500 Hz, a sink rate not below the speed, flaps outside [0, 1], unknown main or gear contacts,
        a mass the model's tanks and point masses cannot reach, or no default speed.
    SimulationError
        The model cannot be found or loaded, JSBSim cannot trim the descent, a contact would
        start below the runway, no main wheel touches down, or the sink rate cannot be
        reproduced.

    Notes
    -----
    Method, in order:

    1. **Environment.** Flat runway at sea level (45 deg N, where JSBSim's gravity less the
       Earth-rotation term equals standard gravity, so nz reads 1.0 in steady level flight),
       heading north, standard atmosphere, no wind. JSBSim's console output is silenced: debug
       level 0 and, for the duration of the call, a logger that discards its messages (the last
       ones go into error messages).
    2. **Configuration.** Gear down, flaps as given or the landing setting, speed brake per
       :data:`LANDING_CONFIGS`, fuel frozen (``propulsion/fuel_freeze``) so the mass stays
       constant, the requested mass. The engines are started and run for
       :data:`SPIN_UP_TIME` at half throttle high above the runway, so that propellers turn
       when the trim looks for their steady thrust.
    3. **Trim.** ``FGTrim`` full trim (``do_trim(1)``: alpha, throttle, pitch trim, roll,
       aileron, rudder) of a steady straight descent at the true airspeed ``speed`` along
       ``gamma = -asin(sink_rate / speed)`` at the requested weight, with the CG at the height
       that puts the lowest main wheel ``release_height`` above the runway at the trimmed
       attitude, i.e. in the ground effect the aircraft meets there. The ground reactions are
       switched off during the trim only, so that its trial attitudes cannot strike the
       runway. Where JSBSim's trim solver fails it is retried up to 1 m higher
       (:data:`TRIM_HEIGHT_OFFSETS`; the solver fails now and then next to states it trims);
       if it fails at all of them, :class:`SimulationError` names the model, speed and sink
       rate.
    4. **Release.** The trimmed body velocities (hence airspeed, alpha, sideslip), attitude and
       controls are released with zero body rates and the lowest main wheel exactly
       ``release_height`` above the runway.
    5. **Sink-rate correction.** A trimmed descent does not quite hold its sink rate to the
       ground: the ground effect grows on the way down (more lift, less induced drag), and on
       models whose nose wheel hangs lower than the mains the nose wheel touches first (the
       bundled pa28, whose nose contact sits 0.19 m below its mains, needs 5.8 deg nose-up to
       touch main wheels first, more than it can trim: its nose touches 40-60 ms before the
       mains and brakes the CG by about 0.3 m/s before they touch, so the sink rate is taken at
       the first gear contact, the usual definition, not at the first main-wheel contact). The
       initial vertical speed is therefore corrected: the released state is rotated in pitch by
       ``dgamma`` (same airspeed, alpha, sideslip and controls, so the lift and nz at release
       are the trimmed ones; only the along-path force balance is off, by ``W sin(dgamma)``),
       the height re-solved and the descent flown again, with secant steps on the release sink
       speed inside a bracket, until the CG sink speed at the first gear contact is
       within :data:`SINK_RATE_TOLERANCE` (1 %) of ``sink_rate``; where the first-contact
       sample flips and the sink jumps by one sample's deceleration, the best release within
       :data:`SINK_RATE_ACCEPTANCE` (2.5 %) is flown.
    6. **Free run.** The accepted descent continues through touchdown and rollout with every
       control frozen at its trim value, except the throttle, closed (command 0) at the first
       gear contact as a pilot or an autopilot does; no brakes. The run stops at
       ``touchdown_time + duration``.

    Every step is read through property nodes and gear-unit accessors cached before the loop
    and stored raw; the arrays are converted to SI once, at the end, with :mod:`gearmon.core.units`.
    A 15 s rollout at 1000 Hz takes 0.15-0.4 s on one core (40-100 x real time).
    """
    _check_arguments(model, sink_rate, speed, mass, rate, duration, release_height, flaps)
    main_contacts = tuple(main_contacts)
    if not main_contacts:
        raise ParameterError("main_contacts must name at least one JSBSim contact")
    config = LANDING_CONFIGS.get(model)

    logger = _DiscardingLogger()
    previous_logger = jsbsim.get_logger()
    jsbsim.set_logger(logger)
    try:
        sim = _Simulation(model, aircraft_path, rate, logger)
        sim.configure(
            flaps=flaps if flaps is not None else (config.flaps if config else 0.0),
            speedbrake=config.speedbrake if config else 0.0,
        )
        default_mass = sim.mass
        if mass is not None:
            sim.set_mass(mass)
        if speed is None:
            if config is None:
                raise ParameterError(
                    f"no default approach speed for JSBSim model {model!r}; pass speed "
                    f"(models with defaults: {', '.join(sorted(LANDING_CONFIGS))})"
                )
            speed = config.speed * math.sqrt(sim.mass / default_mass)
        if not sink_rate < speed:
            raise ParameterError(f"sink_rate {sink_rate} m/s must be below the approach speed {speed:.3g} m/s")
        mains = sim.contact_indices(main_contacts)
        gear = sim.contact_indices(tuple(gear_contacts)) if gear_contacts else mains
        return sim.land(
            sink_rate=sink_rate,
            speed=speed,
            mains=mains,
            gear=sorted(set(gear) | set(mains)),
            duration=duration,
            release_height=release_height,
        )
    finally:
        jsbsim.set_logger(previous_logger)


# ---------------------------------------------------------------------------------------------
# internals
# ---------------------------------------------------------------------------------------------


def _json_float(value: float) -> float | None:
    return None if not math.isfinite(value) else float(value)


def _check_arguments(
    model: str,
    sink_rate: float,
    speed: float | None,
    mass: float | None,
    rate: float,
    duration: float,
    release_height: float,
    flaps: float | None,
) -> None:
    if not isinstance(model, str) or not model or "/" in model or "\\" in model:
        raise ParameterError(f"model must be a JSBSim model name (no path), got {model!r}")

    def real(value: object) -> bool:
        return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)

    def positive(name: str, value: float | None, optional: bool = False) -> None:
        if (value is not None or not optional) and not (real(value) and value is not None and value > 0):
            raise ParameterError(f"{name} must be a positive finite number, got {value!r}")

    positive("sink_rate", sink_rate)
    positive("speed", speed, optional=True)
    positive("mass", mass, optional=True)
    positive("duration", duration)
    positive("release_height", release_height)
    positive("rate", rate)
    if rate < MIN_RATE:
        raise ParameterError(f"rate must be at least {MIN_RATE:g} Hz, got {rate!r} Hz")
    if flaps is not None and not (real(flaps) and 0.0 <= flaps <= 1.0):
        raise ParameterError(f"flaps must be a command in [0, 1], got {flaps!r}")


class _DiscardingLogger(jsbsim.FGLogger):
    """JSBSim logger that prints nothing and keeps the last messages for error reports."""

    def __init__(self) -> None:
        super().__init__()
        self.messages: list[str] = []
        self._record: list[str] = []

    def set_level(self, level: Any) -> None:
        self._record = []

    def file_location(self, filename: str, line: int) -> None:
        self._record.append(f"{filename}:{line}: ")

    def message(self, message: str) -> None:
        self._record.append(message)

    def format(self, format: Any) -> None:
        pass

    def flush(self) -> None:
        text = "".join(self._record).strip()
        self._record = []
        if text:
            self.messages = [*self.messages[-19:], text]

    def tail(self, n: int = 3) -> str:
        return " | ".join(m.replace("\n", " ") for m in self.messages[-n:])


def _contact_names(model_file: Path) -> list[str]:
    """Contact names of a JSBSim model in unit order (``<ground_reactions>``, maybe in a file)."""
    try:
        root = ET.parse(model_file).getroot()
        reactions = root.find("ground_reactions")
        if reactions is not None and reactions.get("file"):
            sub = model_file.parent / reactions.get("file", "")
            if sub.suffix != ".xml":
                sub = sub.with_suffix(".xml")
            reactions = ET.parse(sub).getroot()
    except (OSError, ET.ParseError) as exc:
        raise SimulationError(f"cannot read the contacts of {model_file}: {exc}") from exc
    if reactions is None:
        return []
    raw = [c.get("name") or f"contact[{i}]" for i, c in enumerate(reactions.iter("contact"))]
    # keep duplicate names apart: the second "X" is "X#2", the third "X#3"
    return [name if raw[:i].count(name) == 0 else f"{name}#{raw[:i].count(name) + 1}" for i, name in enumerate(raw)]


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


class _Simulation:
    """One loaded JSBSim model and the cached accessors of a touchdown run."""

    def __init__(self, model: str, aircraft_path: str | Path | None, rate: float, logger: _DiscardingLogger) -> None:
        self.model = model
        self.rate = float(rate)
        self.logger = logger
        root = Path(jsbsim.get_default_root_dir())
        aircraft_dir = Path(aircraft_path).expanduser().resolve() if aircraft_path is not None else root / "aircraft"
        model_file = aircraft_dir / model / f"{model}.xml"
        if not model_file.is_file():
            raise SimulationError(f"unknown JSBSim model {model!r}: no {model_file}")
        fdm = jsbsim.FGFDMExec(str(root))
        fdm.set_debug_level(0)
        if aircraft_path is not None:
            fdm.set_aircraft_path(str(aircraft_dir))
        try:
            loaded = fdm.load_model(model)
        except jsbsim.BaseError as exc:
            raise SimulationError(f"JSBSim cannot load model {model!r}: {exc} {logger.tail()}") from exc
        if not loaded:
            raise SimulationError(f"JSBSim cannot load model {model!r}: {logger.tail()}")
        fdm.set_dt(1.0 / self.rate)
        self.fdm = fdm
        self.pm = fdm.get_property_manager()

        ground = fdm.get_ground_reactions()
        self.gears = [ground.get_gear_unit(i) for i in range(ground.get_num_gear_units())]
        names = _contact_names(model_file)
        if len(names) != len(self.gears):
            raise SimulationError(
                f"JSBSim model {model!r}: {len(self.gears)} contacts loaded but {len(names)} named in {model_file}"
            )
        self.contact_names = names
        self.n_engines = fdm.get_propulsion().get_num_engines()

        # environment: flat sea-level runway, standard atmosphere (JSBSim default), no wind
        self.set("ic/lat-geod-deg", RUNWAY_LATITUDE)
        self.set("ic/long-gc-deg", RUNWAY_LONGITUDE)
        self.set("ic/psi-true-deg", RUNWAY_HEADING)
        self.set("ic/terrain-elevation-ft", 0.0)
        self.set("ic/h-agl-ft", 1000.0)
        self.set("ic/vt-fps", 100.0)
        if self.pm.hasNode("propulsion/fuel_freeze"):
            self.set("propulsion/fuel_freeze", 1.0)
        self._run_ic()

    # -- small helpers -------------------------------------------------------------------------

    def node(self, name: str) -> Any:
        node = self.pm.get_node(name)
        if node is None:
            raise SimulationError(f"JSBSim model {self.model!r} has no property {name!r}")
        return node

    def get(self, name: str) -> float:
        return float(self.fdm[name])

    def set(self, name: str, value: float) -> None:
        self.fdm[name] = float(value)

    def _run_ic(self) -> None:
        try:
            ok = self.fdm.run_ic()
        except jsbsim.BaseError as exc:
            raise SimulationError(f"JSBSim model {self.model!r} cannot be initialised: {exc}") from exc
        if not ok:
            raise SimulationError(f"JSBSim model {self.model!r} cannot be initialised: {self.logger.tail()}")

    @property
    def mass(self) -> float:
        """Current gross mass. [kg]"""
        return self.get("inertia/mass-slugs") * SLUG_TO_KG

    def contact_indices(self, names: Sequence[str]) -> list[int]:
        unknown = [n for n in names if n not in self.contact_names]
        if unknown:
            raise ParameterError(
                f"JSBSim model {self.model!r} has no contact {', '.join(map(repr, unknown))}; "
                f"its contacts are {', '.join(map(repr, self.contact_names))}"
            )
        return [self.contact_names.index(n) for n in names]

    def body_positions(self) -> FloatArray:
        """Contact points relative to the CG, body axes (x fwd, y right, z down), (n, 3). [m]"""
        cg_in = np.array([self.get("inertia/cg-x-in"), self.get("inertia/cg-y-in"), self.get("inertia/cg-z-in")])
        pos = np.empty((len(self.gears), 3))
        for i, gear in enumerate(self.gears):
            with warnings.catch_warnings():  # the bindings return a numpy.matrix
                warnings.simplefilter("ignore", PendingDeprecationWarning)
                location_in = gear.get_location()
            s_in = np.asarray(location_in, dtype=float).ravel() - cg_in
            pos[i] = (-s_in[0] * IN_TO_M, s_in[1] * IN_TO_M, -s_in[2] * IN_TO_M)
        return pos

    # -- configuration and loading -------------------------------------------------------------

    def configure(self, *, flaps: float, speedbrake: float) -> None:
        self.set("gear/gear-cmd-norm", 1.0)
        self.set("fcs/flap-cmd-norm", flaps)
        self.set("fcs/speedbrake-cmd-norm", speedbrake)
        for i in range(self.n_engines):
            self.set(f"fcs/throttle-cmd-norm[{i}]", 0.0)

    def set_mass(self, mass: float) -> None:
        """Reach ``mass``: fuel first (added in proportion to each tank's free space, removed in
        proportion to its contents), then the point masses, scaled together."""
        weight_lb = self.get("inertia/weight-lbs")
        kg_per_lb = self.mass / weight_lb
        delta_lb = mass / kg_per_lb - weight_lb
        if abs(delta_lb) <= 1e-9 * weight_lb:
            return
        tanks: list[tuple[str, float, float]] = []  # (property, contents, capacity) [lb]
        while self.pm.hasNode(f"propulsion/tank[{len(tanks)}]/contents-lbs"):
            prop = f"propulsion/tank[{len(tanks)}]/contents-lbs"
            contents = self.get(prop)
            pct = self.get(f"propulsion/tank[{len(tanks)}]/pct-full")
            tanks.append((prop, contents, contents * 100.0 / pct if pct > 0 else contents))
        fuel = sum(t[1] for t in tanks)
        free = sum(t[2] - t[1] for t in tanks)
        change = min(delta_lb, free) if delta_lb > 0 else max(delta_lb, -fuel)
        for prop, contents, capacity in tanks:
            share = (capacity - contents) / free if change > 0 else (contents / fuel if fuel > 0 else 0.0)
            self.set(prop, contents + change * share)
        remaining = delta_lb - change
        points: list[str] = []
        while self.pm.hasNode(f"inertia/pointmass-weight-lbs[{len(points)}]"):
            points.append(f"inertia/pointmass-weight-lbs[{len(points)}]")
        point = sum(self.get(m) for m in points)
        if abs(remaining) > 1e-9 * weight_lb:
            if not points or point + remaining < 0.0:
                lowest = (weight_lb - fuel - point) * kg_per_lb
                reach = f"{lowest:.6g} kg and up" if points else f"{lowest:.6g} kg to {(weight_lb + free) * kg_per_lb:.6g} kg"
                raise ParameterError(
                    f"JSBSim model {self.model!r} cannot be loaded to {mass:.6g} kg: its tanks and point masses reach {reach}"
                )
            for m in points:
                w = self.get(m)
                self.set(m, w * (point + remaining) / point if point > 0 else remaining / len(points))
        self._run_ic()
        if abs(self.mass - mass) > 1e-6 * mass:
            raise SimulationError(f"JSBSim model {self.model!r}: loaded to {self.mass:.6g} kg instead of {mass:.6g} kg")

    # -- trim, release and the run -------------------------------------------------------------

    def land(
        self, *, sink_rate: float, speed: float, mains: list[int], gear: list[int], duration: float, release_height: float
    ) -> TouchdownRun:
        positions = self.body_positions()
        gamma = -math.asin(sink_rate / speed)
        trim = self._trim(speed, gamma, sink_rate, positions, mains, release_height)

        recorder = _Recorder(self, mains, gear)
        k_td = self._correct_sink(recorder, trim, sink_rate, speed, positions, mains, release_height)
        for i in range(self.n_engines):
            self.set(f"fcs/throttle-cmd-norm[{i}]", 0.0)
        recorder.run_to(k_td + round(duration * self.rate) + 1)
        return recorder.result(positions, mains, self.mass)

    def _fly_to_touchdown(
        self,
        recorder: _Recorder,
        trim: dict[str, float],
        release_sink: float,
        max_steps: int,
        positions: FloatArray,
        mains: list[int],
        release_height: float,
    ) -> tuple[int, float]:
        """Release with CG sink ``release_sink`` and fly to the first gear contact.

        Returns its sample index and CG sink speed [m/s], or ``(-1, nan)`` when the CG climbs
        first (a bounce on another contact) or nothing touches within ``max_steps``.
        """
        dgamma = -math.asin(release_sink / trim["vt"]) - math.asin(-trim["vd"] / trim["vt"])
        self._release(trim, dgamma, positions, mains, release_height)
        recorder.start()
        k_td = recorder.run_until_touchdown(max_steps)
        return k_td, (recorder.value(k_td, _VD) * FPS_TO_MPS if k_td >= 0 else math.nan)

    def _correct_sink(
        self,
        recorder: _Recorder,
        trim: dict[str, float],
        sink_rate: float,
        speed: float,
        positions: FloatArray,
        mains: list[int],
        release_height: float,
    ) -> int:
        """Find the release sink whose first gear contact comes at ``sink_rate``; fly it.

        Secant steps on the release sink, kept inside the bracket of releases known to sink too
        little (or to bounce first) and too much. Leaves ``recorder`` holding the accepted
        descent and returns the touchdown sample index.
        """
        max_steps = math.ceil((3.0 * release_height / sink_rate + 2.0) * self.rate)
        args = (max_steps, positions, mains, release_height)
        tried: list[tuple[float, float]] = []  # (release sink, sink at first gear contact) [m/s]
        low, high = 0.0, math.inf
        release_sink = sink_rate
        for _ in range(MAX_CORRECTIONS):
            k_td, sink = self._fly_to_touchdown(recorder, trim, release_sink, *args)
            if k_td >= 0:
                if abs(sink - sink_rate) <= SINK_RATE_TOLERANCE * sink_rate:
                    return k_td
                tried.append((release_sink, sink))
                guess = release_sink + (sink_rate - sink)  # d(sink at contact)/d(release sink) ~ 1
            else:
                guess = 1.5 * release_sink
            if k_td < 0 or sink < sink_rate:
                low = release_sink
            else:
                high = release_sink
            if len(tried) >= 2 and tried[-1][1] != tried[-2][1]:
                (s0, f0), (s1, f1) = tried[-2:]
                guess = s1 + (sink_rate - f1) * (s1 - s0) / (f1 - f0)
            if not low < guess < high:
                guess = 0.5 * (low + high) if math.isfinite(high) else 1.5 * low
            guess = min(guess, 0.5 * trim["vt"])  # a release steeper than 30 deg is no landing
            if high - low <= 1e-6 * sink_rate:
                break
            release_sink = guess
        # the sink at contact jumps by one sample's deceleration where the contact sample changes:
        # accept the best release within SINK_RATE_ACCEPTANCE
        best = min(tried, key=lambda v: abs(v[1] - sink_rate), default=None)
        if best is not None and abs(best[1] - sink_rate) <= SINK_RATE_ACCEPTANCE * sink_rate:
            k_td, sink = self._fly_to_touchdown(recorder, trim, best[0], *args)
            if k_td >= 0 and abs(sink - sink_rate) <= SINK_RATE_ACCEPTANCE * sink_rate:
                return k_td
        last = f"closest {best[1]:.4g} m/s" if best else "no gear contact before the aircraft climbed"
        raise SimulationError(
            f"JSBSim model {self.model!r} at {speed:.4g} m/s: the sink rate at the first gear contact could not be "
            f"brought to {sink_rate:.4g} m/s in {MAX_CORRECTIONS} releases ({last})"
        )

    def _trim(
        self,
        speed: float,
        gamma: float,
        sink_rate: float,
        positions: FloatArray,
        mains: list[int],
        release_height: float,
    ) -> dict[str, float]:
        """Full JSBSim trim of the steady descent with the lowest main wheel near ``release_height``.

        The CG height follows from the trimmed attitude, so the trim is repeated once when the
        first estimate (level attitude on the flight path) is off by more than
        :data:`RETRIM_HEIGHT_ERROR`. Returns the trimmed body velocities [ft/s], Euler angles
        [rad], true airspeed and sink speed [m/s].
        """
        self._spin_up()
        h_cg = release_height + self._lowest_drop(0.0, gamma, positions, mains)
        state = self._trim_near(h_cg, speed, gamma, sink_rate)
        h_new = release_height + self._lowest_drop(state["phi"], state["theta"], positions, mains)
        if abs(h_new - h_cg) > RETRIM_HEIGHT_ERROR:
            state = self._trim_near(h_new, speed, gamma, sink_rate)
        return state

    def _spin_up(self) -> None:
        """Start the engines and run them for ``SPIN_UP_TIME`` at half throttle, high above the runway.

        ``init_running`` leaves an electric motor's propeller at rest, and the trim's steady-state
        thrust search (tiny time steps) cannot spin it up; a propeller left turning goes through
        ``run_ic`` unchanged.
        """
        if not self.n_engines:
            return
        self.fdm.get_propulsion().init_running(-1)
        for i in range(self.n_engines):
            self.set(f"fcs/throttle-cmd-norm[{i}]", 0.5)
        for _ in range(round(SPIN_UP_TIME * self.rate)):
            self.fdm.run()

    def _trim_near(self, h_cg: float, speed: float, gamma: float, sink_rate: float) -> dict[str, float]:
        """``do_trim(1)`` with the CG ``h_cg`` above the runway, or a little higher.

        JSBSim's trim solver fails now and then on a state next to one it trims (its axes are
        solved one after the other from mid-range controls); the trim is then retried at the
        heights of :data:`TRIM_HEIGHT_OFFSETS` above ``h_cg``.
        """
        ground = self.node("simulation/models/FGGroundReactions/enabled")
        error: Exception | None = None
        for offset in TRIM_HEIGHT_OFFSETS:
            # A disabled JSBSim model keeps its last output: compute the gear forces once high in
            # the air (all zero) before switching the ground reactions off for the trim, whose
            # trial attitudes could otherwise put a wheel into the runway.
            self.set("ic/h-agl-ft", 1000.0)
            self._run_ic()
            ground.set_double_value(0.0)
            self.set("ic/h-agl-ft", (h_cg + offset) / FT_TO_M)
            self.set("ic/vt-fps", speed / FPS_TO_MPS)
            self.set("ic/beta-rad", 0.0)
            self.set("ic/phi-rad", 0.0)
            self.set("ic/psi-true-deg", RUNWAY_HEADING)
            self.set("ic/alpha-rad", 0.0)
            self.set("ic/gamma-rad", gamma)
            for rate_name in ("ic/p-rad_sec", "ic/q-rad_sec", "ic/r-rad_sec"):
                self.set(rate_name, 0.0)
            try:
                self._run_ic()
                self.fdm.do_trim(1)
            except jsbsim.BaseError as exc:
                error = exc
                continue
            finally:
                ground.set_double_value(1.0)
            if self.get("forces/fbz-gear-lbs") != 0.0:  # pragma: no cover - guarded by the run_ic above
                raise SimulationError(f"JSBSim model {self.model!r}: gear forces acted during the trim")
            return {
                "u": self.get("velocities/u-fps"),
                "v": self.get("velocities/v-fps"),
                "w": self.get("velocities/w-fps"),
                "phi": self.get("attitude/phi-rad"),
                "theta": self.get("attitude/theta-rad"),
                "psi": self.get("attitude/psi-rad"),
                "vt": self.get("velocities/vt-fps") * FPS_TO_MPS,
                "vd": self.get("velocities/v-down-fps") * FPS_TO_MPS,
            }
        raise SimulationError(
            f"JSBSim cannot trim model {self.model!r} in a steady descent at {speed:.4g} m/s true airspeed "
            f"and {sink_rate:.4g} m/s sink (gamma {math.degrees(gamma):.3g} deg, flaps "
            f"{self.get('fcs/flap-cmd-norm'):.3g}, {self.mass:.6g} kg): {error}"
        )

    @staticmethod
    def _lowest_drop(phi: float, theta: float, positions: FloatArray, mains: list[int]) -> float:
        """Largest depth of a main contact below the CG. [m]"""
        return float(np.max(_down_component(phi, theta, *positions[mains].T)))

    def _release(
        self, trim: dict[str, float], dgamma: float, positions: FloatArray, mains: list[int], release_height: float
    ) -> None:
        theta = trim["theta"] + dgamma
        h_cg = release_height + self._lowest_drop(trim["phi"], theta, positions, mains)
        drops = _down_component(trim["phi"], theta, *positions.T)
        lowest = int(np.argmax(drops))
        if h_cg - drops[lowest] <= 0.0:
            raise SimulationError(
                f"JSBSim model {self.model!r}: contact {self.contact_names[lowest]!r} would start below the runway "
                f"with the main wheels {release_height} m above it"
            )
        self.set("ic/h-agl-ft", h_cg / FT_TO_M)
        self.set("ic/phi-rad", trim["phi"])
        self.set("ic/theta-rad", theta)
        self.set("ic/psi-true-rad", trim["psi"])
        self.set("ic/u-fps", trim["u"])
        self.set("ic/v-fps", trim["v"])
        self.set("ic/w-fps", trim["w"])
        for rate_name in ("ic/p-rad_sec", "ic/q-rad_sec", "ic/r-rad_sec"):
            self.set(rate_name, 0.0)
        self._run_ic()


class _Recorder:
    """Steps JSBSim and stores the raw (JSBSim-unit) state of every sample."""

    def __init__(self, sim: _Simulation, mains: list[int], touching: list[int]) -> None:
        self.sim = sim
        self.mains = mains
        self.gear = touching  # the gear contacts whose first weight is the touchdown
        getters: list[Callable[[], float]] = [sim.node(name).get_double_value for name in _STATE_PROPERTIES]
        throttle = "fcs/throttle-pos-norm"
        getters.append(sim.node(throttle).get_double_value if sim.n_engines else (lambda: 0.0))
        for i, gear in enumerate(sim.gears):
            getters.append(sim.node(f"gear/unit[{i}]/WOW").get_double_value)
            getters.append(sim.node(f"gear/unit[{i}]/compression-ft").get_double_value)
            getters.extend((gear.get_body_x_force, gear.get_body_y_force, gear.get_body_z_force))
        self.getters = getters
        self.width = len(getters)
        self.gear_wow = [_N_STATE + _PER_CONTACT * i for i in touching]
        self.data = array("d")

    def start(self) -> None:
        """Forget the record and store the released state as sample 0."""
        self.data = array("d")
        self.data.extend([g() for g in self.getters])

    @property
    def n(self) -> int:
        return len(self.data) // self.width

    def value(self, k: int, column: int) -> float:
        return self.data[k * self.width + column]

    def run_until_touchdown(self, max_steps: int) -> int:
        """Step until a landing gear bears weight: its sample index; -1 if the CG climbs first (a bounce
        on another contact, or a float) or after ``max_steps``."""
        fdm_run = self.sim.fdm.run
        getters = self.getters
        extend = self.data.extend
        width = self.width
        gear_wow = self.gear_wow
        for _ in range(max_steps):
            fdm_run()
            row = [g() for g in getters]
            extend(row)
            if any(row[c] for c in gear_wow):
                return len(self.data) // width - 1
            if row[_VD] < 0.0:
                return -1
        return -1

    def run_to(self, n_samples: int) -> None:
        """Step until the record holds ``n_samples`` samples."""
        fdm_run = self.sim.fdm.run
        getters = self.getters
        extend = self.data.extend
        for _ in range(n_samples - self.n):
            fdm_run()
            extend([g() for g in getters])

    def result(self, positions: FloatArray, mains: list[int], mass: float) -> TouchdownRun:
        sim = self.sim
        fs = sim.rate
        raw = np.frombuffer(self.data, dtype=np.float64).reshape(-1, self.width)
        n = raw.shape[0]
        t = np.arange(n) / fs
        phi, theta = raw[:, _PHI], raw[:, _THETA]
        p, q, r = raw[:, _P], raw[:, _Q], raw[:, _R]
        vd = raw[:, _VD] * FPS_TO_MPS

        contacts: dict[str, ContactRun] = {}
        first_main = first_gear = n
        for i, name in enumerate(sim.contact_names):
            c0 = _N_STATE + _PER_CONTACT * i
            wow = raw[:, c0] != 0.0
            fx, fy, fz = (raw[:, c0 + j] * LBF_TO_N for j in (2, 3, 4))
            force = -_down_component(phi, theta, fx, fy, fz)
            x, y, z = positions[i]
            hits = np.flatnonzero(wow)
            if hits.size:
                k0 = int(hits[0])
                # body velocity of the contact point relative to the CG: (p, q, r) x (x, y, z)
                vx, vy, vz = q[k0] * z - r[k0] * y, r[k0] * x - p[k0] * z, p[k0] * y - q[k0] * x
                contact_sink = float(vd[k0] + _down_component(phi[k0], theta[k0], vx, vy, vz))
                first_time = k0 / fs
                rise = _first_peak(force[k0:])
                rise_time = rise / fs if rise >= 0 else math.nan
                if i in mains:
                    first_main = min(first_main, k0)
                if i in self.gear:
                    first_gear = min(first_gear, k0)
            else:
                contact_sink, first_time, rise_time = math.nan, math.nan, math.nan
            contacts[name] = ContactRun(
                name=name,
                position=(float(x), float(y), float(z)),
                wow=wow,
                force=force,
                compression=raw[:, c0 + 1] * FT_TO_M,
                first_contact_time=first_time,
                contact_sink_rate=contact_sink,
                force_rise_time=rise_time,
            )
        if first_main >= n:  # pragma: no cover - land() only records after a main contact
            raise SimulationError(f"JSBSim model {sim.model!r}: no main-wheel contact in the record")
        return TouchdownRun(
            model=sim.model,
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


def _first_peak(force: FloatArray) -> int:
    """Index of the first local maximum of ``force`` (the first sample followed by a drop), or -1."""
    drops = np.flatnonzero(np.diff(force) < 0.0)
    return int(drops[0]) if drops.size else -1
