"""Calibration curves ``Id -> damping`` for one strut (sections 4 and 5 of the paper).

A calibration computes the damping efficiency index (eq. 16) over a grid of the strut's damping
(``zeta2`` for a linear damper, ``lambda2`` of eq. (20) for a power-law damper) and over the nuisance
parameters the method should be blind to: tire damping ``zeta1``, tire stiffness (+-10 %) and shock
width. Inverting the mean curve gives the estimate; inverting each nuisance curve gives the spread
reported as the estimate's uncertainty.

Two paths compute the index:

* linear dampers: :func:`linear_damping_index`, exact in the frequency domain. The response is
  linear in the input, so the brick-wall band-limited correlation of eq. (16) only needs the
  transfer functions of :func:`gearmon.core.strut.frequency_response` times the input's DFT at the few
  bins inside the band (Parseval);
* any damper: :func:`gearmon.core.strut.simulate` in the time domain, then :func:`gearmon.core.dsp.damping_index`.

References
----------
T. Sireteanu, A.-M. Mitu, G. Ghita, *Condition monitoring of vehicle dampers using shock
excitation*, eq. (16), (19)-(21), Table 1, Figs. 10-12.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearmon.core import damping, dsp
from gearmon.core.arrays import FloatArray
from gearmon.core.errors import CalibrationRangeError, ParameterError, SignalError
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, frequency_response, simulate

if TYPE_CHECKING:  # scipy.interpolate is imported where it is used (gearmon.core's notes)
    from scipy.interpolate import PchipInterpolator


class Shock(Protocol):
    """Anything that gives shock acceleration samples on a uniform grid. [m/s^2]"""

    def sample(self, fs: float, duration: float) -> FloatArray: ...


#: Nuisance grids of the paper (eq. 18) and of the tire-stiffness spread (section 4).
DEFAULT_ZETA1 = (0.0, 0.05, 0.1)
DEFAULT_TIRE_STIFFNESS_FACTORS = (0.9, 1.0, 1.1)
#: Default damping grids of the linear and power-law calibrations. [-]
DEFAULT_ZETA2_GRID = tuple(round(0.05 + 0.01 * i, 2) for i in range(116))
DEFAULT_LAMBDA2_GRID = tuple(round(0.1 + 0.05 * i, 2) for i in range(19))
DEFAULT_SHOCKS: tuple[GaussianPulse, ...] = (GaussianPulse(1.0, 0.01, 0.05), GaussianPulse(1.0, 0.02, 0.05))


def linear_damping_index(
    car: QuarterCar, x0dd: ArrayLike, fs: float, *, half_width: float = dsp.DEFAULT_HALF_WIDTH
) -> FloatArray:
    """Exact brick-wall damping index of eq. (16) for linear struts, in the frequency domain. [-]

    Equals ``dsp.damping_index(simulate(car, x0dd, fs).x1dd, ..., filter="brickwall")`` up to the
    part of the response that has not died out by the end of the record.

    Parameters
    ----------
    car : QuarterCar
        Linear strut(s), batch shape ``S``; each case uses its own ``f_c = omega2 / 2 pi``.
    x0dd : array, shape ``(..., N)``
        Shock acceleration samples from ``t = 0`` (leading dimensions broadcast with ``S``). [m/s^2]
    fs : float
        Sampling rate. [Hz]
    half_width : float
        Band half-width relative to ``f_c``. [-]

    Returns
    -------
    numpy.ndarray
        Index of shape ``broadcast(S, x0dd.shape[:-1])``. [-]
    """
    car.require_linear("linear_damping_index")
    u = np.asarray(x0dd, dtype=float)
    n = u.shape[-1]
    batch = np.broadcast_shapes(car.shape, u.shape[:-1])
    fc = np.broadcast_to(car.fc, batch)
    if not np.all(np.isfinite(u)):
        raise SignalError("the shock input holds NaN or infinite values")
    centres, which = np.unique(fc, return_inverse=True)
    for value in centres:
        dsp.check_sampling(fs, n, float(value), half_width, "shock input")
    freqs = np.fft.rfftfreq(n, 1.0 / fs)
    masks = np.stack([dsp.band_mask(n, fs, float(v), half_width) for v in centres])  # one per distinct f_c
    union = np.any(masks, axis=0)
    weight = masks[:, union].astype(float)[which.reshape(batch)]
    X0 = np.fft.rfft(u, axis=-1)[..., union]
    h1, h2 = frequency_response(car, freqs[union])
    return dsp.damping_index_from_spectra(weight * h1 * X0, weight * h2 * X0)


def _monotone_branch(curve: FloatArray) -> tuple[int, int]:
    """``[start, stop)`` of the increasing part that starts at the curve's minimum."""
    start = int(np.argmin(curve))
    steps = np.diff(curve[start:])
    bad = np.flatnonzero(steps <= 0)
    stop = start + (int(bad[0]) + 1 if bad.size else steps.size + 1)
    return start, stop


