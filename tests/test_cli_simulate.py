"""`gearmon simulate`, `gearmon aircraft` and `gearmon calibrate --aircraft`, run in-process."""

from __future__ import annotations

import json
import re

import pytest

from gearmon.cli import main
from gearmon.sim.airframe import shipped_root


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_simulate_default_airframe_json(capsys):
    """`gearmon simulate --sink-rate 2` needs no other argument; the JSON holds the documented keys."""
    code, out, err = run(capsys, "simulate", "--sink-rate", "2", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["aircraft"] == "737"
    assert abs(doc["sink_rate"] - 2.0) <= 0.1
    for key in ("peak_load_factor", "hard_landing", "struts", "thresholds", "mass"):
        assert key in doc
    names = [s["name"] for s in doc["struts"]]
    assert names == ["nose", "left_main", "right_main"]
    for s in doc["struts"]:
        for key in (
            "contact_sink_rate",
            "damping_index",
            "zeta2",
            "zeta2_true",
            "health",
            "health_true",
            "verdict",
            "sprung_mass",
        ):
            assert s[key] is not None, key


def test_simulate_table_and_files(capsys, tmp_path):
    tlog, csv = tmp_path / "f.tlog", tmp_path / "f.csv"
    code, out, err = run(
        capsys,
        "simulate",
        "--sink-rate",
        "1.5",
        "--health",
        "left_main=0.6",
        "--noise",
        "--seed",
        "3",
        "--tlog",
        str(tlog),
        "--csv",
        str(csv),
    )
    assert code == 0, err
    for needle in ("nose", "left_main", "right_main", "sink rate at touchdown", "peak load factor", "hard landing:", "SERVICE"):
        assert needle in out
    assert tlog.stat().st_size > 10_000 and csv.read_text().startswith("t_s,")


def test_health_must_name_a_strut(capsys):
    code, _, err = run(capsys, "simulate", "--sink-rate", "2", "--health", "tail=0.5")
    assert code == 2 and "no strut 'tail'" in err and "Traceback" not in err


@pytest.mark.parametrize("value", ["0", "-1", "abc"])
def test_bad_sink_rate(capsys, value):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--sink-rate", value])
    assert exc.value.code == 2
    assert "--sink-rate" in capsys.readouterr().err


def test_unknown_aircraft_lists_the_known(capsys):
    code, _, err = run(capsys, "simulate", "--sink-rate", "2", "--aircraft", "a380")
    assert code == 6
    assert (
        "unknown aircraft 'a380'" in err
        and "737, pa28, template_ga, template_uav, uav20" in err
        and len(err.strip().splitlines()) == 1
    )


def test_bad_airframe_file_names_file_key_and_range(capsys, tmp_path):
    folder = tmp_path / "broken"
    folder.mkdir()
    text = (shipped_root() / "737" / "gearmon.toml").read_text().replace("travel = 0.40", "travel = 9.0", 1)
    (folder / "gearmon.toml").write_text(text)
    code, _, err = run(capsys, "simulate", "--sink-rate", "2", "--aircraft", str(folder))
    assert code == 6
    assert str(folder / "gearmon.toml") in err and "travel = 9.0 is out of range (allowed 0.005 to 2)" in err


def test_gear_that_cannot_absorb_the_landing(capsys, tmp_path):
    """A travel far shorter than the stroke: the landing is hard (bottomed out) and every strut needs
    inspection; the command still reports the landing (exit 0) and says so in its table."""
    folder = tmp_path / "short_travel"
    folder.mkdir()
    text = re.sub(r"^travel = [\d.]+", "travel = 0.05", (shipped_root() / "737" / "gearmon.toml").read_text(), flags=re.M)
    (folder / "gearmon.toml").write_text(text)
    code, out, err = run(capsys, "simulate", "--sink-rate", "3", "--aircraft", str(folder), "--json")
    assert code == 0 and "Traceback" not in err
    doc = json.loads(out)
    assert doc["hard_landing"]
    for s in doc["struts"]:
        if s["max_stroke"] > 0.05:  # the oleo model's own stroke against the 0.05 m travel
            assert s["bottomed_true"] and s["verdict"] == "INSPECT", (s["name"], s["max_stroke"], s["verdict"])
            assert any(r.startswith(f"{s['name']} bottomed out") for r in doc["hard_landing_reasons"])
    code, out, _ = run(capsys, "simulate", "--sink-rate", "3", "--aircraft", str(folder))
    assert code == 0 and "INSPECT" in out and "bottomed out" in out


def test_aircraft_list_and_show(capsys):
    code, out, _ = run(capsys, "aircraft", "list")
    assert code == 0 and [line.split()[0] for line in out.splitlines()] == ["737", "pa28", "template_ga", "template_uav", "uav20"]
    code, out, _ = run(capsys, "aircraft", "show", "uav20")
    assert code == 0 and "left_main" in out and "f_c 2.50 Hz" in out
    code, out, _ = run(capsys, "aircraft", "show", "pa28", "--json")
    assert code == 0 and json.loads(out)["jsbsim_model"] == "pa28"


def test_calibrate_aircraft_is_cached_and_plotted(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("GEARMON_CACHE", str(tmp_path / "cache"))
    plot = tmp_path / "cal.png"
    code, first, _ = run(capsys, "calibrate", "--aircraft", "737", "--plot", str(plot))
    assert code == 0 and plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    cached = sorted(p.name for p in (tmp_path / "cache").glob("*.npz"))
    assert len(cached) == 2  # nose, and one for both identical mains
    code, second, _ = run(capsys, "calibrate", "--aircraft", "737")
    assert code == 0 and second == first
    assert sorted(p.name for p in (tmp_path / "cache").glob("*.npz")) == cached
    assert "nose:" in first and "left_main:" in first and "invertible for Id in" in first


def test_help_says_sink_rate_is_in_m_per_s(capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    out = capsys.readouterr().out
    assert "--sink-rate" in out and "[m/s]" in out and "[kg]" in out


def test_an_unusable_cache_costs_time_not_results(capsys, tmp_path, monkeypatch):
    """A cache path that cannot be created (under a regular file) is skipped, the command still works."""
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("GEARMON_CACHE", str(blocker / "cache"))
    code, out, err = run(capsys, "calibrate", "--aircraft", "uav20")
    assert code == 0 and "nose:" in out, err
    assert blocker.read_text() == "not a folder"
