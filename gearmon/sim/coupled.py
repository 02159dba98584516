"""The coupled world's JSBSim session: JSBSim flies the airframe, gearmon's legs carry it.

:func:`run_coupled` flies the descent, the touchdown and the rollout as :func:`gearmon.sim.touchdown.run_touchdown`
does (same trim, release, sink-rate correction and free run), on the model of
:mod:`gearmon.sim.coupled_model`: JSBSim integrates the airframe (its 6-DOF rigid body, inertia,
aerodynamics, lift, ground effect, engines) without the struts' contacts, and at every JSBSim
step gearmon

1. reads the airframe's state (CG height, NED velocity, attitude, body rates) and from it each
   strut's attachment point: its height ``h_a = h_cg - d(R r)`` and vertical velocity
   ``-(v_d + d(R (w x r)))`` (``r`` the point in body axes, ``R`` body to NED, ``d`` the down
   component), its acceleration from the last two steps;
2. integrates each leg (:func:`gearmon.core.leg.advance`: unsprung mass, unilateral tire, oleo,
   stops) over the step, RK4 substeps, the attachment point moving as read;
3. returns the step's mean strut force to JSBSim as the external force at the strut's contact
   point (vertical) and the tire's rolling resistance ``ROLLING_RESISTANCE x F_tire`` along the
   runway, then steps JSBSim.

The strut forces are held over each JSBSim step and are the legs' step means, so the airframe
receives exactly the impulse the legs gave; the coupling lags by the extrapolation of the
attachment over one step (docs/simulate.md: halving the step moves the peaks by < 0.1 %).
JSBSim's mass is the landing mass less the unsprung masses, which only gearmon integrates
(vertically; their horizontal inertia is neglected, under 3 % of the airframe's).

With :mod:`gearmon.sim.jsbsim_session` and :mod:`gearmon.sim.touchdown`, one of the modules of
gearmon that import :mod:`jsbsim`; JSBSim's units are converted here (ft, lbf, slug).
"""

from __future__ import annotations

import contextlib
import math
import tempfile
from array import array
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

import jsbsim
import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, SimulationError
from gearmon.core.leg import Leg, LegState, StepResult, advance, hanging, substeps_for
from gearmon.core.units import FPS_TO_MPS, FT_TO_M, IN_TO_M, LBF_TO_N, SLUG_TO_KG, STANDARD_GRAVITY
from gearmon.sim.coupled_model import coupled_model, roll_property, strut_property
from gearmon.sim.jsbsim_session import _DiscardingLogger, _Recorder, _Simulation
from gearmon.sim.touchdown import LANDING_CONFIGS, MIN_RATE
from gearmon.sim.touchdown_run import _VD

__all__ = [
    "COUPLED_PROPERTIES",
    "LEG_COLUMNS",
    "ROLLING_RESISTANCE",
    "ROLL_VELOCITY",
    "CoupledRaw",
    "coupled_session",
    "run_coupled",
]

#: Rolling resistance of a tire on a dry runway, a fraction of its load. [-]
ROLLING_RESISTANCE = 0.02
#: Velocity scale of the rolling resistance's sign, ``tanh(v / ROLL_VELOCITY)``. [m/s]
ROLL_VELOCITY = 0.1

#: JSBSim's integrators in the coupled world (``simulation/integrator/...``; 3 Adams-Bashforth 2,
#: 4 Adams-Bashforth 3): the angular rate by AB2 like the velocity, so that one correction of the
#: commanded force gives both the legs' impulse, and the attitude by AB2 (JSBSim's default, the
#: rectangular rule, leaves a first-order error in the nose's contact: docs/simulate.md, the
#: coupled world's step check).
INTEGRATORS = {
    "simulation/integrator/rate/translational": 3.0,
    "simulation/integrator/rate/rotational": 3.0,
    "simulation/integrator/position/translational": 4.0,
    "simulation/integrator/position/rotational": 3.0,
}