#: Variances of ``t`` and ``t^2`` for ``t`` uniform on [-1, 1]: 1/3 and 1/5 - 1/9 = 4/45. [-]
_UNIFORM_T_VAR, _UNIFORM_T2_VAR = 1.0 / 3.0, 4.0 / 45.0


def nuisance_spread(per_case: FloatArray, cases: dict[str, FloatArray], value: FloatArray | None = None) -> FloatArray:
    """RMS error of a reading over a nuisance spread uniformly across the calibrated ranges. [-]

    The nuisance cases are a full factorial grid whose levels span each nuisance's range to its ends
    (tire damping 0, 0.05, 0.1; tire stiffness 0.9, 1, 1.1; the shock widths). The plain standard
    deviation over the grid is that of a nuisance sitting on the grid, two thirds of it at the ends of
    each range: for a reading linear in a nuisance it is ``sqrt(2)`` (three levels) or ``sqrt(3)``
    (two levels) times the standard deviation over the range, and an interval built on it is that
    much too wide. Here each nuisance's main effect (the per-case readings averaged over the other
    nuisances, per level) is fitted by a polynomial of degree up to 2, ``c0 + c1 t + c2 t^2``, in the
    level's place ``t`` in [-1, 1] of its range (the shock cases in the order given, evenly spread),
    and taken for ``t`` uniform: variance ``c1^2 / 3 + c2^2 4 / 45``, mean ``c0 + c2 / 3``. What the
    main effects leave (interactions) adds its variance over the grid. With ``value`` (the reading off
    the mean curve), its offset from the readings' mean over the uniform nuisance adds in quadrature:
    a curved effect makes the grid's mean curve read off-centre.

    Parameters
    ----------
    per_case : numpy.ndarray, shape ``(K, ...)``
        The reading off each of the ``K`` nuisance curves. [-]
    cases : dict of str to numpy.ndarray, each of shape ``(K,)``
        The nuisance values of the cases (:attr:`Calibration.cases`); empty: the grid's standard
        deviation.
    value : numpy.ndarray, optional
        The reading whose error this is (default: the readings' mean over the uniform nuisance). [-]

    Returns
    -------
    numpy.ndarray
        Shape ``per_case.shape[1:]``. [-]
    """
    values = np.asarray(per_case, dtype=float)
    grand = values.mean(axis=0)
    residual = values - grand
    variance = np.zeros(grand.shape)
    mean = grand.copy()
    for level_values in cases.values():
        v = np.asarray(level_values, dtype=float)
        levels = np.unique(v)
        if levels.size < 2:
            continue
        t = 2.0 * (levels - levels[0]) / (levels[-1] - levels[0]) - 1.0
        effect = np.stack([residual[v == lv].mean(axis=0) for lv in levels])  # (L, ...)
        degree = min(levels.size - 1, 2)
        coef = np.polynomial.polynomial.polyfit(t, effect.reshape(levels.size, -1), degree).reshape(degree + 1, *grand.shape)
        variance = variance + coef[1] ** 2 * _UNIFORM_T_VAR
        mean = mean + coef[0]
        if degree == 2:
            variance = variance + coef[2] ** 2 * _UNIFORM_T2_VAR
            mean = mean + coef[2] / 3.0
        residual = residual - effect[np.searchsorted(levels, v)]
    variance = variance + np.mean(residual**2, axis=0)
    if value is not None:
        variance = variance + (np.asarray(value, dtype=float) - mean) ** 2
    return np.asarray(np.sqrt(variance))


