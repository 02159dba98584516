"""The ``power_law_batch`` case of scripts/bench.py: 100 power-law landings in one batched call against two baselines.

gearmon's batched ``strut.simulate`` of 100 power-law struts (alpha = 2) and the damping index of
each are timed interleaved with a naive baseline (per case, ``scipy.integrate.solve_ivp`` on
eq. (3) and a brick-wall index, on a few cases scaled to all) and a strong one (one ``solve_ivp``
over the 100 cases' stacked states); both baselines' indices must agree with gearmon's before their
times count.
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
from scipy.integrate import solve_ivp

from gearmon.core import dsp
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, simulate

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


# -- the workload and its naive baseline ----------------------------------------------------------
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


# -- strong baseline: one solve_ivp over the stacked batch ------------------------------------------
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


# -- the case -------------------------------------------------------------------------------------
def _power_law_agreement(
    picked: list[int], b_ids: list[float], ids: np.ndarray, s_ids: np.ndarray, s_nfev: int, log: Callable[[str], None]
) -> tuple[list[dict[str, Any]], float, float]:
    """Both baselines' indices against gearmon's: the naive one's checks, its and the strong one's max |Id diff|."""
    lambda2 = np.linspace(*POWER_LAMBDA2, POWER_N_CASES)
    checks: list[dict[str, Any]] = []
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
    return checks, max_diff, s_diff


def _power_law_summary(
    repeat: int,
    picked: list[int],
    max_step: float,
    timed: dict[str, dict[str, Any]],
    checks: list[dict[str, Any]],
    max_diff: float,
    s_diff: float,
    loads: tuple[list[float] | None, list[float] | None],
) -> dict[str, Any]:
    """The case's JSON: gearmon's times, the naive baseline's (scaled to the whole batch), the strong one's."""
    ours, naive, strong = timed["gearmon"], timed["naive"], timed["strong"]
    seconds, times = ours["seconds"], ours["times"]
    b_median, b_times = naive["seconds"], naive["times"]
    s_nfev = strong["result"][1]
    per_case = b_median / len(picked)
    baseline_seconds = per_case * POWER_N_CASES
    ratio = baseline_seconds / seconds
    s_ratio = strong["seconds"] / seconds
    load_before, load_after = loads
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
            **strong_summary(strong, ours, s_ratio, s_diff, ID_AGREEMENT_TOL),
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


def bench_power_law(repeat: int, baseline_cases: int, max_step: float, log: Callable[[str], None]) -> dict[str, Any]:
    """Time the batch by gearmon and both baselines interleaved, check their indices agree, give the case's JSON."""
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
    seconds, ids = ours["seconds"], ours["result"]
    b_median, b_ids = naive["seconds"], naive["result"]
    s_seconds, (s_ids, s_nfev) = strong["seconds"], strong["result"]
    per_case = b_median / len(picked)
    baseline_seconds = per_case * POWER_N_CASES
    ratio = baseline_seconds / seconds
    checks, max_diff, s_diff = _power_law_agreement(picked, b_ids, ids, s_ids, s_nfev, log)
    s_ratio = s_seconds / seconds
    log(
        f"  power_law: gearmon {seconds:.3f} s (CPU {ours['cpu_seconds']:.3f}), naive {baseline_seconds:.2f} s "
        f"({ratio:.1f}x), strong {s_seconds:.3f} s (CPU {strong['cpu_seconds']:.3f}; {s_ratio:.2f}x); "
        f"load average {load_before} -> {load_after}"
    )
    require_agreement("power_law_batch naive baseline (solve_ivp per case)", max_diff, ID_AGREEMENT_TOL)
    require_agreement("power_law_batch strong baseline (one stacked solve_ivp)", s_diff, ID_AGREEMENT_TOL)
    return _power_law_summary(repeat, picked, max_step, timed, checks, max_diff, s_diff, (load_before, load_after))
