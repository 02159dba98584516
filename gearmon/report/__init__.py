"""Maintenance reports: one self-contained HTML (and PDF) document per airframe, and a fleet overview.

``gearmon report TAIL --out FILE.html [--pdf FILE.pdf]`` and ``gearmon report --fleet --out FILE.html``
(``docs/report.md``). Layers:

* :mod:`gearmon.report.data`: what the report shows, read from the fleet store;
* :mod:`gearmon.report.records`: the latest landing's records, re-read from its log (Fig. 9);
* :mod:`gearmon.report.figures`: the plots (matplotlib, Agg), as PNG bytes;
* :mod:`gearmon.report.build`: Jinja2 templates (autoescaped) to HTML, WeasyPrint to PDF.

Beside them, the paper's reproduction: :mod:`gearmon.report.reproduce` (Table 1 and the figures'
data beside the published values) and :mod:`gearmon.report.plots` (its figures, matplotlib).
Modules here may import ``gearmon.fleet`` and the layers below it; not ``gearmon.live`` or the CLI.
"""

from __future__ import annotations

from gearmon.report.build import PAGE_SIZES, airframe_report, fleet_report, render_fleet, render_report, write_pdf
from gearmon.report.data import FleetData, ReportData, collect, collect_fleet

__all__ = [
    "PAGE_SIZES",
    "FleetData",
    "ReportData",
    "airframe_report",
    "collect",
    "collect_fleet",
    "fleet_report",
    "render_fleet",
    "render_report",
    "write_pdf",
]
