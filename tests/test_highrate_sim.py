"""``simulate --bin``'s DataFlash writer round-tripped, for every shipped airframe (issue 25, acceptance 1 and 2).

One JSBSim landing per airframe (1.5 m/s, the airframe's noise, 5.5 s after the contact: 6.0 s
trips a length mismatch in sim.synthetic.flight_record for the two UAVs) becomes, by
:func:`gearmon.telemetry.dataflash_writer.write_dataflash`, three logs:

* ``capture``: the batch sampler on, its accelerometer capture from 2.5 s before the touchdown
  long enough for the slowest strut's window (:func:`gearmon.pipeline.coverage.window`);
* ``flush``: the same sampler started so that its capture ends 0.2 s before the touchdown, which
  then falls in the flush;
* ``raw``: raw ACC/GYR at the sensor rate and no batch sampler, the record cut where the capture
  ends: a gear-free log at that rate over the same window, the reference of the capture.

The truth of each value is what the writer was given, :func:`sensor_signal` (the record at the
sensor rate): decoded ISBD samples within half an int16 step of it, their times the sensor's own;
pymavlink (the independent decoder) reads the same integers. Then each log is analysed with
``cg_only`` (ArduPilot carries no gear accelerometer).
"""

from __future__ import annotations

import dataclasses
import math
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gearmon.pipeline.analyze import analyze_data
from gearmon.pipeline.coverage import LEAD, PERIODS
from gearmon.sim.airframe import load_airframe
from gearmon.sim.landing import simulate_landing
from gearmon.sim.synthetic import BOOT_LEAD, flight_record
from gearmon.telemetry.dataflash_writer import MUL_ACCEL, MUL_GYRO, BatchSampler, sensor_signal, write_dataflash
from gearmon.telemetry.readers import read_log
from gearmon.telemetry.records import Channel, FlightRecord

AIRFRAMES = ("737", "pa28", "template_ga", "template_uav", "uav20")
SENSOR_RATE = 1000.0
#: The CG-only limit in health (docs/cg_only.md: a strut is reported only within +- 0.15). [-]
CG_ONLY_HEALTH = 0.15
#: The captures identified: a CG-only identification costs 1 s (uav20) to 5 s (737) of CPU per strut,
#: so the 737 and template_ga (pa28's struts) are decoded and flushed here but identified only
#: in the issue's report run; the raw-IMU reference is analysed for the uav20. [-]
ANALYSED = ("pa28", "template_uav", "uav20")
REFERENCE = ("uav20",)
#: Health from the batch capture and from the raw IMU over the same window: the two differ by the
#: int16 step (0.005 m/s^2) and the rates' source (the batch sampler never captures the gyro with
#: the accelerometer, so its rates come from the loop-rate IMU behind INS_GYRO_FILTER). A third of
#: the CG-only precision a strut must reach to be assessed (+- 0.15 in health). [-]
SAME_HEALTH = 0.05


def _cut(record: FlightRecord, end: float) -> FlightRecord:
    """The record up to ``end`` [s] (the states that change later dropped)."""

    def cut(c: Channel) -> Channel:
        m = c.t <= end
        return Channel(c.t[m], {k: v[m] for k, v in c.values.items()})

    return dataclasses.replace(
        record,
        attitude=cut(record.attitude),
        position=cut(record.position),
        vfr_hud=cut(record.vfr_hud),
        imu=cut(record.imu),
        accelerometers=[(spec, cut(c)) for spec, c in record.accelerometers],
        armed=[(t, a) for t, a in record.armed if t <= end],
    )


