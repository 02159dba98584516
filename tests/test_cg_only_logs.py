"""The CG-only identification on slow and real logs (issue 16, acceptance 2 and 4).

Acceptance 2: the 737's CG IMU at 16 Hz, a flight-data export's rate. A copy of the shipped 737
with ``imu_rate = 16`` and no gear streams (so every strut is identified from the CG IMU, as in a
real export) lands at 2 m/s with the default noise, its mains worn to three healths (one JSBSim run,
reused). Each landing is written by ``gearmon simulate --tlog``'s writer and analysed; the same
streams, as read from the tlog, are written as another tool's CSV export (time in ms, normal
acceleration in g up positive, rates in deg/s, height in ft, vertical speed in ft/min, the armed and
air/ground discretes) and analysed through ``gearmon analyze --columns``. The truth is the
simulation's physical zeta2 (``StrutLanding.zeta2_true``: eq. 8 at the oleo model's peak stroke
velocity).

Acceptance 4: the real logs of ``../shared/logs`` (never copied) with the small-UAV template: every
landing found (the counts of the logs' README), every strut either identified or refused with its
reason, and where the log's IMU is slower than the strut needs, the refusal names both rates.
"""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gearmon.cli import main
from gearmon.core import cg_only
from gearmon.pipeline.analyze import cg_imu
from gearmon.sim.airframe import Airframe, load_airframe, shipped_root
from gearmon.telemetry.readers import LogData, read_log

LOGS = Path(__file__).resolve().parents[1].parent / "shared" / "logs"

# ----------------------------------------------------------------------------------------------
# acceptance 2: the 737 at 16 Hz

#: The CG IMU rate of a transport's flight-data export (issue 16, acceptance 2). [Hz]
IMU_RATE = 16.0
#: The simulation's rate: 16 Hz (and the 10, 50, 200 Hz streams) must divide it; 1000 Hz is not
#: a multiple of 16. [Hz]
SIM_RATE = 800.0
SINK_RATE = 2.0  # [m/s]
#: The mains' true healths: worn below the service threshold, near it, healthy. [-]
HEALTHS = (0.2, 0.6, 1.0)
SEED = 1616
MAINS = ("left_main", "right_main")
#: Issue 16, acceptance 2: main-strut zeta2 within 0.08 of the physical truth. [-]
ZETA_LIMIT = 0.08
#: The CSV holds the tlog's decoded values through a unit round trip (g, deg/s, ft, ft/min and back:
#: a few ulp); the fit reads them to within its own rounding (measured 1e-12 relative). [-]
SAME = 1e-9
#: The export's column map, the other tool's names and units.
COLUMNS = """# the column map of an FDM tool's CSV export (docs/readers.md)
[columns]
time = "TIME:ms"
nz = "NZ:g"
q = "PITCH_RATE:deg/s"
p = "ROLL_RATE:deg/s"
height = "ALT:ft"
climb = "VS:ft/min"
armed = "ARM"
ground = "WOW"
"""
G0, FT, DEG = 9.80665, 0.3048, math.pi / 180.0  # [m/s^2 / g], [m/ft], [rad/deg], by definition