#: The airframe's total non-gravitational force [lbf] and angular accelerations [rad/s^2], read at
#: every step to predict the attachment points.
_ACCELERATIONS = (
    "forces/fbx-total-lbs",
    "forces/fby-total-lbs",
    "forces/fbz-total-lbs",
    "accelerations/pdot-rad_sec2",
    "accelerations/qdot-rad_sec2",
    "accelerations/rdot-rad_sec2",
)
#: Properties recorded after every step beside the touchdown record's (JSBSim units).
COUPLED_PROPERTIES = (
    "velocities/v-north-fps",
    "velocities/v-east-fps",
    "velocities/u-fps",
    "velocities/v-fps",
    "velocities/w-fps",
    *_ACCELERATIONS,
    "accelerations/a-pilot-x-ft_sec2",
    "accelerations/a-pilot-y-ft_sec2",
    "accelerations/a-pilot-z-ft_sec2",
    "forces/fbx-aero-lbs",
    "forces/fby-aero-lbs",
    "forces/fbz-aero-lbs",
    "forces/fbx-prop-lbs",
    "forces/fby-prop-lbs",
    "forces/fbz-prop-lbs",
    "moments/l-aero-lbsft",
    "moments/m-aero-lbsft",
    "moments/n-aero-lbsft",
    "moments/l-prop-lbsft",
    "moments/m-prop-lbsft",
    "moments/n-prop-lbsft",
    "accelerations/gravity-ft_sec2",
    "velocities/pi-rad_sec",
    "velocities/qi-rad_sec",
    "velocities/ri-rad_sec",
    "accelerations/pidot-rad_sec2",
    "accelerations/qidot-rad_sec2",
    "accelerations/ridot-rad_sec2",
    "moments/l-total-lbsft",
    "moments/m-total-lbsft",
    "moments/n-total-lbsft",
)
#: Per leg, after the properties: SI values at the row's time (forces: the means of the step from it;
#: ``hanging`` 1 while the leg hangs rigidly topped out, :func:`gearmon.core.leg.advance`).
LEG_COLUMNS = (
    "strut_force",
    "tire_force",
    "stroke",
    "stroke_rate",
    "acceleration",
    "y",
    "ydot",
    "h_a",
    "v_a",
    "damper_work",
    "friction_work",
    "tire_work",
    "stop_work",
    "roll_force",
    "v_north",
    "hanging",
)
_KINEMATICS = (
    "position/h-agl-ft",
    "velocities/v-north-fps",
    "velocities/v-east-fps",
    "velocities/v-down-fps",
    "attitude/phi-rad",
    "attitude/theta-rad",
    "attitude/psi-rad",
    "velocities/p-rad_sec",
    "velocities/q-rad_sec",
    "velocities/r-rad_sec",
)


def _body_to_ned(phi: float, theta: float, psi: float) -> tuple[tuple[float, float, float], ...]:
    """Rotation matrix body -> NED of the Euler angles (rows: N, E, D). [-]"""
    cf, sf, ct, st, cp, sp = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    return (
        (ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp),
        (ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp),
        (-st, sf * ct, cf * ct),
    )


def _snapshot(st: LegState) -> tuple[float, ...]:
    """A leg's state and energy account now, in ``LEG_COLUMNS``' order of them. [SI]"""
    return (st.y, st.ydot, st.damper_work, st.friction_work, st.tire_work, st.stop_work, float(st.hanging))


class CoupledRaw:
    """The raw record of a coupled run: the touchdown record's columns, the coupled properties and
    the legs' columns, row after row (:func:`gearmon.sim.coupled_landing.coupled_run` converts it)."""

    def __init__(
        self,
        data: array[float],
        width: int,
        base_width: int,
        legs: tuple[Leg, ...],
        positions: FloatArray,
        sim: _Simulation,
        mass: float,
        inertia: FloatArray,
        touchdown_index: int,
        kept: tuple[str, ...],
    ) -> None:
        self.data, self.width, self.base_width = data, width, base_width
        self.legs, self.positions, self.mass, self.inertia = legs, positions, mass, inertia
        self.model, self.fs = sim.model, sim.rate
        self.contact_names, self.contact_positions = list(sim.contact_names), sim.body_positions()
        self.touchdown_index, self.kept_contacts = touchdown_index, kept
        self.release_sink = math.nan  # the CG sink speed the airframe was released at [m/s]
        self.cg_structure = (math.nan, math.nan, math.nan)  # the CG in JSBSim's structural frame [m]


