"""Correctness of ``scripts/bench_fleet.py`` run small: what it stores, tracks and lists (never its timings).

The expected states are recomputed here from the built analyses with ``gearmon.fleet.tracking.track``,
independently of the script's own check; ``status --json`` is read with the real CLI in-process.
"""

from __future__ import annotations

import importlib.util
import itertools
import json
import math
import sqlite3
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

from gearmon import cli
from gearmon.fleet import tracking as hl
from gearmon.fleet.store import open_store

ROOT = Path(__file__).resolve().parents[1]
LANDINGS = 300
AIRFRAMES = 6
#: The store keeps the filter's floats in SQLite REAL (IEEE double): the same steps give the same bits;
#: the tolerance only allows for a different order of floating-point operations. [-]
STATE_RTOL = 1e-12


def _script() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_fleet", ROOT / "scripts" / "bench_fleet.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def bench_fleet() -> ModuleType:
    return _script()


@pytest.fixture(scope="module")
def run(bench_fleet: ModuleType, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    folder = tmp_path_factory.mktemp("bench_fleet")
    db, out = folder / "fleet.db", folder / "bench.json"
    argv = ["--landings", str(LANDINGS), "--airframes", str(AIRFRAMES), "--repeat", "1", "--db", str(db), "--json", str(out)]
    assert bench_fleet.main(argv) == 0
    return db, json.loads(out.read_text())


def test_summary_has_every_figure(run: tuple[Path, dict[str, Any]]) -> None:
    _, doc = run
    assert {"machine", "workload", "ingest", "status", "checks", "filterpy_import_seconds"} <= set(doc)
    assert doc["machine"]["cpu_count"] >= 1
    for key in ("table", "json", "tail", "fleet_in_process", "baseline_startup"):
        assert doc["status"][key]["repeat"] == 1
    assert isinstance(doc["ingest"]["meets_target"], bool)
    assert isinstance(doc["status"]["meets_target"], bool)
    assert doc["ingest"]["full_size"] is False
    c = doc["checks"]
    assert c["landings_ok"] and c["states_ok"] and c["status_json_ok"]
    assert c["tails_mismatched"] == []


def test_builder_is_seeded_and_realistic(bench_fleet: ModuleType) -> None:
    fleet = bench_fleet.build_fleet(LANDINGS, AIRFRAMES)
    again = bench_fleet.build_fleet(LANDINGS, AIRFRAMES)
    assert [f.digest for f in fleet] == [f.digest for f in again]
    assert len({f.digest for f in fleet}) == LANDINGS
    assert len({f.tail for f in fleet}) == AIRFRAMES
    utc = [f.analysis.landings[0].touchdown_utc for f in fleet]
    assert all(b > a for a, b in itertools.pairwise(utc))
    landings = [f.analysis.landings[0] for f in fleet]
    assert all(len(f.analysis.landings) == 1 and len(f.analysis.landings[0].struts) == 3 for f in fleet)
    soft = [x.sink_rate for x in landings if not x.hard_landing]
    assert soft and all(1.0 <= s <= 3.0 for s in soft)
    assert any(x.hard_landing for x in landings)
    health = [s.assessment.health for x in landings for s in x.struts if s.assessment.assessable]
    assert 0.5 < min(health) and max(health) < 1.2


def test_every_landing_stored_once(run: tuple[Path, dict[str, Any]]) -> None:
    db, doc = run
    with sqlite3.connect(db) as con:
        assert con.execute("SELECT COUNT(*) FROM landings").fetchone()[0] == LANDINGS
        assert con.execute("SELECT COUNT(*) FROM logs").fetchone()[0] == LANDINGS
        assert con.execute("SELECT COUNT(*) FROM assessments").fetchone()[0] == 3 * LANDINGS
        assert con.execute("SELECT COUNT(*) FROM tracks").fetchone()[0] == 3 * LANDINGS
        assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    assert doc["checks"]["landings_stored"] == LANDINGS
    assert doc["workload"]["landings"] == LANDINGS


def test_tracked_states_equal_health_track(bench_fleet: ModuleType, run: tuple[Path, dict[str, Any]]) -> None:
    db, _ = run
    # the same seeded fleet, its measurements gathered here in UTC order per tail and strut
    fleet = sorted(bench_fleet.build_fleet(LANDINGS, AIRFRAMES), key=lambda f: f.analysis.landings[0].touchdown_utc)
    series: dict[str, dict[str, list[tuple[float | None, float | None]]]] = {}
    for item in fleet:
        for s in item.analysis.landings[0].struts:
            a = s.assessment
            series.setdefault(item.tail, {}).setdefault(a.name, []).append(
                (a.health, a.health_sigma) if a.assessable else (None, None)
            )
    assert len(series) == AIRFRAMES
    with open_store(db, create=False) as store:
        for tail, struts in series.items():
            got = {s.strut: s.state for s in store.status(tail).struts}
            assert set(got) == set(struts) == {"nose", "left_main", "right_main"}
            for name, m in struts.items():
                want = hl.track(m)[-1]
                state = got[name]
                assert state.landings == want.landings == LANDINGS // AIRFRAMES
                assert state.assessed == want.assessed
                for f in ("health", "drift", "p_hh", "p_hd", "p_dd"):
                    assert math.isclose(getattr(state, f), getattr(want, f), rel_tol=STATE_RTOL, abs_tol=1e-15), (tail, name, f)


def test_status_json_lists_every_airframe(
    bench_fleet: ModuleType, run: tuple[Path, dict[str, Any]], capsys: pytest.CaptureFixture[str]
) -> None:
    db, doc = run
    assert cli.main(["status", "--json", "--db", str(db)]) == 0
    airframes = json.loads(capsys.readouterr().out)["airframes"]
    tails = sorted(bench_fleet.tail_name(k) for k in range(AIRFRAMES))
    assert sorted(a["tail"] for a in airframes) == tails
    assert sum(a["landings"] for a in airframes) == LANDINGS
    assert all(len(a["struts"]) == 3 for a in airframes)
    assert doc["checks"]["status_json_tails"] == AIRFRAMES
    # the table: a header and one line per airframe
    assert doc["checks"]["status_table_lines"] == AIRFRAMES + 1
