"""Render the maintenance report: Jinja2 templates (autoescaped) to one self-contained HTML file, and PDF.

:func:`render_report` turns a :class:`gearmon.report.data.ReportData` into HTML: plots embedded as
base64 PNG data URIs, CSS inline, no script and no external resource, so the file shows the same
offline and prints on A4 or Letter (``@page`` margins, page-break rules). :func:`write_pdf` prints
that HTML with WeasyPrint (optional dependency, ``pip install 'gearmon[report]'``).
:func:`airframe_report` and :func:`fleet_report` are the entry points of ``gearmon report``.
"""

from __future__ import annotations

import datetime as dt
import math
from collections.abc import MutableMapping
from pathlib import Path
from typing import Any

import jinja2
import numpy as np

from gearmon import __version__
from gearmon.core.calibration import Calibration
from gearmon.core.errors import GearmonError
from gearmon.core.jsonable import unclean
from gearmon.core.outputs import atomic_write, check_outputs
from gearmon.core.rules import ATA_HARD_LANDING, DEFAULT_DURATION, STATUS_ORDER, ata_chapter
from gearmon.fleet.store import Store
from gearmon.report import figures
from gearmon.report.data import PAPER_REFERENCE, FleetData, ReportData, StrutSummary, collect, collect_fleet
from gearmon.sim.manual import manual_of

#: Paper sizes ``write_pdf`` accepts (CSS ``@page size``).
PAGE_SIZES = {"a4": "A4", "letter": "letter"}
#: Landings whose reasons are listed one by one in the data-quality notes; beyond, a count. [-]
LISTED_LANDINGS = 12


