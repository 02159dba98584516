"""Tests of gearmon.telemetry.readers on the eight real public logs, our own tlogs, and damaged files.

The real logs are those of ``../shared/logs`` (README.md there: what is known about each); the
expected figures below cite that README. Message counts are checked against pymavlink's plain,
unfiltered reading of the same file. Tolerances are the quantisation of each MAVLink field.
"""

from __future__ import annotations

import collections
import tempfile
from pathlib import Path

import damaged_logs as dmg  # the damage helpers beside the tests
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose, assert_array_equal

from gearmon.core.errors import TelemetryError
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.telemetry import Channel, FlightRecord, StreamSpec, write_csv, write_tlog
from gearmon.telemetry.readers import LogData, detect_format, read_log
from gearmon.telemetry.records import state_at

LOGS = Path(__file__).resolve().parents[1].parent / "shared" / "logs"
needs_logs = pytest.mark.skipif(not LOGS.is_dir(), reason=f"the real flight logs are not at {LOGS} (../shared/logs)")

JOEY = "joeydouglas_2014-10-18_20-04-24.bin"
JOEY_SHORT = "joeydouglas_2014-10-18_21-12-23.bin"
BEAST = "beastayyg_sample.bin"
DISCUSS = "discuss_log_0039_mechanical_failure.bin"
DRONEKIT = "dronekit_flight_replay_flight.tlog"
VTOL = "uavlogviewer_vtol.tlog"
ULOG = "pyulog_sample_px4_events.ulg"
METHODIC = "methodic_backend_log_80k.bin"

#: README.md of ../shared/logs: format, duration [s], IMU stream and its rate [Hz].
README = {
    JOEY: ("dataflash", 332.0, "IMU[1]", 50.0),
    JOEY_SHORT: ("dataflash", 20.0, "IMU[0]", 50.0),
    BEAST: ("dataflash", 781.0, "IMU[1]", 25.0),
    DISCUSS: ("dataflash", 116.0, "IMU[0]", 25.0),
    VTOL: ("tlog", 208.0, "SCALED_IMU2", 4.0),
    DRONEKIT: ("tlog", None, "SCALED_IMU2", 2.9),
    ULOG: ("ulog", 31.0, "sensor_combined", 250.0),
    METHODIC: ("dataflash", 0.4, "IMU[0]", None),
}

_CACHE: dict[str, LogData] = {}


def real(name: str) -> LogData:
    if name not in _CACHE:
        _CACHE[name] = read_log(LOGS / name)
    return _CACHE[name]


# --------------------------------------------------------------------------------------------
# the real logs


@needs_logs
@pytest.mark.parametrize("name", sorted(README))
def test_real_log_format_duration_rate(name: str) -> None:
    fmt, duration, stream, rate = README[name]
    log = real(name)
    assert log.format == fmt
    if duration is not None:
        assert log.duration == pytest.approx(duration, abs=max(0.05 * duration, 0.1))
    assert stream in log.streams, sorted(log.streams)
    if rate is not None:
        assert log.streams[stream].rate() == pytest.approx(rate, rel=0.05)
    assert np.all(np.isfinite(log.streams[stream].t))


@needs_logs
@pytest.mark.parametrize("name", [JOEY, BEAST, DISCUSS])
def test_dataflash_instances_and_events(name: str) -> None:
    log = real(name)
    imu0, imu1 = log.streams["IMU[0]"], log.streams["IMU[1]"]
    assert len(imu0) == len(imu1)
    # at rest the vertical specific force is -g (already m/s^2 in DataFlash)
    assert np.median(imu0.fields["AccZ"]) == pytest.approx(-STANDARD_GRAVITY, abs=1.0)
    events = log.streams["EV"].fields["Id"].astype(int).tolist()
    assert 18 in events and 11 in events  # LAND_COMPLETE, DISARMED
    assert log.segments == 1


