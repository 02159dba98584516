"""Issue 27, acceptance 1, through the CLI: ``gearmon analyze`` of a log that lost its touchdown's frames, and
``gearmon history`` of a smooth wear series, of a series with a step, and with maintenance and removals.

Each check reads its number from a source the command under test did not write: the frames kept, read by
pymavlink; the store's rows read with plain sqlite3; the series' simulated truth (``simulate --json``).
"""

from __future__ import annotations

import contextlib
import datetime as dt
import io
import json
import re
import sqlite3
import struct
from pathlib import Path
from typing import Any

import pytest
from damaged_logs import tlog_units

from gearmon.cli import main

# --------------------------------------------------------------------------------------------
# analyze: a clock gap over the touchdown


#: Frames removed each side of the touchdown (autopilot clock). [s]
LOST = 1.0


def _run(argv: list[str]) -> tuple[int, str, str]:
    """``gearmon ARGV`` in-process (the CLI's entry point): exit code, stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def _frames_without(path: Path, out: Path, start: float, stop: float) -> list[float]:
    """Write ``path`` without the frames whose tlog stamp, on the autopilot clock, is in [start, stop] [s] to ``out``;
    the HIGHRES_IMU (the 737's CG IMU, its load-factor record) times kept, read by pymavlink [s].

    The simulated tlog stamps its frames with the autopilot clock plus one constant (the boot's UTC), checked here
    on every frame carrying ``time_boot_ms``."""
    from pymavlink import mavutil

    data = path.read_bytes()
    parser = mavutil.mavlink.MAVLink(None)
    units, offsets = [], set()
    for unit in tlog_units(path):
        (stamp_us,) = struct.unpack(">Q", data[unit.start : unit.start + 8])
        msg = parser.decode(bytearray(data[unit.start + 8 : unit.end]))
        units.append((unit, stamp_us / 1e6, msg))
        if (clock := getattr(msg, "time_boot_ms", None)) is not None:
            offsets.add(round(stamp_us / 1e6 - clock / 1000.0, 3))  # the stamps' 1 ms resolution
    (offset,) = offsets
    kept = [(u, m) for u, s, m in units if not start <= s - offset <= stop]
    out.write_bytes(b"".join(data[u.start : u.end] for u, _ in kept))
    return [m.time_usec / 1e6 for _, m in kept if m.get_type() == "HIGHRES_IMU"]


@pytest.fixture(scope="module")
def gapped(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The 737 landing at 2 m/s (``gearmon simulate --tlog``), analysed whole, and a copy without the frames of the
    2 s around its touchdown: the whole analysis, the copy's path and the CG IMU times it kept. [s]"""
    folder = tmp_path_factory.mktemp("gap")
    log = folder / "b737.tlog"
    assert _run(["simulate", "--sink-rate", "2", "--aircraft", "737", "--tlog", str(log), "--json"])[0] == 0
    code, out, err = _run(["analyze", str(log), "--aircraft", "737", "--json"])
    assert code == 0, err
    (whole,) = json.loads(out)["logs"][0]["landings"]
    td = whole["touchdown_time"]
    cut = folder / "b737-gap.tlog"
    imu = _frames_without(log, cut, td - LOST, td + LOST)
    return {"whole": whole, "log": cut, "imu": imu}


def test_analyze_of_a_log_without_its_touchdown_frames_cannot_judge_it(gapped: dict[str, Any]) -> None:
    """Issue 27 ("Live"): ``analyze`` of the frames the watch lost warned of clock gaps but said "hard landing: no".
    The whole log's verdict is YES (so a touchdown found at another moment reads "no"); the copy's every landing,
    in JSON and text: "cannot be judged", naming the gap (its length and start from the CG IMU times kept, read
    by pymavlink) and the touchdown it was found at; never "no"."""
    whole, td = gapped["whole"], gapped["whole"]["touchdown_time"]
    assert whole["hard_landing"] is True and whole["hard_landing_verdict"]["status"] == "hard"
    imu = gapped["imu"]
    # the gap over the touchdown, from the samples either side of the frames removed
    before, after = max(t for t in imu if t < td - LOST), min(t for t in imu if t > td + LOST)
    length = after - before
    assert 2 * LOST <= length <= 2 * LOST + 0.011  # at most one 5 ms interval (200 Hz) each side, plus 1 ms stamps

    code, out, err = _run(["analyze", str(gapped["log"]), "--aircraft", "737", "--json"])
    assert code == 0, err
    landings = json.loads(out)["logs"][0]["landings"]
    assert landings, "the landing is still found (at another moment)"
    for landing in landings:
        verdict = landing["hard_landing_verdict"]
        assert landing["hard_landing"] is None and verdict["status"] == "unknown" and verdict["hard"] is None, verdict
        found = re.search(r"a gap of ([0-9.]+) s at t = ([0-9.]+) s, over the touchdown at ([0-9.]+) s", verdict["reason"])
        assert found, verdict["reason"]
        # the reason's figures carry 2 decimals: within half a unit of the last (0.005 s, plus float rounding)
        assert abs(float(found[1]) - length) <= 0.0051 and abs(float(found[2]) - before) <= 0.0051, verdict["reason"]
        assert abs(float(found[3]) - landing["touchdown_time"]) <= 0.0051
    code, text, err = _run(["analyze", str(gapped["log"]), "--aircraft", "737"])
    assert code == 0, err
    verdicts = [line for line in text.splitlines() if "hard landing:" in line]
    assert len(verdicts) == len(landings)
    for line, landing in zip(verdicts, landings, strict=True):
        assert "hard landing: cannot be judged (Boeing 737 AMM 05-51-01)" in line, line
        assert landing["hard_landing_verdict"]["reason"] in line
    assert "hard landing: no" not in text and "hard landing: YES" not in text, text
