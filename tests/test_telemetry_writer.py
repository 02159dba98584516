"""Tests of gearmon.telemetry.writer: tlogs read back through pymavlink, CSV tables read back with csv.

The reference is pymavlink's own reader (``mavutil.mavlink_connection``, the code MAVProxy and
mavlogdump use) and the MAVLink common message definitions for the field units; every tolerance is
the quantisation of the field it checks (half its least count, or half a float32 ulp).
"""

from __future__ import annotations

import csv
import dataclasses
import math
import re
from collections import defaultdict
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from gearmon.core.errors import ParameterError, SignalError, TelemetryError
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.telemetry import Channel, FlightRecord, StreamSpec, write_csv, write_tlog
from gearmon.telemetry.writer import LINK_LATENCY

try:
    from pymavlink import mavutil
except ImportError:  # the CSV and record tests still run
    mavutil = None
needs_pymavlink = pytest.mark.skipif(mavutil is None, reason="writing and reading a .tlog needs pymavlink")

# --------------------------------------------------------------------------------------------
# quantisation of each MAVLink field (MAVLink common.xml units): half the least count
MG = 9.80665e-3  # 1 mG = g0 / 1000 = 9.80665e-3 m/s^2 (SCALED_IMU*.xacc..zacc are int16 mG)
HALF_MG = 0.5 * MG  # [m/s^2]
HALF_MRADPS = 0.5e-3  # SCALED_IMU gyros are int16 mrad/s [rad/s]
HALF_MS = 0.5e-3  # time_boot_ms is uint32 ms [s]
HALF_US = 0.5e-6  # time_usec is uint64 us [s]
HALF_DEGE7 = 0.5e-7  # lat, lon are int32 degE7 [deg]
HALF_MM = 0.5e-3  # alt, relative_alt are int32 mm [m]
HALF_CMPS = 0.5e-2  # vx, vy, vz are int16 cm/s [m/s]
HALF_CDEG = 0.5 * math.pi / 18000  # hdg is uint16 cdeg [rad]
HALF_DEG = 0.5  # VFR_HUD.heading is int16 deg [deg]
HALF_PERCENT = 0.5e-2  # VFR_HUD.throttle is uint16 % [-]
F32 = 2.0**-24  # float fields are float32: relative rounding error at most half an ulp, 2^-24 [-]
# a tlog stamp is round(t / 1 us) with its 2 low bits cleared (link 0): within 1 us + 3 us, plus
# float64 resolution of ~1.7e9 s (2.4e-7 s)
STAMP_TOL = 4.5e-6  # [s]

BOOT = 1_700_000_000.123456  # UTC of the autopilot boot [s]
T0 = 12.0  # first sample after boot [s]
DURATION = 4.0  # [s]
G = STANDARD_GRAVITY
IMPACT = 400.0  # hard-impact peak: 400 m/s^2 = 40788 mG, beyond int16 [m/s^2]


def _grid(rate: float, start: float = T0, duration: float = DURATION) -> np.ndarray:
    return start + np.arange(round(duration * rate)) / rate


def _sines(t: np.ndarray, amplitudes: dict[str, tuple[float, float]]) -> dict[str, np.ndarray]:
    """offset + amplitude sin(2 pi f t), a distinct frequency per key (0.7 Hz, 1.4 Hz, ...)."""
    return {k: off + amp * np.sin(2 * np.pi * 0.7 * (i + 1) * t) for i, (k, (off, amp)) in enumerate(amplitudes.items())}


def _accelerometer(t: np.ndarray, impact: bool) -> Channel:
    acc = -G + 3.0 * np.sin(2 * np.pi * 8.0 * t)
    if impact:  # a hard touchdown: one sample up, one down, beyond the int16 mG range
        k = int(np.searchsorted(t, T0 + 2.0))
        acc[k], acc[k + 1] = IMPACT, -IMPACT
    return Channel(t, {"acc": acc})


