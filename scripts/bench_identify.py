"""The ``identify_strut`` case of scripts/bench.py: one strut's identification against the algorithm written plainly.

``gearmon.core.identify.identify`` of one strut from one noisy 15 s, 200 Hz power-law landing,
the exponent fixed and searched, timed against ``baseline_identify``: the same algorithm written
plainly (filters designed per call, ``sosfilt`` per column, ``lstsq`` per candidate and exponent,
the Newey-West sum lag by lag, the noise propagated column by column); their zeta2, frequency and
standard errors must agree for the comparison to be like for like.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from bench_common import FS, time_median, verdict
from scipy import signal
from scipy.integrate import cumulative_simpson

from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, simulate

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


# -- the baseline: gearmon's algorithm written plainly ----------------------------------------------
def _zero_phase(filters: list[np.ndarray], x: np.ndarray) -> np.ndarray:
    """Each second-order-sections filter in turn, forward and backward (``sosfilt`` twice)."""
    for sos in filters:
        x = signal.sosfilt(sos, signal.sosfilt(sos, x)[::-1])[::-1]
    return x


def _rev_integral(a: np.ndarray, dt: float) -> np.ndarray:
    """The integral from each sample to the record's end (rectangle rule). [unit of a x s]"""
    return dt * np.cumsum(a[::-1])[::-1]


def _fit_length(target: np.ndarray, fs: float, fc: float) -> int:
    """Samples fitted: up to the window's end, where the smoothed power falls below 30x its 5th percentile
    and 1 % of its peak (the whole record when it is short or never loud). [-]"""
    n = target.size
    width = round(2.0 * fs / fc)
    power = np.convolve(target**2, np.ones(width) / width, mode="same")
    loud = np.flatnonzero(power > max(30.0 * np.percentile(power, 5.0), 0.01 * power.max()))
    return n if n < 4 * width or loud.size == 0 else min(n, loud[-1] + width)


def _fit_candidate(
    v: np.ndarray,
    v_hp: np.ndarray,
    filters: list[np.ndarray],
    target: np.ndarray,
    nuisance: list[np.ndarray],
    n_fit: int,
    alphas: list[float],
    searched: bool,
    fs: float,
    fc: float,
) -> tuple[Any, ...]:
    """The least-squares fit of one stroke-velocity candidate over the exponents ``alphas``, refined
    by a parabola through the best three when ``searched``: ``(rss, alpha, b, X, v, filters, vmax, i_peak)``."""
    dt = 1.0 / fs
    k = int(np.argmax(np.abs(v_hp)))
    reach = round(0.25 * fs / fc)
    i = max(0, k - reach) + int(np.argmax(np.abs(v[max(0, k - reach) : k + reach + 1])))
    y0, y1, y2 = np.abs(v[i - 1 : i + 2])
    shift = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    vmax = y1 - 0.25 * (y0 - y2) * shift
    spring = _zero_phase(filters, cumulative_simpson(v, dx=dt, initial=0.0))

    def fit(a: float) -> tuple[float, float, np.ndarray, np.ndarray]:
        phi = _zero_phase(filters, np.sign(v) * np.abs(v / vmax) ** a)
        X = np.column_stack([phi, spring, *nuisance])[:n_fit]
        b = np.linalg.lstsq(X, target[:n_fit], rcond=None)[0]
        return float(np.sum((target[:n_fit] - X @ b) ** 2)), a, b, X

    fits = [fit(a) for a in alphas]
    if searched:
        j = min(range(len(fits)), key=lambda m: fits[m][0])
        a = fits[j][1]
        if 0 < j < len(fits) - 1:
            r0, r1, r2 = fits[j - 1][0], fits[j][0], fits[j + 1][0]
            a = a + 0.05 * (r0 - r2) / (r0 - 2 * r1 + r2)
        fits = [fit(a)]
    rss, a, b, X = min(fits, key=lambda f: f[0])
    return rss, a, b, X, v, filters, vmax, i


def _newey_west(X: np.ndarray, r: np.ndarray, bread: np.ndarray, fs: float, fc: float) -> np.ndarray:
    """The coefficients' Newey-West covariance, the sum taken lag by lag up to one period."""
    h = X * r[:, None]
    lags = round(fs / fc)
    S = h.T @ h
    for lag in range(1, lags + 1):
        g = h[lag:].T @ h[:-lag]
        S += (1.0 - lag / (lags + 1.0)) * (g + g.T)
    return bread @ S @ bread