@needs_logs
def test_joeydouglas_touchdown_before_land_complete() -> None:
    """README: AccZ about -30 m/s^2 about 2.4 s before EV 18."""
    log = real(JOEY)
    ev = log.streams["EV"]
    t11 = ev.t[ev.fields["Id"] == 11][-1]
    t18 = ev.t[(ev.fields["Id"] == 18) & (ev.t <= t11)][-1]  # the LAND_COMPLETE before the disarm
    imu = log.streams["IMU[0]"]
    window = (imu.t > t18 - 5.0) & (imu.t < t18)
    i = np.argmin(imu.fields["AccZ"][window])
    assert imu.fields["AccZ"][window][i] == pytest.approx(-30.0, abs=6.0)
    assert t18 - imu.t[window][i] == pytest.approx(2.4, abs=0.5)


@needs_logs
def test_dronekit_reboot_and_crc_failures() -> None:
    """README: one reboot (time_boot_ms restarts near 279 s), 1314 CRC failures all on id 142, seven arm cycles."""
    log = real(DRONEKIT)
    assert log.bad_packets == 1314
    assert any("1314 on id 142" in w for w in log.warnings)
    assert log.segments == 2
    att = log.streams["ATTITUDE"]
    assert att.t[att.segment == 0].max() == pytest.approx(279.0, abs=1.0)
    assert att.t[att.segment == 1].min() < 20.0
    assert np.all(np.diff(att.segment) >= 0)
    armed = log.streams["HEARTBEAT"].fields["armed"]
    assert int(np.sum(np.diff(armed) > 0)) == 7
    alt = log.streams["GLOBAL_POSITION_INT"].fields["relative_alt"]
    assert 5.0 < alt.max() < 20.0  # flights of 5-13 m, in metres


@needs_logs
def test_vtol_land_complete_text() -> None:
    log = real(VTOL)
    texts = log.streams["STATUSTEXT"].fields["text"].tolist()
    assert any("Land complete" in t for t in texts), texts
    assert log.segments == 1  # a burst of late messages is not a reboot


@needs_logs
def test_ulog_land_detected() -> None:
    """README: vehicle_land_detected.landed 0 -> 1 at about +28 s."""
    log = real(ULOG)
    land = log.streams["vehicle_land_detected"]
    start = log.streams["sensor_combined"].t[0]
    landed = land.fields["landed"]
    rise = np.flatnonzero((landed[1:] == 1) & (landed[:-1] == 0)) + 1
    assert rise.size >= 1
    assert land.t[rise[-1]] - start == pytest.approx(28.0, abs=2.0)


@needs_logs
def test_methodic_truncated_with_instance_field() -> None:
    log = real(METHODIC)
    assert any("truncated" in w for w in log.warnings)
    assert {"IMU[0]", "IMU[1]"} <= set(log.streams)
    assert log.bad_packets == 0


def _pymavlink_counts(path: Path) -> collections.Counter[str]:
    mavutil = pytest.importorskip("pymavlink.mavutil")
    conn = mavutil.mavlink_connection(str(path))
    counts: collections.Counter[str] = collections.Counter()
    while (msg := conn.recv_msg()) is not None:
        kind = msg.get_type()
        if kind == "HEARTBEAT" and (msg.type == 6 or msg.autopilot == 8):
            kind = "HEARTBEAT(GCS)"
        counts[kind] += 1
    conn.close()
    return counts