def make_record(layout: str) -> FlightRecord:
    """A 4 s flight: sines of known amplitude, an armed period, a takeoff and a landing.

    ``layout`` picks where the CG IMU and the accelerometers go:
    ``scaled``: SCALED_IMU CG; SCALED_IMU2 (with a clipped impact), SCALED_IMU3 at 100 Hz, GEAR_N;
    ``highres``: HIGHRES_IMU CG; GEAR_L, SCALED_IMU2;
    ``highres_gear``: SCALED_IMU CG; HIGHRES_IMU accelerometer at 250 Hz.
    """
    rng = np.random.default_rng(7)
    attitude = Channel(
        _grid(50.0),
        _sines(
            _grid(50.0),
            {
                "roll": (0.0, 0.3),
                "pitch": (0.05, 0.1),
                "yaw": (1.0, 2.0),
                "rollspeed": (0, 0.5),
                "pitchspeed": (0, 0.2),
                "yawspeed": (0, 0.1),
            },
        ),
    )
    t_pos = _grid(10.0, T0 + 0.05, DURATION - 0.05)  # starts late: CSV rows before it hold NaN
    position_values = _sines(
        t_pos,
        {
            "lat": (44.4268, 1e-3),
            "lon": (26.1025, 1e-3),
            "alt": (120.0, 20.0),
            "relative_alt": (30.0, 20.0),
            "vx": (25.0, 2.0),
            "vy": (-3.0, 1.0),
            "vz": (0.0, 2.5),
        },
    )
    position_values["hdg"] = np.mod(6.0 + 0.2 * (t_pos - T0), 2 * np.pi)  # crosses north: 6.0 rad -> 0.51 rad
    position_values["hdg"][3] = np.nan  # unknown heading -> UINT16_MAX
    position = Channel(t_pos, position_values)
    vfr_hud = Channel(
        _grid(10.0),
        _sines(
            _grid(10.0),
            {
                "airspeed": (22.0, 3.0),
                "groundspeed": (20.0, 3.0),
                "heading": (180.0, 170.0),
                "throttle": (0.5, 0.4),
                "alt": (120, 20),
                "climb": (0, 2),
            },
        ),
    )
    t_imu = _grid(200.0) + np.r_[0.0, rng.uniform(-2e-4, 2e-4, round(200 * DURATION) - 1)]  # jitter: ms rounding matters
    imu = Channel(
        t_imu,
        _sines(
            t_imu,
            {"xacc": (0.2, 0.5), "yacc": (0.0, 0.3), "zacc": (-G, 2.0), "xgyro": (0, 0.2), "ygyro": (0, 0.1), "zgyro": (0, 0.05)},
        ),
    )
    streams = {
        "scaled": (
            "SCALED_IMU",
            [("SCALED_IMU2.zacc", 200.0, True), ("SCALED_IMU3.zacc", 100.0, False), ("NAMED_VALUE_FLOAT:GEAR_N", 200.0, False)],
        ),
        "highres": ("HIGHRES_IMU", [("NAMED_VALUE_FLOAT:GEAR_L", 200.0, True), ("SCALED_IMU2.zacc", 200.0, False)]),
        "highres_gear": ("SCALED_IMU", [("HIGHRES_IMU.zacc", 250.0, True)]),
    }
    imu_message, specs = streams[layout]
    return FlightRecord(
        boot_time_utc=BOOT,
        system_id=7,
        component_id=1,
        vehicle_type=1,
        attitude=attitude,
        position=position,
        vfr_hud=vfr_hud,
        imu=imu,
        imu_message=imu_message,
        accelerometers=[(StreamSpec.parse(text, rate), _accelerometer(_grid(rate), impact)) for text, rate, impact in specs],
        armed=[(0.0, False), (T0 + 1.1, True), (T0 + 3.3, False)],
        mode=[(0.0, 0), (T0 + 0.9, 10), (T0 + 2.55, 11)],
        landed_state=[(0.0, 1), (T0 + 1.3, 3), (T0 + 1.7, 2), (T0 + 2.9, 4), (T0 + 3.55, 1)],
        heartbeat_rate=4.0,
        system_time_rate=2.0,
        extended_sys_state_rate=5.0,
    )


def state(transitions: list[tuple[float, Any]], t: float) -> int:
    """The state at t by a plain scan (independent of records.state_at)."""
    value = transitions[0][1]
    for time, new in transitions:
        if time <= t:
            value = new
    return int(value)