def _noise_gains(
    A: np.ndarray,
    b: np.ndarray,
    a: float,
    v: np.ndarray,
    vmax: float,
    i_peak: int,
    filters: list[np.ndarray],
    hp: np.ndarray,
    band: np.ndarray,
    rest: int,
    dt: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The gains from the gear and fuselage samples to each coefficient (rows of ``A``) and to the peak
    velocity (last row), column by column in adjoint order: ``(G1, G2)``; ``hp`` and ``band`` are the
    high-pass and band-pass filters, ``filters`` those of the chosen velocity candidate."""
    n = v.size
    slope = a * np.abs(v / vmax) ** (a - 1.0) / vmax
    slope[~np.isfinite(slope)] = 0.0
    g1, g2 = [], []
    for row in [*A, None]:
        if row is None:  # the peak velocity
            on_v = np.zeros(n)
            on_v[i_peak] = np.sign(v[i_peak])
            z_target = np.zeros(n)
        else:
            z_target = _zero_phase([hp, band], row)
            z = _zero_phase(filters, row)
            on_v = -b[0] * slope * z - b[1] * _rev_integral(z, dt)
        if len(filters) == 1:
            on_v = _zero_phase([hp], on_v)
        on_d = _rev_integral(on_v, dt)
        on_d[:rest] -= np.sum(on_d) / rest
        g2.append(on_d + z_target)
        g1.append(-on_d)
    return np.array(g1), np.array(g2)


def baseline_identify(gear: np.ndarray, fuselage: np.ndarray, fs: float, fc: float, alpha: float | None) -> tuple[float, ...]:
    """The same algorithm as ``gearmon.core.identify.identify`` written plainly: filters designed per call,
    ``scipy.signal.sosfilt`` forward and backward per column, ``scipy.integrate.cumulative_simpson``,
    ``numpy.linalg.lstsq`` per candidate and exponent, the Newey-West sum lag by lag and the noise
    propagation column by column. Returns ``(zeta2, zeta2_sigma, frequency, frequency_sigma, alpha)``."""
    n, dt = gear.size, 1.0 / fs
    rest = round(IDENT_PRE * fs)
    hp = signal.butter(2, 0.1 * fc, btype="highpass", fs=fs, output="sos")
    band = signal.butter(2, [0.3 * fc, 3.0 * fc], btype="bandpass", fs=fs, output="sos")
    d = fuselage - gear
    v_raw = cumulative_simpson(d - np.mean(d[:rest]), dx=dt, initial=0.0)
    v_hp = _zero_phase([hp], v_raw)
    t = np.arange(n) / (n - 1)
    target = _zero_phase([hp, band], fuselage - np.mean(fuselage[:rest]))
    nuisance = [_zero_phase([hp, band], c) for c in (np.ones(n), t, t * t)]
    n_fit = _fit_length(target, fs, fc)
    alphas = [alpha] if alpha is not None else [round(0.3 + 0.1 * i, 6) for i in range(28)]
    best = None
    for v, filters in ((v_raw, [hp, band]), (v_hp, [band])):
        fitted = _fit_candidate(v, v_hp, filters, target, nuisance, n_fit, alphas, alpha is None, fs, fc)
        if best is None or fitted[0] < best[0]:
            best = fitted
    assert best is not None
    _rss, a, b, X, v, filters, vmax, i_peak = best
    r = target[:n_fit] - X @ b
    bread = np.linalg.inv(X.T @ X)
    cov = _newey_west(X, r, bread, fs, fc)
    # the sensors' noise through the regressors, column by column in adjoint order
    A = np.zeros((X.shape[1], n))
    A[:, :n_fit] = bread @ X.T
    G1, G2 = _noise_gains(A, b, a, v, vmax, i_peak, filters, hp, band, rest, dt)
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


# -- the case -------------------------------------------------------------------------------------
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
        "cpu_seconds": fixed["cpu_seconds"],
        "baseline_cpu_seconds": fixed["baseline_cpu_seconds"],
        "cpu_ratio": fixed["baseline_cpu_seconds"] / fixed["cpu_seconds"],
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
