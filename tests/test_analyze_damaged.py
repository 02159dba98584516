"""Damaged input at the analysis and CLI level: ``analyze_log`` and ``gearmon analyze`` on broken logs.

The issue's acceptance points: a truncated file, random bytes spliced into a valid file, a file of
garbage, an empty file, a ULog renamed ``.bin``, a log with a reboot each give either the landings
that can still be read plus a warning naming what was skipped, or one clear error line and a
non-zero exit; a fuzz test over the readers finds no crash. ``tests/test_readers.py`` covers the
same damage at the reader level (streams, counts); here the figures checked are the landings.

Every expected figure comes from the README of ``../shared/logs`` (the known landings) or from an
independent reading of the same bytes with pymavlink / pyulog (record offsets, clock, events);
the clean file's own analysis is the reference only for "the damage changed nothing else".
All damage is seeded (numpy ``default_rng`` with fixed seeds, hypothesis ``derandomize=True``).
"""

from __future__ import annotations

import functools
import json
import tempfile
from pathlib import Path

import damaged_logs as dmg  # the damage helpers beside the tests
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gearmon.cli import main
from gearmon.core.errors import TelemetryError
from gearmon.pipeline.analyze import LogAnalysis, analyze_log
from gearmon.pipeline.detect import UNCONFIRMED_NOTE

LOGS = Path(__file__).resolve().parents[1].parent / "shared" / "logs"
needs_logs = pytest.mark.skipif(not LOGS.is_dir(), reason=f"the real flight logs are not at {LOGS} (../shared/logs)")

JOEY = "joeydouglas_2014-10-18_20-04-24.bin"
JOEY_SHORT = "joeydouglas_2014-10-18_21-12-23.bin"
DRONEKIT = "dronekit_flight_replay_flight.tlog"
VTOL = "uavlogviewer_vtol.tlog"
ULOG = "pyulog_sample_px4_events.ulg"
METHODIC = "methodic_backend_log_80k.bin"

#: README of ../shared/logs: joeydouglas has one landing, impact AccZ about -30 m/s^2 at t = 643.07 s.
JOEY_IMPACT = 643.07
JOEY_IMPACT_ACCZ = -29.9
#: README: the dronekit tlog has five landings, one reboot, 1314 CRC failures.
DRONEKIT_LANDINGS = 5
DRONEKIT_CRC_FAILURES = 1314
#: Landing times must agree within this: the brief's tolerance; one IMU sample is 0.02 s at 50 Hz
#: (joeydouglas) and 0.35 s at 2.9 Hz (dronekit), so 0.5 s allows for a one-sample shift on the
#: slow tlog while still telling landings apart (they are minutes apart). [s]
TIME_TOL = 0.5

_ANALYSES: dict[str, LogAnalysis] = {}


def clean(name: str) -> LogAnalysis:
    """The analysis of the undamaged log (the reference for "the damage changed nothing else")."""
    if name not in _ANALYSES:
        _ANALYSES[name] = analyze_log(LOGS / name)
    return _ANALYSES[name]


def times(analysis: LogAnalysis) -> list[float]:
    return [landing.touchdown.time for landing in analysis.landings]


@functools.cache
def dataflash_records(name: str) -> tuple[tuple[int, str, float, float], ...]:
    """pymavlink's own unfiltered reading of a DataFlash log: (byte offset, type, TimeUS or TimeMS [s], AccZ or Id).

    Independent of gearmon's reader: the offsets to cut at and the impact to expect come from here.
    The last value is AccZ [m/s^2] for IMU records, Id for EV records, NaN otherwise.
    """
    from pymavlink import DFReader

    reader = DFReader.DFReader_binary(str(LOGS / name), zero_time_base=True)
    out = []
    last_t = float("nan")
    while True:
        start = reader.offset
        msg = reader.recv_msg()
        if msg is None:
            break
        kind = msg.get_type()
        if getattr(msg, "TimeUS", None) is not None:  # ArduPilot 3.3 on: time since boot in us
            last_t = msg.TimeUS * 1e-6
        elif kind != "GPS" and getattr(msg, "TimeMS", None) is not None:  # old GPS TimeMS is GPS time of week
            last_t = msg.TimeMS * 1e-3
        value = float(msg.AccZ) if kind == "IMU" else float(msg.Id) if kind == "EV" else float("nan")
        out.append((start, kind, last_t, value))
    return tuple(out)