@dataclasses.dataclass
class Readback:
    record: FlightRecord
    path: Path
    summary: Any
    messages: list[Any]
    by_type: dict[str, list[Any]]
    stream: list[Any]  # the same file through the byte-stream parser
    stream_errors: int
    stream_loss: int

    def of(self, message: str, name: str | None = None) -> list[Any]:
        msgs = self.by_type[message]
        return [m for m in msgs if m.name == name] if name is not None else msgs


@pytest.fixture(scope="module", params=["scaled", "highres", "highres_gear"])
def readback(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Readback]:
    if mavutil is None:
        pytest.skip("writing and reading a .tlog needs pymavlink")
    record = make_record(request.param)
    path = tmp_path_factory.mktemp(request.param) / "flight.tlog"
    summary = write_tlog(path, record)
    with pytest.MonkeyPatch.context() as mp:
        # pymavlink switches itself to MAVLink 2 on the first 0xFD byte by setting MAVLINK20 and its
        # module-level dialect; undo both after the test
        mp.setenv("MAVLINK20", "1")
        mp.setattr(mavutil, "mavlink", mavutil.mavlink)
        log = mavutil.mavlink_connection(str(path))
        messages = []
        while (msg := log.recv_match()) is not None:
            messages.append(msg)
        log.close()
        # the plain byte-stream reader with robust parsing: garbage would come back as BAD_DATA
        raw = mavutil.mavlogfile(str(path), robust_parsing=True)
        stream = []
        while (msg := raw.recv_msg()) is not None:
            stream.append(msg)
        errors, loss = raw.mav.total_receive_errors, raw.mav_loss
        raw.close()
    by_type: dict[str, list[Any]] = defaultdict(list)
    for msg in messages:
        by_type[msg.get_type()].append(msg)
    yield Readback(record, path, summary, messages, dict(by_type), stream, errors, loss)


def autopilot_time(msg: Any) -> float:
    """Autopilot time back from the receive stamp. [s]"""
    return float(msg._timestamp - BOOT - LINK_LATENCY)


def span(record: FlightRecord) -> tuple[float, float]:
    channels = [record.attitude, record.position, record.vfr_hud, record.imu] + [c for _, c in record.accelerometers]
    return min(c.t[0] for c in channels), max(c.t[-1] for c in channels)


def periodic(record: FlightRecord, rate: float) -> np.ndarray:
    start, stop = span(record)
    return start + np.arange(int(np.floor((stop - start) * rate + 1e-9)) + 1) / rate


# --------------------------------------------------------------------------------------------
# framing


def test_no_bad_data_and_every_byte_is_a_frame(readback: Readback) -> None:
    assert not [m for m in readback.messages + readback.stream if m.get_type() == "BAD_DATA"]
    assert readback.stream_errors == 0
    # each record is an 8-byte stamp and one frame, nothing else in the file
    assert sum(8 + len(m.get_msgbuf()) for m in readback.stream) == readback.path.stat().st_size
    assert len(readback.stream) == len(readback.messages)


def test_mavlink2_frames_from_the_vehicle(readback: Readback) -> None:
    assert all(m.get_msgbuf()[0] == 0xFD for m in readback.messages)  # MAVLink 2 magic
    assert all(m.get_msgbuf()[2] == 0 for m in readback.messages)  # incompat_flags: unsigned
    assert {(m.get_srcSystem(), m.get_srcComponent()) for m in readback.messages} == {(7, 1)}


def test_sequence_numbers_run_without_gaps(readback: Readback) -> None:
    seq = np.array([m.get_seq() for m in readback.messages])
    assert seq[0] == 0
    assert_array_equal(np.diff(seq) % 256, 1)
    assert readback.stream_loss == 0  # pymavlink's own lost-packet count


def test_receive_stamps(readback: Readback) -> None:
    stamps = np.array([m._timestamp for m in readback.messages])
    assert np.all(np.diff(stamps) >= 0.0)  # interleaved in time order
    assert all(m._link == 0 for m in readback.messages)  # low 2 bits: link number 0
    start, stop = span(readback.record)
    assert_allclose(stamps[0], BOOT + start + LINK_LATENCY, rtol=0, atol=STAMP_TOL)
    assert_allclose(stamps[-1], BOOT + stop + LINK_LATENCY, rtol=0, atol=STAMP_TOL)
    assert readback.summary.duration == pytest.approx(stop - start, abs=1e-12)


