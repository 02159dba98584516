"""Issue 27: the report's trend axis holds every error bar and the Kalman band; one time format; whole
landings on the landing axes; a calibration caption that says what is plotted.

The limits are checked against the values drawn, computed here (reading +- sigma, band +- sigma);
the time format against ``datetime`` directly. The landing ticks and the calibration's points are read
back from a report built by ``gearmon simulate``, ``ingest`` and ``report``: from the text chunks of
each embedded PNG (the tick labels as the axis draws them, the points as plotted), parsed here from the
PNG format, against the database read with sqlite3 and the airframe file read with tomllib. So are, on a
worn series with a service, an inspection and a removal, each trend's error bars and Kalman band as its artists
drew them (the bars' visibility beside their markers in the PNG's pixels) and every time both reports show.
"""

from __future__ import annotations

import base64
import contextlib
import datetime as dt
import io
import json
import math
import re
import sqlite3
import struct
import tomllib
from html import unescape
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gearmon.cli import main
from gearmon.report.build import _utc
from gearmon.report.figures import (
    CALIBRATION_POINTS_KEY,
    LANDING_TICKS_KEY,
    TREND_DRAWN_KEY,
    TREND_HEALTH_RANGE,
    trend_limits,
)


def test_the_health_axis_holds_every_bar_and_the_band() -> None:
    # the 737 nose read through the CG IMU: sigma 0.33 (the bar once ran off the axis); a landing not assessed (NaN)
    h = np.array([1.04, 0.98, np.nan, 1.01])
    hs = np.array([0.33, 0.30, np.nan, 0.31])
    th = np.array([1.0, 0.99, 0.99, 1.0])
    ts = np.array([0.3, 0.2, 0.2, 0.15])  # the band's top at 1.3 (it was clipped)
    lo, hi = trend_limits(h, hs, th, ts, 0.7)
    ok = np.isfinite(h)
    assert lo <= float(np.min(h[ok] - hs[ok])) and hi >= float(np.max(h[ok] + hs[ok]))
    assert lo <= float(np.min(th - ts)) and hi >= float(np.max(th + ts))
    assert lo <= 0.7 <= hi
    # and no wider than needed: a margin of 8 % of the span on each side
    span = float(np.max(h[ok] + hs[ok])) - float(np.min(h[ok] - hs[ok]))
    assert hi - lo <= 1.16 * span + 1e-12


def test_the_health_axis_stays_in_the_health_domain() -> None:
    lo, hi = trend_limits(np.array([1.9, 0.05]), np.array([0.5, 0.2]), np.array([1.5, 0.1]), np.array([0.6, 0.3]), 0.7)
    assert (lo, hi) == TREND_HEALTH_RANGE


def test_every_time_in_the_report_has_one_format() -> None:
    stamp = "2026-12-22T01:54:12.846+00:00"  # the store's audit times (inspections, actions, removals)
    unix = dt.datetime.fromisoformat(stamp).timestamp()
    assert _utc(stamp) == _utc(unix) == "2026-12-22 01:54:12"
    assert _utc("2026-12-22T01:54:12") == "2026-12-22 01:54:12"  # no zone: UTC
    assert _utc(None) == "\u2013"


# --------------------------------------------------------------------------------------------
# through the CLI: a report of a small uav20 fleet, its figures read back from the HTML


#: The uav20's airframe file: its struts' damper exponents and the service threshold (the report's source too).
UAV20 = tomllib.loads((Path(__file__).resolve().parents[1] / "aircraft" / "uav20" / "gearmon.toml").read_text("utf-8"))
FIGURE = re.compile(
    r'<figure data-figure="(\w+)"(?: data-strut="([^"]*)")?><img src="data:image/png;base64,([^"]+)"[^>]*>'
    r"<figcaption>(.*?)</figcaption>",
    re.DOTALL,
)


def _png_text(png: bytes) -> dict[str, str]:
    """The tEXt chunks of a PNG file (key, latin-1 text), read chunk by chunk from the file format."""
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    text, at = {}, 8
    while at < len(png):
        (length,), kind = struct.unpack(">I", png[at : at + 4]), png[at + 4 : at + 8]
        if kind == b"tEXt":
            key, _, value = png[at + 8 : at + 8 + length].partition(b"\0")
            text[key.decode("latin-1")] = value.decode("latin-1")
        at += 12 + length
    return text


