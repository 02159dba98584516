"""The airframe's mass properties at landing: mass, roll and pitch inertias and their uncertainty.

A rigid airframe's pitch and roll respond to every strut's force through its inertia, not through
the "dumbbell" of the struts' static shares (the JSBSim 737's pitch inertia is about 20 times its
dumbbell). The rigid-body strut-force recovery (:mod:`gearmon.core.rigid_body`) needs them.

Where they come from, in this order (``source`` says which):

1. the airframe file's ``[mass_properties]`` section: ``ixx``, ``iyy``, ``izz``, ``ixz`` [kg m^2] at the
   landing mass, ``inertia_uncertainty`` and ``mass_uncertainty`` (one standard deviation, a
   fraction [-]); ``ixx`` and ``iyy`` together or neither;
2. the JSBSim model the file names: its ``mass_balance`` (the empty airframe's ``ixx``, ``iyy``,
   ``ixz`` and ``emptywt``) with the load (landing mass less empty weight) taken at the CG, which
   adds mass but no inertia. Fuel in the wings and payload along the cabin do add some; the
   estimate against the loaded JSBSim 737, and against scaling the empty inertia by the mass ratio,
   is in docs/airframe.md (``[mass_properties]``). ``XML_INERTIA_UNCERTAINTY`` covers it;
3. neither: None (the rigid-body path is then not available).

The section may also give ``cg`` [m]: the landing CG relative to the point the strut positions are
given about (body axes x forward, y right, z down), as a load sheet states it; default the origin
(the positions are about the landing CG). :meth:`MassProperties.positions` gives the struts about
it. The JSBSim file is read as XML, without importing JSBSim (the analysis path never loads it).
SI throughout: [kg], [kg m^2], fractions [-].
"""

from __future__ import annotations

import importlib.util
import math
import tomllib
import xml.etree.ElementTree as ET
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import AirframeError
from gearmon.core.rigid_body import inertia_tensor
from gearmon.core.units import FT_TO_M, LB_TO_KG, SLUG_TO_KG
from gearmon.sim.airframe import Airframe

#: One standard deviation of the inertia estimated from the JSBSim model's empty airframe (the load
#: taken at the CG): the fuel and payload's own inertia (docs/airframe.md, ``[mass_properties]``) and
#: the spread of real loadings around it. [-]
XML_INERTIA_UNCERTAINTY = 0.15
#: One standard deviation of the landing mass when the file does not state it: the load sheet's
#: mass is known to a few percent; a log rarely states it at all. [-]
DEFAULT_MASS_UNCERTAINTY = 0.05
#: Default of ``inertia_uncertainty`` for inertias the file states. [-]
DEFAULT_INERTIA_UNCERTAINTY = 0.10
_SECTION = "mass_properties"
_KEYS = {  # key: (minimum, maximum, required)
    "ixx": (1.0e-4, 1.0e9, False),  # [kg m^2]
    "iyy": (1.0e-4, 1.0e9, False),  # [kg m^2]
    "izz": (1.0e-4, 1.0e9, False),  # [kg m^2] default ixx + iyy (a flat airframe's)
    "ixz": (-1.0e9, 1.0e9, False),  # [kg m^2]
    "inertia_uncertainty": (0.0, 1.0, False),  # [-]
    "mass_uncertainty": (0.0, 0.5, False),  # [-]
}
_INERTIA_UNITS = {"SLUG*FT2": SLUG_TO_KG * FT_TO_M**2, "KG*M2": 1.0}
_MASS_UNITS = {"LBS": LB_TO_KG, "KG": 1.0}


