"""The safety that must hold in both worlds (issue 23, acceptance 4): a strut whose true health is
below its service threshold is never read OK, by any path (the quarter car's two, and the rigid
airframe's, ``analyze --airframe-model rigid``).

One landing per case at 2 m/s with the airframe's default noise, simulated in the coupled world,
written as a MAVLink log and analysed from the two accelerometers, from the CG IMU alone and by the
rigid airframe's path (``scripts/validate_worlds.py``'s ``one_case``, the sweep behind
docs/validation.md).
The cases are the failures first: each airframe's left main worn to 0.3 (its neighbour healthy: a
worn main must not hide behind the cross-talk), and the 737's nose worn to 0.3 (the strut the
coupled world reads worst). Nothing here asserts the accuracy today's estimators lack in the
coupled world (docs/validation.md); the healthy struts' false SERVICE readings there are the
rigid-airframe identification issue's to remove. The same rule in the quarter-car world is
asserted over every strut, health 0.05-1.2 and 1-3 m/s, by tests/test_identification_landings.py
(two accelerometers) and tests/test_cg_only.py (CG IMU alone).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
from validate_worlds import one_case

CASES = [
    ("737", "left_main worn", {"left_main": 0.3}),
    ("737", "nose worn", {"nose": 0.3}),
    ("pa28", "left_main worn", {"left_main": 0.3}),
    ("uav20", "left_main worn", {"left_main": 0.3}),
    # just below the service threshold (0.7): the coupled world reads the uav20's mains about 0.2 high
    ("uav20", "left_main at 0.6", {"left_main": 0.6}),
]


@pytest.fixture(scope="module", params=CASES, ids=lambda p: f"{p[0]}-{p[1].replace(' ', '-')}")
def rows(request: pytest.FixtureRequest) -> list[dict[str, Any]]:
    aircraft, label, health = request.param
    return one_case((aircraft, "coupled", 2.0, label, health, 2399))


def test_a_worn_strut_is_never_read_ok(rows: list[dict[str, Any]]) -> None:
    worn = [r for r in rows if r["health_true"] < r["service"]]
    assert len(worn) == 3  # the worn strut, by the three paths
    for r in worn:
        assert r["verdict"] != "OK", r
