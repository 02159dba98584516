"""Text formatting of the ``gearmon`` commands: table cells, times and the human-readable reports.

Pure functions from the ``--json`` documents (or the store's status objects) to the text the
commands print: a missing or non-finite value as ``-``, ``value+-sigma`` cells, the paper's clipped
zeta2 marked ``*``, UTC times, and the reports of ``simulate``, ``simulate --series``, ``analyze`` and
``status TAIL``. Nothing here reads a file or imports the library beyond the standard library.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any


def fmt(value: Any, spec: str) -> str:
    """``value`` in ``spec``, ``-`` for a missing or non-finite value."""
    return "-" if value is None or (isinstance(value, float) and not math.isfinite(value)) else format(value, spec)


def pm(value: Any, sigma: Any, spec: str) -> str:
    """``value+-sigma`` in ``spec``, ``-`` for a missing value."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{format(value, spec)}+-{fmt(sigma, spec)}"


def strut_warnings(struts: Sequence[dict[str, Any]], indent: str) -> list[str]:
    """One line per warning of each strut, ``INDENT`` then ``NAME: WARNING``."""
    return [f"{indent}{s['name']}: {w}" for s in struts for w in s.get("warnings") or []]


def paper_clipped(s: dict[str, Any]) -> bool:
    """The strut's paper zeta2 is the end of its calibration's range, not a reading (``paper_in_range`` false)."""
    return s.get("paper_zeta2") is not None and s.get("paper_in_range") is False


def paper_cell(s: dict[str, Any], width: int) -> str:
    """The paper's zeta2 in a table cell: ``0.280*`` when clipped to its calibration's range (:func:`clipped_notes`)."""
    if paper_clipped(s):
        return f"{s['paper_zeta2']:.3f}*".rjust(width)
    return fmt(s.get("paper_zeta2"), f"{width}.3f")


def clipped_notes(struts: Sequence[dict[str, Any]], indent: str) -> list[str]:
    """One line per strut whose paper zeta2 the table marks ``*``: its Id outside the calibration's range."""
    return [
        f"{indent}* {s['name']}: Id {fmt(s.get('damping_index'), '.3f')} is out of range of the paper's calibration "
        f"(paper_in_range false): the paper zeta2 {s['paper_zeta2']:.3f} is clipped to the range's end, not a reading"
        for s in struts
        if paper_clipped(s)
    ]


def utc_text(unix: float) -> str:
    """UNIX seconds as ``YYYY-MM-DD HH:MM:SS.mmm UTC``. [s]"""
    import datetime

    return datetime.datetime.fromtimestamp(unix, datetime.UTC).strftime("%Y-%m-%d %H:%M:%S.%f")[:-3] + " UTC"


def utc_minutes(unix: float | None) -> str:
    """UNIX seconds as ``YYYY-MM-DD HH:MM`` (UTC), ``-`` for a missing time. [s]"""
    import datetime

    if unix is None or not math.isfinite(unix):
        return "-"
    return datetime.datetime.fromtimestamp(unix, datetime.UTC).strftime("%Y-%m-%d %H:%M")


def simulate_table(doc: dict[str, Any]) -> str:
    """The text report of one ``simulate --json`` document."""
    rows = [
        f"gearmon simulate: {doc['aircraft']} (JSBSim {doc['jsbsim_model']}), {doc['mass']:.0f} kg, "
        f"noise {doc['noise']:g} m/s^2 RMS, record {doc['duration']:g} s, world {doc.get('world', 'quarter-car')}",
        "",
        f"{'strut':<11} {'contact':>7} {'force':>6} {'stroke':>6} {'Id':>6} {'paper':>6} {'zeta2 est':>13} {'zeta2':>6} "
        f"{'health est':>11} {'health':>6} {'stiff est':>11} {'stiff':>5}  verdict",
        f"{'':<11} {'[m/s]':>7} {'[kN]':>6} {'[m]':>6} {'[-]':>6} {'zeta2':>6} {'[-]':>13} {'true':>6} "
        f"{'[-]':>11} {'true':>6} {'[-]':>11} {'true':>5}",
    ]
    for s in doc["struts"]:
        force = None if s["peak_strut_force"] is None else s["peak_strut_force"] / 1000.0
        verdict = s["verdict"] + ("" if s["assessable"] else f" ({s['reason']})")
        rows.append(
            f"{s['name']:<11} {fmt(s['contact_sink_rate'], '7.2f')} {fmt(force, '6.1f')} {fmt(s['max_stroke'], '6.3f')} "
            f"{fmt(s['damping_index'], '6.3f')} {paper_cell(s, 6)} {pm(s['zeta2'], s['zeta2_sigma'], '.3f'):>13} "
            f"{fmt(s['zeta2_true'], '6.3f')} {pm(s['health'], s['health_sigma'], '.2f'):>11} {fmt(s['health_true'], '6.2f')} "
            f"{pm(s['stiffness_ratio'], s['stiffness_ratio_sigma'], '.2f'):>11} {fmt(s['stiffness_true'], '5.2f')}  {verdict}"
        )
    limits = doc["thresholds"]
    warnings = strut_warnings(doc["struts"], "  ")
    rows += [
        "",
        "zeta2 est, health and stiffness: identified from the two accelerometers (docs/identification.md); "
        "paper zeta2: the paper's index through its calibration",
        f"sink rate at touchdown: {doc['sink_rate']:.2f} m/s (limit {limits['sink_rate']:g} m/s)",
        f"peak load factor at the CG: {doc['peak_load_factor']:.2f} g (limit {limits['load_factor']:g} g)",
        "hard landing: " + ("YES - " + "; ".join(doc["hard_landing_reasons"]) if doc["hard_landing"] else "no"),
    ]
    rows += clipped_notes(doc["struts"], "")
    if warnings:
        rows += ["warnings:", *warnings]
    return "\n".join(rows)