# --------------------------------------------------------------------------------------------
# messages and counts


def test_every_message_type_and_its_count(readback: Readback) -> None:
    r = readback.record
    expected = {
        "HEARTBEAT": periodic(r, r.heartbeat_rate).size,
        "SYSTEM_TIME": periodic(r, r.system_time_rate).size,
        "EXTENDED_SYS_STATE": periodic(r, r.extended_sys_state_rate).size,
        "ATTITUDE": len(r.attitude),
        "GLOBAL_POSITION_INT": len(r.position),
        "VFR_HUD": len(r.vfr_hud),
    }
    expected[r.imu_message] = len(r.imu)
    for spec, channel in r.accelerometers:
        expected[spec.message] = expected.get(spec.message, 0) + len(channel)
    assert {k: len(v) for k, v in readback.by_type.items()} == expected
    assert readback.summary.messages == expected


def test_rates_match_the_channels(readback: Readback) -> None:
    start, stop = span(readback.record)
    duration = stop - start
    for spec, channel in readback.record.accelerometers:
        name = spec.field if spec.message == "NAMED_VALUE_FLOAT" else None
        count = len(readback.of(spec.message, name))
        assert abs(count - spec.rate * (channel.t[-1] - channel.t[0])) <= 1.0  # within one sample
        assert count == len(channel)
    r = readback.record
    assert abs(len(readback.of("HEARTBEAT")) - r.heartbeat_rate * duration) <= 1.0


# --------------------------------------------------------------------------------------------
# autopilot timestamps and values


def test_attitude_round_trip(readback: Readback) -> None:
    ch = readback.record.attitude
    msgs = readback.of("ATTITUDE")
    assert_allclose([m.time_boot_ms * 1e-3 for m in msgs], ch.t, rtol=0, atol=HALF_MS + 1e-12)
    for key in ("roll", "pitch", "yaw", "rollspeed", "pitchspeed", "yawspeed"):
        assert_allclose([getattr(m, key) for m in msgs], ch.values[key], rtol=F32, atol=0)
    assert_allclose([autopilot_time(m) for m in msgs], ch.t, rtol=0, atol=STAMP_TOL)


def test_global_position_int_round_trip(readback: Readback) -> None:
    ch = readback.record.position
    v = ch.values
    msgs = readback.of("GLOBAL_POSITION_INT")
    assert_allclose([m.time_boot_ms * 1e-3 for m in msgs], ch.t, rtol=0, atol=HALF_MS + 1e-12)
    assert_allclose([m.lat * 1e-7 for m in msgs], v["lat"], rtol=0, atol=HALF_DEGE7 + 1e-12)
    assert_allclose([m.lon * 1e-7 for m in msgs], v["lon"], rtol=0, atol=HALF_DEGE7 + 1e-12)
    assert_allclose([m.alt * 1e-3 for m in msgs], v["alt"], rtol=0, atol=HALF_MM + 1e-12)
    assert_allclose([m.relative_alt * 1e-3 for m in msgs], v["relative_alt"], rtol=0, atol=HALF_MM + 1e-12)
    for key in ("vx", "vy", "vz"):
        assert_allclose([getattr(m, key) * 1e-2 for m in msgs], v[key], rtol=0, atol=HALF_CMPS + 1e-12)
    hdg = np.array([m.hdg for m in msgs])
    known = ~np.isnan(v["hdg"])
    assert hdg[~known].tolist() == [65535]  # UINT16_MAX: unknown
    assert np.all(hdg[known] < 36000)  # wrapped into [0, 360) deg, not saturated
    error = np.angle(np.exp(1j * (hdg[known] * math.pi / 18000 - v["hdg"][known])))
    assert_allclose(error, 0.0, rtol=0, atol=HALF_CDEG + 1e-12)