def _figures(html: str) -> list[tuple[str, str, dict[str, str], str]]:
    """(figure kind, strut, its PNG's text chunks, caption text) of every figure of a report."""
    return [
        (kind, strut, _png_text(base64.b64decode(data)), unescape(re.sub(r"<[^>]+>", "", caption)))
        for kind, strut, data, caption in FIGURE.findall(html)
    ]


def _assessed(db: Path) -> dict[str, list[tuple[float, float, float]]]:
    """Per strut, (Id, zeta2, health) of each assessed landing in flight order, read with plain sqlite3."""
    con = sqlite3.connect(db)
    try:
        rows = con.execute(
            "SELECT a.strut, a.damping_index, a.zeta2, a.health FROM assessments a JOIN landings l ON l.id = a.landing_id "
            "WHERE a.health IS NOT NULL ORDER BY l.order_utc"
        ).fetchall()
    finally:
        con.close()
    out: dict[str, list[tuple[float, float, float]]] = {}
    for strut, *values in rows:
        out.setdefault(strut, []).append(tuple(values))
    return out


@pytest.fixture(scope="module")
def reports(tmp_path_factory: pytest.TempPathFactory) -> dict[int, tuple[Path, str]]:
    """Three 3 s uav20 landings of ``gearmon simulate --series 3``; ``gearmon ingest`` of the first alone and of
    all three into two databases, and ``gearmon report`` of each: {landings: (database, report HTML)}."""
    folder = tmp_path_factory.mktemp("report-cli")
    argv = ["simulate", "--sink-rate", "1.5", "--aircraft", "uav20", "--duration", "3", "--noise", "--seed", "32"]
    argv += ["--series", "3", "--utc", "2026-05-01T06:00Z", "--tlog", str(folder / "r-{n}.tlog")]
    out: dict[int, tuple[Path, str]] = {}
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(argv) == 0
        logs = sorted(folder.glob("r-*.tlog"))
        assert len(logs) == 3
        for n in (1, 3):
            db, html = folder / f"fleet{n}.db", folder / f"r{n}.html"
            assert main(["ingest", *map(str, logs[:n]), "--tail", "R1", "--aircraft", "uav20", "--db", str(db), "--quiet"]) == 0
            assert main(["report", "R1", "--db", str(db), "--out", str(html)]) == 0
            out[n] = (db, html.read_text(encoding="utf-8"))
    return out


@pytest.mark.parametrize("landings", [1, 3])
def test_the_landing_axes_carry_integer_ticks_only(reports: dict[int, tuple[Path, str]], landings: int) -> None:
    """Issue 27, "fractional landing ticks": the per-strut trend and the per-landing figure label whole landings
    only (a lone landing's axis once read 0.5, 0.6, ..., 1.5). The landing count comes from the database."""
    db, html = reports[landings]
    con = sqlite3.connect(db)
    try:
        (stored,) = con.execute("SELECT COUNT(*) FROM landings").fetchone()
    finally:
        con.close()
    assert stored == landings
    figures = [f for f in _figures(html) if f[0] in ("trend", "landings")]
    assert sorted(f[0] for f in figures) == ["landings"] + ["trend"] * len(UAV20["struts"])
    for kind, strut, text, _ in figures:
        ticks = text[LANDING_TICKS_KEY].split()
        assert ticks and all(re.fullmatch(r"[0-9]+", t) for t in ticks), (kind, strut, ticks)
        numbers = [int(t) for t in ticks]
        assert numbers == sorted(set(numbers)) and numbers[0] >= 1 and numbers[0] <= stored, (kind, strut, ticks)
        if kind == "landings":  # its axis spans the landings alone (0.5 to N + 0.5)
            assert numbers[-1] <= stored, ticks
    if landings == 1:
        (per_landing,) = [f for f in figures if f[0] == "landings"]
        assert per_landing[2][LANDING_TICKS_KEY] == "1"