@pytest.fixture(scope="module")
def flights(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, Any]]:
    out = {}
    folder = tmp_path_factory.mktemp("bin")
    for name in AIRFRAMES:
        frame = load_airframe(name)
        landing = simulate_landing(frame, sink_rate=1.5, noise=frame.noise_rms, seed=11, duration=5.5)
        record = flight_record(landing)
        td = BOOT_LEAD + float(landing.run.touchdown_time)
        fc = min(float(frame.quarter_car(s).fc) for s in frame.struts)
        count = 32 * math.ceil((LEAD + PERIODS / fc + 1.5) * SENSOR_RATE / 32)
        start = math.floor((td - LEAD - 0.5) * SENSOR_RATE) / SENSOR_RATE
        capture = write_dataflash(folder / f"{name}-capture.bin", record, batch=BatchSampler(count=count, start=start))
        late = math.floor((td - 0.2 - count / SENSOR_RATE) * SENSOR_RATE) / SENSOR_RATE
        flush = write_dataflash(folder / f"{name}-flush.bin", record, batch=BatchSampler(count=count, start=late))
        raw = write_dataflash(folder / f"{name}-raw.bin", _cut(record, capture.captures[0][2]), raw_imu=True)
        out[name] = {"frame": frame, "record": record, "td": td, "count": count, "start": start, "capture": capture,
                     "flush": flush, "raw": raw, "truth": {s.definition.name: s.health for s in landing.struts}}  # fmt: skip
    return out


@pytest.mark.parametrize("name", AIRFRAMES)
def test_isbd_samples_decode_to_the_values_written(flights, name):
    """Acceptance 1: every ISBD sample within half an int16 step of the value written, at the sensor's own time."""
    f = flights[name]
    ts, acc, gyr = sensor_signal(f["record"], SENSOR_RATE)
    log = read_log(f["capture"].path)
    for stream, values, mul, (_, first, last, _) in (
        ("BAT_ACC[0]", acc, MUL_ACCEL, f["capture"].captures[0]),
        ("BAT_GYR[0]", gyr, MUL_GYRO, f["capture"].captures[1]),
    ):
        s = log.streams[stream]
        m = (s.t >= first - 1e-9) & (s.t <= last + 1e-9)
        i0 = round(first * SENSOR_RATE - ts[0] * SENSOR_RATE)
        assert np.count_nonzero(m) == f["count"]
        np.testing.assert_allclose(s.t[m], ts[i0 : i0 + f["count"]], rtol=0, atol=1e-9)  # times exact (float rounding)
        for axis, key in enumerate(("X", "Y", "Z")):
            decoded = s.fields[("Acc" if stream.startswith("BAT_ACC") else "Gyr") + key][m]
            assert np.max(np.abs(decoded - values[axis, i0 : i0 + f["count"]])) <= 0.5 / mul + 1e-12
    assert log.parameters["INS_LOG_BAT_CNT"] == f["count"] and log.parameters["INS_ACCEL_FILTER"] == 20.0


@pytest.mark.parametrize("name", ["uav20", "737"])
def test_pymavlink_decodes_the_same_integers(flights, name):
    mavutil = pytest.importorskip("pymavlink.mavutil")
    f = flights[name]
    conn = mavutil.mavlink_connection(str(f["capture"].path))
    zs: list[int] = []
    while (m := conn.recv_match(type=["ISBD"])) is not None:
        if m.N == 0:
            zs.extend(m.z)
    ours = read_log(f["capture"].path).streams["BAT_ACC[0]"]
    first = ours.fields["batch"] == 0
    assert len(zs) == f["count"]
    np.testing.assert_array_equal(np.rint(ours.fields["AccZ"][first] * MUL_ACCEL), zs)


@pytest.fixture(scope="module")
def analyses(flights):
    return {
        name: {
            kind: analyze_data(read_log(f[kind].path), f["frame"], cg_only=True, model_filter=kind != "flush")
            for kind in ("capture", "flush", "raw")
            if kind == "flush" or (kind == "capture" and name in ANALYSED) or name in REFERENCE
        }
        for name, f in flights.items()
    }