def test_vfr_hud_round_trip(readback: Readback) -> None:
    v = readback.record.vfr_hud.values
    msgs = readback.of("VFR_HUD")
    for key in ("airspeed", "groundspeed", "alt", "climb"):
        assert_allclose([getattr(m, key) for m in msgs], v[key], rtol=F32, atol=0)
    heading = np.array([m.heading for m in msgs])
    assert np.all((heading >= 0) & (heading < 360))
    assert_allclose(np.mod(heading - v["heading"] + 180, 360) - 180, 0.0, rtol=0, atol=HALF_DEG + 1e-9)
    throttle = np.array([m.throttle for m in msgs]) * 1e-2
    assert_allclose(throttle, np.clip(v["throttle"], 0, 1), rtol=0, atol=HALF_PERCENT + 1e-12)
    # 0.5 + 0.4 sin never leaves 0..1: nothing clipped
    assert readback.summary.clipped["VFR_HUD.throttle"] == 0


def test_cg_imu_round_trip(readback: Readback) -> None:
    r = readback.record
    v = r.imu.values
    msgs = readback.of(r.imu_message)
    if r.imu_message == "SCALED_IMU":
        assert_allclose([m.time_boot_ms * 1e-3 for m in msgs], r.imu.t, rtol=0, atol=HALF_MS + 1e-12)
        for key in ("xacc", "yacc", "zacc"):
            assert_allclose([getattr(m, key) * MG for m in msgs], v[key], rtol=0, atol=HALF_MG + 1e-12)
        for key in ("xgyro", "ygyro", "zgyro"):
            assert_allclose([getattr(m, key) * 1e-3 for m in msgs], v[key], rtol=0, atol=HALF_MRADPS + 1e-12)
    else:
        msgs = [m for m in msgs if m.id == 0]
        assert len(msgs) == len(r.imu)
        assert_allclose([m.time_usec * 1e-6 for m in msgs], r.imu.t, rtol=0, atol=HALF_US + 1e-12)
        for key in ("xacc", "yacc", "zacc", "xgyro", "ygyro", "zgyro"):
            assert_allclose([getattr(m, key) for m in msgs], v[key], rtol=F32, atol=0)
        assert {m.fields_updated for m in msgs} == {0b111111}  # acc and gyro bits


def test_accelerometers_round_trip_and_clip(readback: Readback) -> None:
    for spec, channel in readback.record.accelerometers:
        acc = channel.values["acc"]
        if spec.message == "NAMED_VALUE_FLOAT":
            msgs = readback.of(spec.message, spec.field)
            assert_allclose([m.time_boot_ms * 1e-3 for m in msgs], channel.t, rtol=0, atol=HALF_MS + 1e-12)
            assert_allclose([m.value for m in msgs], acc, rtol=F32, atol=0)  # float32 in m/s^2
        elif spec.message == "HIGHRES_IMU":
            msgs = readback.of(spec.message)
            assert_allclose([m.time_usec * 1e-6 for m in msgs], channel.t, rtol=0, atol=HALF_US + 1e-12)
            assert_allclose([m.zacc for m in msgs], acc, rtol=F32, atol=0)
            assert {(m.fields_updated, m.id, m.xacc, m.yacc) for m in msgs} == {(0b100, 0, 0.0, 0.0)}
        else:
            msgs = readback.of(spec.message)
            assert_allclose([m.time_boot_ms * 1e-3 for m in msgs], channel.t, rtol=0, atol=HALF_MS + 1e-12)
            zacc = np.array([m.zacc for m in msgs])
            assert {(m.xacc, m.yacc, m.xgyro, m.zmag) for m in msgs} == {(0, 0, 0, 0)}
            inside = np.abs(acc) < 32767 * MG
            assert_allclose(zacc[inside] * MG, acc[inside], rtol=0, atol=HALF_MG + 1e-12)
            # beyond the int16 range the code saturates with the sign kept: never wraps
            assert_array_equal(zacc[~inside], np.sign(acc[~inside]) * 32767)
            assert readback.summary.clipped[f"{spec.message}.zacc"] == np.count_nonzero(~inside)
            if spec.message == "SCALED_IMU2" and readback.record.imu_message == "SCALED_IMU":
                assert np.count_nonzero(~inside) == 2  # the impact's two samples


