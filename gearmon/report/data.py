"""What a maintenance report shows, read from the fleet store (no plotting, no HTML here).

:func:`collect` gathers one airframe's status (:meth:`gearmon.fleet.store.Store.status`), its landings in
order with each strut's measured and tracked health (:meth:`gearmon.fleet.store.Store.history`), the
stored JSON ``detail`` of every landing and assessment (reasons a strut was not assessed, sampling
rates, fuselage sources, calibration range), its logs (format, duration, bad packets, warnings such
as clock gaps), its inspections, the airframe definition and each strut's linear calibration, and
the latest landing's records re-read from its log (:mod:`gearmon.report.records`).

Nothing is written to the store; the schema is read as ``docs/fleet.md`` documents it.
"""

from __future__ import annotations

import datetime as dt
import json
import math
from collections.abc import MutableMapping
from dataclasses import dataclass, field
from typing import Any

from gearmon import __version__
from gearmon.core.calibration import Calibration
from gearmon.core.errors import GearmonError
from gearmon.core.jsonable import unclean
from gearmon.core.rules import DEFAULT_DURATION
from gearmon.fleet.store import AirframeStatus, Store
from gearmon.report.records import LatestRecords, latest_records
from gearmon.sim.airframe import Airframe, load_airframe

#: The method's reference, printed in every report's footer.
PAPER_REFERENCE = (
    "T. Sireteanu, A.-M. Mitu, G. Ghita, Condition monitoring of vehicle dampers using shock excitation: "
    "damping efficiency index (eq. 16), Id -> zeta2 calibration (eq. 19, Fig. 10); health by the restoring-force "
    "method (S. F. Masri, T. K. Caughey, J. Appl. Mech. 46 (1979) 433-447)"
)


@dataclass(frozen=True)
class StrutSummary:
    """One strut over the airframe's landings.

    Attributes
    ----------
    name : str
        Strut name.
    number : list of int
        Landing number (1 = the airframe's first stored landing) of each stored assessment. [-]
    measured, measured_sigma : list of float
        Health measured at each landing (NaN where not assessed) and its spread. [-]
    tracked, tracked_sigma : list of float
        Kalman estimate after each landing and its 1-sigma. [-]
    damping_index, zeta2 : list of float
        ``Id`` and ``zeta2`` of each landing (NaN where not assessed). [-]
    assessed : int
        Landings where the strut was assessed. [-]
    not_assessed : dict of str to list of int
        Why the strut was not assessed, with the landing numbers. [-]
    out_of_range : list of int
        Landings whose index fell outside the paper's calibration range (its zeta2 clipped). [-]
    warned : dict of str to list of int
        The assessments' warnings (the paper's index on its descending branch, a bottoming, a poor
        fit), with the landing numbers; the numbers in a warning's text are per landing, so the key is
        the warning up to its first colon. [-]
    rates : list of float
        Distinct record rates seen. [Hz]
    fuselage_sources : list of str
        Distinct fuselage sources seen.
    """

    name: str
    number: list[int] = field(default_factory=list)
    measured: list[float] = field(default_factory=list)
    measured_sigma: list[float] = field(default_factory=list)
    tracked: list[float] = field(default_factory=list)
    tracked_sigma: list[float] = field(default_factory=list)
    damping_index: list[float] = field(default_factory=list)
    zeta2: list[float] = field(default_factory=list)
    assessed: int = 0
    not_assessed: dict[str, list[int]] = field(default_factory=dict)
    out_of_range: list[int] = field(default_factory=list)
    warned: dict[str, list[int]] = field(default_factory=dict)
    rates: list[float] = field(default_factory=list)
    fuselage_sources: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class ReportData:
    """Everything one airframe's report shows.

    Attributes
    ----------
    status : AirframeStatus
        Status and actions after the latest landing.
    landings : list of dict
        :meth:`Store.history` landings in order, each with ``number``, ``log_id``, ``notes``, and per
        strut ``reason``, ``in_range`` and ``identification_method`` from the stored detail.
    struts : list of StrutSummary
        Per strut, in the airframe definition's order.
    logs : list of dict
        Stored logs: ``id``, ``path``, ``format``, ``duration_s`` [s], ``bad_packets``, ``segments``,
        ``warnings``, ``ingested_utc``, ``landings``.
    inspections : list of dict
        ``utc``, ``note``, ``landing_upto``.
    maintenance : list of dict
        ``gearmon service`` actions in order: ``strut``, ``kind``, ``utc``, ``health`` [-], ``note``.
    removals : list of dict
        Logs taken out with ``gearmon remove``: ``utc``, ``path``, ``sha256``, ``landings``, ``note``.
    hard_landings : list of dict
        Every hard landing: the landing entry plus ``acknowledged`` (bool).
    airframe : Airframe or None
        The definition, when it still loads.
    airframe_note : str or None
        Why it does not.
    calibrations : dict of str to Calibration
        Per strut, the linear ``Id -> zeta2`` calibration for ``DEFAULT_DURATION`` records.
    latest : LatestRecords or None
        The latest landing's records (None without landings or airframe).
    database : str
        The store's file.
    generated_utc : str
        When the report was made (ISO 8601).
    version : str
        gearmon's version.
    """

    status: AirframeStatus
    landings: list[dict[str, Any]]
    struts: list[StrutSummary]
    logs: list[dict[str, Any]]
    inspections: list[dict[str, Any]]
    hard_landings: list[dict[str, Any]]
    maintenance: list[dict[str, Any]]
    removals: list[dict[str, Any]]
    airframe: Airframe | None
    airframe_note: str | None
    calibrations: dict[str, Calibration]
    latest: LatestRecords | None
    database: str
    generated_utc: str
    version: str = __version__

    @property
    def assessed_landings(self) -> int:
        """Landings where at least one strut was assessed. [-]"""
        return sum(1 for entry in self.landings if any(s["health"] is not None for s in entry["struts"].values()))


