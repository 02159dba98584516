"""The data-quality gates (``gearmon.pipeline.gates``): their measures against records built here with known faults;
on a simulated uav20 landing (default noise) that passes them, the same landing with a gear record or
the CG IMU clipped at 60 % (named in the text and JSON, the strut not assessed, nothing in its track)
and with each inconsistency between the fuselage and the gear record; and a clipped paper zeta2 marked
in analyze's text (issue 13). The thresholds' study is ``scripts/study_gates.py`` (docs/analyze.md)."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gearmon.pipeline import gates


def test_backward_steps_finds_each_step_back() -> None:
    t = np.concatenate([np.arange(0.0, 10.0, 0.1), np.arange(3.0, 5.0, 0.1), np.arange(20.0, 21.0, 0.1)])
    steps = gates.backward_steps(t)
    # one step back, from the first run's last sample (9.9) to the second run's first (3.0); the step
    # forward to 20 s is a gap, not a step back
    assert len(steps) == 1
    index, before, after = steps[0]
    assert index == 100 and before == pytest.approx(9.9, abs=1e-12) and after == pytest.approx(3.0, abs=1e-12)
    # jitter below the tolerance is not a step
    assert gates.backward_steps(np.array([0.0, 0.1, 0.0995, 0.2])) == []


def test_longest_gap() -> None:
    t = np.concatenate([np.arange(0.0, 5.0, 0.01), np.arange(5.5, 8.0, 0.01)])
    gap, at = gates.longest_gap(t, 4.0, 6.0)
    assert gap == pytest.approx(5.5 - 4.99, abs=1e-9) and at == pytest.approx(4.99, abs=1e-9)
    # outside the window the gap does not count
    gap, _ = gates.longest_gap(t, 6.0, 7.0)
    assert gap == pytest.approx(0.01, abs=1e-9)


@pytest.mark.parametrize("sigma", [0.05, 5.0])
def test_noise_level_reads_white_noise_under_a_landing(sigma: float) -> None:
    """White noise of 1-sigma ``sigma`` on a decaying 1 Hz strut oscillation (3 m/s^2) and a 0.1 s impact of
    100 m/s^2, 500 Hz, 17 s: the estimate within 5 % of sigma. The median of 8,500 differences has a
    relative spread of about 1.3 %; the oscillation changes by at most 2 pi x 1 Hz x 3 m/s^2 / 500 Hz =
    0.038 m/s^2 between samples (decaying by exp(-0.3 t)) and the impact's edges are two samples, which
    the median ignores."""
    fs = 500.0
    t = np.arange(0.0, 17.0, 1.0 / fs)
    motion = 3.0 * np.exp(-0.3 * t) * np.sin(2 * math.pi * 1.0 * t) + 100.0 * ((t > 2.0) & (t < 2.1))
    x = motion + np.random.default_rng(3).normal(0.0, sigma, t.size)
    assert gates.noise_level(t, x, 0.0, 17.0) == pytest.approx(sigma, rel=0.05)
    assert math.isnan(gates.noise_level(t[:5], x[:5], 0.0, 17.0))  # too few samples


# ============================================================================================
# saturation: the flat top of a clipped record against a peak a coarse quantum makes flat


def test_flat_top_reads_a_clip_and_passes_a_quantised_smooth_peak() -> None:
    """One period of a 1 Hz sine of 5 m/s^2 about 1 g at rest (a fuselage's rebound), 200 Hz, quantised
    to 1 mG (SCALED_IMU's int16 field): its top is flat over three samples (the sine moves by
    5 (2 pi)^2 (5 ms)^2 / 2 = 2.5 mG, a quarter of a quantum, one sample off its peak) but left by a
    step of a quantum or two; clipped at 60 % of its deviation from rest, the run at the clip is exactly
    the samples at or above the clip, counted here, and is entered along the slope."""
    fs, quantum, g = 200.0, 9.80665e-3, 9.80665
    t = np.arange(0.0, 3.0, 1.0 / fs)
    x = g + 5.0 * np.sin(2 * math.pi * 1.0 * (t - 0.5)) * ((t >= 0.5) & (t < 1.5))
    q = np.round(x / quantum) * quantum
    smooth = gates.flat_top(t, q, 0.0, 3.0)
    assert smooth.length >= 3  # flat at the quantum: the case a run length alone would misread
    assert smooth.drop <= 2.0 < gates.SATURATION_DROP and not gates.clipped(smooth)
    clip = g + 0.6 * float(q.max() - g)
    top = gates.flat_top(t, np.minimum(q, clip), 0.0, 3.0)
    assert top.value == clip and top.length == int(np.count_nonzero(q >= clip))
    assert top.time == pytest.approx(float(t[np.flatnonzero(q >= clip)[0]]), abs=1e-12)
    assert gates.clipped(top)
    # noise on the smooth peak: no exact repeat of the extreme
    noisy = q + np.round(np.random.default_rng(1).normal(0.0, 0.05, t.size) / quantum) * quantum
    assert not gates.clipped(gates.flat_top(t, noisy, 0.0, 3.0))
    dead = gates.flat_top(t, np.full(t.size, g), 0.0, 3.0)
    assert dead.constant and dead.length == t.size


# ============================================================================================
# the gates on a simulated landing (uav20, default noise) and on its records made unfit

AIRFRAME = "uav20"
SINK_RATE = 2.0
#: The consistency figures of valid landings (scripts/study_gates.py over every shipped airframe, sink rates
#: 1-3 m/s, health 1.0/0.5/0.05, default noise and none): velocity ratio 0.876-1.047. [-]
VALID_RATIO = (0.87, 1.05)


def _run(argv: list[str]) -> tuple[int, str]:
    import contextlib
    import io

    from gearmon.cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        rc = main(argv)
    return rc, out.getvalue()


@pytest.fixture(scope="module")
def simulated(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """One landing simulated to a CSV table and analysed; another landing (1 m/s) for a record from another landing."""
    import json

    from gearmon.pipeline.analyze import analyze_data
    from gearmon.sim.airframe import load_airframe
    from gearmon.telemetry.readers import read_log

    folder = tmp_path_factory.mktemp("gates")
    docs = {}
    for name, sink in (("landing", SINK_RATE), ("other", 1.0)):
        path = folder / f"{name}.csv"
        rc, out = _run(
            ["simulate", "--aircraft", AIRFRAME, "--sink-rate", str(sink), "--noise", "--seed", "7", "--csv", str(path), "--json"]
        )
        assert rc == 0
        docs[name] = {"path": path, "sim": json.loads(out), "log": read_log(path)}
    frame = load_airframe(AIRFRAME)
    docs["frame"] = frame
    docs["analysis"] = analyze_data(docs["landing"]["log"], frame)
    return docs


def _with_field(log: Any, name: str, key: str, values: np.ndarray) -> Any:
    """A copy of ``log`` whose stream ``name`` holds ``values`` in field ``key``."""
    import dataclasses

    stream = log.streams[name]
    streams = dict(log.streams)
    streams[name] = dataclasses.replace(stream, fields={**stream.fields, key: np.asarray(values, dtype=float)})
    return dataclasses.replace(log, streams=streams)


def _fault(simulated: dict[str, Any], log: Any, strut: str) -> str | None:
    """The gates' verdict on one strut of the simulated landing with its records replaced by ``log``'s."""
    frame, landing = simulated["frame"], simulated["analysis"].landings[0]
    result = next(s for s in landing.struts if s.assessment.name == strut)
    return gates.strut_fault(gates._Sources(log, frame, landing.touchdown), frame.strut(strut), result, math.inf)


def test_a_valid_landing_passes_every_gate(simulated: dict[str, Any]) -> None:
    from gearmon.pipeline.analyze import cg_imu
    from gearmon.telemetry.records import StreamSpec

    (landing,) = simulated["analysis"].landings
    assert not [n for n in landing.notes if n.startswith("data quality")]
    assert all(s.assessment.assessable for s in landing.struts)
    frame, log = simulated["frame"], simulated["landing"]["log"]
    sources = gates._Sources(log, frame, landing.touchdown)
    truth = {s["name"]: s for s in simulated["landing"]["sim"]["struts"]}
    imu = cg_imu(log, 0, frame)
    for s in landing.struts:
        strut = frame.strut(s.assessment.name)
        gear = sources.stream(StreamSpec.parse(strut.gear_stream, strut.gear_rate or 1.0))
        _, t_f, _, above = gates._fuselage(sources, strut)
        c = gates.strut_consistency(gear, t_f, above, float(frame.quarter_car(strut).fc), s.contact_time, math.inf)
        assert c is not None
        # both records' velocity change is the strut's contact sink rate as simulated (JSBSim's, not an
        # estimate): to 5 %. The level before the contact comes from the 0.25 s the simulated streams hold
        # before it (50 samples of 0.08 m/s^2 noise: 0.011 m/s^2), integrated over up to 3/fc = 1.2 s: 0.013 m/s,
        # under 1 % of 2 m/s; the rest is the part of the strut's oscillation two periods do not average out
        v0 = truth[s.assessment.name]["contact_sink_rate"]
        assert c.gear_dv == pytest.approx(v0, rel=0.05) and c.fuselage_dv == pytest.approx(v0, rel=0.05), (c, v0)
        assert VALID_RATIO[0] <= c.velocity_ratio <= VALID_RATIO[1] and c.lag > gates.LAG_MIN
    assert imu is not None and not gates.clipped(gates.flat_top(imu.t, imu.f_up, 0.0, math.inf))


#: The CSV column of the left main's gear accelerometer (``docs/readers.md``; body z down: a landing's
#: impact is negative) and its stream as read.
LEFT_GEAR_COLUMN, LEFT_GEAR_STREAM = "gear_SCALED_IMU2_mps2", "gear:SCALED_IMU2"


def _edit_csv(source: Path, target: Path, column: str, edit: Any) -> np.ndarray:
    """``source`` with one column's samples replaced by ``edit(samples)`` (the rows of other streams, ``nan``
    there, kept); returns the old samples."""
    lines = source.read_text(encoding="utf-8").splitlines()
    col = lines[0].split(",").index(column)
    cells = [line.split(",") for line in lines[1:]]
    have = [k for k, c in enumerate(cells) if c[col] not in ("", "nan")]  # a stream's rows; the others hold nan
    old = np.array([float(cells[k][col]) for k in have])
    new = edit(old)
    for k, v in zip(have, new, strict=True):
        cells[k][col] = repr(float(v))
    target.write_text("\n".join([lines[0], *(",".join(c) for c in cells)]) + "\n", encoding="utf-8")
    return old


def test_a_gear_record_clipped_at_60_percent_is_named_refused_and_kept_out_of_the_tracks(
    simulated: dict[str, Any], tmp_path: Path
) -> None:
    import json

    clipped_csv = tmp_path / "clipped.csv"
    # the gear accelerometer (up = -column) clipped at 60 % of its peak
    old = _edit_csv(simulated["landing"]["path"], clipped_csv, LEFT_GEAR_COLUMN, lambda v: np.maximum(v, 0.6 * v.min()))
    clip = 0.6 * float(old.min())
    rc, text = _run(["analyze", str(clipped_csv), "--aircraft", AIRFRAME])
    assert rc == 0
    # the run at the clip: every sample the edit clipped (counted here; all lie within the impact)
    above = int(np.count_nonzero(old <= clip))
    match = re.search(r"data quality: left_main: saturated: (\S+) sits at ([-0-9.]+) m/s\^2 for (\d+) consecutive", text)
    assert match, text
    assert match.group(1) == "SCALED_IMU2.zacc" and float(match.group(2)) == pytest.approx(-clip, rel=1e-3)
    assert int(match.group(3)) == above
    rc, out = _run(["analyze", str(clipped_csv), "--aircraft", AIRFRAME, "--json"])
    (landing,) = json.loads(out)["logs"][0]["landings"]
    assert any(n.startswith("data quality: left_main: saturated") for n in landing["notes"])
    struts = {s["name"]: s for s in landing["struts"]}
    assert not struts["left_main"]["assessable"] and struts["left_main"]["reason"].startswith("data quality: saturated")
    assert struts["nose"]["assessable"] and struts["right_main"]["assessable"]  # their records are whole
    # nothing from it goes into a track: the left main has no assessed landing, the others one each
    db = tmp_path / "fleet.db"
    rc, _ = _run(["ingest", str(clipped_csv), "--tail", "G1", "--aircraft", AIRFRAME, "--db", str(db)])
    assert rc == 0
    rc, out = _run(["status", "G1", "--json", "--db", str(db)])
    assessed = {s["strut"]: s["assessed"] for s in json.loads(out)["struts"]}
    assert assessed == {"nose": 1, "left_main": 0, "right_main": 1}


def test_a_cg_imu_clipped_refuses_every_strut(simulated: dict[str, Any]) -> None:
    """The CG IMU gives the fuselage above every strut (rigid-body transfer): clipped at 60 % of its
    deviation from its median, no strut passes."""
    log = simulated["landing"]["log"]
    z = np.asarray(log.streams["IMU"].fields["zacc"], dtype=float)
    level = float(np.median(z))
    dev = z - level
    limit = 0.6 * float(np.max(np.abs(dev)))
    variant = _with_field(log, "IMU", "zacc", level + np.clip(dev, -limit, limit))
    for strut in ("nose", "left_main", "right_main"):
        reason = _fault(simulated, variant, strut)
        assert reason is not None and reason.startswith("saturated: the CG IMU (IMU)"), reason


G = 9.80665  # [m/s^2]


@pytest.mark.parametrize(
    ("fault", "expected"),
    [
        # (what is done to the left main's records, the reason's start and the velocity ratio it must show:
        # the valid ratio VALID_RATIO times the fault's factor, worked out here)
        ("sign", ("velocity", -VALID_RATIO[1], -VALID_RATIO[0])),
        ("in g", ("velocity", VALID_RATIO[0] * G, VALID_RATIO[1] * G)),
        ("times g", ("velocity", VALID_RATIO[0] / G, VALID_RATIO[1] / G)),
        ("dead", ("dead channel", None, None)),
        ("swapped", ("lag", None, None)),
        ("another landing", ("velocity", None, None)),
    ],
)
def test_each_inconsistency_is_caught(simulated: dict[str, Any], fault: str, expected: tuple[str, Any, Any]) -> None:
    from gearmon.core.kinematics import vertical_at_point
    from gearmon.pipeline.analyze import cg_imu

    log, frame = simulated["landing"]["log"], simulated["frame"]
    gear = log.streams[LEFT_GEAR_STREAM]
    acc = np.asarray(gear.fields["acc"], dtype=float)  # as read: body z down (-g at rest), as the CG IMU's zacc
    if fault == "sign":
        variant = _with_field(log, LEFT_GEAR_STREAM, "acc", -acc)
    elif fault == "in g":
        variant = _with_field(log, LEFT_GEAR_STREAM, "acc", acc / G)
    elif fault == "times g":
        variant = _with_field(log, LEFT_GEAR_STREAM, "acc", acc * G)
    elif fault == "dead":
        variant = _with_field(log, LEFT_GEAR_STREAM, "acc", np.full(acc.size, G))
    elif fault == "swapped":
        # the gear stream carries the fuselage above the strut, the CG IMU the gear record
        imu = cg_imu(log, 0, frame)
        above = vertical_at_point(imu.t, imu.f_up, imu.p, imu.q, frame.strut("left_main").position)
        variant = _with_field(log, LEFT_GEAR_STREAM, "acc", -np.interp(gear.t, imu.t, above))
        variant = _with_field(variant, "IMU", "zacc", np.interp(log.streams["IMU"].t, gear.t, acc))
    else:
        other = simulated["other"]["log"].streams["IMU"]
        variant = log
        for key in ("zacc", "xgyro", "ygyro"):
            variant = _with_field(variant, "IMU", key, np.interp(log.streams["IMU"].t, other.t, other.fields[key]))
    reason = _fault(simulated, variant, "left_main")
    kind, lo, hi = expected
    assert reason is not None, fault
    if kind == "velocity":
        match = re.search(r"its velocity change over the impact is ([-0-9.]+) times the gear's", reason)
        assert match, reason
        if lo is not None:
            assert lo <= float(match.group(1)) <= hi, reason
    elif kind == "lag":
        assert "half its velocity change" in reason and "before the gear" in reason and "swapped" in reason, reason
    else:
        assert reason.startswith("dead channel: SCALED_IMU2"), reason


# ============================================================================================
# issue 13: out-of-range values shown as such in the text output, not only in the JSON


def test_a_clipped_paper_zeta2_is_marked_in_the_text(tmp_path: Path) -> None:
    """uav20's dampers at twice their nominal coefficient: their ``Id`` lies beyond the top of the paper's
    linear calibration, whose reading is then clipped to the range's end (``paper_in_range`` false). The
    JSON's clipped value is checked against the calibration computed here (its valid zeta2 range, to
    1e-9), then the text must show it marked ``*`` with a line naming the strut and its ``Id``."""
    import json

    from gearmon.cli.format import analyze_text
    from gearmon.core.assess import linear_calibration
    from gearmon.sim.airframe import load_airframe

    path = tmp_path / "stiff.csv"
    rc, _ = _run(
        [
            "simulate",
            "--aircraft",
            AIRFRAME,
            "--sink-rate",
            "2",
            "--health",
            "all=2.0",
            "--noise",
            "--seed",
            "7",
            "--csv",
            str(path),
        ]
    )
    assert rc == 0
    rc, out = _run(["analyze", str(path), "--aircraft", AIRFRAME, "--json"])
    assert rc == 0
    (doc,) = json.loads(out)["logs"]
    (landing,) = doc["landings"]
    text = analyze_text(doc)  # what `gearmon analyze` prints for this JSON entry (one analysis, not two)
    frame = load_airframe(AIRFRAME)
    clipped = [s for s in landing["struts"] if s["paper_in_range"] is False]
    assert clipped, landing["struts"]  # Id beyond the calibration for these dampers (the case under test)
    for s in landing["struts"]:
        row = next(line for line in text.splitlines() if line.strip().startswith(s["name"] + " "))
        cell = f"{s['paper_zeta2']:.3f}*"
        if s["paper_in_range"] is False:
            car = frame.quarter_car(frame.strut(s["name"]))
            cal = linear_calibration(car, duration=15.0, zeta1=frame.calibration_zeta1, sigmas=frame.calibration_sigma)
            ends = cal.valid_grid_range
            assert min(abs(s["paper_zeta2"] - e) for e in ends) <= 1e-9, (s["paper_zeta2"], ends)
            assert cell in row.split(), row
            note = f"* {s['name']}: Id {s['damping_index']:.3f} is out of range of the paper's calibration"
            assert note in text, text
        else:
            assert cell not in row.split() and f"* {s['name']}:" not in text