class _CoupledRecorder(_Recorder):
    """Steps JSBSim and gearmon's legs together and stores both sides' samples.

    JSBSim propagates its state with the accelerations computed at the end of the previous step,
    so a force set before :meth:`jsbsim.FGFDMExec.run` acts over the step after it: the legs are
    therefore integrated one step ahead of the airframe, over ``[t_k+1, t_k+2]`` while JSBSim flies
    ``[t_k, t_k+1]``, from the attachment points' motion at ``t_k + 1`` as JSBSim's own accelerations
    predict it. JSBSim's Adams-Bashforth 2 then steps the airframe by ``(3 F_k - F_k-1) / 2``: the
    force commanded is the one whose AB2 step is the legs' mean force of the step. A row of the
    record holds the airframe at ``t_j`` with JSBSim's accelerations there, and the legs at ``t_j``
    with their mean forces over ``[t_j, t_j+1]``.
    """

    def __init__(self, sim: _CoupledSimulation, gear: list[int]) -> None:
        super().__init__(sim, [], [])
        self.csim = sim
        self.base_width = self.width
        self.getters += [sim.node(name).get_double_value for name in COUPLED_PROPERTIES]
        self.width = len(self.getters) + len(LEG_COLUMNS) * len(sim.legs)
        self.kin: list[Callable[[], float]] = [sim.node(name).get_double_value for name in _KINEMATICS]
        self.acc: list[Callable[[], float]] = [sim.node(name).get_double_value for name in _ACCELERATIONS]
        self.leg_gear = gear
        self.substeps = [substeps_for([leg], 1.0 / sim.rate) for leg in sim.legs]
        self.states: list[LegState] = []
        self.ahead: list[StepResult] = []  # the legs' last step, which ends one step ahead of JSBSim
        self.previous_acc: list[float] = []  # the attachments' accelerations at the last step [m/s^2]
        self.commanded: list[float] = []  # the forces last commanded to JSBSim [N]
        self.commanded_roll: list[float] = []
        self.touched = False
        self.first_contact: list[int] = []  # each leg's first sample with its tire loaded, -1 before

    def _kinematics(self) -> tuple[list[float], list[float], list[float], list[float]]:
        """Each strut's attachment now: height [m], vertical velocity and acceleration (up) [m/s],
        [m/s^2] (JSBSim's accelerations at this state) and north velocity [m/s]."""
        h, vn, _, vd, phi, theta, psi, p, q, r = (g() for g in self.kin)
        fx, fy, fz, pd, qd, rd = (g() for g in self.acc)
        scale = LBF_TO_N / self.csim.airframe_mass
        fx, fy, fz = fx * scale, fy * scale, fz * scale
        h *= FT_TO_M
        vn, vd = vn * FPS_TO_MPS, vd * FPS_TO_MPS
        rot = _body_to_ned(phi, theta, psi)
        (n0, n1, n2), _, (d0, d1, d2) = rot
        heights, ups, accels, norths = [], [], [], []
        for x, y, z in self.csim.positions:
            wx, wy, wz = q * z - r * y, r * x - p * z, p * y - q * x  # w x r, body axes
            # specific force at the point: f + w' x r + w x (w x r)
            ax = fx + (qd * z - rd * y) + (q * wz - r * wy)
            ay = fy + (rd * x - pd * z) + (r * wx - p * wz)
            az = fz + (pd * y - qd * x) + (p * wy - q * wx)
            heights.append(h - (d0 * x + d1 * y + d2 * z))
            ups.append(-(vd + d0 * wx + d1 * wy + d2 * wz))
            accels.append(-(d0 * ax + d1 * ay + d2 * az) - STANDARD_GRAVITY)
            norths.append(vn + n0 * wx + n1 * wy + n2 * wz)
        return heights, ups, accels, norths

    def start(self) -> None:
        """The legs hanging topped out below the released airframe, advanced over the first step; sample 0."""
        sim = self.csim
        dt = 1.0 / sim.rate
        heights, ups, accels, norths = self._kinematics()
        self.states = [hanging(leg, h) for leg, h in zip(sim.legs, heights, strict=True)]
        for state, v in zip(self.states, ups, strict=True):
            state.ydot = v
        self.previous_acc = accels
        self.commanded = [-leg.m * STANDARD_GRAVITY for leg in sim.legs]
        self.commanded_roll = [0.0] * len(sim.legs)
        self.touched = False
        self.first_contact = [-1] * len(sim.legs)
        before = [_snapshot(st) for st in self.states]
        self.ahead = advance(sim.legs, self.states, heights, ups, accels, dt, self.substeps)
        self.data = array("d")
        self.data.extend([g() for g in self.getters])
        self.data.extend(self._leg_row(before, self.ahead, heights, ups, norths, [0.0] * len(sim.legs), None))

    def _leg_row(
        self,
        states: list[tuple[float, ...]],
        results: list[StepResult],
        heights: list[float],
        ups: list[float],
        norths: list[float],
        rolls: list[float],
        last: list[StepResult] | None,
    ) -> list[float]:
        """The legs' columns of one row: state at the row's time, forces of the step from it."""
        row: list[float] = []
        for i, (leg, st, res, h, v, vn) in enumerate(zip(self.csim.legs, states, results, heights, ups, norths, strict=True)):
            accel = last[i].acceleration if last is not None else -(res.strut_force) / leg.m
            y, ydot, damper, friction, tire, stop, hang = st
            row += [res.strut_force, res.tire_force, y - h, ydot - v, accel, y, ydot, h, v,
                    damper, friction, tire, stop, rolls[i], vn, hang]  # fmt: skip
        return row

    def _step(self) -> None:
        sim = self.csim
        dt = 1.0 / sim.rate
        heights, ups, accels, norths = self._kinematics()
        # the attachments at t_k+1: JSBSim's AB2 step of this state's accelerations
        eff = [1.5 * a - 0.5 * p for a, p in zip(accels, self.previous_acc, strict=True)]
        self.previous_acc = accels
        h1 = [h + v * dt + 0.5 * a * dt * dt for h, v, a in zip(heights, ups, eff, strict=True)]
        v1 = [v + a * dt for v, a in zip(ups, eff, strict=True)]
        last = self.ahead
        before = [_snapshot(st) for st in self.states]  # the legs at t_k+1
        results = advance(sim.legs, self.states, h1, v1, eff, dt, self.substeps)
        self.ahead = results
        rolls = []
        for i, (res, vn) in enumerate(zip(results, norths, strict=True)):
            roll = ROLLING_RESISTANCE * res.tire_force * math.tanh(vn / ROLL_VELOCITY)
            rolls.append(roll)
            # JSBSim's AB2 steps the airframe by (3 F_k - F_k-1) / 2: command the force whose AB2
            # step is the legs' mean force of the step
            self.commanded[i] = (res.strut_force + 0.5 * self.commanded[i]) / 1.5
            self.commanded_roll[i] = (roll + 0.5 * self.commanded_roll[i]) / 1.5
            sim.strut_nodes[i].set_double_value(self.commanded[i] / LBF_TO_N)
            sim.roll_nodes[i].set_double_value(self.commanded_roll[i] / LBF_TO_N)
            if i in self.leg_gear and last[i].tire_force_end > 0.0:
                self.touched = True
                if self.first_contact[i] < 0:
                    self.first_contact[i] = self.n
        sim.fdm.run()
        self.data.extend([g() for g in self.getters])
        self.data.extend(self._leg_row(before, results, h1, v1, norths, rolls, last))

    def run_until_touchdown(self, max_steps: int) -> int:
        """Step until a strut's tire bears load: its sample index; -1 if the CG climbs first or after ``max_steps``."""
        for _ in range(max_steps):
            self._step()
            k = len(self.data) // self.width - 1
            if self.touched:
                return k
            if self.value(k, _VD) < 0.0:
                return -1
        return -1

    def run_to(self, n_samples: int) -> None:
        """Step until the record holds ``n_samples`` samples."""
        for _ in range(n_samples - self.n):
            self._step()

    def run_records(self, record: int, last: int) -> None:
        """Step until every leg has ``record`` samples after its first contact, or to ``last`` samples."""
        self.run_to(min(max(self.first_contact) + record + 1, last))
        while self.n < last and not all(0 <= k and k + record < self.n for k in self.first_contact):
            self._step()