def first_offset_after(name: str, t: float) -> int:
    """Byte offset (pymavlink) of the first IMU record of autopilot time above ``t``. [s]"""
    return next(off for off, kind, tr, _ in dataflash_records(name) if kind == "IMU" and tr > t)


@functools.cache
def tlog_disarm_offsets(name: str) -> tuple[int, ...]:
    """Byte offsets (pymavlink) of the vehicle HEARTBEATs where the armed bit (128 of base_mode) drops."""
    from pymavlink import mavutil

    conn = mavutil.mavlink_connection(str(LOGS / name), robust_parsing=True)
    out, armed = [], None
    while True:
        msg = conn.recv_match(type="HEARTBEAT")
        if msg is None:
            break
        if msg.type == 6 or msg.autopilot == 8:  # the ground station's own heartbeat
            continue
        now = bool(msg.base_mode & 128)
        if armed and not now:
            out.append(conn.f.tell())
        armed = now
    return tuple(out)


def splice(data: bytes, seed: int, runs: int, size: int, lo: int, hi: int, avoid: tuple[int, ...] = (), margin: int = 0) -> bytes:
    """Insert ``runs`` runs of ``size`` seeded random bytes at seeded offsets in [lo, hi), each at least
    ``margin`` bytes from every offset in ``avoid``."""
    rng = np.random.default_rng(seed)
    offsets: list[int] = []
    while len(offsets) < runs:
        at = int(rng.integers(lo, hi))
        if all(abs(at - a) >= margin for a in avoid):
            offsets.append(at)
    out = bytearray(data)
    for at in sorted(offsets, reverse=True):  # from the end, so earlier offsets stay valid
        out[at:at] = rng.integers(0, 256, size, dtype=np.uint8).tobytes()
    return bytes(out)


def run_cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, list[str]]:
    rc = main(["analyze", *argv])
    out, err = capsys.readouterr()
    return rc, out, [line for line in err.splitlines() if line.strip()]


# --------------------------------------------------------------------------------------------
# 1. truncated


@needs_logs
def test_independent_truth_of_joeydouglas() -> None:
    """The pymavlink reading agrees with the README: the impact is the AccZ minimum, about -30 m/s^2 at 643.07 s."""
    imu = [(t, acc) for _, kind, t, acc in dataflash_records(JOEY) if kind == "IMU"]
    t, acc = min(imu, key=lambda r: r[1])
    assert t == pytest.approx(JOEY_IMPACT, abs=0.02)  # one 50 Hz IMU sample
    assert acc == pytest.approx(JOEY_IMPACT_ACCZ, abs=0.5)  # README gives it to about 0.1 m/s^2; margin for the instance
    # and the clean analysis finds exactly that landing
    assert times(clean(JOEY)) == pytest.approx([JOEY_IMPACT], abs=TIME_TOL)


@needs_logs
def test_truncated_after_the_landing_keeps_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    records = dataflash_records(JOEY)
    # the first LAND_COMPLETE (EV 18) after the impact, by pymavlink: the landing is complete there
    ev18 = next((off, t) for off, kind, t, ident in records if kind == "EV" and ident == 18 and t > JOEY_IMPACT)
    cut = first_offset_after(JOEY, ev18[1] + 0.1) + 10  # 10 bytes into the next IMU record: a record cut short
    assert ev18[0] < cut < (LOGS / JOEY).stat().st_size
    path = tmp_path / "cut_after.bin"
    path.write_bytes((LOGS / JOEY).read_bytes()[:cut])
    result = analyze_log(path)
    assert result.log.format == "dataflash"
    assert times(result) == pytest.approx([JOEY_IMPACT], abs=TIME_TOL)
    assert any("cut short" in w for w in result.warnings), result.warnings
    rc, out, err = run_cli(capsys, "--json", str(path))
    assert rc == 0 and err == []
    (doc,) = json.loads(out)["logs"]
    assert [landing["touchdown_time"] for landing in doc["landings"]] == pytest.approx([JOEY_IMPACT], abs=TIME_TOL)
    assert any("cut short" in w for w in doc["warnings"])