def test_the_calibration_caption_says_what_is_plotted(reports: dict[int, tuple[Path, str]]) -> None:
    """Issue 27: the calibration plot put healthy main-strut landings below the curve with a caption calling such
    points misread. The points drawn are the stored landings at their measured Id and identified zeta2, coloured
    by their identified health (the database, read with sqlite3); the struts are power-law dampers (the airframe
    file's exponent), healthy (stored health above its service threshold), and the caption says why such a
    landing need not lie on the linear curve instead of calling it misread."""
    db, html = reports[3]
    stored = _assessed(db)
    calibrations = [f for f in _figures(html) if f[0] == "calibration"]
    assert sorted(f[1] for f in calibrations) == sorted(s["name"] for s in UAV20["struts"]) == sorted(stored)
    alpha = {s["name"]: s["damper_alpha"] for s in UAV20["struts"]}
    for _, strut, text, caption in calibrations:
        assert "misread" not in caption.lower(), caption
        assert "each assessed landing at its measured Id and its identified equivalent zeta2" in caption
        assert "coloured by its identified health" in caption
        assert "a power-law damper's identified zeta2 is its equivalent at that landing's own strut velocity" in caption
        assert "healthy landings of such a strut need not lie on this linear curve" in caption
        assert alpha[strut] != 1.0  # the caption's power-law case is this strut's
        plotted = [tuple(float(v) for v in point.split()) for point in text[CALIBRATION_POINTS_KEY].split(";")]
        assert len(plotted) == len(stored[strut]) == 3
        # the figure's text carries 6 significant digits: a relative error of at most 5e-6
        np.testing.assert_allclose(plotted, stored[strut], rtol=5e-6)
        assert min(h for _, _, h in stored[strut]) > UAV20["thresholds"]["service_health"]  # healthy landings


# --------------------------------------------------------------------------------------------
# through the CLI: the trend's error bars and band as drawn, and every time the report shows


#: The least a line must show beside a reading's marker in the 110 dpi PNG to be seen: one pixel. [px]
VISIBLE = 1.0
#: A time as the report shows it: one format, to the second (issue 27: the landings' had seconds, the others
#: not, the last inspection was an ISO stamp; docs/report.md: the landings table to the second). [-]
REPORT_TIME = re.compile(r"[0-9]{4}-[0-9]{2}-[0-9]{2} [0-9]{2}:[0-9]{2}:[0-9]{2}")
#: Anything a reader would take for a time: a date, then an hour and minute, with seconds, a fraction, a zone. [-]
ANY_TIME = re.compile(
    r"[0-9]{4}-[0-9]{2}-[0-9]{2}(?:[T ][0-9]{2}:[0-9]{2}(?::[0-9]{2}(?:\.[0-9]+)?)?(?:Z|[+-][0-9]{2}:?[0-9]{2})?)?"
)


def _seconds(unix: float) -> str:
    """A UNIX time [s] as ``YYYY-MM-DD HH:MM:SS`` UTC, by ``datetime`` (the test's own formatting)."""
    return dt.datetime.fromtimestamp(unix, dt.UTC).strftime("%Y-%m-%d %H:%M:%S")