@dataclass(frozen=True)
class DampingEstimate:
    """A damping value read off a calibration curve.

    Attributes
    ----------
    value : numpy.ndarray
        Estimate from the mean curve (``zeta2`` or ``lambda2``). [-]
    sigma : numpy.ndarray
        RMS error from the nuisance: of the estimate over a nuisance spread uniformly across the
        calibrated ranges (:func:`nuisance_spread`). [-]
    in_range : numpy.ndarray of bool
        False where the index lies outside the calibrated, monotone range (value clipped to it).
    """

    value: FloatArray
    sigma: FloatArray
    in_range: NDArray[np.bool_]

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python view."""
        return {k: np.asarray(v).tolist() for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class Calibration:
    """Damping efficiency index over a damping grid and a set of nuisance cases.

    Attributes
    ----------
    parameter : str
        ``"zeta2"`` (linear damper, eq. 15) or ``"lambda2"`` (power law, eq. 20).
    grid : numpy.ndarray, shape ``(G,)``
        Damping values. [-]
    index : numpy.ndarray, shape ``(K, G)``
        ``Id`` for each nuisance case and damping value. [-]
    cases : dict of str to numpy.ndarray
        Nuisance values of the ``K`` cases (``zeta1`` [-], ``omega1`` [rad/s], ``shock`` index).
    omega2 : float
        Suspension natural frequency. [rad/s]
    mu : float
        Mass ratio M/m. [-]
    fs : float
        Sampling rate. [Hz]
    duration : float
        Record length. [s]
    alpha : float
        Damper exponent. [-]
    reference_velocity : float
        Velocity at which ``lambda2`` is defined (power law). [m/s]
    """

    parameter: str
    grid: FloatArray
    index: FloatArray
    cases: dict[str, FloatArray]
    omega2: float
    mu: float
    fs: float
    duration: float
    alpha: float = 1.0
    reference_velocity: float = 1.0

    @property
    def mean_index(self) -> FloatArray:
        """Mean of ``Id`` over the nuisance cases, per grid point. [-]"""
        return np.asarray(self.index.mean(axis=0))

    @cached_property
    def branch(self) -> tuple[int, int]:
        """``[start, stop)`` of the grid over which the mean curve rises monotonically."""
        return _monotone_branch(self.mean_index)

    @property
    def valid_index_range(self) -> tuple[float, float]:
        """Lowest and highest ``Id`` the calibration inverts. [-]"""
        start, stop = self.branch
        return float(self.mean_index[start]), float(self.mean_index[stop - 1])

    @property
    def valid_grid_range(self) -> tuple[float, float]:
        """Lowest and highest damping value the calibration can return. [-]"""
        start, stop = self.branch
        return float(self.grid[start]), float(self.grid[stop - 1])

    @cached_property
    def _inverses(self) -> list[PchipInterpolator]:
        from scipy.interpolate import PchipInterpolator

        curves = [self.mean_index, *self.index]
        out = []
        for curve in curves:
            start, stop = _monotone_branch(curve)
            if stop - start < 2:
                raise CalibrationRangeError(f"the {self.parameter} calibration has no rising branch")
            out.append(PchipInterpolator(curve[start:stop], self.grid[start:stop], extrapolate=False))
        return out

    def estimate(self, damping_index: ArrayLike, *, strict: bool = False) -> DampingEstimate:
        """Read the damping off the curve for measured indices, with the nuisance spread.

        Parameters
        ----------
        damping_index : float or array
            Measured ``Id``. [-]
        strict : bool
            Raise :class:`CalibrationRangeError` instead of clipping out-of-range indices.
        """
        idx = np.asarray(damping_index, dtype=float)
        lo, hi = self.valid_index_range
        in_range = (idx >= lo) & (idx <= hi)
        if strict and not np.all(in_range):
            raise CalibrationRangeError(
                f"damping index {np.ravel(idx[~in_range])[:3].tolist()} outside the calibrated range "
                f"[{lo:.4f}, {hi:.4f}] ({self.parameter} {self.valid_grid_range[0]:.3g}..{self.valid_grid_range[1]:.3g})"
            )
        mean_inv, *case_invs = self._inverses
        clipped = np.clip(idx, lo, hi)
        value = mean_inv(clipped)
        per_case = []
        for inv in case_invs:
            x = inv.x
            per_case.append(inv(np.clip(idx, x[0], x[-1])))
        sigma = nuisance_spread(np.stack(per_case), self.cases, value)
        return DampingEstimate(value=np.asarray(value), sigma=np.asarray(sigma), in_range=np.asarray(in_range))

    def polynomial(self, degree: int = 3, rows: ArrayLike | None = None) -> FloatArray:
        """Least-squares polynomial ``damping(Id)`` over the rising branch, like eq. (19) and (21).

        Parameters
        ----------
        degree : int
            Polynomial degree (3 for eq. 19, 2 for eq. 21).
        rows : array of bool, optional
            Grid points to fit (default: the whole rising branch).

        Returns
        -------
        numpy.ndarray
            Coefficients ``c0, c1, ...`` of ``c0 + c1 Id + c2 Id^2 + ...``. [-]
        """
        start, stop = self.branch
        keep = np.zeros(self.grid.size, dtype=bool)
        keep[start:stop] = True
        if rows is not None:
            keep &= np.asarray(rows, dtype=bool)
        return np.asarray(np.polynomial.polynomial.polyfit(self.mean_index[keep], self.grid[keep], degree))

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python view (JSON-ready)."""
        return {
            "parameter": self.parameter,
            "grid": self.grid.tolist(),
            "index": self.index.tolist(),
            "mean_index": self.mean_index.tolist(),
            "cases": {k: np.asarray(v).tolist() for k, v in self.cases.items()},
            "omega2": self.omega2,
            "mu": self.mu,
            "fs": self.fs,
            "duration": self.duration,
            "alpha": self.alpha,
            "reference_velocity": self.reference_velocity,
            "valid_index_range": list(self.valid_index_range),
        }


