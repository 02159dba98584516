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

``identify_strut``
    ``gearmon.core.identify.identify`` of one strut from one 15 s, 200 Hz landing (a 2 m/s power-law
    landing, alpha = 2, with 0.05 m/s^2 noise), the exponent fixed and, reported beside, searched.
    Baseline: the same algorithm written plainly in this file (``baseline_identify``: filters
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

Each workload (ours and the baselines) is timed with ``time.perf_counter`` as the median of
``--repeat`` runs in this process; for ``table1`` and ``power_law_batch`` the runs of gearmon and
of both baselines are interleaved (the order rotated each round) so that a change of load on a
shared machine falls on all of them, and the 1-minute load average is recorded before and after.
The naive baselines run on a few cases spread over the workload and are scaled per case to the
full case count; the strong ones run the whole workload. Every baseline's indices are compared
with gearmon's: a difference above the stated tolerance is an error (exit 1), so that a baseline
which computes something else cannot pass as a speed figure.

Usage::

    python scripts/bench.py            # table on stdout
    python scripts/bench.py --json     # one JSON object on stdout
    python scripts/bench.py --quick    # smoke run: 1 repeat, fewer baseline cases
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy
from scipy import signal
from scipy.integrate import solve_ivp

import gearmon
from gearmon.core import calibration, dsp, paper
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, simulate

# -- workload constants -------------------------------------------------------------------------
FS = paper.FS  # 1 kHz
DURATION = paper.DURATION  # 15 s

TABLE1_TARGET_SECONDS = 0.05
TABLE1_TARGET_RATIO = 200.0
TABLE1_N_CASES = len(paper.SIGMAS) * len(paper.ZETA2) * len(paper.ZETA1) * len(paper.F1)  # 162

POWER_N_CASES = 100
POWER_ALPHA = 2.0
POWER_MU = 10.0
POWER_OMEGA1 = 62.8  # rad/s
POWER_OMEGA2 = 6.28  # rad/s
POWER_ZETA1 = 0.05
POWER_LAMBDA2 = (0.2, 0.6)  # linspace bounds
POWER_PULSE = GaussianPulse(1.0, 0.01, 0.05)
POWER_TARGET_SECONDS = 2.0
POWER_TARGET_RATIO = 30.0

#: Time-domain baselines' indices must agree with gearmon's within this (lsim and solve_ivp see the
#: response gearmon's exact path leaves out at the record's end, or integrate with other errors). [-]
ID_AGREEMENT_TOL = 1e-3
#: The strong Table 1 baseline is gearmon's algorithm: it may differ by rounding only. [-]
STRONG_FREQ_AGREEMENT_TOL = 1e-9
#: gearmon's Table 1 and its strong baseline last milliseconds: each timed run makes this many calls. [-]
TABLE1_INNER = 10

#: Brick-wall band of the baselines, relative to fc. [-]
BAND_LO, BAND_HI = 0.65, 1.35


# -- timing ---------------------------------------------------------------------------------------
def time_median(fn: Callable[[], Any], repeat: int) -> tuple[float, list[float], Any]:
    """Median wall time of ``repeat`` calls of ``fn`` (perf_counter), all times, last result."""
    times = []
    result = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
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


def power_law_car() -> QuarterCar:
    return QuarterCar.from_ratios(
        mu=POWER_MU,
        omega1=POWER_OMEGA1,
        omega2=POWER_OMEGA2,
        zeta1=POWER_ZETA1,
        lambda2=np.linspace(*POWER_LAMBDA2, POWER_N_CASES),
        alpha=POWER_ALPHA,
    )


def ours_power_law() -> np.ndarray:
    """The batched workload: one simulate() call for all 100 struts, then the index of each."""
    car = power_law_car()
    x0 = POWER_PULSE.sample(FS, DURATION)
    response = simulate(car, x0, FS)
    fc = POWER_OMEGA2 / (2.0 * math.pi)
    return np.asarray(dsp.damping_index(response.x1dd, response.x2dd, FS, fc))


def baseline_power_law_case(car: QuarterCar, i: int, max_step: float) -> float:
    """One power-law landing with solve_ivp (RK45) on eq. (3), physical parameters of case ``i``."""

    def field_(name: str) -> float:
        return float(np.broadcast_to(np.asarray(getattr(car, name), dtype=float), car.shape)[i])

    m, M, k1, c1, k2, a2, alpha = (field_(n) for n in ("m", "M", "k1", "c1", "k2", "a2", "alpha"))
    mu = M / m
    w1s, w2s = k1 / m, k2 / M
    c1m = c1 / m
    v0 = float(np.asarray(POWER_PULSE.V0))
    sigma = float(np.asarray(POWER_PULSE.sigma))
    tc = float(np.asarray(POWER_PULSE.tc))
    amp = v0 / (sigma * math.sqrt(2.0 * math.pi))

    def damper(v: float) -> float:  # F / M = (a2 / M) |v|^alpha sgn v, eq. (5)
        return a2 / M * math.copysign(abs(v) ** alpha, v)

    def rhs(t: float, z: np.ndarray) -> list[float]:
        y1, v1, y2, v2 = z
        x0dd = amp * math.exp(-0.5 * ((t - tc) / sigma) ** 2)
        f1 = c1m * v1
        f2 = damper(v2)
        a1 = -f1 - w1s * y1 + mu * f2 + mu * w2s * y2 - x0dd
        a2_ = f1 + w1s * y1 - (1.0 + mu) * f2 - (1.0 + mu) * w2s * y2
        return [v1, a1, v2, a2_]

    n = round(DURATION * FS)
    t = np.arange(n) / FS
    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, 0.0, 0.0, 0.0], method="RK45", t_eval=t, rtol=1e-6, atol=1e-9, max_step=max_step)
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed on power-law case {i}: {sol.message}")
    y1, v1, y2, v2 = sol.y
    # absolute accelerations, eq. (2): x1'' = y1'' + x0'', x2'' = y2'' + y1'' + x0''
    f2 = (a2 / M) * np.sign(v2) * np.abs(v2) ** alpha
    x2dd = -(f2 + w2s * y2)
    x1dd = -c1m * v1 - w1s * y1 + mu * (f2 + w2s * y2)
    fc = math.sqrt(w2s) / (2.0 * math.pi)
    return baseline_brickwall_index(x1dd, x2dd, FS, fc)