def _strut_order(names: list[str], frame: Airframe | None) -> list[str]:
    defined = [s.name for s in frame.struts] if frame else []
    return [n for n in defined if n in names] + sorted(n for n in names if n not in defined)


def _load_frame(aircraft: str) -> tuple[Airframe | None, str | None]:
    """The airframe definition, or None and why it no longer loads."""
    try:
        return load_airframe(aircraft), None
    except (GearmonError, UnicodeDecodeError) as exc:  # UnicodeDecodeError: the definition is no longer UTF-8 text
        return None, f"the airframe definition {aircraft!r} no longer loads ({exc}): no calibration curves or records"


def _stored_details(
    db: Any, airframe_id: int
) -> tuple[dict[int, tuple[int, dict[str, Any]]], dict[tuple[int, str], dict[str, Any]]]:
    """The stored JSON ``detail`` of every landing (with its log id) and of every assessment, by id."""
    landing_detail: dict[int, tuple[int, dict[str, Any]]] = {}
    strut_detail: dict[tuple[int, str], dict[str, Any]] = {}
    for lid, log_id, ldoc, strut, sdoc in db.execute(
        "SELECT l.id, l.log_id, l.detail, a.strut, a.detail FROM landings l LEFT JOIN assessments a ON a.landing_id = l.id "
        "WHERE l.airframe_id = ?",
        (airframe_id,),
    ):
        if lid not in landing_detail:
            landing_detail[lid] = (log_id, json.loads(ldoc))
        if strut is not None:
            strut_detail[(lid, strut)] = json.loads(sdoc)
    return landing_detail, strut_detail


