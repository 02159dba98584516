"""Issue 26 (acceptance 1, through analyze) and issue 27's leftover: the verdict analyze prints and stores.

One JSBSim 737 landing at 2 m/s written as a tlog (``gearmon simulate --tlog``), analysed with the
shipped 737 file (its Boeing AMM 05-51-01 rule, 2.2 g at 16 Hz), and the same log with the CG IMU's
records over the touchdown taken out (a clock gap in the load-factor record): the verdict then cannot
be made, and analyze says so instead of "hard landing: no".
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
from typing import Any

import numpy as np
import pytest

from gearmon.cli import main
from gearmon.cli.format import analyze_text
from gearmon.core.hard_landing import recorder_peak
from gearmon.pipeline.analyze import analyze_data
from gearmon.sim.airframe import load_airframe
from gearmon.telemetry.readers import read_log

#: The 737 file's rule at 16 Hz, wings level (the AMM's figure). [g]
LIMIT_16HZ = 2.2


@pytest.fixture(scope="module")
def landing(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    folder = tmp_path_factory.mktemp("verdict")
    log = folder / "b737.tlog"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["simulate", "--sink-rate", "2", "--tlog", str(log), "--json"]) == 0
    sim = json.loads(out.getvalue())
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["analyze", str(log), "--aircraft", "737", "--json"]) == 0
    (doc,) = json.loads(out.getvalue())["logs"]
    return {"log": log, "sim": sim, "doc": doc}


def test_verdict_names_rule_value_threshold_and_rate(landing: dict[str, Any]) -> None:
    doc = landing["doc"]
    (entry,) = doc["landings"]
    verdict = entry["hard_landing_verdict"]
    assert verdict["rule"] == "Boeing 737 AMM 05-51-01" and verdict["style"] == "boeing" and verdict["source"]
    assert verdict["rate"] == pytest.approx(200.0, rel=0.01)  # the simulated CG IMU's rate (737 file: imu_rate 200 Hz)
    check, sink = verdict["checks"]  # the table's load factor; the file's 10 ft/s sink rate beside it
    assert sink["quantity"] == "sink_rate" and sink["threshold"] == 3.048 and sink["exceeded"] is False
    assert check["threshold"] == LIMIT_16HZ and check["rate"] == 16.0 and check["quantity"] == "peak_load_factor"
    # the value judged: what a 16 Hz recorder reads of the 200 Hz record, by recorder_peak on the record itself
    log = read_log(landing["log"])
    imu = log.streams["HIGHRES_IMU"]
    t, up = imu.t, -np.asarray(imu.fields["zacc"], dtype=float) / 9.80665
    td = entry["touchdown_time"]
    window = (t >= td - 0.2) & (t <= (entry["bounces"][-1] if entry["bounces"] else td) + 3.0)
    assert check["value"] == pytest.approx(recorder_peak(up[window], verdict["rate"], 16.0), abs=0.02)
    # 2 m/s on the 737 model reads above 2.2 g (sim's own peak at its rate): hard under the AMM's rule
    assert landing["sim"]["peak_load_factor"] > LIMIT_16HZ and verdict["status"] == "hard" and entry["hard_landing"] is True
    assert entry["ata"] == "05-51" and entry["kpv"]["acceleration_normal_at_touchdown"] == entry["peak_load_factor"]
    assert entry["kpv"]["rate_of_descent_at_touchdown"] == entry["sink_rate"]
    assert {s["name"]: s["ata"] for s in entry["struts"]} == {"nose": "32-20", "left_main": "32-10", "right_main": "32-10"}
    # simulate judges its own landing by the same rule
    assert landing["sim"]["hard_landing"] is True
    text = analyze_text(doc)
    for needle in ("hard landing: YES - peak load factor", "> 2.2 g (Boeing 737 AMM 05-51-01, at 16 Hz)", "ATA 05-51"):
        assert needle in text, text
    # the rate-aware peak: at 200 Hz its interval is narrow and holds the recorded peak
    peak = verdict["peak"]
    assert peak["low"] == entry["peak_load_factor"] <= peak["high"] < entry["peak_load_factor"] + 0.05


def test_a_gap_over_the_touchdown_cannot_be_judged(landing: dict[str, Any]) -> None:
    log = read_log(landing["log"])
    td = landing["doc"]["landings"][0]["touchdown_time"]
    imu = log.streams["HIGHRES_IMU"]
    keep = (imu.t < td - 0.1) | (imu.t > td + 0.6)  # 0.7 s of CG IMU frames lost over the impact
    cut = dataclasses.replace(imu, t=imu.t[keep], fields={k: v[keep] for k, v in imu.fields.items()}, segment=imu.segment[keep])
    gapped = dataclasses.replace(log, streams={**log.streams, "HIGHRES_IMU": cut})
    analysis = analyze_data(gapped, load_airframe("737"))
    doc = analysis.to_dict()
    entries = [e for e in doc["landings"] if abs(e["touchdown_time"] - td) < 1.0]
    assert len(entries) == 1, [e["touchdown_time"] for e in doc["landings"]]
    entry = entries[0]
    assert entry["hard_landing"] is None and entry["hard_landing_verdict"]["status"] == "unknown"
    reason = entry["hard_landing_verdict"]["reason"]
    assert "gap of 0.70 s" in reason or "gap of 0.71 s" in reason, reason
    text = analyze_text(doc)
    assert "hard landing: cannot be judged (Boeing 737 AMM 05-51-01): the load-factor record has a gap" in text
    assert "hard landing: no" not in text