def _nuisance_cases(
    mu: float,
    omega1: float,
    omega2: float,
    zeta1: Sequence[float],
    factors: Sequence[float],
    shocks: Sequence[Shock],
    fs: float,
    duration: float,
) -> tuple[dict[str, FloatArray], FloatArray]:
    z1, kf, sh = np.meshgrid(np.asarray(zeta1, float), np.asarray(factors, float), np.arange(len(shocks)), indexing="ij")
    if np.any(kf <= 0):
        raise ParameterError(f"tire stiffness factors must be positive, got {list(factors)}")
    cases = {"zeta1": z1.ravel(), "omega1": omega1 * np.sqrt(kf.ravel()), "shock": sh.ravel().astype(float)}
    samples = np.stack([np.asarray(s.sample(fs, duration), dtype=float) for s in shocks])
    return cases, samples[sh.ravel()]


def calibrate_linear(
    mu: float,
    omega1: float,
    omega2: float,
    *,
    fs: float,
    duration: float,
    zeta2: ArrayLike = DEFAULT_ZETA2_GRID,
    zeta1: Sequence[float] = DEFAULT_ZETA1,
    tire_stiffness_factors: Sequence[float] = DEFAULT_TIRE_STIFFNESS_FACTORS,
    shocks: Sequence[Shock] = DEFAULT_SHOCKS,
    half_width: float = dsp.DEFAULT_HALF_WIDTH,
) -> Calibration:
    """Calibration ``Id -> zeta2`` of a linear strut, by the exact frequency-domain path.

    Parameters
    ----------
    mu : float
        Mass ratio M/m. [-]
    omega1 : float
        Nominal tire natural frequency. [rad/s]
    omega2 : float
        Suspension natural frequency. [rad/s]
    fs : float
        Sampling rate of the measurement. [Hz]
    duration : float
        Record length. [s]
    zeta2 : array
        Damping-ratio grid, increasing. [-]
    zeta1 : sequence of float
        Tire damping ratios spanned. [-]
    tire_stiffness_factors : sequence of float
        Factors on the tire stiffness spanned (``omega1`` scales with their square root). [-]
    shocks : sequence of shocks
        Shock inputs spanned (anything with ``sample(fs, duration)``). [m/s^2]
    half_width : float
        Band half-width relative to ``f_c``. [-]
    """
    grid = np.asarray(zeta2, dtype=float)
    if grid.ndim != 1 or grid.size < 3 or np.any(np.diff(grid) <= 0) or grid[0] <= 0:
        raise ParameterError("the zeta2 grid must be 3 or more increasing positive values")
    cases, samples = _nuisance_cases(mu, omega1, omega2, zeta1, tire_stiffness_factors, shocks, fs, duration)
    car = QuarterCar.from_ratios(
        mu=mu, omega1=cases["omega1"][:, None], omega2=omega2, zeta1=cases["zeta1"][:, None], zeta2=grid[None, :]
    )
    index = linear_damping_index(car, samples[:, None, :], fs, half_width=half_width)
    return Calibration("zeta2", grid, np.asarray(index), cases, float(omega2), float(mu), float(fs), float(duration))


