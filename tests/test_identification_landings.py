"""The identification on JSBSim landings, worn struts first (issue 12, acceptance 2-4).

Every shipped airframe, sink rates 1, 2 and 3 m/s (one JSBSim run each, reused over the strut
conditions: the oleo models do not feed back into JSBSim), every strut at damper health
h in {0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0, 1.2}, noise-free and with the airframe's default
noise. The truth is the health each oleo model was simulated with; the paper's index is not used
for any truth here. Each landing is assessed from its sensor records (``assess_landing``) and,
through a MAVLink log written by ``gearmon simulate --tlog``'s writer, by ``gearmon analyze``'s
``analyze_log`` with the fuselage moved from the CG IMU.
"""

from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gearmon.cli import main

AIRFRAMES = ("737", "pa28", "uav20")
SINK_RATES = (1.0, 2.0, 3.0)
HEALTH = (0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0, 1.2)
#: Noise seeds: landing k of each series uses SEED + k (k = 0..8). The standard errors' allowances and
#: their noise level (``assess.MODEL_ERROR``, ``identify_covariance.low_frequency_variance``) were set on
#: this sweep at SEED = 12 (seeds 12-20); the sweep runs on seeds 112-120, held out from that. [-]
SEED = 112
#: Issue 12, acceptance 2: health within 0.05 of the truth noise-free, 0.10 with the default noise.
DIRECT_LIMITS = {False: 0.05, True: 0.10}
#: Acceptance 3 (through the tlog, fuselage from the CG IMU): 0.08 noise-free, 0.15 noisy.
TLOG_LIMITS = {False: 0.08, True: 0.15}
#: A 90 % two-sided normal interval is +-1.645 sigma: "the standard error covers the true error
#: in 90 % of the noisy cases" is |error| <= 1.645 sigma in 90 % of them.
Z90 = 1.645
#: Issue 27, acceptance 3: that coverage bounded on both sides. Below 85 % the intervals are too
#: narrow; above 97 % too wide (1.4 times the right width covers 98 %). Over the 243 noisy readings
#: the binomial spread of a true 90 % is 1.9 %, so a right sigma passes with 2.6 and 3.7 spreads to
#: spare. [-]
COVERAGE_BOUNDS = (0.85, 0.97)


def _one_airframe_sink(args: tuple[str, float, str]) -> list[dict[str, Any]]:
    """Every health and both noise levels for one airframe at one sink rate (one JSBSim run)."""
    aircraft, sink, tmp = args
    from gearmon.core.rules import verdict
    from gearmon.pipeline.analyze import analyze_log
    from gearmon.sim.airframe import load_airframe
    from gearmon.sim.landing import assess_landing, simulate_landing
    from gearmon.sim.synthetic import flight_record
    from gearmon.telemetry.writer import write_tlog

    frame = load_airframe(aircraft)
    cache: dict[str, Any] = {}
    rows: list[dict[str, Any]] = []
    run = None
    for k, h in enumerate(HEALTH):
        for noisy in (False, True):
            landing = simulate_landing(
                frame,
                sink_rate=sink,
                health={s.name: h for s in frame.struts},
                noise=frame.noise_rms if noisy else 0.0,
                seed=SEED + k,
                run=run,
            )
            run = landing.run
            direct = {a.name: a for a in assess_landing(landing, cache=cache)}
            path = Path(tmp) / f"{aircraft}-{sink:g}-{h:g}-{int(noisy)}.tlog"
            write_tlog(path, flight_record(landing))
            (analysed,) = analyze_log(path, frame, cache=cache).landings
            path.unlink()
            via_log = {s.assessment.name: s for s in analysed.struts}
            for s in landing.struts:
                a, t = direct[s.name], via_log[s.name]
                rows.append(
                    {
                        "aircraft": aircraft, "sink": sink, "health_true": h, "noisy": noisy, "strut": s.name,
                        "service": frame.service_health, "bottomed_true": s.bottomed, "max_stroke": s.max_stroke,
                        "travel": s.travel, "zeta2_true": s.zeta2_true,
                        "landing_reasons": landing.hard_landing_reasons(),
                        "direct": a.to_dict() | {"verdict": verdict(a, frame.service_health)},
                        "tlog": t.to_dict(),
                        "tlog_landing_reasons": list(analysed.hard_landing_reasons),
                    }
                )  # fmt: skip
    return rows


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> list[dict[str, Any]]:
    """The whole sweep, 9 JSBSim runs x 9 healths x 2 noise levels, on two processes."""
    tmp = str(tmp_path_factory.mktemp("sweep"))
    jobs = [(a, s, tmp) for a in AIRFRAMES for s in SINK_RATES]
    with ProcessPoolExecutor(max_workers=2, mp_context=get_context("spawn")) as pool:
        return [row for rows in pool.map(_one_airframe_sink, jobs) for row in rows]


