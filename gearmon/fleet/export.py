"""Findings for a maintenance system: one record per finding, in the layout of ATA Spec 2000 chapter 11.

``gearmon export TAIL|--fleet --format csv|json [--since] --out FILE`` writes every finding the fleet
store holds: a hard landing (or one whose verdict could not be made), and each strut's assessment that
asks for an action (INSPECT, SERVICE). The records follow chapter 11's logbook record
(a defect written up against an aircraft, its ATA chapter and the corrective action) and its event
record (the hard landing); the field names, and which of chapter 11's are mapped and which left out,
are in ``docs/fleet.md`` ("Export"). The content depends on the database only: exporting again gives
the same bytes.

:func:`findings` reads them (plain dicts, keys ``COLUMNS``); :func:`render` gives the CSV or JSON bytes.
"""

from __future__ import annotations

import csv
import datetime as dt
import io
import json
import math
from collections.abc import Iterable
from typing import Any

from gearmon.core.errors import AirframeError, StoreError
from gearmon.core.rules import ATA_HARD_LANDING, SERVICE_STIFFNESS, ata_chapter

#: Chapter 11's record status change code (TEI CHG): ``N`` a new record.
CHANGE_CODE = "N"
#: Chapter 11's reporting organisation code (TEI ROC) when none is given: ``ZZZZZ``, no CAGE code.
NO_ORGANISATION = "ZZZZZ"
#: The export's columns, in order (docs/fleet.md).
COLUMNS = (
    "record_type",
    "record_id",
    "change_code",
    "reporting_organization",
    "aircraft_registration",
    "aircraft_type",
    "event_date",
    "event_time_utc",
    "landing",
    "position",
    "ata_chapter",
    "finding",
    "status",
    "value",
    "value_low",
    "value_high",
    "unit",
    "threshold",
    "rule",
    "recommended_action",
    "source_log",
    "source_log_sha256",
)
#: Strut verdicts that are findings: those that ask for an action (a WATCH is the fleet status's, not a defect).
FINDING_VERDICTS = ("INSPECT", "SERVICE")
#: A health's interval: this many standard errors either side. [-]
INTERVAL_SIGMAS = 2.0


def _when(utc: float | None) -> tuple[str, str]:
    if utc is None or not math.isfinite(utc):
        return "", ""
    t = dt.datetime.fromtimestamp(utc, tz=dt.UTC)
    return t.strftime("%Y-%m-%d"), t.strftime("%H:%M:%S")


def _number(value: Any) -> float | None:
    return None if value is None or not math.isfinite(float(value)) else round(float(value), 6)


def _chapters(aircraft: str) -> tuple[dict[str, str], str]:
    """The airframe's ATA chapters per strut and its servicing task (the defaults when its file cannot be read)."""
    from gearmon.sim.airframe import load_airframe
    from gearmon.sim.manual import DEFAULT_TASK, manual_of

    try:
        manual = manual_of(load_airframe(aircraft))
    except AirframeError:
        return {}, DEFAULT_TASK
    return dict(manual.ata), manual.task


def _hard_record(base: dict[str, Any], landing: dict[str, Any]) -> dict[str, Any] | None:
    verdict = landing.get("hard_landing_verdict") or {}
    status = verdict.get("status") or ("hard" if landing.get("hard_landing") else "no")
    if status == "no":
        return None
    exceeded = [c for c in verdict.get("checks", []) if c.get("exceeded")]
    check = exceeded[0] if exceeded else {}
    peak = verdict.get("peak") or {}
    is_load = check.get("quantity") == "peak_load_factor"
    if status == "unknown":
        finding = "hard-landing verdict cannot be made: " + str(verdict.get("reason"))
        action = "review the flight data and the crew report; inspect per the AMM if a hard landing is suspected"
    else:
        finding = ("severe hard landing: " if status == "severe" else "hard landing: ") + "; ".join(
            landing.get("hard_landing_reasons", [])
        )
        action = f"hard landing conditional inspection (ATA {ATA_HARD_LANDING}) per {verdict.get('rule') or 'the AMM'}"
    return base | {
        "record_type": "event",
        "record_id": f"{base['record_id']}-HL",
        "position": "",
        "ata_chapter": ATA_HARD_LANDING,
        "finding": finding,
        "status": status.upper(),
        "value": _number(peak.get("estimate") if is_load else check.get("value")),
        "value_low": _number(peak.get("low")) if is_load else None,
        "value_high": _number(peak.get("high")) if is_load else None,
        "unit": check.get("unit", ""),
        "threshold": _number(check.get("threshold")),
        "rule": verdict.get("rule") or "",
        "recommended_action": action,
    }