@pytest.mark.parametrize("name", ANALYSED)
def test_a_captured_touchdown_is_assessed_from_the_capture(flights, analyses, name):
    """Acceptance 1: every strut identified from the capture (the filtered IMU[0] beside it is not
    used), within the CG-only limit of the simulation's health; the landing names the capture."""
    f = flights[name]
    (landing,) = analyses[name]["capture"].landings
    first, last = f["capture"].captures[0][1:3]
    covered = "IMU coverage: BAT_ACC[0] (batch sampler, 1000 Hz, unfiltered; rates from IMU[0], INS_GYRO_FILTER 20 Hz"
    assert any(
        n.startswith(covered) and n.endswith(f"covered this touchdown from {first:.2f} s to {last:.2f} s") for n in landing.notes
    )
    print(f"\n{name}: touchdown {f['td']:.2f} s, capture {first:.2f}-{last:.2f} s")
    for s in landing.struts:
        d = s.to_dict()
        print(f"  {d['name']:<11} health {d['health']} (truth {f['truth'][d['name']]:.2f}) {d['reason'] or ''}"[:160])
        assert d["imu_source"].startswith("BAT_ACC[0] (batch sampler, 1000 Hz, unfiltered; rates from IMU[0]")
        if d["assessable"]:
            assert abs(d["health"] - f["truth"][d["name"]]) <= CG_ONLY_HEALTH
        else:  # refused by the CG-only method itself, not for the stream (the 737's nose: too little response)
            assert "no response above the noise" in d["reason"] or "imprecise" in d["reason"], d["reason"]
    assert sum(s.assessment.assessable for s in landing.struts) >= 2


@pytest.mark.parametrize("name", REFERENCE)
def test_the_capture_reads_as_a_gear_free_log_at_that_rate(flights, analyses, name):
    """Acceptance 1 and 2: each strut from the capture as from the raw ACC/GYR log over the same window."""
    capture, raw = analyses[name]["capture"], analyses[name]["raw"]
    assert len(raw.landings) == 1
    for b, r in zip(capture.landings[0].struts, raw.landings[0].struts, strict=True):
        db, dr = b.to_dict(), r.to_dict()
        print(f"  {name} {db['name']:<11} batch {db['health']} / raw {dr['health']}")
        assert dr["imu_source"] == "ACC[0] (raw IMU, 1000 Hz, unfiltered; rates from GYR[0])"
        assert db["assessable"] == dr["assessable"], (db["reason"], dr["reason"])
        if db["assessable"]:
            assert abs(db["health"] - dr["health"]) <= SAME_HEALTH


@pytest.mark.parametrize("name", AIRFRAMES)
def test_a_touchdown_in_a_flush_says_so_and_nothing_is_assessed_from_the_filtered_stream(flights, analyses, name):
    f = flights[name]
    (landing,) = analyses[name]["flush"].landings
    sensor, _, last, flushed = f["flush"].captures[0]
    following = next((c for c in f["flush"].captures[1:] if c[0] == sensor), None)
    assert last < f["td"] <= flushed  # the world as built: the touchdown in the flush
    said = f"the batch sampler was flushing from {last:.2f} s to {flushed:.2f} s: this touchdown at "
    nxt = f"the next capture began at {following[1]:.2f} s" if following else "no capture followed"
    nxt = f"was not captured; {nxt}; falling back to IMU[0]"
    assert any(said in n and nxt in n for n in landing.notes), landing.notes
    for s in landing.struts:
        assert not s.assessment.assessable
        assert s.assessment.reason.startswith("IMU[0] went through INS_ACCEL_FILTER 20 Hz low-pass"), s.assessment.reason


