"""A heavily damped linear-spring strut identified by output error in time: its stroke simulated from the gear.

:func:`identify_simulated` simulates the strut's own equation, driven by the gear record, with an
L-stable second-order integrator (:func:`_simulate_stroke`) and fits the damper, the spring and
optionally the exponent to the fuselage record by nonlinear least squares; its covariance adds the
sensors' white noise propagated to first order (:func:`_simulation_noise_covariance`) to the
residuals' Newey-West one. ``HEAVY_DAMPING`` says when :func:`gearmon.core.identify.identify` hands a
strut over to it. Records in [m/s^2], rates in [Hz], the damper and spring per sprung mass in
[(m/s^2) (s/m)^alpha] and [1/s^2].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.identify_covariance import HAC_PERIODS, _hac_covariance
from gearmon.core.identify_restoring import ALPHA_RANGE
from gearmon.core.identify_result import Identification
from gearmon.core.identify_signals import MIN_REST_SAMPLES, _butter, _checked

#: :func:`identify` hands a linear-spring strut whose equation-error zeta2 is at least this over to
#: :func:`identify_simulated`. Above critical damping the strut does not oscillate: its spring shows
#: only in the slow creep back to rest, below the band, where the integrated sensor noise in the
#: stroke swamps the equation-error fit (docs/identification.md, step 8). [-]
HEAVY_DAMPING = 1.0
#: Integration substeps per record sample in :func:`identify_simulated` (the gear record is
#: interpolated band-limited to them; more gain nothing where the 200 Hz samples' own
#: reconstruction limits the simulation: docs/identification.md, "Figures behind the constants"). [-]
SIMULATION_SUBSTEPS = 4
#: The simulation's residual is low-passed at this multiple of the nominal suspension frequency (the
#: tire mode and the samplers' reconstruction above it carry no strut information:
#: docs/identification.md, "Figures behind the constants"). [-]
SIMULATION_LOWPASS = 6.0
#: The simulation covers at least this many nominal periods after the rest samples (the creep). [-]
SIMULATION_PERIODS = 4.0
#: Nuisance polynomial of the simulation's residual: its degree (lift decay, an offset's drift). [-]
SIMULATION_NUISANCE_DEGREE = 2


def _simulate_stroke(a1: list[float], h: float, gain: float, p: float, alpha: float) -> tuple[FloatArray, FloatArray]:
    """The stroke of a linear-spring, power-law-damper strut driven by the gear's acceleration.

    ``y'' = -gain phi_alpha(y') - p y - a1(t)`` from rest, by the second-order backward
    differentiation formula (its first step backward Euler) on the step ``h``: L-stable, so the
    infinite slope of a damper with ``alpha < 1`` at zero velocity, and a heavy damper on a fast
    strut, cost it no stability. Each step's implicit equation is scalar and monotone; Newton solves
    it in ``v`` (``alpha >= 1``) or in ``u = phi(v)`` (``alpha < 1``, where ``v(u)`` is smooth).

    Parameters
    ----------
    a1 : list of float
        The gear's acceleration from rest, one value per step. [m/s^2]
    h : float
        Step. [s]
    gain, p : float
        ``a2/M`` and ``k2/M``. [(m/s^2) (s/m)^alpha], [1/s^2]
    alpha : float
        Damper exponent. [-]

    Returns
    -------
    fuselage, velocity : numpy.ndarray
        The fuselage's acceleration ``-(gain phi(y') + p y)`` and the stroke velocity at each step. [m/s^2], [m/s]
    """
    n = len(a1)
    out = [0.0] * n
    vel = [0.0] * n
    inv = 1.0 / alpha
    y0 = v0 = ym = vm = 0.0
    for i in range(1, n):
        if i == 1:
            c, Y, V = h, y0, v0
        else:
            c, Y, V = 2.0 * h / 3.0, (4.0 * y0 - ym) / 3.0, (4.0 * v0 - vm) / 3.0
        # v1 = V + c (-gain phi(v1) - p (Y + c v1) - a1):  A v1 + B phi(v1) = C
        A = 1.0 + c * c * p
        B = c * gain
        C = V - c * (p * Y + a1[i])
        if alpha == 1.0:
            v1 = C / (A + B)
        elif alpha < 1.0:
            u = math.copysign(abs(v0) ** alpha, v0)
            for _ in range(50):
                au = abs(u)
                du = (A * math.copysign(au**inv, u) + B * u - C) / (A * inv * au ** (inv - 1.0) + B)
                u -= du
                if abs(du) <= 1e-12 * (1.0 + abs(u)):
                    break
            v1 = math.copysign(abs(u) ** inv, u)
        else:
            v1 = v0
            for _ in range(50):
                av = abs(v1)
                dv = (A * v1 + B * math.copysign(av**alpha, v1) - C) / (A + B * alpha * av ** (alpha - 1.0))
                v1 -= dv
                if abs(dv) <= 1e-12 * (1.0 + abs(v1)):
                    break
        y1 = Y + c * v1
        ym, vm, y0, v0 = y0, v0, y1, v1
        out[i] = -(gain * math.copysign(abs(v1) ** alpha, v1) + p * y1)
        vel[i] = v1
    return np.asarray(out), np.asarray(vel)


def identify_simulated(
    gear: FloatArray,
    fuselage: FloatArray,
    fs: float,
    fc: float,
    *,
    alpha: float | None,
    rest_samples: int,
    start: tuple[float, float, float],
    n_fit: int = 0,
) -> Identification:
    """A linear-spring strut identified by output error in time: the fuselage simulated from the gear.

    For a heavily damped strut (:data:`HEAVY_DAMPING`) the equation-error fit of :func:`identify`
    loses its spring to the integrated noise of the stroke. Here the stroke is not integrated from
    the records: it is simulated, from rest, by the strut's own equation driven by the gear record,

        y'' = -(a2/M) phi_alpha(y') - (k2/M) y - x1''(t),      x2'' = -(a2/M) phi_alpha(y') - (k2/M) y,

    (:func:`_simulate_stroke`, the gear record interpolated band-limited to ``SIMULATION_SUBSTEPS``
    steps per sample), and ``(ln a2/M, ln k2/M[, alpha])`` are fitted by nonlinear least squares to
    the fuselage record, both low-passed at ``SIMULATION_LOWPASS`` times ``fc`` and cleared of a
    polynomial (``SIMULATION_NUISANCE_DEGREE``: lift decay, offsets). The simulated stroke is a stable
    system's response, so the gear noise stays bounded in it instead of wandering as an integral;
    the fuselage noise is in the output only. Lift changes during the fit move the true stroke by
    ``dL/k2``, which the nuisance polynomial takes only in the output: the method is meant for the
    heavily damped strut, not as the general fit.

    Standard errors: the residuals' Newey-West covariance through the Gauss-Newton sandwich; the
    peak stroke velocity is the simulation's, its error propagated through its parameter slopes.

    Parameters
    ----------
    gear, fuselage : numpy.ndarray
        As for :func:`identify`, with ``rest_samples`` of rest before contact. [m/s^2]
    fs, fc : float
        Rate and nominal suspension frequency. [Hz]
    alpha : float or None
        Damper exponent; None fits it too (from ``start``). [-]
    rest_samples : int
        Samples at rest before contact (at least ``MIN_REST_SAMPLES``): the simulation starts there. [-]
    start : tuple of float
        Starting ``(a2/M, k2/M, alpha)``, e.g. the equation-error fit's. [model units]
    n_fit : int
        Samples fitted from the record's start (0: to ``SIMULATION_PERIODS`` nominal periods after
        the rest, at least). [-]
    """
    from scipy.optimize import least_squares

    x1, x2 = _checked(gear, fuselage, fs, fc)
    n = x1.size
    rest = int(rest_samples)
    if not MIN_REST_SAMPLES <= rest < n - 16:
        return Identification(False, reason=f"the simulation needs {MIN_REST_SAMPLES} rest samples before contact, got {rest}")
    if not (start[0] > 0 and start[1] > 0 and start[2] > 0):
        return Identification(False, reason=f"no physical start for the simulation: {start}")
    n_fit = min(n, max(int(n_fit), rest + round(SIMULATION_PERIODS * fs / fc)))
    model = _stroke_model(x1, x2, fs, fc, rest, n_fit, alpha)
    fixed = alpha is not None
    theta0 = np.array([math.log(start[0]), math.log(start[1])] + ([] if fixed else [start[2]]))
    try:
        sol = least_squares(model.residual, theta0, method="lm", x_scale=1.0)
    except (ValueError, np.linalg.LinAlgError, OverflowError, ZeroDivisionError) as exc:
        return Identification(False, reason=f"the simulation fit failed: {exc}")
    theta = sol.x
    a = float(alpha) if alpha is not None else float(theta[2])
    if not (sol.success and np.all(np.isfinite(theta)) and ALPHA_RANGE[0] <= a <= ALPHA_RANGE[1]):
        return Identification(False, reason="the simulation fit did not converge")
    return _simulated_result(model, sol, fs, fc, x1[:rest], x2[:rest], n_fit)


def _project(poly: FloatArray, pinv: NDArray[Any], x: FloatArray) -> FloatArray:
    """``x`` cleared of the nuisance polynomial ``poly`` (``pinv`` its pseudo-inverse). [unit of x]"""
    return np.asarray(x - poly @ (pinv @ x))


@dataclass(frozen=True)
class _StrokeModel:
    """The output-error problem of :func:`identify_simulated` on its fit window.

    ``drive``: the gear's acceleration from rest, interpolated to ``substeps`` steps ``h`` per sample
    [m/s^2], [s]; ``alpha``: the damper exponent, None when fitted as ``theta[2]``; ``lowpass``: the
    residual's filter; ``poly``, ``pinv``: the nuisance polynomial and its pseudo-inverse; ``goal``:
    the fuselage record low-passed and cleared of it [m/s^2].
    """

    drive: list[float]
    h: float
    substeps: int
    alpha: float | None
    lowpass: NDArray[Any]
    poly: FloatArray
    pinv: NDArray[Any]
    goal: FloatArray

    def run(self, theta: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Fuselage acceleration at the record's samples and stroke velocity at every step. [m/s^2], [m/s]"""
        a = float(self.alpha) if self.alpha is not None else float(theta[2])
        acc, vel = _simulate_stroke(self.drive, self.h, math.exp(theta[0]), math.exp(theta[1]), a)
        return acc[:: self.substeps], vel

    def residual(self, theta: FloatArray) -> FloatArray:
        """Low-passed, projected simulation less ``goal`` (1e6 outside ``ALPHA_RANGE``). [m/s^2]"""
        from scipy import signal

        if self.alpha is None and not ALPHA_RANGE[0] <= theta[2] <= ALPHA_RANGE[1]:
            return np.full(self.goal.size, 1e6)
        acc, _ = self.run(theta)
        return _project(self.poly, self.pinv, signal.sosfiltfilt(self.lowpass, acc)) - self.goal