def test_system_time(readback: Readback) -> None:
    r = readback.record
    msgs = readback.of("SYSTEM_TIME")
    t = periodic(r, r.system_time_rate)
    assert_allclose([m.time_boot_ms * 1e-3 for m in msgs], t, rtol=0, atol=HALF_MS + 1e-12)
    # two roundings to the microsecond (boot and t) and the float64 resolution of ~1.7e9 s
    assert_allclose([m.time_unix_usec * 1e-6 for m in msgs], BOOT + t, rtol=0, atol=2 * HALF_US + 3e-7)


def test_heartbeat_follows_armed_and_mode(readback: Readback) -> None:
    r = readback.record
    msgs = readback.of("HEARTBEAT")
    t = periodic(r, r.heartbeat_rate)
    assert_allclose([autopilot_time(m) for m in msgs], t, rtol=0, atol=STAMP_TOL)
    armed = [bool(m.base_mode & mavutil.mavlink.MAV_MODE_FLAG_SAFETY_ARMED) for m in msgs]
    assert armed == [bool(state(r.armed, ti)) for ti in t]
    assert True in armed and False in armed
    assert [m.custom_mode for m in msgs] == [state(r.mode, ti) for ti in t]
    in_air = [state(r.landed_state, ti) in (2, 3, 4) for ti in t]
    active, standby = mavutil.mavlink.MAV_STATE_ACTIVE, mavutil.mavlink.MAV_STATE_STANDBY
    assert [m.system_status for m in msgs] == [active if a else standby for a in in_air]
    assert {(m.type, m.autopilot, m.mavlink_version) for m in msgs} == {(1, 3, 3)}
    assert all(m.base_mode & mavutil.mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED for m in msgs)


def test_extended_sys_state_follows_landed_state(readback: Readback) -> None:
    r = readback.record
    msgs = readback.of("EXTENDED_SYS_STATE")
    t = periodic(r, r.extended_sys_state_rate)
    assert_allclose([autopilot_time(m) for m in msgs], t, rtol=0, atol=STAMP_TOL)
    landed = [m.landed_state for m in msgs]
    assert landed == [state(r.landed_state, ti) for ti in t]
    assert set(landed) == {1, 2, 3, 4}
    assert {m.vtol_state for m in msgs} == {0}


# --------------------------------------------------------------------------------------------
# errors and atomic writes


@needs_pymavlink
def test_missing_directory_leaves_nothing(tmp_path: Path) -> None:
    target = tmp_path / "no" / "such" / "dir" / "flight.tlog"
    with pytest.raises(TelemetryError, match=r"flight\.tlog"):
        write_tlog(target, make_record("scaled"))
    with pytest.raises(TelemetryError, match=r"flight\.csv"):
        write_csv(target.with_suffix(".csv"), make_record("scaled"))
    assert list(tmp_path.iterdir()) == []


@needs_pymavlink
def test_failed_write_keeps_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "flight.tlog"
    target.write_bytes(b"previous log")
    record = make_record("scaled")
    huge = dict(record.attitude.values)
    huge["roll"] = np.full(len(record.attitude), 1e39)  # beyond float32: fails while packing
    bad = dataclasses.replace(record, attitude=Channel(record.attitude.t, huge))
    with pytest.raises(TelemetryError, match="ATTITUDE"):
        write_tlog(target, bad)
    assert target.read_bytes() == b"previous log"
    assert [p.name for p in tmp_path.iterdir()] == ["flight.tlog"]


@needs_pymavlink
def test_directory_as_path(tmp_path: Path) -> None:
    with pytest.raises(TelemetryError, match=re.escape(str(tmp_path))):
        write_tlog(tmp_path, make_record("scaled"))
    assert list(tmp_path.iterdir()) == []


@needs_pymavlink
def test_nan_in_an_integer_field(tmp_path: Path) -> None:
    record = make_record("scaled")
    values = dict(record.position.values)
    values["lat"] = values["lat"].copy()
    values["lat"][2] = np.nan
    bad = dataclasses.replace(record, position=Channel(record.position.t, values))
    with pytest.raises(TelemetryError, match=r"GLOBAL_POSITION_INT\.lat.*sample 2"):
        write_tlog(tmp_path / "flight.tlog", bad)
    assert list(tmp_path.iterdir()) == []