def series_table(docs: list[dict[str, Any]]) -> str:
    """One line per landing of ``simulate --series``: its boot UTC, files and each strut's health, estimated and true."""
    names = [s["name"] for s in docs[0]["struts"]]
    rows = [
        f"gearmon simulate --series: {len(docs)} landings of {docs[0]['aircraft']} at {docs[0]['sink_rate']:.2f} m/s; "
        "health estimated / true per strut",
        f"{'#':>3} {'boot (UTC)':<20}" + "".join(f" {n:>17}" for n in names) + "  files",
    ]
    for k, doc in enumerate(docs, 1):
        cells = "".join(
            f" {pm(s['health'], s['health_sigma'], '.3f'):>11} {fmt(s['health_true'], '5.2f')}" for s in doc["struts"]
        )
        files = ", ".join(f for f in (doc.get("tlog", {}).get("path"), doc.get("csv")) if f)
        rows.append(f"{k:>3} {doc['boot_utc'][:19].replace('T', ' '):<20}{cells}  {files or '-'}")
    return "\n".join(rows)


def landing_verdict_lines(landing: dict[str, Any], limits: dict[str, Any]) -> list[str]:
    """The lines of one landing's figures and hard-landing verdict: rule, value, threshold and rate, or why none is made."""
    verdict = landing.get("hard_landing_verdict")
    figures = (
        f"    sink rate {fmt(landing['sink_rate'], '.2f')} m/s, peak load factor {fmt(landing['peak_load_factor'], '.2f')} g"
    )
    if verdict is None:
        hard = "YES - " + "; ".join(landing["hard_landing_reasons"]) if landing["hard_landing"] else "no"
        return [f"{figures} (limits {limits['sink_rate']:g} m/s, {limits['load_factor']:g} g), hard landing: {hard}"]
    rows = [f"{figures}; {verdict['text']}"]
    if verdict["hard"]:
        rows.append(f"    ATA {landing['ata']}: hard landing conditional inspection")
    rows += [f"    {note}" for note in verdict["notes"]]
    return rows


