"""The whole-process cases of scripts/bench.py: the JSBSim touchdown, ``gearmon simulate`` and ``gearmon analyze``.

``touchdown`` times the default airframe's JSBSim touchdown in this process against real time;
``simulate_process`` and ``analyze_process`` run the CLI as subprocesses with an empty calibration
cache per run, against the start-up of a process importing what the command imports (and, for
``analyze``, the power-law health calibrations the identification replaced).
"""

from __future__ import annotations

import json
import os
import statistics
import sys
import time
from collections.abc import Callable
from typing import Any

from bench_common import DURATION, FS, cpu_now, time_median, verdict

TOUCHDOWN_TARGET_FACTOR = 20.0  # at least 20x faster than real time
SIMULATE_TARGET_SECONDS = 10.0  # `gearmon simulate --sink-rate 2` as a whole process
ANALYZE_TARGET_SECONDS = 2.0  # `gearmon analyze --aircraft pa28` of one landing as a whole process, empty cache (issue 12)
STARTUP_TARGET_SECONDS = 0.5  # `gearmon analyze` of a small log as a whole process (issue 15)
CG_ONLY_TARGET_CPU_SECONDS = 2.0  # `gearmon analyze --aircraft 737 --cg-only` of one landing, CPU (issue 28)
#: The smallest real log of ../shared/logs (93 kB DataFlash), timed beside the simulated one when present.
SMALL_REAL_LOG = os.path.join(os.path.dirname(__file__), "..", "..", "shared", "logs", "joeydouglas_2014-10-18_21-12-23.bin")


def bench_touchdown(repeat: int, log: Callable[[str], None]) -> dict[str, Any]:
    """The JSBSim touchdown of the default airframe alone: 2 m/s, 15 s after touchdown at 1 kHz.

    The baseline is real time: the simulated span (release to the end of the record).
    """
    from gearmon.sim.airframe import DEFAULT_AIRFRAME, load_airframe
    from gearmon.sim.touchdown import run_touchdown

    frame = load_airframe(DEFAULT_AIRFRAME)

    def once() -> Any:
        return run_touchdown(
            frame.jsbsim_model, sink_rate=2.0, speed=frame.approach_speed, mass=frame.mass,
            main_contacts=frame.main_contacts, aircraft_path=frame.jsbsim_root, duration=DURATION, rate=FS,
        )  # fmt: skip

    cpu: list[float] = []
    seconds, times, run = time_median(once, repeat, cpu)
    simulated = float(run.t[-1])
    factor = simulated / seconds
    log(f"  touchdown {frame.jsbsim_model}: {simulated:.2f} s simulated in {seconds:.3f} s ({factor:.0f}x real time)")
    return {
        "seconds": seconds,
        "baseline_seconds": simulated,
        "ratio": factor,
        **verdict(seconds, factor, simulated / TOUCHDOWN_TARGET_FACTOR, TOUCHDOWN_TARGET_FACTOR),
        "repeat": repeat,
        "seconds_all": times,
        "cpu_seconds": statistics.median(cpu),
        "cpu_seconds_all": cpu,
        "workload": f"run_touchdown({frame.jsbsim_model!r}): sink 2 m/s, {DURATION:g} s after touchdown at {FS:g} Hz",
        "baseline": "real time: the simulated span from release to the end of the record",
    }