# -- strong baselines: the same algorithms as gearmon's, written plainly with numpy and scipy -----
def baseline_band_index(s1: np.ndarray, s2: np.ndarray) -> np.ndarray:
    """Eq. (16) from the gear and fuselage spectra at the in-band rfft bins (last axis). [-]

    Parseval: the brick-wall-filtered records' cross and auto sums are ``Re sum S1 conj(S2)``,
    ``sum |S1|^2`` and ``sum |S2|^2`` over the band (the common factor 2/N cancels; no DC bin, so the
    filtered means are zero).
    """
    num = np.sum((s1 * np.conj(s2)).real, axis=-1)
    den = np.sqrt(np.sum(np.abs(s1) ** 2, axis=-1) * np.sum(np.abs(s2) ** 2, axis=-1))
    return np.abs(num) / den


def strong_table1() -> np.ndarray:
    """Table 1 (9 zeta2 rows x 11 columns, the layout of ``table1.csv``), gearmon's algorithm written plainly.

    Per case, vectorised over the ~10 in-band frequencies: the transfer functions of eq. (14),
    ``X1''/X0''`` and ``X2''/X0''`` at ``s = 2 pi i f``, times the rfft of the sampled pulse, then
    :func:`baseline_band_index`. The rfft of each pulse and the band are computed once, as a careful
    engineer would (they do not depend on the strut); the cases are a plain Python loop.
    """
    n = round(DURATION * FS)
    t = np.arange(n) / FS
    f = np.fft.rfftfreq(n, 1.0 / FS)
    fc = paper.OMEGA2 / (2.0 * math.pi)
    keep = (f >= BAND_LO * fc) & (f <= BAND_HI * fc)
    s = 2j * math.pi * f[keep]
    s2 = s * s
    mu, w2 = paper.MU, paper.OMEGA2
    ids = np.empty((len(paper.SIGMAS), len(paper.ZETA2), len(paper.ZETA1) * len(paper.F1)))
    for i_sigma, sigma in enumerate(paper.SIGMAS):
        x0 = np.fft.rfft(gaussian_pulse(t, paper.V0, sigma, paper.TC))[keep]
        for i_z2, zeta2 in enumerate(paper.ZETA2):
            t2 = 2.0 * zeta2 * w2 * s + w2 * w2  # strut force per sprung mass per unit stroke, Laplace
            for i_z1, zeta1 in enumerate(paper.ZETA1):
                for i_f1, f1 in enumerate(paper.F1):
                    w1 = 2.0 * math.pi * f1
                    t1 = 2.0 * zeta1 * w1 * s + w1 * w1  # tire force per unsprung mass per unit deflection
                    # eq. (14): (s^2 + t1) Y1 - mu t2 Y2 = -X0'' and -t1 Y1 + (s^2 + (1 + mu) t2) Y2 = 0
                    det = (s2 + t1) * (s2 + (1.0 + mu) * t2) - mu * t1 * t2
                    y1 = -(s2 + (1.0 + mu) * t2) / det * x0
                    y2 = -t1 / det * x0
                    # eq. (2): x1'' = y1'' + x0'' = -t1 Y1 + mu t2 Y2, x2'' = y2'' + y1'' + x0'' = -t2 Y2
                    x1dd = -t1 * y1 + mu * t2 * y2
                    x2dd = -t2 * y2
                    ids[i_sigma, i_z2, i_z1 * len(paper.F1) + i_f1] = baseline_band_index(x1dd, x2dd)
    # the sigma = 0.01 s cases, then per pulse width the mean over the nine tire cases
    return np.concatenate([ids[0], ids.mean(axis=2).T], axis=1)


