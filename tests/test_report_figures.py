"""Issue 27: the report's trend axis holds every error bar and the Kalman band; one time format; whole
landings on the landing axes; a calibration caption that says what is plotted.

The limits are checked against the values drawn, computed here (reading +- sigma, band +- sigma);
the time format against ``datetime`` directly. The landing ticks and the calibration's points are read
back from a report built by ``gearmon simulate``, ``ingest`` and ``report``: from the text chunks of
each embedded PNG (the tick labels as the axis draws them, the points as plotted), parsed here from the
PNG format, against the database read with sqlite3 and the airframe file read with tomllib.
"""

from __future__ import annotations

import base64
import contextlib
import datetime as dt
import io
import re
import sqlite3
import struct
import tomllib
from html import unescape
from pathlib import Path

import numpy as np
import pytest

from gearmon.cli import main
from gearmon.report.build import _utc
from gearmon.report.figures import CALIBRATION_POINTS_KEY, LANDING_TICKS_KEY, TREND_HEALTH_RANGE, trend_limits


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
    assert _utc(stamp) == _utc(unix) == "2026-12-22 01:54"
    assert _utc("2026-12-22T01:54:12") == "2026-12-22 01:54"  # no zone: UTC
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
