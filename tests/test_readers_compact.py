"""The readers' compact outputs (issues 25 and 28): fields kept as logged and converted on access,
the clock merged and searched without whole-log temporaries, narrow segments, a tlog read from a
map of the file span by span. Each checked against an independent computation: the eager numpy
expression a reader used to apply, pymavlink's own decoding of the same frames, or a plain
reference algorithm written here. The memory itself is measured in scripts/bench_readers.py
--memory (BENCHMARKS.md), not here."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gearmon.core.units import MG_TO_MPS2
from gearmon.telemetry import clock as clock_module
from gearmon.telemetry import dataflash, walk
from gearmon.telemetry.clock import REBOOT_CONFIRM, REBOOT_DROP, _Clock
from gearmon.telemetry.logdata import _CAST, _HEADING, _SCALE, Fields, field_rows
from gearmon.telemetry.readers import DEFAULT_MESSAGES, MAVLINK_SI, read_log
from gearmon.telemetry.tlog_streams import _read_tlog

LOGS = Path(__file__).resolve().parents[1].parent / "shared" / "logs"
DRONEKIT = LOGS / "dronekit_flight_replay_flight.tlog"
JOEY = LOGS / "joeydouglas_2014-10-18_20-04-24.bin"


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal values and dtype, NaN where NaN (bit patterns of float results compared as values)."""
    return a.dtype == b.dtype and a.shape == b.shape and bool(np.array_equal(a, b, equal_nan=a.dtype.kind == "f"))


def test_fields_give_the_eager_conversion() -> None:
    """Each kind of entry reads as the expression a reader applied at once (int16 mG times the
    factor, uint16 heading with 65535 unknown, a 2-D int16 block cast, text as it is), whole and by
    rows; a subset and a concatenation convert to the same values as converting first."""
    rng = np.random.default_rng(3)
    acc = rng.integers(-32768, 32767, 500).astype("<i2")
    hdg = rng.integers(0, 36000, 500).astype("<u2")
    hdg[::7] = 65535
    block = rng.integers(-32768, 32767, (500, 32)).astype("<i2")
    text = np.array([f"m{i}" for i in range(500)])
    fields = Fields()
    fields.put("zacc", acc, _SCALE, MG_TO_MPS2)
    fields.put("hdg", hdg, _HEADING, 0.01)
    fields.put("x", block, _CAST)
    fields.put("text", text)
    eager = {
        "zacc": acc.astype(np.float64) * MG_TO_MPS2,
        "hdg": np.where(hdg == 65535, np.nan, hdg * 0.01),
        "x": block.astype(np.float64),
        "text": text,
    }
    assert list(fields) == list(eager) and len(fields) == 4 and "zacc" in fields and "nope" not in fields
    mask = rng.random(500) < 0.4
    rows = fields.rows(mask)
    for k, v in eager.items():
        assert _same(fields[k], v), k
        assert _same(rows[k], v[mask]), k
        assert _same(field_rows(dict(eager), mask)[k], v[mask]), k  # a plain dict of arrays, as the other readers give
        assert _same(fields.subset(mask)[k], v[mask]), k
    other = Fields()
    other.put("zacc", acc[:50], _SCALE, MG_TO_MPS2)
    other.put("hdg", hdg[:50].astype("<i4"), _HEADING, 0.01)  # logged otherwise: converted before joining
    order = rng.permutation(550)
    joined = Fields.concat([fields, other], order, ["zacc", "hdg"])
    for k in ("zacc", "hdg"):
        assert _same(joined[k], np.concatenate([eager[k], eager[k][:50]])[order]), k
    assert "x" not in fields.subset(None, drop=("x",))


def _pymavlink_messages(path: Path, kind: str) -> list:
    from pymavlink import mavutil

    conn = mavutil.mavlink_connection(str(path))
    out = []
    while (msg := conn.recv_match(type=kind)) is not None:
        out.append(msg)
    conn.close()
    return out


