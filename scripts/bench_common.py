"""What scripts/bench.py's cases share: timing, the agreement checks, the brick-wall index, verdicts, the machine.

The timing helpers (a median of runs, and runs of several workloads interleaved so that a change of
load falls on all of them), the check that a baseline computed gearmon's numbers before its time
counts, the baselines' brick-wall band-limited index of eq. (16) (from the records and from their
spectra), the target verdict every case reports and the machine block that ``bench.py``,
``bench_analyze.py``, ``bench_fleet.py``, ``bench_report.py`` and ``bench_cluster.py`` print (they
reach it as ``bench.machine_info``).
"""

from __future__ import annotations

import datetime as dt
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import scipy

import gearmon
from gearmon.core import paper

# -- workload constants -------------------------------------------------------------------------
FS = paper.FS  # 1 kHz
DURATION = paper.DURATION  # 15 s

#: Time-domain baselines' indices must agree with gearmon's within this (lsim and solve_ivp see the
#: response gearmon's exact path leaves out at the record's end, or integrate with other errors). [-]
ID_AGREEMENT_TOL = 1e-3

#: Brick-wall band of the baselines, relative to fc. [-]
BAND_LO, BAND_HI = 0.65, 1.35


# -- timing ---------------------------------------------------------------------------------------
def cpu_now() -> float:
    """CPU time (user + system) of this process and of its children that have ended. [s]

    ``subprocess.run`` waits for its child, so a whole-process case's CPU is the difference of
    two readings around it.
    """
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def time_median(fn: Callable[[], Any], repeat: int, cpu: list[float] | None = None) -> tuple[float, list[float], Any]:
    """Median wall time of ``repeat`` calls of ``fn`` (perf_counter), all times, last result; each
    call's CPU time (:func:`cpu_now`, children included) appended to ``cpu`` when given."""
    times = []
    result = None
    for _ in range(repeat):
        c0, t0 = cpu_now(), time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
        if cpu is not None:
            cpu.append(cpu_now() - c0)
    return statistics.median(times), times, result


def time_interleaved(runs: dict[str, tuple[Callable[[], Any], int]], repeat: int) -> dict[str, dict[str, Any]]:
    """Time several workloads in turn: one untimed warm-up call each, then ``repeat`` rounds.

    ``runs`` maps a name to ``(fn, calls)``; a timed run makes ``calls`` calls of ``fn`` and
    counts the wall time (``perf_counter``) and the process's CPU time (``process_time``) per
    call. Each round runs every workload once, the order rotated from round to round, so that a
    change of load on a shared machine falls on every workload alike. Returns, per name:
    ``seconds`` (median wall time per call), ``times``, ``cpu_seconds`` (median CPU time per
    call), ``cpu_times`` and ``result`` (of the last call).
    """
    names = list(runs)
    wall: dict[str, list[float]] = {name: [] for name in names}
    cpu: dict[str, list[float]] = {name: [] for name in names}
    results = {name: fn() for name, (fn, _) in runs.items()}  # warm-up: first-call costs are no one's speed
    for r in range(repeat):
        shift = r % len(names)
        for name in names[shift:] + names[:shift]:
            fn, calls = runs[name]
            c0, t0 = time.process_time(), time.perf_counter()
            for _ in range(calls):
                results[name] = fn()
            wall[name].append((time.perf_counter() - t0) / calls)
            cpu[name].append((time.process_time() - c0) / calls)
    return {
        name: {
            "seconds": statistics.median(wall[name]),
            "times": wall[name],
            "cpu_seconds": statistics.median(cpu[name]),
            "cpu_times": cpu[name],
            "result": results[name],
        }
        for name in names
    }


#: The child of :func:`peak_rss`: imports, an optional warm-up on the file's first ``WARM_BYTES`` (a
#: copy in a temporary folder), the resident set before the call, the call, ``ru_maxrss`` after it.
_RSS_PROBE = """
import resource, sys, tempfile
from pathlib import Path
what, path, warm = sys.argv[1], Path(sys.argv[2]), int(sys.argv[3])
import pyulog
from gearmon.telemetry.readers import read_log
from gearmon.telemetry.tlog import _mav_defs
_mav_defs()
run = read_log
if what == "analyze":
    from gearmon.pipeline.analyze import analyze_log as run
if warm:
    with tempfile.TemporaryDirectory() as tmp:
        head = Path(tmp) / ("head" + path.suffix)
        with path.open("rb") as f:
            head.write_bytes(f.read(warm))
        try:
            run(head)
        except Exception:
            pass
def kb(key):
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith(key))
before, high_before = kb("VmRSS"), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
run(path)
print(before, high_before, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""
#: The warm-up's share of the log: its first 64 KiB, so that the code numpy and the readers load on
#: first use (sort kernels: 1 MB) is in the baseline, not in the log's working set. [bytes]
WARM_BYTES = 1 << 16


def peak_rss(path: str | Path, what: str = "read", warm: int = WARM_BYTES) -> dict[str, Any]:
    """Peak resident set of one ``read_log`` (``what="read"``) or ``analyze_log`` (``"analyze"``) of
    ``path`` in a fresh child process (Linux; ``nice``-d by the caller if wanted).

    The child imports the readers, pymavlink's dialect and pyulog (and the pipeline for
    ``analyze``), reads a copy of the file's first ``warm`` bytes once (0: no warm-up), then
    measures. Returns ``peak_bytes`` (the child's ``ru_maxrss`` after the call: its whole peak,
    the interpreter and imports included), ``baseline_bytes`` (``VmRSS`` just before the call:
    the interpreter, imports and warm-up), ``increment_bytes`` (peak - baseline: the call's
    working set, the file's mapped or read pages included), ``high_before_bytes`` (``ru_maxrss``
    before the call: if it equals the peak the call did not raise it) [bytes], and
    ``peak_ratio`` and ``increment_ratio`` over the file's size [-].
    """
    path = Path(path)
    out = subprocess.run(
        [sys.executable, "-c", _RSS_PROBE, what, str(path), str(int(warm))], capture_output=True, text=True, check=True
    )
    before, high_before, peak = (int(v) * 1024 for v in out.stdout.split()[-3:])
    size = path.stat().st_size
    return {
        "what": what,
        "file_bytes": size,
        "peak_bytes": peak,
        "baseline_bytes": before,
        "high_before_bytes": high_before,
        "increment_bytes": peak - before,
        "peak_ratio": peak / size,
        "increment_ratio": (peak - before) / size,
        "warm_bytes": int(warm),
    }


def load_average() -> list[float] | None:
    """The machine's 1-, 5- and 15-minute load averages (``os.getloadavg``), None where unknown."""
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except (AttributeError, OSError):
        return None


