"""JSBSim touchdown runs: :func:`run_touchdown`, the entry point of gearmon's JSBSim adapter.

:func:`run_touchdown` checks its arguments, silences JSBSim's console and flies one aircraft model
through a steady descent onto a flat sea-level runway, recording the touchdown and the rollout at
the JSBSim rate; the landing configurations it defaults to are :data:`LANDING_CONFIGS`. Arguments
and results are SI (m, m/s, kg, Hz): JSBSim's ft, lbf and slug are converted at the edge, in
:mod:`gearmon.sim.jsbsim_session` (the session: load, trim, release, run) and
:mod:`gearmon.sim.touchdown_run` (the results :class:`TouchdownRun` and :class:`ContactRun`, the
record's conversion to SI), whose public names this module re-exports. Only these modules of
gearmon import :mod:`jsbsim`.

Notes
-----
Method of :func:`run_touchdown`, in order (measured figures: docs/simulate.md):

1. **Environment.** Flat runway at sea level (45 deg N, where JSBSim's gravity less the
   Earth-rotation term equals standard gravity, so nz reads 1.0 in steady level flight), heading
   north, standard atmosphere, no wind. JSBSim's console output is silenced: debug level 0 and,
   for the duration of the call, a logger that discards its messages (the last ones go into
   error messages).
2. **Configuration.** Gear down, flaps as given or the landing setting, speed brake per
   :data:`LANDING_CONFIGS`, fuel frozen (``propulsion/fuel_freeze``) so the mass stays constant,
   the requested mass: fuel is added in proportion to each tank's free space (or removed in
   proportion to its contents), and what the tanks cannot take is put on the point masses, scaled
   together. The engines are started and run for ``SPIN_UP_TIME`` at half throttle high above the
   runway, so that propellers turn when the trim looks for their steady thrust.
3. **Trim.** ``FGTrim`` full trim (``do_trim(1)``: alpha, throttle, pitch trim, roll, aileron,
   rudder) of a steady straight descent at the true airspeed ``speed`` along
   ``gamma = -asin(sink_rate / speed)`` at the requested weight, with the CG at the height that
   puts the lowest main wheel ``release_height`` above the runway at the trimmed attitude, i.e. in
   the ground effect the aircraft meets there. The ground reactions are switched off during the
   trim only, so that its trial attitudes cannot strike the runway. Where JSBSim's trim solver
   fails it is retried up to 1 m higher (``TRIM_HEIGHT_OFFSETS``; the solver fails now and then
   next to states it trims); if it fails at all of them, :class:`SimulationError` names the model,
   speed and sink rate.
4. **Release.** The trimmed body velocities (hence airspeed, alpha, sideslip), attitude and
   controls are released with zero body rates and the lowest main wheel exactly
   ``release_height`` above the runway.
5. **Sink-rate correction.** A trimmed descent does not quite hold its sink rate to the ground:
   the ground effect grows on the way down (more lift, less induced drag), and on models whose
   nose wheel hangs lower than the mains the nose wheel touches first and brakes the CG before
   the mains touch, so the sink rate is taken at the first gear contact, the usual definition, not
   at the first main-wheel contact. The initial vertical speed is therefore corrected: the released
   state is rotated in pitch by ``dgamma`` (same airspeed, alpha, sideslip and controls, so the
   lift and nz at release are the trimmed ones; only the along-path force balance is off, by
   ``W sin(dgamma)``), the height re-solved and the descent flown again, with secant steps on the
   release sink speed inside a bracket, until the CG sink speed at the first gear contact is
   within ``SINK_RATE_TOLERANCE`` (1 %) of ``sink_rate``; where the first-contact sample flips and
   the sink jumps by one sample's deceleration, the best release within ``SINK_RATE_ACCEPTANCE``
   (2.5 %) is flown.
6. **Free run.** The accepted descent continues through touchdown and rollout with every control
   frozen at its trim value, except the throttle, closed (command 0) at the first gear contact as
   a pilot or an autopilot does; no brakes. The run stops at ``touchdown_time + duration``.

Every step is read through property nodes and gear-unit accessors cached before the loop and
stored raw; the arrays are converted to SI once, at the end, with :mod:`gearmon.core.units`.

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
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import jsbsim

from gearmon.core.errors import ParameterError
from gearmon.core.units import KT_TO_MPS
from gearmon.sim.jsbsim_session import (
    MAX_CORRECTIONS,
    RETRIM_HEIGHT_ERROR,
    RUNWAY_HEADING,
    RUNWAY_LATITUDE,
    RUNWAY_LONGITUDE,
    SINK_RATE_ACCEPTANCE,
    SINK_RATE_TOLERANCE,
    SPIN_UP_TIME,
    TRIM_HEIGHT_OFFSETS,
    _DiscardingLogger,
    _Simulation,
)
from gearmon.sim.touchdown_run import BoolArray, ContactRun, TouchdownRun

__all__ = [
    "LANDING_CONFIGS",
    "MAX_CORRECTIONS",
    "MIN_RATE",
    "RETRIM_HEIGHT_ERROR",
    "RUNWAY_HEADING",
    "RUNWAY_LATITUDE",
    "RUNWAY_LONGITUDE",
    "SINK_RATE_ACCEPTANCE",
    "SINK_RATE_TOLERANCE",
    "SPIN_UP_TIME",
    "TRIM_HEIGHT_OFFSETS",
    "BoolArray",
    "ContactRun",
    "LandingConfig",
    "TouchdownRun",
    "run_touchdown",
]

#: Lowest JSBSim rate accepted: the strut dynamics of the smallest airframes reach ~10 Hz and
#: the damping index needs their band well sampled. [Hz]
MIN_RATE = 500.0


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
        A non-positive sink rate, speed, mass, duration or release height, a rate below 500 Hz, a
        sink rate not below the speed, flaps outside [0, 1], unknown main or gear contacts, a mass
        the model's tanks and point masses cannot reach, or no default speed.
    SimulationError
        The model cannot be found, loaded or trimmed, a contact would start below the runway, no
        main wheel touches down, or the sink rate cannot be reproduced (method: the module's Notes).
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
        return _land(sim, config, sink_rate, speed, mass, flaps, main_contacts, gear_contacts, duration, release_height)
    finally:
        jsbsim.set_logger(previous_logger)


def _land(
    sim: _Simulation,
    config: LandingConfig | None,
    sink_rate: float,
    speed: float | None,
    mass: float | None,
    flaps: float | None,
    main_contacts: tuple[str, ...],
    gear_contacts: Sequence[str] | None,
    duration: float,
    release_height: float,
) -> TouchdownRun:
    """Configure the loaded ``sim`` for the landing and fly it (see :func:`run_touchdown`)."""
    model = sim.model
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
