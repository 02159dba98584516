"""High-rate IMU readers (issue 25): the batch sampler's ISBH/ISBD, raw ACC/GYR, PX4's FIFO topics.

Every log here is built byte by byte with :mod:`struct` (an encoder independent of gearmon's
writer), or is a real log of ``../shared/logs`` read in place; pymavlink and pyulog are the
independent decoders. The truth of each sample time is the format's own rule, computed here:
``SampleUS + (32 seqno + i) / smp_rate`` (ISBD), ``SampleUS`` (ACC/GYR),
``timestamp_sample - (samples - 1 - i) dt`` (PX4 FIFO).
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from gearmon.pipeline.coverage import choose_imu, filter_refusal
from gearmon.pipeline.streams import cg_imu
from gearmon.telemetry.readers import read_log

LOGS = Path(__file__).resolve().parents[1].parent / "shared" / "logs"
METHODIC = LOGS / "methodic_backend_log_80k.bin"

# ----------------------------------------------------------------------------------------------
# a DataFlash encoder of our own (FMT: Type, Length, Name, Format, Columns)

_PACK = {"B": "B", "H": "H", "Q": "Q", "f": "f", "N": "16s", "a": "32h", "h": "h", "I": "I"}
_TYPES = {
    "PARM": (129, "QNf", "TimeUS,Name,Value"),
    "ISBH": (130, "QHBBHHQf", "TimeUS,N,type,instance,mul,smp_cnt,SampleUS,smp_rate"),
    "ISBD": (131, "QHHaaa", "TimeUS,N,seqno,x,y,z"),
    "ACC": (132, "QBQfff", "TimeUS,I,SampleUS,AccX,AccY,AccZ"),
    "GYR": (133, "QBQfff", "TimeUS,I,SampleUS,GyrX,GyrY,GyrZ"),
    "IMU": (134, "QBffffff", "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ"),
}


def _pack(fmt: str) -> str:
    return "<" + "".join(_PACK[c] for c in fmt)


def _fmt_records() -> bytes:
    out = b""
    for name, (typ, fmt, cols) in _TYPES.items():
        length = 3 + struct.calcsize(_pack(fmt))
        out += b"\xa3\x95\x80" + struct.pack("<BB4s16s64s", typ, length, name.encode(), fmt.encode(), cols.encode())
    return out


def _rec(name: str, *values: object) -> bytes:
    typ, fmt, _ = _TYPES[name]
    flat: list[object] = []
    for v in values:
        flat.extend(v if isinstance(v, list | tuple) else [v])
    return b"\xa3\x95" + bytes([typ]) + struct.pack(_pack(fmt), *flat)


RATE = 1000.0  # smp_rate [Hz], a float32 exactly
MUL = 208
SAMPLE_US = 5_000_000  # the first capture's first sample [us]


def _block(n: int, seqno: int, base: int) -> tuple[bytes, list[int]]:
    """ISBD ``seqno`` of batch ``n``: x counts base + 0..31, y = -x, z = 3x (int16)."""
    x = [base + i for i in range(32)]
    return _rec("ISBD", SAMPLE_US + 40_000 + 20_000 * seqno, n, seqno, x, [-v for v in x], [3 * v for v in x]), x


@pytest.fixture(scope="module")
def crafted(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[int, list[int]]]:
    """Batch 0 (accelerometer 0): blocks 0, 1, 1 (repeated), 3 (2 dropped); batch 1 (accelerometer 3,
    the post-filter copy with INS_LOG_BAT_OPT 4): block 0; an orphan block of batch 7; raw ACC/GYR."""
    data = _fmt_records()
    for name, value in (("INS_LOG_BAT_OPT", 4.0), ("INS_ACCEL_FILTER", 20.0), ("INS_GYRO_FILTER", 20.0)):
        data += _rec("PARM", 0, name.encode(), value)
    data += _rec("ISBH", SAMPLE_US + 39_000, 0, 0, 0, MUL, 128, SAMPLE_US, RATE)
    written: dict[int, list[int]] = {}
    for seqno, base in ((0, 100), (1, 1000), (1, 1000), (3, -3000)):
        block, x = _block(0, seqno, base)
        data += block
        written[seqno] = x
    data += _rec("ISBH", SAMPLE_US + 200_000, 1, 0, 3, MUL, 32, SAMPLE_US + 150_000, RATE)
    data += _block(1, 0, 7)[0]
    data += _block(7, 0, 9)[0]  # no ISBH 7
    for k in range(4):  # raw IMU: logged 700 us after each sample
        sample = SAMPLE_US + 1000 * k
        data += _rec("ACC", sample + 700, 0, sample, 0.5 * k, 0.0, -9.8)
        data += _rec("GYR", sample + 700, 0, sample, 0.01 * k, -0.01 * k, 0.0)
        data += _rec("IMU", sample + 900, 0, 0.0, 0.0, 0.0, 0.0, 0.0, -9.8)
    path = tmp_path_factory.mktemp("isb") / "crafted.bin"
    path.write_bytes(data)
    return path, written


def test_batch_blocks_at_their_sample_times_and_values(crafted):
    """Each sample at SampleUS + (32 seqno + i) / smp_rate and worth raw / mul, exactly (both are
    float64 of the same integers); the repeated block read once, the dropped seqno a hole."""
    path, written = crafted
    log = read_log(path)
    acc = log.streams["BAT_ACC[0]"]
    seqnos = (0, 1, 3)
    expected_t = np.concatenate([SAMPLE_US * 1e-6 + (32 * s + np.arange(32)) / RATE for s in seqnos])
    expected_x = np.concatenate([np.array(written[s]) / MUL for s in seqnos])
    np.testing.assert_allclose(acc.t, expected_t, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(acc.fields["AccX"], expected_x)
    np.testing.assert_array_equal(acc.fields["AccY"], -expected_x)
    np.testing.assert_array_equal(acc.fields["AccZ"], np.concatenate([3 * np.array(written[s]) / MUL for s in seqnos]))
    assert acc.info["filter"] == ""  # instance 0 of pre+post logging: the pre-filter copy
    # the hole: 32 samples missing between seqno 1 and 3
    assert np.max(np.diff(acc.t)) == pytest.approx(33 / RATE, abs=1e-9)


def test_post_filter_copy_orphans_and_warnings(crafted):
    path, _ = crafted
    log = read_log(path)
    post = log.streams["BAT_ACC_POST[0]"]
    assert post.info["filter"] == "INS_ACCEL_FILTER 20 Hz"
    np.testing.assert_allclose(post.t, (SAMPLE_US + 150_000) * 1e-6 + np.arange(32) / RATE, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(post.fields["AccX"], (7 + np.arange(32)) / MUL)
    # the repeated block and the orphan of batch 7: 2 blocks dropped, said once
    assert any(w.startswith("2 ISBD blocks without a matching ISBH header") for w in log.warnings), log.warnings
    assert log.parameters["INS_LOG_BAT_OPT"] == 4.0


def test_raw_acc_gyr_on_their_own_sample_times(crafted):
    path, _ = crafted
    log = read_log(path)
    expected_t = (SAMPLE_US + 1000 * np.arange(4)) * 1e-6
    for name, key, values in (("ACC[0]", "AccX", 0.5 * np.arange(4)), ("GYR[0]", "GyrY", -0.01 * np.arange(4))):
        stream = log.streams[name]
        np.testing.assert_array_equal(stream.t, expected_t)  # SampleUS, not TimeUS (700 us later)
        np.testing.assert_array_equal(stream.fields[key], values.astype(np.float32).astype(np.float64))
        assert stream.info == {"kind": "raw IMU", "rate": pytest.approx(RATE), "filter": ""}
    assert log.streams["IMU[0]"].info["filter"] == "INS_ACCEL_FILTER 20 Hz"


def test_pymavlink_reads_the_crafted_blocks_as_we_do(crafted):
    """pymavlink (the independent decoder) finds the same ISBD counts for the blocks we kept."""
    mavutil = pytest.importorskip("pymavlink.mavutil")
    path, written = crafted
    conn = mavutil.mavlink_connection(str(path))
    blocks = []
    while (m := conn.recv_match(type=["ISBD"])) is not None:
        blocks.append((m.N, m.seqno, list(m.x)))
    assert blocks[:4] == [(0, s, written[s]) for s in (0, 1, 1, 3)]


@pytest.mark.skipif(not METHODIC.is_file(), reason=f"the real logs are not at {LOGS}")
def test_a_real_batch_sampler_log_against_pymavlink():
    """The methodic log's gyro batch (2000.3 Hz, INS_LOG_BAT_OPT 4, truncated file): every sample
    time and value from pymavlink's ISBH/ISBD by the format's rule."""
    mavutil = pytest.importorskip("pymavlink.mavutil")
    conn = mavutil.mavlink_connection(str(METHODIC))
    head, times, values = None, [], []
    while (m := conn.recv_match(type=["ISBH", "ISBD"])) is not None:
        if m.get_type() == "ISBH":
            head = m
        elif head is not None and m.N == head.N:
            times.append(head.SampleUS * 1e-6 + (32 * m.seqno + np.arange(32)) / np.float64(np.float32(head.smp_rate)))
            values.append(np.array(m.x, dtype=float) / head.mul)
    stream = read_log(METHODIC).streams["BAT_GYR[0]"]
    assert len(times) == 18  # the blocks pymavlink finds before the cut
    np.testing.assert_allclose(stream.t, np.concatenate(times), rtol=0, atol=1e-9)
    np.testing.assert_array_equal(stream.fields["GyrX"], np.concatenate(values))
    assert stream.info["filter"] == ""


# ----------------------------------------------------------------------------------------------
# PX4 FIFO topics: a ULog written here, read back by pyulog and by read_log


def _ulog_msg(kind: bytes, payload: bytes) -> bytes:
    return struct.pack("<HB", len(payload), kind[0]) + payload


FIFO_FORMAT = (
    "sensor_accel_fifo:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float dt;float scale;"
    "uint8_t samples;int16_t[32] x;int16_t[32] y;int16_t[32] z;"
)


def _fifo_ulog(path: Path, rows: list[tuple[int, int, float, float, int, list[int]]]) -> None:
    """A ULog of sensor_accel_fifo rows (timestamp, timestamp_sample [us], dt [us], scale, samples, x)
    with y = -x and z = 2x, and the parameter IMU_ACCEL_CUTOFF."""
    data = b"ULog\x01\x12\x35\x01" + struct.pack("<Q", 0)
    data += _ulog_msg(b"B", bytes(16) + bytes(24))
    data += _ulog_msg(b"F", FIFO_FORMAT.encode())
    key = b"float IMU_ACCEL_CUTOFF"
    data += _ulog_msg(b"P", bytes([len(key)]) + key + struct.pack("<f", 30.0))
    data += _ulog_msg(b"A", struct.pack("<BH", 0, 0) + b"sensor_accel_fifo")
    for stamp, sample, dt, scale, count, x in rows:
        payload = struct.pack("<QQIffB", stamp, sample, 7, dt, scale, count)
        payload += struct.pack("<32h", *x) + struct.pack("<32h", *[-v for v in x]) + struct.pack("<32h", *[2 * v for v in x])
        data += _ulog_msg(b"D", struct.pack("<H", 0) + payload)
    path.write_bytes(data)


def test_px4_fifo_flattened_at_its_sample_times(tmp_path):
    """Two rows: 32 samples 125 us apart, then 20 (the rest unused); t = timestamp_sample - (samples - 1 - i) dt."""
    scale = np.float32(0.0048)
    rows = [
        (1_010_000, 1_004_000, 125.0, float(scale), 32, list(range(-16, 16))),
        (1_020_000, 1_006_500, 125.0, float(scale), 20, [5 * i for i in range(32)]),
    ]
    path = tmp_path / "fifo.ulg"
    _fifo_ulog(path, rows)
    from pyulog import ULog

    theirs = ULog(str(path)).get_dataset("sensor_accel_fifo").data  # the independent reading
    assert theirs["samples"].tolist() == [32, 20]
    assert [theirs[f"x[{i}]"][1] for i in range(32)] == rows[1][5]
    log = read_log(path)
    fifo = log.streams["sensor_accel_fifo"]
    expected_t, expected_x = [], []
    for _, sample, dt, _, count, x in rows:
        expected_t += [(sample - (count - 1 - i) * dt) * 1e-6 for i in range(count)]
        expected_x += [x[i] * float(scale) for i in range(count)]
    np.testing.assert_allclose(fifo.t, expected_t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fifo.fields["x"], expected_x, rtol=1e-15, atol=0)
    np.testing.assert_allclose(fifo.fields["z"], -2 * fifo.fields["y"], rtol=1e-15, atol=0)
    assert fifo.info["filter"] == "" and fifo.info["kind"] == "PX4 FIFO"
    assert log.parameters["IMU_ACCEL_CUTOFF"] == pytest.approx(30.0)


def test_fifo_row_without_samples_is_skipped(tmp_path):
    path = tmp_path / "fifo0.ulg"
    _fifo_ulog(path, [(1_000_000, 999_000, 125.0, 0.01, 0, [1] * 32), (1_001_000, 1_000_000, 125.0, 0.01, 2, [3] * 32)])
    fifo = read_log(path).streams["sensor_accel_fifo"]
    np.testing.assert_allclose(fifo.t, [0.999875, 1.0], rtol=0, atol=1e-12)


# ----------------------------------------------------------------------------------------------
# the choice of stream and the coverage statement (on the crafted log)


def test_a_filtered_stream_is_refused_with_its_phase_lag(crafted):
    """The 20 Hz second-order Butterworth at 3 Hz lags by atan2(sqrt2 r, 1 - r^2), r = 0.15: 12.3 deg."""
    path, _ = crafted
    log = read_log(path)
    imu = cg_imu(log, 0, None)
    assert imu is not None and imu.filter == "INS_ACCEL_FILTER 20 Hz"
    why = filter_refusal(imu, 3.0)
    assert why is not None and "a 12 deg phase lag at the strut's 3.0 Hz" in why
    # unfiltered first, then fastest; at equal rates (1000 Hz) the batch sampler before the raw IMU
    assert [f.name for f in imu.fast] == ["BAT_ACC[0]", "ACC[0]", "BAT_ACC_POST[0]"]
    # nothing covers a window of 2 s before a touchdown at 5.1 s: each high-rate stream says why
    chosen, statement = choose_imu(imu, 5.1, 3.0)
    assert chosen is imu
    assert "BAT_ACC_POST[0] (batch sampler, 1000 Hz) went through INS_ACCEL_FILTER 20 Hz: not used" in statement
    assert statement.endswith("falling back to IMU[0]")
