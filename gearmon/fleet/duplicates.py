"""One landing from several sources: the tlog and the CSV export of a flight, ``watch`` and the post-flight log.

Their bytes differ, so the SHA-256 does not catch them; their touchdowns do. Two landings of one
airframe whose touchdown UTCs are at most :data:`SAME_LANDING` apart are one landing: the sources'
touchdown times differ by the detection's spread (within 0.5 s of the impact, ``docs/analyze.md``)
and their clocks' offsets (SYSTEM_TIME is read to the microsecond), while two real landings of one
airframe are a circuit apart (minutes; a touch-and-go's bounce belongs to its landing). The landing
is kept from the richer source (:func:`richness`), stored once, with a note saying so: the other
source's reading would count twice in the tracked health and shrink its sigma as if independent.
A landing without a UTC (a log that carries none) is never matched.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from gearmon.fleet.backends import Connection

#: Touchdown UTCs of one airframe at most this far apart are one landing. [s]
SAME_LANDING = 5.0


def richness(struts: Sequence[dict[str, Any]]) -> tuple[int, int]:
    """How much a landing's source tells: the struts assessed, and of those the ones read from their own gear
    accelerometer (not from the CG IMU alone); compared as a tuple, a tie keeps the landing stored first. [-, -]

    The health's standard error is no measure of it: a CG-only reading can report a smaller one than the
    gear's, and two exports of one flight differ in it by rounding only.
    """
    assessed = [s for s in struts if s.get("assessable")]
    return len(assessed), sum(1 for s in assessed if s.get("method") != "cg_only")


@dataclass
class Resolution:
    """What to store of a log's landings against those stored before.

    Attributes
    ----------
    keep : list of (landing, list of str)
        The log's landings to store, each with the notes to add to it.
    skipped : list of str
        One note per landing of the log not stored (the stored one is as rich or richer). [-]
    replaced : int
        Stored landings deleted because this log's is richer (the tracks must then be rebuilt). [-]
    """

    keep: list[tuple[Any, list[str]]]
    skipped: list[str]
    replaced: int = 0


#: The stored landings of a tail whose touchdown UTC lies in ``[?, ?]``: (id, touchdown UTC, its log's path).
NEAR_SQL = (
    "SELECT l.id, l.touchdown_utc, g.path FROM landings l JOIN logs g ON g.id = l.log_id "
    "JOIN airframes a ON a.id = l.airframe_id WHERE a.tail = ? AND l.touchdown_utc BETWEEN ? AND ? ORDER BY l.id"
)


def window(landings: Sequence[Any]) -> tuple[float, float] | None:
    """The UTC span [s] to look stored landings up in (:data:`NEAR_SQL`): the log's touchdowns +- :data:`SAME_LANDING`;
    None when no landing has a UTC."""
    utcs = [u for u in (landing.touchdown_utc for landing in landings) if u is not None and math.isfinite(u)]
    return (min(utcs) - SAME_LANDING, max(utcs) + SAME_LANDING) if utcs else None


def resolve(db: Connection, near: Sequence[tuple[Any, ...]], landings: Sequence[Any]) -> Resolution:
    """Match a log's landings with the airframe's stored ones (same touchdown within :data:`SAME_LANDING`).

    Parameters
    ----------
    db : Connection
        Inside the ingest's transaction (the airframe's lock held).
    near : sequence of rows
        :data:`NEAR_SQL`'s rows for the tail over :func:`window` (read with the ingest's first queries: no
        round trip of its own on PostgreSQL).
    landings : sequence of Landing
        The log's landings (``touchdown_utc`` [s], ``to_dict()``).
    """
    out = Resolution([], [])
    for landing in landings:
        utc = landing.touchdown_utc
        stored = [r for r in near if utc is not None and math.isfinite(utc) and abs(float(r[1]) - utc) <= SAME_LANDING]
        if not stored:
            out.keep.append((landing, []))
            continue
        landing_id, other_utc, path = stored[0]
        theirs = [json.loads(d) for (d,) in db.execute("SELECT detail FROM assessments WHERE landing_id = ?", (landing_id,))]
        apart = f"touchdown UTCs {abs(utc - other_utc):.2f} s apart, within {SAME_LANDING:g} s"
        if richness(landing.to_dict()["struts"]) > richness(theirs):
            db.execute("DELETE FROM landings WHERE id = ?", (landing_id,))
            out.replaced += 1
            out.keep.append((landing, [f"one landing with the one stored from {path} ({apart}); kept from this richer source"]))
        else:
            out.skipped.append(
                f"the landing at t = {landing.touchdown.time:.2f} s is the one stored from {path} ({apart}); "
                "kept from there (as rich or richer), not stored twice"
            )
    return out


__all__ = ["NEAR_SQL", "SAME_LANDING", "Resolution", "resolve", "richness", "window"]