@pytest.mark.parametrize("name", ["uav20"])
def test_raw_acc_gyr_decode_to_the_values_written(flights, name):
    """Acceptance 2: ACC/GYR at SampleUS, float32 of the values written; pymavlink reads the same."""
    mavutil = pytest.importorskip("pymavlink.mavutil")
    f = flights[name]
    record = _cut(f["record"], f["capture"].captures[0][2])
    ts, acc, gyr = sensor_signal(record, SENSOR_RATE)
    log = read_log(f["raw"].path)
    np.testing.assert_array_equal(log.streams["ACC[0]"].t, np.rint(ts * 1e6) * 1e-6)
    np.testing.assert_array_equal(log.streams["ACC[0]"].fields["AccZ"], acc[2].astype(np.float32))
    np.testing.assert_array_equal(log.streams["GYR[0]"].fields["GyrY"], gyr[1].astype(np.float32))
    conn = mavutil.mavlink_connection(str(f["raw"].path))
    theirs = []
    while (m := conn.recv_match(type=["GYR"])) is not None:
        theirs.append((m.SampleUS, m.GyrY))
    assert [t for t, _ in theirs] == np.rint(ts * 1e6).astype(np.int64).tolist()
    np.testing.assert_array_equal([g for _, g in theirs], log.streams["GYR[0]"].fields["GyrY"])


def test_bad_batch_settings_are_refused(flights, tmp_path):
    from gearmon.core.errors import ParameterError

    with pytest.raises(ParameterError, match="multiple of 32"):
        BatchSampler(count=100)
    with pytest.raises(ParameterError, match="INS_ACCEL_FILTER must be 0"):
        write_dataflash(tmp_path / "x.bin", flights["uav20"]["record"], accel_filter=600.0)
    assert not Path(tmp_path / "x.bin").exists()


# ----------------------------------------------------------------------------------------------
# acceptance 2, PX4: the same cut flight as a ULog with sensor_accel_fifo / sensor_gyro_fifo, written here


def _ulog_message(kind: bytes, payload: bytes) -> bytes:
    return struct.pack("<HB", len(payload), kind[0]) + payload


def _write_ulog(path: Path, topics: dict[str, tuple[str, list[tuple[int, bytes]]]], params: dict[str, float]) -> None:
    """A ULog (version 1) of ``topics``: name -> (format fields, [(timestamp [us], packed payload)]);
    the data messages of all topics in time order."""
    data = b"ULog\x01\x12\x35\x01" + struct.pack("<Q", 0) + _ulog_message(b"B", bytes(40))
    for name, (fields, _) in topics.items():
        data += _ulog_message(b"F", f"{name}:{fields}".encode())
    for key, value in params.items():
        name = f"float {key}".encode()
        data += _ulog_message(b"P", bytes([len(name)]) + name + struct.pack("<f", value))
    rows = []
    for msg_id, (name, (_, messages)) in enumerate(topics.items()):
        data += _ulog_message(b"A", struct.pack("<BH", 0, msg_id) + name.encode())
        rows += [(stamp, msg_id, payload) for stamp, payload in messages]
    rows.sort(key=lambda r: (r[0], r[1]))
    data += b"".join(_ulog_message(b"D", struct.pack("<H", msg_id) + payload) for _, msg_id, payload in rows)
    path.write_bytes(data)


FIFO_FIELDS = (
    "uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float dt;float scale;uint8_t samples;"
    "int16_t[32] x;int16_t[32] y;int16_t[32] z;"
)
#: PX4's FIFO scales: 16 g and 2000 deg/s over the int16 range. [m/s^2], [rad/s] per count
ACCEL_SCALE = np.float32(16.0 * 9.80665 / 32768.0)
GYRO_SCALE = np.float32(math.radians(2000.0) / 32768.0)


