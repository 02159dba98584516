"""Airframe definitions: ``aircraft/<name>/gearmon.toml`` loaded, validated and turned into struts.

A definition names the JSBSim model, the default landing mass and approach speed, the hard-landing
thresholds, the sensors and, per strut, the JSBSim contact, position, tire, strut and damper; a
missing or out-of-range value (``_STRUT_KEYS``, ``_AIRFRAME_KEYS``) raises :class:`AirframeError`
naming the file, the key and the range. The format: ``docs/airframe.md``.

A strut's spring is either linear (``strut_stiffness``) or an oleo's polytropic gas spring given by
its charge (``gas_precharge``, ``gas_area``, ``gas_volume``, ``gas_exponent``, all four): its static
compression, its gas column at rest ``L_s`` and its stiffness at rest ``k2 = n F_s / L_s`` follow from
the strut's static load ``F_s`` (its sprung mass times g) by :func:`gearmon.core.strut.gas_spring`, at the
gross mass asked for.

Definitions are looked up by name among the shipped airframes (``aircraft/``, installed as the
package ``gearmon.aircraft_data``) or read from a folder or file the user gives.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from gearmon.core.errors import AirframeError, ParameterError
from gearmon.core.strut import GasSpring, QuarterCar, gas_spring
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.telemetry.records import IMU_MESSAGES

#: File name of a definition inside an airframe folder.
DEFINITION_FILE = "gearmon.toml"
#: The airframe ``gearmon simulate`` uses when none is given.
DEFAULT_AIRFRAME = "737"
#: Assessed landings forming a strut's baseline when its file gives no ``damper_a2``: five keep the
#: baseline's own standard error near 1/sqrt(5) of one landing's (0.45), under the service margin
#: of every shipped airframe, while the strut is still new. [landings]
BASELINE_LANDINGS = 5
#: Damping ratio of the placeholder damper of a strut without ``damper_a2``: only the fits' start
#: and their health scale (which cancels in the baseline's ratio) depend on it. [-]
PLACEHOLDER_ZETA2 = 0.3

# key: (type, minimum, maximum, required); ranges are inclusive and generous: they catch unit and
# typing mistakes (a mass in grams, a stiffness in lbf/in), not design choices
_AIRFRAME_KEYS: dict[str, tuple[type, float, float, bool]] = {
    "mass": (float, 1.0, 1.0e6, True),  # [kg]
    "approach_speed": (float, 5.0, 150.0, True),  # [m/s]
}
_THRESHOLD_KEYS: dict[str, tuple[type, float, float, bool]] = {
    "sink_rate": (float, 0.3, 10.0, True),  # [m/s]
    "load_factor": (float, 1.1, 10.0, True),  # [g]
    "service_health": (float, 0.05, 1.0, True),  # [-]
    "baseline_landings": (int, 2, 50, False),  # [landings] for struts without damper_a2 (an integer)
}
_SENSOR_KEYS: dict[str, tuple[type, float, float, bool]] = {
    "imu_rate": (float, 1.0, 10000.0, True),  # [Hz]
    "noise_rms": (float, 0.0, 10.0, True),  # [m/s^2]
    "gyro_noise_rms": (float, 0.0, 1.0, True),  # [rad/s]
    "imu_lowpass": (float, 0.1, 10000.0, False),  # [Hz] the autopilot's accelerometer low-pass, if any
}
_STRUT_KEYS: dict[str, tuple[type, float, float, bool]] = {
    "unsprung_mass": (float, 0.01, 1.0e4, True),  # [kg]
    "sprung_mass": (float, 0.1, 1.0e6, False),  # [kg]
    "tire_stiffness": (float, 10.0, 1.0e9, True),  # [N/m]
    "tire_damping_ratio": (float, 0.0, 1.0, True),  # [-]
    "strut_stiffness": (float, 1.0, 1.0e9, False),  # [N/m] a linear spring; or the four gas_* keys
    "gas_precharge": (float, 1.0e4, 1.0e8, False),  # [Pa] absolute, at full extension
    "gas_area": (float, 1.0e-6, 1.0, False),  # [m^2]
    "gas_volume": (float, 1.0e-9, 1.0, False),  # [m^3] at full extension
    "gas_exponent": (float, 1.0, 1.67, False),  # [-] isothermal 1 to a monatomic gas's adiabatic 5/3
    "damper_a2": (float, 1e-3, 1.0e9, False),  # [N (s/m)^alpha] left out: health from the first landings
    "damper_alpha": (float, 0.1, 4.0, True),  # [-]
    "travel": (float, 0.005, 2.0, True),  # [m] from the static position (at the file's mass)
    "gear_rate": (float, 1.0, 10000.0, False),  # [Hz] with gear_stream; both left out: no gear accelerometer
    "fuselage_rate": (float, 1.0, 10000.0, False),  # [Hz]
}
#: The keys of a gas spring; a strut gives all of them or none.
GAS_KEYS = ("gas_precharge", "gas_area", "gas_volume", "gas_exponent")


@dataclass(frozen=True)
class StrutDefinition:
    """One landing-gear leg as the airframe file describes it (SI units).

    Attributes
    ----------
    name : str
        gearmon's name of the strut (``nose``, ``left_main`` ...).
    contact : str
        The JSBSim contact it corresponds to.
    position : tuple of float
        Contact point relative to the CG, body axes x forward, y right, z down. [m]
    unsprung_mass : float
        Wheel, tire, brake, axle and lower strut. [kg]
    tire_stiffness : float
        Tire vertical stiffness k1. [N/m]
    tire_damping_ratio : float
        Nominal tire damping ratio zeta1. [-]
    strut_stiffness : float or None
        Stiffness k2 of a linear spring; None for a gas spring. [N/m]
    damper_a2 : float
        Nominal damper coefficient a2 of ``F = a2 |v|^alpha sgn v``; for a strut whose file leaves
        it out (``damper_known`` False), a placeholder of damping ratio ``PLACEHOLDER_ZETA2`` that
        only scales the fits' start. [N (s/m)^alpha]
    damper_alpha : float
        Damper exponent. [-]
    travel : float
        Usable stroke from the static position at the airframe's mass; beyond it the strut bottoms
        out (:meth:`Airframe.travel` at another mass). [m]
    gear_stream, gear_rate : str or None, float or None
        Telemetry stream of the gear accelerometer (``SCALED_IMU2.zacc`` or
        ``NAMED_VALUE_FLOAT:NAME``) and its rate; both None for a leg without one (the strut is
        then identified from the CG IMU alone, ``docs/cg_only.md``). [-], [Hz]
    fuselage_stream, fuselage_rate : str or None, float or None
        Dedicated fuselage accelerometer above the strut, if any (else derived from the CG IMU). [-], [Hz]
    sprung_mass : float or None
        Sprung mass carried by the leg; None: from the static load shares. [kg]
    gas_precharge : float or None
        Gas spring: absolute gas pressure at full extension. [Pa]
    gas_area : float or None
        Gas spring: piston area the gas pushes on. [m^2]
    gas_volume : float or None
        Gas spring: gas volume at full extension. [m^3]
    gas_exponent : float or None
        Gas spring: polytropic exponent of the dynamic stroke. [-]
    damper_known : bool
        False when the file gives no ``damper_a2``: the strut's health is then relative to its
        own first ``Airframe.baseline_landings`` assessed landings, which the fleet store keeps
        (``docs/airframe.md``, "Baseline learning").
    """

    name: str
    contact: str
    position: tuple[float, float, float]
    unsprung_mass: float
    tire_stiffness: float
    tire_damping_ratio: float
    strut_stiffness: float | None
    damper_a2: float
    damper_alpha: float
    travel: float
    gear_stream: str | None
    gear_rate: float | None
    fuselage_stream: str | None = None
    fuselage_rate: float | None = None
    sprung_mass: float | None = None
    gas_precharge: float | None = None
    gas_area: float | None = None
    gas_volume: float | None = None
    gas_exponent: float | None = None
    damper_known: bool = True

    @property
    def has_gas_spring(self) -> bool:
        """True when the strut's spring is a gas spring (the ``gas_*`` keys)."""
        return self.gas_precharge is not None

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python view, keys as in the airframe file."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class Airframe:
    """An airframe definition (SI units). See ``docs/airframe.md`` for the file format.

    Attributes
    ----------
    name : str
        Folder name, the ``--aircraft`` value.
    path : pathlib.Path
        The definition file.
    description : str
        One line for listings.
    jsbsim_model : str
        JSBSim model name.
    jsbsim_root : pathlib.Path or None
        Folder holding ``<model>/<model>.xml``; None for JSBSim's bundled aircraft.
    mass : float
        Default landing mass. [kg]
    approach_speed : float
        Default approach true airspeed. [m/s]
    main_contacts : tuple of str
        JSBSim contacts of the main gear (the first of them to touch defines the touchdown).
    sink_rate_limit : float
        Hard landing above this CG sink rate at touchdown. [m/s]
    load_factor_limit : float
        Hard landing above this peak vertical load factor at the CG. [g]
    service_health : float
        Damper health below which a strut needs service. [-]
    imu_message : str
        ``SCALED_IMU`` or ``HIGHRES_IMU``, the CG IMU's MAVLink message.
    imu_rate : float
        CG IMU rate. [Hz]
    noise_rms : float
        Default accelerometer noise, one standard deviation. [m/s^2]
    gyro_noise_rms : float
        Default gyro noise, one standard deviation. [rad/s]
    calibration_zeta1 : tuple of float
        Tire damping ratios the calibrations span. [-]
    calibration_sigma : tuple of float
        Shock pulse widths (Gaussian sigma) the calibrations span. [s]
    struts : tuple of StrutDefinition
        The legs.
    imu_lowpass : float or None
        The autopilot's 2nd-order accelerometer low-pass on the CG IMU (``INS_ACCEL_FILTER``), coupled world. [Hz]
    imu_position : tuple of float
        The CG IMU relative to the CG, body axes (x fwd, y right, z down), default the CG; coupled world. [m]
    baseline_landings : int
        Assessed landings that form the baseline of a strut without ``damper_a2`` (default
        ``BASELINE_LANDINGS``; again after each ``gearmon service`` of it). [landings]
    """

    name: str
    path: Path
    description: str
    jsbsim_model: str
    jsbsim_root: Path | None
    mass: float
    approach_speed: float
    main_contacts: tuple[str, ...]
    sink_rate_limit: float
    load_factor_limit: float
    service_health: float
    imu_message: str
    imu_rate: float
    noise_rms: float
    gyro_noise_rms: float
    calibration_zeta1: tuple[float, ...]
    calibration_sigma: tuple[float, ...]
    struts: tuple[StrutDefinition, ...] = field(default_factory=tuple)
    baseline_landings: int = BASELINE_LANDINGS
    imu_lowpass: float | None = None
    imu_position: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def strut(self, name: str) -> StrutDefinition:
        """The strut called ``name``; :class:`AirframeError` listing the known names otherwise."""
        for s in self.struts:
            if s.name == name:
                return s
        raise AirframeError(f"{self.name}: no strut {name!r}; struts are {', '.join(s.name for s in self.struts)}")

    def load_shares(self) -> dict[str, float]:
        """Fraction of the weight each strut carries at rest, from the positions. [-]

        Least-norm solution of ``sum w = 1``, ``sum w x = 0``, ``sum w y = 0`` (force and moment
        balance about the CG); exact for three legs not in a line.
        """
        xy = np.array([[s.position[0], s.position[1]] for s in self.struts])
        a = np.vstack([np.ones(len(self.struts)), xy[:, 0], xy[:, 1]])
        w, *_ = np.linalg.lstsq(a, np.array([1.0, 0.0, 0.0]), rcond=None)
        if np.any(w <= 0):
            raise AirframeError(
                f"{self.path}: the strut positions do not surround the CG (static shares {np.round(w, 3).tolist()})"
            )
        return {s.name: float(v) for s, v in zip(self.struts, w, strict=True)}

    def sprung_mass(self, strut: StrutDefinition, mass: float | None = None) -> float:
        """Sprung mass on ``strut``: the file's value (scaled with the gross mass), else its static share of
        ``mass`` less its unsprung mass. [kg]

        Parameters
        ----------
        strut : StrutDefinition
            The leg.
        mass : float, optional
            Gross mass (default: the airframe's landing mass). [kg]
        """
        total = self.mass if mass is None else mass
        if strut.sprung_mass is not None:
            return strut.sprung_mass * total / self.mass  # the file's value, at the file's mass
        value = self.load_shares()[strut.name] * total - strut.unsprung_mass
        if value <= 0:
            raise AirframeError(f"{self.path}: strut {strut.name} carries no sprung mass at {total:g} kg")
        return value

    def gas_spring(self, strut: StrutDefinition, mass: float | None = None) -> GasSpring | None:
        """The strut's gas spring at rest under its static load (sprung mass times g); None for a linear spring.

        Parameters
        ----------
        strut : StrutDefinition
            The leg.
        mass : float, optional
            Gross mass (default: the airframe's landing mass). [kg]
        """
        if not strut.has_gas_spring:
            return None
        load = self.sprung_mass(strut, mass) * STANDARD_GRAVITY
        try:
            return gas_spring(strut.gas_precharge, strut.gas_area, strut.gas_volume, strut.gas_exponent, load)  # type: ignore[arg-type]
        except ParameterError as exc:
            at = self.mass if mass is None else mass
            raise AirframeError(f"{self.path}: strut {strut.name} gas_precharge at {at:g} kg: {exc}") from None

    def travel(self, strut: StrutDefinition, mass: float | None = None) -> float:
        """Usable stroke from the static position at the gross mass ``mass``. [m]

        The file's ``travel`` holds at the airframe's mass. A gas spring sits lower under a larger
        load: its travel shrinks by the extra static compression (the full-stroke position is fixed).

        Parameters
        ----------
        strut : StrutDefinition
            The leg.
        mass : float, optional
            Gross mass (default: the airframe's landing mass). [kg]
        """
        if mass is None or not strut.has_gas_spring:
            return strut.travel
        nominal, here = self.gas_spring(strut), self.gas_spring(strut, mass)
        assert nominal is not None and here is not None
        value = strut.travel + nominal.static_compression - here.static_compression
        if value <= 0:
            raise AirframeError(
                f"{self.path}: strut {strut.name} bottoms out at rest at {mass:g} kg (its gas spring is too soft)"
            )
        return value

    def quarter_car(
        self,
        strut: StrutDefinition,
        *,
        mass: float | None = None,
        health: float = 1.0,
        zeta1: float | None = None,
        stiffness: float = 1.0,
    ) -> QuarterCar:
        """The strut's quarter-car model, its damper scaled by ``health`` and its spring by ``stiffness``.

        A gas spring enters with its gas column at rest ``L_s``, its exponent and its stiffness at
        rest ``k2 = n F_s / L_s``, all at the gross mass; ``stiffness`` scales its force at every
        stroke (:meth:`gearmon.core.strut.QuarterCar.with_stiffness`, a low gas charge).

        Parameters
        ----------
        strut : StrutDefinition
            The leg.
        mass : float, optional
            Gross mass. [kg]
        health : float
            Damper coefficient relative to nominal (1.0 = nominal a2). [-]
        zeta1 : float, optional
            Tire damping ratio (default: the strut's nominal). [-]
        stiffness : float
            Spring force relative to nominal, at every stroke (1.0 = nominal). [-]
        """
        m = strut.unsprung_mass
        z1 = strut.tire_damping_ratio if zeta1 is None else zeta1
        gas = self.gas_spring(strut, mass)
        if gas is None:
            k2, length, exponent = float(strut.strut_stiffness), math.inf, math.nan  # type: ignore[arg-type]
        else:
            k2, length, exponent = gas.stiffness, gas.gas_length, gas.exponent
        car = QuarterCar(
            m=m,
            M=self.sprung_mass(strut, mass),
            k1=strut.tire_stiffness,
            c1=2.0 * z1 * math.sqrt(strut.tire_stiffness * m),
            k2=k2,
            a2=strut.damper_a2 * health,
            alpha=strut.damper_alpha,
            gas_length=length,
            gas_exponent=exponent,
        )
        return car if stiffness == 1.0 else car.with_stiffness(stiffness)

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python view (JSON-ready)."""
        out: dict[str, Any] = {}
        for k, v in self.__dict__.items():
            if k == "struts":
                out[k] = [s.to_dict() for s in v]
            elif isinstance(v, Path):
                out[k] = str(v)
            elif isinstance(v, tuple):
                out[k] = list(v)
            else:
                out[k] = v
        return out


def shipped_root() -> Path:
    """The folder holding the airframes shipped with gearmon."""
    return Path(str(resources.files("gearmon.aircraft_data")))


def list_airframes(root: Path | None = None) -> list[str]:
    """Names of the airframes in ``root`` (default: those shipped with gearmon), sorted."""
    base = shipped_root() if root is None else root
    return sorted(p.name for p in base.iterdir() if (p / DEFINITION_FILE).is_file())


def load_airframe(name_or_path: str | Path) -> Airframe:
    """Load an airframe by shipped name, or from a folder holding ``gearmon.toml``, or from the file.

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        ``"737"``, ``"./my_aircraft/"`` or ``"./my_aircraft/gearmon.toml"``.
    """
    text = str(name_or_path)
    candidate = Path(text).expanduser()
    if candidate.is_file():
        path = candidate
    elif candidate.is_dir() and (candidate / DEFINITION_FILE).is_file():
        path = candidate / DEFINITION_FILE
    elif (shipped_root() / text / DEFINITION_FILE).is_file() and "/" not in text:
        path = shipped_root() / text / DEFINITION_FILE
    else:
        known = ", ".join(list_airframes())
        raise AirframeError(f"unknown aircraft {text!r}: not a shipped airframe ({known}) nor a folder holding {DEFINITION_FILE}")
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise AirframeError(f"{path}: not valid TOML: {exc}") from None
    except OSError as exc:
        raise AirframeError(f"{path}: cannot read: {exc.strerror}") from None
    return _parse(doc, path)


def _number(path: Path, where: str, table: Mapping[str, Any], key: str, spec: tuple[type, float, float, bool]) -> float | None:
    _, lo, hi, required = spec
    if key not in table:
        if required:
            raise AirframeError(f"{path}: [{where}] is missing {key!r} (allowed range {lo:g} to {hi:g})")
        return None
    value = table[key]
    if not _is_number(value) or not math.isfinite(value) or not lo <= value <= hi:
        raise AirframeError(f"{path}: [{where}] {key} = {value!r} is out of range (allowed {lo:g} to {hi:g})")
    return float(value)


def _text(path: Path, where: str, table: Mapping[str, Any], key: str, default: str | None = None) -> str:
    value = table.get(key, default)
    if not isinstance(value, str) or not value:
        raise AirframeError(f"{path}: [{where}] {key!r} must be a non-empty string, got {value!r}")
    return value


def _numbers(
    path: Path, where: str, table: Mapping[str, Any], key: str, lo: float, hi: float, count: int | None = None
) -> tuple[float, ...]:
    value = table.get(key)
    ok = isinstance(value, list) and value and all(_is_number(v) and lo <= v <= hi for v in value)
    if not ok or (count is not None and len(value) != count):  # type: ignore[arg-type]
        size = f"{count} numbers" if count else "a list of numbers"
        raise AirframeError(f"{path}: [{where}] {key} = {value!r}: expected {size} in {lo:g} to {hi:g}")
    return tuple(float(v) for v in value)  # type: ignore[union-attr]


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _table(path: Path, doc: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    value = doc.get(key)
    if not isinstance(value, dict):
        raise AirframeError(f"{path}: missing table [{key}]")
    return value


def _parse(doc: Mapping[str, Any], path: Path) -> Airframe:
    air, thr, sen, cal = (_table(path, doc, k) for k in ("airframe", "thresholds", "sensors", "calibration"))
    nums = {k: _number(path, "airframe", air, k, s) for k, s in _AIRFRAME_KEYS.items()}
    limits = {k: _number(path, "thresholds", thr, k, s) for k, s in _THRESHOLD_KEYS.items()}
    sensors = {k: _number(path, "sensors", sen, k, s) for k, s in _SENSOR_KEYS.items()}
    imu = _text(path, "sensors", sen, "imu")
    if imu not in IMU_MESSAGES:
        raise AirframeError(f"{path}: [sensors] imu = {imu!r}: expected one of {', '.join(IMU_MESSAGES)}")
    root_text = _text(path, "airframe", air, "jsbsim_root", "bundled")
    jsbsim_root = None if root_text == "bundled" else (path.parent / root_text).resolve()
    struts_raw = doc.get("struts")
    if not isinstance(struts_raw, list) or not struts_raw:
        raise AirframeError(f"{path}: no [[struts]] defined")
    struts = [_strut(path, i, raw) for i, raw in enumerate(struts_raw)]
    names = [s.name for s in struts]
    if len(set(names)) != len(names):
        raise AirframeError(f"{path}: strut names repeat: {names}")
    main = _text_list(path, air, "main_contacts")
    contacts = {s.contact for s in struts}
    if not set(main) <= contacts:
        raise AirframeError(f"{path}: [airframe] main_contacts {main} must be contacts of the struts ({sorted(contacts)})")
    frame = Airframe(
        name=path.parent.name,
        path=path,
        description=_text(path, "airframe", air, "description"),
        jsbsim_model=_text(path, "airframe", air, "jsbsim_model"),
        jsbsim_root=jsbsim_root,
        mass=nums["mass"],  # type: ignore[arg-type]
        approach_speed=nums["approach_speed"],  # type: ignore[arg-type]
        main_contacts=tuple(main),
        sink_rate_limit=limits["sink_rate"],  # type: ignore[arg-type]
        load_factor_limit=limits["load_factor"],  # type: ignore[arg-type]
        service_health=limits["service_health"],  # type: ignore[arg-type]
        imu_message=imu,
        imu_rate=sensors["imu_rate"],  # type: ignore[arg-type]
        noise_rms=sensors["noise_rms"],  # type: ignore[arg-type]
        gyro_noise_rms=sensors["gyro_noise_rms"],  # type: ignore[arg-type]
        calibration_zeta1=_numbers(path, "calibration", cal, "tire_damping_ratio", 0.0, 1.0),
        calibration_sigma=_numbers(path, "calibration", cal, "shock_sigma", 1e-4, 1.0),
        struts=tuple(struts),
        baseline_landings=_baseline_landings(path, thr),
        imu_lowpass=sensors["imu_lowpass"],
        imu_position=_imu_position(path, sen),
    )
    frame.load_shares()  # positions must surround the CG
    if not all(s.damper_known for s in frame.struts):
        frame = dataclasses.replace(frame, struts=tuple(_with_placeholder(frame, s) for s in frame.struts))
    for i, strut in enumerate(frame.struts):
        gas = frame.gas_spring(strut)  # the charge must leave a static compression
        if gas is not None and strut.travel >= gas.gas_length:
            raise AirframeError(
                f"{path}: [struts #{i + 1}] travel = {strut.travel!r} reaches the gas column at rest "
                f"({gas.gas_length:.4g} m = gas volume at rest / gas_area): the gas would be compressed to nothing"
            )
    return frame


def _imu_position(path: Path, sensors: Mapping[str, Any]) -> tuple[float, float, float]:
    """``[sensors] imu_position`` (three numbers within 100 m of the CG), default the CG. [m]"""
    v = sensors.get("imu_position", [0.0, 0.0, 0.0])
    if isinstance(v, list) and len(v) == 3 and all(_is_number(c) and abs(c) <= 100.0 for c in v):
        return (float(v[0]), float(v[1]), float(v[2]))
    raise AirframeError(f"{path}: [sensors] imu_position = {v!r}: expected [x, y, z], metres from the CG within 100 m")


def _strut(path: Path, i: int, raw: Mapping[str, Any]) -> StrutDefinition:
    """Entry ``i`` (from 0) of ``[[struts]]``, its keys checked; an unknown ``damper_a2`` is set to 1.0 for now."""
    where = f"struts #{i + 1}"
    values = {k: _number(path, where, raw, k, s) for k, s in _STRUT_KEYS.items()}
    given = [k for k in GAS_KEYS if values[k] is not None]
    if given and len(given) < len(GAS_KEYS):
        missing = ", ".join(k for k in GAS_KEYS if values[k] is None)
        raise AirframeError(f"{path}: [{where}] a gas spring needs all of {', '.join(GAS_KEYS)}; missing {missing}")
    if given and values["strut_stiffness"] is not None:
        raise AirframeError(
            f"{path}: [{where}] give strut_stiffness (a linear spring) or the gas_* keys (a gas spring, whose "
            "stiffness is derived from its charge and load), not both"
        )
    if not given and values["strut_stiffness"] is None:
        lo, hi = _STRUT_KEYS["strut_stiffness"][1:3]
        raise AirframeError(
            f"{path}: [{where}] is missing 'strut_stiffness' (allowed range {lo:g} to {hi:g}) or the gas spring keys "
            f"{', '.join(GAS_KEYS)}"
        )
    gear = raw.get("gear_stream")
    if (gear is None) != (values["gear_rate"] is None):
        raise AirframeError(
            f"{path}: [{where}] gear_stream and gear_rate go together (a gear accelerometer and its rate, 1 to "
            "10000 Hz); leave both out for a leg without one"
        )
    fuselage = raw.get("fuselage_stream")
    if fuselage is not None and gear is None:
        raise AirframeError(f"{path}: [{where}] fuselage_stream needs a gear_stream (the two-accelerometer pair)")
    if fuselage is not None and values["fuselage_rate"] is None:
        raise AirframeError(f"{path}: [{where}] fuselage_stream needs fuselage_rate (allowed range 1 to 10000 Hz)")
    known = values["damper_a2"] is not None
    if not known:
        values["damper_a2"] = 1.0  # _parse sets the placeholder once the sprung mass is known
    return StrutDefinition(
        damper_known=known,
        name=_text(path, where, raw, "name"),
        contact=_text(path, where, raw, "contact"),
        position=_numbers(path, where, raw, "position", -200.0, 200.0, 3),  # type: ignore[arg-type]
        gear_stream=None if gear is None else _text(path, where, raw, "gear_stream"),
        fuselage_stream=None if fuselage is None else _text(path, where, raw, "fuselage_stream"),
        **values,  # type: ignore[arg-type]
    )


def _baseline_landings(path: Path, thresholds: Mapping[str, Any]) -> int:
    """``[thresholds] baseline_landings``: an integer in its range, default ``BASELINE_LANDINGS``."""
    value = thresholds.get("baseline_landings", BASELINE_LANDINGS)
    lo, hi = _THRESHOLD_KEYS["baseline_landings"][1:3]
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise AirframeError(f"{path}: [thresholds] baseline_landings = {value!r}: expected an integer from {lo:g} to {hi:g}")
    return value


def _with_placeholder(frame: Airframe, strut: StrutDefinition) -> StrutDefinition:
    """A strut without ``damper_a2`` with the placeholder damper: damping ratio ``PLACEHOLDER_ZETA2``
    on its spring at rest and sprung mass, ``a2 = 2 zeta sqrt(k2 M) (1 m/s)^(1 - alpha)``."""
    if strut.damper_known:
        return strut
    car = frame.quarter_car(strut)
    a2 = 2.0 * PLACEHOLDER_ZETA2 * math.sqrt(float(np.asarray(car.k2)) * float(np.asarray(car.M)))
    return dataclasses.replace(strut, damper_a2=a2)


def _text_list(path: Path, table: Mapping[str, Any], key: str) -> Sequence[str]:
    value = table.get(key)
    if not isinstance(value, list) or not value or not all(isinstance(v, str) and v for v in value):
        raise AirframeError(f"{path}: [airframe] {key} must be a list of JSBSim contact names, got {value!r}")
    return value
