"""What an airframe file says in the maintenance manual's terms: its hard-landing rule, servicing band, ATA chapters.

The sections ``[hard_landing]``, ``[servicing]`` and ``[ata]`` of ``gearmon.toml`` (``docs/airframe.md``),
read from the airframe's file beside :func:`gearmon.sim.airframe.load_airframe` (which ignores them).
Without ``[hard_landing]`` the rule is the ``limits`` style on ``[thresholds]`` (sink rate and load factor).
A bad value raises :class:`~gearmon.core.errors.AirframeError` naming the file, the key and what was expected.
"""

from __future__ import annotations

import itertools
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

from gearmon.core.errors import AirframeError
from gearmon.core.hard_landing import STYLES, Rule
from gearmon.core.rules import ata_chapter
from gearmon.sim.airframe import Airframe

#: Default servicing tolerance: the gas pressure within this fraction of the nominal curve. [-]
DEFAULT_TOLERANCE = 0.10
#: What the report names when the file gives no servicing task.
DEFAULT_TASK = "the AMM's servicing task"

_FIGURES = {  # key: (low, high) [m/s] or [g] or [kg]
    "sink_rate": (0.1, 20.0),
    "load_factor": (1.0, 20.0),
    "sink_rate_severe": (0.1, 20.0),
    "load_factor_severe": (1.0, 20.0),
    "max_landing_mass": (0.1, 1.0e7),
    "overweight_sink_rate": (0.1, 20.0),
    "overweight_load_factor": (1.0, 20.0),
}
_REQUIRED = {
    "limits": ("sink_rate", "load_factor"),
    "airbus": ("sink_rate", "load_factor", "sink_rate_severe", "load_factor_severe"),
    "boeing": (),
}


@dataclass(frozen=True)
class Manual:
    """An airframe's rule, servicing band and ATA chapters.

    Attributes
    ----------
    rule : Rule
        The hard-landing rule.
    tolerance : float
        Servicing band: the gas pressure within this fraction of the nominal curve. [-]
    task : str
        The servicing task the report names.
    ata : dict
        Strut name to ATA chapter (``32-10`` main gear, ``32-20`` nose gear).
    """

    rule: Rule
    tolerance: float = DEFAULT_TOLERANCE
    task: str = DEFAULT_TASK
    ata: Mapping[str, str] = field(default_factory=dict)


def manual_of(airframe: Airframe) -> Manual:
    """The airframe's :class:`Manual`, read from its file (cached by path and modification time)."""
    path = Path(airframe.path)
    try:
        stamp = path.stat().st_mtime_ns
    except OSError:
        stamp = -1
    return _read(str(path), stamp, airframe.name, airframe.sink_rate_limit, airframe.load_factor_limit, _names(airframe))


def _names(airframe: Airframe) -> tuple[str, ...]:
    return tuple(s.name for s in airframe.struts)


@lru_cache(maxsize=32)
def _read(path: str, stamp: int, name: str, sink: float, load: float, struts: tuple[str, ...]) -> Manual:
    doc: Mapping[str, Any] = {}
    if stamp >= 0:
        try:
            doc = tomllib.loads(Path(path).read_text(encoding="utf-8"))
        except (OSError, tomllib.TOMLDecodeError) as exc:
            raise AirframeError(f"{path}: cannot read its [hard_landing] section: {exc}") from None
    limits = Rule("limits", f"{name} limits ([thresholds])", "the airframe file", sink_rate=sink, load_factor=load)
    raw = doc.get("hard_landing")
    rule = limits if raw is None else _rule(path, raw, name)
    serv = _table(path, doc, "servicing")
    tolerance = serv.get("pressure_tolerance", DEFAULT_TOLERANCE)
    if not _is_number(tolerance) or not 0.0 < tolerance < 1.0:
        raise AirframeError(f"{path}: [servicing] pressure_tolerance = {tolerance!r}: expected a fraction in (0, 1)")
    task = serv.get("task", DEFAULT_TASK)
    if not isinstance(task, str) or not task:
        raise AirframeError(f"{path}: [servicing] task = {task!r}: expected a non-empty string")
    given = _table(path, doc, "ata")
    ata = {s: ata_chapter(s) for s in struts}
    for key, value in given.items():
        if key not in ata or not isinstance(value, str) or not value:
            names = ", ".join(struts)
            raise AirframeError(f"{path}: [ata] {key} = {value!r}: expected a strut of the file ({names}) = a chapter")
        ata[key] = value
    return Manual(rule, float(tolerance), task, ata)