def bench_simulate_process(repeat: int, log: Callable[[str], None]) -> dict[str, Any]:
    """`gearmon simulate --sink-rate 2` as a whole process, each run with an empty calibration cache.

    The baseline is the bare start-up of a process importing what the command imports
    (``python -c "import gearmon.sim.landing"``); the JSON also gives the warm-cache median.
    """
    import subprocess
    import tempfile

    command = [sys.executable, "-m", "gearmon.cli", "simulate", "--sink-rate", "2"]

    def run(env_cache: str) -> None:
        env = dict(os.environ, GEARMON_CACHE=env_cache)
        subprocess.run(command, check=True, capture_output=True, env=env, timeout=600)

    cold, cold_cpu = [], []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as folder:
            c0, t0 = cpu_now(), time.perf_counter()
            run(folder)
            cold.append(time.perf_counter() - t0)
            cold_cpu.append(cpu_now() - c0)
    with tempfile.TemporaryDirectory() as folder:
        run(folder)
        warm = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            run(folder)
            warm.append(time.perf_counter() - t0)
    startup_cpu: list[float] = []
    startup, startup_all, _ = time_median(
        lambda: subprocess.run([sys.executable, "-c", "import gearmon.sim.landing"], check=True, timeout=120), repeat, startup_cpu
    )
    seconds = statistics.median(cold)
    log(
        f"  simulate process: cold cache {seconds:.2f} s (CPU {statistics.median(cold_cpu):.2f} s), warm "
        f"{statistics.median(warm):.2f} s, start-up {startup:.2f} s (CPU {statistics.median(startup_cpu):.2f} s)"
    )
    return {
        "seconds": seconds,
        "baseline_seconds": startup,
        "ratio": startup / seconds,
        **verdict(seconds, startup / seconds, SIMULATE_TARGET_SECONDS, 0.0),
        "repeat": repeat,
        "seconds_all": cold,
        "cpu_seconds": statistics.median(cold_cpu),
        "cpu_seconds_all": cold_cpu,
        "baseline_cpu_seconds": statistics.median(startup_cpu),
        "warm_cache_seconds": statistics.median(warm),
        "warm_cache_seconds_all": warm,
        "baseline_seconds_all": startup_all,
        "workload": "python -m gearmon.cli simulate --sink-rate 2 (default airframe), empty calibration cache per run",
        "baseline": "process start-up: python -c 'import gearmon.sim.landing' (the ratio is the share of start-up)",
    }