def calibrate_power_law(
    mu: float,
    omega1: float,
    omega2: float,
    alpha: float,
    *,
    fs: float,
    duration: float,
    lambda2: ArrayLike = DEFAULT_LAMBDA2_GRID,
    reference_velocity: float = 1.0,
    zeta1: Sequence[float] = DEFAULT_ZETA1,
    tire_stiffness_factors: Sequence[float] = DEFAULT_TIRE_STIFFNESS_FACTORS,
    shocks: Sequence[Shock] = DEFAULT_SHOCKS,
    half_width: float = dsp.DEFAULT_HALF_WIDTH,
) -> Calibration:
    """Calibration ``Id -> lambda2`` of a power-law strut, by batched time-domain simulation.

    ``lambda2 = a2 ydot_ref^(alpha-1) / (2 omega2 M)`` (eq. 20) is taken at the fixed
    ``reference_velocity`` ``ydot_ref``, so each grid value is one damper ``a2``. The index of a
    nonlinear strut depends on the shock amplitude: the shocks must be those of the landings it
    will read.

    Parameters
    ----------
    mu : float
        Mass ratio M/m. [-]
    omega1 : float
        Nominal tire natural frequency. [rad/s]
    omega2 : float
        Suspension natural frequency. [rad/s]
    alpha : float
        Damper exponent. [-]
    fs : float
        Sampling rate. [Hz]
    duration : float
        Record length. [s]
    lambda2 : array
        Grid of eq. (20)'s lambda2 at ``reference_velocity``, increasing. [-]
    reference_velocity : float
        ``ydot_ref`` of the grid. [m/s]
    zeta1, tire_stiffness_factors, shocks, half_width
        As for :func:`calibrate_linear`.
    """
    grid = np.asarray(lambda2, dtype=float)
    if grid.ndim != 1 or grid.size < 3 or np.any(np.diff(grid) <= 0) or grid[0] <= 0:
        raise ParameterError("the lambda2 grid must be 3 or more increasing positive values")
    cases, samples = _nuisance_cases(mu, omega1, omega2, zeta1, tire_stiffness_factors, shocks, fs, duration)
    car = QuarterCar.from_ratios(
        mu=mu,
        omega1=cases["omega1"][:, None],
        omega2=omega2,
        zeta1=cases["zeta1"][:, None],
        lambda2=grid[None, :],
        alpha=alpha,
        reference_velocity=reference_velocity,
    )
    response = simulate(car, samples[:, None, :], fs)
    fc = omega2 / (2 * math.pi)
    index = dsp.damping_index(response.x1dd, response.x2dd, fs, fc, half_width=half_width)
    return Calibration(
        "lambda2",
        grid,
        np.asarray(index),
        cases,
        float(omega2),
        float(mu),
        float(fs),
        float(duration),
        float(alpha),
        float(reference_velocity),
    )