def _pick(sweep: list[dict[str, Any]], **where: Any) -> list[dict[str, Any]]:
    return [r for r in sweep if all(r[k] == v for k, v in where.items())]


@pytest.mark.parametrize("path", ["direct", "tlog"])
@pytest.mark.parametrize("noisy", [False, True], ids=["noise-free", "noisy"])
def test_health_reads_the_truth_over_the_whole_range(sweep: list[dict[str, Any]], path: str, noisy: bool) -> None:
    limit = (DIRECT_LIMITS if path == "direct" else TLOG_LIMITS)[noisy]
    rows = _pick(sweep, noisy=noisy)
    assert len(rows) == len(AIRFRAMES) * len(SINK_RATES) * len(HEALTH) * 3
    bad = []
    for r in rows:
        a = r[path]
        if not a["assessable"] or abs(a["health"] - r["health_true"]) > limit:
            bad.append((r["aircraft"], r["sink"], r["strut"], r["health_true"], a["health"], a["reason"]))
    assert not bad, f"{len(bad)} of {len(rows)} readings beyond {limit}: {bad[:8]}"


@pytest.mark.parametrize("path", ["direct", "tlog"])
@pytest.mark.parametrize("noisy", [False, True], ids=["noise-free", "noisy"])
def test_reading_is_monotone_in_health(sweep: list[dict[str, Any]], path: str, noisy: bool) -> None:
    # the paper's index is not: on the 737 mains it falls from h = 0.05 to its minimum near 0.45
    # and rises again; the identified health must rise with the true one in every series
    for aircraft in AIRFRAMES:
        for sink in SINK_RATES:
            for strut in {r["strut"] for r in _pick(sweep, aircraft=aircraft)}:
                rows = _pick(sweep, aircraft=aircraft, sink=sink, strut=strut, noisy=noisy)
                series = sorted(rows, key=lambda r: r["health_true"])
                read = [r[path]["health"] for r in series]
                assert np.all(np.diff(read) > 0), (aircraft, sink, strut, read)


def test_no_worn_strut_is_passed(sweep: list[dict[str, Any]]) -> None:
    for r in sweep:
        for path in ("direct", "tlog"):
            a = r[path]
            if r["health_true"] < r["service"]:
                assert a["verdict"] != "OK", (path, r["aircraft"], r["sink"], r["strut"], r["health_true"], a["health"])


def test_a_strut_that_bottoms_out_needs_inspection(sweep: list[dict[str, Any]]) -> None:
    bottomed = [r for r in sweep if r["bottomed_true"]]
    # worn dampers at 3 m/s bottom out on the light airframes: the sweep must reach that case
    assert bottomed, "no strut bottomed out in the sweep"
    for r in bottomed:
        assert any(r["strut"] in reason and "bottomed" in reason for reason in r["landing_reasons"]), r["landing_reasons"]
        # the assessment sees it from the records alone (integrated stroke beyond the travel)
        assert r["direct"]["bottomed"] and r["direct"]["verdict"] == "INSPECT", (r["aircraft"], r["sink"], r["strut"])
        assert r["tlog"]["verdict"] in ("INSPECT", "SERVICE"), (r["aircraft"], r["sink"], r["strut"], r["tlog"]["verdict"])
    for r in sweep:
        # the stroke integrated from the records against the oleo model's own: within 15 mm (measured
        # worst 13 mm, the 737 mains at health 0.05 and 3 m/s, where the stroke's high-pass at 0.1 f_c
        # meets a failed orifice's slow compression; a few mm elsewhere)
        assert abs(r["direct"]["peak_stroke"] - r["max_stroke"]) <= 0.015, r
        if r["max_stroke"] < r["travel"] - 0.015:
            # so no false bottoming where the true stroke stays clear of the travel by more than that
            assert not r["direct"]["bottomed"], (r["aircraft"], r["sink"], r["strut"], r["direct"]["peak_stroke"])


