"""Hard-landing rules as the aircraft maintenance manuals state them, and the verdict they give.

Three styles of rule (``docs/airframe.md``, section ``[hard_landing]``):

* ``limits``: the airframe's plain limits (``[thresholds] sink_rate`` and ``load_factor``): hard when
  either figure is *exceeded* (``>``).
* ``airbus``: the Airbus AMM 05-51-11 form. Below the maximum landing mass: a hard landing when
  ``load_factor <= peak < load_factor_severe`` or ``sink_rate <= sink < sink_rate_severe``; a severe
  hard landing at or above either upper figure. At or above the maximum landing mass (an overweight
  landing) the lower ``overweight_*`` figures apply. Thresholds are inclusive (``>=``).
* ``boeing``: the Boeing AMM 05-51-01 form. The peak CG load-factor limit depends on the recorder's
  sample rate and falls with the roll angle at touchdown: a table of limits over ``rates`` [Hz] and
  ``roll`` [deg], read linearly in roll (held beyond the last column), at the table's fastest rate not
  above the record's (its slowest when the record is slower still). Hard when the limit is exceeded.

Every :class:`Check` names its rule, the quantity, the value, the threshold and the sample rate it
was judged at; :class:`HardLandingVerdict` gathers them, or says why no verdict can be made
(``unknown``: a clock gap over the touchdown, no load-factor record).

The rate-aware peak (:func:`peak_interval`): a record sampled at ``fs`` reads the peak of a load pulse
at some phase of its samples. From the ratios ``r = recorded / true`` of the load-factor increment
(above 1 g) over the sampling phases, a recorded increment ``d`` bounds the true one to
``[d, d / min r]`` and the phases' median ratio gives the estimate. For a cosine pulse of frequency
``f`` the ratio at phase offset ``u`` is ``cos(2 pi f u)``, ``|u| <= 1 / (2 fs)``: its minimum is
``cos(pi f / fs)`` (:func:`cosine_ratios`).

Units: load factors in g, sink rates in m/s, rates in Hz, roll in degrees at this interface.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.jsonable import clean

#: Rule styles.
STYLES = ("limits", "airbus", "boeing")
#: Verdict statuses, worst first.
STATUSES = ("severe", "hard", "unknown", "no")
#: KPV names of other flight-data analysis tools for the two touchdown figures.
KPV_NAMES = {"peak_load_factor": "acceleration_normal_at_touchdown", "sink_rate": "rate_of_descent_at_touchdown"}


@dataclass(frozen=True)
class Rule:
    """A hard-landing rule of an airframe (see the module notes; figures in g, m/s, Hz, deg, kg).

    Attributes
    ----------
    style : str
        ``limits``, ``airbus`` or ``boeing``.
    name : str
        What the verdict names (``"Boeing 737 AMM 05-51-01"``).
    source : str
        The public source of the figures.
    sink_rate, load_factor : float
        The hard-landing figures (NaN: not used). Boeing: ``load_factor`` unused (the table). [m/s], [g]
    sink_rate_severe, load_factor_severe : float
        Airbus: the severe figures. [m/s], [g]
    max_landing_mass : float
        Airbus: at or above this mass the overweight figures apply (NaN: never). [kg]
    overweight_sink_rate, overweight_load_factor : float
        Airbus: the overweight landing's figures. [m/s], [g]
    rates : tuple of float
        Boeing: the table's recorder rates, increasing. [Hz]
    roll : tuple of float
        Boeing: the table's roll angles, increasing from 0. [deg]
    table : tuple of tuple of float
        Boeing: ``table[i][j]`` the load-factor limit at ``rates[i]`` and ``roll[j]``. [g]
    """

    style: str
    name: str
    source: str = ""
    sink_rate: float = math.nan
    load_factor: float = math.nan
    sink_rate_severe: float = math.nan
    load_factor_severe: float = math.nan
    max_landing_mass: float = math.nan
    overweight_sink_rate: float = math.nan
    overweight_load_factor: float = math.nan
    rates: tuple[float, ...] = ()
    roll: tuple[float, ...] = ()
    table: tuple[tuple[float, ...], ...] = ()

    def boeing_limit(self, rate: float, roll_deg: float) -> tuple[float, float, str]:
        """The table's load-factor limit, the rate it was read at and a note on how. [g], [Hz], [-]"""
        slower = [i for i, r in enumerate(self.rates) if r <= rate * (1.0 + 1e-9)]
        i = slower[-1] if slower else 0
        note = "" if slower else f"recorded at {rate:g} Hz, slower than the table's {self.rates[0]:g} Hz: its limit used"
        row = self.table[i]
        at = min(abs(roll_deg), self.roll[-1])
        if abs(roll_deg) > self.roll[-1]:
            held = f"roll {abs(roll_deg):.1f} deg beyond the table's {self.roll[-1]:g} deg: its limit held"
            note = f"{note}; {held}" if note else held
        return float(np.interp(at, self.roll, row)), self.rates[i], note

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view (NaN becomes None)."""
        keys = ("style", "name", "source", "sink_rate", "load_factor", "sink_rate_severe", "load_factor_severe")
        out = {k: getattr(self, k) for k in keys}
        out |= {k: getattr(self, k) for k in ("max_landing_mass", "overweight_sink_rate", "overweight_load_factor")}
        out |= {"rates": list(self.rates), "roll": list(self.roll), "table": [list(r) for r in self.table]}
        return clean(out)


@dataclass(frozen=True)
class Check:
    """One criterion of a rule, judged.

    Attributes
    ----------
    rule : str
        The rule and criterion (``"Airbus AMM 05-51-11 severe hard landing"``).
    quantity : str
        ``peak_load_factor`` or ``sink_rate``.
    value, threshold : float
        The figure and its threshold. [g] or [m/s]
    unit : str
        ``g`` or ``m/s``.
    level : str
        What exceeding it means: ``hard`` or ``severe``.
    inclusive : bool
        At the threshold already exceeded (``>=``, Airbus) or only above it (``>``).
    rate : float
        The sample rate the value was judged at. [Hz]
    """

    rule: str
    quantity: str
    value: float
    threshold: float
    unit: str
    level: str
    inclusive: bool
    rate: float

    @property
    def exceeded(self) -> bool:
        """True when the value reaches (inclusive) or exceeds the threshold; False for a NaN value."""
        return self.value >= self.threshold if self.inclusive else self.value > self.threshold

    def text(self) -> str:
        """``"peak load factor 2.31 g > 2.2 g (Boeing 737 AMM 05-51-01, at 16 Hz)"``."""
        what = self.quantity.replace("_", " ")
        digits = ".2f"
        op = (">=" if self.inclusive else ">") if self.exceeded else "<"
        if not self.exceeded and not self.inclusive and self.value == self.threshold:
            op = "<="
        figures = f"{what} {self.value:{digits}} {self.unit} {op} {self.threshold:g} {self.unit}"
        return f"{figures} ({self.rule}, at {self.rate:.3g} Hz)"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view."""
        out = {k: getattr(self, k) for k in ("rule", "quantity", "value", "threshold", "unit", "level", "inclusive", "rate")}
        return clean(out | {"exceeded": self.exceeded})


