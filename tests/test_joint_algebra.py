"""The joint path's faster algebra against the plain one (issue 24, acceptance 7).

:mod:`gearmon.core.identify_joint` solves its least squares from one factor shared by the nested
fits (the Gram matrix's Cholesky factor with one correction by the residual, or QR of row blocks)
and takes only the damper's and spring's rows of the HAC sandwich, in time
(:func:`gearmon.core.identify_covariance.long_run_covariance`); the rigid path's forces are solved
per component (:func:`gearmon.core.rigid_body.strut_forces_tricycle`). Truths: ``numpy.linalg.lstsq``
on the design built column by column, the frequency-domain sandwich ``_hac_covariance`` and the
general rows and solve, as the code did before.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gearmon.core import identify_joint as IJ
from gearmon.core.identify import stroke_signals, with_target
from gearmon.core.identify_covariance import HAC_PERIODS, _hac_covariance, long_run_covariance
from gearmon.core.identify_signals import StrokeSignals
from gearmon.core.rigid_body import force_rows, strut_forces, strut_forces_tricycle, up_direction
from gearmon.sim.airframe import load_airframe
from gearmon.sim.landing import simulate_landing


def test_long_run_covariance_is_the_sandwichs_middle() -> None:
    """The time-domain Bartlett sum equals the FFT form's ``S`` (and so its sandwich) to rounding."""
    rng = np.random.default_rng(7)
    for n, p, lags in ((2000, 9, 120), (60, 4, 500), (5, 2, 1)):
        X = rng.standard_normal((n, p))
        r = np.convolve(rng.standard_normal(n), np.ones(3), mode="same")  # coloured residuals
        bread = np.linalg.inv(X.T @ X)
        full = _hac_covariance(X, r, lags)
        mine = bread @ long_run_covariance(X * r[:, None], lags) @ bread
        assert np.max(np.abs(mine - full)) <= 1e-12 * np.max(np.abs(full))


@pytest.fixture(scope="module")
def signals() -> tuple[StrokeSignals, float, float]:
    """A pa28 main's records as the joint path reads them (linear spring law, its own record as the target)."""
    frame = load_airframe("pa28")
    s = simulate_landing(frame, sink_rate=2.0, noise=frame.noise_rms, seed=3).struts[1]
    car = frame.quarter_car(s.definition)
    fc = float(car.fc)
    base = stroke_signals(s.gear, s.fuselage, s.fs, fc, round(0.5 * s.fs), highpass=False)
    sig = with_target(base, s.fuselage, None, lambda x: np.asarray(x, dtype=float), fc)
    # a target the force law explains, with noise: damper and spring of a physical strut
    alpha, v = float(car.alpha), sig.velocity_raw * (np.asarray(sig.in_contact) > 0)
    noise = np.random.default_rng(4).normal(0.0, 0.3, v.size)
    target = -13.0 * np.sign(v) * np.abs(v) ** alpha - 70.0 * np.asarray(sig.spring_column) + noise
    return dataclasses.replace(sig, fuselage=target), fc, alpha


def _plain(sig: StrokeSignals, fc: float, alpha: float, hanging: bool) -> tuple[float, float, float, float, float]:
    """The fit as it was written before: the design column by column, ``lstsq``, the FFT sandwich;
    (a2/M, its variance, k2/M, its variance, fit quality)."""
    assert sig.in_contact is not None and sig.spring_column is not None
    working = sig.in_contact > 0
    vmax = float(np.max(np.abs(sig.velocity_raw[working])))
    used = working | IJ._hanging(sig.in_contact, working, sig.fs) if hanging else working
    t = np.flatnonzero(used) / sig.fs
    t = t / t[-1]
    extra = sig.nuisance[:, used]
    extra = extra[np.std(extra, axis=1) > 0]
    u = np.where(working, sig.velocity_raw, 0.0)[used] / vmax
    X = np.column_stack([np.sign(u) * np.abs(u) ** alpha, -sig.spring_column[used], np.ones(t.size), t, t * t, extra.T])
    y = sig.fuselage[used]
    b = np.linalg.lstsq(X, y, rcond=None)[0]
    r = y - X @ b
    cov = _hac_covariance(X, r, round(HAC_PERIODS * sig.fs / fc))
    quality = 1.0 - float(r @ r) / float(np.sum((y - y.mean()) ** 2))
    return -b[0] / vmax**alpha, cov[0, 0] / vmax ** (2 * alpha), b[1], cov[1, 1], quality