@pytest.mark.parametrize("message", ["SCALED_IMU2", "ATTITUDE", "GLOBAL_POSITION_INT", "HEARTBEAT"])
def test_tlog_fields_equal_pymavlinks_decoding(message: str) -> None:
    """The real dronekit tlog (a reboot, CRC failures): every field of the message as pymavlink
    decodes each frame, times the SI factor read_log documents (MAVLINK_SI), equal to the last bit;
    HEARTBEAT the vehicle's only (not the ground station's) and ``armed`` from ``base_mode``."""
    stream = read_log(DRONEKIT).streams[message]
    theirs = _pymavlink_messages(DRONEKIT, message)
    if message == "HEARTBEAT":
        theirs = [m for m in theirs if m.type != 6 and m.autopilot != 8]
        armed = np.array([float(m.base_mode & 128 != 0) for m in theirs])
        assert _same(stream.fields["armed"], armed)
    assert len(theirs) == len(stream) > 100
    for name in DEFAULT_MESSAGES[message]:
        factor = MAVLINK_SI.get(message, {}).get(name, 1.0)
        raw = np.array([getattr(m, name) for m in theirs], dtype=np.float64)
        want = np.where(raw == 65535, np.nan, raw * factor) if name == "hdg" else raw * factor
        assert _same(stream.fields[name], want), name
    if "time_boot_ms" in theirs[0].get_fieldnames():
        assert _same(stream.t, np.array([m.time_boot_ms for m in theirs], dtype=np.float64) * 1e-3)


def test_dataflash_imu_equals_pymavlinks_decoding() -> None:
    """The largest real .bin: IMU and IMU2 (float32 on file) as pymavlink's DFReader decodes them,
    each record's TimeMS [ms] as its time; acceleration and rates unscaled (already SI)."""
    log = read_log(JOEY)
    for name, stream in (("IMU", log.streams["IMU[0]"]), ("IMU2", log.streams["IMU[1]"])):
        theirs = _pymavlink_messages(JOEY, name)
        assert len(theirs) == len(stream) > 1000
        for field in ("AccX", "AccY", "AccZ", "GyrX", "GyrY", "GyrZ"):
            assert _same(stream.fields[field], np.array([getattr(m, field) for m in theirs], dtype=np.float64)), field
        assert _same(stream.t, np.array([m.TimeMS for m in theirs], dtype=np.float64) * 1e-3)


def _damaged_tlog(tmp_path: Path) -> Path:
    """The dronekit tlog with a byte flipped every 37,911 (CRC failures) and a 768-byte foreign block
    in its middle (a resynchronisation)."""
    data = bytearray(DRONEKIT.read_bytes())
    for k in range(1000, len(data), 37_911):
        data[k] ^= 0x5A
    data[1_300_000:1_300_000] = bytes(range(256)) * 3
    path = tmp_path / "damaged.tlog"
    path.write_bytes(bytes(data))
    return path


