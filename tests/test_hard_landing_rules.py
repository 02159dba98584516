"""Issue 26, acceptance 1: the manuals' hard-landing rules at both sides of each threshold.

Sources of every figure checked here:

* Boeing 737 AMM 05-51-01 (the shipped ``aircraft/737`` file cites it): a hard landing when the peak
  recorded vertical acceleration *exceeds* 2.1 g at 8 samples/s, 2.2 g at 16 samples/s, for a landing
  with no more than 2 degrees of roll; issue 26's 1.55 g (8 Hz) and 1.6 g (16 Hz) at 6 degrees,
  linear between 2 and 6 degrees: at 3 degrees ``2.1 + (3 - 2) / 4 (1.55 - 2.1) = 1.9625 g`` and
  ``2.2 + (1.6 - 2.2) / 4 = 2.05 g``.
* Airbus A320 AMM 05-51-11 as quoted on PPRuNe's Tech Log ("Definition of hard landing-maintenance",
  2013): below the maximum landing weight a hard landing is ``2.6 g <= VertG < 2.86 g`` or
  ``10 <= Vs < 14 ft/s``, severe at or above 2.86 g or 14 ft/s; the overweight figures (1.7 g,
  6 ft/s) and the maximum landing mass 64.5 t are this test's own file's, checked as written.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from gearmon.core import hard_landing as hl
from gearmon.core.errors import AirframeError
from gearmon.core.units import FPS_TO_MPS
from gearmon.sim.airframe import load_airframe, shipped_root
from gearmon.sim.manual import manual_of

#: Offsets either side of a threshold: well below any figure's rounding in a manual. [g] or [m/s]
EPS = 0.005
#: The Boeing table as the AMM and issue 26 give it: (rate [Hz], roll [deg]) -> limit [g].
BOEING = {
    (8, 0): 2.1,
    (8, 3): 2.1 + (3 - 2) / 4 * (1.55 - 2.1),
    (8, 6): 1.55,
    (16, 0): 2.2,
    (16, 3): 2.2 + (1.6 - 2.2) / 4,
    (16, 6): 1.6,
}
AIRBUS = """
[hard_landing]
style = "airbus"
name = "Airbus A320 AMM 05-51-11"
source = "A320 AMM 05-51-11 as quoted on PPRuNe Tech Log, 2013"
load_factor = 2.6
load_factor_severe = 2.86
sink_rate = 3.048                # 10 ft/s
sink_rate_severe = 4.2672        # 14 ft/s
max_landing_mass = 64500.0
overweight_load_factor = 1.7
overweight_sink_rate = 1.8288    # 6 ft/s
"""


def airframe_with(tmp_path: Path, section: str) -> Path:
    """The shipped 737 file with its [hard_landing] table replaced by ``section``."""
    text = (shipped_root() / "737" / "gearmon.toml").read_text(encoding="utf-8")
    head, _, rest = text.partition("[hard_landing]")
    _, _, tail = rest.partition("\n[servicing]")
    path = tmp_path / "gearmon.toml"
    path.write_text(head + section.strip() + "\n\n[servicing]" + tail, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def boeing() -> hl.Rule:
    return manual_of(load_airframe("737")).rule


@pytest.fixture(scope="module")
def airbus(tmp_path_factory: pytest.TempPathFactory) -> hl.Rule:
    return manual_of(load_airframe(airframe_with(tmp_path_factory.mktemp("a320"), AIRBUS))).rule


@pytest.mark.parametrize(("rate", "roll"), sorted(BOEING))
def test_boeing_limit_at_both_sides(boeing: hl.Rule, rate: int, roll: int) -> None:
    limit = BOEING[(rate, roll)]
    below = hl.judge(boeing, 1.0, limit - EPS, rate, roll_deg=roll)
    at = hl.judge(boeing, 1.0, limit, rate, roll_deg=roll)
    above = hl.judge(boeing, 1.0, limit + EPS, rate, roll_deg=roll)
    assert (below.status, at.status, above.status) == ("no", "no", "hard")  # "exceeds": at the limit is not hard
    check = above.checks[0]
    assert check.threshold == pytest.approx(limit, abs=1e-12) and check.rate == rate and check.rule == "Boeing 737 AMM 05-51-01"
    # the text and the JSON name the rule, the value, the threshold and the rate
    text = above.text()
    assert text.startswith("hard landing: YES - ")
    for needle in ("Boeing 737 AMM 05-51-01", f"{limit + EPS:.2f} g", f"{limit:g} g", f"at {rate} Hz"):
        assert needle in text, (needle, text)
    doc = json.loads(json.dumps(above.to_dict()))
    assert doc["rule"] == "Boeing 737 AMM 05-51-01" and doc["rate"] == rate and doc["status"] == "hard"
    assert doc["checks"][0]["value"] == pytest.approx(limit + EPS)
    assert doc["checks"][0]["threshold"] == pytest.approx(limit) and doc["checks"][0]["exceeded"] is True
    assert "no (" in below.text() and f"{limit:g} g" in below.text()


def test_boeing_rate_between_and_outside_the_table(boeing: hl.Rule) -> None:
    # 12 Hz records at least 8 samples/s, not 16: the 8 Hz limit; 4 Hz is slower than the table: its 8 Hz limit, noted
    assert hl.judge(boeing, 1.0, 2.15, 12.0, roll_deg=0.0).status == "hard"  # 2.15 > 2.1
    slow = hl.judge(boeing, 1.0, 2.0, 4.0, roll_deg=0.0)
    assert slow.checks[0].threshold == 2.1 and any("slower than the table" in n for n in slow.notes)
    # beyond 6 degrees the 6-degree limit is held, and said
    steep = hl.judge(boeing, 1.0, 1.58, 16.0, roll_deg=-9.0)
    assert steep.checks[0].threshold == 1.6 and steep.status == "no" and any("beyond the table" in n for n in steep.notes)
    # roll not recorded: judged at the table's lowest limit, said
    unknown_roll = hl.judge(boeing, 1.0, 1.7, 16.0)
    assert unknown_roll.status == "hard" and unknown_roll.checks[0].threshold == 1.6
    assert any("not recorded" in n for n in unknown_roll.notes)


@pytest.mark.parametrize("rate", [8.0, 16.0])
@pytest.mark.parametrize("roll", [0.0, 3.0, 6.0])
def test_airbus_thresholds_at_both_sides(airbus: hl.Rule, rate: float, roll: float) -> None:
    ok_sink = 5.0 * FPS_TO_MPS
    cases = [  # (sink [m/s], peak [g], status): thresholds inclusive ("equal to or more than")
        (ok_sink, 2.6 - EPS, "no"),
        (ok_sink, 2.6, "hard"),
        (ok_sink, 2.86 - EPS, "hard"),
        (ok_sink, 2.86, "severe"),
        (10 * FPS_TO_MPS - EPS, 1.5, "no"),
        (10 * FPS_TO_MPS, 1.5, "hard"),
        (14 * FPS_TO_MPS - EPS, 1.5, "hard"),
        (14 * FPS_TO_MPS, 1.5, "severe"),
    ]
    for sink, peak, status in cases:
        v = hl.judge(airbus, sink, peak, rate, roll_deg=roll, mass=60000.0)
        assert v.status == status, (sink, peak, v.text())
        assert all(c.rate == rate for c in v.checks)  # the Airbus figures do not depend on rate or roll
        if status != "no":
            assert "Airbus A320 AMM 05-51-11" in v.text() and f"at {rate:g} Hz" in v.text()
    # at or above the maximum landing mass: the overweight figures
    assert hl.judge(airbus, ok_sink, 1.7 - EPS, rate, mass=64500.0).status == "no"
    heavy = hl.judge(airbus, ok_sink, 1.7, rate, mass=64500.0)
    assert heavy.status == "hard" and "overweight landing" in heavy.text() and "1.7 g" in heavy.text()
    assert hl.judge(airbus, 6 * FPS_TO_MPS, 1.2, rate, mass=70000.0).status == "hard"
    assert hl.judge(airbus, 6 * FPS_TO_MPS - EPS, 1.2, rate, mass=70000.0).status == "no"


def test_missing_figures_give_unknown_not_no(airbus: hl.Rule, boeing: hl.Rule) -> None:
    v = hl.judge(airbus, math.nan, 1.3, 16.0, mass=60000.0)
    assert v.status == "unknown" and v.hard is None and "sink rate could not be measured" in v.text()
    # an exceeded figure is a hard landing whatever is missing
    assert hl.judge(airbus, math.nan, 2.7, 16.0, mass=60000.0).status == "hard"
    assert hl.judge(boeing, 1.0, math.nan, 16.0, roll_deg=0.0).status == "unknown"


def test_bad_sections_are_refused_naming_file_and_key(tmp_path: Path) -> None:
    boeing = 'style = "boeing"\nname = "x"\nsource = "y"\n'
    severe_below = AIRBUS.replace("load_factor_severe = 2.86", "load_factor_severe = 2.5").split("[hard_landing]")[1]
    bad = {
        'style = "fokker"': "style = 'fokker'",
        severe_below: "load_factor_severe must be above",
        boeing + "rates = [16.0, 8.0]\nroll = [0.0]\nload_factor_table = [[2.2], [2.1]]": "rates",
        boeing + "rates = [8.0]\nroll = [0.0, 6.0]\nload_factor_table = [[2.1]]": "load_factor_table",
    }
    for k, (section, needle) in enumerate(bad.items()):
        folder = tmp_path / str(k)
        folder.mkdir()
        path = airframe_with(folder, "[hard_landing]\n" + section)
        with pytest.raises(AirframeError) as err:
            manual_of(load_airframe(path))
        assert str(path) in str(err.value) and needle.replace("'", '"') in str(err.value).replace("'", '"'), err.value