class _CoupledSimulation(_Simulation):
    """A loaded coupled model (:mod:`gearmon.sim.coupled_model`) and gearmon's legs under it."""

    def __init__(
        self,
        model: str,
        root: Path,
        rate: float,
        logger: _DiscardingLogger,
        legs: Sequence[Leg],
        structure: Sequence[tuple[float, float, float]],
    ) -> None:
        super().__init__(model, root, rate, logger)
        self.legs = tuple(legs)
        self.structure = np.asarray(structure, dtype=float)
        self.strut_nodes = [self.node(strut_property(i)) for i in range(len(self.legs))]
        self.roll_nodes = [self.node(roll_property(i)) for i in range(len(self.legs))]
        self.positions = self.strut_positions()
        for prop, value in INTEGRATORS.items():
            self.set(prop, value)
        self.release_sink = math.nan

    def strut_positions(self) -> FloatArray:
        """The struts' contact points relative to the CG, body axes (x fwd, y right, z down). [m]"""
        cg = np.array([self.get("inertia/cg-x-in"), self.get("inertia/cg-y-in"), self.get("inertia/cg-z-in")]) * IN_TO_M
        s = self.structure - cg
        return np.column_stack([-s[:, 0], s[:, 1], -s[:, 2]])

    def ready(self) -> None:
        """After the mass is set: the struts' positions about the CG it gives, the airframe's mass
        and the legs' hanging forces (the state every coupled run starts from)."""
        self.positions = self.strut_positions()
        self.airframe_mass = self.mass
        self.hang_forces()

    def hang_forces(self) -> None:
        """The legs' force in the air: each unsprung weight pulls its attachment down."""
        for leg, strut, roll in zip(self.legs, self.strut_nodes, self.roll_nodes, strict=True):
            strut.set_double_value(-leg.m * STANDARD_GRAVITY / LBF_TO_N)
            roll.set_double_value(0.0)

    def inertia(self) -> FloatArray:
        """The airframe's inertia tensor about the CG, body axes (x fwd, y right, z down). [kg m^2]"""
        f = SLUG_TO_KG * FT_TO_M**2
        ixx, iyy, izz = (self.get(f"inertia/i{a}{a}-slugs_ft2") for a in "xyz")
        ixy, ixz, iyz = (self.get(f"inertia/i{a}-slugs_ft2") for a in ("xy", "xz", "yz"))
        return f * np.array([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]])

    def _release(self, trim, dgamma, positions, mains, release_height):  # type: ignore[no-untyped-def]
        """As the base's, the legs' hanging forces set first (the IC's accelerations include them)."""
        self.hang_forces()
        super()._release(trim, dgamma, positions, mains, release_height)

    def _fly_to_touchdown(self, recorder, trim, release_sink, max_steps, positions, mains, release_height):  # type: ignore[no-untyped-def]
        """As the base's; remembers the release flown (the last one is the run's). [m/s]"""
        self.release_sink = release_sink
        return super()._fly_to_touchdown(recorder, trim, release_sink, max_steps, positions, mains, release_height)

    def land_coupled(
        self,
        *,
        sink_rate: float,
        speed: float,
        gear: list[int],
        mains: list[int],
        duration: float,
        release_height: float,
        release_sink: float | None = None,
        late_margin: float = 0.0,
    ) -> CoupledRaw:
        self.ready()
        positions = self.positions
        gamma = -math.asin(sink_rate / speed)
        trim = self._trim(speed, gamma, sink_rate, positions, mains, release_height)
        recorder = _CoupledRecorder(self, gear)
        if release_sink is None:
            k_td = self._correct_sink(recorder, trim, sink_rate, speed, positions, mains, release_height)
        else:  # a release given (a run repeated at another rate): flown as it is
            max_steps = math.ceil((3.0 * release_height / sink_rate + 2.0) * self.rate)
            k_td, _ = self._fly_to_touchdown(recorder, trim, release_sink, max_steps, positions, mains, release_height)
            if k_td < 0:
                raise SimulationError(f"JSBSim model {self.model!r}: no tire touched after the release at {release_sink} m/s")
        for i in range(self.n_engines):
            self.set(f"fcs/throttle-cmd-norm[{i}]", 0.0)
        record = round(duration * self.rate)
        recorder.run_records(record, k_td + record + round(late_margin * self.rate) + 1)
        raw = CoupledRaw(
            recorder.data,
            recorder.width,
            recorder.base_width,
            self.legs,
            positions,
            self,
            self.mass,
            self.inertia(),
            k_td,
            tuple(self.contact_names),
        )
        raw.release_sink = self.release_sink
        raw.cg_structure = tuple(self.get(f"inertia/cg-{a}-in") * IN_TO_M for a in "xyz")  # type: ignore[assignment]
        return raw


