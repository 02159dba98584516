"""Issue 16, acceptance 3: baseline learning for an airframe whose nominal damper is unknown.

The truth airframe is the shipped ``template_uav`` (sprung legs, linear dampers, no gear
accelerometer: every strut is identified from the CG IMU alone). The airframe the logs are
analysed with is the same file with every ``damper_a2`` line deleted, as a user who does not know
the damper would write it. Thirty landings are simulated through the CLI with the airframe's
default noise: fifteen healthy, then fifteen over which the left main wears linearly from 0.95
to 0.2 (``simulate --series 15 --wear left_main=0.95:0.2``); they are ingested one by one in flight
order, ``status --json`` read after each. The truth of each landing is the health simulate was
given (written out here, :func:`truth`), divided by the baseline's truth (the mean over the
first ``BASELINE_LANDINGS`` landings: 1.0). After that, ``gearmon service`` and six landings of a
replacement damper at 0.5 of the original: a new baseline, so the relative health reads 1.0.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
from pathlib import Path
from typing import Any

import pytest

from gearmon.cli import main
from gearmon.core.errors import AirframeError
from gearmon.fleet import baseline as bl
from gearmon.sim.airframe import BASELINE_LANDINGS, PLACEHOLDER_ZETA2, load_airframe, shipped_root

HEALTHY, WORN = 15, 15
WEAR_FROM, WEAR_TO = 0.95, 0.2
#: The replacement damper after the service, relative to the original. [-]
REPLACEMENT = 0.5
AFTER_SERVICE = 6
#: Acceptance 3: relative health within 0.1 of truth / baseline; SERVICE within 10 landings. [-], [landings]
HEALTH_TOLERANCE = 0.1
SERVICE_WITHIN = 10


def truth(k: int) -> float:
    """The left main's simulated health at landing ``k`` (1-based) of the 30: 1.0, then linear 0.95 to 0.2. [-]"""
    if k <= HEALTHY:
        return 1.0
    return WEAR_FROM + (WEAR_TO - WEAR_FROM) * (k - HEALTHY - 1) / (WORN - 1)


def run(*argv: str | Path) -> tuple[int, str]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        rc = main([str(a) for a in argv])
    return rc, out.getvalue()


def unknown_damper_copy(folder: Path) -> Path:
    """``template_uav``'s file with every ``damper_a2`` line deleted (its JSBSim root made absolute)."""
    text = (shipped_root() / "template_uav" / "gearmon.toml").read_text(encoding="utf-8")
    text, removed = re.subn(r"(?m)^damper_a2 = .*\n", "", text)
    assert removed == 3  # one per strut of the template
    text = text.replace('jsbsim_root = ".."', f'jsbsim_root = "{shipped_root()}"')
    (folder / "gearmon.toml").write_text(text, encoding="utf-8")
    return folder


def simulate(folder: Path, name: str, count: int, start: str, seed: int, *extra: str) -> list[Path]:
    """A daily series of ``count`` landings from ``start`` (ISO 8601 UTC) through the CLI."""
    rc, _ = run(
        "simulate",
        "--aircraft",
        "template_uav",
        "--sink-rate",
        "1.6",
        "--series",
        count,
        "--noise",
        "--duration",
        "4",
        "--utc",
        start,
        "--tlog",
        folder / f"{name}-{{n}}.tlog",
        "--seed",
        seed,
        *extra,
    )
    assert rc == 0
    width = len(str(count))  # simulate pads {n} to the series' width
    return [folder / f"{name}-{n:0{width}d}.tlog" for n in range(1, count + 1)]


