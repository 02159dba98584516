"""Physical identification of a strut's damper and spring from the two accelerometers.

The restoring-force method (Masri and Caughey, 1979; Worden and Tomlinson, 2001, ch. 7) applied to
the paper's quarter-car: the sprung mass above a strut obeys

    x2'' = -(a2/M) |y'|^alpha sgn y' - (k2/M) y          (eq. 3 of the paper, second line)

with ``y = x2 - x1`` the strut's extension from its static position. The gear (``x1''``) and
fuselage (``x2''``) accelerometers give ``x2''`` directly and ``y'' = x2'' - x1''``, whose
integrals are the stroke velocity and stroke. So the fuselage acceleration is a *linear* function
of the force terms ``phi_alpha(y') = |y'|^alpha sgn y'`` and ``y``: for a given exponent, one
linear least-squares fit gives ``a2/M`` and ``k2/M = omega2^2``, for any damping ratio, mass ratio,
tire or shock. There is no calibration and no branch ambiguity.

How the fit is made (``docs/identification.md``):

1. ``y''`` is the difference of the two records (gravity cancels). Integrated once (cumulative
   trapezoid, from rest at the record's start) and high-passed well below the band (a relative
   offset of the two sensors integrates to a ramp, their noise to a random walk), it gives ``y'``;
   integrated again and high-passed likewise, ``y``.
2. The fit runs on band-limited signals: the same zero-phase Butterworth band-pass ``L`` around the
   strut's nominal suspension frequency is applied to ``x2''`` and to every regressor. ``L`` is
   linear, so ``L x2'' = -(a2/M) L phi(y') - omega2^2 L y`` holds exactly; what is outside the band
   (gravity, lift decay, the tire mode, sensor offsets) drops out. The drift that an offset left in
   ``y''`` leaves in ``y'`` and ``y`` (``b t`` and ``b t^2 / 2``) is absorbed by two nuisance
   regressors ``L t`` and ``L t^2``. The nonlinear damper regressor is computed from the stroke
   velocity high-passed well below the band, so that integration drift does not enter it.
3. The exponent is either fixed (the airframe's) or found by a one-dimensional search of the
   residual over ``ALPHA_RANGE`` (grid, then a parabola through the best three points).
4. Standard errors come from the residuals with a frequency-domain heteroskedasticity-and-
   autocorrelation-consistent covariance (Xᵀ Ω X from the smoothed residual spectrum): the filtered
   residuals are coloured, and whatever noise reached them (sensor noise, the rigid-body transfer
   of a CG IMU, model error) is counted. Derived quantities propagate them to first order.
5. A linear-spring strut read at or above critical damping (``HEAVY_DAMPING``) is refitted by
   output error in time (:func:`identify_simulated`): its stroke simulated from the gear record
   instead of integrated from both, since the spring of a creeping stroke sits below the band.

The parts live in their own modules, all pure numpy/scipy on SI arrays; every name is importable
from here too:

* :mod:`gearmon.core.identify_signals`: the records turned into stroke signals, the filters (1);
* :mod:`gearmon.core.identify_restoring`: the restoring-force fit and its noise propagation (2, 3);
* :mod:`gearmon.core.identify_covariance`: the residuals' HAC covariance (4);
* :mod:`gearmon.core.identify_simulation`: the simulated output-error fit of a heavy damper (5);
* :mod:`gearmon.core.identify_output_error`: the frequency-domain output-error fit of a linear strut
  whose fuselage record is noisy (:func:`identify_output_error`);
* :mod:`gearmon.core.identify_result`: the result, :class:`Identification`.

References
----------
S. F. Masri, T. K. Caughey, *A nonparametric identification technique for nonlinear dynamic
problems*, J. Appl. Mech. 46 (1979) 433-447.
K. Worden, G. R. Tomlinson, *Nonlinearity in Structural Dynamics*, IOP, 2001, ch. 7.
T. Sireteanu, A.-M. Mitu, G. Ghita, *Condition monitoring of vehicle dampers using shock
excitation*, eq. (3), (5), (8), (20).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, SignalError
from gearmon.core.identify_covariance import HAC_PERIODS
from gearmon.core.identify_covariance import _hac_covariance as _hac_covariance
from gearmon.core.identify_joint import fit_working
from gearmon.core.identify_output_error import OUTPUT_ERROR_REST, identify_output_error
from gearmon.core.identify_restoring import (
    ALPHA_RANGE,
    ALPHA_STEP,
    GAS_COLUMN_MARGIN,
    WINDOW_DYNAMIC,
    WINDOW_PERIODS,
    WINDOW_SNR,
    _best_fit,
    _fit_filters,
    _identification,
    spring_shape,
)
from gearmon.core.identify_result import Identification
from gearmon.core.identify_signals import (
    BAND,
    BAND_ORDER,
    MIN_REST_SAMPLES,
    VELOCITY_HIGHPASS,
    StrokeSignals,
    _checked_signals,
    _highpass,
    stroke_signals,
    with_target,
)
from gearmon.core.identify_simulation import (
    HEAVY_DAMPING,
    SIMULATION_LOWPASS,
    SIMULATION_NUISANCE_DEGREE,
    SIMULATION_PERIODS,
    SIMULATION_SUBSTEPS,
    identify_simulated,
)

__all__ = [
    "ALPHA_RANGE",
    "ALPHA_STEP",
    "BAND",
    "BAND_ORDER",
    "GAS_COLUMN_MARGIN",
    "HAC_PERIODS",
    "HEAVY_DAMPING",
    "MIN_REST_SAMPLES",
    "OUTPUT_ERROR_REST",
    "SIMULATION_LOWPASS",
    "SIMULATION_NUISANCE_DEGREE",
    "SIMULATION_PERIODS",
    "SIMULATION_SUBSTEPS",
    "VELOCITY_HIGHPASS",
    "WINDOW_DYNAMIC",
    "WINDOW_PERIODS",
    "WINDOW_SNR",
    "Identification",
    "StrokeSignals",
    "check_options",
    "identify",
    "identify_output_error",
    "identify_simulated",
    "identify_target",
    "spring_shape",
    "stroke_signals",
    "with_target",
]


def identify(
    gear: FloatArray,
    fuselage: FloatArray,
    fs: float,
    fc: float,
    *,
    alpha: float | None = 1.0,
    rest_samples: int = 0,
    gas_length: float = math.inf,
    gas_exponent: float = math.nan,
) -> Identification:
    """Identify the strut's damper and spring per sprung mass from one landing's records.

    Parameters
    ----------
    gear, fuselage : numpy.ndarray
        Gear and fuselage-above-the-strut vertical accelerations (or specific forces), up positive,
        from shortly before the strut's contact. [m/s^2]
    fs : float
        Their rate. [Hz]
    fc : float
        Nominal suspension frequency (centre of the fit's band). [Hz]
    alpha : float or None
        Damper exponent; None searches it over ``ALPHA_RANGE``. [-]
    rest_samples : int
        Samples before contact (see :func:`stroke_signals`). [-]
    gas_length, gas_exponent : float
        The airframe's gas spring about the static position (gas column ``L_s`` and polytropic
        exponent); ``inf`` for a linear spring. Its shape is fixed and its scale fitted, as the
        damper's exponent is fixed and its coefficient fitted (:func:`spring_shape`). [m], [-]

    Returns
    -------
    Identification
        ``identified`` False (with the reason) when the records hold no usable strut motion.

    Notes
    -----
    Equivalent linear damping ratio (eq. 8 and 15 of the paper):
    ``zeta2 = (a2/M) 2 ydot_max^(alpha-1) / (alpha+1) / (2 omega2)``; it needs no sprung mass.
    Standard errors: the residuals' HAC covariance (model error, whatever reached the fuselage) plus
    the first-order propagation of the sensors' noise through the regressors and the peak velocity
    (:func:`gearmon.core.identify_restoring._noise_covariance`).
    """
    check_options(alpha, gas_length, gas_exponent)
    gas = not math.isinf(gas_length)
    sig = stroke_signals(gear, fuselage, fs, fc, rest_samples) if gas else _checked_signals(gear, fuselage, fs, fc, rest_samples)
    found = _fitted(sig, fc, alpha, gas_length, gas_exponent)
    if found.identified and found.zeta2 >= HEAVY_DAMPING and not gas and sig.rest_samples:
        start = (found.damping_per_mass, found.omega2_squared, found.alpha)
        simulated = identify_simulated(
            gear, fuselage, fs, fc, alpha=alpha, rest_samples=sig.rest_samples, start=start, n_fit=found.samples
        )
        if simulated.identified:
            return simulated
    return found


def identify_target(
    gear: FloatArray,
    fuselage: FloatArray,
    target: FloatArray,
    fs: float,
    fc: float,
    *,
    nuisance: FloatArray | None = None,
    spring_law: Callable[[FloatArray], FloatArray] | None = None,
    alpha: float | None = 1.0,
    rest_samples: int = 0,
    gas_length: float = math.inf,
    gas_exponent: float = math.nan,
) -> Identification:
    """:func:`identify` against the strut's own force instead of the fuselage's motion.

    ``target`` is the strut's force per (nominal) sprung mass, up positive, on the records' grid
    [m/s^2] (the rigid airframe's joint path, :mod:`gearmon.core.rigid_body`): the fit explains it,
    while the difference of the gear and fuselage records still gives the stroke. ``nuisance``
    (m, n) holds extra nuisance regressors of the target (the airframe's aerodynamic states) [any],
    filtered as the target is. ``spring_law``: the strut rests topped out before the contact, and
    its spring force over its nominal tangent stiffness at the static position is this function of
    the compression from full extension [m] -> [m]; its scale is fitted (the identification's
    ``omega2_squared`` is then that stiffness per sprung mass), see
    :func:`~gearmon.core.identify_signals.with_target`. The other parameters as for
    :func:`identify`; there is no simulated refit of a heavy damper (its output error is the
    fuselage's).
    """
    check_options(alpha, gas_length, gas_exponent)
    # with a spring law the stroke is re-zeroed where the leg tops out: the high-passed pair is not used
    signals = stroke_signals(gear, fuselage, fs, fc, rest_samples, highpass=spring_law is None)
    sig = with_target(signals, target, nuisance, spring_law, fc)
    if spring_law is not None:
        return fit_working(sig, fc, alpha)
    return _fitted(sig, fc, alpha, gas_length, gas_exponent)


def _fitted(sig: StrokeSignals, fc: float, alpha: float | None, gas_length: float, gas_exponent: float) -> Identification:
    """The restoring-force fit of ``sig`` (:func:`identify`'s steps 2-4)."""
    fs = sig.fs
    n = sig.fuselage.size
    if n < 16:
        return Identification(False, reason=f"a record of {n} samples is too short to identify the strut")
    try:
        filters = _fit_filters(fs, fc)
    except SignalError as exc:
        return Identification(False, reason=str(exc))
    if alpha is not None:
        alphas = np.array([float(alpha)])
    else:
        alphas = np.round(np.arange(ALPHA_RANGE[0], ALPHA_RANGE[1] + 1e-9, ALPHA_STEP), 6)
    hp = _highpass(fs, fc)
    best = _best_fit(sig, filters, hp, alphas, fc, (gas_length, gas_exponent))
    if best is None:
        return Identification(False, reason="the strut did not move (no stroke velocity)")
    return _identification(sig, filters, hp, best, fc, (gas_length, gas_exponent), fixed=alpha is not None)


def check_options(alpha: float | None, gas_length: float, gas_exponent: float) -> None:
    """Raise :class:`ParameterError` for a damper exponent or a gas spring :func:`identify` cannot use."""
    if alpha is not None and not (math.isfinite(alpha) and alpha > 0):
        raise ParameterError(f"damper exponent alpha must be > 0, got {alpha!r}")
    if not (gas_length > 0 and (math.isinf(gas_length) or gas_exponent >= 1.0)):
        raise ParameterError(
            f"a gas spring needs gas_length > 0 [m] and gas_exponent >= 1 [-], got {gas_length!r}, {gas_exponent!r}"
        )
