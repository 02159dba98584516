"""The ULog reader's UTC (issue 27's "ULog UTC", done under issue 28's helper): PX4's GPS
``time_utc_usec`` becomes the ``UTC`` stream, and ``gearmon analyze`` gives the touchdown's UTC."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from gearmon.telemetry.readers import read_log

LOGS = Path(__file__).resolve().parents[2] / "shared" / "logs"
SAMPLE = LOGS / "pyulog_sample_px4_events.ulg"
GPS_FIELDS = "uint64_t timestamp;uint64_t time_utc_usec;uint8_t fix_type;"
#: 2026-01-01T00:00:00Z, and 18 s: the boot's UTC of the built logs. [us]
BOOT_UTC_US = 1767225600_000000 + 18_000000


def _message(kind: bytes, payload: bytes) -> bytes:
    return struct.pack("<HB", len(payload), kind[0]) + payload


def _write_ulog(path: Path, topics: dict[str, list[tuple[int, int, int]]]) -> None:
    """A ULog (version 1) of GPS topics: name -> [(timestamp [us], time_utc_usec [us], fix_type)]."""
    data = b"ULog\x01\x12\x35\x01" + struct.pack("<Q", 0) + _message(b"B", bytes(40))
    for name in topics:
        data += _message(b"F", f"{name}:{GPS_FIELDS}".encode())
    rows = []
    for msg_id, (name, messages) in enumerate(topics.items()):
        data += _message(b"A", struct.pack("<BH", 0, msg_id) + name.encode())
        rows += [(stamp, msg_id, struct.pack("<QQB", stamp, utc, fix)) for stamp, utc, fix in messages]
    rows.sort()
    data += b"".join(_message(b"D", struct.pack("<H", msg_id) + payload) for _, msg_id, payload in rows)
    path.write_bytes(data)


def _gps(first_fix: int, n: int = 20) -> list[tuple[int, int, int]]:
    """5 Hz GPS rows from 1 s after boot: no fix (UTC 0, as PX4 writes it) before row ``first_fix``."""
    rows = []
    for k in range(n):
        stamp = 1_000000 + 200_000 * k
        rows.append((stamp, BOOT_UTC_US + stamp, 3) if k >= first_fix else (stamp, 0, 0))
    return rows


def test_utc_stream_from_the_gps_fix(tmp_path):
    """The UTC stream holds the rows with a fix only, each UNIX time minus its log time equal to
    the boot's UTC (float64 at 1.8e9 s: within 1 us)."""
    path = tmp_path / "gps.ulg"
    _write_ulog(path, {"vehicle_gps_position": _gps(first_fix=5)})
    utc = read_log(path).streams["UTC"]
    assert len(utc) == 15
    assert utc.t[0] == pytest.approx(2.0, abs=1e-9)  # row 5: 1 s + 5 x 0.2 s
    assert np.max(np.abs(utc.fields["unix"] - utc.t - BOOT_UTC_US * 1e-6)) < 1e-6


def test_utc_from_sensor_gps_and_none_without_a_fix(tmp_path):
    """sensor_gps serves where vehicle_gps_position is absent; a log whose GPS never had a fix has
    no UTC stream (analyze then says the log carries none)."""
    path = tmp_path / "raw.ulg"
    _write_ulog(path, {"sensor_gps": _gps(first_fix=0)})
    assert len(read_log(path).streams["UTC"]) == 20
    _write_ulog(path, {"vehicle_gps_position": _gps(first_fix=99)})
    assert "UTC" not in read_log(path).streams


@pytest.mark.skipif(not SAMPLE.is_file(), reason=f"the real flight logs are not at {LOGS} (../shared/logs)")
def test_px4_sample_touchdown_utc():
    """The PX4 SITL sample: the touchdown's UTC is its log time plus the median of time_utc_usec
    minus timestamp over the rows with a fix, as pyulog reads them (independently of our reader)."""
    from pyulog import ULog

    from gearmon.pipeline.analyze import analyze_log

    gps = ULog(str(SAMPLE), ["vehicle_gps_position"]).get_dataset("vehicle_gps_position").data
    fixed = gps["fix_type"] >= 2
    offset = float(np.median(gps["time_utc_usec"][fixed].astype(np.int64) - gps["timestamp"][fixed].astype(np.int64))) * 1e-6
    (landing,) = analyze_log(SAMPLE).landings
    assert landing.touchdown_utc == pytest.approx(landing.touchdown.time + offset, abs=1e-6)
    assert landing.touchdown_utc == pytest.approx(1710773376.35, abs=0.01)  # 2024-03-18 14:49:36 UTC, the sample's day