def strong_power_law(max_step: float) -> tuple[np.ndarray, int]:
    """The whole power-law batch in one ``solve_ivp`` call: indices and the right-hand-side evaluations.

    The 100 cases' states ``(y1, y1', y2, y2')`` are stacked in one vector of 400 and the right-hand
    side of eq. (3) is numpy over the batch; method, tolerances, ``max_step``, ``t_eval`` and the
    analytic pulse are those of :func:`baseline_power_law_case`. Note that RK45's step control then
    works on the RMS error of all 400 states together, so all cases share one step sequence.
    """
    car = power_law_car()
    nb = POWER_N_CASES

    def field_(name: str) -> np.ndarray:
        return np.broadcast_to(np.asarray(getattr(car, name), dtype=float), car.shape).reshape(nb)

    m, M, k1, c1, k2, a2, alpha = (field_(n) for n in ("m", "M", "k1", "c1", "k2", "a2", "alpha"))
    if not np.all(alpha == alpha[0]):
        raise ValueError("the strong baseline takes one damper exponent for the whole batch")
    exponent = float(alpha[0])
    mu = M / m
    w1s, w2s = k1 / m, k2 / M
    c1m, gain = c1 / m, a2 / M
    v0 = float(np.asarray(POWER_PULSE.V0))
    sigma = float(np.asarray(POWER_PULSE.sigma))
    tc = float(np.asarray(POWER_PULSE.tc))
    amp = v0 / (sigma * math.sqrt(2.0 * math.pi))

    def rhs(t: float, z: np.ndarray) -> np.ndarray:
        y1, v1, y2, v2 = z.reshape(4, nb)
        x0dd = amp * math.exp(-0.5 * ((t - tc) / sigma) ** 2)
        f1 = c1m * v1 + w1s * y1
        s2 = gain * np.sign(v2) * np.abs(v2) ** exponent + w2s * y2  # damper, eq. (5), and spring per M
        return np.concatenate([v1, mu * s2 - f1 - x0dd, v2, f1 - (1.0 + mu) * s2])

    n = round(DURATION * FS)
    t = np.arange(n) / FS
    sol = solve_ivp(rhs, (0.0, t[-1]), np.zeros(4 * nb), method="RK45", t_eval=t, rtol=1e-6, atol=1e-9, max_step=max_step)
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed on the stacked power-law batch: {sol.message}")
    y1, v1, y2, v2 = sol.y.reshape(4, nb, n)
    s2 = gain[:, None] * np.sign(v2) * np.abs(v2) ** exponent + w2s[:, None] * y2
    # absolute accelerations, eq. (2): x2'' = -s2, x1'' = mu s2 - c1/m y1' - w1^2 y1
    x2dd = -s2
    x1dd = mu[:, None] * s2 - c1m[:, None] * v1 - w1s[:, None] * y1
    fc = math.sqrt(float(w2s[0])) / (2.0 * math.pi)
    if not np.allclose(w2s, w2s[0], rtol=1e-12, atol=0.0):
        raise ValueError("the strong baseline takes one suspension frequency for the whole batch")
    f = np.fft.rfftfreq(n, 1.0 / FS)
    keep = (f >= BAND_LO * fc) & (f <= BAND_HI * fc)
    ids = baseline_band_index(np.fft.rfft(x1dd, axis=-1)[:, keep], np.fft.rfft(x2dd, axis=-1)[:, keep])
    return ids, int(sol.nfev)


# -- cases ----------------------------------------------------------------------------------------
def _strong_summary(strong: dict[str, Any], ours: dict[str, Any], ratio: float, diff: float, tolerance: float) -> dict[str, Any]:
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


def bench_table1(repeat: int, baseline_cases: int, log: Callable[[str], None]) -> dict[str, Any]:
    all_cases = table1_case_list()
    picked = [all_cases[i] for i in spread_indices(len(all_cases), baseline_cases)]
    load_before = load_average()
    timed = time_interleaved(
        {
            "gearmon": (paper.table1, TABLE1_INNER),
            "naive": (lambda: [baseline_table1_case(c) for c in picked], 1),
            "strong": (strong_table1, TABLE1_INNER),
        },
        repeat,
    )
    load_after = load_average()
    ours, naive, strong = timed["gearmon"], timed["naive"], timed["strong"]
    seconds, times, table = ours["seconds"], ours["times"], ours["result"]
    b_median, b_times, b_ids = naive["seconds"], naive["times"], naive["result"]
    s_seconds, s_index = strong["seconds"], strong["result"]
    per_case = b_median / len(picked)
    baseline_seconds = per_case * TABLE1_N_CASES
    ratio = baseline_seconds / seconds

    checks = []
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
    s_ratio = s_seconds / seconds
    log(
        f"  table1: gearmon {seconds * 1e3:.2f} ms (CPU {ours['cpu_seconds'] * 1e3:.2f}), naive {baseline_seconds:.2f} s "
        f"({ratio:.0f}x), strong {s_seconds * 1e3:.2f} ms (CPU {strong['cpu_seconds'] * 1e3:.2f}; {s_ratio:.2f}x); "
        f"load average {load_before} -> {load_after}"
    )
    require_agreement("table1 naive baseline (lsim)", max_diff, ID_AGREEMENT_TOL)
    require_agreement("table1 strong baseline (numpy frequency domain)", s_diff, STRONG_FREQ_AGREEMENT_TOL)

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
            **_strong_summary(strong, ours, s_ratio, s_diff, STRONG_FREQ_AGREEMENT_TOL),
            "cases_timed": TABLE1_N_CASES,
            "calls_per_run": TABLE1_INNER,
            "baseline": "strong (strong_table1): gearmon's algorithm written plainly, a Python loop over the 162 cases, "
            "each vectorised over the in-band bins: rfft of each sampled pulse (once per width), transfer functions of "
            "eq. (14), band-limited correlation from the spectra (Parseval)",
            "id_compared": "all 99 entries of the 9 x 11 table",
        },
        "load_average_before": load_before,
        "load_average_after": load_after,
    }


