#!/usr/bin/env python
"""Benchmark gearmon's two heavy workloads against straightforward baselines.

This is a benchmark, not a test: it reports timings, ratios and whether each target is met, and
exits 0 whatever the figures are (non-zero only on an error).

Cases
-----
``table1``
    The whole Table 1 of the paper, including both sigma-averaged columns: 162 cases (9 zeta2 x
    9 tire cases x 2 pulse widths) of 15 s at 1 kHz, by ``gearmon.core.paper.table1()`` (exact
    frequency-domain path). Naive baseline: per case, the linear state space of eq. (14)
    integrated by ``scipy.signal.lsim`` on the sampled Gaussian pulse, both absolute accelerations
    band-passed by a brick-wall FFT filter (rfft bins in ``[0.65 fc, 1.35 fc]``) and
    ``|np.corrcoef|``. Strong baseline (``strong_table1``): gearmon's algorithm written plainly,
    a Python loop over the 162 cases, each vectorised over frequency: the rfft of each sampled
    pulse (once per pulse width), the quarter-car transfer functions of eq. (14) at the in-band
    bins, and the band-limited correlation from the two spectra (Parseval). Target (against the
    naive baseline): at most 0.05 s and at least 200x faster.

``analyze_process``
    ``gearmon analyze LOG --aircraft pa28`` of one simulated 2 m/s landing as a whole process, each
    run with an empty calibration cache. Baseline: what the analysis cost before the
    identification replaced the power-law health calibrations (their cold time for the same struts
    in this process, plus the start-up of a process importing ``gearmon.pipeline.analyze``). Target: at
    most 2 s.

``startup``
    ``gearmon analyze --no-cache LOG`` of a small log (one simulated uav20 landing written as a
    tlog; also the smallest real log of ``../shared/logs`` when present) as a whole process,
    without an airframe. Baseline: ``python -m gearmon --version``. Target: at most 0.5 s.

``identify_strut``
    ``gearmon.core.identify.identify`` of one strut from one 15 s, 200 Hz landing (a 2 m/s power-law
    landing, alpha = 2, with 0.05 m/s^2 noise), the exponent fixed and, reported beside, searched.
    Baseline: the same algorithm written plainly in ``bench_identify.py`` (``baseline_identify``: filters
    designed per call, ``sosfilt`` per column, ``lstsq`` per candidate and exponent, the Newey-West
    sum lag by lag). Target: at most 5 ms per fixed-alpha call and no slower than the baseline.

``power_law_batch``
    100 power-law (alpha = 2) landings of 15 s at 1 kHz in one batched call of
    ``gearmon.core.strut.simulate``, followed by ``gearmon.core.dsp.damping_index`` of each. Naive baseline:
    per case, ``scipy.integrate.solve_ivp`` (RK45, ``t_eval`` on the 1 kHz grid, rtol 1e-6, atol
    1e-9, ``max_step`` = the pulse sigma by default, analytic pulse input) on the same equations
    (eq. 3), then the same brick-wall filter and ``|np.corrcoef|``. Strong baseline
    (``strong_power_law``): one ``solve_ivp`` call over the whole batch (the 100 cases' states
    stacked in one 400-vector, a numpy right-hand side, the same method, tolerances, ``max_step``
    and ``t_eval``), then the brick-wall index of all cases at once from their in-band spectra.
    Target (against the naive baseline): at most 2 s and at least 30x faster.

``rigid_joint``
    The rigid airframe's joint identification (``analyze --airframe-model rigid``) of one
    coupled-world 2 m/s landing per airframe (pa28, uav20, 737; healthy, the airframe's default
    noise, simulated, written as a tlog and read back once, outside the timing): the struts' forces
    from the airframe's motion (``gearmon.pipeline.rigid.rigid_segment``) and every strut's
    force-law fits (``gearmon.pipeline.struts._rigid_assessment``), on the inputs one untimed
    ``analyze_data`` of the log hands them (``bench_rigid.py``). CPU ms per landing, the median of
    ``--repeat`` runs of 10 landings. Beside it, interleaved, the quarter car's identification of the
    same landing's struts (``assess_strut``, the default path): not a baseline of the same algorithm
    (none is written), its ratio rigid / quarter car reported. Both timed paths' readings must equal
    the analysis's. Target (issue 24, acceptance 7): at most 10 CPU ms per landing on every airframe.

Each workload (ours and the baselines) is timed with ``time.perf_counter`` as the median of
``--repeat`` runs in this process; for ``table1`` and ``power_law_batch`` the runs of gearmon and
of both baselines are interleaved (the order rotated each round) so that a change of load on a
shared machine falls on all of them, and the 1-minute load average is recorded before and after.
The naive baselines run on a few cases spread over the workload and are scaled per case to the
full case count; the strong ones run the whole workload. Every baseline's indices are compared
with gearmon's: a difference above the stated tolerance is an error (exit 1), so that a baseline
which computes something else cannot pass as a speed figure.

The cases live beside this file: ``bench_table1.py``, ``bench_power_law.py``, ``bench_identify.py``,
``bench_rigid.py`` and ``bench_process.py`` (touchdown, simulate and analyze processes), with what they share (timing,
agreement checks, the brick-wall index, verdicts, the machine block) in ``bench_common.py``; this
file runs them and prints the table or the JSON.

Usage::

    python scripts/bench.py            # table on stdout
    python scripts/bench.py --json     # one JSON object on stdout
    python scripts/bench.py --quick    # smoke run: 1 repeat, fewer baseline cases
    python scripts/bench.py --only rigid_joint            # one case (repeatable: --only a --only b)
    python scripts/bench.py --only rigid_joint --json     # its figures per airframe under "airframes"

Run it from the checkout with ``PYTHONPATH=.`` when the environment's gearmon is installed from
another one (an editable install elsewhere), so that the code timed is this checkout's.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_common import load_average, machine_info  # machine_info: the other scripts' machine block
from bench_identify import IDENT_INNER, bench_identify
from bench_power_law import POWER_PULSE, bench_power_law
from bench_process import bench_analyze_process, bench_cg_only_process, bench_simulate_process, bench_startup, bench_touchdown
from bench_rigid import RIGID_AIRFRAMES, RIGID_INNER, bench_rigid
from bench_strut import bench_strut
from bench_table1 import bench_table1

__all__ = [
    "bench_analyze_process",
    "bench_cg_only_process",
    "bench_identify",
    "bench_power_law",
    "bench_rigid",
    "bench_simulate_process",
    "bench_startup",
    "bench_strut",
    "bench_table1",
    "bench_touchdown",
    "load_average",
    "machine_info",
    "main",
]


#: The cases in the order they run (``--only`` picks among them).
CASE_NAMES = (
    "table1",
    "power_law_batch",
    "strut_landing",
    "touchdown",
    "simulate_process",
    "analyze_process",
    "cg_only_process",
    "startup",
    "identify_strut",
    "rigid_joint",
)


def print_table(results: dict[str, dict[str, Any]]) -> None:
    header = (
        f"{'case':<16} {'seconds':>10} {'cpu_s':>9} {'baseline_s':>11} {'base_cpu_s':>10} {'ratio':>9} {'target':>18} "
        f"{'result':>6}  load before -> after"
    )
    print(header)
    print("-" * len(header))
    for name, r in results.items():
        unit = "CPU s" if r.get("target_is_cpu") else "s"
        target = f"<={r['target_seconds']:g} {unit}, >={r['target_ratio']:g}x"
        result = "pass" if r["meets_target"] else "FAIL"
        cpu = f"{r['cpu_seconds']:>9.4f}" if r.get("cpu_seconds") is not None else f"{'-':>9}"
        b_cpu = f"{r['baseline_cpu_seconds']:>10.3f}" if r.get("baseline_cpu_seconds") is not None else f"{'-':>10}"
        loads = f"{r.get('load_average_before')} -> {r.get('load_average_after')}"
        print(
            f"{name:<16} {r['seconds']:>10.4f} {cpu} {r['baseline_seconds']:>11.3f} {b_cpu} {r['ratio']:>8.2f}x {target:>18} "
            f"{result:>6}  {loads}"
        )
    for name, r in results.items():
        misses = []
        if not r["meets_seconds"]:
            misses.append(
                f"{r['seconds']:.3f} s is {r['seconds'] / r['target_seconds']:.2f}x the {r['target_seconds']:g} s limit"
            )
        if not r["meets_ratio"]:
            misses.append(f"ratio {r['ratio']:.1f}x is {r['target_ratio'] / r['ratio']:.2f}x short of {r['target_ratio']:g}x")
        if misses:
            print(f"  {name}: " + "; ".join(misses))
    print(
        "seconds: median of the whole workload; baseline_s: median of the baseline on "
        "a few cases, scaled per case to the full case count (for table1 and power_law_batch the naive "
        "baseline, against which their targets are set)."
    )
    paired = {name: r for name, r in results.items() if "strong" in r}
    if not paired:
        return
    print()
    print(
        "baselines of table1 and power_law_batch, timed interleaved with gearmon in this run "
        "(ratio = baseline / gearmon, wall clock and process CPU time):"
    )
    header = (
        f"{'case':<16} {'baseline':<8} {'seconds':>9} {'baseline_s':>10} {'ratio':>9} {'cpu_ratio':>9} "
        f"{'max|dId|':>9} {'tol':>6} {'cases':>5}"
    )
    print(header)
    print("-" * len(header))
    for name, r in paired.items():
        s = r["strong"]
        rows = (
            ("naive", r["baseline_seconds"], r["ratio"], r["cpu_ratio"], r["id_max_abs_diff"], r["id_tolerance"],
             r["baseline_cases_timed"]),
            ("strong", s["baseline_seconds"], s["ratio"], s["cpu_ratio"], s["id_max_abs_diff"], s["id_tolerance"],
             s["cases_timed"]),
        )  # fmt: skip
        for kind, b_seconds, ratio, cpu_ratio, diff, tol, cases in rows:
            print(
                f"{name:<16} {kind:<8} {r['seconds']:>9.4f} {b_seconds:>10.4f} {ratio:>8.2f}x {cpu_ratio:>8.2f}x "
                f"{diff:>9.1e} {tol:>6g} {cases:>5}"
            )
        print(f"  load average (1, 5, 15 min) before {r['load_average_before']}, after {r['load_average_after']}")
    print(
        "naive: lsim / solve_ivp per case (a few cases timed, scaled); strong: the same algorithm as gearmon written "
        "plainly (table1: one vectorised numpy computation over all 162 cases) or one solve_ivp over the stacked batch "
        "(power_law_batch), whole workload timed. max|dId|: largest index difference from gearmon (above tol is an error)."
    )


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description=(
            "Time gearmon's Table 1 (162 linear cases, exact frequency-domain path) and a batch of 100 "
            "power-law landings (one batched RK4 simulate call) against naive per-case baselines "
            "(scipy.signal.lsim, scipy.integrate.solve_ivp) and strong ones (Table 1 per case in numpy's "
            "frequency domain; one solve_ivp over the stacked batch) measured in the same run. "
            "Reports medians, ratios and pass/fail against the targets; always exits 0 unless an error occurs "
            "(a baseline whose indices disagree with gearmon's is one: exit 1)."
        ),
        epilog="Example: python scripts/bench.py --json > bench.json",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object (machine info and cases) instead of the table")
    parser.add_argument(
        "--repeat",
        type=int,
        default=None,
        metavar="N",
        help="timed runs per workload, median reported (default 5; 1 with --quick)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="fast smoke run: 1 repeat, 2 lsim and 1 solve_ivp naive baseline cases (same workloads, strong baselines whole)",
    )
    parser.add_argument(
        "--table1-baseline-cases",
        type=int,
        default=None,
        metavar="K",
        help="Table 1 cases the naive lsim baseline runs (default 6; 2 with --quick)",
    )
    parser.add_argument(
        "--power-baseline-cases",
        type=int,
        default=None,
        metavar="K",
        help="power-law cases the naive per-case solve_ivp baseline runs (default 3; 1 with --quick)",
    )
    parser.add_argument(
        "--ivp-max-step",
        type=float,
        default=float(np.asarray(POWER_PULSE.sigma)),
        metavar="S",
        help="max_step of both solve_ivp baselines in seconds (default: the pulse sigma, 0.01 s)",
    )
    parser.add_argument(
        "--only",
        action="append",
        default=None,
        metavar="CASE",
        help=f"run only this case (repeatable; one of {', '.join(CASE_NAMES)})",
    )
    args = parser.parse_args(argv)
    unknown = sorted(set(args.only or ()) - set(CASE_NAMES))
    if unknown:
        parser.error(f"unknown case(s) {', '.join(unknown)}; expected {', '.join(CASE_NAMES)}")
    if args.repeat is None:
        args.repeat = 1 if args.quick else 5
    if args.table1_baseline_cases is None:
        args.table1_baseline_cases = 2 if args.quick else 6
    if args.power_baseline_cases is None:
        args.power_baseline_cases = 1 if args.quick else 3
    for name in ("repeat", "table1_baseline_cases", "power_baseline_cases"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be at least 1")
    if not args.ivp_max_step > 0:
        parser.error("--ivp-max-step must be positive")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)

    def log(msg: str) -> None:
        # progress and agreement checks: stderr under --json so that stdout holds only the JSON
        print(msg, file=sys.stderr if args.json else sys.stdout, flush=True)

    log(f"load average (1, 5, 15 min) at start: {load_average()}")
    cases: list[tuple[str, str, Callable[[], dict[str, Any]]]] = [
        ("table1", f"{args.repeat} repeat(s), naive lsim baseline on {args.table1_baseline_cases} case(s), strong "
         "vectorised numpy baseline on all", lambda: bench_table1(args.repeat, args.table1_baseline_cases, log)),
        ("power_law_batch", f"{args.repeat} repeat(s), naive solve_ivp baseline on {args.power_baseline_cases} case(s), "
         "strong stacked solve_ivp on all",
         lambda: bench_power_law(args.repeat, args.power_baseline_cases, args.ivp_max_step, log)),
        ("strut_landing", f"{args.repeat} repeat(s): adaptive, RK4 plan, stacked solve_ivp",
         lambda: bench_strut(args.repeat, log)),
        ("touchdown", f"{args.repeat} repeat(s)", lambda: bench_touchdown(args.repeat, log)),
        ("simulate_process", f"{args.repeat} cold and {args.repeat} warm run(s)",
         lambda: bench_simulate_process(args.repeat, log)),
        ("analyze_process", f"{args.repeat} cold run(s) of gearmon analyze --aircraft pa28",
         lambda: bench_analyze_process(args.repeat, log)),
        ("cg_only_process", f"{args.repeat} run(s) each of gearmon analyze --aircraft 737 with and without --cg-only",
         lambda: bench_cg_only_process(args.repeat, log)),
        ("startup", f"{args.repeat} run(s) each of gearmon --version and gearmon analyze of a small log",
         lambda: bench_startup(args.repeat, log)),
        ("identify_strut", f"{args.repeat} repeat(s) of {IDENT_INNER} calls, alpha fixed and searched, plain baseline",
         lambda: bench_identify(args.repeat, log)),
        ("rigid_joint", f"{args.repeat} repeat(s) of {RIGID_INNER} landings per airframe ({', '.join(RIGID_AIRFRAMES)}), "
         "the quarter car's identification interleaved", lambda: bench_rigid(args.repeat, log)),
    ]  # fmt: skip
    assert [name for name, _, _ in cases] == list(CASE_NAMES)
    results = {}
    for name, what, run in cases:
        if args.only and name not in args.only:
            continue
        log(f"{name}: {what}")
        before = load_average()
        result = run()
        # every case carries the machine's load around it (the 1-, 5- and 15-minute averages)
        result.setdefault("load_average_before", before)
        result.setdefault("load_average_after", load_average())
        results[name] = result

    if args.json:
        print(json.dumps({"machine": machine_info(), "quick": bool(args.quick), "cases": results}, indent=2))
    else:
        m = machine_info()
        print()
        print(
            f"{m['date_utc']}  {m['cpu_model']}  cpus={m['cpu_count']}  python {m['python']}  "
            f"numpy {m['numpy']}  scipy {m['scipy']}  load {m['load_average']}{'  (quick)' if args.quick else ''}"
        )
        print_table(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