def _fmt(value: Any, spec: str = ".3f") -> str:
    """A number formatted, or an en dash for None / NaN."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "\u2013"
    return format(value, spec)


def _utc(unix: Any) -> str:
    """UNIX time [s] or an ISO 8601 stamp (the store's audit times) as ``YYYY-MM-DD HH:MM:SS`` UTC: one format
    for every time in a report, to the second as the landings table needs it (two landings of a touch-and-go
    fall in one minute); an en dash for none."""
    if isinstance(unix, str):
        try:
            when = dt.datetime.fromisoformat(unix)
        except ValueError:
            return unix
        unix = (when if when.tzinfo else when.replace(tzinfo=dt.UTC)).timestamp()
    if unix is None or not math.isfinite(float(unix)):
        return "\u2013"
    return dt.datetime.fromtimestamp(float(unix), dt.UTC).strftime("%Y-%m-%d %H:%M:%S")


def _numbers(numbers: list[int]) -> str:
    """``3, 7, 9`` or, past ``LISTED_LANDINGS``, ``3, 7, 9, ...``."""
    shown = ", ".join(str(n) for n in numbers[:LISTED_LANDINGS])
    return shown + (", \u2026" if len(numbers) > LISTED_LANDINGS else "")


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("gearmon.report", "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["num"] = _fmt
    env.filters["utc"] = _utc
    env.filters["numbers"] = _numbers
    env.filters["basename"] = lambda path: Path(str(path)).name
    return env


def _below_since(summary: StrutSummary, threshold: float) -> int | None:
    """The landing from which the tracked health stays below the threshold (None: it is not below)."""
    since = None
    for number, health in zip(summary.number, summary.tracked, strict=True):
        if health < threshold:
            since = number if since is None else since
        else:
            since = None
    return since


def _forecast_text(strut: Any, summary: StrutSummary | None) -> str:
    fc = strut.forecast
    if strut.status == "NO DATA":
        return "not assessed yet"
    if fc.landings == 0:
        since = _below_since(summary, strut.threshold) if summary is not None else None
        return f"now: below the threshold since landing {since}" if since else "now: below the threshold"
    if not math.isfinite(fc.landings):
        return "no significant decline"
    high = f"{fc.high:.0f}" if math.isfinite(fc.high) else "\u221e"
    return f"about {fc.landings:.0f} landings (90 %: {fc.low:.0f}\u2013{high})"


def _strut_model(frame: Any, definition: Any) -> dict[str, float]:
    """The strut's nominal spring as the identification fits it: tangent stiffness and gas spring
    (``inf``: a linear spring). [N/m], [m], [-]"""
    car = frame.quarter_car(definition)
    return {
        "nominal_stiffness": float(np.asarray(car.k2)),
        "gas_length": float(np.asarray(car.gas_length)),
        "gas_exponent": float(np.asarray(car.gas_exponent)),
    }


def _action_positions(data: ReportData, strut: str) -> list[float]:
    """Where each maintenance action on the strut falls on the landing axis: ``k + 0.5`` after landing ``k``. [-]"""
    times = [float(e["order_utc"]) for e in data.landings]
    return [0.5 + sum(1 for t in times if t <= float(m["order_utc"])) for m in data.maintenance if m["strut"] == strut]


def _rule_thresholds(landings: list[dict[str, Any]]) -> tuple[list[float] | None, list[float] | None]:
    """Per landing, the sink-rate and load-factor thresholds its verdict was judged against (None: no verdicts stored)."""
    if not any(e.get("hard_landing_verdict") for e in landings):
        return None, None
    out: dict[str, list[float]] = {"sink_rate": [], "peak_load_factor": []}
    for e in landings:
        checks = (e.get("hard_landing_verdict") or {}).get("checks") or []
        for quantity, values in out.items():
            first = [c["threshold"] for c in checks if c.get("quantity") == quantity and c.get("level") == "hard"]
            values.append(float(first[0]) if first and first[0] is not None else math.nan)
    return out["sink_rate"], out["peak_load_factor"]


def _servicing(section: dict[str, Any], frame: Any, strut: str, stored: dict[str, Any]) -> None:
    """The servicing chart and state of a gas strut from its latest stored stiffness ratio (``report.servicing``)."""
    from gearmon.report.servicing import servicing_figure

    drawn = servicing_figure(frame, strut, unclean(stored.get("stiffness_ratio")), unclean(stored.get("stiffness_ratio_sigma")))
    if drawn is not None:
        section["servicing"], section["servicing_state"] = figures.data_uri(drawn[0]), drawn[1]


def _strut_sections(data: ReportData) -> list[dict[str, Any]]:
    status = {s.strut: s for s in data.status.struts}
    hard = [e["number"] for e in data.landings if e["hard_landing"]]
    out = []
    for sm in data.struts:
        st = status.get(sm.name)
        section: dict[str, Any] = {"name": sm.name, "summary": sm, "status": st.status if st else "NO DATA"}
        section["ata"] = manual_of(data.airframe).ata.get(sm.name) if data.airframe is not None else ata_chapter(sm.name)
        section["servicing"] = None
        section["trend"] = None
        if st is not None and sm.assessed:
            section["trend"] = figures.data_uri(
                figures.trend_figure(
                    sm.name, sm.number, sm.measured, sm.measured_sigma, sm.tracked, sm.tracked_sigma, st.threshold,
                    st.state.drift, st.forecast, hard, _action_positions(data, sm.name),
                )
            )  # fmt: skip
        section["records"], section["records_note"], section["index_stored"] = None, None, None
        section["damper"] = None
        latest = data.latest
        if latest is not None and sm.name in latest.struts:
            rec = latest.struts[sm.name]
            section["records"] = figures.data_uri(figures.records_figure(rec))
            stored = data.landings[-1]["struts"].get(sm.name, {})
            if data.airframe is not None:
                definition = data.airframe.strut(sm.name)
                section["damper"] = figures.data_uri(
                    figures.damper_figure(
                        rec,
                        alpha=definition.damper_alpha,
                        nominal_a2=definition.damper_a2,
                        sprung_mass=data.airframe.sprung_mass(definition),
                        health=unclean(stored.get("health")),
                        health_sigma=unclean(stored.get("health_sigma")),
                        stiffness_ratio=unclean(stored.get("stiffness_ratio")),
                        fit_quality=unclean(stored.get("fit_quality")),
                        method=stored.get("identification_method"),
                        reason=stored.get("reason"),
                        **_strut_model(data.airframe, definition),
                    )
                )
                section["damper_health"] = (stored.get("health"), stored.get("health_sigma"))
                _servicing(section, data.airframe, sm.name, stored)
                section["damper_method"] = stored.get("identification_method")
            section["records_rate"] = rec.fs
            section["records_source"] = rec.fuselage_source
            section["index_recomputed"] = rec.index
            section["index_stored"] = data.landings[-1]["struts"].get(sm.name, {}).get("damping_index")
        elif latest is not None:
            section["records_note"] = latest.note or latest.missing.get(sm.name, "no records")
        elif data.landings:
            section["records_note"] = data.airframe_note or "no records"
        cal: Calibration | None = data.calibrations.get(sm.name)
        section["calibration"] = None
        if cal is not None and sm.assessed:
            section["calibration"] = figures.data_uri(
                figures.calibration_figure(sm.name, cal, sm.damping_index, sm.zeta2, sm.measured)
            )
            section["calibration_range"] = cal.valid_index_range
        out.append(section)
    return out


def _quality_notes(data: ReportData) -> list[str]:
    notes = []
    if data.airframe_note:
        notes.append(data.airframe_note)
    for sm in data.struts:
        for reason, numbers in sm.not_assessed.items():
            notes.append(f"{sm.name} not assessed in {len(numbers)} landing(s) ({_numbers(numbers)}): {reason}")
        if sm.out_of_range:
            notes.append(
                f"{sm.name}: the paper's index outside its calibration's range in {len(sm.out_of_range)} landing(s) "
                f"({_numbers(sm.out_of_range)}); the paper's zeta2 is clipped to the range (the identification is not)"
            )
        for warning, numbers in sm.warned.items():
            notes.append(f"{sm.name}: {warning} in {len(numbers)} landing(s) ({_numbers(numbers)})")
    for entry in data.landings:
        for note in entry["notes"]:
            notes.append(f"landing {entry['number']}: {note}")
    return notes


def _rates(data: ReportData) -> list[str]:
    return [
        f"{sm.name}: records at {', '.join(f'{r:g}' for r in sm.rates)} Hz; fuselage from {', '.join(sm.fuselage_sources)}"
        for sm in data.struts
        if sm.rates
    ]


#: More open hard landings than this are one action in the headline (each is in the hard-landings table). [-]
LISTED_INSPECTIONS = 3


def _headline_actions(st: Any) -> list[str]:
    """``AirframeStatus.actions()``, with many open hard landings folded into one inspection."""
    actions = st.actions()
    if len(st.inspect) <= LISTED_INSPECTIONS:
        return actions
    folded = (
        f"inspect the gear: {len(st.inspect)} hard landings not yet acknowledged (listed under Hard landings), "
        f"then `gearmon ack {st.tail}`"
    )
    return [folded, *actions[len(st.inspect) :]]


def _count(items: Any) -> dict[str, int]:
    out: dict[str, int] = {}
    for item in items:
        out[item] = out.get(item, 0) + 1
    return out


def render_report(data: ReportData) -> str:
    """One airframe's report as a self-contained HTML document.

    Parameters
    ----------
    data : ReportData
        What :func:`gearmon.report.data.collect` gathered.
    """
    st = data.status
    actions = _headline_actions(st)
    landings_fig = None
    if data.landings:  # also when no strut can be identified: the peak-g and sink-rate trend of the tail
        landings_fig = figures.data_uri(
            figures.landings_figure(
                [e["number"] for e in data.landings],
                [math.nan if e["sink_rate"] is None else e["sink_rate"] for e in data.landings],
                [math.nan if e["peak_load_factor"] is None else e["peak_load_factor"] for e in data.landings],
                [e["hard_landing"] for e in data.landings],
                data.airframe.sink_rate_limit if data.airframe else math.nan,
                data.airframe.load_factor_limit if data.airframe else math.nan,
                *_rule_thresholds(data.landings),
            )
        )
    frame = data.airframe
    calibration_used = None
    if frame is not None:
        calibration_used = (
            f"linear Id -> zeta2 per strut over {DEFAULT_DURATION:g} s records (frequency domain, brick-wall band f_c +- 35 %), "
            f"nuisance: tire damping ratio {', '.join(f'{z:g}' for z in frame.calibration_zeta1)}, tire stiffness "
            f"0.9/1.0/1.1, shock widths {', '.join(f'{s:g}' for s in frame.calibration_sigma)} s (the paper's zeta2); health, "
            "stiffness and the identified zeta2 from the restoring-force identification of each landing (gearmon.core.identify, "
            "the airframe's damper exponent, no calibration); definition " + str(frame.path)
        )
    summaries = {sm.name: sm for sm in data.struts}
    sections = _strut_sections(data)
    actions = actions + [
        f"{sec['name']} (ATA {sec['ata']}): {sec['servicing_state'].text}"
        for sec in sections
        if sec["servicing"] and sec["servicing_state"].state in ("low", "high")
    ]
    context = {
        "d": data,
        "st": st,
        "actions": actions,
        "status_order": STATUS_ORDER,
        "struts_status": {s.strut: s for s in st.struts},
        "forecast_text": {s.strut: _forecast_text(s, summaries.get(s.strut)) for s in st.struts},
        "sections": sections,
        "landings_fig": landings_fig,
        "quality": _quality_notes(data),
        "rates": _rates(data),
        "calibration_used": calibration_used,
        "paper": PAPER_REFERENCE,
        "version": __version__,
        "ata_hard_landing": ATA_HARD_LANDING,
        "strut_names": [sm.name for sm in data.struts],
        "log_formats": _count(g["format"] for g in data.logs),
        "log_issues": [g for g in data.logs if g["warnings"] or g["bad_packets"]],
    }
    return _environment().get_template("report.html.j2").render(context)


def render_fleet(data: FleetData) -> str:
    """The fleet overview as a self-contained HTML document.

    Parameters
    ----------
    data : FleetData
        What :func:`gearmon.report.data.collect_fleet` gathered.
    """
    rows = []
    for a in data.airframes:
        actions = _headline_actions(a)
        idle = "no landings stored" if not a.landings else "no strut assessed yet" if a.status == "NO DATA" else "no action"
        rows.append({"a": a, "action": actions[0] if actions else idle, "more": len(actions) - 1 if actions else 0})
    context = {"d": data, "rows": rows, "status_order": STATUS_ORDER, "paper": PAPER_REFERENCE, "version": __version__}
    return _environment().get_template("fleet.html.j2").render(context)


def write_pdf(html: str, path: str | Path, page_size: str = "a4") -> Path:
    """Print report HTML to a PDF with WeasyPrint.

    Parameters
    ----------
    html : str
        A document from :func:`render_report` or :func:`render_fleet`.
    path : str or pathlib.Path
        The PDF to write.
    page_size : str
        A key of ``PAGE_SIZES``: ``a4`` or ``letter``.

    Raises
    ------
    GearmonError
        WeasyPrint is not installed or the page size is unknown; ``OutputError`` when the file cannot
        be written (written through a temporary file and ``os.replace``: an old file stays whole).
    """
    try:
        size = PAGE_SIZES[page_size.lower()]
    except KeyError:
        raise GearmonError(f"unknown page size {page_size!r}; choose one of {', '.join(PAGE_SIZES)}") from None
    try:
        import weasyprint
    except (ImportError, OSError) as exc:  # OSError: WeasyPrint is there but the pango libraries are not
        raise GearmonError(
            f"the PDF needs WeasyPrint and the pango libraries ({exc}); pip install 'gearmon[report]' "
            "(Debian: apt-get install libpango-1.0-0 libpangoft2-1.0-0)"
        ) from None
    # printed in memory first: a WeasyPrint failure leaves no file, and the file is then replaced atomically
    document = weasyprint.HTML(string=html).write_pdf(stylesheets=[weasyprint.CSS(string=f"@page {{ size: {size}; }}")])
    return atomic_write(path, lambda f: f.write(document), "the PDF")


def _write_html(html: str, path: str | Path) -> Path:
    data = html.encode("utf-8")
    return atomic_write(path, lambda f: f.write(data), "the report")


def _check(store: Store, html: str | Path | None, pdf: str | Path | None) -> None:
    """Refuse a report file that is the database (or its WAL files), a stored log, or the other output."""
    kept = [("the fleet database", store.path)] + [
        ("the fleet database's journal", f"{store.path}{suffix}") for suffix in ("-wal", "-shm", "-journal")
    ]
    kept += [("a log stored in the fleet database", path) for path in store.log_paths()]
    check_outputs({"--out": html, "--pdf": pdf}, inputs=kept)


def airframe_report(
    store: Store,
    tail: str,
    *,
    html: str | Path | None = None,
    pdf: str | Path | None = None,
    page_size: str = "a4",
    cache: MutableMapping[str, Calibration] | None = None,
) -> ReportData:
    """Collect, render and write one airframe's report.

    Parameters
    ----------
    store : Store
        The open fleet store.
    tail : str
        Tail number.
    html, pdf : str or pathlib.Path, optional
        Files to write.
    page_size : str
        PDF page size (``a4`` or ``letter``).
    cache : mutable mapping, optional
        Calibration cache.

    Raises
    ------
    StoreError
        Unknown tail.
    OutputError
        ``html`` or ``pdf`` is the database, a stored log or the other output (checked before any
        work), or cannot be written.
    GearmonError
        WeasyPrint is missing for ``pdf``.
    """
    _check(store, html, pdf)
    with store.reading():  # a damaged database: one StoreError naming it
        data = collect(store, tail, cache=cache)
    doc = render_report(data)
    if html is not None:
        _write_html(doc, html)
    if pdf is not None:
        write_pdf(doc, pdf, page_size)
    return data


def fleet_report(
    store: Store, *, html: str | Path | None = None, pdf: str | Path | None = None, page_size: str = "a4"
) -> FleetData:
    """Collect, render and write the fleet overview (see :func:`airframe_report`)."""
    _check(store, html, pdf)
    with store.reading():
        data = collect_fleet(store)
    doc = render_fleet(data)
    if html is not None:
        _write_html(doc, html)
    if pdf is not None:
        write_pdf(doc, pdf, page_size)
    return data


__all__ = [
    "PAGE_SIZES",
    "StrutSummary",
    "airframe_report",
    "fleet_report",
    "render_fleet",
    "render_report",
    "write_pdf",
]