def test_nested_fits_equal_the_plain_fits(signals: tuple[StrokeSignals, float, float]) -> None:
    """Five nested variants (the joint path's shape: two sample sets, rows added in turn) read as the
    plain least squares each, coefficients and variances within 1e-9 (relative); the mass part's
    damper coefficient as ``damper_gain``'s."""
    sig, fc, alpha = signals
    n = sig.fuselage.size
    rng = np.random.default_rng(9)  # smooth nuisance rows, not collinear with the drift's polynomial
    rows = np.vstack([np.convolve(rng.standard_normal(n), np.ones(9) / 9, mode="same") for _ in range(6)])
    specs = (((0, 1, 2, 3, 4), True), ((0, 1, 2, 3, 4, 5), True), ((0, 1, 2, 3, 4), False), ((0, 2, 4), False), ((), False))
    part = 0.6 * sig.fuselage + 0.1 * rows[0]
    fits, gain = IJ.fit_working_nested(sig, rows, specs, fc, alpha, part)
    for (r, hanging), fit in zip(specs, fits, strict=True):
        variant = dataclasses.replace(sig, nuisance=np.vstack([rows[list(r)], sig.nuisance]))
        want = _plain(variant, fc, alpha, hanging)
        for got in (fit, IJ.fit_working(variant, fc, alpha, hanging=hanging)):
            assert got.identified, got.reason
            read = (got.damping_per_mass, got.damping_per_mass_sigma**2, got.omega2_squared, got.omega2_squared_sigma**2)
            assert (*read, got.fit_quality) == pytest.approx(want, rel=1e-9)
    first = dataclasses.replace(sig, nuisance=np.vstack([rows[list(specs[0][0])], sig.nuisance]))
    assert math.isfinite(gain)
    assert gain == pytest.approx(IJ.damper_gain(first, fc, alpha, part, hanging=True), rel=1e-9)


def test_collinear_columns_are_refused_as_lstsq_reads_them(signals: tuple[StrokeSignals, float, float]) -> None:
    """A nuisance row that repeats a column (here ``t``) leaves the design rank-deficient: refused, as
    ``lstsq``'s rank says; QR takes over from the Gram matrix's factor there."""
    sig, fc, alpha = signals
    working = np.asarray(sig.in_contact) > 0
    used = np.flatnonzero(working)
    t = np.zeros(sig.fuselage.size)
    t[used] = used / sig.fs / (used[-1] / sig.fs)
    fit = IJ.fit_working(dataclasses.replace(sig, nuisance=np.vstack([t, sig.nuisance])), fc, alpha)
    assert not fit.identified and "collinear" in str(fit.reason)


def test_varying_rows_as_numpy_std_reads_them() -> None:
    """``_varying`` keeps exactly the rows ``np.std(..) > 0`` keeps, constant non-zero rows with a
    spread of rounding among them."""
    rows = [
        np.zeros(40),
        np.full(40, 0.1),
        np.full(3, 0.1),
        np.full(33, 1 / 3),
        np.r_[np.zeros(9), 1e-300],
        np.r_[5.0, np.full(9, 4.0)],
    ]
    for row in rows:
        assert bool(IJ._varying(row[None, :])[0]) == bool(np.std(row) > 0), row[:3]


def test_tricycle_forces_are_the_general_solutions_bit_for_bit() -> None:
    """Three struts' forces and their heave part per component equal the general rows and solve exactly."""
    rng = np.random.default_rng(11)
    N = 500
    pitch, roll = rng.normal(0.0, 0.1, N), rng.normal(0.0, 0.05, N)
    positions = np.array([[1.5, 0.0, 1.0], [-0.3, -1.6, 1.1], [-0.3, 1.6, 1.1]])
    loads = rng.normal(0.0, 1e4, (N, 3))
    forces, part = strut_forces_tricycle(loads, positions, up_direction(pitch, roll))
    rows = force_rows(positions, pitch, roll)
    assert np.array_equal(forces, strut_forces(loads, rows))
    assert np.array_equal(part, strut_forces(loads * np.array([1.0, 0.0, 0.0]), rows))


def test_searched_exponent_as_lstsq_finds_it(signals: tuple[StrokeSignals, float, float]) -> None:
    """The exponent search (``alpha`` None) over lstsq's residuals and its parabola, within 1e-9."""
    sig, fc, _ = signals
    assert sig.in_contact is not None and sig.spring_column is not None
    working = sig.in_contact > 0
    vmax = float(np.max(np.abs(sig.velocity_raw[working])))
    t = np.flatnonzero(working) / sig.fs
    t = t / t[-1]
    u = sig.velocity_raw[working] / vmax
    others = [-sig.spring_column[working], np.ones(t.size), t, t * t]
    alphas = np.round(np.arange(IJ.ALPHA_RANGE[0], IJ.ALPHA_RANGE[1] + 1e-9, IJ.ALPHA_STEP), 6)
    rss = []
    for a in alphas:
        X = np.column_stack([np.sign(u) * np.abs(u) ** a, *others])
        rss.append(float(np.sum((sig.fuselage[working] - X @ np.linalg.lstsq(X, sig.fuselage[working], rcond=None)[0]) ** 2)))
    i = int(np.argmin(rss))
    assert 0 < i < alphas.size - 1
    want = alphas[i] + 0.5 * IJ.ALPHA_STEP * (rss[i - 1] - rss[i + 1]) / (rss[i - 1] - 2 * rss[i] + rss[i + 1])
    fit = IJ.fit_working(sig, fc, None)
    assert fit.identified and not fit.alpha_fixed
    assert fit.alpha == pytest.approx(want, rel=1e-9)
