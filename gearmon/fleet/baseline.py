"""Baseline learning: a strut's health relative to its own first landings, for an unknown nominal damper.

A user's own UAV rarely comes with its damper coefficient. Its airframe file may leave
``damper_a2`` out (``gearmon.sim.airframe``); the strut is still identified at every landing (its
``a2`` [N (s/m)^alpha], :mod:`gearmon.core.assess`), but ``a2 / a2_nominal`` has no denominator. The
fleet store supplies one: the mean ``a2`` of the strut's first ``N`` assessed landings (the
airframe's ``baseline_landings``), formed again after each maintenance action on the strut
(``gearmon service``: a serviced or replaced damper is the new reference). Health is then
``a2 / baseline`` for every landing from the baseline's first on; landings before the baseline is
complete are held back (not tracked) and enter the track, relative to it, once it is.

The baseline's standard error is the larger of its landings' scatter over ``sqrt(N)`` and their
propagated standard errors; a relative health's standard error adds it in quadrature to the
landing's own. Pure: no database, only numbers in and out.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class Reading:
    """One stored assessment of a strut whose health is relative to its baseline.

    Attributes
    ----------
    order : float
        The landing's place in the airframe's order (its UTC). [s]
    a2, a2_sigma : float or None
        Identified damper coefficient and its standard error; None when not assessed. [N (s/m)^alpha]
    landings : int
        Assessed landings forming the baseline (the airframe's ``baseline_landings`` when it was analysed). [landings]
    """

    order: float
    a2: float | None
    a2_sigma: float | None
    landings: int


@dataclass(frozen=True)
class Baseline:
    """A strut's baseline as the store holds it.

    Attributes
    ----------
    a2, a2_sigma : float
        Mean identified damper coefficient of its landings and its standard error; NaN while
        still learning. [N (s/m)^alpha]
    landings : int
        Assessed landings in it so far. [landings]
    needed : int
        Assessed landings it needs. [landings]
    since : float or None
        Order (UTC) of the maintenance action it restarted from; None: the strut's first landing. [s]
    first, last : float or None
        Orders (UTC) of its first and last landing. [s]
    """

    a2: float
    a2_sigma: float
    landings: int
    needed: int
    since: float | None
    first: float | None
    last: float | None

    @property
    def formed(self) -> bool:
        """True once it holds its ``needed`` landings."""
        return self.landings >= self.needed

    def to_dict(self) -> dict[str, object]:
        """JSON-ready view (NaN becomes None)."""
        a2 = self.a2 if math.isfinite(self.a2) else None
        sigma = self.a2_sigma if math.isfinite(self.a2_sigma) else None
        return {
            "a2": a2,
            "a2_sigma": sigma,
            "landings": self.landings,
            "needed": self.needed,
            "formed": self.formed,
            "since_utc": self.since,
            "first_utc": self.first,
            "last_utc": self.last,
        }


def _form(values: Sequence[tuple[float, float, float]], needed: int, since: float | None) -> Baseline:
    """The baseline of ``(order, a2, a2_sigma)`` triples (at most ``needed`` of them)."""
    n = len(values)
    if n < needed:
        first = values[0][0] if values else None
        last = values[-1][0] if values else None
        return Baseline(math.nan, math.nan, n, needed, since, first, last)
    a2 = [v[1] for v in values]
    mean = sum(a2) / n
    scatter = math.sqrt(sum((x - mean) ** 2 for x in a2) / (n - 1) / n)
    propagated = math.sqrt(sum(v[2] ** 2 for v in values)) / n
    return Baseline(mean, max(scatter, propagated), n, needed, since, values[0][0], values[-1][0])


Relative = tuple[float | None, float | None]


def relative_health(readings: Sequence[Reading], resets: Sequence[float]) -> tuple[list[Relative], Baseline]:
    """Each reading's health relative to the baseline in force, and the strut's current baseline.

    Parameters
    ----------
    readings : sequence of Reading
        The strut's assessments in landing order. [-]
    resets : sequence of float
        Orders (UTC) of the maintenance actions on the strut, ascending: each starts a new baseline. [s]

    Returns
    -------
    list of (health, sigma), Baseline
        Per reading, ``(a2 / baseline, its standard error)`` [-], or ``(None, None)`` for one not
        assessed or one whose baseline is not yet formed; and the baseline after the last reading.
    """
    out: list[Relative] = [(None, None)] * len(readings)
    pending = list(resets)
    since: float | None = None
    # readings split into epochs at the resets; each epoch forms its own baseline
    epochs: list[tuple[float | None, list[int]]] = [(None, [])]
    for i, r in enumerate(readings):
        while pending and pending[0] < r.order:
            since = pending.pop(0)
            epochs.append((since, []))
        epochs[-1][1].append(i)
    while pending:  # actions after the last landing: a baseline to learn from scratch
        epochs.append((pending.pop(0), []))
    current = Baseline(math.nan, math.nan, 0, readings[-1].landings if readings else 0, None, None, None)
    for since, members in epochs:
        needed = readings[members[0]].landings if members else (readings[-1].landings if readings else 0)
        assessed = [i for i in members if readings[i].a2 is not None and math.isfinite(readings[i].a2 or math.nan)]
        values = [(readings[i].order, float(readings[i].a2), float(readings[i].a2_sigma or 0.0)) for i in assessed[:needed]]  # type: ignore[arg-type]
        current = _form(values, needed, since)
        if not current.formed:
            continue
        for i in assessed:
            a2, sigma = float(readings[i].a2), float(readings[i].a2_sigma or 0.0)  # type: ignore[arg-type]
            h = a2 / current.a2
            out[i] = (h, math.hypot(sigma / current.a2, h * current.a2_sigma / current.a2))
    return out, current