@pytest.fixture(scope="module")
def worn(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Eight daily uav20 landings, the left main wearing from 1.0 to 0.6 (``gearmon simulate --series 8 --wear``),
    ingested as W1; then a service of the left main after the fifth, an inspection (``ack``) and the removal of
    the third log; ``gearmon report W1`` and ``gearmon report --fleet``: the database and the two HTML files."""
    folder = tmp_path_factory.mktemp("report-worn")
    db = folder / "fleet.db"
    argv = ["simulate", "--sink-rate", "1.5", "--aircraft", "uav20", "--duration", "3", "--noise", "--seed", "33"]
    argv += ["--series", "8", "--wear", "left_main=1.0:0.6", "--utc", "2026-06-01T06:00Z", "--tlog", str(folder / "w-{n}.tlog")]
    runs = [
        argv,
        ["ingest", *(str(folder / f"w-{n}.tlog") for n in range(1, 9)), "--tail", "W1", "--aircraft", "uav20"],
        ["service", "W1", "left_main", "--utc", "2026-06-05T18:30Z", "--note", "seals"],
        ["ack", "W1", "--note", "inspected"],
        ["remove", "W1", str(folder / "w-3.tlog"), "--note", "bad log"],
        ["report", "W1", "--out", str(folder / "w1.html")],
        ["report", "--fleet", "--out", str(folder / "fleet.html")],
    ]
    with contextlib.redirect_stdout(io.StringIO()):
        for run in runs:
            assert main([*run, "--db", str(db)] if run[0] != "simulate" else run) == 0, run
    return {"db": db, "html": (folder / "w1.html").read_text("utf-8"), "fleet": (folder / "fleet.html").read_text("utf-8")}


def _stored_trend(db: Path) -> dict[str, list[tuple[int, float | None, float | None, float, float]]]:
    """Per strut, (landing number, measured health, its sigma, tracked health, its sigma) in flight order [-], from
    the assessments and tracks tables (the tracked sigma the square root of the stored P_hh), read with sqlite3."""
    con = sqlite3.connect(db)
    try:
        rows = con.execute(
            "SELECT l.id, a.strut, a.health, a.health_sigma, t.health, t.p_hh FROM landings l "
            "JOIN assessments a ON a.landing_id = l.id JOIN tracks t ON t.assessment_id = a.id ORDER BY l.order_utc, l.id"
        ).fetchall()
    finally:
        con.close()
    numbers: dict[int, int] = {}
    out: dict[str, list[tuple[int, float | None, float | None, float, float]]] = {}
    for lid, strut, h, hs, th, p in rows:
        number = numbers.setdefault(lid, len(numbers) + 1)
        out.setdefault(strut, []).append((number, h, hs, th, math.sqrt(p)))
    return out


def test_the_trend_draws_each_bar_visible_and_the_band_inside_the_axis(worn: dict[str, Any]) -> None:
    """Issue 27: error bars invisible on the mains, longer than the axis on the nose; the Kalman band clipped at the
    top. Each trend figure's artists (its PNG's text, TREND_DRAWN_KEY) against the stored readings and tracks
    (sqlite3): a bar per assessed landing at its number from health - sigma to health + sigma; every bar and the
    band's whole outline (tracked +- its sigma) inside the health axis; and every bar shows beside its marker (its
    half-length, or its caps' half-width, at least VISIBLE past the marker's radius, in the PNG's pixels)."""
    stored = _stored_trend(worn["db"])
    trends = {strut: text for kind, strut, text, _ in _figures(worn["html"]) if kind == "trend"}
    assert sorted(trends) == sorted(stored) == sorted(s["name"] for s in UAV20["struts"])
    for strut, rows in stored.items():
        drawn = json.loads(trends[strut][TREND_DRAWN_KEY])
        lo, hi = drawn["ylim"]
        expected = [(n, h - hs, h + hs) for n, h, hs, _, _ in rows if h is not None]
        assert len(expected) == 7  # eight landings, one log removed
        # the figure holds the drawn coordinates at full precision: equal to the stored values' arithmetic to rounding
        np.testing.assert_allclose(drawn["bars"], expected, rtol=1e-12, err_msg=strut)
        assert all(lo <= b_lo and b_hi <= hi for _, b_lo, b_hi in drawn["bars"]), (strut, lo, hi)
        band = [min(th - ts for *_, th, ts in rows), max(th + ts for *_, th, ts in rows)]
        np.testing.assert_allclose(drawn["band"], band, rtol=1e-12, err_msg=strut)
        assert lo <= band[0] and band[1] <= hi, (strut, band, lo, hi)
        per_unit = drawn["axes_px"] / (hi - lo)  # [px per unit of health]
        for _, b_lo, b_hi in drawn["bars"]:
            beside = max(0.5 * (b_hi - b_lo) * per_unit, drawn["cap_px"]) - drawn["marker_px"]
            assert beside >= VISIBLE, (strut, b_lo, b_hi, beside)


def _shown_text(html: str) -> str:
    """The report's text as a reader sees it: no style, no embedded images, tags removed, entities decoded."""
    html = re.sub(r"<style.*?</style>", " ", html, flags=re.DOTALL)
    return unescape(re.sub(r"<[^>]+>", " ", re.sub(r"<img[^>]*>", " ", html)))


def test_every_time_the_reports_show_has_one_format(worn: dict[str, Any]) -> None:
    """Issue 27: "times in two formats". Every time the airframe and fleet reports show is ``YYYY-MM-DD HH:MM:SS``;
    the landings', the service's, the inspection's and the removal's are the stored ones (sqlite3), formatted here
    by ``datetime``; the fleet's last landing too."""
    con = sqlite3.connect(worn["db"])
    try:
        landings = [t for (t,) in con.execute("SELECT order_utc FROM landings ORDER BY order_utc")]
        (service,) = con.execute("SELECT order_utc FROM maintenance").fetchone()
        audits = [u for (u,) in con.execute("SELECT utc FROM inspections UNION ALL SELECT utc FROM removals")]
    finally:
        con.close()
    assert len(landings) == 7 and len(audits) == 2
    for html in (worn["html"], worn["fleet"]):
        times = ANY_TIME.findall(_shown_text(html))
        assert times and all(REPORT_TIME.fullmatch(t) for t in times), sorted(set(times))
    shown = ANY_TIME.findall(_shown_text(worn["html"]))
    for unix in [*landings, service, *(dt.datetime.fromisoformat(u).timestamp() for u in audits)]:
        assert _seconds(unix) in shown, (_seconds(unix), shown)
    assert _seconds(landings[-1]) in ANY_TIME.findall(_shown_text(worn["fleet"]))