def run_coupled(
    model: str,
    *,
    legs: Sequence[Leg],
    strut_contacts: Sequence[str],
    main_contacts: Sequence[str],
    sink_rate: float,
    mass: float,
    speed: float | None = None,
    aircraft_path: str | Path | None = None,
    duration: float = 15.0,
    rate: float = 1000.0,
    release_height: float = 0.5,
    release_sink: float | None = None,
    late_margin: float = 0.0,
) -> CoupledRaw:
    """Fly one coupled landing of a JSBSim model on gearmon's legs (see the module notes).

    Parameters
    ----------
    model : str
        JSBSim model name. [-]
    legs : sequence of Leg
        One per strut, in the order of ``strut_contacts``. [-]
    strut_contacts : sequence of str
        The JSBSim contacts the legs replace. [-]
    main_contacts : sequence of str
        Those of the main gear (the release height is the lowest main wheel's). [-]
    sink_rate : float
        CG sink speed at the first tire contact. [m/s]
    mass : float
        Landing mass, unsprung masses included. [kg]
    speed : float, optional
        Approach true airspeed (default: the model's landing configuration). [m/s]
    aircraft_path : str or pathlib.Path, optional
        Folder holding ``<model>/<model>.xml``; None: JSBSim's bundled aircraft. [-]
    duration : float
        Record length after each strut's first contact. [s]
    rate : float
        JSBSim and coupling rate, >= 500. [Hz]
    release_height : float
        Lowest main wheel's height at release. [m]
    release_sink : float, optional
        Fly this release's CG sink speed as it is, without the sink-rate correction (the same
        landing at another ``rate``: ``CoupledRaw.release_sink`` of the first run). [m/s]
    late_margin : float
        How much longer than ``duration`` after the first contact the run waits for the last strut's
        contact and record (a nose that touches seconds after the mains). [s]
    """
    if rate < MIN_RATE or not math.isfinite(rate):
        raise ParameterError(f"rate must be at least {MIN_RATE:g} Hz, got {rate!r} Hz")
    if not (math.isfinite(sink_rate) and sink_rate > 0 and math.isfinite(duration) and duration > 0):
        raise ParameterError(f"sink rate and duration must be positive, got {sink_rate!r} m/s and {duration!r} s")
    unknown = [c for c in main_contacts if c not in strut_contacts]
    if unknown:
        raise ParameterError(f"main contacts {unknown} are not among the struts' {list(strut_contacts)}")
    config = LANDING_CONFIGS.get(model)
    with coupled_session(model, aircraft_path, strut_contacts, rate, legs) as sim:
        sim.configure(flaps=config.flaps if config else 0.0, speedbrake=config.speedbrake if config else 0.0)
        default_mass = sim.mass
        sim.set_mass(mass - sum(leg.m for leg in legs))
        if speed is None:
            if config is None:
                raise ParameterError(f"no default approach speed for JSBSim model {model!r}; pass speed")
            speed = config.speed * math.sqrt(sim.mass / default_mass)
        index = {c: i for i, c in enumerate(strut_contacts)}
        return sim.land_coupled(
            sink_rate=sink_rate,
            speed=speed,
            gear=list(range(len(legs))),
            mains=[index[c] for c in main_contacts],
            duration=duration,
            release_height=release_height,
            release_sink=release_sink,
            late_margin=late_margin,
        )


@contextlib.contextmanager
def coupled_session(
    model: str, aircraft_path: str | Path | None, strut_contacts: Sequence[str], rate: float, legs: Sequence[Leg]
) -> Iterator[_CoupledSimulation]:
    """The coupled model of ``model`` (:mod:`gearmon.sim.coupled_model`, in a temporary folder) loaded
    at ``rate`` [Hz] with ``legs`` under it, JSBSim's console silenced, for the ``with`` block."""
    jsb_root = Path(jsbsim.get_default_root_dir())
    source_root = Path(aircraft_path).expanduser().resolve() if aircraft_path is not None else jsb_root / "aircraft"
    model_file = source_root / model / f"{model}.xml"
    if not model_file.is_file():
        raise SimulationError(f"unknown JSBSim model {model!r}: no {model_file}")
    logger = _DiscardingLogger()
    previous = jsbsim.get_logger()
    jsbsim.set_logger(logger)
    try:
        with tempfile.TemporaryDirectory(prefix="gearmon-coupled-") as tmp:
            generated = coupled_model(model_file, strut_contacts, None, Path(tmp))
            yield _CoupledSimulation(model, generated.root, rate, logger, legs, generated.structure)
    finally:
        jsbsim.set_logger(previous)