@dataclass(frozen=True)
class MassProperties:
    """Mass and inertias about the CG at landing, body axes (x forward, y right, z down).

    Attributes
    ----------
    mass : float
        Landing mass. [kg]
    ixx, iyy, izz, ixz : float
        Roll, pitch and yaw inertias and the roll-yaw product (JSBSim's sign: ``I = [[ixx, 0, -ixz], ...]``). [kg m^2]
    inertia_uncertainty, mass_uncertainty : float
        One standard deviation, a fraction of the value. [-]
    source : str
        Where the inertias come from, in words.
    cg : tuple of float
        The landing CG relative to the point the strut positions are given about, body axes. [m]
    """

    mass: float
    ixx: float
    iyy: float
    izz: float
    ixz: float
    inertia_uncertainty: float
    mass_uncertainty: float
    source: str
    cg: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def positions(self, frame: Airframe) -> FloatArray:
        """The struts' positions about the landing CG, (n_struts, 3), body axes. [m]"""
        return np.array([s.position for s in frame.struts], dtype=float) - np.asarray(self.cg, dtype=float)

    def tensor(self) -> FloatArray:
        """The inertia tensor (:func:`gearmon.core.rigid_body.inertia_tensor`). [kg m^2]"""
        return inertia_tensor(self.ixx, self.iyy, self.izz, self.ixz)

    def to_dict(self) -> dict[str, Any]:
        """As JSON-ready values (SI)."""
        keys = ("mass", "ixx", "iyy", "izz", "ixz", "inertia_uncertainty", "mass_uncertainty", "source")
        return {**{k: getattr(self, k) for k in keys}, "cg": list(self.cg)}


def mass_properties(frame: Airframe, mass: float | None = None) -> MassProperties | None:
    """The airframe's mass properties at the landing mass ``mass`` [kg] (default the file's), from
    its file or its JSBSim model (see the module notes); None when neither gives inertias."""
    gross = frame.mass if mass is None else float(mass)
    doc = tomllib.loads(frame.path.read_text(encoding="utf-8"))
    values, cg = _checked_section(frame, doc.get(_SECTION, {}))
    if "ixx" in values:
        found: MassProperties | None = MassProperties(
            mass=gross,
            ixx=values["ixx"],
            iyy=values["iyy"],
            izz=values.get("izz", values["ixx"] + values["iyy"]),
            ixz=values.get("ixz", 0.0),
            inertia_uncertainty=values.get("inertia_uncertainty", DEFAULT_INERTIA_UNCERTAINTY),
            mass_uncertainty=values.get("mass_uncertainty", DEFAULT_MASS_UNCERTAINTY),
            source=f"airframe file [{_SECTION}]",
        )
    else:
        found = _from_jsbsim(frame, gross)
        if found is not None and "mass_uncertainty" in values:
            found = replace(found, mass_uncertainty=values["mass_uncertainty"])
    return None if found is None else replace(found, cg=cg)


def _checked_section(frame: Airframe, section: Any) -> tuple[dict[str, float], tuple[float, float, float]]:
    """The ``[mass_properties]`` section's numbers and CG, checked: every value a number in range,
    ``ixx`` and ``iyy`` together, no unknown key."""
    if not isinstance(section, dict):
        raise AirframeError(f"{frame.path}: [{_SECTION}] must be a table of ixx, iyy, ixz [kg m^2], cg [m] and uncertainties [-]")
    unknown = sorted(set(section) - set(_KEYS) - {"cg"})
    if unknown:
        raise AirframeError(f"{frame.path}: [{_SECTION}] has unknown keys {unknown}; expected {sorted([*_KEYS, 'cg'])}")
    values: dict[str, float] = {}
    for key, (lo, hi, _) in _KEYS.items():
        if key not in section:
            continue
        v = section[key]
        if isinstance(v, bool) or not isinstance(v, int | float) or not (lo <= float(v) <= hi):
            raise AirframeError(f"{frame.path}: [{_SECTION}] {key} = {v!r}: expected a number in [{lo:g}, {hi:g}]")
        values[key] = float(v)
    if ("ixx" in values) != ("iyy" in values):
        raise AirframeError(f"{frame.path}: [{_SECTION}] gives one of ixx and iyy [kg m^2]: give both, or neither")
    cg_value = section.get("cg", [0.0, 0.0, 0.0])
    ok = isinstance(cg_value, list) and len(cg_value) == 3
    ok = ok and all(isinstance(c, int | float) and not isinstance(c, bool) and abs(float(c)) <= 100.0 for c in cg_value)
    if not ok:
        raise AirframeError(f"{frame.path}: [{_SECTION}] cg = {cg_value!r}: expected [x, y, z] in metres, each within 100 m")
    return values, (float(cg_value[0]), float(cg_value[1]), float(cg_value[2]))