@needs_logs
@pytest.mark.parametrize("name", [JOEY_SHORT, METHODIC, VTOL, DRONEKIT, JOEY])
def test_counts_equal_unfiltered_pymavlink(name: str) -> None:
    """Never lose a message that pymavlink's unfiltered reading finds (typed recv_match may not)."""
    theirs = _pymavlink_counts(LOGS / name)
    log = real(name)
    ours: collections.Counter[str] = collections.Counter()
    for stream, s in log.streams.items():
        base = stream.split("[", 1)[0].split(":", 1)[0]
        if base == "IMU" and "IMU2" in theirs:  # old logs: IMU, IMU2 are IMU[0], IMU[1]
            base = {"IMU[0]": "IMU", "IMU[1]": "IMU2", "IMU[2]": "IMU3"}[stream]
        if base.startswith("BAT_"):  # the batch sampler's streams: 32 samples per ISBD block (none dropped)
            ours["ISBD"] += len(s) // 32
            continue
        ours[base] += len(s)
    assert ours, "nothing decoded"
    for kind, count in ours.items():
        assert count == theirs[kind], kind
    if log.format == "tlog":
        assert log.bad_packets == theirs["BAD_DATA"]


# --------------------------------------------------------------------------------------------
# our own logs: values back within their quantisation


def make_record() -> FlightRecord:
    """A 3 s flight from t = 5 s: sines on every channel, armed at 5.5 s, airborne from 6 s."""
    g = STANDARD_GRAVITY

    def grid(rate: float) -> np.ndarray:
        return 5.0 + np.arange(round(3.0 * rate)) / rate

    def sines(t: np.ndarray, spec: dict[str, tuple[float, float]]) -> dict[str, np.ndarray]:
        return {k: off + amp * np.sin(2 * np.pi * 0.5 * (i + 1) * t) for i, (k, (off, amp)) in enumerate(spec.items())}

    t_att, t_pos, t_imu = grid(50.0), grid(10.0), grid(100.0)
    attitude = Channel(
        t_att,
        sines(t_att, {k: (0.0, 0.3) for k in ("roll", "pitch", "yaw", "rollspeed", "pitchspeed", "yawspeed")}),
    )
    pos = sines(t_pos, {"lat": (44.4, 1e-3), "lon": (26.1, 1e-3), "alt": (120.0, 5.0), "relative_alt": (20.0, 5.0)})
    pos |= sines(t_pos, {"vx": (3.0, 1.0), "vy": (-1.0, 1.0), "vz": (0.0, 2.0)}) | {"hdg": np.full(t_pos.size, 1.0)}
    hud = sines(t_pos, {"airspeed": (20.0, 1.0), "groundspeed": (19.0, 1.0), "heading": (90.0, 10.0)})
    hud |= sines(t_pos, {"throttle": (0.5, 0.2), "alt": (120.0, 5.0), "climb": (0.0, 2.0)})
    imu = Channel(
        t_imu,
        sines(t_imu, {"xacc": (0.0, 1.0), "yacc": (0.0, 1.0), "zacc": (-g, 3.0)})
        | sines(t_imu, {"xgyro": (0.0, 0.2), "ygyro": (0.0, 0.2), "zgyro": (0.0, 0.2)}),
    )
    gear = Channel(t_imu, {"acc": -g + 5.0 * np.sin(2 * np.pi * 3.0 * t_imu)})
    return FlightRecord(
        boot_time_utc=1.7e9,
        system_id=1,
        component_id=1,
        vehicle_type=1,
        attitude=attitude,
        position=Channel(t_pos, pos),
        vfr_hud=Channel(t_pos, hud),
        imu=imu,
        imu_message="SCALED_IMU",
        accelerometers=[(StreamSpec("NAMED_VALUE_FLOAT", "GEAR_N", 100.0), gear)],
        armed=[(0.0, False), (5.5, True)],
        mode=[(0.0, 0)],
        landed_state=[(0.0, 1), (6.0, 2)],
    )


@pytest.fixture(scope="module")
def record() -> FlightRecord:
    return make_record()


@pytest.fixture(scope="module")
def synthetic_tlog(record: FlightRecord, tmp_path_factory: pytest.TempPathFactory) -> Path:
    pytest.importorskip("pymavlink")
    path = tmp_path_factory.mktemp("tlog") / "flight.tlog"
    write_tlog(path, record)
    return path