def bench_power_law(repeat: int, baseline_cases: int, max_step: float, log: Callable[[str], None]) -> dict[str, Any]:
    car = power_law_car()
    picked = spread_indices(POWER_N_CASES, baseline_cases)
    load_before = load_average()
    timed = time_interleaved(
        {
            "gearmon": (ours_power_law, 1),
            "naive": (lambda: [baseline_power_law_case(car, i, max_step) for i in picked], 1),
            "strong": (lambda: strong_power_law(max_step), 1),
        },
        repeat,
    )
    load_after = load_average()
    ours, naive, strong = timed["gearmon"], timed["naive"], timed["strong"]
    seconds, times, ids = ours["seconds"], ours["times"], ours["result"]
    b_median, b_times, b_ids = naive["seconds"], naive["times"], naive["result"]
    s_seconds, (s_ids, s_nfev) = strong["seconds"], strong["result"]
    per_case = b_median / len(picked)
    baseline_seconds = per_case * POWER_N_CASES
    ratio = baseline_seconds / seconds

    lambda2 = np.linspace(*POWER_LAMBDA2, POWER_N_CASES)
    checks = []
    for i, b_id in zip(picked, b_ids):
        checks.append(
            {
                "lambda2": float(lambda2[i]),
                "baseline_id": b_id,
                "gearmon_id": float(ids[i]),
                "abs_diff": abs(b_id - float(ids[i])),
            }
        )
        log(
            f"  power_law check lambda2={lambda2[i]:.4f}: solve_ivp {b_id:.6f}  batched {ids[i]:.6f}  "
            f"|diff| {abs(b_id - ids[i]):.2e}"
        )
    max_diff = max(c["abs_diff"] for c in checks)
    log(
        f"  power_law naive (solve_ivp per case) vs batched: max |Id diff| = {max_diff:.2e} over {len(checks)} cases "
        f"(tolerance {ID_AGREEMENT_TOL:g})"
    )
    s_diffs = np.abs(s_ids - ids)
    s_diff = float(np.max(s_diffs))
    log(
        f"  power_law strong (one stacked solve_ivp) vs batched: max |Id diff| = {s_diff:.2e} over all "
        f"{POWER_N_CASES} cases, at lambda2={lambda2[int(np.argmax(s_diffs))]:.4f} (tolerance {ID_AGREEMENT_TOL:g}); "
        f"{s_nfev} right-hand-side calls"
    )
    s_ratio = s_seconds / seconds
    log(
        f"  power_law: gearmon {seconds:.3f} s (CPU {ours['cpu_seconds']:.3f}), naive {baseline_seconds:.2f} s "
        f"({ratio:.1f}x), strong {s_seconds:.3f} s (CPU {strong['cpu_seconds']:.3f}; {s_ratio:.2f}x); "
        f"load average {load_before} -> {load_after}"
    )
    require_agreement("power_law_batch naive baseline (solve_ivp per case)", max_diff, ID_AGREEMENT_TOL)
    require_agreement("power_law_batch strong baseline (one stacked solve_ivp)", s_diff, ID_AGREEMENT_TOL)

    return {
        "seconds": seconds,
        "baseline_seconds": baseline_seconds,
        "ratio": ratio,
        "baseline_kind": "naive",
        "n_cases": POWER_N_CASES,
        "baseline_cases_timed": len(picked),
        **verdict(seconds, ratio, POWER_TARGET_SECONDS, POWER_TARGET_RATIO),
        "repeat": repeat,
        "seconds_min": min(times),
        "seconds_all": times,
        "cpu_seconds": ours["cpu_seconds"],
        "cpu_seconds_all": ours["cpu_times"],
        "baseline_seconds_timed": b_median,
        "baseline_seconds_per_case": per_case,
        "baseline_seconds_timed_all": b_times,
        "baseline_cpu_seconds": naive["cpu_seconds"] / len(picked) * POWER_N_CASES,
        "cpu_ratio": naive["cpu_seconds"] / len(picked) * POWER_N_CASES / ours["cpu_seconds"],
        "baseline_scaled": f"median time of {len(picked)} cases / {len(picked)} x {POWER_N_CASES}",
        "baseline_max_step": max_step,
        "workload": f"one gearmon.core.strut.simulate call on {POWER_N_CASES} power-law struts (alpha={POWER_ALPHA:g}, "
        f"lambda2 {POWER_LAMBDA2[0]}..{POWER_LAMBDA2[1]}), 15 s at 1 kHz, then gearmon.core.dsp.damping_index",
        "baseline": f"naive, per case: scipy.integrate.solve_ivp RK45 on eq. (3), t_eval 1 kHz grid, rtol 1e-6, atol 1e-9, "
        f"max_step {max_step:g} s, analytic pulse; brick-wall FFT band [0.65 fc, 1.35 fc], |np.corrcoef|",
        "id_max_abs_diff": max_diff,
        "id_tolerance": ID_AGREEMENT_TOL,
        "ids_agree": bool(max_diff <= ID_AGREEMENT_TOL),
        "id_checks": checks,
        "strong": {
            **_strong_summary(strong, ours, s_ratio, s_diff, ID_AGREEMENT_TOL),
            "cases_timed": POWER_N_CASES,
            "rhs_evaluations": s_nfev,
            "baseline": f"strong (strong_power_law): one scipy.integrate.solve_ivp call over the whole batch, the "
            f"{POWER_N_CASES} cases' states stacked in one vector, numpy right-hand side, RK45, t_eval 1 kHz grid, rtol 1e-6, "
            f"atol 1e-9, max_step {max_step:g} s, analytic pulse; brick-wall index of all cases from their in-band spectra",
            "id_compared": f"all {POWER_N_CASES} cases",
        },
        "load_average_before": load_before,
        "load_average_after": load_after,
    }


