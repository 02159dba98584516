"""The JSBSim session of a touchdown run: one loaded model, its trim, release and recorded descent.

:class:`_Simulation` loads a model, configures it (gear, flaps, speed brake, mass), trims the
steady descent, corrects the release until the sink rate at the first gear contact is the one
asked, and flies the rollout; :class:`_Recorder` steps JSBSim and stores the raw samples that
:func:`gearmon.sim.touchdown_run.convert_record` turns into SI. JSBSim works in its own units
(ft, lbf, slug, ft/s, inches in the structural frame: x aft, y right, z up); property names carry
them (``h-agl-ft``, ``fwz-aero-lbs``), and a non-SI value is converted where it is read or written
here, so arguments and results are SI (m, m/s, kg, rad) with the factors of
:mod:`gearmon.core.units`. With :mod:`gearmon.sim.touchdown` this is where gearmon imports
:mod:`jsbsim`; the entry point is :func:`gearmon.sim.touchdown.run_touchdown`.
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from array import array
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import jsbsim
import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, SimulationError
from gearmon.core.units import FPS_TO_MPS, FT_TO_M, IN_TO_M, SLUG_TO_KG
from gearmon.sim.touchdown_run import (
    _N_STATE,
    _PER_CONTACT,
    _STATE_PROPERTIES,
    _VD,
    TouchdownRun,
    _down_component,
    convert_record,
)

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
        """The record in SI (:func:`gearmon.sim.touchdown_run.convert_record`)."""
        sim = self.sim
        return convert_record(
            self.data,
            self.width,
            model=sim.model,
            fs=sim.rate,
            contact_names=sim.contact_names,
            positions=positions,
            mains=mains,
            gear=self.gear,
            mass=mass,
        )
