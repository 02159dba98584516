"""The ``table1`` case of scripts/bench.py: the paper's Table 1 by gearmon against two baselines.

gearmon's ``paper.table1()`` (162 linear cases on the exact frequency-domain path) is timed
interleaved with a naive baseline (per case, the state space of eq. (14) through
``scipy.signal.lsim``, a brick-wall band and ``|np.corrcoef|``, on a few cases scaled to all) and a
strong one (gearmon's algorithm as one vectorised numpy computation over the whole table); both baselines' indices
must agree with gearmon's before their times count.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from bench_common import (
    BAND_HI,
    BAND_LO,
    DURATION,
    FS,
    ID_AGREEMENT_TOL,
    baseline_band_index,
    baseline_brickwall_index,
    load_average,
    require_agreement,
    spread_indices,
    strong_summary,
    time_interleaved,
    verdict,
)
from scipy import signal

from gearmon.core import calibration, paper
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar

TABLE1_TARGET_SECONDS = 0.05
TABLE1_TARGET_RATIO = 200.0
TABLE1_N_CASES = len(paper.SIGMAS) * len(paper.ZETA2) * len(paper.ZETA1) * len(paper.F1)  # 162

#: The strong Table 1 baseline is gearmon's algorithm: it may differ by rounding only. [-]
STRONG_FREQ_AGREEMENT_TOL = 1e-9
#: gearmon's Table 1 and its strong baseline last milliseconds: each timed run makes this many calls. [-]
TABLE1_INNER = 10


# -- the workload and its naive baseline ----------------------------------------------------------
def gaussian_pulse(t: np.ndarray, v0: float, sigma: float, tc: float) -> np.ndarray:
    """Eq. (9) without offset: ``V0 / (sigma sqrt(2 pi)) exp(-(t - tc)^2 / (2 sigma^2))``. [m/s^2]"""
    return v0 / (sigma * math.sqrt(2.0 * math.pi)) * np.exp(-0.5 * ((t - tc) / sigma) ** 2)


def linear_state_space(
    mu: float, omega1: float, omega2: float, zeta1: float, zeta2: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """State space of eq. (14), state ``(y1, y1', y2, y2')``, input ``x0''``, outputs ``(x1'', x2'')``.

    Eq. (14) with ``f1 = 2 zeta1 omega1 y1'`` and ``f2 = 2 zeta2 omega2 y2'``:

        y1'' = -w1^2 y1 - 2 z1 w1 y1' + mu w2^2 y2 + 2 mu z2 w2 y2' - x0''
        y2'' =  w1^2 y1 + 2 z1 w1 y1' - (1+mu) w2^2 y2 - 2 (1+mu) z2 w2 y2'

    The outputs follow eq. (2): ``x1'' = y1'' + x0''`` and ``x2'' = y2'' + y1'' + x0''``, i.e. rows of
    ``A`` plus the direct feed-through of ``B`` and of the ``+ x0''`` term (which cancels).
    """
    w1s, w2s = omega1**2, omega2**2
    c1 = 2.0 * zeta1 * omega1
    c2 = 2.0 * zeta2 * omega2
    A = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-w1s, -c1, mu * w2s, mu * c2],
            [0.0, 0.0, 0.0, 1.0],
            [w1s, c1, -(1.0 + mu) * w2s, -(1.0 + mu) * c2],
        ]
    )
    B = np.array([[0.0], [-1.0], [0.0], [0.0]])
    # x1'' = y1'' + x0'' ; x2'' = y2'' + y1'' + x0''
    C = np.vstack([A[1], A[1] + A[3]])
    D = np.array([[B[1, 0] + 1.0], [B[1, 0] + B[3, 0] + 1.0]])  # both zero
    return A, B, C, D


def table1_case_list() -> list[dict[str, float | int]]:
    """The 162 cases of Table 1, flat in the order (sigma, zeta2, tire case)."""
    cases = []
    for i_sigma, sigma in enumerate(paper.SIGMAS):
        for i_z2, zeta2 in enumerate(paper.ZETA2):
            for i_z1, zeta1 in enumerate(paper.ZETA1):
                for i_f1, f1 in enumerate(paper.F1):
                    cases.append(
                        {
                            "i_sigma": i_sigma,
                            "i_zeta2": i_z2,
                            "column": i_z1 * len(paper.F1) + i_f1,  # column of table1.csv
                            "sigma": sigma,
                            "zeta2": zeta2,
                            "zeta1": zeta1,
                            "f1": f1,
                        }
                    )
    return cases


def baseline_table1_case(case: dict[str, float | int]) -> float:
    """One Table 1 case the straightforward way: lsim of eq. (14), brick-wall filter, |corrcoef|."""
    A, B, C, D = linear_state_space(
        paper.MU, 2.0 * math.pi * float(case["f1"]), paper.OMEGA2, float(case["zeta1"]), float(case["zeta2"])
    )
    n = round(DURATION * FS)
    t = np.arange(n) / FS
    u = gaussian_pulse(t, paper.V0, float(case["sigma"]), paper.TC)
    _, y, _ = signal.lsim((A, B, C, D), U=u, T=t)
    fc = paper.OMEGA2 / (2.0 * math.pi)
    return baseline_brickwall_index(y[:, 0], y[:, 1], FS, fc)


def library_table1_case(table: paper.Table1, case: dict[str, float | int]) -> tuple[float, str]:
    """gearmon's value of one case: from ``paper.table1()`` where the table holds it (sigma = 0.01 s),
    else from ``calibration.linear_damping_index`` (the function ``table1`` uses) on that one case."""
    if case["i_sigma"] == 0:
        return float(table.index[int(case["i_zeta2"]), int(case["column"])]), "paper.table1()"
    car = QuarterCar.from_ratios(
        mu=paper.MU,
        omega1=2.0 * math.pi * float(case["f1"]),
        omega2=paper.OMEGA2,
        zeta1=float(case["zeta1"]),
        zeta2=float(case["zeta2"]),
    )
    x0 = GaussianPulse(paper.V0, float(case["sigma"]), paper.TC).sample(FS, DURATION)
    return float(
        calibration.linear_damping_index(car, x0, FS)
    ), "calibration.linear_damping_index (sigma=0.02 s is averaged in table1)"


# -- strong baseline: the same algorithm as gearmon's, fully vectorised in numpy ---------------------
def strong_table1(direct: bool = False) -> np.ndarray:
    """Table 1 (9 zeta2 rows x 11 columns, the layout of ``table1.csv``), gearmon's algorithm as one
    vectorised numpy computation over all 162 cases.

    The rfft of both sampled pulses at the in-band bins (one call), the transfer functions of eq. (14)
    ``X1''/X0''`` and ``X2''/X0''`` at ``s = 2 pi i f`` for every (pulse width, zeta2, tire case) at
    once by broadcasting, and :func:`baseline_band_index` over the last axis: no Python loop.
    ``direct``: the pulses' spectra at those bins summed directly over the samples where a pulse is
    non-zero (one matrix product), as gearmon does since issue 28, instead of the whole rfft.
    """
    n = round(DURATION * FS)
    t = np.arange(n) / FS
    f = np.fft.rfftfreq(n, 1.0 / FS)
    fc = paper.OMEGA2 / (2.0 * math.pi)
    keep = (f >= BAND_LO * fc) & (f <= BAND_HI * fc)
    s = 2j * math.pi * f[keep]  # (bins,)
    s2 = s * s
    mu, w2 = paper.MU, paper.OMEGA2
    sigmas = np.asarray(paper.SIGMAS)[:, None]
    pulses = gaussian_pulse(t[None, :], paper.V0, sigmas, paper.TC)  # (2, n)
    if direct:
        cols = np.flatnonzero(np.any(pulses != 0.0, axis=0))
        x0 = pulses[:, cols] @ np.exp(-2j * math.pi * (np.outer(cols, np.flatnonzero(keep)) % n) / n)
    else:
        x0 = np.fft.rfft(pulses, axis=-1)[:, keep]  # (2, bins)
    zeta2 = np.asarray(paper.ZETA2)[:, None, None]  # (9, 1, 1)
    zeta1 = np.repeat(paper.ZETA1, len(paper.F1))[None, :, None]  # tire cases in the columns' order
    w1 = 2.0 * math.pi * np.tile(paper.F1, len(paper.ZETA1))[None, :, None]  # (1, 9, 1)
    t2 = 2.0 * zeta2 * w2 * s + w2 * w2  # (9, 1, bins): strut force per sprung mass per unit stroke
    t1 = 2.0 * zeta1 * w1 * s + w1 * w1  # (1, 9, bins): tire force per unsprung mass per unit deflection
    # eq. (14): (s^2 + t1) Y1 - mu t2 Y2 = -X0'' and -t1 Y1 + (s^2 + (1 + mu) t2) Y2 = 0
    det = (s2 + t1) * (s2 + (1.0 + mu) * t2) - mu * t1 * t2  # (9, 9, bins)
    y1 = -(s2 + (1.0 + mu) * t2) / det
    y2 = -t1 / det
    # eq. (2): x1'' = -t1 Y1 + mu t2 Y2, x2'' = -t2 Y2; times each pulse's spectrum: (2, 9, 9, bins)
    h1, h2 = -t1 * y1 + mu * t2 * y2, -t2 * y2
    ids = baseline_band_index(h1[None] * x0[:, None, None, :], h2[None] * x0[:, None, None, :])  # (2, 9, 9)
    # the sigma = 0.01 s cases, then per pulse width the mean over the nine tire cases
    return np.concatenate([ids[0], ids.mean(axis=2).T], axis=1)


# -- the case -------------------------------------------------------------------------------------
def _table1_agreement(
    picked: list[dict[str, float | int]], b_ids: list[float], s_index: np.ndarray, table: paper.Table1, log: Callable[[str], None]
) -> tuple[list[dict[str, Any]], float, float]:
    """Both baselines' indices against gearmon's: the naive one's checks, its and the strong one's max |Id diff|."""
    checks: list[dict[str, Any]] = []
    for case, b_id in zip(picked, b_ids):
        lib_id, source = library_table1_case(table, case)
        checks.append(
            {
                "sigma": case["sigma"],
                "zeta2": case["zeta2"],
                "zeta1": case["zeta1"],
                "f1": case["f1"],
                "baseline_id": b_id,
                "gearmon_id": lib_id,
                "abs_diff": abs(b_id - lib_id),
                "gearmon_source": source,
            }
        )
        log(
            f"  table1 check sigma={case['sigma']:.2f} zeta2={case['zeta2']:.2f} zeta1={case['zeta1']:.2f} "
            f"f1={case['f1']:.2f}: lsim {b_id:.6f}  gearmon {lib_id:.6f}  |diff| {abs(b_id - lib_id):.2e}"
        )
    max_diff = max(c["abs_diff"] for c in checks)
    log(
        f"  table1 naive (lsim) vs gearmon: max |Id diff| = {max_diff:.2e} over {len(checks)} cases "
        f"(tolerance {ID_AGREEMENT_TOL:g})"
    )
    s_diff = float(np.max(np.abs(s_index - table.index)))
    log(
        f"  table1 strong (numpy frequency domain) vs gearmon: max |Id diff| = {s_diff:.2e} over all "
        f"{table.index.size} entries of the table (tolerance {STRONG_FREQ_AGREEMENT_TOL:g})"
    )
    return checks, max_diff, s_diff


def _table1_summary(
    repeat: int,
    picked: list[dict[str, float | int]],
    timed: dict[str, dict[str, Any]],
    checks: list[dict[str, Any]],
    max_diff: float,
    s_diff: float,
    loads: tuple[list[float] | None, list[float] | None],
) -> dict[str, Any]:
    """The case's JSON: gearmon's times, the naive baseline's (scaled to the whole table), the strong one's."""
    ours, naive, strong = timed["gearmon"], timed["naive"], timed["strong"]
    seconds, times = ours["seconds"], ours["times"]
    b_median, b_times = naive["seconds"], naive["times"]
    per_case = b_median / len(picked)
    baseline_seconds = per_case * TABLE1_N_CASES
    ratio = baseline_seconds / seconds
    s_ratio = strong["seconds"] / seconds
    load_before, load_after = loads
    return {
        "seconds": seconds,
        "baseline_seconds": baseline_seconds,
        "ratio": ratio,
        "baseline_kind": "naive",
        "n_cases": TABLE1_N_CASES,
        "baseline_cases_timed": len(picked),
        **verdict(seconds, ratio, TABLE1_TARGET_SECONDS, TABLE1_TARGET_RATIO),
        "repeat": repeat,
        "calls_per_run": TABLE1_INNER,
        "seconds_min": min(times),
        "seconds_all": times,
        "cpu_seconds": ours["cpu_seconds"],
        "cpu_seconds_all": ours["cpu_times"],
        "baseline_seconds_timed": b_median,
        "baseline_seconds_per_case": per_case,
        "baseline_seconds_timed_all": b_times,
        "baseline_cpu_seconds": naive["cpu_seconds"] / len(picked) * TABLE1_N_CASES,
        "cpu_ratio": naive["cpu_seconds"] / len(picked) * TABLE1_N_CASES / ours["cpu_seconds"],
        "baseline_scaled": f"median time of {len(picked)} cases / {len(picked)} x {TABLE1_N_CASES}",
        "workload": "gearmon.core.paper.table1(): 9 zeta2 x 9 tire cases x 2 pulse widths, 15 s at 1 kHz, exact frequency "
        f"domain; seconds per call (median of the runs' means over {TABLE1_INNER} calls)",
        "baseline": "naive, per case: state space of eq. (14), scipy.signal.lsim on the sampled pulse, brick-wall FFT band "
        "[0.65 fc, 1.35 fc], |np.corrcoef|",
        "id_max_abs_diff": max_diff,
        "id_tolerance": ID_AGREEMENT_TOL,
        "ids_agree": bool(max_diff <= ID_AGREEMENT_TOL),
        "id_checks": checks,
        "strong": {
            **strong_summary(strong, ours, s_ratio, s_diff, STRONG_FREQ_AGREEMENT_TOL),
            "cases_timed": TABLE1_N_CASES,
            "calls_per_run": TABLE1_INNER,
            "baseline": "strong (strong_table1): gearmon's algorithm as one vectorised numpy computation over all 162 "
            "cases: rfft of both sampled pulses, transfer functions of eq. (14) at the in-band bins by broadcasting, "
            "band-limited correlation from the spectra (Parseval)",
            "id_compared": "all 99 entries of the 9 x 11 table",
        },
        "load_average_before": load_before,
        "load_average_after": load_after,
    }


def bench_table1(repeat: int, baseline_cases: int, log: Callable[[str], None]) -> dict[str, Any]:
    """Time Table 1 by gearmon and both baselines interleaved, check their indices agree, give the case's JSON."""
    all_cases = table1_case_list()
    picked = [all_cases[i] for i in spread_indices(len(all_cases), baseline_cases)]
    load_before = load_average()
    timed = time_interleaved(
        {
            "gearmon": (paper.table1, TABLE1_INNER),
            "naive": (lambda: [baseline_table1_case(c) for c in picked], 1),
            "strong": (strong_table1, TABLE1_INNER),
            "strong_direct": (lambda: strong_table1(direct=True), TABLE1_INNER),
        },
        repeat,
    )
    load_after = load_average()
    ours, naive, strong = timed["gearmon"], timed["naive"], timed["strong"]
    seconds, table = ours["seconds"], ours["result"]
    b_median, b_ids = naive["seconds"], naive["result"]
    s_seconds, s_index = strong["seconds"], strong["result"]
    per_case = b_median / len(picked)
    baseline_seconds = per_case * TABLE1_N_CASES
    ratio = baseline_seconds / seconds
    checks, max_diff, s_diff = _table1_agreement(picked, b_ids, s_index, table, log)
    s_ratio = s_seconds / seconds
    log(
        f"  table1: gearmon {seconds * 1e3:.2f} ms (CPU {ours['cpu_seconds'] * 1e3:.2f}), naive {baseline_seconds:.2f} s "
        f"({ratio:.0f}x), strong {s_seconds * 1e3:.2f} ms (CPU {strong['cpu_seconds'] * 1e3:.2f}; {s_ratio:.2f}x); "
        f"load average {load_before} -> {load_after}"
    )
    direct = timed["strong_direct"]
    d_diff = float(np.max(np.abs(direct["result"] - table.index)))
    log(
        f"  table1 strong baseline with gearmon's direct in-band sums: {direct['seconds'] * 1e3:.2f} ms (CPU "
        f"{direct['cpu_seconds'] * 1e3:.2f}; {direct['seconds'] / seconds:.2f}x), max |Id diff| {d_diff:.2e}"
    )
    require_agreement("table1 naive baseline (lsim)", max_diff, ID_AGREEMENT_TOL)
    require_agreement("table1 strong baseline, direct sums", d_diff, STRONG_FREQ_AGREEMENT_TOL)
    require_agreement("table1 strong baseline (numpy frequency domain)", s_diff, STRONG_FREQ_AGREEMENT_TOL)
    summary = _table1_summary(repeat, picked, timed, checks, max_diff, s_diff, (load_before, load_after))
    summary["strong_direct"] = {
        **strong_summary(direct, ours, direct["seconds"] / seconds, d_diff, STRONG_FREQ_AGREEMENT_TOL),
        "baseline": "strong_table1(direct=True): the strong baseline with the pulses' in-band spectra summed over their "
        "non-zero samples (gearmon's algorithm since issue 28), reported without a target",
    }
    return summary