class AgreementError(RuntimeError):
    """A baseline computed other numbers than gearmon: its time is no comparison."""


def require_agreement(what: str, max_diff: float, tol: float) -> None:
    """Raise :class:`AgreementError` when ``max_diff`` exceeds ``tol`` (or is NaN)."""
    if not max_diff <= tol:
        raise AgreementError(f"{what}: max |Id difference| {max_diff:.3e} exceeds the tolerance {tol:g}")


def spread_indices(n_total: int, k: int) -> list[int]:
    """``k`` distinct indices spread evenly over ``range(n_total)`` (first and last included)."""
    k = max(1, min(k, n_total))
    return sorted({round(float(v)) for v in np.linspace(0, n_total - 1, k)})


# -- baseline pieces (deliberately independent of gearmon's physics and DSP) ---------------------
def baseline_brickwall_index(x1dd: np.ndarray, x2dd: np.ndarray, fs: float, fc: float) -> float:
    """Eq. (16): |corrcoef| of both signals after keeping the rfft bins in [0.65 fc, 1.35 fc]."""
    n = x1dd.size
    f = np.fft.rfftfreq(n, 1.0 / fs)
    keep = (f >= BAND_LO * fc) & (f <= BAND_HI * fc)
    s1 = np.fft.rfft(x1dd)
    s2 = np.fft.rfft(x2dd)
    s1[~keep] = 0.0
    s2[~keep] = 0.0
    a = np.fft.irfft(s1, n=n)
    b = np.fft.irfft(s2, n=n)
    return float(abs(np.corrcoef(a, b)[0, 1]))


def baseline_band_index(s1: np.ndarray, s2: np.ndarray) -> np.ndarray:
    """Eq. (16) from the gear and fuselage spectra at the in-band rfft bins (last axis). [-]

    Parseval: the brick-wall-filtered records' cross and auto sums are ``Re sum S1 conj(S2)``,
    ``sum |S1|^2`` and ``sum |S2|^2`` over the band (the common factor 2/N cancels; no DC bin, so the
    filtered means are zero).
    """
    num = np.sum((s1 * np.conj(s2)).real, axis=-1)
    den = np.sqrt(np.sum(np.abs(s1) ** 2, axis=-1) * np.sum(np.abs(s2) ** 2, axis=-1))
    return np.abs(num) / den


# -- verdicts and the machine ----------------------------------------------------------------------
def strong_summary(strong: dict[str, Any], ours: dict[str, Any], ratio: float, diff: float, tolerance: float) -> dict[str, Any]:
    """The JSON keys both cases give their strong baseline: its times, its ratios, its agreement with gearmon."""
    return {
        "baseline_seconds": strong["seconds"],
        "baseline_seconds_min": min(strong["times"]),
        "baseline_seconds_all": strong["times"],
        "ratio": ratio,
        "baseline_cpu_seconds": strong["cpu_seconds"],
        "baseline_cpu_seconds_all": strong["cpu_times"],
        "cpu_ratio": strong["cpu_seconds"] / ours["cpu_seconds"],
        "id_max_abs_diff": diff,
        "id_tolerance": tolerance,
        "ids_agree": bool(diff <= tolerance),
    }


def verdict(seconds: float, ratio: float, target_seconds: float, target_ratio: float) -> dict[str, Any]:
    meets_seconds = seconds <= target_seconds
    meets_ratio = ratio >= target_ratio
    return {
        "target_seconds": target_seconds,
        "target_ratio": target_ratio,
        "meets_seconds": bool(meets_seconds),
        "meets_ratio": bool(meets_ratio),
        "meets_target": bool(meets_seconds and meets_ratio),
    }


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_info() -> dict[str, Any]:
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:
        affinity = None
    return {
        "date_utc": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "cpu_count": os.cpu_count(),
        "cpus_usable": affinity,
        "cpu_model": cpu_model(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "gearmon": gearmon.__version__,
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
        "load_average": load_average(),
    }
