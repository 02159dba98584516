"""Tests of gearmon.report (``gearmon report``): the maintenance report of issue 6.

The store is built from issue 5's degradation scenario (``degradation`` fixture, ``tests/scenario.py``:
JSBSim landings of the 737, the left main wearing as ``scenario_truth`` says): all but the last
from the scenario's assessments (their logs do not exist), the last simulated again with the
scenario's own parameters, written as a MAVLink log, analysed and ingested, so that the report
re-reads its records. Expected values come from the scenario and from the store, not from the
report code: the statuses from the scenario's true health and from :func:`gearmon.fleet.tracking.track`
over its measurements, the counts from SQL, the latest landing's numbers from its analysis. The
HTML is rendered in headless Chromium (screenshot and DOM), skipped, saying why, only when chromium
is absent; the PDF (WeasyPrint) is rasterised by pdftoppm (poppler-utils).
"""

from __future__ import annotations

import hashlib
import math
import re
import shutil
import subprocess
from html import unescape
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import gearmon
from gearmon.cli import main
from gearmon.core.assess import StrutAssessment
from gearmon.core.errors import StoreError
from gearmon.core.rules import verdict
from gearmon.fleet import tracking as hl
from gearmon.fleet.store import Store, file_digest, open_store
from gearmon.pipeline.analyze import LandingResult, LogAnalysis, StrutResult, analyze_log
from gearmon.pipeline.detect import Touchdown
from gearmon.sim.airframe import Airframe, load_airframe
from gearmon.telemetry.readers import LogData

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
PDFTOPPM = shutil.which("pdftoppm")
#: Scenario landing i (0-based) flew on 2025-06-01 plus i days (all before the re-simulated log's own UTC, 2026). [s]
START_UTC = 1_748_736_000.0
DAY = 86_400.0
TAILS = {"scenario": "N200DG", "early": "N070DG", "hard": "N031HL", "empty": "N000EM", "unassessed": "N003NA"}
#: Landings of the "early" tail: the scenario up to 50 landings before the true crossing of 0.7 (landing 119.4).
EARLY = 70
#: Plots of a report whose struts were all assessed and whose latest log is readable: the landings
#: figure, then per strut a trend, the latest records, the damper identified from them and the
#: calibration. [-]
PER_STRUT_FIGURES = ("trend", "records", "damper", "calibration")
#: The 737's gas-spring struts (its mains) each have a servicing chart too (issue 26; the nose is a linear spring). [-]
SERVICING_CHARTS = 2
PLOTS_PER_STRUT = len(PER_STRUT_FIGURES)


# ============================================================================================
# building the store


def _landing(
    frame: Airframe, m: dict[str, Any], utc: float, reasons: tuple[str, ...] | None = None, **figures: float
) -> LandingResult:
    """A stored-style landing from one scenario entry (``tests/scenario.py``); ``figures`` replace its
    ``sink_rate`` [m/s] or ``peak_load_factor`` [g], ``reasons`` its hard-landing reasons."""
    m = m | figures
    struts = []
    for strut in frame.struts:
        a = StrutAssessment(**m["struts"][strut.name])
        struts.append(
            StrutResult(a, verdict(a, frame.service_health), contact_time=60.0, rate=200.0, fuselage_source="simulated")
        )
    td = Touchdown(60.0, 0, "impact", confirmed_by=("EXTENDED_SYS_STATE", "impact"))
    why = tuple(m["hard_landing_reasons"]) if reasons is None else reasons
    return LandingResult(td, utc, m["sink_rate"], m["peak_load_factor"], why, tuple(struts))


def _ingest(store: Store, frame: Airframe, tail: str, landings: list[LandingResult], folder: Path) -> None:
    thresholds = {"sink_rate": frame.sink_rate_limit, "load_factor": frame.load_factor_limit, "source": frame.name}
    for i, landing in enumerate(landings):
        path = folder / f"{tail}-{i:03d}.tlog"  # never written: the report must say the log is gone
        analysis = LogAnalysis(path, LogData(path, "tlog", 85.0), (landing,), frame, thresholds)
        digest = hashlib.sha256(f"{tail} {i}".encode()).hexdigest()
        store.ingest(analysis, tail=tail, aircraft="737", digest=digest, size=1)