@needs_logs
def test_truncated_before_the_landing_has_none(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cut = first_offset_after(JOEY, JOEY_IMPACT - 5.0) + 10  # 5 s before the impact, inside a record
    path = tmp_path / "cut_before.bin"
    path.write_bytes((LOGS / JOEY).read_bytes()[:cut])
    result = analyze_log(path)
    assert result.landings == ()
    assert any("cut short" in w for w in result.warnings), result.warnings
    rc, out, err = run_cli(capsys, str(path))
    assert rc == 0, err
    assert "Traceback" not in out and err == []
    assert "0 landing(s)" in out


# --------------------------------------------------------------------------------------------
# 2. random bytes spliced into a valid file


@needs_logs
def test_spliced_dataflash_keeps_the_landing(tmp_path: Path) -> None:
    data = (LOGS / JOEY).read_bytes()
    landing_start = first_offset_after(JOEY, JOEY_IMPACT - 20.0)  # keep the splices 20 s before the impact and after
    first_record = min(off for off, kind, _, _ in dataflash_records(JOEY) if kind != "FMT")  # after the FMT block
    damaged = splice(data, seed=20241, runs=3, size=200, lo=first_record, hi=landing_start)
    path = tmp_path / "spliced.bin"
    path.write_bytes(damaged)
    result = analyze_log(path)
    base = clean(JOEY)
    assert len(result.landings) == len(base.landings) == 1  # README: one landing
    assert times(result) == pytest.approx(times(base), abs=TIME_TOL)
    assert times(result) == pytest.approx([JOEY_IMPACT], abs=TIME_TOL)
    assert result.log.bad_packets > base.log.bad_packets
    assert any("skipped" in w and "bytes" in w for w in result.warnings), result.warnings


@needs_logs
def test_spliced_tlog_keeps_the_landings(tmp_path: Path) -> None:
    data = (LOGS / DRONEKIT).read_bytes()
    disarms = tlog_disarm_offsets(DRONEKIT)
    assert len(disarms) == 7  # README: seven arm/disarm cycles (pymavlink, independently)
    # 40 kB of tlog is about 20 s of receive time (2.7 MB over 1377 s): the splices stay that far from every disarm
    damaged = splice(data, seed=7, runs=3, size=200, lo=1000, hi=len(data) - 1000, avoid=disarms, margin=40_000)
    path = tmp_path / "spliced.tlog"
    path.write_bytes(damaged)
    result = analyze_log(path)
    base = clean(DRONEKIT)
    assert len(result.landings) == len(base.landings) == DRONEKIT_LANDINGS
    assert times(result) == pytest.approx(times(base), abs=TIME_TOL)
    assert result.log.bad_packets > base.log.bad_packets >= DRONEKIT_CRC_FAILURES
    assert any("skipped" in w and "bytes" in w for w in result.warnings), result.warnings


# --------------------------------------------------------------------------------------------
# 3. unreadable files beside a good one; a ULog renamed .bin


@needs_logs
def test_ulog_renamed_bin_is_analyzed_as_ulog(tmp_path: Path) -> None:
    from pyulog import ULog

    path = tmp_path / "x.bin"
    path.write_bytes((LOGS / ULOG).read_bytes())
    result = analyze_log(path)
    assert result.log.format == "ulog"
    assert len(result.landings) == 1  # README: one landing
    # pyulog, independently: landed turns 0 -> 1 at about +28 s; the touchdown is before it (README: about 2 s)
    ulog = ULog(str(LOGS / ULOG), ["vehicle_land_detected"])
    land = ulog.get_dataset("vehicle_land_detected").data
    rise = np.flatnonzero((land["landed"][1:] == 1) & (land["landed"][:-1] == 0)) + 1
    t_landed = land["timestamp"][rise[-1]] * 1e-6
    lead = t_landed - result.landings[0].touchdown.time
    assert 0.0 <= lead <= 5.0  # land detectors report 1-3 s after touchdown (gearmon.pipeline.detect); 5 s for a soft one


@needs_logs
def test_unreadable_files_give_one_error_line_each(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    garbage = tmp_path / "garbage.bin"
    garbage.write_bytes(np.random.default_rng(5).integers(0, 256, 20_000, dtype=np.uint8).tobytes())
    empty = tmp_path / "empty.tlog"
    empty.write_bytes(b"")
    folder = tmp_path / "folder.bin"
    folder.mkdir()
    missing = tmp_path / "missing.ulg"
    renamed = tmp_path / "x.bin"
    renamed.write_bytes((LOGS / ULOG).read_bytes())
    good = LOGS / JOEY
    bad = [garbage, empty, folder, missing]
    rc, out, err = run_cli(capsys, "--json", str(garbage), str(good), str(empty), str(folder), str(renamed), str(missing))
    assert rc == TelemetryError.exit_code == 8
    assert len(err) == len(bad), err  # exactly one line per unreadable file, nothing else (no traceback)
    for line, path in zip(err, bad, strict=True):
        assert line.startswith("gearmon analyze: error: ")
        assert path.name in line
    doc = json.loads(out)
    by_path = {entry["path"]: entry for entry in doc["logs"]}
    assert len(doc["logs"]) == 6
    for path in bad:
        assert set(by_path[str(path)]) == {"path", "error"}
        assert path.name in by_path[str(path)]["error"]
    assert [x["touchdown_time"] for x in by_path[str(good)]["landings"]] == pytest.approx([JOEY_IMPACT], abs=TIME_TOL)
    assert by_path[str(renamed)]["format"] == "ulog" and len(by_path[str(renamed)]["landings"]) == 1


GARBAGE = np.random.default_rng(11).integers(0, 256, 4096, dtype=np.uint8).tobytes()


@pytest.mark.parametrize("content", [b"", b"\x00" * 4096, GARBAGE])
def test_unreadable_alone_text_mode(tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes) -> None:
    """Without --json: one stderr line, nothing on stdout, exit 8 (no real log needed)."""
    path = tmp_path / "bad.bin"
    path.write_bytes(content)
    rc, out, err = run_cli(capsys, str(path))
    assert rc == 8
    assert out == ""
    assert len(err) == 1 and err[0].startswith("gearmon analyze: error: ") and "bad.bin" in err[0]


# --------------------------------------------------------------------------------------------
# 4. reboot


@needs_logs
def test_dronekit_reboot(capsys: pytest.CaptureFixture[str]) -> None:
    result = clean(DRONEKIT)
    assert result.log.segments == 2  # README: one reboot
    assert any("reboot" in w for w in result.warnings), result.warnings
    assert len(result.landings) == DRONEKIT_LANDINGS
    # README: time_boot_ms restarts near 279 s, and all five flights come after it
    assert [landing.touchdown.segment for landing in result.landings] == [1] * DRONEKIT_LANDINGS
    rc, out, err = run_cli(capsys, "--json", str(LOGS / DRONEKIT))
    assert rc == 0 and err == []
    (doc,) = json.loads(out)["logs"]
    assert doc["segments"] == 2 and [x["segment"] for x in doc["landings"]] == [1] * DRONEKIT_LANDINGS


@needs_logs
def test_synthetic_reboot_two_copies_of_a_dataflash_log(tmp_path: Path) -> None:
    data = (LOGS / JOEY).read_bytes()
    path = tmp_path / "twice.bin"
    path.write_bytes(data + data)  # the clock restarts at the second copy's first record
    result = analyze_log(path)
    assert result.log.segments == 2
    assert any("reboot" in w for w in result.warnings), result.warnings
    assert [landing.touchdown.segment for landing in result.landings] == [0, 1]
    assert times(result) == pytest.approx([JOEY_IMPACT, JOEY_IMPACT], abs=TIME_TOL)
    assert result.log.duration == pytest.approx(2 * clean(JOEY).log.duration, rel=1e-6)  # the sum of the segments' spans


# --------------------------------------------------------------------------------------------
# 5. fuzz


def _fuzz_sources() -> list[bytes]:
    """Small real logs (and prefixes) of every format; two with a landing."""
    if not LOGS.is_dir():
        return []
    return [
        (LOGS / JOEY_SHORT).read_bytes(),
        (LOGS / METHODIC).read_bytes(),
        (LOGS / VTOL).read_bytes()[:300_000],
        (LOGS / ULOG).read_bytes()[:300_000],
        (LOGS / JOEY).read_bytes()[-120_000:],  # no FMT: must fail cleanly
        (LOGS / JOEY).read_bytes()[:12_000] + (LOGS / JOEY).read_bytes()[1_380_000:],  # FMT + the landing
    ]


SOURCES = _fuzz_sources()


def _analyze_or_error(data: bytes) -> LogAnalysis | None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "fuzz.bin"
        path.write_bytes(data)
        try:
            result = analyze_log(path)
        except TelemetryError as exc:
            assert path.name in str(exc)
            return None
    assert isinstance(result, LogAnalysis)
    json.dumps(result.to_dict(), allow_nan=False)  # what --json prints must be valid JSON
    return result


@needs_logs
@settings(max_examples=30, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    which=st.integers(0, max(len(SOURCES) - 1, 0)),
    edits=st.lists(
        # positions as fractions of the file, past its first bytes (the format magic; test_readers.py fuzzes those)
        st.tuples(st.floats(0.001, 1.0), st.integers(0, 255), st.sampled_from(["flip", "set", "insert", "delete", "block"])),
        max_size=40,
    ),
    keep=st.one_of(st.none(), st.floats(0.01, 1.0)),  # None: not truncated
)
def test_fuzz_analyze_only_telemetry_errors(which: int, edits: list[tuple[float, int, str]], keep: float | None) -> None:
    data = bytearray(SOURCES[which])
    for where, value, op in edits:
        at = int(where * len(data))
        if op == "flip" and at < len(data):
            data[at] ^= 1 << (value % 8)
        elif op == "set" and at < len(data):
            data[at] = value
        elif op == "insert":
            data[at:at] = bytes([value]) * (1 + value % 16)
        elif op == "block":  # a transfer tool's foreign block, seeded random bytes (tests/damaged_logs.py)
            data[at:at] = dmg.random_bytes(value, dmg.FOREIGN_BLOCK)
        elif at < len(data):
            del data[at : at + 1 + value % 16]
    _analyze_or_error(bytes(data if keep is None else data[: max(1, round(keep * len(data)))]))


def _fmt_column_offset(data: bytes, name: bytes, column: bytes) -> int:
    """Offset of ``column`` in the FMT record defining ``name``: ArduPilot's FMT layout is
    ``A3 95 80``, type, length, name[4], format[16], columns[64] (comma-separated)."""
    at = data.find(b"\xa3\x95\x80")
    while at >= 0:
        if data[at + 5 : at + 9].rstrip(b"\x00") == name:
            columns = data[at + 25 : at + 89]
            return at + 25 + columns.index(column)
        at = data.find(b"\xa3\x95\x80", at + 1)
    raise AssertionError(f"no FMT record for {name!r}")


@needs_logs
@pytest.mark.parametrize(("record", "column"), [(b"EV", b"Id"), (b"MSG", b"Message")])
def test_damaged_fmt_column_name(tmp_path: Path, capsys: pytest.CaptureFixture[str], record: bytes, column: bytes) -> None:
    """One byte of a FMT record's column names damaged (DataFlash has no CRC): the event stream then
    lacks the field the analysis reads; the log must still be analyzed or refused, never crash."""
    data = bytearray((LOGS / JOEY).read_bytes())
    at = _fmt_column_offset(bytes(data), record, column)
    data[at] = ord("X")  # "Id" -> "Xd", "Message" -> "Xessage"
    path = tmp_path / "fmt_damaged.bin"
    path.write_bytes(bytes(data))
    _analyze_or_error(bytes(data))
    rc, _, err = run_cli(capsys, str(path))
    assert rc in (0, TelemetryError.exit_code)
    assert len(err) == (rc != 0) and all(line.startswith("gearmon analyze: error: ") for line in err)


@needs_logs
def test_fuzz_dataflash_landing_window() -> None:
    """Byte damage inside the records around joeydouglas's landing (no CRC in DataFlash: wild fields and clocks)."""
    base = SOURCES[-1]
    rng = np.random.default_rng(2024)
    for _ in range(10):
        data = bytearray(base)
        lo = len(base) - 60_000  # the landing is in the last 15 kB of the log; damage from 45 kB before it
        for at in rng.integers(lo, len(data), int(rng.integers(1, 60))).tolist():
            data[at] = int(rng.integers(256))
        _analyze_or_error(bytes(data))


# --------------------------------------------------------------------------------------------
# 6. logs as they come (issue 17): a bad start, a transfer framing, a flight that ends on the ground
#
# The clean file's analysis is the reference for "the same landings"; a landing may move by one
# sample of the log's CG IMU (its rate from pymavlink-independent reading: the clean analysis's
# stream), since the damage may take that sample away.

BEAST = "beastayyg_sample.bin"
DISCUSS = "discuss_log_0039_mechanical_failure.bin"


def imu_sample(name: str) -> float:
    """One sample of the clean log's CG IMU (the stream the detector reads), with a hair for float
    rounding. [s]"""
    from gearmon.pipeline.analyze import cg_imu

    imu = cg_imu(clean(name).log, 1 if name == DRONEKIT else 0, None)
    assert imu is not None
    return float(np.median(np.diff(imu.t))) + 1e-6


def assert_same_landings(result: LogAnalysis, name: str) -> None:
    base = clean(name)
    assert len(result.landings) == len(base.landings) > 0
    assert times(result) == pytest.approx(times(base), abs=imu_sample(name))


@needs_logs
@pytest.mark.parametrize("name", [VTOL, DRONEKIT])
@pytest.mark.parametrize("cut", [37, 1000])
def test_tlog_with_a_bad_start_keeps_its_landings(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, cut: int
) -> None:
    """The recording began inside a frame (37 bytes in), or after garbage and a partial frame."""
    data = (LOGS / name).read_bytes()
    prefix = dmg.random_bytes(5, 100) if cut == 1000 else b""
    path = tmp_path / "bad_start.tlog"
    path.write_bytes(prefix + data[cut:])
    result = analyze_log(path)
    assert result.log.format == "tlog"
    assert_same_landings(result, name)
    assert any(w.startswith("skipped ") and "at byte 0" in w for w in result.warnings), result.warnings
    rc, out, err = run_cli(capsys, "--json", str(path))  # the CLI that answered "is not a flight log", exit 8
    assert rc == 0 and err == []
    assert len(json.loads(out)["logs"][0]["landings"]) == len(clean(name).landings)


@needs_logs
@pytest.mark.parametrize("name", [JOEY, BEAST, DISCUSS])
def test_dataflash_in_a_transfer_framing_keeps_its_landings(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str
) -> None:
    """A 64-byte foreign header and a 44-byte foreign block every 4 KiB (tests/damaged_logs.py)."""
    framed, offsets = dmg.transfer_framing((LOGS / name).read_bytes(), seed=9)
    path = tmp_path / "framed.bin"
    path.write_bytes(framed)
    result = analyze_log(path)
    assert result.log.format == "dataflash"
    assert_same_landings(result, name)
    assert result.log.bad_packets >= len(offsets)
    assert any(w.startswith("skipped ") and f"{dmg.FOREIGN_HEADER} at byte 0" in w for w in result.warnings)
    rc, out, err = run_cli(capsys, "--json", str(path))
    assert rc == 0 and err == []
    assert [x["touchdown_time"] for x in json.loads(out)["logs"][0]["landings"]] == pytest.approx(
        times(clean(name)), abs=imu_sample(name)
    )


def _without_records(name: str, t0: float, kinds: tuple[str, ...], cut_at: float) -> bytes:
    """The log cut at the first record after ``cut_at`` with every record of ``kinds`` between ``t0``
    and the cut removed, at pymavlink's record boundaries (the file stays a clean DataFlash log)."""
    records = dataflash_records(name)
    data = (LOGS / name).read_bytes()
    end = next(off for off, kind, t, _ in records if kind == "IMU" and t > cut_at)
    out, last = bytearray(), 0
    for (off, kind, t, _), following in zip(records, [*records[1:], (len(data), "", 0.0, 0.0)]):
        if off >= end:
            break
        if kind in kinds and t >= t0:
            out += data[last:off]
            last = following[0]
    return bytes(out + data[last:end])


#: The landings to end a log on: (log, which landing of its clean analysis), whose times
#: test_analyze.py checks against the README and pymavlink. joeydouglas's log ends 2.5 s after it.
LOG_ENDS = [(JOEY, 0), (BEAST, 0)]
#: The log is cut this long after the touchdown (the detector needs GROUND_HOLD = 1 s from 0.2 s after). [s]
CUT_AFTER = 2.0


@needs_logs
@pytest.mark.parametrize(("name", "which"), LOG_ENDS)
def test_flight_ending_on_the_ground_still_armed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, which: int
) -> None:
    """Cut 2 s after the touchdown, its land events removed (the log of a vehicle still armed on the
    ground, no land event, no disarm): exactly that landing, with the note; cut before it: none."""
    touchdown = times(clean(name))[which]
    ev = [(t, ident) for _, kind, t, ident in dataflash_records(name) if kind == "EV" and t > touchdown]
    assert ev and ev[0][0] - touchdown < CUT_AFTER  # the real log confirms it before the cut: those events go
    path = tmp_path / "ends_on_ground.bin"
    path.write_bytes(_without_records(name, touchdown, ("EV", "MSG"), touchdown + CUT_AFTER))
    result = analyze_log(path)
    assert len(result.landings) == which + 1  # the earlier flight's landing stays as it was
    assert times(result)[:which] == pytest.approx(times(clean(name))[:which], abs=1e-9)
    last = result.landings[-1]
    assert last.touchdown.time == pytest.approx(touchdown, abs=imu_sample(name))
    assert last.touchdown.confirmed_by == ("impact",)
    assert UNCONFIRMED_NOTE in last.notes
    rc, out, err = run_cli(capsys, "--json", str(path))
    assert rc == 0 and err == []
    assert UNCONFIRMED_NOTE in json.loads(out)["logs"][0]["landings"][-1]["notes"]
    # the same log cut 5 s before that touchdown: no landing there
    before = tmp_path / "ends_in_the_air.bin"
    before.write_bytes(_without_records(name, touchdown, ("EV", "MSG"), touchdown - 5.0))
    assert len(analyze_log(before).landings) == which


def _tlog_fuzz_source() -> tuple[bytes, tuple[int, ...]]:
    if not LOGS.is_dir():
        return b"", ()
    return (LOGS / DRONEKIT).read_bytes(), tlog_disarm_offsets(DRONEKIT)


TLOG_FUZZ = _tlog_fuzz_source()
#: Foreign blocks: where (a fraction of the file), how long, the seed of their random bytes.
BLOCKS = st.lists(st.tuples(st.floats(0.0, 1.0), st.integers(1, 300), st.integers(0, 2**31 - 1)), min_size=1, max_size=12)


@needs_logs
@settings(max_examples=20, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(blocks=BLOCKS)
def test_fuzz_foreign_blocks_tlog_keeps_the_landings(blocks: list[tuple[float, int, int]]) -> None:
    """Random foreign blocks anywhere but within 40 kB (about 20 s) of a disarm of the dronekit tlog:
    only the documented errors, and its five landings found within one IMU sample."""
    data, disarms = TLOG_FUZZ
    at = [round(f * len(data)) for f, _, _ in blocks]
    at = [a for a in at if all(abs(a - d) >= 40_000 for d in disarms)]
    damaged = dmg.insert(data, [(a, dmg.random_bytes(seed, size)) for a, (_, size, seed) in zip(at, blocks)])
    result = _analyze_or_error(damaged)
    assert result is not None  # the file stays a readable tlog
    assert len(result.landings) == DRONEKIT_LANDINGS
    assert times(result) == pytest.approx(times(clean(DRONEKIT)), abs=imu_sample(DRONEKIT))


@needs_logs
@settings(max_examples=20, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(blocks=BLOCKS, near=st.booleans())
def test_fuzz_foreign_blocks_dataflash(blocks: list[tuple[float, int, int]], near: bool) -> None:
    """Random foreign blocks in joeydouglas's FMT block plus its landing (SOURCES[-1]): only the
    documented errors; with the blocks kept off the FMT records and 20 kB (about 4.5 s) off the
    impact, the landing found within one IMU sample."""
    data = SOURCES[-1]
    fmt_end = 12_000  # SOURCES[-1] is the first 12 kB (its FMT records) then the landing
    impact_at = fmt_end + first_offset_after(JOEY, JOEY_IMPACT) - 1_380_000
    if near:  # anywhere, the FMT records and the landing included
        at = [round(f * len(data)) for f, _, _ in blocks]
    else:
        at = [fmt_end + round(f * (len(data) - fmt_end)) for f, _, _ in blocks]
        at = [a for a in at if abs(a - impact_at) >= 20_000]
    damaged = dmg.insert(data, [(a, dmg.random_bytes(seed, size)) for a, (_, size, seed) in zip(at, blocks)])
    result = _analyze_or_error(damaged)
    if not near:
        assert result is not None
        assert times(result) == pytest.approx([times(clean(JOEY))[0]], abs=imu_sample(JOEY))