def _add_strut(sm: StrutSummary, number: int, s: dict[str, Any], sdoc: dict[str, Any]) -> None:
    """Annotate one landing's strut entry ``s`` from its stored detail and add it to the strut's summary."""
    s["reason"] = sdoc.get("reason")
    s["in_range"] = sdoc.get("paper_in_range", sdoc.get("in_range"))
    s["warnings"] = sdoc.get("warnings") or []
    s["contact_time"] = sdoc.get("contact_time")
    s["identification_method"] = sdoc.get("identification_method")
    sm.number.append(number)
    sm.measured.append(unclean(s["health"]))
    sm.measured_sigma.append(unclean(s["health_sigma"]))
    sm.tracked.append(unclean(s["tracked_health"]))
    sm.tracked_sigma.append(unclean(s["tracked_health_sigma"]))
    sm.damping_index.append(unclean(s["damping_index"]) if s["health"] is not None else math.nan)
    sm.zeta2.append(unclean(s["zeta2"]) if s["health"] is not None else math.nan)
    if s["health"] is None:
        sm.not_assessed.setdefault(s["reason"] or "not assessed (no reason stored)", []).append(number)
    else:
        if s["in_range"] is False:
            sm.out_of_range.append(number)
        for warning in s["warnings"]:
            sm.warned.setdefault(warning.split(":", 1)[0], []).append(number)
    rate = sdoc.get("rate")
    if rate is not None and round(rate, 1) not in sm.rates:
        sm.rates.append(round(rate, 1))
    source = sdoc.get("fuselage_source")
    if source and source not in sm.fuselage_sources:
        sm.fuselage_sources.append(source)


def _annotate_landings(
    landings: list[dict[str, Any]],
    names: list[str],
    landing_detail: dict[int, tuple[int, dict[str, Any]]],
    strut_detail: dict[tuple[int, str], dict[str, Any]],
) -> list[StrutSummary]:
    """Number the landings and add their stored details in place; each strut's summary, in ``names`` order."""
    summaries = {n: StrutSummary(n) for n in names}
    for number, entry in enumerate(landings, 1):
        log_id, ldoc = landing_detail[entry["landing_id"]]
        entry["number"] = number
        entry["log_id"] = log_id
        entry["notes"] = ldoc.get("notes", [])
        entry["segment"] = ldoc.get("segment", 0)
        entry["confirmed_by"] = ldoc.get("confirmed_by", [])
        for name, s in entry["struts"].items():
            _add_strut(summaries[name], number, s, strut_detail.get((entry["landing_id"], name), {}))
    return [
        StrutSummary(**{**sm.__dict__, "assessed": sum(1 for h in sm.measured if math.isfinite(h))}) for sm in summaries.values()
    ]