def analyze_text(doc: dict[str, Any]) -> str:
    """The human-readable report of one log's ``--json`` entry."""
    limits = doc["thresholds"]
    rows = [
        f"{doc['path']}: {doc['format']}, {fmt(doc['duration'], '.1f')} s of autopilot clock, "
        f"{doc['segments']} boot segment(s), {doc['bad_packets']} bad packet(s), {len(doc['landings'])} landing(s)"
    ]
    rows += [f"  warning: {w}" for w in doc["warnings"]]
    for i, landing in enumerate(doc["landings"], 1):
        utc = landing["touchdown_utc"]
        when = f"t = {landing['touchdown_time']:.2f} s on the log's clock" + (
            f" ({utc_text(utc)})" if utc is not None else " (the log carries no UTC)"
        )
        extra = []
        if landing["bounces"]:
            extra.append(f"{len(landing['bounces'])} bounce(s)")
        if landing["touch_and_go"]:
            extra.append("touch-and-go")
        extra.append("found by " + ", ".join(landing["confirmed_by"]))
        rows.append(f"  landing {i}: {when}, {'; '.join(extra)}")
        rows += landing_verdict_lines(landing, limits)
        for note in landing["notes"]:
            rows.append(f"    {note}")
        if landing["struts"]:
            rows.append(
                f"    {'strut':<11} {'V0':>5} {'Id':>6} {'paper':>6} {'zeta2':>13} {'health':>11} {'stiffness':>11} "
                f"{'f id':>5} {'fit':>5}  verdict"
            )
            rows.append(
                f"    {'':<11} {'[m/s]':>5} {'[-]':>6} {'zeta2':>6} {'[-]':>13} {'[-]':>11} {'[-]':>11} {'[Hz]':>5} {'[-]':>5}"
            )
        for s in landing["struts"]:
            verdict = s["verdict"] + ("" if s["assessable"] else f" ({s['reason']})")
            if s.get("ata") and s["verdict"] in ("SERVICE", "INSPECT", "WATCH"):
                verdict += f" (ATA {s['ata']})"
            if s.get("method") == "cg_only":
                verdict += " (from the CG IMU alone)"
            if s.get("health_reference") == "baseline":
                a2 = f"{fmt(s['a2'], '.4g')} +- {fmt(s['a2_sigma'], '.2g')} N (s/m)^alpha"
                verdict += f" (no damper_a2: a2 {a2}; its health is relative to its own first landings: gearmon status)"
            rows.append(
                f"    {s['name']:<11} {fmt(s['contact_sink_rate'], '5.2f')} {fmt(s['damping_index'], '6.3f')} "
                f"{paper_cell(s, 6)} {pm(s['zeta2'], s['zeta2_sigma'], '.3f'):>13} "
                f"{'baseline' if s.get('health_reference') == 'baseline' else pm(s['health'], s['health_sigma'], '.2f'):>11} "
                f"{pm(s['stiffness_ratio'], s['stiffness_ratio_sigma'], '.2f'):>11} "
                f"{fmt(s['frequency_identified'], '5.2f')} {fmt(s['fit_quality'], '5.3f')}  {verdict}"
            )
        rows += clipped_notes(landing["struts"], "    ")
        rows += strut_warnings(landing["struts"], "    warning: ")
    return "\n".join(rows)


def _ata_of_action(action: str, st: Any) -> str:
    """`` (ATA 05-51)`` after a hard landing's inspection, `` (ATA 32-10)`` after a strut's action; else nothing."""
    from gearmon.core.rules import ATA_HARD_LANDING, ata_chapter

    if action.startswith("inspect the gear"):
        return f" (ATA {ATA_HARD_LANDING})"
    strut = next((s.strut for s in st.struts if s.strut in action.split()), None)
    return f" (ATA {ata_chapter(strut)})" if strut else ""


def status_text(st: Any) -> str:
    """One airframe's status (``Store.status``): its struts' tracked health, drift, forecast and baselines."""
    lines = [
        f"{st.tail} ({st.aircraft}): {st.status}, {st.landings} landing(s) in {st.logs} log(s), "
        f"{utc_minutes(st.first_utc)} to {utc_minutes(st.last_utc)}; service below health {st.service_health:g}",
    ]
    lines += [f"  ! {a}{_ata_of_action(a, st)}" for a in st.actions()]
    lines.append(f"  {'strut':<11} {'status':<8} {'health':>14} {'drift/100':>15} {'service in (90 %)':>22} {'assessed':>9}")
    for s in st.struts:
        fc = s.forecast
        when = "-" if not math.isfinite(fc.landings) else f"{fc.landings:.0f} ({fmt(fc.low, '.0f')}-{fmt(fc.high, '.0f')})"
        if fc.landings == 0:
            when = "now"
        if s.status == "NO DATA":  # the filter's prior is no measurement: nothing to show
            health, drift = f"{'-':>14}", f"{'-':>15}"
        else:
            health = f"{s.state.health:>7.3f} +- {s.state.health_sigma:.3f}"
            drift = f"{s.drift_per_100:>+7.3f} +- {100 * s.state.drift_sigma:.3f}"
        lines.append(f"  {s.strut:<11} {s.status:<8} {health} {drift} {when:>22} {s.state.assessed:>4}/{s.state.landings:<4}")
    if not st.struts:
        lines.append("  no landings stored")
    for name, b in sorted(st.baselines.items()):  # struts without a nominal damper
        since = "its first landing" if b.since is None else f"its service at {utc_minutes(b.since)}"
        if b.formed:
            lines.append(
                f"  {name}: health relative to its baseline a2 {b.a2:.4g} +- {b.a2_sigma:.2g} N (s/m)^alpha, the mean of "
                f"{b.landings} assessed landings from {since}"
            )
        else:
            lines.append(f"  {name}: learning its baseline: {b.landings} of {b.needed} assessed landings since {since}")
    return "\n".join(lines)
