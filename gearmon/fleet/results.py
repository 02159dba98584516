"""What the fleet store returns: an ingest's result and an airframe's status."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from gearmon.core.jsonable import clean
from gearmon.core.rules import ATA_HARD_LANDING, ata_chapter
from gearmon.fleet import baseline as bl
from gearmon.fleet import tracking as hl


@dataclass(frozen=True)
class IngestResult:
    """What ingesting one log did.

    Attributes
    ----------
    status : str
        ``new``, ``duplicate`` (the same SHA-256 stored) or ``removed`` (removed by ``gearmon remove`` and
        not restored: refused).
    tail : str
        The airframe the log is stored under (for a duplicate: the one it was first ingested for; removed: from).
    landings : int
        Landings stored (0 for a duplicate). [-]
    hard_landings : int
        Of those, hard landings (the airframe is then INSPECT until ``gearmon ack``). [-]
    log_id : int
        Row id of the log.
    notes : tuple of str
        Landings matched with stored ones of other sources (:mod:`gearmon.fleet.duplicates`); when the log was removed. [-]
    """

    status: str
    tail: str
    landings: int = 0
    hard_landings: int = 0
    log_id: int = 0
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class AirframeStatus:
    """One airframe of the fleet: its struts' health and whether it needs inspection.

    Attributes
    ----------
    tail, aircraft : str
        Tail number and aircraft type (the name or folder given to ``--aircraft``).
    service_health : float
        The airframe's service threshold. [-]
    logs, landings : int
        Stored logs and landings. [-]
    first_utc, last_utc : float or None
        Order time of the first and latest landing (UNIX). [s]
    struts : list of StrutHealth
        Per strut, after the latest landing.
    inspect : list of dict
        Hard landings not yet acknowledged (``landing_id``, ``utc``, ``log``, ``reasons``).
    last_inspection : str or None
        UTC (ISO 8601) of the latest ``gearmon ack``.
    baselines : dict of str to Baseline
        Struts without a nominal damper: the baseline their health is relative to (:mod:`gearmon.fleet.baseline`).
    """

    tail: str
    aircraft: str
    service_health: float
    logs: int
    landings: int
    first_utc: float | None
    last_utc: float | None
    struts: list[hl.StrutHealth] = field(default_factory=list)
    inspect: list[dict[str, Any]] = field(default_factory=list)
    last_inspection: str | None = None
    baselines: dict[str, bl.Baseline] = field(default_factory=dict)

    @property
    def status(self) -> str:
        """INSPECT after an unacknowledged hard landing, else the worst strut's status."""
        if self.inspect:
            return "INSPECT"
        return hl.worst([s.status for s in self.struts])

    def sort_key(self) -> tuple[int, float, float, str]:
        """Worst first: status, then the soonest forecast, then the lowest health."""
        soonest = min((s.forecast.landings for s in self.struts if math.isfinite(s.forecast.landings)), default=math.inf)
        lowest = min((s.state.health for s in self.struts if s.state.assessed), default=math.inf)
        return hl.STATUS_ORDER.index(self.status), soonest, lowest, self.tail

    def actions(self) -> list[str]:
        """What to do, most urgent first."""
        out = []
        for event in self.inspect:
            out.append(f"inspect the gear: hard landing ({'; '.join(event['reasons'])}), then `gearmon ack {self.tail}`")
        ranked = sorted(self.struts, key=lambda s: (hl.STATUS_ORDER.index(s.status), s.forecast.landings))
        out.extend(s.action() for s in ranked if s.status in ("SERVICE", "WATCH") or s.state.jump)
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view (keys in ``docs/fleet.md``)."""
        return clean(
            {
                "tail": self.tail,
                "aircraft": self.aircraft,
                "status": self.status,
                "service_health": self.service_health,
                "logs": self.logs,
                "landings": self.landings,
                "first_utc": self.first_utc,
                "last_utc": self.last_utc,
                "last_inspection": self.last_inspection,
                "inspect": [event | {"ata": ATA_HARD_LANDING} for event in self.inspect],
                "actions": self.actions(),
                "struts": [s.to_dict() | {"ata": ata_chapter(s.strut)} for s in self.struts],
                "baselines": {name: b.to_dict() for name, b in sorted(self.baselines.items())},
            }
        )