@dataclass(frozen=True)
class PowerLawEstimate:
    """A power-law damper coefficient estimated from one damping index.

    Attributes
    ----------
    a2 : numpy.ndarray
        Damper coefficient. [N (s/m)^alpha]
    zeta2e : numpy.ndarray
        Equivalent linear damping ratio read off the linear calibration. [-]
    ydot_max : numpy.ndarray
        Linearization velocity used in eq. (8). [m/s]
    """

    a2: FloatArray
    zeta2e: FloatArray
    ydot_max: FloatArray

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python view."""
        return {k: np.asarray(v).tolist() for k, v in self.__dict__.items()}


def linearization_velocity_curve(linear: Calibration, nonlinear: Calibration) -> tuple[FloatArray, FloatArray]:
    """``ydot_max`` against ``Id`` for a power-law strut (the paper's Fig. 11). [-], [m/s]

    For each ``lambda2`` of the nonlinear calibration, the linear calibration gives the damping ratio
    ``zeta2e`` with the same index; eq. (20) then gives the velocity at which the power-law damper
    and ``zeta2e`` are equivalent: ``ydot_max = (zeta2e (alpha+1) / (2 lambda2))^(1/(alpha-1)) ydot_ref``.

    Returns
    -------
    index, ydot_max : numpy.ndarray
        Over the nonlinear calibration's rising branch, where the linear calibration also covers
        the index (points it cannot invert are left out rather than clipped). [-], [m/s]
    """
    if nonlinear.alpha == 1.0:
        raise ParameterError("a linear damper has no linearization velocity")
    start, stop = nonlinear.branch
    idx = nonlinear.mean_index[start:stop]
    lam = nonlinear.grid[start:stop]
    estimate = linear.estimate(idx)
    if np.count_nonzero(estimate.in_range) < 2:
        raise CalibrationRangeError("the linear calibration does not cover the power-law calibration's index range")
    idx, lam, zeta2e = idx[estimate.in_range], lam[estimate.in_range], estimate.value[estimate.in_range]
    ratio = zeta2e * (nonlinear.alpha + 1.0) / (2.0 * lam)
    return idx, nonlinear.reference_velocity * ratio ** (1.0 / (nonlinear.alpha - 1.0))


def estimate_power_law_linearized(
    damping_index: ArrayLike, linear: Calibration, nonlinear: Calibration, M: float
) -> PowerLawEstimate:
    """Power-law ``a2`` by equivalent linearization: ``Id -> zeta2e -> c2e -> a2`` (eq. 8, 15, 20).

    ``zeta2e`` comes from the *linear* calibration, ``c2e = 2 zeta2e omega2 M`` (eq. 15), the
    linearization velocity from :func:`linearization_velocity_curve` (Fig. 11) and
    ``a2 = (alpha + 1) c2e / (2 ydot_max^(alpha-1))`` (eq. 8).

    Parameters
    ----------
    damping_index : float or array
        Measured ``Id``. [-]
    linear : Calibration
        Linear calibration of the strut.
    nonlinear : Calibration
        Power-law calibration (gives alpha and the Fig. 11 curve).
    M : float
        Sprung mass. [kg]
    """
    from scipy.interpolate import PchipInterpolator

    idx = np.asarray(damping_index, dtype=float)
    zeta2e = linear.estimate(idx).value
    c2e = 2.0 * zeta2e * linear.omega2 * M
    if nonlinear.alpha == 1.0:
        ydot = np.full_like(zeta2e, nonlinear.reference_velocity)
    else:
        curve_id, curve_v = linearization_velocity_curve(linear, nonlinear)
        ydot = PchipInterpolator(curve_id, curve_v, extrapolate=False)(np.clip(idx, curve_id[0], curve_id[-1]))
    a2 = damping.power_law_coefficient(c2e, nonlinear.alpha, ydot)
    return PowerLawEstimate(a2=np.asarray(a2), zeta2e=np.asarray(zeta2e), ydot_max=np.asarray(ydot))


def estimate_power_law_direct(damping_index: ArrayLike, nonlinear: Calibration, M: float) -> FloatArray:
    """Power-law ``a2`` read off the nonlinear calibration, ``2 lambda2 omega2 M ydot_ref^(1-alpha)``. [N (s/m)^alpha]

    Parameters
    ----------
    damping_index : float or array
        Measured ``Id``. [-]
    nonlinear : Calibration
        Power-law calibration.
    M : float
        Sprung mass. [kg]
    """
    lam = nonlinear.estimate(damping_index).value
    return np.asarray(2.0 * lam * nonlinear.omega2 * M * nonlinear.reference_velocity ** (1.0 - nonlinear.alpha))