def _stroke_model(
    x1: FloatArray, x2: FloatArray, fs: float, fc: float, rest: int, n_fit: int, alpha: float | None
) -> _StrokeModel:
    """:class:`_StrokeModel` of the checked records from the end of the rest to ``n_fit`` samples."""
    from scipy import signal

    a1 = x1[rest:n_fit] - float(np.mean(x1[:rest]))
    target = x2[rest:n_fit] - float(np.mean(x2[:rest]))
    m = SIMULATION_SUBSTEPS
    drive = signal.resample_poly(a1, m, 1).tolist()
    h = 1.0 / (fs * m)
    lowpass = _butter(4, min(SIMULATION_LOWPASS * fc, 0.4 * fs), "lowpass", fs)
    t = np.arange(target.size) / max(target.size - 1, 1)
    poly = np.vstack([t**k for k in range(SIMULATION_NUISANCE_DEGREE + 1)]).T
    pinv = np.linalg.pinv(poly)
    goal = _project(poly, pinv, signal.sosfiltfilt(lowpass, target))
    return _StrokeModel(drive, h, m, alpha, lowpass, poly, pinv, goal)


def _simulated_result(
    model: _StrokeModel, sol: Any, fs: float, fc: float, gear_rest: FloatArray, fuselage_rest: FloatArray, n_fit: int
) -> Identification:
    """:func:`identify_simulated`'s :class:`Identification` from the converged fit ``sol``: the
    covariance (Newey-West plus the propagated sensor noise), the peak stroke velocity's slopes over
    the parameters (one-sided differences) and eq. 8's damping ratio with its standard error."""
    from scipy import signal

    theta = sol.x
    fixed = model.alpha is not None
    a = float(model.alpha) if model.alpha is not None else float(theta[2])
    gain, p = math.exp(theta[0]), math.exp(theta[1])
    r, jac = sol.fun, sol.jac
    total = float(model.goal @ model.goal)
    quality = 1.0 - float(r @ r) / total if total > 0 else math.nan
    # the peak stroke velocity's slopes over the parameters (one-sided differences)
    _, vel = model.run(theta)
    vmax = float(np.max(np.abs(vel)))
    if not vmax > 0:
        return Identification(False, reason="the simulated strut did not move")
    equivalent = 2.0 * gain * vmax ** (a - 1.0) / (a + 1.0)  # eq. 8, per sprung mass [1/s]
    lowpass = model.lowpass
    cov = _hac_covariance(jac, r, round(HAC_PERIODS * fs / fc)) + _simulation_noise_covariance(
        jac, lambda x: signal.sosfiltfilt(lowpass, x, axis=0), (equivalent, p), fs, gear_rest, fuselage_rest
    )
    slopes = np.empty(theta.size)
    for j in range(theta.size):
        step = 1e-4 * max(1.0, abs(theta[j]))
        moved = theta.copy()
        moved[j] += step
        slopes[j] = (float(np.max(np.abs(model.run(moved)[1]))) - vmax) / step
    w2 = math.sqrt(p)
    factor = vmax ** (a - 1.0) / (a + 1.0)
    zeta = gain * factor / w2
    # d ln zeta / d theta: ln gain, -ln p / 2, the exponent; all through ln vmax^(alpha - 1)
    jz = np.array([1.0, -0.5] + ([] if fixed else [math.log(vmax) - 1.0 / (a + 1.0)])) + (a - 1.0) * slopes / vmax
    zeta_sigma = zeta * math.sqrt(max(float(jz @ cov @ jz), 0.0))
    lnp_sigma = math.sqrt(max(float(cov[1, 1]), 0.0))
    return Identification(
        True,
        alpha=a,
        alpha_sigma=0.0 if fixed else math.sqrt(max(float(cov[2, 2]), 0.0)),
        damping_per_mass=gain,
        damping_per_mass_sigma=gain * math.sqrt(max(float(cov[0, 0]), 0.0)),
        omega2_squared=p,
        omega2_squared_sigma=p * lnp_sigma,
        frequency=w2 / (2.0 * math.pi),
        frequency_sigma=0.5 * lnp_sigma * w2 / (2.0 * math.pi),
        peak_stroke_velocity=vmax,
        peak_stroke_velocity_sigma=math.sqrt(max(float(slopes @ cov @ slopes), 0.0)),
        zeta2=zeta,
        zeta2_sigma=zeta_sigma,
        fit_quality=quality,
        samples=n_fit,
        alpha_fixed=fixed,
        method="simulation",
    )