def _strut_record(
    base: dict[str, Any], name: str, s: dict[str, Any], chapter: str, task: str, service: float
) -> dict[str, Any] | None:
    verdict = s.get("verdict")
    if verdict not in FINDING_VERDICTS:
        return None
    k, ks = s.get("stiffness_ratio"), s.get("stiffness_ratio_sigma")
    value, sigma, unit, threshold = s.get("health"), s.get("health_sigma"), "health (a2/a2_nominal)", service
    if verdict == "INSPECT":  # core.rules.verdict: it bottomed out
        finding, action = "strut bottomed out", "inspect the strut and its attachments per the AMM"
    elif k is not None and k < SERVICE_STIFFNESS:  # SERVICE for its spring (core.rules.verdict)
        value, sigma, unit, threshold = k, ks, "stiffness/nominal", SERVICE_STIFFNESS
        finding, action = "gas charge low", f"service the strut's gas charge per {task}"
    else:
        finding, action = "damper health below the service threshold", f"service or replace the strut per {task}"
    low = None if value is None or sigma is None else value - INTERVAL_SIGMAS * sigma
    high = None if value is None or sigma is None else value + INTERVAL_SIGMAS * sigma
    return base | {
        "record_type": "logbook",
        "record_id": f"{base['record_id']}-{name}",
        "position": name,
        "ata_chapter": chapter,
        "finding": finding,
        "status": verdict,
        "value": _number(value),
        "value_low": _number(low),
        "value_high": _number(high),
        "unit": unit,
        "threshold": _number(threshold),
        "rule": "gearmon identification (docs/identification.md)",
        "recommended_action": action,
    }


def findings(
    store: Any, tails: Iterable[str], *, since: float | None = None, organization: str = NO_ORGANISATION
) -> list[dict[str, Any]]:
    """Every finding of the airframes ``tails`` in the fleet store, in flight order (``since``: UNIX time [s], at or after)."""
    out: list[dict[str, Any]] = []
    for tail in tails:
        doc = store.history(tail)
        chapters, task = _chapters(doc["aircraft"])
        for number, landing in enumerate(doc["landings"], 1):
            order = landing.get("order_utc")
            if since is not None and (order is None or order < since):
                continue
            date, time = _when(landing.get("touchdown_utc") if landing.get("touchdown_utc") is not None else order)
            base = {
                "change_code": CHANGE_CODE,
                "reporting_organization": organization,
                "aircraft_registration": doc["tail"],
                "aircraft_type": doc["aircraft"],
                "event_date": date,
                "event_time_utc": time,
                "landing": number,
                "record_id": f"{doc['tail']}-{number:05d}",
                "source_log": landing["log"],
                "source_log_sha256": landing["log_sha256"],
            }
            hard = _hard_record(dict(base), landing)
            out += [hard] if hard else []
            for name, s in sorted(landing["struts"].items()):
                chapter = chapters.get(name, ata_chapter(name))
                rec = _strut_record(dict(base), name, s, chapter, task, doc["service_health"])
                out += [rec] if rec else []
    return [{c: r.get(c) for c in COLUMNS} for r in out]


def render(records: list[dict[str, Any]], fmt: str) -> bytes:
    """The records as CSV (a header of ``COLUMNS``, empty cells for None, ``\\n`` line ends) or JSON bytes."""
    if fmt == "json":
        return (json.dumps({"columns": list(COLUMNS), "records": records}, indent=2, sort_keys=False) + "\n").encode()
    if fmt != "csv":
        raise StoreError(f"unknown export format {fmt!r}: expected csv or json")
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for r in records:
        writer.writerow({k: "" if v is None else (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
    return buf.getvalue().encode()


__all__ = ["CHANGE_CODE", "COLUMNS", "FINDING_VERDICTS", "NO_ORGANISATION", "findings", "render"]