def _export_csv(log: LogData, path: Path) -> None:
    """The tlog's streams as another tool's CSV: one row per sample time, blank cells where a stream
    has no sample, each value converted to the tool's unit."""
    rows: dict[float, dict[str, str]] = {}

    def put(stream: str, field: str, column: str, scale: float) -> None:
        s = log.streams[stream]
        for t, v in zip(s.t.tolist(), s.fields[field].tolist(), strict=True):
            rows.setdefault(t, {})[column] = repr(float(v) * scale)

    put("HIGHRES_IMU", "zacc", "NZ", -1.0 / G0)  # body z down [m/s^2] -> up positive [g]
    put("HIGHRES_IMU", "ygyro", "PITCH_RATE", 1.0 / DEG)
    put("HIGHRES_IMU", "xgyro", "ROLL_RATE", 1.0 / DEG)
    put("GLOBAL_POSITION_INT", "relative_alt", "ALT", 1.0 / FT)
    put("VFR_HUD", "climb", "VS", 60.0 / FT)
    hb, ess = log.streams["HEARTBEAT"], log.streams["EXTENDED_SYS_STATE"]
    for t, armed in zip(hb.t.tolist(), hb.fields["armed"].tolist(), strict=True):
        rows.setdefault(t, {})["ARM"] = str(int(armed))
    for t, state in zip(ess.t.tolist(), ess.fields["landed_state"].tolist(), strict=True):
        rows.setdefault(t, {})["WOW"] = str(int(state == 1))  # MAV_LANDED_STATE_ON_GROUND
    names = ["NZ", "PITCH_RATE", "ROLL_RATE", "ALT", "VS", "ARM", "WOW"]
    with path.open("w", newline="") as handle:
        out = csv.writer(handle)
        out.writerow(["TIME", *names])
        for t in sorted(rows):
            out.writerow([repr(t * 1000.0)] + [rows[t].get(n, "") for n in names])