@dataclass(frozen=True)
class PeakInterval:
    """The true peak load factor from a record's peak at its rate (the rate-aware peak). [g]

    ``low`` is the recorded peak, ``high`` its bound (infinite when the rate cannot bound it),
    ``estimate`` the phases' median.
    """

    recorded: float
    estimate: float
    low: float
    high: float
    rate: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view (an unbounded ``high`` becomes None)."""
        return clean({k: getattr(self, k) for k in ("recorded", "estimate", "low", "high", "rate")})


@dataclass(frozen=True)
class HardLandingVerdict:
    """A landing's hard-landing verdict under a rule.

    Attributes
    ----------
    status : str
        ``severe``, ``hard``, ``no`` or ``unknown`` (no verdict can be made: ``reason`` says why).
    rule : Rule
        The rule applied.
    rate : float
        The load-factor record's sample rate. [Hz]
    checks : tuple of Check
        Every criterion judged.
    reason : str
        For ``unknown``: why; else notes on how the rule was read (roll, rate, mass).
    peak : PeakInterval or None
        The rate-aware peak.
    roll : float
        The roll angle at touchdown (NaN unknown). [deg]
    """

    status: str
    rule: Rule
    rate: float
    checks: tuple[Check, ...] = ()
    reason: str = ""
    peak: PeakInterval | None = None
    roll: float = math.nan
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def hard(self) -> bool | None:
        """True for a hard or severe landing, False for none, None when unknown."""
        return None if self.status == "unknown" else self.status in ("hard", "severe")

    @property
    def reasons(self) -> tuple[str, ...]:
        """The exceeded checks' texts (empty: not hard)."""
        return tuple(c.text() for c in self.checks if c.exceeded)

    def text(self) -> str:
        """One line: ``"hard landing: YES - ..."``, ``"hard landing: no (...)"`` or ``"hard landing: cannot be judged: ..."``."""
        if self.status == "unknown":
            return f"hard landing: cannot be judged ({self.rule.name}): {self.reason}"
        if self.hard:
            head = "SEVERE - " if self.status == "severe" else "YES - "
            return "hard landing: " + head + "; ".join(self.reasons)
        return "hard landing: no (" + "; ".join(c.text() for c in self.checks) + ")"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view (keys in ``docs/analyze.md``)."""
        return clean(
            {
                "status": self.status,
                "hard": self.hard,
                "rule": self.rule.name,
                "style": self.rule.style,
                "source": self.rule.source,
                "rate": self.rate,
                "roll": self.roll,
                "checks": [c.to_dict() for c in self.checks],
                "reason": self.reason or None,
                "notes": list(self.notes),
                "peak": self.peak.to_dict() if self.peak else None,
                "text": self.text(),
            }
        )


def judge(
    rule: Rule, sink: float, peak: float, rate: float, *, roll_deg: float = math.nan, mass: float = math.nan
) -> HardLandingVerdict:
    """The verdict of ``rule`` on a landing's sink rate [m/s] and peak CG load factor [g] recorded at ``rate`` [Hz].

    ``roll_deg`` is the roll at touchdown [deg] (Boeing; unknown: the table's last column, its lowest
    limit); ``mass`` the landing mass [kg] (Airbus; unknown: the below-MLW figures, noted).
    """
    notes: list[str] = []
    checks: list[Check] = []
    if rule.style == "boeing":
        roll = roll_deg
        if not math.isfinite(roll_deg):
            roll = rule.roll[-1]
            notes.append(f"roll at touchdown not recorded: judged at the table's {roll:g} deg (its lowest limit)")
        limit, at, note = rule.boeing_limit(rate, roll)
        notes += [note] if note else []
        checks.append(Check(rule.name, "peak_load_factor", peak, limit, "g", "hard", False, at))
        if math.isfinite(rule.sink_rate):
            checks.append(Check(rule.name, "sink_rate", sink, rule.sink_rate, "m/s", "hard", False, rate))
    elif rule.style == "airbus":
        heavy = math.isfinite(mass) and math.isfinite(rule.max_landing_mass) and mass >= rule.max_landing_mass
        if not math.isfinite(mass) and math.isfinite(rule.max_landing_mass):
            notes.append("landing mass unknown: judged below the maximum landing mass")
        if heavy:
            name = f"{rule.name} overweight landing ({mass:.0f} kg >= {rule.max_landing_mass:.0f} kg)"
            checks.append(Check(name, "peak_load_factor", peak, rule.overweight_load_factor, "g", "hard", True, rate))
            checks.append(Check(name, "sink_rate", sink, rule.overweight_sink_rate, "m/s", "hard", True, rate))
        else:
            checks.append(Check(rule.name + " hard landing", "peak_load_factor", peak, rule.load_factor, "g", "hard", True, rate))
            checks.append(Check(rule.name + " hard landing", "sink_rate", sink, rule.sink_rate, "m/s", "hard", True, rate))
            severe = rule.name + " severe hard landing"
            checks.append(Check(severe, "peak_load_factor", peak, rule.load_factor_severe, "g", "severe", True, rate))
            checks.append(Check(severe, "sink_rate", sink, rule.sink_rate_severe, "m/s", "severe", True, rate))
    else:
        checks.append(Check(rule.name, "sink_rate", sink, rule.sink_rate, "m/s", "hard", False, rate))
        checks.append(Check(rule.name, "peak_load_factor", peak, rule.load_factor, "g", "hard", False, rate))
    levels = {c.level for c in checks if c.exceeded}
    status = "severe" if "severe" in levels else "hard" if levels else "no"
    missing = sorted({c.quantity.replace("_", " ") for c in checks if not math.isfinite(c.value)})
    if status == "no" and missing:  # an exceeded figure is hard whatever else is missing; a missing one cannot say no
        reason = f"the {' and the '.join(missing)} could not be measured"
        return HardLandingVerdict("unknown", rule, rate, tuple(checks), reason, roll=roll_deg, notes=tuple(notes))
    return HardLandingVerdict(status, rule, rate, tuple(checks), roll=roll_deg, notes=tuple(notes))


def unknown(rule: Rule, rate: float, reason: str, *, roll_deg: float = math.nan) -> HardLandingVerdict:
    """The verdict that cannot be made, and why."""
    return HardLandingVerdict("unknown", rule, rate, reason=reason, roll=roll_deg)


def cosine_ratios(frequency: float, fs: float, phases: int = 64) -> FloatArray:
    """Recorded / true peak of a cosine pulse of ``frequency`` [Hz] sampled at ``fs`` [Hz], per phase offset.

    The samples nearest the peak sit at offsets ``u`` uniform over ``[-1/(2 fs), 1/(2 fs)]``: the
    ratio is ``cos(2 pi f u)`` (clipped at 0 past a quarter period).
    """
    u = (np.arange(phases) + 0.5) / phases / fs - 0.5 / fs
    return np.clip(np.cos(2.0 * math.pi * frequency * u), 0.0, 1.0)


def sampled_ratios(pulse: FloatArray, fs_pulse: float, fs: float, level: float = 1.0) -> FloatArray:
    """Recorded / true peak increment of ``pulse`` (load factor [g] at ``fs_pulse`` [Hz]) sampled at ``fs`` [Hz], per phase.

    ``fs_pulse / fs`` need not be an integer: each phase's samples are the nearest of the pulse's.
    """
    step = fs_pulse / fs
    true = float(np.max(pulse)) - level
    if not true > 0:
        return np.ones(1)
    phases = max(1, round(step))
    out = np.empty(phases)
    for k in range(phases):
        idx = np.round(np.arange(k, pulse.size - 0.5, step)).astype(int)
        out[k] = (float(np.max(pulse[idx[idx < pulse.size]])) - level) / true
    return out


def recorder_peak(load: FloatArray, rate: float, recorder_rate: float) -> float:
    """The peak [g] a recorder at ``recorder_rate`` [Hz] reads of ``load`` [g] sampled at ``rate`` [Hz]: the median
    over its sampling phases of the decimated record's maximum (the record's own maximum when not faster)."""
    x = np.asarray(load, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return math.nan
    step = rate / recorder_rate
    if step < 1.5:
        return float(np.max(x))
    peaks = [float(np.max(x[np.round(np.arange(k, x.size - 0.5, step)).astype(int)])) for k in range(round(step))]
    return float(np.median(peaks))


def judge_record(
    rule: Rule, sink: float, load: FloatArray, rate: float, *, roll_deg: float = math.nan, mass: float = math.nan
) -> HardLandingVerdict:
    """:func:`judge` on a load-factor record [g] at ``rate`` [Hz]: a Boeing-style rule on a record faster than its
    table's fastest rate judges what a recorder at that rate reads (:func:`recorder_peak`), noted."""
    peak = float(np.max(load)) if np.size(load) else math.nan
    if rule.style != "boeing" or not rate > rule.rates[-1] * 1.5:
        return judge(rule, sink, peak, rate, roll_deg=roll_deg, mass=mass)
    table_rate = rule.rates[-1]
    value = recorder_peak(load, rate, table_rate)
    note = (
        f"recorded at {rate:.0f} Hz, judged as a {table_rate:g} Hz recorder reads it: {value:.2f} g "
        f"(the median of its sampling phases; the {rate:.0f} Hz peak {peak:.2f} g)"
    )
    v = judge(rule, sink, value, table_rate, roll_deg=roll_deg, mass=mass)
    return HardLandingVerdict(v.status, rule, rate, v.checks, v.reason, v.peak, v.roll, (*v.notes, note))


def peak_interval(recorded: float, fs: float, ratios: Sequence[float] | FloatArray, level: float = 1.0) -> PeakInterval:
    """The rate-aware peak: the recorded peak [g] at ``fs`` [Hz] and the phases' ratios (see the module notes)."""
    r = np.asarray(ratios, dtype=float)
    d = recorded - level
    if not math.isfinite(recorded) or r.size == 0:
        return PeakInterval(recorded, math.nan, recorded, math.nan, fs)
    if d <= 0:
        return PeakInterval(recorded, recorded, recorded, recorded, fs)
    worst, median = float(np.min(r)), float(np.median(r))
    high = level + d / worst if worst > 0 else math.inf
    estimate = level + d / median if median > 0 else math.inf
    return PeakInterval(recorded, estimate, recorded, high, fs)


__all__ = [
    "KPV_NAMES",
    "STATUSES",
    "STYLES",
    "Check",
    "HardLandingVerdict",
    "PeakInterval",
    "Rule",
    "cosine_ratios",
    "judge",
    "judge_record",
    "peak_interval",
    "recorder_peak",
    "sampled_ratios",
    "unknown",
]
