"""``gearmon watch --columns MAP FILE``: follow a flight-data export (CSV) as a recorder or ground station writes it.

:func:`follow` reads the file through the column map (:func:`gearmon.telemetry.columns.read_columns`)
whenever it has grown (polled every ``poll`` [s]), analyses it (:func:`gearmon.pipeline.analyze.analyze_data`)
and yields each landing once, when the file holds ``DEFAULT_DURATION`` [s] of records after its
touchdown (or at the end): the same figures and verdict ``gearmon analyze --columns`` gives the
whole file. A table that cannot be read yet (a half-written row) is read again at the next poll;
its error is said once.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, MutableMapping
from pathlib import Path
from typing import Any

from gearmon.core.calibration import Calibration
from gearmon.core.errors import GearmonError
from gearmon.core.rules import DEFAULT_DURATION
from gearmon.live.watch import WatchEvent
from gearmon.sim.airframe import Airframe
from gearmon.telemetry.columns import ColumnMap, read_columns

#: Pause between looks at the file. [s]
POLL = 1.0
#: Two touchdowns this close are one landing seen twice (re-read of a grown file). [s]
SAME_LANDING = 1.0


def _text(doc: dict[str, Any]) -> str:
    verdict = (doc.get("hard_landing_verdict") or {}).get("text", "")
    sink, peak = (("-" if v is None else format(v, ".2f")) for v in (doc.get("sink_rate"), doc.get("peak_load_factor")))
    figures = f"sink rate {sink} m/s, peak load factor {peak} g"
    return f"landing at t = {doc['touchdown_time']:.2f} s, found by {', '.join(doc['confirmed_by'])}: {figures}; {verdict}"


def follow(
    path: str | Path,
    columns: ColumnMap,
    airframe: Airframe | None,
    *,
    timeout: float | None = None,
    max_landings: int | None = None,
    cache: MutableMapping[str, Calibration] | None = None,
    poll: float = POLL,
    clock: Callable[[], float] = time.monotonic,
    sleep: Callable[[float], None] = time.sleep,
) -> Iterator[WatchEvent]:
    """Yield ``landing`` events as the export ``path`` grows; ``end`` after ``timeout`` [s] or ``max_landings``."""
    from gearmon.pipeline.analyze import analyze_data

    path = Path(path)
    start, size, said = clock(), -1, ""
    seen: list[float] = []
    yield WatchEvent("connected", f"following {path} through the column map {columns.source}")
    while True:
        now_size = path.stat().st_size if path.exists() else -1
        final = timeout is not None and clock() - start >= timeout
        if now_size != size or final:
            size = now_size
            try:
                log = read_columns(path, columns)
                analysis = analyze_data(log, airframe, cache=cache)
            except (GearmonError, OSError) as exc:
                if str(exc) != said:
                    said = str(exc)
                    yield WatchEvent("error", f"{path}: not readable yet: {exc}")
            else:
                end = float(max((float(s.t.max()) for s in log.streams.values() if s.t.size), default=math.nan))
                for landing in analysis.landings:
                    t = landing.touchdown.time
                    if any(abs(t - s) < SAME_LANDING for s in seen) or not (final or t + DEFAULT_DURATION <= end):
                        continue
                    seen.append(t)
                    doc = landing.to_dict()
                    yield WatchEvent("landing", _text(doc), data={"event": "landing", "source": str(path), **doc})
                    if max_landings is not None and len(seen) >= max_landings:
                        yield WatchEvent("end", f"{len(seen)} landing(s) reported")
                        return
        if final:
            yield WatchEvent("end", f"timeout: {len(seen)} landing(s) reported")
            return
        sleep(poll)


__all__ = ["POLL", "follow"]