def _run(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> tuple[int, dict[str, Any]]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, json.loads(out) if out.strip() else {}


@pytest.fixture(scope="module")
def slow_737(tmp_path_factory: pytest.TempPathFactory) -> tuple[Airframe, Path]:
    """The shipped 737 with its CG IMU at 16 Hz and no gear streams (a transport's export)."""
    folder = tmp_path_factory.mktemp("b737_16hz")
    text = (shipped_root() / "737" / "gearmon.toml").read_text()
    text, n = re.subn(r"^imu_rate = 200\.0", f"imu_rate = {IMU_RATE}", text, flags=re.M)
    assert n == 1
    text, n = re.subn(r"^gear_(stream|rate) = .*$", "", text, flags=re.M)
    assert n == 6
    (folder / "gearmon.toml").write_text(text)
    return load_airframe(folder), folder


@pytest.fixture(scope="module")
def landings_16hz(
    slow_737: tuple[Airframe, Path], tmp_path_factory: pytest.TempPathFactory
) -> list[tuple[float, Any, dict[str, Any], dict[str, Any], Path]]:
    """Per health: the simulated landing, the tlog's analysis and the CSV export's (JSON views), the export."""
    from gearmon.pipeline.analyze import analyze_log
    from gearmon.sim.landing import simulate_landing
    from gearmon.sim.synthetic import flight_record
    from gearmon.telemetry.columns import parse_columns
    from gearmon.telemetry.writer import write_tlog

    frame, _ = slow_737
    tmp = tmp_path_factory.mktemp("slow_737_logs")
    (tmp / "columns.toml").write_text(COLUMNS)
    columns = parse_columns(str(tmp / "columns.toml"))
    out = []
    run = None
    for k, h in enumerate(HEALTHS):
        landing = simulate_landing(
            frame,
            sink_rate=SINK_RATE,
            health=dict.fromkeys(MAINS, h),
            noise=frame.noise_rms,
            seed=SEED + k,
            rate=SIM_RATE,
            run=run,
        )
        run = landing.run
        tlog = tmp / f"h{h:g}.tlog"
        write_tlog(tlog, flight_record(landing))
        export = tmp / f"h{h:g}.csv"
        _export_csv(read_log(tlog), export)
        doc_t = json.loads(json.dumps(analyze_log(tlog, frame).to_dict()))
        doc_c = json.loads(json.dumps(analyze_log(export, frame, columns=columns).to_dict()))
        out.append((h, landing, doc_t, doc_c, export))
    return out


def test_737_mains_at_16_hz_within_0_08_of_the_truth(landings_16hz):
    """Acceptance 2: the mains (f_c 1.0 Hz, 8 f_c = 8 Hz < 16 Hz) identified within 0.08 of the true
    zeta2; the nose (f_c 2.1 Hz) refused with the rate it needs (8 x 2.1 = 16.8 Hz)."""
    print(f"\n737, CG IMU at {IMU_RATE:g} Hz, {SINK_RATE:g} m/s, default noise: zeta2 from the tlog / truth")
    for h, landing, doc, _, _ in landings_16hz:
        (analysed,) = doc["landings"]
        got = {s["name"]: s for s in analysed["struts"]}
        for s in landing.struts:
            a = got[s.name]
            if s.name in MAINS:
                assert a["assessable"], (h, s.name, a["reason"])
                assert a["method"] == "cg_only" and a["rate"] == pytest.approx(IMU_RATE, rel=1e-9)
                print(
                    f"  health {h:4.2f} {s.name:<10} zeta2 {a['zeta2']:.3f} +- {a['zeta2_sigma']:.3f}  true {s.zeta2_true:.3f}"
                    f"  health {a['health']:.3f} +- {a['health_sigma']:.3f}  true {s.health:.2f}  {a['verdict']}"
                )
                assert abs(a["zeta2"] - s.zeta2_true) < ZETA_LIMIT, (h, s.name, a["zeta2"], s.zeta2_true)
            else:
                fc = float(landing.airframe.quarter_car(s.definition).fc)
                assert not a["assessable"]
                print(f"  health {h:4.2f} {s.name:<10} {a['reason'][:45]}")
                assert a["reason"].startswith(f"not assessable at {IMU_RATE:.0f} Hz, needs {cg_only.RATE_FACTOR * fc:.0f} Hz")


def test_the_csv_export_reads_the_same_numbers_as_the_tlog(landings_16hz):
    """Acceptance 2: the CSV through the column map gives the tlog's numbers (to ``SAME``)."""
    for h, _, tlog, export, _ in landings_16hz:
        assert export["format"] == "csv" and tlog["format"] == "tlog"
        (a,), (b,) = tlog["landings"], export["landings"]
        for key in ("touchdown_time", "sink_rate", "peak_load_factor"):
            assert b[key] == pytest.approx(a[key], rel=SAME), (h, key)
        for sa, sb in zip(a["struts"], b["struts"], strict=True):
            assert (sb["name"], sb["assessable"], sb["verdict"], sb["reason"]) == (
                sa["name"],
                sa["assessable"],
                sa["verdict"],
                sa["reason"],
            )
            for key in ("zeta2", "zeta2_sigma", "health", "health_sigma", "stiffness_ratio", "contact_time"):
                if sa[key] is None:
                    assert sb[key] is None, (h, sa["name"], key)
                else:
                    assert sb[key] == pytest.approx(sa[key], rel=SAME), (h, sa["name"], key)


def test_the_cli_reads_the_export_through_a_map_file(landings_16hz, slow_737, tmp_path, capsys):
    """``gearmon analyze --columns FILE``: the library's numbers for the first landing, exit 0."""
    _, folder = slow_737
    _h, _, _, export_doc, export = landings_16hz[0]
    (tmp_path / "columns.toml").write_text(COLUMNS)
    code, doc = _run(capsys, "analyze", export, "--aircraft", folder, "--columns", tmp_path / "columns.toml", "--json", "--quiet")
    assert code == 0
    (log,) = doc["logs"]
    for a, b in zip(export_doc["landings"][0]["struts"], log["landings"][0]["struts"], strict=True):
        assert (a["name"], a["assessable"], a["zeta2"], a["health"]) == (b["name"], b["assessable"], b["zeta2"], b["health"])


# ----------------------------------------------------------------------------------------------
# acceptance 4: the real logs with the small-UAV template

#: Landings per log, from ``../shared/logs/README.md`` ("what is known about it").
README_LANDINGS = {
    "joeydouglas_2014-10-18_20-04-24.bin": 1,
    "joeydouglas_2014-10-18_21-12-23.bin": 0,
    "beastayyg_sample.bin": 2,
    "discuss_log_0039_mechanical_failure.bin": 1,
    "dronekit_flight_replay_flight.tlog": 5,
    "uavlogviewer_vtol.tlog": 1,
    "pyulog_sample_px4_events.ulg": 1,
    "methodic_backend_log_80k.bin": 0,
}


@pytest.mark.skipif(not LOGS.is_dir(), reason=f"the real flight logs are not at {LOGS} (../shared/logs)")
def test_real_logs_with_the_uav_template(capsys):
    """Acceptance 4: every landing of the real logs, every strut identified or refused with its reason;
    below 8 f_c the refusal says "not assessable at N Hz, needs M Hz" with the log's IMU rate and the
    strut's need; no traceback, exit 0."""
    frame = load_airframe("template_uav")
    paths = [LOGS / name for name in README_LANDINGS]
    code, doc = _run(capsys, "analyze", *paths, "--aircraft", "template_uav", "--json", "--no-cache", "--quiet")
    assert code == 0
    counts = {"identified": 0, "rate": 0, "other": 0}
    print("\nreal logs with template_uav: per landing, each strut's zeta2 or refusal")
    for path, log in zip(paths, doc["logs"], strict=True):
        assert "error" not in log, log.get("error")
        assert len(log["landings"]) == README_LANDINGS[path.name], path.name
        read = read_log(path)
        for landing in log["landings"]:
            imu = cg_imu(read, landing["segment"], frame)
            assert imu is not None, path.name
            rate = 1.0 / float(np.median(np.diff(imu.t)))  # the log's CG IMU, as recorded
            cells = []
            for s in landing["struts"]:
                fc = float(frame.quarter_car(frame.strut(s["name"])).fc)
                needed = cg_only.RATE_FACTOR * fc
                if s["assessable"]:
                    assert rate >= needed and math.isfinite(s["zeta2"]) and math.isfinite(s["health"])
                    counts["identified"] += 1
                    cells.append(f"{s['name']} {s['zeta2']:.2f}")
                    continue
                assert s["verdict"] == "NOT ASSESSED" and s["reason"]
                if rate < needed:
                    assert s["reason"].startswith(f"not assessable at {rate:.0f} Hz, needs {needed:.0f} Hz"), s["reason"]
                    counts["rate"] += 1
                else:
                    counts["other"] += 1
                cells.append(f"{s['name']}: {s['reason'][:40]}")
            print(f"  {path.name[:28]:<28} t={landing['touchdown_time']:.0f} s {rate:5.1f} Hz | " + " | ".join(cells))
    print(f"  struts: {counts}")
    # the dronekit and the vtol tlogs stream their IMU at 3-4 Hz: those 6 landings x 3 struts are refused for the rate
    assert counts["rate"] >= 18


# ----------------------------------------------------------------------------------------------
# the small-UAV template closed loop (its legs are new: linear springs and dampers)


def test_template_uav_closed_loop(tmp_path):
    """``template_uav`` (no gear streams): simulated at 2 m/s with its default noise, mains worn to 0.5,
    written as a tlog and analysed without ``cg_only``: every strut from the CG IMU alone, zeta2 and
    health within acceptance 1's limits (0.05, 0.15) of the simulation's truth."""
    from gearmon.pipeline.analyze import analyze_log
    from gearmon.sim.landing import simulate_landing
    from gearmon.sim.synthetic import flight_record
    from gearmon.telemetry.writer import write_tlog

    frame = load_airframe("template_uav")
    landing = simulate_landing(frame, sink_rate=2.0, health=dict.fromkeys(MAINS, 0.5), noise=frame.noise_rms, seed=SEED)
    path = tmp_path / "template_uav.tlog"
    write_tlog(path, flight_record(landing))
    (analysed,) = analyze_log(path, frame).landings
    got = {s.assessment.name: s for s in analysed.struts}
    for s in landing.struts:
        a = got[s.name].assessment
        assert a.assessable and got[s.name].to_dict()["method"] == "cg_only", (s.name, a.reason)
        assert abs(a.zeta2 - s.zeta2_true) < 0.05 and abs(a.health - s.health) < 0.15, (s.name, a.zeta2, s.zeta2_true)