def test_synthetic_tlog_round_trip(record: FlightRecord, synthetic_tlog: Path) -> None:
    log = read_log(synthetic_tlog)
    assert log.format == "tlog" and log.bad_packets == 0 and log.segments == 1
    half_ms, half_mg = 0.5e-3, 0.5 * STANDARD_GRAVITY / 1000
    att = log.streams["ATTITUDE"]
    assert_allclose(att.t, record.attitude.t, atol=half_ms, rtol=0)
    assert_allclose(att.fields["roll"], record.attitude.values["roll"], rtol=1e-6, atol=1e-7)  # float32
    gpi = log.streams["GLOBAL_POSITION_INT"]
    for key, half in {"alt": 0.5e-3, "relative_alt": 0.5e-3, "vz": 0.5e-2, "lat": 0.5e-7, "lon": 0.5e-7}.items():
        assert_allclose(gpi.fields[key], record.position.values[key], atol=half * (1 + 1e-6), rtol=0, err_msg=key)
    imu = log.streams["SCALED_IMU"]
    assert_allclose(imu.fields["zacc"], record.imu.values["zacc"], atol=half_mg * (1 + 1e-6), rtol=0)
    assert_allclose(imu.fields["xgyro"], record.imu.values["xgyro"], atol=0.5e-3 * (1 + 1e-6), rtol=0)
    gear = log.streams["NAMED_VALUE_FLOAT:GEAR_N"]
    assert_allclose(gear.fields["value"], record.accelerometers[0][1].values["acc"], rtol=1e-6, atol=1e-6)
    ess = log.streams["EXTENDED_SYS_STATE"]
    assert_array_equal(ess.fields["landed_state"], state_at(record.landed_state, ess.t))
    hb = log.streams["HEARTBEAT"]  # no clock of its own: the time of the record before it (NaN if none)
    known = np.isfinite(hb.t)
    assert known[1:].all()
    assert_array_equal(hb.fields["armed"][known], state_at(record.armed, hb.t[known]))


def test_messages_filter_and_named_value(synthetic_tlog: Path) -> None:
    log = read_log(synthetic_tlog, {"ATTITUDE": ["roll"], "NAMED_VALUE_FLOAT:GEAR_N": [], "NOPE": []})
    assert set(log.streams) == {"ATTITUDE", "NAMED_VALUE_FLOAT:GEAR_N"}
    assert list(log.streams["ATTITUDE"].fields) == ["roll"]
    assert any("NOPE" in w for w in log.warnings)
    with pytest.raises(TelemetryError, match="messages"):
        read_log(synthetic_tlog, {"ATTITUDE": "roll"})


def test_csv_round_trip(record: FlightRecord, tmp_path: Path) -> None:
    path = write_csv(tmp_path / "flight.csv", record)
    log = read_log(path)
    assert log.format == "csv"
    att = log.streams["ATTITUDE"]  # exactly its own samples, from the rows of their times
    assert_array_equal(att.t, record.attitude.t)
    assert_array_equal(att.fields["roll"], record.attitude.values["roll"])
    assert "gear:GEAR_N" in log.streams


# --------------------------------------------------------------------------------------------
# detection and damaged files


def test_detection_by_content_not_extension(synthetic_tlog: Path, tmp_path: Path) -> None:
    renamed = tmp_path / "flight.bin"
    renamed.write_bytes(synthetic_tlog.read_bytes())
    assert read_log(renamed).format == "tlog"
    assert detect_format(b"ULog\x01\x12\x35\x01") == "ulog"
    assert detect_format(b"t_s,utc_s\n") == "csv"
    assert detect_format(b"hello world, this is text") is None


@needs_logs
def test_ulog_renamed_bin_is_ulog(tmp_path: Path) -> None:
    path = tmp_path / "x.bin"
    path.write_bytes((LOGS / ULOG).read_bytes())
    log = read_log(path)
    assert log.format == "ulog" and "sensor_combined" in log.streams