@needs_pymavlink
@pytest.mark.parametrize(
    ("streams", "imu_message", "match"),
    [
        (["SCALED_IMU2.zacc", "SCALED_IMU2.zacc"], "SCALED_IMU", "share"),
        (["NAMED_VALUE_FLOAT:GEAR_N", "NAMED_VALUE_FLOAT:GEAR_N"], "SCALED_IMU", "share"),
        (["HIGHRES_IMU.zacc"], "HIGHRES_IMU", "id 0"),
    ],
)
def test_conflicting_streams(tmp_path: Path, streams: list[str], imu_message: str, match: str) -> None:
    record = make_record("scaled")
    accelerometers = [(StreamSpec.parse(s, 200.0), _accelerometer(_grid(200.0), False)) for s in streams]
    bad = dataclasses.replace(record, imu_message=imu_message, accelerometers=accelerometers)
    with pytest.raises(TelemetryError, match=match):
        write_tlog(tmp_path / "flight.tlog", bad)


@needs_pymavlink
def test_declared_rate_must_match_the_channel(tmp_path: Path) -> None:
    record = make_record("scaled")
    bad = dataclasses.replace(
        record, accelerometers=[(StreamSpec.parse("SCALED_IMU2.zacc", 100.0), _accelerometer(_grid(200.0), False))]
    )
    with pytest.raises(TelemetryError, match="100 Hz"):
        write_tlog(tmp_path / "flight.tlog", bad)


# --------------------------------------------------------------------------------------------
# records


@pytest.mark.parametrize(
    ("text", "message", "field"),
    [
        ("SCALED_IMU2.zacc", "SCALED_IMU2", "zacc"),
        ("SCALED_IMU3.zacc", "SCALED_IMU3", "zacc"),
        ("HIGHRES_IMU.zacc", "HIGHRES_IMU", "zacc"),
        ("NAMED_VALUE_FLOAT:GEAR_N", "NAMED_VALUE_FLOAT", "GEAR_N"),
        ("NAMED_VALUE_FLOAT:ABCDEFGHIJ", "NAMED_VALUE_FLOAT", "ABCDEFGHIJ"),
    ],
)
def test_stream_spec_parse(text: str, message: str, field: str) -> None:
    spec = StreamSpec.parse(text, 200.0)
    assert (spec.message, spec.field, spec.rate) == (message, field, 200.0)
    assert str(spec) == text


@pytest.mark.parametrize(
    "text",
    [
        "SCALED_IMU2.xacc",
        "SCALED_IMU.zacc",
        "ATTITUDE.roll",
        "NAMED_VALUE_FLOAT:",
        "NAMED_VALUE_FLOAT:ABCDEFGHIJK",
        "NAMED_VALUE_FLOAT:GEAR N",
        "GEAR_N",
        "named_value_float:GEAR_N",
    ],
)
def test_stream_spec_parse_rejects(text: str) -> None:
    with pytest.raises(TelemetryError) as info:
        StreamSpec.parse(text, 200.0)
    assert repr(text) in str(info.value)
    assert "NAMED_VALUE_FLOAT:<name" in str(info.value)  # the accepted forms


def test_stream_spec_needs_a_positive_rate() -> None:
    with pytest.raises(TelemetryError, match="rate"):
        StreamSpec.parse("SCALED_IMU2.zacc", 0.0)


def test_channel_validation() -> None:
    with pytest.raises(SignalError, match="increasing"):
        Channel(np.array([0.0, 0.2, 0.1]), {})
    with pytest.raises(SignalError, match="3 samples"):
        Channel(np.array([0.0, 0.1]), {"acc": np.zeros(3)})
    with pytest.raises(SignalError, match="negative"):
        Channel(np.array([-0.1, 0.1]), {})


def test_record_validation() -> None:
    record = make_record("scaled")
    with pytest.raises(SignalError, match="armed starts"):
        dataclasses.replace(record, armed=[(T0 + 1.0, True)])
    with pytest.raises(SignalError, match="lacks"):
        dataclasses.replace(record, imu=Channel(record.imu.t, {"zacc": record.imu.values["zacc"]}))
    with pytest.raises(ParameterError, match="imu_message"):
        dataclasses.replace(record, imu_message="RAW_IMU")