def _stored_logs(db: Any, airframe_id: int, landings: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The airframe's stored logs in order, each with its count of landings."""
    per_log: dict[int, int] = {}
    for entry in landings:
        per_log[entry["log_id"]] = per_log.get(entry["log_id"], 0) + 1
    return [
        {
            "id": i,
            "path": path,
            "sha256": sha,
            "format": fmt,
            "duration_s": duration,
            "bad_packets": bad,
            "segments": segments,
            "warnings": json.loads(warnings),
            "ingested_utc": ingested,
            "landings": per_log.get(i, 0),
        }
        for i, path, sha, fmt, duration, bad, segments, warnings, ingested in db.execute(
            "SELECT id, path, sha256, format, duration_s, bad_packets, segments, warnings, ingested_utc FROM logs "
            "WHERE airframe_id = ? ORDER BY id",
            (airframe_id,),
        )
    ]


def _inspections(db: Any, airframe_id: int) -> list[dict[str, Any]]:
    """The airframe's recorded inspections in order."""
    return [
        {"utc": utc, "note": note, "landing_upto": upto}
        for utc, note, upto in db.execute(
            "SELECT utc, note, landing_upto FROM inspections WHERE airframe_id = ? ORDER BY id", (airframe_id,)
        )
    ]


def _calibrations(
    frame: Airframe | None, struts: list[StrutSummary], cache: MutableMapping[str, Calibration] | None
) -> dict[str, Calibration]:
    """Per strut, the linear calibration for ``DEFAULT_DURATION`` records (none when nothing was assessed)."""
    from gearmon.core import assess

    calibrations: dict[str, Calibration] = {}
    if frame is not None and any(s.assessed for s in struts):
        for definition in frame.struts:
            calibrations[definition.name] = assess.linear_calibration(
                frame.quarter_car(definition),
                duration=DEFAULT_DURATION,
                zeta1=frame.calibration_zeta1,
                sigmas=frame.calibration_sigma,
                cache=cache,
            )
    return calibrations


def _latest(db: Any, frame: Airframe, landings: list[dict[str, Any]], logs: list[dict[str, Any]]) -> LatestRecords | None:
    """The latest landing's records, re-read from its log."""
    last = landings[-1]
    log = next(g for g in logs if g["id"] == last["log_id"])
    same_log = [
        float(t)
        for (t,) in db.execute(
            "SELECT touchdown_time_s FROM landings WHERE log_id = ? AND id != ?", (last["log_id"], last["landing_id"])
        )
    ]
    contacts = {name: s.get("contact_time") for name, s in last["struts"].items()}
    return latest_records(
        log["path"], log["sha256"], frame, int(last["segment"] or 0), float(last["touchdown_time"]), same_log, contacts
    )


def collect(
    store: Store,
    tail: str,
    *,
    cache: MutableMapping[str, Calibration] | None = None,
    records: bool = True,
) -> ReportData:
    """Gather one airframe's report from the store (see the module notes).

    Parameters
    ----------
    store : Store
        The open fleet store.
    tail : str
        Tail number.
    cache : mutable mapping, optional
        Calibration cache (e.g. :class:`gearmon.pipeline.cache.CalibrationCache`).
    records : bool
        Re-read the latest landing's log for its records.

    Raises
    ------
    StoreError
        For an unknown tail (the stored tails are listed).
    """
    status = store.status(tail)
    history = store.history(tail)
    db = store.db
    (airframe_id,) = db.execute("SELECT id FROM airframes WHERE tail = ?", (tail,)).fetchone()
    frame, frame_note = _load_frame(status.aircraft)
    landing_detail, strut_detail = _stored_details(db, airframe_id)
    landings = history["landings"]
    struts = _annotate_landings(landings, _strut_order(list(history["struts"]), frame), landing_detail, strut_detail)
    logs = _stored_logs(db, airframe_id, landings)
    open_ids = {event["landing_id"] for event in status.inspect}
    hard = [entry | {"acknowledged": entry["landing_id"] not in open_ids} for entry in landings if entry["hard_landing"]]
    inspections = _inspections(db, airframe_id)
    calibrations = _calibrations(frame, struts, cache)
    latest = _latest(db, frame, landings, logs) if records and frame is not None and landings else None
    return ReportData(
        status=status,
        landings=landings,
        struts=struts,
        logs=logs,
        inspections=inspections,
        hard_landings=hard,
        maintenance=history["maintenance"],
        removals=history["removals"],
        airframe=frame,
        airframe_note=frame_note,
        calibrations=calibrations,
        latest=latest,
        database=str(store.path),
        generated_utc=dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
    )


@dataclass(frozen=True)
class FleetData:
    """The fleet overview: every airframe's status, worst first.

    Attributes
    ----------
    airframes : list of AirframeStatus
        Worst first (:meth:`Store.fleet`).
    database : str
        The store's file.
    generated_utc : str
        When the report was made (ISO 8601).
    version : str
        gearmon's version.
    """

    airframes: list[AirframeStatus]
    database: str
    generated_utc: str
    version: str = __version__

    @property
    def counts(self) -> dict[str, int]:
        """Airframes per status."""
        out: dict[str, int] = {}
        for a in self.airframes:
            out[a.status] = out.get(a.status, 0) + 1
        return out


def collect_fleet(store: Store) -> FleetData:
    """Every airframe's status, worst first."""
    return FleetData(store.fleet(), str(store.path), dt.datetime.now(dt.UTC).isoformat(timespec="seconds"))
