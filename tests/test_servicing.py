"""Issue 26, acceptance 4: the servicing view of a gas-spring strut, in the report's HTML and PDF.

A 737 landing simulated with the left main's gas spring at stiffness 0.7 of nominal (``gearmon simulate
--stiffness left_main=0.7``), the right main at 1.0: the report shows the left main below the
servicing band with the action, the right main within it. The band is the 737 file's
``[servicing] pressure_tolerance`` (10 %). The chart's geometry is checked against the isothermal
gas law written out here from the file's charge (``P = P0 V0 / (V0 - A s)``) and the static
compression of :func:`gearmon.core.strut.gas_spring`.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest

from gearmon.cli import main
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.report.servicing import servicing_state, strut_point
from gearmon.sim.airframe import load_airframe

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
PDFTOTEXT = shutil.which("pdftotext")
#: The 737 file's servicing band and task. [-]
TOLERANCE = 0.10
TASK = "AMM 12-15-31 main landing gear shock strut servicing"


def test_state_at_both_sides_of_the_band() -> None:
    assert servicing_state("m", 0.7, 0.01, TOLERANCE, TASK).text == f"charge low: service per {TASK}"
    assert servicing_state("m", 0.9 - 1e-6, 0.0, TOLERANCE, TASK).state == "low"
    assert servicing_state("m", 0.9 + 1e-6, 0.0, TOLERANCE, TASK).state == "within"
    assert servicing_state("m", 1.0, 0.01, TOLERANCE, TASK).text == "within the servicing band"
    assert servicing_state("m", 1.1 + 1e-6, 0.0, TOLERANCE, TASK).state == "high"
    assert servicing_state("m", float("nan"), float("nan"), TOLERANCE, TASK).state == "unknown"
    # outside the band by less than 2 standard errors: not stated as low, said as possible
    assert servicing_state("m", 0.85, 0.05, TOLERANCE, TASK).state == "uncertain"  # 0.85 + 2 x 0.05 = 0.95 > 0.9
    assert servicing_state("m", 0.85, 0.02, TOLERANCE, TASK).state == "low"  # 0.85 + 2 x 0.02 = 0.89 < 0.9


def test_the_strut_rests_where_its_charge_carries_the_load() -> None:
    frame = load_airframe("737")
    d = frame.strut("left_main")
    gas = frame.gas_spring(d)
    assert gas is not None
    full = gas.static_compression + d.travel
    load = frame.sprung_mass(d) * STANDARD_GRAVITY  # F_s, the strut's static load [N]

    def nominal(extension: float) -> float:  # the isothermal curve, written out from the file's charge [Pa]
        s = full - extension
        return d.gas_precharge * d.gas_volume / (d.gas_volume - d.gas_area * s)

    # at 1.0 the strut rests at the static compression gas_spring derives (an independent computation)
    ext, p = strut_point(d, 1.0, load, full)
    assert ext == pytest.approx(full - gas.static_compression, rel=1e-9) and p == pytest.approx(load / d.gas_area, rel=1e-12)
    # at 0.7: lower, at the same pressure (the load), which the nominal curve exceeds there by more than the band
    ext70, p70 = strut_point(d, 0.7, load, full)
    assert ext70 < ext and p70 == pytest.approx(p)
    assert p70 < (1 - TOLERANCE) * nominal(ext70)
    assert p70 == pytest.approx(0.7 * nominal(ext70), rel=1e-9)


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    import contextlib
    import io

    folder = tmp_path_factory.mktemp("servicing")
    db, log = folder / "fleet.db", folder / "k70.tlog"
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["simulate", "--sink-rate", "1.5", "--stiffness", "left_main=0.7", "--tlog", str(log)]) == 0
        assert main(["ingest", str(log), "--tail", "N70", "--aircraft", "737", "--db", str(db)]) == 0
        html, pdf = folder / "N70.html", folder / "N70.pdf"
        assert main(["report", "N70", "--db", str(db), "--out", str(html), "--pdf", str(pdf)]) == 0
    return {"folder": folder, "html": html, "pdf": pdf}


def _chromium_dom(path: Path, tmp: Path) -> str:
    assert CHROMIUM is not None, "chromium is not installed (apt-get install chromium; .ci/run installs it)"
    flags = [
        "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", f"--user-data-dir={tmp / 'chromium-profile'}",
    ]  # fmt: skip
    done = subprocess.run(
        [CHROMIUM, *flags, "--dump-dom", path.as_uri()], capture_output=True, text=True, timeout=120, check=True
    )
    return done.stdout


def test_report_html_in_chromium_shows_low_charge_and_the_band(report: dict[str, Any], tmp_path: Path) -> None:
    dom = _chromium_dom(report["html"], tmp_path)
    states = dict(re.findall(r'class="servicing" data-strut="(\w+)" data-servicing="(\w+)"', dom))
    assert states == {"left_main": "low", "right_main": "within"}  # the nose is a linear spring: no chart
    assert f"charge low: service per {TASK}" in dom and "within the servicing band" in dom
    # the identified stiffness shown is the simulated 0.7 to its two decimals
    assert re.search(r"left_main \(ATA 32-10\): charge low[^<]*identified stiffness 0\.(69|70|71)", dom)
    assert len(re.findall(r'data-figure="servicing"', dom)) == 2
    # the action is in the headline too
    assert re.search(r"<li>left_main \(ATA 32-10\): charge low: service per", dom)
    # ATA chapters on the strut sections: 32-20 nose, 32-10 mains
    assert dict(re.findall(r'id="strut-(\w+)"[^>]*>\s*<h2>[^\n]*data-ata="([\d-]+)"', dom)) == {
        "nose": "32-20", "left_main": "32-10", "right_main": "32-10",
    }  # fmt: skip


def test_report_pdf_says_the_same(report: dict[str, Any]) -> None:
    assert PDFTOTEXT is not None, "pdftotext is not installed (apt-get install poppler-utils)"
    text = subprocess.run([PDFTOTEXT, str(report["pdf"]), "-"], capture_output=True, text=True, check=True, timeout=60).stdout
    words = " ".join(text.split())
    assert "charge low: service per AMM 12-15-31" in words and "within the servicing band" in words


def test_status_names_the_strut_ata_chapters(report: dict[str, Any], capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 26: the ATA chapter on every strut in the status JSON (32-10 main, 32-20 nose gear)."""
    import json

    db = report["folder"] / "fleet.db"
    assert main(["status", "N70", "--db", str(db), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {s["strut"]: s["ata"] for s in doc["struts"]} == {"nose": "32-20", "left_main": "32-10", "right_main": "32-10"}