# --------------------------------------------------------------------------------------------
# CSV


def read_csv(path: Path) -> tuple[list[str], dict[str, np.ndarray]]:
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    header = rows[0]
    columns = {name: np.array([float(row[i]) for row in rows[1:]]) for i, name in enumerate(header)}
    return header, columns


def test_csv_columns_and_values(tmp_path: Path) -> None:
    record = make_record("scaled")
    path = write_csv(tmp_path / "flight.csv", record)
    assert path == tmp_path / "flight.csv"
    assert [p.name for p in tmp_path.iterdir()] == ["flight.csv"]  # no temporary left
    header, col = read_csv(path)
    assert header == [
        "t_s",
        "utc_s",
        "armed",
        "mode",
        "landed_state",
        *(f"att_{k}_rad" for k in ("roll", "pitch", "yaw")),
        *(f"att_{k}_radps" for k in ("rollspeed", "pitchspeed", "yawspeed")),
        "pos_lat_deg",
        "pos_lon_deg",
        "pos_alt_m",
        "pos_relative_alt_m",
        "pos_vx_mps",
        "pos_vy_mps",
        "pos_vz_mps",
        "pos_hdg_rad",
        "hud_airspeed_mps",
        "hud_groundspeed_mps",
        "hud_heading_deg",
        "hud_throttle_frac",
        "hud_alt_m",
        "hud_climb_mps",
        *(f"imu_{k}_mps2" for k in ("xacc", "yacc", "zacc")),
        *(f"imu_{k}_radps" for k in ("xgyro", "ygyro", "zgyro")),
        "gear_SCALED_IMU2_mps2",
        "gear_SCALED_IMU3_mps2",
        "gear_GEAR_N_mps2",
    ]
    t = col["t_s"]
    channels = [record.attitude, record.position, record.vfr_hud, record.imu] + [c for _, c in record.accelerometers]
    union = sorted({float(x) for c in channels for x in c.t})
    assert_array_equal(t, union)  # one row per distinct sample time, exactly (repr round trip)
    assert_allclose(col["utc_s"], BOOT + t, rtol=0, atol=1e-6)
    assert col["armed"].tolist() == [state(record.armed, x) for x in t]
    assert col["mode"].tolist() == [state(record.mode, x) for x in t]
    assert col["landed_state"].tolist() == [state(record.landed_state, x) for x in t]

    # each sample appears unchanged in the row of its own time (float repr reads back exactly)
    rows = np.searchsorted(t, record.imu.t)
    assert_array_equal(col["imu_zacc_mps2"][rows], record.imu.values["zacc"])
    rows = np.searchsorted(t, record.position.t)
    assert_array_equal(col["pos_hdg_rad"][rows], record.position.values["hdg"])  # NaN included
    _, gear = record.accelerometers[1]
    rows = np.searchsorted(t, gear.t)
    assert_array_equal(col["gear_SCALED_IMU3_mps2"][rows], gear.values["acc"])
    assert np.nanmax(col["gear_SCALED_IMU2_mps2"]) == IMPACT  # no clipping in the CSV: SI floats

    # a channel's column is NaN in every other row: no held copies that would read back as samples
    own = np.zeros(t.size, dtype=bool)
    own[np.searchsorted(t, gear.t)] = True
    assert (~own).any()
    assert np.all(np.isnan(col["gear_SCALED_IMU3_mps2"][~own]))
    assert np.isfinite(col["gear_SCALED_IMU3_mps2"][own]).all()
    own_pos = np.isin(t, record.position.t)
    assert np.all(np.isnan(col["pos_lat_deg"][~own_pos])) and np.isfinite(col["pos_lat_deg"][own_pos]).all()


def test_csv_replaces_atomically(tmp_path: Path) -> None:
    target = tmp_path / "flight.csv"
    target.write_text("old")
    write_csv(target, make_record("highres"))
    header, col = read_csv(target)
    assert "gear_GEAR_L_mps2" in header and "imu_zacc_mps2" in header
    assert np.nanmax(col["gear_GEAR_L_mps2"]) == IMPACT
    assert [p.name for p in tmp_path.iterdir()] == ["flight.csv"]