def _fifo_rows(ts: np.ndarray, values: np.ndarray, scale: np.float32) -> tuple[list[tuple[int, bytes]], np.ndarray]:
    """Rows of 32 samples (the last at timestamp_sample), raw = round(value / scale); and the raw counts."""
    n = ts.size // 32 * 32
    raw = np.clip(np.rint(values[:, :n] / float(scale)), -32767, 32767).astype(np.int16)
    out = []
    for k in range(n // 32):
        last = round(float(ts[32 * k + 31]) * 1e6)
        payload = struct.pack("<QQIffB", last + 200, last, 1, 1000.0, float(scale), 32)
        payload += b"".join(raw[a, 32 * k : 32 * k + 32].tobytes() for a in range(3))
        out.append((last + 200, payload))
    return out, raw


def _px4_log(path: Path, record: FlightRecord) -> tuple[np.ndarray, np.ndarray]:
    """The record as PX4 logs it with the raw FIFO profile: sensor_combined at the record's rate
    behind IMU_ACCEL_CUTOFF 30 Hz, the FIFOs at 1 kHz, height, land detector, arming."""
    from scipy import signal

    ts, acc, gyr = sensor_signal(record, SENSOR_RATE)
    accel_rows, raw = _fifo_rows(ts, acc, ACCEL_SCALE)
    gyro_rows, _ = _fifo_rows(ts, gyr, GYRO_SCALE)
    imu = record.imu
    b, a = signal.butter(2, 30.0, fs=1.0 / float(np.median(np.diff(imu.t))))
    xyz = [signal.lfilter(b, a, imu.values[k] - imu.values[k][0]) + imu.values[k][0] for k in ("xacc", "yacc", "zacc")]
    combined = [(round(t * 1e6), struct.pack("<Q6f", round(t * 1e6), *(imu.values[k][i] for k in ("xgyro", "ygyro", "zgyro")),
                 *(x[i] for x in xyz))) for i, t in enumerate(imu.t.tolist())]  # fmt: skip
    pos = record.position
    heights = zip(pos.t.tolist(), pos.values["relative_alt"].tolist(), pos.values["vz"].tolist(), strict=True)
    local = [(round(t * 1e6), struct.pack("<Qff", round(t * 1e6), -h, vz)) for t, h, vz in heights]
    on_ground = next((t for t, s in record.landed_state if s == 1), math.inf)
    land = [
        (round(t * 1e6), struct.pack("<Q???", round(t * 1e6), t >= on_ground, t >= on_ground, t >= on_ground))
        for t in pos.t.tolist()
    ]
    armed_until = next((t for t, armed in record.armed if not armed), math.inf)
    status = [(round(t * 1e6), struct.pack("<QBB", round(t * 1e6), 2 if t < armed_until else 1, 3)) for t in pos.t[::10].tolist()]
    topics = {
        "sensor_combined": ("uint64_t timestamp;float[3] gyro_rad;float[3] accelerometer_m_s2;", combined),
        "vehicle_local_position": ("uint64_t timestamp;float z;float vz;", local),
        "vehicle_land_detected": ("uint64_t timestamp;bool landed;bool maybe_landed;bool ground_contact;", land),
        "vehicle_status": ("uint64_t timestamp;uint8_t arming_state;uint8_t nav_state;", status),
        "sensor_accel_fifo": (FIFO_FIELDS, accel_rows),
        "sensor_gyro_fifo": (FIFO_FIELDS, gyro_rows),
    }
    _write_ulog(path, topics, {"IMU_ACCEL_CUTOFF": 30.0, "IMU_GYRO_CUTOFF": 40.0})
    return ts[: raw.shape[1]], raw


def test_px4_fifo_flight_reads_back_and_is_assessed_as_the_raw_imu(flights, analyses, tmp_path):
    """pyulog reads the FIFO counts written; read_log's samples are counts x scale at their own
    times; each strut from sensor_accel_fifo as from the raw ACC/GYR DataFlash log of the same flight."""
    from pyulog import ULog

    f = flights["uav20"]
    path = tmp_path / "uav20.ulg"
    ts, raw = _px4_log(path, _cut(f["record"], f["capture"].captures[0][2]))
    theirs = ULog(str(path)).get_dataset("sensor_accel_fifo").data
    np.testing.assert_array_equal(np.stack([theirs[f"z[{i}]"] for i in range(32)], axis=1).ravel(), raw[2])
    log = read_log(path)
    fifo = log.streams["sensor_accel_fifo"]
    np.testing.assert_allclose(fifo.t, np.rint(ts * 1e6) * 1e-6, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(fifo.fields["z"], raw[2] * float(ACCEL_SCALE))
    (landing,) = analyze_data(log, f["frame"], cg_only=True).landings
    (reference,) = analyses["uav20"]["raw"].landings
    for s, r in zip(landing.struts, reference.struts, strict=True):
        d, dr = s.to_dict(), r.to_dict()
        print(f"  PX4 FIFO {d['name']:<11} {d['health']} / raw DataFlash {dr['health']} {d['reason'] or ''}")
        assert d["imu_source"] == "sensor_accel_fifo (PX4 FIFO, 1000 Hz, unfiltered; rates from sensor_gyro_fifo)"
        assert d["assessable"] == dr["assessable"]
        if d["assessable"]:
            assert abs(d["health"] - dr["health"]) <= SAME_HEALTH


def test_the_loop_rate_imu_behind_its_filter_with_the_filter_modelled(flights, analyses):
    """Acceptance 3: the touchdown in the flush, so from IMU[0] (400 Hz behind INS_ACCEL_FILTER and
    INS_GYRO_FILTER 20 Hz): with the filter modelled (undone over the fit's band) each strut within
    the CG-only limit of the simulation's health; without it, refused with the reason (the test above)."""
    f = flights["uav20"]
    (landing,) = analyze_data(read_log(f["flush"].path), f["frame"], cg_only=True).landings
    for s in landing.struts:
        d = s.to_dict()
        print(f"  IMU[0] modelled {d['name']:<11} health {d['health']} (truth {f['truth'][d['name']]:.2f})")
        assert d["imu_source"].startswith(
            "IMU[0] (loop-rate IMU, 400 Hz, through INS_ACCEL_FILTER 20 Hz and INS_GYRO_FILTER 20 Hz modelled"
        )
        assert d["assessable"] and abs(d["health"] - f["truth"][d["name"]]) <= CG_ONLY_HEALTH
    refused = analyses["uav20"]["flush"].landings[0].struts
    assert all(s.assessment.reason.startswith("IMU[0] went through INS_ACCEL_FILTER 20 Hz low-pass") for s in refused)


def test_simulate_bin_on_the_command_line(tmp_path, capsys):
    """``gearmon simulate --bin --batch-sampler 4096 --raw-imu``: the log holds what the JSON says it
    wrote (records per type, ISBD = 4096 / 32 blocks per capture), with the PARM rows that say so;
    a count that is not a multiple of 32 is refused with exit code 2 and nothing written."""
    import json

    from gearmon.cli import main

    path = tmp_path / "uav20.bin"
    argv = ["simulate", "--sink-rate", "1.5", "--aircraft", "uav20", "--duration", "5", "--no-cache", "--json", "--bin"]
    assert main([*argv, str(path), "--batch-sampler", "4096", "--raw-imu"]) == 0
    doc = json.loads(capsys.readouterr().out)["bin"]
    assert doc["records"]["ISBD"] == len(doc["captures"]) * 4096 // 32
    log = read_log(path)
    assert len(log.streams["ACC[0]"]) == doc["records"]["ACC"] and len(log.streams["IMU[0]"]) == doc["records"]["IMU"]
    assert len(log.streams["BAT_ACC[0]"]) + len(log.streams["BAT_GYR[0]"]) == 32 * doc["records"]["ISBD"]
    assert log.parameters["INS_LOG_BAT_CNT"] == 4096 and int(log.parameters["LOG_BITMASK"]) & (1 << 19)
    bad = tmp_path / "bad.bin"
    assert main([*argv, str(bad), "--batch-sampler", "100"]) == 2
    assert "INS_LOG_BAT_CNT" in capsys.readouterr().err and not bad.exists()
