"""The JSBSim model of the coupled world: a copy of the aircraft's XML whose struts are gearmon's.

:func:`coupled_model` writes, into a temporary folder, a copy of a JSBSim model in which every
contact that is one of the airframe's struts is removed from ``<ground_reactions>`` (structural
contacts, for a tail or belly strike, are kept) and an ``<external_reactions>`` force is added at
each strut's contact point instead: ``gm_strut_<i>``, vertical (JSBSim's LOCAL frame, up), whose
magnitude gearmon sets at every step to the strut's force, and ``gm_roll_<i>``, horizontal along
the runway (LOCAL north, backward), the tire's rolling resistance. The model's EYEPOINT is moved to
the IMU's location so that JSBSim's own ``accelerations/a-pilot-*`` is the specific force there,
an independent check of gearmon's lever-arm transfer. Every other file of the model's folder is
linked, not copied. This module reads and writes XML only; it does not import :mod:`jsbsim`.

Units: JSBSim's structural frame (x aft, y right, z up) in inches in the XML; the strut positions
it returns are metres.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from gearmon.core.errors import SimulationError
from gearmon.core.units import FT_TO_M, IN_TO_M

__all__ = ["CoupledModel", "coupled_model", "roll_property", "strut_property"]

_UNIT_TO_M = {"IN": IN_TO_M, "FT": FT_TO_M, "M": 1.0}


def strut_property(i: int) -> str:
    """JSBSim property of strut ``i``'s force magnitude [lbf]."""
    return f"external_reactions/gm_strut_{i}/magnitude"


def roll_property(i: int) -> str:
    """JSBSim property of strut ``i``'s rolling-resistance magnitude [lbf]."""
    return f"external_reactions/gm_roll_{i}/magnitude"


@dataclass(frozen=True)
class CoupledModel:
    """A generated model: its aircraft root and what was taken out of the original.

    Attributes
    ----------
    root : pathlib.Path
        Folder holding ``<model>/<model>.xml`` (give it to JSBSim as the aircraft path).
    structure : tuple of float tuples
        Each strut's contact location in the structural frame (x aft, y right, z up). [m]
    kept_contacts : tuple of str
        The model's contacts left to JSBSim (structural points). [-]
    """

    root: Path
    structure: tuple[tuple[float, float, float], ...]
    kept_contacts: tuple[str, ...]


def _location_m(element: ET.Element, where: str) -> tuple[float, float, float]:
    loc = element.find("location")
    if loc is None:
        raise SimulationError(f"{where}: no <location>")
    unit = (loc.get("unit") or "IN").upper()
    if unit not in _UNIT_TO_M:
        raise SimulationError(f"{where}: location unit {unit!r}; expected one of {', '.join(_UNIT_TO_M)}")
    try:
        x, y, z = (float((loc.findtext(axis) or "0").strip()) * _UNIT_TO_M[unit] for axis in ("x", "y", "z"))
    except ValueError as exc:
        raise SimulationError(f"{where}: location is not numeric: {exc}") from exc
    return x, y, z


def _vector(parent: ET.Element, tag: str, values: Sequence[float], unit: str | None = None) -> ET.Element:
    element = ET.SubElement(parent, tag, {"unit": unit} if unit else {})
    for axis, value in zip(("x", "y", "z"), values, strict=True):
        ET.SubElement(element, axis).text = f" {value:.9g} "
    return element


def coupled_model(
    model_file: Path, strut_contacts: Sequence[str], imu_structure: tuple[float, float, float] | None, folder: Path
) -> CoupledModel:
    """Write the coupled copy of ``model_file`` under ``folder`` (see the module notes).

    Parameters
    ----------
    model_file : pathlib.Path
        The JSBSim model, ``<root>/<model>/<model>.xml``. [-]
    strut_contacts : sequence of str
        JSBSim names of the contacts that gearmon's struts replace, in strut order. [-]
    imu_structure : tuple of float or None
        The IMU's location in the structural frame (x aft, y right, z up); None: the model's own
        EYEPOINT stays. [m]
    folder : pathlib.Path
        An empty temporary folder; the copy goes to ``folder/<model>/``. [-]

    Raises
    ------
    SimulationError
        The model cannot be read, or a strut's contact is not in it.
    """
    model = model_file.stem
    try:
        tree = ET.parse(model_file)
    except (OSError, ET.ParseError) as exc:
        raise SimulationError(f"cannot read JSBSim model {model_file}: {exc}") from exc
    root = tree.getroot()
    reactions = root.find("ground_reactions")
    if reactions is not None and reactions.get("file"):
        sub = model_file.parent / reactions.get("file", "")
        sub = sub if sub.suffix == ".xml" else sub.with_suffix(".xml")
        try:
            inline = ET.parse(sub).getroot()
        except (OSError, ET.ParseError) as exc:
            raise SimulationError(f"cannot read the ground reactions {sub}: {exc}") from exc
        place = list(root).index(reactions)
        root.remove(reactions)
        root.insert(place, inline)
        reactions = inline
    if reactions is None:
        raise SimulationError(f"{model_file}: no <ground_reactions>: the struts' contacts are not there")
    contacts = {c.get("name"): c for c in reactions.findall("contact")}
    missing = [name for name in strut_contacts if name not in contacts]
    if missing:
        raise SimulationError(
            f"{model_file}: no contact {', '.join(map(repr, missing))}; it has {', '.join(map(repr, contacts))}"
        )
    structure = []
    for name in strut_contacts:
        structure.append(_location_m(contacts[name], f"{model_file}: contact {name!r}"))
        reactions.remove(contacts[name])
    kept = tuple(c.get("name") or "" for c in reactions.findall("contact"))

    external = root.find("external_reactions")
    if external is None:
        external = ET.Element("external_reactions")
        root.insert(list(root).index(reactions) + 1, external)
    for i, (x, y, z) in enumerate(structure):
        for name, direction in ((f"gm_strut_{i}", (0.0, 0.0, -1.0)), (f"gm_roll_{i}", (-1.0, 0.0, 0.0))):
            force = ET.SubElement(external, "force", {"name": name, "frame": "LOCAL"})
            _vector(force, "location", (x / IN_TO_M, y / IN_TO_M, z / IN_TO_M), "IN")
            _vector(force, "direction", direction)
    if imu_structure is not None:
        metrics = root.find("metrics")
        if metrics is None:
            raise SimulationError(f"{model_file}: no <metrics> to put the IMU's location in")
        for loc in metrics.findall("location"):
            if (loc.get("name") or "").upper() == "EYEPOINT":
                metrics.remove(loc)
        eye = _vector(metrics, "location", tuple(c / IN_TO_M for c in imu_structure), "IN")
        eye.set("name", "EYEPOINT")

    target = folder / model
    target.mkdir(parents=True)
    for entry in model_file.parent.iterdir():
        if entry.name != model_file.name:
            os.symlink(entry.resolve(), target / entry.name)
    tree.write(target / model_file.name, encoding="utf-8", xml_declaration=True)
    return CoupledModel(root=folder, structure=tuple(structure), kept_contacts=kept)
