"""The result of a strut identification: :class:`Identification`, shared by every fit of the package.

One frozen dataclass that the restoring-force fit (:func:`gearmon.core.identify.identify`), the
output-error fit (:mod:`gearmon.core.identify_output_error`) and the simulated fit
(:mod:`gearmon.core.identify_simulation`) return: the damper and spring per sprung mass, the
suspension frequency, the equivalent linear damping ratio and the peak stroke velocity, each with
its standard error, in SI units ([(m/s^2) (s/m)^alpha], [1/s^2], [Hz], [-], [m/s]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Identification:
    """What the restoring-force fit found for one strut in one landing.

    Attributes
    ----------
    identified : bool
        False when no fit could be made; ``reason`` says why.
    reason : str or None
        Why not.
    alpha, alpha_sigma : float
        Damper exponent used (fixed: sigma 0) or found by the search, and its standard error. [-]
    damping_per_mass, damping_per_mass_sigma : float
        ``a2 / M`` of ``F = a2 |v|^alpha sgn v``. [(m/s^2) (s/m)^alpha]
    omega2_squared, omega2_squared_sigma : float
        ``k2 / M``, the tangent spring stiffness per sprung mass. [1/s^2]
    frequency, frequency_sigma : float
        Suspension frequency ``sqrt(k2/M) / 2 pi``. [Hz]
    peak_stroke_velocity, peak_stroke_velocity_sigma : float
        Largest ``|y'|`` of the landing (eq. 8's ``ydot_max``; between the samples, by a parabola),
        and its standard error from the sensors' integrated noise. [m/s]
    zeta2, zeta2_sigma : float
        Equivalent linear damping ratio at ``peak_stroke_velocity`` (eq. 8 and 15; the damping ratio
        itself for ``alpha = 1``). [-]
    fit_quality : float
        ``1 - |residual|^2 / |L x2''|^2`` of the band-limited fit (1 = perfect). [-]
    samples : int
        Samples fitted.
    alpha_fixed : bool
        Whether the exponent was given.
    method : str
        ``equation error`` (:func:`identify`) or ``output error`` (:func:`identify_output_error`).
    """

    identified: bool
    reason: str | None = None
    alpha: float = math.nan
    alpha_sigma: float = math.nan
    damping_per_mass: float = math.nan
    damping_per_mass_sigma: float = math.nan
    omega2_squared: float = math.nan
    omega2_squared_sigma: float = math.nan
    frequency: float = math.nan
    frequency_sigma: float = math.nan
    peak_stroke_velocity: float = math.nan
    peak_stroke_velocity_sigma: float = math.nan
    zeta2: float = math.nan
    zeta2_sigma: float = math.nan
    fit_quality: float = math.nan
    samples: int = 0
    alpha_fixed: bool = True
    method: str = "equation error"

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python view (NaN stays NaN; callers clean it for JSON)."""
        return dict(self.__dict__)
