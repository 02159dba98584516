"""The ``strut_landing`` case of scripts/bench.py: the 737's three struts through one landing.

gearmon's ``strut.simulate`` (the adaptive Dormand-Prince path) is timed interleaved with the
fixed-step RK4 plan it replaced as the default (``method="rk4"``, also the reference of its
results) and with the strong plain baseline the issue measured: one ``scipy.integrate.solve_ivp``
(RK45, rtol 1e-7, atol 1e-10, at least gearmon's accuracy here; also at the issue's rtol 1e-6, atol
1e-9, ``loose_*``), ``t_eval`` on the sample grid, over the three struts' stacked states,
with eq. (3) written out in numpy here (linear and gas springs, linear and quadratic dampers), the
input linear between samples. Every output of both must lie within ``PEAK_AGREEMENT`` of its peak
of the RK4 plan's before the times count.

Workload: aircraft/737 at 52 t (nose: linear strut; mains: polytropic gas spring, orifice damper,
alpha = 2), Gaussian shocks of 0.25 / 2 / 2 m/s (sigma 0.03 / 0.021 / 0.022 s, the JSBSim touchdown's
widths), 15 s at 1 kHz: the record ``gearmon simulate --sink-rate 2`` integrates.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from bench_common import load_average, time_interleaved
from scipy.integrate import solve_ivp

from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, gas_spring, simulate

FS = 1000.0
DURATION = 15.0
#: The issue's limit: every output within this fraction of its peak of the reference's. [-]
PEAK_AGREEMENT = 1e-4
STRUT_INNER = 1


def landing_737() -> tuple[QuarterCar, np.ndarray]:
    """The three struts of aircraft/737 and their shocks, 15 s at 1 kHz (values of its gearmon.toml)."""
    gas = gas_spring(precharge=6.09e6, area=0.0236, volume=0.01293, exponent=1.3, load=24871.6 * 9.80665)
    rows = ((150.0, 806.77, 1.2e6, 1.41e5, 1.49e4, 1.0, math.inf, math.nan),) + 2 * (
        (650.0, 24871.6, 3.4e6, gas.stiffness, 3.7e5, 2.0, gas.gas_length, gas.exponent),
    )
    cars = [
        QuarterCar(m=m, M=big, k1=k1, c1=2 * 0.05 * math.sqrt(k1 * m), k2=k2, a2=a2, alpha=al, gas_length=ls, gas_exponent=n)
        for m, big, k1, k2, a2, al, ls, n in rows
    ]
    pulse = GaussianPulse(V0=np.array([[0.25], [2.0], [2.0]]), sigma=np.array([[0.03], [0.021], [0.022]]), tc=0.1)
    return QuarterCar.stack(cars), pulse.sample(FS, DURATION).reshape(len(cars), -1)


def stacked_solve_ivp(car: QuarterCar, u: np.ndarray, rtol: float = 1e-7, atol: float = 1e-10) -> dict[str, np.ndarray]:
    """Eq. (3) for every strut at once by one solve_ivp (RK45); the outputs gearmon returns."""
    f = {k: np.asarray(getattr(car, k), dtype=float) for k in ("m", "M", "k1", "c1", "k2", "a2", "alpha", "gas_length")}
    n_gas = np.where(np.isfinite(f["gas_length"]), np.asarray(car.gas_exponent, dtype=float), 1.0)
    mu, w1s, w2s, c1m, gain = f["M"] / f["m"], f["k1"] / f["m"], f["k2"] / f["M"], f["c1"] / f["m"], f["a2"] / f["M"]
    gas = np.isfinite(f["gas_length"])
    ls = np.where(gas, f["gas_length"], 1.0)
    nb, n = u.shape

    def spring(y2: np.ndarray) -> np.ndarray:  # -F(y2)/M: w2^2 y2, or the gas spring's (F_s/M) [1 - (L/(L + y2))^n]
        gap = np.maximum(ls + y2, 1e-12)
        return np.where(gas, w2s * ls / n_gas * (1.0 - (ls / gap) ** n_gas), w2s * y2)

    def damper(v: np.ndarray) -> np.ndarray:
        return np.where(f["alpha"] == 2.0, gain * v * np.abs(v), gain * v)

    def rhs(t: float, z: np.ndarray) -> np.ndarray:
        y1, v1, y2, v2 = z.reshape(4, nb)
        x = t * FS
        k = min(int(x), n - 2)
        uu = u[:, k] + (x - k) * (u[:, k + 1] - u[:, k])
        f1 = c1m * v1 + w1s * y1
        s2 = damper(v2) + spring(y2)
        return np.concatenate([v1, mu * s2 - f1 - uu, v2, f1 - (1.0 + mu) * s2])

    t = np.arange(n) / FS
    sol = solve_ivp(rhs, (0.0, t[-1]), np.zeros(4 * nb), method="RK45", rtol=rtol, atol=atol, t_eval=t)
    y1, v1, y2, v2 = sol.y.reshape(4, nb, n).transpose(0, 2, 1)  # (component, sample, strut): the laws broadcast
    x2dd = -(damper(v2) + spring(y2))
    x1dd = -w1s * y1 - c1m * v1 - mu * x2dd
    return {"x1dd": x1dd.T, "x2dd": x2dd.T, "stroke": -y2.T, "stroke_rate": -v2.T}


def _peak_error(got: Any, ref: Any) -> float:
    """The largest difference over its own peak, of every output and strut. [-]"""
    worst = 0.0
    for name in ("x1dd", "x2dd", "stroke", "stroke_rate"):
        a = got[name] if isinstance(got, dict) else getattr(got, name)
        b = getattr(ref, name)
        worst = max(worst, float(np.max(np.max(np.abs(a - b), axis=-1) / np.max(np.abs(b), axis=-1))))
    return worst


def bench_strut(repeat: int, log: Callable[[str], None]) -> dict[str, Any]:
    """Time the three ways interleaved, check both against the RK4 plan, give the case's JSON."""
    car, u = landing_737()
    load_before = load_average()
    timed = time_interleaved(
        {
            "gearmon": (lambda: simulate(car, u, FS), STRUT_INNER),
            "rk4": (lambda: simulate(car, u, FS, method="rk4"), STRUT_INNER),
            "strong": (lambda: stacked_solve_ivp(car, u), STRUT_INNER),
            "strong_loose": (lambda: stacked_solve_ivp(car, u, 1e-6, 1e-9), STRUT_INNER),
        },
        repeat,
    )
    load_after = load_average()
    ours, rk4, strong, loose = timed["gearmon"], timed["rk4"], timed["strong"], timed["strong_loose"]
    err, s_err = _peak_error(ours["result"], rk4["result"]), _peak_error(strong["result"], rk4["result"])
    l_err = _peak_error(loose["result"], rk4["result"])
    log(
        f"  strut_landing: gearmon {ours['seconds']:.3f} s (CPU {ours['cpu_seconds']:.3f}), RK4 plan {rk4['seconds']:.3f} s "
        f"(CPU {rk4['cpu_seconds']:.3f}), stacked solve_ivp {strong['seconds']:.3f} s (CPU {strong['cpu_seconds']:.3f}), "
        f"at rtol 1e-6 {loose['seconds']:.3f} s (CPU {loose['cpu_seconds']:.3f}); peak errors against the RK4 plan "
        f"{err:.1e} / {s_err:.1e} / {l_err:.1e}; load {load_before} -> {load_after}"
    )
    for what, e in (("gearmon's adaptive path", err), ("the stacked solve_ivp", s_err), ("solve_ivp at rtol 1e-6", l_err)):
        if not e <= PEAK_AGREEMENT:
            raise RuntimeError(f"strut_landing: {what} is {e:.2e} of the peaks from the RK4 plan (limit {PEAK_AGREEMENT:g})")
    return {
        "seconds": ours["seconds"],
        "cpu_seconds": ours["cpu_seconds"],
        "seconds_all": ours["times"],
        "cpu_seconds_all": ours["cpu_times"],
        "baseline_seconds": strong["seconds"],
        "baseline_cpu_seconds": strong["cpu_seconds"],
        "ratio": strong["seconds"] / ours["seconds"],
        "cpu_ratio": strong["cpu_seconds"] / ours["cpu_seconds"],
        "rk4_seconds": rk4["seconds"],
        "rk4_cpu_seconds": rk4["cpu_seconds"],
        "rk4_cpu_ratio": rk4["cpu_seconds"] / ours["cpu_seconds"],
        "peak_error": err,
        "baseline_peak_error": s_err,
        "loose_seconds": loose["seconds"],
        "loose_cpu_seconds": loose["cpu_seconds"],
        "loose_cpu_ratio": loose["cpu_seconds"] / ours["cpu_seconds"],
        "loose_peak_error": l_err,
        "peak_tolerance": PEAK_AGREEMENT,
        "target_seconds": math.inf,
        "target_ratio": 1.0,
        "meets_seconds": True,
        "meets_ratio": bool(strong["cpu_seconds"] >= ours["cpu_seconds"]),
        "meets_target": bool(strong["cpu_seconds"] >= ours["cpu_seconds"]),
        "repeat": repeat,
        "workload": "strut.simulate of aircraft/737's three struts (gas-spring mains, alpha = 2), 2 m/s, 15 s at 1 kHz",
        "baseline": "strong: one scipy solve_ivp (RK45, rtol 1e-7, atol 1e-10: at least gearmon's accuracy) over the "
        "stacked struts, eq. (3) in numpy; loose_*: the same at the issue's rtol 1e-6, atol 1e-9; rk4_*: the fixed-step "
        "RK4 plan (the previous default); all within 1e-4 of the peaks of the RK4 plan",
        "load_average_before": load_before,
        "load_average_after": load_after,
    }