def bench_analyze_process(repeat: int, log: Callable[[str], None]) -> dict[str, Any]:
    """`gearmon analyze --aircraft pa28` of one simulated landing as a whole process, empty cache per run.

    The log is written once by ``gearmon simulate --sink-rate 2 --aircraft pa28 --tlog``. The
    baseline is what the same analysis cost before the identification: each strut's damper health
    read off a power-law calibration at its contact sink rate (``gearmon.core.assess.health_calibration``,
    the time-domain calibration over 13 healths that the identification replaces), timed in this
    process with an empty cache, plus the bare start-up of a process importing ``gearmon.pipeline.analyze``.
    """
    import subprocess
    import tempfile

    from gearmon.core import assess
    from gearmon.sim.airframe import load_airframe

    with tempfile.TemporaryDirectory() as work:
        tlog = os.path.join(work, "pa28.tlog")
        sim = subprocess.run(
            [sys.executable, "-m", "gearmon.cli", "simulate", "--sink-rate", "2", "--aircraft", "pa28", "--tlog", tlog, "--json"],
            check=True, capture_output=True, env=dict(os.environ, GEARMON_CACHE=work), timeout=600, text=True,
        )  # fmt: skip
        struts = json.loads(sim.stdout)["struts"]
        command = [sys.executable, "-m", "gearmon.cli", "analyze", tlog, "--aircraft", "pa28", "--json"]
        cold, cold_cpu = [], []
        for _ in range(repeat):
            with tempfile.TemporaryDirectory() as cache:
                c0, t0 = cpu_now(), time.perf_counter()
                subprocess.run(command, check=True, capture_output=True, env=dict(os.environ, GEARMON_CACHE=cache), timeout=600)
                cold.append(time.perf_counter() - t0)
                cold_cpu.append(cpu_now() - c0)
    frame = load_airframe("pa28")

    def old_health_calibrations() -> None:
        for s in struts:
            definition = frame.strut(s["name"])
            step = assess.SINK_RATE_STEP  # the old analysis's rounding of the contact sink rate
            v0 = round(s["contact_sink_rate"] / step) * step
            assess.health_calibration(
                frame.quarter_car(definition), nominal_a2=definition.damper_a2, contact_sink_rate=v0, duration=15.0,
                zeta1=frame.calibration_zeta1, sigmas=frame.calibration_sigma, cache=None,
            )  # fmt: skip

    calibrations, calibrations_all, _ = time_median(old_health_calibrations, max(1, repeat // 2))
    startup, startup_all, _ = time_median(
        lambda: subprocess.run([sys.executable, "-c", "import gearmon.pipeline.analyze"], check=True, timeout=120), repeat
    )
    seconds = statistics.median(cold)
    baseline = startup + calibrations
    log(
        f"  analyze process (pa28): cold cache {seconds:.2f} s (CPU {statistics.median(cold_cpu):.2f} s); before the "
        f"identification about {baseline:.2f} s"
    )
    return {
        "seconds": seconds,
        "baseline_seconds": baseline,
        "ratio": baseline / seconds,
        **verdict(seconds, baseline / seconds, ANALYZE_TARGET_SECONDS, 0.0),
        "repeat": repeat,
        "seconds_all": cold,
        "cpu_seconds": statistics.median(cold_cpu),
        "cpu_seconds_all": cold_cpu,
        "baseline_calibration_seconds_all": calibrations_all,
        "baseline_startup_seconds_all": startup_all,
        "workload": "python -m gearmon.cli analyze LOG --aircraft pa28 --json, one simulated 2 m/s landing, empty cache per run",
        "baseline": "start-up (python -c 'import gearmon.pipeline.analyze') + the power-law health calibrations it replaced",
    }


def bench_startup(repeat: int, log: Callable[[str], None]) -> dict[str, Any]:
    """``gearmon analyze`` of a small log as a whole process, against ``gearmon --version`` (issue 15).

    The small log is one simulated uav20 landing written as a tlog (``gearmon simulate --aircraft
    uav20 --tlog``), analysed without an airframe (landings and hard-landing figures: what loads
    no strut model) and with the calibration cache off; the smallest real log of ``../shared/logs``
    is timed the same way when present. The baseline is ``python -m gearmon --version``: the
    interpreter and the CLI's own start-up. Each run is a fresh process; medians of ``repeat``.
    """
    import subprocess
    import tempfile

    cpu: dict[str, list[float]] = {}

    def process(args: list[str]) -> tuple[float, list[float]]:
        command = [sys.executable, "-m", "gearmon", *args]
        runs_cpu = cpu.setdefault(args[-1] if args[0] == "analyze" else args[0], [])
        seconds, runs, _ = time_median(
            lambda: subprocess.run(command, check=True, capture_output=True, timeout=120), repeat, runs_cpu
        )
        return seconds, runs

    with tempfile.TemporaryDirectory() as work:
        tlog = os.path.join(work, "uav20.tlog")
        subprocess.run(
            [sys.executable, "-m", "gearmon", "simulate", "--sink-rate", "1.5", "--aircraft", "uav20", "--tlog", tlog],
            check=True, capture_output=True, env=dict(os.environ, GEARMON_CACHE=work), timeout=600,
        )  # fmt: skip
        version, version_all = process(["--version"])
        seconds, seconds_all = process(["analyze", "--no-cache", tlog])
        real = process(["analyze", "--no-cache", SMALL_REAL_LOG]) if os.path.isfile(SMALL_REAL_LOG) else None
        size = os.path.getsize(tlog)
    log(
        f"  start-up: gearmon --version {version:.3f} s; analyze of a {size / 1e3:.0f} kB tlog {seconds:.3f} s"
        + (f"; of the 93 kB real DataFlash log {real[0]:.3f} s" if real else "")
    )
    return {
        "seconds": seconds,
        "baseline_seconds": version,
        "ratio": version / seconds,
        **verdict(seconds, version / seconds, STARTUP_TARGET_SECONDS, 0.0),
        "repeat": repeat,
        "seconds_all": seconds_all,
        "cpu_seconds": statistics.median(cpu[tlog]),
        "cpu_seconds_all": cpu[tlog],
        "baseline_cpu_seconds": statistics.median(cpu["--version"]),
        "real_log_cpu_seconds": statistics.median(cpu[SMALL_REAL_LOG]) if real else None,
        "baseline_seconds_all": version_all,
        "log_bytes": size,
        "real_log": os.path.basename(SMALL_REAL_LOG) if real else None,
        "real_log_seconds": real[0] if real else None,
        "real_log_seconds_all": real[1] if real else None,
        "workload": "python -m gearmon analyze --no-cache LOG, one simulated uav20 landing (tlog), no airframe, a fresh process",
        "baseline": "python -m gearmon --version (interpreter and CLI start-up; the ratio is its share)",
    }


def bench_cg_only_process(repeat: int, log: Callable[[str], None]) -> dict[str, Any]:
    """`gearmon analyze --aircraft 737 --cg-only` of one simulated 2 m/s landing as a whole process.

    The log is written once by ``gearmon simulate --sink-rate 2 --aircraft 737 --tlog``; each run
    has the calibration cache off (``--no-cache``). The baseline is the same analysis without
    ``--cg-only`` (each strut identified from its gear accelerometer), timed interleaved with it;
    the ratio is baseline / CG-only (below 1: the CG-only fit costs more). Target (issue 28): at
    most 2 CPU s.
    """
    import subprocess
    import tempfile

    runs: dict[str, tuple[list[float], list[float]]] = {"cg_only": ([], []), "gear": ([], [])}
    with tempfile.TemporaryDirectory() as work:
        tlog = os.path.join(work, "737.tlog")
        subprocess.run(
            [sys.executable, "-m", "gearmon.cli", "simulate", "--sink-rate", "2", "--aircraft", "737", "--tlog", tlog],
            check=True, capture_output=True, env=dict(os.environ, GEARMON_CACHE=work), timeout=600,
        )  # fmt: skip
        base = [sys.executable, "-m", "gearmon.cli", "analyze", tlog, "--aircraft", "737", "--json", "--no-cache"]
        for _ in range(repeat):
            for name, extra in (("cg_only", ["--cg-only"]), ("gear", [])):
                c0, t0 = cpu_now(), time.perf_counter()
                subprocess.run([*base, *extra], check=True, capture_output=True, timeout=600)
                runs[name][0].append(time.perf_counter() - t0)
                runs[name][1].append(cpu_now() - c0)
    (wall, cpu), (b_wall, b_cpu) = runs["cg_only"], runs["gear"]
    seconds, cpu_seconds = statistics.median(wall), statistics.median(cpu)
    log(
        f"  cg-only process (737): {seconds:.2f} s (CPU {cpu_seconds:.2f} s); with the gear streams "
        f"{statistics.median(b_wall):.2f} s (CPU {statistics.median(b_cpu):.2f} s)"
    )
    return {
        "seconds": seconds,
        "baseline_seconds": statistics.median(b_wall),
        "ratio": statistics.median(b_wall) / seconds,
        **verdict(cpu_seconds, 0.0, CG_ONLY_TARGET_CPU_SECONDS, 0.0),
        "target_is_cpu": True,
        "repeat": repeat,
        "seconds_all": wall,
        "cpu_seconds": cpu_seconds,
        "cpu_seconds_all": cpu,
        "baseline_cpu_seconds": statistics.median(b_cpu),
        "baseline_cpu_seconds_all": b_cpu,
        "cpu_ratio": statistics.median(b_cpu) / cpu_seconds,
        "workload": "python -m gearmon.cli analyze LOG --aircraft 737 --cg-only --json --no-cache, one simulated 2 m/s landing",
        "baseline": "the same analysis without --cg-only (the gear accelerometers' identification), interleaved",
    }