def _table(path: str, doc: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    value = doc.get(key, {})
    if not isinstance(value, dict):
        raise AirframeError(f"{path}: [{key}] must be a table")
    return value


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _rule(path: str, raw: Any, name: str) -> Rule:
    if not isinstance(raw, dict):
        raise AirframeError(f"{path}: [hard_landing] must be a table")
    style = raw.get("style")
    if style not in STYLES:
        raise AirframeError(f"{path}: [hard_landing] style = {style!r}: expected one of {', '.join(STYLES)}")
    figures: dict[str, float] = {}
    for key, (lo, hi) in _FIGURES.items():
        if key in raw:
            value = raw[key]
            if not _is_number(value) or not lo <= value <= hi:
                raise AirframeError(f"{path}: [hard_landing] {key} = {value!r}: expected a number from {lo:g} to {hi:g}")
            figures[key] = float(value)
    missing = [k for k in _REQUIRED[style] if k not in figures]
    if missing:
        raise AirframeError(f"{path}: [hard_landing] style {style!r} needs {', '.join(missing)}")
    if style == "airbus":
        for key in ("sink_rate", "load_factor"):
            if figures[key + "_severe"] <= figures[key]:
                raise AirframeError(f"{path}: [hard_landing] {key}_severe must be above {key}")
        if "max_landing_mass" in figures and not {"overweight_sink_rate", "overweight_load_factor"} <= figures.keys():
            raise AirframeError(f"{path}: [hard_landing] max_landing_mass needs overweight_sink_rate and overweight_load_factor")
    text = raw.get("name", f"{name} hard-landing rule")
    source = raw.get("source", "")
    if not isinstance(text, str) or not isinstance(source, str) or not source:
        raise AirframeError(f"{path}: [hard_landing] needs name (a string) and source (the public source of its figures)")
    rates, roll, table = _boeing(path, raw) if style == "boeing" else ((), (), ())
    return Rule(style, text, source, rates=rates, roll=roll, table=table, **figures)


def _increasing(path: str, raw: Mapping[str, Any], key: str, lo: float, hi: float) -> tuple[float, ...]:
    value = raw.get(key)
    ok = isinstance(value, list) and value and all(_is_number(v) and lo <= v <= hi for v in value)
    if not ok or any(b <= a for a, b in itertools.pairwise(value)):  # type: ignore[arg-type]
        raise AirframeError(f"{path}: [hard_landing] {key} = {value!r}: expected increasing numbers in {lo:g} to {hi:g}")
    return tuple(float(v) for v in value)  # type: ignore[union-attr]


def _boeing(path: str, raw: Mapping[str, Any]) -> tuple[tuple[float, ...], tuple[float, ...], tuple[tuple[float, ...], ...]]:
    rates = _increasing(path, raw, "rates", 0.5, 10000.0)
    roll = _increasing(path, raw, "roll", 0.0, 90.0)
    if roll[0] != 0.0:
        raise AirframeError(f"{path}: [hard_landing] roll must start at 0 (wings level), got {roll[0]:g}")
    table = raw.get("load_factor_table")
    shape_ok = isinstance(table, list) and len(table) == len(rates)
    shape_ok = shape_ok and all(isinstance(r, list) and len(r) == len(roll) for r in table)  # type: ignore[union-attr]
    if not shape_ok or not all(_is_number(v) and 1.0 <= v <= 20.0 for r in table for v in r):  # type: ignore[union-attr]
        raise AirframeError(
            f"{path}: [hard_landing] load_factor_table: expected {len(rates)} rows (one per rate) of {len(roll)} limits "
            "(one per roll angle) from 1 to 20 g"
        )
    return rates, roll, tuple(tuple(float(v) for v in r) for r in table)  # type: ignore[union-attr]


__all__ = ["DEFAULT_TASK", "DEFAULT_TOLERANCE", "Manual", "manual_of"]