@pytest.mark.parametrize("content", [b"", b"\x00" * 1000, b"not a log at all\n" * 20, bytes(range(256)) * 4])
def test_empty_and_garbage_raise_one_error(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "bad.tlog"
    path.write_bytes(content)
    with pytest.raises(TelemetryError, match=str(path.name)):
        read_log(path)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(TelemetryError, match="cannot read"):
        read_log(tmp_path / "absent.bin")


@needs_logs
@pytest.mark.parametrize("name", [JOEY_SHORT, VTOL, METHODIC, ULOG])
@pytest.mark.parametrize("fraction", [0.13, 0.5, 0.999])
def test_truncated_copy(tmp_path: Path, name: str, fraction: float) -> None:
    data = (LOGS / name).read_bytes()
    path = tmp_path / name
    path.write_bytes(data[: int(len(data) * fraction)])
    log = read_log(path)
    whole = real(name)
    assert log.format == whole.format
    assert any("truncated" in w for w in log.warnings) or log.bad_packets >= whole.bad_packets
    for stream, s in log.streams.items():
        assert len(s) <= len(whole.streams[stream])


@needs_logs
@pytest.mark.parametrize("name", [JOEY_SHORT, VTOL])
@pytest.mark.parametrize("splices", [5, 300])
def test_spliced_random_bytes(tmp_path: Path, name: str, splices: int) -> None:
    data = bytearray((LOGS / name).read_bytes())
    rng = np.random.default_rng(3)
    for at in sorted(rng.integers(len(data) // 4, len(data), splices).tolist(), reverse=True):
        data[at:at] = rng.integers(0, 256, 37, dtype=np.uint8).tobytes()
    path = tmp_path / name
    path.write_bytes(bytes(data))
    log = read_log(path)
    whole = real(name)
    assert any("skipped" in w for w in log.warnings), log.warnings
    assert log.bad_packets >= 1
    kept = sum(len(s) for s in log.streams.values())
    total = sum(len(s) for s in whole.streams.values())
    assert total - 3 * splices <= kept <= total  # each splice costs the record it hits, maybe its neighbour


def _small_logs() -> list[bytes]:
    logs = []
    if LOGS.is_dir():
        logs.append((LOGS / JOEY_SHORT).read_bytes()[:6000])
        logs.append((LOGS / VTOL).read_bytes()[:6000])
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "small.tlog"
        write_tlog(path, make_record())
        logs.append(path.read_bytes()[:6000])
    return logs


SMALL = _small_logs()


@settings(max_examples=400, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(
    which=st.integers(0, len(SMALL) - 1),
    edits=st.lists(
        st.tuples(st.integers(0, 5999), st.integers(0, 255), st.sampled_from(["set", "insert", "delete"])), max_size=8
    ),
    cut=st.integers(0, 6000),
)
def test_fuzz_only_telemetry_errors(which: int, edits: list[tuple[int, int, str]], cut: int) -> None:
    data = bytearray(SMALL[which][: max(cut, 1)])
    for at, value, op in edits:
        at = at % (len(data) + 1)
        if op == "set" and at < len(data):
            data[at] = value
        elif op == "insert":
            data[at:at] = bytes([value])
        elif at < len(data):
            del data[at]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "fuzz.bin"
        path.write_bytes(bytes(data))
        try:
            log = read_log(path)
        except TelemetryError:
            return
    assert log.format in ("tlog", "dataflash", "ulog", "csv")
    for s in log.streams.values():
        assert all(v.shape[:1] == s.t.shape for v in s.fields.values())
        assert s.segment.shape == s.t.shape


@needs_logs
def test_damaged_ulog_reads_or_raises(tmp_path: Path) -> None:
    """pyulog can loop forever on some corrupt files (seeking back past a short read): bounded here."""
    original = (LOGS / ULOG).read_bytes()[:200_000]
    rng = np.random.default_rng(1)  # the first of these cases made pyulog loop
    path = tmp_path / "damaged.ulg"
    outcomes = []
    for _ in range(12):
        data = bytearray(original)
        for _ in range(int(rng.integers(0, 20))):
            op, at = int(rng.integers(3)), int(rng.integers(0, len(data) + 1))
            if op == 0 and at < len(data):
                data[at] = int(rng.integers(256))
            elif op == 1:
                data[at:at] = rng.integers(0, 256, int(rng.integers(1, 40)), dtype=np.uint8).tobytes()
            elif at < len(data):
                del data[at : at + int(rng.integers(1, 40))]
        path.write_bytes(bytes(data[: int(rng.integers(1, len(data) + 1))]))
        try:
            outcomes.append(read_log(path).format)
        except TelemetryError as exc:
            outcomes.append(str(exc))
    assert len(outcomes) == 12


# --------------------------------------------------------------------------------------------
# logs as they come: leading garbage, partial frames, foreign headers and blocks (issue 17)
#
# Every expected count comes from pymavlink's reading of the clean file (where each frame or
# record starts and ends) and the known damage (tests/damaged_logs.py): what the damage falls
# inside is destroyed, everything else must be read; pymavlink's reading of the damaged file
# itself is the second reference.

#: Whether each DataFlash log names its IMU instances the old way (IMU, IMU2) for pymavlink.
OLD_IMU = {JOEY: True, JOEY_SHORT: True, BEAST: True, DISCUSS: True, METHODIC: False}


def _dataflash_frame(type_id: int, name: bytes, fmt: bytes, columns: bytes) -> bytes:
    """One DataFlash FMT record defining ``type_id``: A3 95 80, Type, Length, Name[4], Format[16], Columns[64]."""
    sizes = {"B": 1, "f": 4, "I": 4, "n": 4, "N": 16, "Z": 64}
    length = 3 + sum(sizes[c] for c in fmt.decode())
    return b"\xa3\x95\x80" + bytes([type_id, length]) + name.ljust(4, b"\0") + fmt.ljust(16, b"\0") + columns.ljust(64, b"\0")


def test_detection_of_dataflash_needs_a_run_of_records() -> None:
    """A DataFlash log is recognised by SYNC_RUN consecutive FMT-defined records, wherever they start."""
    from gearmon.telemetry.readers import SYNC_RUN

    fmts = b"".join(
        _dataflash_frame(t, n, f, c)
        for t, n, f, c in [
            (128, b"FMT", b"BBnNZ", b"Type,Length,Name,Format,Columns"),
            (129, b"IMU", b"Iffffff", b"TimeMS,GyrX,GyrY,GyrZ,AccX,AccY,AccZ"),
            (130, b"EV", b"IB", b"TimeMS,Id"),
            (131, b"CTUN", b"Iff", b"TimeMS,Alt,CRt"),
        ]
    )
    assert SYNC_RUN == 4  # the four FMT records above are one run
    assert detect_format(fmts) == "dataflash"
    assert detect_format(fmts[:89]) == "dataflash"  # a shorter run that ends the file
    assert detect_format(dmg.random_bytes(1, 300) + fmts) == "dataflash"  # after leading garbage
    assert detect_format(b"\xa3\x95\x80\x80") is None  # a bare header is no record
    assert detect_format(b"\xa3\x95" * 200) is None


@needs_logs
@pytest.mark.parametrize("name", [VTOL, DRONEKIT])
@pytest.mark.parametrize("damage", ["cut into a frame", "garbage then a partial frame", "damaged frames first"])
def test_tlog_with_a_bad_start(tmp_path: Path, name: str, damage: str) -> None:
    """A tlog whose first bytes are not a stamp plus a frame: read from its first run of valid frames,
    every frame pymavlink finds there read, the skipped bytes named in a warning."""
    data = (LOGS / name).read_bytes()
    units = dmg.tlog_units(LOGS / name)
    if damage == "cut into a frame":  # the recording began 37 bytes into the log
        cut, prefix = 37, b""
    elif damage == "garbage then a partial frame":  # 100 random bytes, then the log from byte 1000
        cut, prefix = 1000, dmg.random_bytes(17, 100)
    else:  # the first three frames each with one payload byte changed: their CRCs fail
        cut, prefix = 0, b""
    damaged = bytearray(prefix + data[cut:])
    broken = units[:3] if damage == "damaged frames first" else []
    for u in broken:
        damaged[u.start + 8 + 6] ^= 0x55  # the first payload byte (MAVLink 1: 6 header bytes after the magic)
    path = tmp_path / "damaged.tlog"
    path.write_bytes(bytes(damaged))
    log = read_log(path)
    assert log.format == "tlog"
    # the first frame that survives: the first CRC-valid one (not BAD_DATA to pymavlink) starting at
    # or after the cut, after the broken ones; a CRC failure before it is skipped bytes now
    first = next(u for u in units[len(broken) :] if u.start >= cut and u.kind != "BAD_DATA")
    crc_failures_gone = sum(u.kind == "BAD_DATA" for u in units if u.start < first.start)  # cut off or skipped
    skipped = len(prefix) + first.start - cut
    assert skipped > 0
    assert any(f"skipped {skipped} bytes that are not MAVLink frames ({skipped} at byte 0" in w for w in log.warnings), (
        log.warnings
    )
    kept = [u for u in units[len(broken) :] if u.start >= cut]
    expected = collections.Counter(u.kind for u in kept)
    ours = dmg.gearmon_counts(log.streams, old_instances=False)
    theirs = dmg.pymavlink_counts(path)
    assert theirs is not None
    for kind, count in ours.items():
        assert count == expected[kind], kind  # every frame after the damage, none lost
        # pymavlink reads the damaged file too, but its own resynchronisation (it takes 8 bytes
        # where it stands for a stamp) can cost it the first good frame after the bad start
        assert 0 <= count - theirs[kind] <= 1, kind
    # the one skipped run at the start, in place of the CRC failures cut off or skipped with it
    assert log.bad_packets == whole_bad_packets(name) - crc_failures_gone + 1


def whole_bad_packets(name: str) -> int:
    """The clean log's bad packets (CRC failures), all after its first frames."""
    return real(name).bad_packets


@needs_logs
@pytest.mark.parametrize("name", [JOEY, BEAST, DISCUSS, JOEY_SHORT])
def test_dataflash_in_a_transfer_framing(tmp_path: Path, name: str) -> None:
    """A 64-byte foreign header and a 44-byte foreign block every 4 KiB: every record the framing
    did not fall into is read (pymavlink's clean reading), at most one record per block fewer
    than pymavlink reads of the damaged file, and the skipped bytes named in a warning."""
    data = (LOGS / name).read_bytes()
    framed, offsets = dmg.transfer_framing(data, seed=4)
    path = tmp_path / "framed.bin"
    path.write_bytes(framed)
    log = read_log(path)
    assert log.format == "dataflash"
    theirs = dmg.pymavlink_counts(path)
    expected = dmg.expected_counts(dmg.dataflash_units(LOGS / name), offsets, theirs, dataflash=True)
    ours = dmg.gearmon_counts(log.streams, OLD_IMU[name])
    assert ours
    for kind, count in ours.items():
        assert count == expected[kind], kind
        # pymavlink decodes the record a block falls into (its fields then partly foreign): one more
        # per block at most, where pymavlink reads the framed file at all (beast's makes it raise)
        assert theirs is None or 0 <= theirs[kind] - count <= len(offsets), kind
    assert any(
        w.startswith("skipped ") and "not DataFlash records (" in w and f"{dmg.FOREIGN_HEADER} at byte 0" in w
        for w in log.warnings
    )
    total = int(next(w for w in log.warnings if w.startswith("skipped ")).split()[1])
    assert total >= dmg.FOREIGN_HEADER + dmg.FOREIGN_BLOCK * (len(offsets) - 1)
    assert log.bad_packets >= len(offsets)  # each foreign run is one resynchronisation at least


def _dataflash_source() -> tuple[bytes, list[dmg.Unit]] | None:
    if not LOGS.is_dir():
        return None
    return (LOGS / JOEY_SHORT).read_bytes(), dmg.dataflash_units(LOGS / JOEY_SHORT)


DF_SOURCE = _dataflash_source()


@needs_logs
@settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(blocks=st.lists(st.tuples(st.floats(0.0, 1.0), st.integers(1, 200), st.integers(0, 2**31 - 1)), min_size=1, max_size=8))
def test_foreign_blocks_at_random_offsets_dataflash(blocks: list[tuple[float, int, int]]) -> None:
    """Seeded random foreign blocks anywhere after the FMT records: exactly the records they do not
    fall into are read (the FMT block itself is damaged in the framing test above)."""
    assert DF_SOURCE is not None
    data, units = DF_SOURCE
    lo = next(u.start for u in units if u.kind != "FMT")
    at = [lo + round(f * (len(data) - lo)) for f, _, _ in blocks]
    damaged = dmg.insert(data, [(a, dmg.random_bytes(seed, size)) for a, (_, size, seed) in zip(at, blocks)])
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "blocks.bin"
        path.write_bytes(damaged)
        log = read_log(path)
        theirs = dmg.pymavlink_counts(path)
    expected = dmg.expected_counts(units, at, theirs, dataflash=True)
    ours = dmg.gearmon_counts(log.streams, old_instances=True)
    for kind in set(ours) | {"IMU", "IMU2", "CTUN", "ATT"}:
        assert ours[kind] == expected[kind], kind
    if any(a < len(data) for a in at):  # a block at the very end cuts nothing off
        assert any(w.startswith("skipped ") for w in log.warnings)


def _tlog_source() -> tuple[bytes, list[dmg.Unit]] | None:
    if not LOGS.is_dir():
        return None
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "head.tlog"
        path.write_bytes((LOGS / VTOL).read_bytes()[:200_000])
        units = dmg.tlog_units(path)
    end = units[-1].end  # whole frames only
    return (LOGS / VTOL).read_bytes()[:end], units


TLOG_SOURCE = _tlog_source()


@needs_logs
@settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(blocks=st.lists(st.tuples(st.floats(0.0, 1.0), st.integers(1, 200), st.integers(0, 2**31 - 1)), min_size=1, max_size=8))
def test_foreign_blocks_at_random_offsets_tlog(blocks: list[tuple[float, int, int]]) -> None:
    """Seeded random foreign blocks anywhere in a tlog, its start included: exactly the frames they
    do not fall into are read (the CRC tells a frame cut by a block), as pymavlink reads them."""
    assert TLOG_SOURCE is not None
    data, units = TLOG_SOURCE
    at = [round(f * len(data)) for f, _, _ in blocks]
    damaged = dmg.insert(data, [(a, dmg.random_bytes(seed, size)) for a, (_, size, seed) in zip(at, blocks)])
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "blocks.tlog"
        path.write_bytes(damaged)
        log = read_log(path)
    expected = dmg.expected_counts(units, at, {}, dataflash=False)
    ours = dmg.gearmon_counts(log.streams, old_instances=False)
    for kind in set(ours) | {"ATTITUDE", "SCALED_IMU2", "GLOBAL_POSITION_INT"}:
        assert ours[kind] == expected[kind], kind
    if any(a < len(data) for a in at):  # the damage is reported: skipped bytes, or a frame failing its CRC
        assert any(w.startswith("skipped ") or "fail their CRC" in w for w in log.warnings), log.warnings