@pytest.fixture(scope="module")
def learnt(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The 30 landings ingested one at a time (status after each), then the service and six more."""
    folder = tmp_path_factory.mktemp("baseline")
    frame = unknown_damper_copy(tmp_path_factory.mktemp("my_uav"))
    # daily: the healthy landings from 1 February, the worn ones from 16 February to 2 March
    logs = simulate(folder, "healthy", HEALTHY, "2026-02-01T08:00:00Z", 1) + simulate(
        folder, "worn", WORN, "2026-02-16T08:00:00Z", 2, "--wear", f"left_main={WEAR_FROM}:{WEAR_TO}"
    )
    db = folder / "fleet.db"
    statuses = []
    for log in logs:
        rc, _ = run("ingest", "--db", db, "--tail", "MY1", "--aircraft", frame, log)
        assert rc == 0
        statuses.append(json.loads(run("status", "MY1", "--db", db, "--json")[1]))
    history = json.loads(run("history", "MY1", "--db", db, "--json")[1])
    rc, _ = run("service", "MY1", "left_main", "--db", db, "--utc", "2026-03-05T00:00:00Z", "--note", "new damper")
    assert rc == 0
    after = simulate(folder, "replaced", AFTER_SERVICE, "2026-03-10T08:00:00Z", 3, "--health", f"left_main={REPLACEMENT}")
    learning = []
    for log in after:
        learning.append(json.loads(run("status", "MY1", "--db", db, "--json")[1]))
        rc, _ = run("ingest", "--db", db, "--tail", "MY1", "--aircraft", frame, log)
        assert rc == 0
    final = json.loads(run("history", "MY1", "--db", db, "--json")[1])
    status = json.loads(run("status", "MY1", "--db", db, "--json")[1])
    return {"statuses": statuses, "history": history, "learning": learning, "final": final, "status": status}


def left_main(doc: dict[str, Any]) -> dict[str, Any]:
    return next(s for s in doc["struts"] if s["strut"] == "left_main")


def test_relative_health_follows_the_truth_once_the_baseline_is_formed(learnt: dict[str, Any]) -> None:
    landings = learnt["history"]["landings"]
    assert len(landings) == HEALTHY + WORN
    reference = sum(truth(k) for k in range(1, BASELINE_LANDINGS + 1)) / BASELINE_LANDINGS
    worst = max(
        abs(landing["struts"]["left_main"]["health"] - truth(k) / reference)
        for k, landing in enumerate(landings, 1)
        if k >= BASELINE_LANDINGS
    )
    print(f"left_main relative health, largest error after the baseline: {worst:.4f}")
    for k, landing in enumerate(landings, 1):
        s = landing["struts"]["left_main"]
        assert s["health_reference"] == "baseline"
        if k < BASELINE_LANDINGS:
            continue  # no baseline yet: the reading waits for it (checked on the status below)
        expected = truth(k) / reference
        assert s["health"] == pytest.approx(expected, abs=HEALTH_TOLERANCE), k
        assert s["tracked_health"] == pytest.approx(expected, abs=HEALTH_TOLERANCE), k
    b = learnt["history"]["baselines"]["left_main"]
    assert b["formed"] and b["landings"] == BASELINE_LANDINGS


def test_the_baseline_is_learnt_before_any_status(learnt: dict[str, Any]) -> None:
    for k, st in enumerate(learnt["statuses"][: BASELINE_LANDINGS - 1], 1):
        b = st["baselines"]["left_main"]
        assert (b["formed"], b["landings"], b["needed"]) == (False, k, BASELINE_LANDINGS)
        assert left_main(st)["status"] == "NO DATA"  # nothing tracked while the baseline is incomplete
    assert learnt["statuses"][BASELINE_LANDINGS - 1]["baselines"]["left_main"]["formed"]


def test_service_is_raised_within_ten_landings_of_the_true_crossing(learnt: dict[str, Any]) -> None:
    threshold = learnt["statuses"][0]["service_health"]
    crossing = next(k for k in range(1, HEALTHY + WORN + 1) if truth(k) < threshold)
    raised = next(k for k, st in enumerate(learnt["statuses"], 1) if left_main(st)["status"] == "SERVICE")
    print(f"true crossing at landing {crossing}, SERVICE raised at landing {raised}")
    assert crossing <= raised <= crossing + SERVICE_WITHIN, (crossing, raised)
    # no false alarm on the struts that did not wear
    for st in learnt["statuses"]:
        assert {s["strut"]: s["status"] for s in st["struts"]}.keys() >= {"nose", "right_main"}
        assert all(s["status"] in ("OK", "NO DATA") for s in st["struts"] if s["strut"] != "left_main")


def test_service_starts_a_new_baseline(learnt: dict[str, Any]) -> None:
    # right after the service: learning again, the track restarted at the service's health
    first = learnt["learning"][0]["baselines"]["left_main"]
    assert (first["formed"], first["landings"]) == (False, 0)
    assert first["since_utc"] is not None
    b = learnt["status"]["baselines"]["left_main"]
    assert b["formed"] and b["since_utc"] == first["since_utc"]
    old = learnt["history"]["baselines"]["left_main"]["a2"]
    # the replacement's own damper is the new reference: its a2 is REPLACEMENT of the original's
    assert b["a2"] / old == pytest.approx(REPLACEMENT, rel=0.05)  # per-landing a2 errors are ~1 % here
    after = [landing["struts"]["left_main"] for landing in learnt["final"]["landings"][HEALTHY + WORN :] if landing["struts"]]
    assert len(after) == AFTER_SERVICE
    for s in after[BASELINE_LANDINGS - 1 :]:
        assert s["health"] == pytest.approx(1.0, abs=HEALTH_TOLERANCE)
    assert left_main(learnt["status"])["status"] == "OK"


def test_the_placeholder_damper_and_the_file_checks(tmp_path: Path) -> None:
    frame = load_airframe(unknown_damper_copy(tmp_path))
    assert frame.baseline_landings == BASELINE_LANDINGS
    for s in frame.struts:
        car = frame.quarter_car(s)
        # a2 = 2 zeta sqrt(k2 M): the placeholder's damping ratio is PLACEHOLDER_ZETA2 (closed form)
        assert not s.damper_known
        assert float(car.zeta2) == pytest.approx(PLACEHOLDER_ZETA2, rel=1e-12)
    text = (tmp_path / "gearmon.toml").read_text(encoding="utf-8")
    for bad in ("2.5", "1", "true", '"5"'):
        (tmp_path / "gearmon.toml").write_text(text.replace("\n[thresholds]\n", f"\n[thresholds]\nbaseline_landings = {bad}\n"))
        with pytest.raises(AirframeError, match="baseline_landings"):
            load_airframe(tmp_path)


def test_simulate_refuses_an_unknown_damper(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = unknown_damper_copy(tmp_path)
    assert main(["simulate", "--aircraft", str(folder), "--sink-rate", "1.5"]) != 0
    err = capsys.readouterr().err
    assert "damper_a2" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_relative_health_closed_form() -> None:
    # five readings 90, 100, 110, 100, 100 and sigma 2: baseline 100, scatter sqrt(200 / 4) / sqrt(5) = 3.162,
    # propagated sqrt(5 * 4) / 5 = 0.894: the larger, 3.162
    readings = [bl.Reading(float(i), a2, 2.0, 5) for i, a2 in enumerate([90.0, 100.0, 110.0, 100.0, 100.0, 50.0])]
    values, base = bl.relative_health(readings, [])
    assert base.a2 == pytest.approx(100.0, rel=1e-12)
    assert base.a2_sigma == pytest.approx(math.sqrt(200.0 / 4.0) / math.sqrt(5.0), rel=1e-12)
    h, s = values[5]
    assert h == pytest.approx(0.5, rel=1e-12)
    assert s == pytest.approx(math.hypot(2.0 / 100.0, 0.5 * base.a2_sigma / 100.0), rel=1e-12)
    # a reset after the third reading: the baseline is not formed again (three readings after it)
    values, base = bl.relative_health(readings, [2.5])
    assert not base.formed and base.landings == 3 and base.since == 2.5
    assert values[3:] == [(None, None)] * 3
    assert values[0] == (None, None)  # the first epoch never reached five readings either