def test_mapped_tlog_in_small_spans_equals_the_bytes_read_whole(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A damaged tlog read by read_log from a map of the file in spans of 16 kB (frames straddle
    every span end; a frame that swallowed good ones is CRC-checked out of file order) gives every
    stream, field, time, segment and warning exactly as the reader on the file's bytes in one span."""
    path = _damaged_tlog(tmp_path)
    monkeypatch.setattr(walk, "MIN_SPAN", 1 << 30)  # one span of the whole file
    monkeypatch.setattr(walk, "SPAN", 1 << 30)
    whole = _read_tlog(path, path.read_bytes(), dict(DEFAULT_MESSAGES), False, 0)
    monkeypatch.setattr(walk, "MIN_SPAN", 1 << 14)
    monkeypatch.setattr(walk, "SPAN", 1 << 14)
    mapped = read_log(path)
    assert any("fail their CRC" in w for w in whole.warnings) and any("skipped" in w for w in whole.warnings)
    assert (mapped.duration, mapped.bad_packets, mapped.warnings) == (whole.duration, whole.bad_packets, whole.warnings)
    assert list(mapped.streams) == list(whole.streams)
    for name, s in whole.streams.items():
        m = mapped.streams[name]
        assert _same(m.t, s.t) and _same(m.segment, s.segment), name
        assert list(m.fields) == list(s.fields), name
        for k in s.fields:
            assert _same(m.fields[k], s.fields[k]), (name, k)


def _reference_reboots(times: np.ndarray) -> list[int]:
    """The reboot search as first written (whole-array passes per reboot): indices of the entries
    where the clock drops by more than REBOOT_DROP below its peak since the last reboot and stays
    down for REBOOT_CONFIRM entries."""
    out: list[int] = []
    start, search = 0, 1
    while search < times.size:
        peak = np.maximum.accumulate(times[start:])
        drops = np.flatnonzero(times[start + 1 :] < peak[:-1] - REBOOT_DROP) + start + 1
        found = next(
            (
                i
                for i in drops[drops >= search].tolist()
                if np.all(times[i : i + REBOOT_CONFIRM] < peak[i - 1 - start] - REBOOT_DROP)
            ),
            -1,
        )
        if found < 0:
            break
        out.append(found)
        start, search = found, found + 1
    return out


def test_reboot_search_equals_the_reference(monkeypatch: pytest.MonkeyPatch) -> None:
    """On 40 random clocks (boots of random length, bursts of late entries that do not confirm,
    boots shorter than REBOOT_CONFIRM) the chunked search, in chunks of 64 entries so that drops
    and peaks straddle chunk ends, finds the reboots the reference finds."""
    monkeypatch.setattr(clock_module, "_REBOOT_CHUNK", 64)
    rng = np.random.default_rng(11)
    for _ in range(40):
        parts = []
        for _ in range(int(rng.integers(1, 6))):
            boot = np.cumsum(rng.random(int(rng.integers(10, 400))) * 0.05) + rng.random() * 3
            for at in rng.integers(0, boot.size, int(rng.integers(0, 3))).tolist():  # late entries
                boot[at : at + int(rng.integers(1, 60))] -= 2.0
            parts.append(boot)
        times = np.concatenate(parts)
        offsets = np.arange(times.size, dtype=np.int64) * 10
        clock = _Clock(offsets, times, ordered=True)
        assert clock.boundaries.tolist() == (offsets[_reference_reboots(times)]).tolist()
        copy = _Clock(offsets, times.copy(), ordered=True)
        assert copy.duration_and_warnings(in_place=True) == clock.duration_and_warnings()


def test_segments_narrow_and_equal_to_the_count() -> None:
    """Segments from the clock's reboots: the values of a searchsorted in int64, held in int8 below
    127 reboots and int16 from there (200 boots of 60 entries each)."""
    times = np.tile(np.arange(60, dtype=np.float64), 200)
    offsets = np.arange(times.size, dtype=np.int64)
    clock = _Clock(offsets, times, ordered=True)
    assert clock.boundaries.size == 199
    seg = clock.segment(offsets)
    assert seg.dtype == np.int16 and np.array_equal(seg, np.repeat(np.arange(200), 60))
    few = _Clock(offsets[:600], times[:600], ordered=True).segment(offsets[:600])
    assert few.dtype == np.int8 and np.array_equal(few, np.repeat(np.arange(10), 60))


def test_merged_clock_equals_concatenate_and_argsort(monkeypatch: pytest.MonkeyPatch) -> None:
    """The DataFlash clock merged by sorted offsets equals the concatenation put in order by a stable
    argsort, also when a type read for its span alone has one record (given twice)."""
    rng = np.random.default_rng(5)
    slots = rng.permutation(5000)
    parts = [np.sort(slots[a:b]).astype(np.int32) for a, b in ((0, 2000), (2000, 4999))] + [
        slots[4999:][[0, -1]].astype(np.int32)
    ]
    times = [rng.random(p.size) * 100 for p in parts]
    times[-1][:] = times[-1][0]  # one record given twice: the same time
    monkeypatch.setattr(dataflash, "_MERGE_FROM", 1000)  # merged by searches, as a large log's clock
    merged = dataflash._merged_clock(parts, times)
    offsets, t = np.concatenate(parts), np.concatenate(times)
    order = np.argsort(offsets, kind="stable")
    assert np.array_equal(merged.offsets, offsets[order]) and np.array_equal(merged.times, t[order])