@pytest.fixture(scope="module")
def fleet(degradation: list[dict[str, Any]], tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """A store with the scenario (and a few edge cases) as tails; see the module notes."""
    from scenario import SEED, WEARING, scenario_truth

    from gearmon.pipeline.cache import CalibrationCache
    from gearmon.sim.landing import simulate_landing
    from gearmon.sim.synthetic import flight_record
    from gearmon.telemetry.writer import write_tlog

    folder = tmp_path_factory.mktemp("report")
    frame = load_airframe("737")
    db = folder / "fleet.db"
    landings = [_landing(frame, m, START_UTC + i * DAY) for i, m in enumerate(degradation)]
    # landing 200 again, from its log: the scenario's sink rate, wear and noise seed
    last = len(degradation) - 1
    sink, truth = scenario_truth()
    sim = simulate_landing(
        frame, sink_rate=float(sink[last]), health={WEARING: float(truth[last])}, noise=frame.noise_rms, seed=SEED + last
    )
    tlog = folder / "landing-200.tlog"
    write_tlog(tlog, flight_record(sim))
    analysis = analyze_log(tlog, frame, cache=CalibrationCache())
    assert len(analysis.landings) == 1
    with open_store(db) as store:
        _ingest(store, frame, TAILS["scenario"], landings[:last], folder)
        digest, size = file_digest(tlog)
        store.ingest(analysis, tail=TAILS["scenario"], aircraft="737", digest=digest, size=size)
        _ingest(store, frame, TAILS["early"], landings[:EARLY], folder)
        # one hard landing, the 31st at 3.31 m/s; the scenario's own (peak load factor over the 737's 2.6 g)
        # are made soft here: their peak load factor is capped at 2.55 g
        hard = [
            _landing(frame, m, START_UTC + i * DAY, (), peak_load_factor=min(m["peak_load_factor"], 2.55))
            for i, m in enumerate(degradation[:30])
        ]
        reasons = ("sink rate 3.31 m/s > 3.048 m/s",)
        hard.append(_landing(frame, degradation[30], START_UTC + 30 * DAY, reasons, sink_rate=3.31))
        _ingest(store, frame, TAILS["hard"], hard, folder)
        empty = folder / "empty.tlog"
        thresholds = {"sink_rate": frame.sink_rate_limit, "load_factor": frame.load_factor_limit, "source": frame.name}
        store.ingest(
            LogAnalysis(empty, LogData(empty, "tlog", 30.0), (), frame, thresholds),
            tail=TAILS["empty"], aircraft="737", digest="0" * 64, size=1,
        )  # fmt: skip
        refused = []
        for i in range(3):
            struts = tuple(
                StrutResult(
                    StrutAssessment(s.name, False, reason="gear stream SCALED_IMU2.zacc is not in the log"), "NOT ASSESSED"
                )
                for s in frame.struts
            )
            td = Touchdown(60.0, 0, "impact")
            refused.append(LandingResult(td, START_UTC + i * DAY, 1.5, 1.4, (), struts))
        _ingest(store, frame, TAILS["unassessed"], refused, folder)
        counts = {
            tail: store.db.execute(
                "SELECT COUNT(*) FROM landings l JOIN airframes a ON a.id = l.airframe_id WHERE a.tail = ?", (tail,)
            ).fetchone()[0]
            for tail in TAILS.values()
        }
    return {"db": db, "folder": folder, "frame": frame, "counts": counts, "tlog": tlog, "analysis": analysis}


def _report(fleet: dict[str, Any], tail: str, name: str, pdf: bool = False) -> tuple[Path, Any]:
    from gearmon.pipeline.cache import CalibrationCache
    from gearmon.report import airframe_report

    out = fleet["folder"] / f"{name}.html"
    with open_store(fleet["db"], create=False) as store:
        data = airframe_report(store, tail, html=out, pdf=out.with_suffix(".pdf") if pdf else None, cache=CalibrationCache())
    return out, data


# ============================================================================================
# reading HTML


class _Dom(HTMLParser):
    """The elements of an HTML document: (tag, attributes, ids of the enclosing elements)."""

    def __init__(self) -> None:
        super().__init__()
        self.elements: list[tuple[str, dict[str, str | None], tuple[str, ...]]] = []
        self.stack: list[tuple[str, str]] = []
        self.text: list[str] = []
        self.items: list[tuple[list[str], tuple[str, ...]]] = []  # list items: their text, the enclosing ids

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        self.elements.append((tag, a, tuple(i for _, i in self.stack if i)))
        if tag == "li":
            self.items.append(([], tuple(i for _, i in self.stack if i)))
        if tag not in ("img", "meta", "br", "link", "input"):
            self.stack.append((tag, a.get("id") or ""))

    def handle_endtag(self, tag: str) -> None:
        while self.stack:
            if self.stack.pop()[0] == tag:
                break

    def handle_data(self, data: str) -> None:
        self.text.append(data)
        if any(t == "li" for t, _ in self.stack):
            self.items[-1][0].append(data)

    def list_items(self, within: str) -> list[str]:
        return [" ".join("".join(text).split()) for text, ids in self.items if within in ids]

    def find(self, tag: str, within: str | None = None, **attrs: str) -> list[dict[str, str | None]]:
        return [
            a
            for t, a, ids in self.elements
            if t == tag and (within is None or within in ids) and all(a.get(k.replace("_", "-")) == v for k, v in attrs.items())
        ]

    def has(self, tag: str, key: str, within: str | None = None) -> list[dict[str, str | None]]:
        return [a for t, a, ids in self.elements if t == tag and key in a and (within is None or within in ids)]

    @property
    def words(self) -> str:
        return " ".join(" ".join(self.text).split())


def _dom(html: str) -> _Dom:
    d = _Dom()
    d.feed(html)
    return d


def _chromium(args: list[str], tmp: Path) -> subprocess.CompletedProcess[str]:
    assert CHROMIUM is not None
    flags = [
        "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", f"--user-data-dir={tmp / 'chromium-profile'}",
    ]  # fmt: skip
    return subprocess.run([CHROMIUM, *flags, *args], capture_output=True, text=True, timeout=120, check=True)


def _not_blank(png: Path) -> tuple[float, int]:
    """(non-white fraction, distinct colours) of an image."""
    from PIL import Image

    with Image.open(png) as im:
        rgb = np.asarray(im.convert("RGB"))
    pixels = rgb.reshape(-1, 3)
    non_white = float(np.mean(np.any(pixels < 245, axis=1)))
    colours = len(np.unique(pixels[:: max(1, pixels.shape[0] // 200_000)], axis=0))
    return non_white, colours


# ============================================================================================
# the scenario's report


def _expected(degradation: list[dict[str, Any]], upto: int) -> dict[str, hl.StrutHealth]:
    """Each strut's status after ``upto`` scenario landings, from health.track (the store's own filter, no SQL)."""
    out = {}
    for strut in ("nose", "left_main", "right_main"):
        state = hl.track((m["struts"][strut]["health"], m["struts"][strut]["health_sigma"]) for m in degradation[:upto])[-1]
        out[strut] = hl.summarize(strut, state, 0.7)
    return out


def test_scenario_report_shows_the_wearing_strut_as_service(fleet: dict[str, Any], degradation: list[dict[str, Any]]) -> None:
    from scenario import WEARING, scenario_truth

    from gearmon.core.assess import assess_strut

    path, data = _report(fleet, TAILS["scenario"], "scenario")
    html = path.read_text()
    dom = _dom(html)
    rows = {a["data-strut"]: a["data-status"] for a in dom.has("tr", "data-strut", within="struts")}
    # issue 5's scenario: the wearing strut ends truly below the service threshold, the others
    # healthy (true health 1); the store's filter over the scenario's own measurements agrees
    frame = fleet["frame"]
    _, truth = scenario_truth()
    assert truth[-1] < frame.service_health < truth[0]
    want = {s.name: "SERVICE" if s.name == WEARING else "OK" for s in frame.struts}
    assert rows == want
    assert {name: s.status for name, s in _expected(degradation, len(degradation)).items()} == want
    # the scenario's landings over the 737's 2.6 g limit: INSPECT first, then the service action
    hard = [i + 1 for i, m in enumerate(degradation) if m["hard_landing_reasons"]]
    assert hard, "the scenario has hard landings (peak load factor)"
    assert [int(str(a["data-landing"])) for a in dom.has("tr", "data-landing", within="hard-landings")] == hard
    actions = dom.list_items("actions")
    assert actions[0] == f"inspect the gear: {len(hard)} hard landings not yet acknowledged (listed under Hard landings), " + (
        "then `gearmon ack N200DG`"
    )
    assert len(actions) == 2 and actions[1].startswith("service left_main now (health ")
    assert dom.words.count("below the threshold since landing") == 1
    assert len(dom.has("tr", "data-landing", within="landings")) == fleet["counts"][TAILS["scenario"]] == len(degradation)
    figs = [a["data-figure"] for a in dom.has("figure", "data-figure")]
    assert figs.count("landings") == 1
    for kind in PER_STRUT_FIGURES:
        assert figs.count(kind) == 3, kind
    assert len(dom.find("img")) == 1 + PLOTS_PER_STRUT * 3 + SERVICING_CHARTS
    assert figs.count("servicing") == SERVICING_CHARTS
    assert all(str(a["src"]).startswith("data:image/png;base64,") for a in dom.find("img"))
    # every strut whose records are shown has its identified damper beside them, in its own section
    with_records = sorted(str(a["data-strut"]) for a in dom.find("figure", data_figure="records"))
    assert with_records == sorted(s.name for s in frame.struts)
    for name in with_records:
        (damper,) = dom.find("figure", within=f"strut-{name}", data_figure="damper")
        assert damper["data-strut"] == name
    # the records re-read from the log give the stored index again, and (the damper figure's input)
    # the identified strut again: the identification also reads what lies outside the paper's band
    latest = fleet["analysis"].landings[0]
    for s in latest.struts:
        a = s.assessment
        rec = data.latest.struts[a.name]
        assert rec.index == pytest.approx(a.damping_index, rel=1e-9, abs=1e-12)
        definition = frame.strut(a.name)
        again = assess_strut(
            a.name, rec.gear, rec.fuselage, rec.fs, frame.quarter_car(definition), nominal_a2=definition.damper_a2,
            zeta1=frame.calibration_zeta1, sigmas=frame.calibration_sigma, travel=frame.travel(definition),
        )  # fmt: skip
        assert again.assessable and a.assessable, (again.reason, a.reason)
        for key in ("zeta2", "health", "stiffness_ratio"):
            assert getattr(again, key) == pytest.approx(getattr(a, key), rel=1e-9, abs=1e-12), (a.name, key)
        # the damper figure draws the analysis's own identification (not a fit of its own), and says which
        found = re.search(rf'<figure data-figure="damper" data-strut="{a.name}">.*?<figcaption>(.*?)</figcaption>', html, re.S)
        assert found, a.name
        caption = unescape(found.group(1))
        assert f"health {a.health:.3f} \u00b1 {a.health_sigma:.3f}" in caption, (a.name, caption)
        assert ("by output error" in caption) == (a.identification_method == "output error"), (a.name, caption)


def test_report_before_the_crossing_shows_the_forecast(fleet: dict[str, Any], degradation: list[dict[str, Any]]) -> None:
    from scenario import scenario_truth

    path, _ = _report(fleet, TAILS["early"], "early")
    dom = _dom(path.read_text())
    expected = _expected(degradation, EARLY)
    rows = {a["data-strut"]: a["data-status"] for a in dom.has("tr", "data-strut", within="struts")}
    assert rows == {name: s.status for name, s in expected.items()}
    fc = expected["left_main"].forecast
    _, truth = scenario_truth()
    assert truth[EARLY - 1] > 0.7, "EARLY landings end before the wearing strut truly crosses the threshold"
    assert math.isfinite(fc.landings), "50 landings before the crossing the decline is significant"
    assert f"about {fc.landings:.0f} landings (90 %: {fc.low:.0f}" in dom.words
    # the latest log of this tail never existed: said, not an error; no records plotted
    assert "is no longer there" in dom.words
    figs = [a["data-figure"] for a in dom.has("figure", "data-figure")]
    assert figs.count("records") == figs.count("damper") == 0


def test_hard_landing_report_shows_inspect_first(fleet: dict[str, Any]) -> None:
    path, _ = _report(fleet, TAILS["hard"], "hard")
    dom = _dom(path.read_text())
    assert dom.find("span", id="airframe-status")
    assert "Status: INSPECT" in dom.words
    actions = dom.list_items("actions")
    assert actions[0] == "inspect the gear: hard landing (sink rate 3.31 m/s > 3.048 m/s), then `gearmon ack N031HL`"
    assert [a["data-landing"] for a in dom.has("tr", "data-landing", within="hard-landings")] == ["31"]


def test_empty_and_unassessed_airframes_get_a_report(fleet: dict[str, Any]) -> None:
    path, _ = _report(fleet, TAILS["empty"], "empty")
    dom = _dom(path.read_text())
    assert fleet["counts"][TAILS["empty"]] == 0
    assert dom.find("p", id="no-landings") and "No landings are stored for N000EM" in dom.words
    assert not dom.find("img")
    path, _ = _report(fleet, TAILS["unassessed"], "unassessed")
    dom = _dom(path.read_text())
    assert dom.find("p", id="none-assessed") and "None of the 3 landing(s) of N003NA could be assessed" in dom.words
    assert "not assessed in 3 landing(s) (1, 2, 3): gear stream SCALED_IMU2.zacc is not in the log" in dom.words
    assert {a["data-status"] for a in dom.has("tr", "data-strut", within="struts")} == {"NO DATA"}
    assert not dom.has("figure", "data-figure", within="strut-nose")
    assert len(dom.has("tr", "data-landing", within="landings")) == 3


def test_unknown_tail_is_a_store_error(fleet: dict[str, Any], capsys: pytest.CaptureFixture[str]) -> None:
    from gearmon.report import collect

    with open_store(fleet["db"], create=False) as store, pytest.raises(StoreError, match="unknown tail 'N404'"):
        collect(store, "N404")
    code = main(["report", "N404", "--db", str(fleet["db"]), "--out", str(fleet["folder"] / "x.html")])
    assert code == StoreError.exit_code == 9
    assert "gearmon report: error: unknown tail 'N404'" in capsys.readouterr().err
    assert not (fleet["folder"] / "x.html").exists()


def test_cli_writes_the_report_and_the_fleet(fleet: dict[str, Any], capsys: pytest.CaptureFixture[str]) -> None:
    out = fleet["folder"] / "cli-hard.html"
    assert main(["report", TAILS["hard"], "--db", str(fleet["db"]), "--out", str(out)]) == 0
    assert "N031HL: INSPECT, 31 landing(s)" in capsys.readouterr().out
    assert out.read_text().startswith("<!DOCTYPE html>")
    fleet_html = fleet["folder"] / "fleet.html"
    assert main(["report", "--fleet", "--db", str(fleet["db"]), "--out", str(fleet_html)]) == 0
    dom = _dom(fleet_html.read_text())
    statuses = [(a["data-tail"], a["data-status"]) for a in dom.has("tr", "data-tail", within="fleet")]
    # INSPECT: the tails with a hard landing (the scenario's first 70 landings hold some); NO DATA: the others
    inspect = {TAILS["scenario"], TAILS["early"], TAILS["hard"]}
    assert dict(statuses) == {t: "INSPECT" if t in inspect else "NO DATA" for t in TAILS.values()}
    assert {t for t, _ in statuses[:3]} == inspect, "worst first"
    with pytest.raises(SystemExit) as exc:
        main(["report", "--fleet", TAILS["hard"], "--db", str(fleet["db"]), "--out", str(fleet_html)])
    assert exc.value.code == 2


def test_html_escapes_what_the_store_holds(fleet: dict[str, Any], tmp_path: Path) -> None:
    """Autoescape: a tail holding markup shows as text (no element is injected)."""
    frame = fleet["frame"]
    db = tmp_path / "x.db"
    with open_store(db) as store:
        landing = LandingResult(Touchdown(60.0, 0, "impact"), START_UTC, 1.5, 1.4, (), ())
        path = tmp_path / "a.tlog"
        thresholds = {"sink_rate": 3.0, "load_factor": 2.6, "source": "737"}
        store.ingest(
            LogAnalysis(path, LogData(path, "tlog", 1.0), (landing,), frame, thresholds),
            tail="<b>X</b>", aircraft="737", digest="1" * 64, size=1,
        )  # fmt: skip
    out = tmp_path / "x.html"
    assert main(["report", "<b>X</b>", "--db", str(db), "--out", str(out)]) == 0
    html = out.read_text()
    # the tail as the tail rule stores it (upper case: gearmon.fleet.tails), escaped
    assert "<B>X</B>" not in html and "<b>X</b>" not in html and "&lt;B&gt;X&lt;/B&gt;" in html


# ============================================================================================
# in a real browser, and the PDF


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install chromium; .ci/run installs it)")
def test_chromium_renders_the_report(fleet: dict[str, Any], tmp_path: Path) -> None:
    path, _ = _report(fleet, TAILS["scenario"], "browser")
    shot = tmp_path / "report.png"
    _chromium([f"--screenshot={shot}", "--window-size=1000,2600", path.as_uri()], tmp_path)
    non_white, colours = _not_blank(shot)
    # a blank page is one colour, all white; the top 2600 px of this report hold the header tables,
    # the status badges and three plots (about a quarter of the area is ink or plot background)
    assert non_white > 0.05 and colours > 50, (non_white, colours)
    dom = _dom(_chromium(["--dump-dom", path.as_uri()], tmp_path).stdout)
    assert {a["data-strut"] for a in dom.has("tr", "data-strut", within="struts")} == {"nose", "left_main", "right_main"}
    assert len(dom.find("img")) == 1 + PLOTS_PER_STRUT * 3 + SERVICING_CHARTS
    assert len(dom.has("tr", "data-landing", within="landings")) == fleet["counts"][TAILS["scenario"]]
    assert dom.find("footer", id="footer") and f"gearmon {gearmon.__version__}" in dom.words


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install chromium; .ci/run installs it)")
def test_chromium_renders_the_fleet(fleet: dict[str, Any], tmp_path: Path) -> None:
    from gearmon.report import fleet_report

    out = tmp_path / "fleet.html"
    with open_store(fleet["db"], create=False) as store:
        fleet_report(store, html=out)
    dom = _dom(_chromium(["--dump-dom", out.as_uri()], tmp_path).stdout)
    assert len(dom.has("tr", "data-tail", within="fleet")) == len(TAILS)


def test_pdf_pages_are_not_blank(fleet: dict[str, Any], tmp_path: Path) -> None:
    # WeasyPrint is a test dependency and pdftoppm comes with chromium in .ci/run: neither is skipped
    assert PDFTOPPM is not None, "pdftoppm is not installed (apt-get install poppler-utils)"
    path, _ = _report(fleet, TAILS["scenario"], "printed", pdf=True)
    pdf = path.with_suffix(".pdf")
    assert pdf.read_bytes().startswith(b"%PDF-")
    subprocess.run([str(PDFTOPPM), "-r", "30", "-png", str(pdf), str(tmp_path / "page")], check=True, timeout=120)
    pages = sorted(tmp_path.glob("page-*.png"))
    # the header, three strut pages (trend, records, damper, calibration), hard landings and data quality, the landings
    assert len(pages) >= 5
    for page in pages:
        non_white, colours = _not_blank(page)
        # a blank page is all white; the sparsest page here (the last of the landings table, or the
        # data-quality page) still has a few percent of text ink
        assert non_white > 0.005 and colours > 3, (page.name, non_white, colours)
