"""Tests of the log builder of ``scripts/bench_analyze.py`` on the real source log.

The built log is checked against pymavlink's plain, unfiltered reading (``recv_msg`` until None) of
both the source and the built file, never against gearmon's own reader alone.
"""

from __future__ import annotations

import collections
import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
LOGS = ROOT.parent / "shared" / "logs"
SOURCE = LOGS / "beastayyg_sample.bin"
needs_logs = pytest.mark.skipif(not SOURCE.is_file(), reason=f"the real flight log {SOURCE.name} is not in {LOGS}")

#: Built size: a few repeats of the 1 MB source, small enough for pymavlink to read it in about a second. [B]
TARGET_BYTES = 3 << 20
#: The builder shifts each repeat by the source's clock span + 1 s (the brief's period). [us]
GAP_US = 1_000_000
#: Clock agreement: the times are integer microseconds; the builder may round its period up to a whole
#: millisecond (when a log has TimeMS columns), so 1 ms is the coarsest honest bound. [us]
CLOCK_TOL_US = 1000


def _script() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_analyze", ROOT / "scripts" / "bench_analyze.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _pymavlink(path: Path) -> tuple[collections.Counter[str], dict[str, list[int]], int]:
    """Per type: message count, TimeUS values in file order; and the EV records with Id 18."""
    from pymavlink import mavutil

    log = mavutil.mavlink_connection(str(path))
    counts: collections.Counter[str] = collections.Counter()
    times: dict[str, list[int]] = collections.defaultdict(list)
    landed = 0
    while (msg := log.recv_msg()) is not None:
        kind = msg.get_type()
        counts[kind] += 1
        if kind != "FMT" and "TimeUS" in msg.get_fieldnames():
            times[kind].append(int(msg.TimeUS))
        if kind == "EV" and msg.Id == 18:
            landed += 1
    log.close()
    return counts, times, landed


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    if not SOURCE.is_file():
        pytest.skip(f"the real flight log {SOURCE.name} is not in {LOGS}")
    out = tmp_path_factory.mktemp("bench") / "big.bin"
    return out, _script().build_dataflash(SOURCE, out, TARGET_BYTES)


@needs_logs
def test_build_dataflash_repeats_every_record_on_one_rising_clock(built: tuple[Path, dict[str, Any]]) -> None:
    out, info = built
    k = info["repeats"]
    assert k >= 2
    assert info["bytes"] == out.stat().st_size >= TARGET_BYTES
    assert [p.name for p in out.parent.iterdir()] == [out.name]  # the temporary file was renamed, none left

    src_counts, src_times, src_landed = _pymavlink(SOURCE)
    counts, times, landed = _pymavlink(out)
    # every type k times, the FMT records once (every non-FMT record of this source carries TimeUS,
    # so the builder writes none of them once only)
    assert all(src_times[kind] for kind in src_counts if kind != "FMT")
    assert counts["FMT"] == src_counts["FMT"]
    expected = {kind: k * n for kind, n in src_counts.items() if kind != "FMT"}
    assert {kind: n for kind, n in counts.items() if kind != "FMT"} == expected
    assert info["records"] == sum(counts.values())

    # the source's clock span from pymavlink's own reading: last minus first TimeUS of all its records
    lo = min(min(v) for v in src_times.values())
    hi = max(max(v) for v in src_times.values())
    span = hi - lo
    assert abs(info["span_s"] * 1e6 - span) <= CLOCK_TOL_US
    period = span + GAP_US

    # IMU: never going back, across the repeats too, and shifted by one period per repeat
    imu = np.asarray(times["IMU"], dtype=np.int64)
    src_imu = np.asarray(src_times["IMU"], dtype=np.int64)
    assert np.all(np.diff(imu) >= 0)
    # its span is its own span in the source plus (k - 1) periods: the source's clock span runs past
    # the IMU (the PARM records at its end come 80 s after the last IMU record)
    assert abs((imu[-1] - imu[0]) - ((src_imu[-1] - src_imu[0]) + (k - 1) * period)) <= CLOCK_TOL_US
    # the clock of all records spans k periods less the last gap: repeats x (span + 1 s) - 1 s
    all_times = np.concatenate([np.asarray(v, dtype=np.int64) for v in times.values()])
    assert abs((all_times.max() - all_times.min()) - (k * period - GAP_US)) <= CLOCK_TOL_US

    # two landings per repeat, each followed by EV 18 (LAND_COMPLETE)
    assert src_landed == 2
    assert landed == 2 * k


@needs_logs
def test_built_log_reads_as_one_boot(built: tuple[Path, dict[str, Any]]) -> None:
    from gearmon.telemetry.readers import read_log

    out, info = built
    data = read_log(out)
    assert data.segments == 1
    assert data.bad_packets == 0
    assert int(np.sum(data.streams["EV"].fields["Id"] == 18)) == 2 * info["repeats"]
    # the reader's duration: the clock's span, as above, within 1 ms (times in microseconds)
    assert abs(data.duration - (info["repeats"] * info["period_s"] - 1.0)) <= 1e-3
