"""Issue 26, acceptance 5: an airline's flight-data export with dropouts, frozen runs and an inverted WOW.

The clean export: one JSBSim 737 landing at 2 m/s (``gearmon simulate --noise --csv``) resampled here to a
16 Hz recorder's table in an airline's names and units (NZ [g], PITCH_RATE/ROLL_RATE [deg/s], ALT [ft],
VS [ft/min], ROLL [deg], WOW 1 on the ground). The damaged export: 3 % of NZ samples replaced by the
recorder's dropout word -3.375 g, two frozen runs of 24 NZ samples (the sensor holding its value), and
the WOW discrete inverted (0 on the ground). Its map declares ``ground=WOW:inverted``.

The check: the damaged export gives the same landings and figures as the clean export with exactly the
damaged samples blanked (a blank cell is no sample), with one warning per kind of damage; and the
clean export's own landing is the same one (touchdown within one 16 Hz sample, figures within the
difference the removed samples can make).
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gearmon.cli import main
from gearmon.core.units import FT_TO_M, STANDARD_GRAVITY

#: The recorder's rate, the dropout word, the share of dropped samples and the frozen runs. [Hz], [g], [-], [rows]
RATE = 16.0
SENTINEL = -3.375
DROPOUT_SHARE = 0.03
FROZEN = 24
COLUMNS = "time=TIME:s,nz=NZ:g,q=PITCH_RATE:deg/s,p=ROLL_RATE:deg/s,height=ALT:ft,climb=VS:ft/min,roll=ROLL:deg,ground=WOW"


def _resampled(sim_csv: Path) -> dict[str, np.ndarray]:
    with sim_csv.open(newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], np.array([[float(x) for x in r] for r in rows[1:]])
    col = {name: body[:, i] for i, name in enumerate(head)}
    t = col["t_s"]
    grid = np.arange(t[0], t[-1], 1.0 / RATE)

    def at(name: str) -> np.ndarray:
        ok = np.isfinite(col[name])
        return np.interp(grid, t[ok], col[name][ok])

    ok = np.isfinite(col["imu_zacc_mps2"])  # the recorder samples the accelerometer: the nearest 200 Hz sample
    nearest = np.clip(np.searchsorted(t[ok], grid), 0, int(ok.sum()) - 1)
    state = np.isfinite(col["landed_state"])
    held = col["landed_state"][state][np.clip(np.searchsorted(t[state], grid, side="right") - 1, 0, None)]
    return {
        "TIME": grid,
        "NZ": -col["imu_zacc_mps2"][ok][nearest] / STANDARD_GRAVITY,
        "PITCH_RATE": np.degrees(at("imu_ygyro_radps")),
        "ROLL_RATE": np.degrees(at("imu_xgyro_radps")),
        "ALT": at("pos_relative_alt_m") / FT_TO_M,
        "VS": at("hud_climb_mps") / FT_TO_M * 60.0,
        "ROLL": np.degrees(at("att_roll_rad")),
        "WOW": (held == 1).astype(float),  # MAV_LANDED_STATE_ON_GROUND
    }


def _write(path: Path, table: dict[str, np.ndarray]) -> None:
    names = list(table)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for k in range(table["TIME"].size):
            w.writerow(["" if not np.isfinite(table[n][k]) else repr(float(table[n][k])) for n in names])


def _analyze(path: Path, columns: str) -> dict[str, Any]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        # without --aircraft: the landings and their figures (a 737 file would try each strut from the 16 Hz CG IMU,
        # minutes for nothing here); the generic rule's verdict
        assert main(["analyze", str(path), "--columns", columns, "--json"]) == 0
    (doc,) = json.loads(out.getvalue())["logs"]
    return doc


@pytest.fixture(scope="module")
def exports(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    folder = tmp_path_factory.mktemp("airline")
    with contextlib.redirect_stdout(io.StringIO()):
        # with the 737 file's accelerometer noise (0.05 m/s^2): a real accelerometer is never frozen by itself
        assert main(["simulate", "--sink-rate", "2", "--noise", "--seed", "26", "--csv", str(folder / "sim.csv")]) == 0
    clean = _resampled(folder / "sim.csv")
    rng = np.random.default_rng(26)
    n = clean["TIME"].size
    dropped = rng.choice(n, size=round(DROPOUT_SHARE * n), replace=False)
    starts = (n // 5, 3 * n // 5)  # two frozen runs, away from each other
    damaged = {k: v.copy() for k, v in clean.items()}
    blanked = {k: v.copy() for k, v in clean.items()}
    for a in starts:
        damaged["NZ"][a : a + FROZEN] = clean["NZ"][a]  # the sensor holds its value at the run's start
        blanked["NZ"][a + 1 : a + FROZEN] = np.nan
    damaged["NZ"][dropped] = SENTINEL
    blanked["NZ"][dropped] = np.nan
    damaged["WOW"] = 1.0 - clean["WOW"]
    for name, table in (("clean", clean), ("damaged", damaged), ("blanked", blanked)):
        _write(folder / f"{name}.csv", table)
    inverted = COLUMNS.replace("ground=WOW", "ground=WOW:inverted")
    return {
        "folder": folder,
        "clean": _analyze(folder / "clean.csv", COLUMNS),
        "damaged": _analyze(folder / "damaged.csv", inverted),
        "blanked": _analyze(folder / "blanked.csv", COLUMNS),
        "dropped": dropped.size,
    }


def _figures(doc: dict[str, Any]) -> list[tuple[Any, ...]]:
    return [
        (e["touchdown_time"], e["sink_rate"], e["peak_load_factor"], e["hard_landing_verdict"]["status"]) for e in doc["landings"]
    ]


def test_damaged_export_gives_the_blanked_clean_figures_with_warnings(exports: dict[str, Any]) -> None:
    damaged, blanked, clean = exports["damaged"], exports["blanked"], exports["clean"]
    assert len(clean["landings"]) == 1
    assert _figures(damaged) == _figures(blanked)  # exactly: the same samples left, the same WOW after the flip
    warnings = " | ".join(damaged["warnings"])
    assert f"'NZ': {exports['dropped']} sample(s) at -3.375 g" in warnings, warnings
    assert "'NZ': 2 frozen run(s)" in warnings and f"the longest {FROZEN} rows" in warnings, warnings
    assert not any("dropout" in w or "frozen" in w for w in clean["warnings"])  # nothing removed from the clean export


def test_damaged_export_finds_the_clean_landing(exports: dict[str, Any]) -> None:
    (c,) = exports["clean"]["landings"]
    (d,) = exports["damaged"]["landings"]
    assert abs(d["touchdown_time"] - c["touchdown_time"]) <= 1.0 / RATE + 1e-9
    assert d["sink_rate"] == pytest.approx(c["sink_rate"], abs=0.05)  # from ALT / VS, which no damage touched
    # the peak: the clean one unless a removed sample held it (then the next-highest, below it)
    assert d["peak_load_factor"] <= c["peak_load_factor"] + 1e-12
    assert d["peak_load_factor"] == pytest.approx(c["peak_load_factor"], abs=0.15)
    # judged at the record's 16 Hz, the roll at touchdown read from the ROLL column (the Boeing rule needs it)
    verdict = d["hard_landing_verdict"]
    assert verdict["rate"] == pytest.approx(RATE, rel=0.01) and all(c["rate"] == verdict["rate"] for c in verdict["checks"])
    assert verdict["roll"] is not None and abs(verdict["roll"]) < 5.0  # a wings-level JSBSim landing
    # the rate-aware peak at 16 Hz: an interval above the recorded peak
    assert verdict["peak"]["low"] == d["peak_load_factor"] < verdict["peak"]["high"]


def test_watch_follows_the_export_as_it_is_written(exports: dict[str, Any], capsys: pytest.CaptureFixture[str]) -> None:
    """``gearmon watch --columns``: the file written in two halves; the landing reported once, when its record is in,
    with the figures ``analyze`` gives the whole file."""
    from gearmon.live.follow import follow
    from gearmon.telemetry.columns import parse_columns

    whole = (exports["folder"] / "damaged.csv").read_text(encoding="utf-8").splitlines(keepends=True)
    (c,) = exports["damaged"]["landings"]
    # the first part ends 5 s after the touchdown: less than the 15 s record; the rest comes at the first poll
    cut = next(i for i, line in enumerate(whole[1:], 1) if float(line.split(",")[0]) > c["touchdown_time"] + 5.0)
    growing = exports["folder"] / "growing.csv"
    growing.write_text("".join(whole[:cut]), encoding="utf-8")
    ticks = iter(range(100))

    def sleep(_: float) -> None:
        with growing.open("a", encoding="utf-8") as f:
            f.write("".join(whole[cut:]))
        whole[cut:] = []

    columns = parse_columns(COLUMNS.replace("ground=WOW", "ground=WOW:inverted"))
    events, appended_before = [], []
    for event in follow(growing, columns, None, timeout=3.0, clock=lambda: float(next(ticks)), sleep=sleep):
        events.append(event)
        appended_before.append(not whole[cut:])
    landings = [e for e in events if e.kind == "landing"]
    assert len(landings) == 1 and events[-1].kind == "end"
    assert appended_before[events.index(landings[0])]  # not at the first read: its record was not in yet
    got = landings[0].to_dict()
    assert (got["touchdown_time"], got["sink_rate"], got["peak_load_factor"]) == (
        c["touchdown_time"], c["sink_rate"], c["peak_load_factor"],
    )  # fmt: skip
    # through the command line: one text line with the verdict
    rc = main(["watch", str(growing), "--columns", COLUMNS.replace("ground=WOW", "ground=WOW:inverted"), "--timeout", "0.01"])
    out = capsys.readouterr().out
    assert rc == 0 and out.count("landing at t = ") == 1 and "hard landing:" in out


def test_ingest_reads_exports_through_the_map(exports: dict[str, Any], capsys: pytest.CaptureFixture[str]) -> None:
    """``gearmon ingest --columns``: the damaged export stored as one landing with the figures analyze gives it."""
    db = exports["folder"] / "fleet.db"
    inverted = COLUMNS.replace("ground=WOW", "ground=WOW:inverted")
    assert main(["ingest", str(exports["folder"] / "damaged.csv"), "--tail", "N26CSV", "--aircraft", "uav20",
                 "--columns", inverted, "--db", str(db), "--quiet"]) == 0  # fmt: skip
    capsys.readouterr()
    assert main(["history", "N26CSV", "--db", str(db), "--json"]) == 0
    (stored,) = json.loads(capsys.readouterr().out)["landings"]
    (c,) = exports["damaged"]["landings"]
    assert stored["touchdown_time"] == c["touchdown_time"] and stored["sink_rate"] == c["sink_rate"]
    assert stored["peak_load_factor"] == c["peak_load_factor"]
    # a bad map: one error line, exit 8, nothing stored
    assert main(["ingest", str(exports["folder"] / "damaged.csv"), "--tail", "N26CSV", "--columns", "nz=NZ",
                 "--db", str(db)]) == 8  # fmt: skip
    assert "--columns" in capsys.readouterr().err