# -- report ---------------------------------------------------------------------------------------
TOUCHDOWN_TARGET_FACTOR = 20.0  # at least 20x faster than real time
SIMULATE_TARGET_SECONDS = 10.0  # `gearmon simulate --sink-rate 2` as a whole process
ANALYZE_TARGET_SECONDS = 2.0  # `gearmon analyze --aircraft pa28` of one landing as a whole process, empty cache (issue 12)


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

    seconds, times, run = time_median(once, repeat)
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

    cold = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as folder:
            t0 = time.perf_counter()
            run(folder)
            cold.append(time.perf_counter() - t0)
    with tempfile.TemporaryDirectory() as folder:
        run(folder)
        warm = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            run(folder)
            warm.append(time.perf_counter() - t0)
    startup, startup_all, _ = time_median(
        lambda: subprocess.run([sys.executable, "-c", "import gearmon.sim.landing"], check=True, timeout=120), repeat
    )
    seconds = statistics.median(cold)
    log(f"  simulate process: cold cache {seconds:.2f} s, warm {statistics.median(warm):.2f} s, start-up {startup:.2f} s")
    return {
        "seconds": seconds,
        "baseline_seconds": startup,
        "ratio": startup / seconds,
        **verdict(seconds, startup / seconds, SIMULATE_TARGET_SECONDS, 0.0),
        "repeat": repeat,
        "seconds_all": cold,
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
        cold = []
        for _ in range(repeat):
            with tempfile.TemporaryDirectory() as cache:
                t0 = time.perf_counter()
                subprocess.run(command, check=True, capture_output=True, env=dict(os.environ, GEARMON_CACHE=cache), timeout=600)
                cold.append(time.perf_counter() - t0)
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
    log(f"  analyze process (pa28): cold cache {seconds:.2f} s; before the identification about {baseline:.2f} s")
    return {
        "seconds": seconds,
        "baseline_seconds": baseline,
        "ratio": baseline / seconds,
        **verdict(seconds, baseline / seconds, ANALYZE_TARGET_SECONDS, 0.0),
        "repeat": repeat,
        "seconds_all": cold,
        "baseline_calibration_seconds_all": calibrations_all,
        "baseline_startup_seconds_all": startup_all,
        "workload": "python -m gearmon.cli analyze LOG --aircraft pa28 --json, one simulated 2 m/s landing, empty cache per run",
        "baseline": "start-up (python -c 'import gearmon.pipeline.analyze') + the power-law health calibrations it replaced",
    }


# -- identification of one strut ----------------------------------------------------------------------
IDENT_FS = 200.0  # the airframes' accelerometer rate [Hz]
IDENT_DURATION = 15.0  # [s], the record starting IDENT_PRE before contact
IDENT_PRE = 0.1  # [s]
IDENT_F2 = 1.5  # suspension frequency [Hz]
IDENT_ALPHA = 2.0
IDENT_NOISE = 0.05  # white on both records [m/s^2]
IDENT_INNER = 20  # calls per timed run (a call lasts milliseconds)
IDENT_TARGET_SECONDS = 0.005  # fixed-alpha identification of one strut
IDENT_TARGET_RATIO = 1.0  # no slower than the plain baseline
#: gearmon's and the baseline's zeta2 and frequency, and their standard errors, must agree within these
#: (relative) to call the comparison like for like: the baseline integrates with scipy's Simpson
#: (another third-order scheme) and takes the window's noise floor by np.percentile, which moves the
#: noisy values by 1e-4 and the standard errors by a few per cent. [-]
IDENT_AGREEMENT_TOL = {"zeta2": 1e-3, "frequency": 1e-3, "zeta2_sigma": 0.05, "frequency_sigma": 0.05}


def ident_records() -> tuple[np.ndarray, np.ndarray]:
    """One noisy 2 m/s power-law landing: gear and fuselage specific forces at 200 Hz, 15 s from 0.1 s
    before contact (gearmon.core.strut.simulate at 1 kHz, the airframes' anti-aliasing decimation)."""
    from gearmon.sim.landing import sensor_samples

    car = QuarterCar.from_ratios(
        mu=10.0, omega1=2 * math.pi * 12.0, omega2=2 * math.pi * IDENT_F2, zeta1=0.05, lambda2=0.3, alpha=IDENT_ALPHA
    )
    sigma = 0.015
    x0 = GaussianPulse(2.0, sigma, IDENT_PRE + 5 * sigma).sample(FS, IDENT_DURATION)
    response = simulate(car, x0, FS)
    rng = np.random.default_rng(12)
    gear, fuselage = (
        sensor_samples(np.asarray(x).ravel(), FS, IDENT_FS)
        + 9.80665
        + rng.normal(0.0, IDENT_NOISE, round(IDENT_DURATION * IDENT_FS))
        for x in (response.x1dd, response.x2dd)
    )
    return gear, fuselage


def baseline_identify(gear: np.ndarray, fuselage: np.ndarray, fs: float, fc: float, alpha: float | None) -> tuple[float, ...]:
    """The same algorithm as ``gearmon.core.identify.identify`` written plainly: filters designed per call,
    ``scipy.signal.sosfilt`` forward and backward per column, ``scipy.integrate.cumulative_simpson``,
    ``numpy.linalg.lstsq`` per candidate and exponent, the Newey-West sum lag by lag and the noise
    propagation column by column. Returns ``(zeta2, zeta2_sigma, frequency, frequency_sigma, alpha)``."""
    from scipy.integrate import cumulative_simpson

    n, dt = gear.size, 1.0 / fs
    rest = round(IDENT_PRE * fs)
    hp = signal.butter(2, 0.1 * fc, btype="highpass", fs=fs, output="sos")
    band = signal.butter(2, [0.3 * fc, 3.0 * fc], btype="bandpass", fs=fs, output="sos")

    def zero_phase(filters: list[np.ndarray], x: np.ndarray) -> np.ndarray:
        for sos in filters:
            x = signal.sosfilt(sos, signal.sosfilt(sos, x)[::-1])[::-1]
        return x

    def rev_integral(a: np.ndarray) -> np.ndarray:
        return dt * np.cumsum(a[::-1])[::-1]

    d = fuselage - gear
    v_raw = cumulative_simpson(d - np.mean(d[:rest]), dx=dt, initial=0.0)
    v_hp = zero_phase([hp], v_raw)
    t = np.arange(n) / (n - 1)
    target = zero_phase([hp, band], fuselage - np.mean(fuselage[:rest]))
    nuisance = [zero_phase([hp, band], c) for c in (np.ones(n), t, t * t)]
    width = round(2.0 * fs / fc)  # the window: smoothed power above 30x its 5th percentile and 1 % of its peak
    power = np.convolve(target**2, np.ones(width) / width, mode="same")
    loud = np.flatnonzero(power > max(30.0 * np.percentile(power, 5.0), 0.01 * power.max()))
    n_fit = n if n < 4 * width or loud.size == 0 else min(n, loud[-1] + width)
    alphas = [alpha] if alpha is not None else [round(0.3 + 0.1 * i, 6) for i in range(28)]
    best = None
    for v, filters in ((v_raw, [hp, band]), (v_hp, [band])):
        k = int(np.argmax(np.abs(v_hp)))
        reach = round(0.25 * fs / fc)
        i = max(0, k - reach) + int(np.argmax(np.abs(v[max(0, k - reach) : k + reach + 1])))
        y0, y1, y2 = np.abs(v[i - 1 : i + 2])
        shift = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
        vmax = y1 - 0.25 * (y0 - y2) * shift
        spring = zero_phase(filters, cumulative_simpson(v, dx=dt, initial=0.0))
        fits = []
        for a in alphas:
            phi = zero_phase(filters, np.sign(v) * np.abs(v / vmax) ** a)
            X = np.column_stack([phi, spring, *nuisance])[:n_fit]
            b = np.linalg.lstsq(X, target[:n_fit], rcond=None)[0]
            fits.append((float(np.sum((target[:n_fit] - X @ b) ** 2)), a, b, X))
        if alpha is None:
            j = min(range(len(fits)), key=lambda m: fits[m][0])
            a = fits[j][1]
            if 0 < j < len(fits) - 1:
                r0, r1, r2 = fits[j - 1][0], fits[j][0], fits[j + 1][0]
                a = a + 0.05 * (r0 - r2) / (r0 - 2 * r1 + r2)
            phi = zero_phase(filters, np.sign(v) * np.abs(v / vmax) ** a)
            X = np.column_stack([phi, spring, *nuisance])[:n_fit]
            b = np.linalg.lstsq(X, target[:n_fit], rcond=None)[0]
            fits = [(float(np.sum((target[:n_fit] - X @ b) ** 2)), a, b, X)]
        rss, a, b, X = min(fits, key=lambda f: f[0])
        if best is None or rss < best[0]:
            best = (rss, a, b, X, v, filters, vmax, i)
    assert best is not None
    rss, a, b, X, v, filters, vmax, i_peak = best
    r = target[:n_fit] - X @ b
    bread = np.linalg.inv(X.T @ X)
    h = X * r[:, None]
    lags = round(fs / fc)
    S = h.T @ h
    for lag in range(1, lags + 1):
        g = h[lag:].T @ h[:-lag]
        S += (1.0 - lag / (lags + 1.0)) * (g + g.T)
    cov = bread @ S @ bread
    # the sensors' noise through the regressors, column by column in adjoint order
    A = np.zeros((X.shape[1], n))
    A[:, :n_fit] = bread @ X.T
    slope = a * np.abs(v / vmax) ** (a - 1.0) / vmax
    slope[~np.isfinite(slope)] = 0.0
    g1, g2 = [], []
    for row in [*A, None]:
        if row is None:  # the peak velocity
            on_v = np.zeros(n)
            on_v[i_peak] = np.sign(v[i_peak])
            z_target = np.zeros(n)
        else:
            z_target = zero_phase([hp, band], row)
            z = zero_phase(filters, row)
            on_v = -b[0] * slope * z - b[1] * rev_integral(z)
        if len(filters) == 1:
            on_v = zero_phase([hp], on_v)
        on_d = rev_integral(on_v)
        on_d[:rest] -= np.sum(on_d) / rest
        g2.append(on_d + z_target)
        g1.append(-on_d)
    G1, G2 = np.array(g1), np.array(g2)
    full = np.std(fuselage[:rest]) ** 2 * G2 @ G2.T + np.std(gear[:rest]) ** 2 * G1 @ G1.T
    cov = cov + full[:-1, :-1]
    gain, p = -b[0] / vmax**a, -b[1]
    w2 = math.sqrt(p)
    factor = vmax ** (a - 1.0) / (a + 1.0)
    zeta = gain * factor / w2
    jz = np.array([-factor / (w2 * vmax**a), gain * factor / (2 * w2**3), zeta * (a - 1.0) / vmax])
    cz = np.zeros((3, 3))
    cz[:2, :2], cz[2, 2] = cov[:2, :2], full[-1, -1]
    cz[:2, 2] = cz[2, :2] = full[:2, -1]
    f2, f2_sigma = w2 / (2 * math.pi), math.sqrt(cov[1, 1]) / (2 * w2) / (2 * math.pi)
    return zeta, math.sqrt(jz @ cz @ jz), f2, f2_sigma, a


def bench_identify(repeat: int, log: Callable[[str], None]) -> dict[str, Any]:
    """Identification of one strut from one 15 s, 200 Hz landing, alpha fixed and searched, against the
    same algorithm written plainly (``baseline_identify``), in this process."""
    from gearmon.core import identify

    gear, fuselage = ident_records()
    rest = round(IDENT_PRE * IDENT_FS)

    def ours(alpha: float | None) -> Callable[[], Any]:
        return lambda: [
            identify.identify(gear, fuselage, IDENT_FS, IDENT_F2, alpha=alpha, rest_samples=rest) for _ in range(IDENT_INNER)
        ]

    def theirs(alpha: float | None) -> Callable[[], Any]:
        return lambda: [baseline_identify(gear, fuselage, IDENT_FS, IDENT_F2, alpha) for _ in range(IDENT_INNER)]

    t0 = time.perf_counter()
    identify.identify(gear, fuselage, IDENT_FS, IDENT_F2 * 1.0001, alpha=IDENT_ALPHA, rest_samples=rest)
    cold = time.perf_counter() - t0  # a new nominal frequency: the filters designed on the way
    out: dict[str, Any] = {}
    for name, alpha in (("fixed", IDENT_ALPHA), ("free", None)):
        seconds, times, results = time_median(ours(alpha), repeat)
        b_seconds, b_times, b_results = time_median(theirs(alpha), repeat)
        # the process's CPU time as well: on a shared machine the wall clock counts other processes' turns
        c0 = time.process_time()
        ours(alpha)()
        cpu = (time.process_time() - c0) / IDENT_INNER
        c0 = time.process_time()
        theirs(alpha)()
        b_cpu = (time.process_time() - c0) / IDENT_INNER
        ident, base = results[0], b_results[0]
        diffs = {
            "zeta2": abs(ident.zeta2 / base[0] - 1.0),
            "zeta2_sigma": abs(ident.zeta2_sigma / base[1] - 1.0),
            "frequency": abs(ident.frequency / base[2] - 1.0),
            "frequency_sigma": abs(ident.frequency_sigma / base[3] - 1.0),
        }
        log(
            f"  identify {name}: {seconds / IDENT_INNER * 1e3:.2f} ms, CPU {cpu * 1e3:.2f} ms "
            f"(baseline {b_seconds / IDENT_INNER * 1e3:.2f} ms, CPU {b_cpu * 1e3:.2f} ms); "
            f"zeta2 {ident.zeta2:.4f} +- {ident.zeta2_sigma:.4f} vs {base[0]:.4f} +- {base[1]:.4f}, "
            f"alpha {ident.alpha:.3f} vs {base[4]:.3f}; max rel diff {max(diffs.values()):.1e}"
        )
        out[name] = {
            "seconds": seconds / IDENT_INNER,
            "seconds_min": min(times) / IDENT_INNER,
            "baseline_seconds": b_seconds / IDENT_INNER,
            "baseline_seconds_min": min(b_times) / IDENT_INNER,
            "cpu_seconds": cpu,
            "baseline_cpu_seconds": b_cpu,
            "ratio": b_seconds / seconds,
            "rel_diffs": diffs,
            "agree": all(diffs[k] <= tol for k, tol in IDENT_AGREEMENT_TOL.items()),
        }
    fixed, free = out["fixed"], out["free"]
    return {
        "seconds": fixed["seconds"],
        "baseline_seconds": fixed["baseline_seconds"],
        "ratio": fixed["ratio"],
        **verdict(fixed["seconds"], fixed["ratio"], IDENT_TARGET_SECONDS, IDENT_TARGET_RATIO),
        "repeat": repeat,
        "calls_per_run": IDENT_INNER,
        "fixed_alpha": fixed,
        "searched_alpha": free,
        "cold_call_seconds": cold,
        "workload": f"gearmon.core.identify.identify of one strut, {IDENT_DURATION:g} s at {IDENT_FS:g} Hz "
        f"(alpha {IDENT_ALPHA:g} "
        f"fixed; also searched), 2 m/s power-law landing with {IDENT_NOISE:g} m/s^2 noise; seconds per call "
        "(median of the runs' means), filter designs cached per (rate, frequency) as a fleet repeats them",
        "baseline": "the same algorithm written plainly (baseline_identify): filters designed per call, sosfilt per column, "
        "scipy cumulative_simpson, lstsq per candidate and exponent, Newey-West lag by lag, noise propagation per column",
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


def print_table(results: dict[str, dict[str, Any]]) -> None:
    header = f"{'case':<16} {'seconds':>10} {'baseline_s':>11} {'ratio':>9} {'target':>18} {'result':>6}"
    print(header)
    print("-" * len(header))
    for name, r in results.items():
        target = f"<={r['target_seconds']:g} s, >={r['target_ratio']:g}x"
        result = "pass" if r["meets_target"] else "FAIL"
        print(f"{name:<16} {r['seconds']:>10.4f} {r['baseline_seconds']:>11.3f} {r['ratio']:>8.1f}x {target:>18} {result:>6}")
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
        "plainly (table1: per-case numpy frequency domain) or one solve_ivp over the stacked batch (power_law_batch), "
        "whole workload timed. max|dId|: largest index difference from gearmon (above tol is an error)."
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
    args = parser.parse_args(argv)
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
    log(
        f"table1: {args.repeat} repeat(s), naive lsim baseline on {args.table1_baseline_cases} case(s), "
        "strong numpy baseline on all"
    )
    table1 = bench_table1(args.repeat, args.table1_baseline_cases, log)
    log(
        f"power_law_batch: {args.repeat} repeat(s), naive solve_ivp baseline on {args.power_baseline_cases} case(s), "
        "strong stacked solve_ivp on all"
    )
    power = bench_power_law(args.repeat, args.power_baseline_cases, args.ivp_max_step, log)
    log(f"touchdown: {args.repeat} repeat(s)")
    touchdown = bench_touchdown(args.repeat, log)
    log(f"simulate_process: {args.repeat} cold and {args.repeat} warm run(s)")
    process = bench_simulate_process(args.repeat, log)
    log(f"analyze_process: {args.repeat} cold run(s) of gearmon analyze --aircraft pa28")
    analyze_process = bench_analyze_process(args.repeat, log)
    log(f"identify_strut: {args.repeat} repeat(s) of {IDENT_INNER} calls, alpha fixed and searched, plain baseline")
    ident = bench_identify(args.repeat, log)
    results = {
        "table1": table1,
        "power_law_batch": power,
        "touchdown": touchdown,
        "simulate_process": process,
        "analyze_process": analyze_process,
        "identify_strut": ident,
    }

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