def jsbsim_model_file(frame: Airframe) -> Path | None:
    """The JSBSim model's XML file the airframe names (bundled or in its own root), without importing
    JSBSim; None when it is not there."""
    if not frame.jsbsim_model:
        return None
    root = frame.jsbsim_root
    if root is None:
        spec = importlib.util.find_spec("jsbsim")
        if spec is None or not spec.submodule_search_locations:
            return None
        root = Path(next(iter(spec.submodule_search_locations)))
        path = root / "aircraft" / frame.jsbsim_model / f"{frame.jsbsim_model}.xml"
    else:
        path = root / frame.jsbsim_model / f"{frame.jsbsim_model}.xml"
    return path if path.is_file() else None


def _from_jsbsim(frame: Airframe, gross: float) -> MassProperties | None:
    """The model's empty-airframe inertias with the load at the CG (see the module notes)."""
    path = jsbsim_model_file(frame)
    if path is None:
        return None
    try:
        balance = ET.parse(path).getroot().find("mass_balance")
    except ET.ParseError as exc:
        raise AirframeError(f"{path}: not readable as JSBSim XML ({exc})") from None
    if balance is None:
        return None
    found = {k: _quantity(path, balance, k, _INERTIA_UNITS) for k in ("ixx", "iyy", "izz", "ixz")}
    empty = _quantity(path, balance, "emptywt", _MASS_UNITS)
    if not (math.isfinite(found["ixx"]) and math.isfinite(found["iyy"])):
        return None
    # JSBSim's products of inertia are stored negated unless the file says otherwise
    negated = balance.get("negated_crossproduct_inertia", "true").strip().lower() != "false"
    ixz = found["ixz"] if math.isfinite(found["ixz"]) else 0.0
    load = gross - empty if math.isfinite(empty) else math.nan
    return MassProperties(
        mass=gross,
        ixx=found["ixx"],
        iyy=found["iyy"],
        izz=found["izz"] if math.isfinite(found["izz"]) else found["ixx"] + found["iyy"],
        ixz=ixz if negated else -ixz,
        inertia_uncertainty=XML_INERTIA_UNCERTAINTY,
        mass_uncertainty=DEFAULT_MASS_UNCERTAINTY,
        source=(
            f"JSBSim model {path.name}: the empty airframe's inertia, the load ({load:.0f} kg) taken at the CG"
            if math.isfinite(load)
            else f"JSBSim model {path.name}: the empty airframe's inertia"
        ),
    )


def _quantity(path: Path, parent: ET.Element, tag: str, units: dict[str, float]) -> float:
    """``<tag unit="...">value</tag>`` in SI; NaN when absent."""
    node = parent.find(tag)
    if node is None or node.text is None:
        return math.nan
    unit = (node.get("unit") or next(iter(units))).upper()
    if unit not in units:
        raise AirframeError(f"{path}: mass_balance/{tag} in unit {unit!r}; expected one of {sorted(units)}")
    try:
        return float(node.text) * units[unit]
    except ValueError:
        raise AirframeError(f"{path}: mass_balance/{tag} = {node.text.strip()!r} is not a number") from None


__all__ = [
    "DEFAULT_INERTIA_UNCERTAINTY",
    "DEFAULT_MASS_UNCERTAINTY",
    "XML_INERTIA_UNCERTAINTY",
    "MassProperties",
    "jsbsim_model_file",
    "mass_properties",
]