def _simulation_noise_covariance(
    jac: FloatArray,
    lowpass: Any,
    strut: tuple[float, float],
    fs: float,
    gear_rest: FloatArray,
    fuselage_rest: FloatArray,
) -> FloatArray:
    """First-order covariance of :func:`identify_simulated`'s parameters from the sensors' white noise.

    A residual-based covariance misses most of it: the scores ``J r`` sum to zero at the optimum, and
    the low-passed residual has few degrees of freedom (docs/identification.md, "Figures behind the
    constants"). So the noise is propagated:
    ``d theta = -(JᵀJ)^-1 Jᵀ P F e`` with ``F`` the low-pass, ``P`` the nuisance projection (``J``
    holds both already, ``P`` is idempotent), ``e`` the fuselage noise, or ``H e`` for the gear's, ``H``
    the strut's transfer from the gear to the fuselage (linearised at the landing's equivalent
    damping, eq. 8), whose rest-mean error also enters as a step.

    Parameters
    ----------
    jac : numpy.ndarray
        The fit's Jacobian (samples, parameters).
    lowpass : callable
        The residual's zero-phase low-pass along axis 0.
    strut : tuple of float
        Equivalent linear damping and stiffness per sprung mass ``(c2e/M, k2/M)``. [1/s], [1/s^2]
    fs : float
        Rate. [Hz]
    gear_rest, fuselage_rest : numpy.ndarray
        The records' rest samples (their noise). [m/s^2]
    """
    from scipy import signal

    c, p = strut
    b, a = signal.bilinear([c, p], [1.0, c, p], fs)
    bread = np.linalg.inv(jac.T @ jac)
    w = lowpass(jac)  # the zero-phase filter is its own adjoint
    on_gear = signal.lfilter(b, a, w[::-1], axis=0)[::-1]  # H's adjoint: time-reversed
    step = jac.T @ lowpass(signal.lfilter(b, a, np.ones(jac.shape[0])))
    s_gear, s_fuselage = float(np.std(gear_rest)), float(np.std(fuselage_rest))
    meat = s_fuselage**2 * (w.T @ w) + s_gear**2 * (on_gear.T @ on_gear) + s_gear**2 / gear_rest.size * np.outer(step, step)
    return np.asarray(bread @ meat @ bread)