def test_tlog_standard_errors_cover_the_true_errors(sweep: list[dict[str, Any]]) -> None:
    rows = _pick(sweep, noisy=True)
    covered = [abs(r["tlog"]["health"] - r["health_true"]) <= Z90 * r["tlog"]["health_sigma"] for r in rows]
    misses = [
        (
            r["aircraft"],
            r["sink"],
            r["strut"],
            r["health_true"],
            round(r["tlog"]["health"], 4),
            round(r["tlog"]["health_sigma"], 4),
        )
        for r, ok in zip(rows, covered, strict=True)
        if not ok
    ]
    low, high = COVERAGE_BOUNDS
    share = float(np.mean(covered))
    print(f"tlog health coverage {share:.3f} of {len(rows)} noisy readings (seeds {SEED}-{SEED + len(HEALTH) - 1})")
    assert low <= share <= high, f"{share:.3f} of {len(rows)} noisy tlog readings within 1.645 sigma: {misses[:12]}"


def test_paper_index_alone_would_pass_a_failed_737_damper(sweep: list[dict[str, Any]]) -> None:
    # the reason for the identification, kept visible: at h = 0.05 the 737 mains' Id reads healthy
    for r in _pick(sweep, aircraft="737", health_true=0.05, noisy=False):
        if r["strut"].endswith("main"):
            a = r["direct"]
            # the physical truth of a 5 % orifice damper is zeta2 0.03-0.12 (eq. 8 at 1-3 m/s); the
            # paper's calibration reads it above 0.5, a healthy strut
            assert r["zeta2_true"] < 0.15 and a["paper_zeta2"] > 0.5, (r["zeta2_true"], a["paper_zeta2"])
            # identified within 0.03 (measured worst 0.027 at 1 m/s: eq. 8's zeta2 of an orifice damper
            # scales with the peak stroke velocity, read between 200 Hz samples)
            assert abs(a["zeta2"] - r["zeta2_true"]) <= 0.03 and a["verdict"] == "SERVICE"
            assert any("descending branch" in w for w in a["warnings"]), a["warnings"]


def test_cli_simulate_low_stiffness_is_flagged(capsys: pytest.CaptureFixture[str]) -> None:
    import json

    rc = main(["simulate", "--sink-rate", "2", "--stiffness", "main=0.7", "--json"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    for s in doc["struts"]:
        if s["name"].endswith("main"):
            assert s["stiffness_true"] == 0.7
            # acceptance 4: the stiffness ratio within 0.05 of the truth, and the strut serviced
            assert abs(s["stiffness_ratio"] - 0.7) <= 0.05, s["stiffness_ratio"]
            assert s["verdict"] == "SERVICE"
        else:
            assert s["stiffness_true"] == 1.0 and abs(s["stiffness_ratio"] - 1.0) <= 0.05
            assert s["verdict"] == "OK"


@pytest.mark.parametrize("health", ["0.1", "0.05"])
def test_cli_simulate_failed_737_main_is_not_ok(capsys: pytest.CaptureFixture[str], health: str) -> None:
    import json

    rc = main(["simulate", "--sink-rate", "2", "--health", f"right_main={health}", "--json"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    (s,) = [s for s in doc["struts"] if s["name"] == "right_main"]
    assert s["verdict"] == "SERVICE" and math.isclose(s["health"], float(health), abs_tol=0.05)


@pytest.mark.parametrize("arg", ["right_main=0.01", "right_main=2.5", "right_main=nan", "nose=x"])
def test_cli_simulate_refuses_fractions_out_of_range(capsys: pytest.CaptureFixture[str], arg: str) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--sink-rate", "2", "--health", arg])
    assert exc.value.code == 2
    assert "0.02 <= FRACTION <= 2" in capsys.readouterr().err
