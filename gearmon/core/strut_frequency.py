"""The quarter-car's exact frequency-domain path: transfer functions from the shock to the two accelerations.

:func:`frequency_response` is the Laplace transform of the linear model (eq. 14 of the paper) at
``s = 2 pi i f`` for a batch of struts with linear dampers (a gas spring enters by its tangent
stiffness): ``X1''/X0''`` (gear) and ``X2''/X0''`` (fuselage), dimensionless, on frequencies in
[Hz]. The calibrations use it as the fast exact path beside :func:`gearmon.core.strut.simulate`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from gearmon.core.arrays import FloatArray

if TYPE_CHECKING:
    from gearmon.core.strut import QuarterCar


def frequency_response(car: QuarterCar, f: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Transfer functions from the shock acceleration to the gear and fuselage accelerations.

    Laplace transform of eq. (14) at ``s = 2 pi i f``; linear dampers only.

    Parameters
    ----------
    car : QuarterCar
        Strut parameters (batch shape ``S``); ``alpha`` must be 1. A gas spring enters by its
        tangent ``k2``: the small-amplitude limit of its response.
    f : array
        Frequencies (shape ``F``). [Hz]

    Returns
    -------
    H1, H2 : numpy.ndarray of complex, shape ``S + F``
        ``X1''(f) / X0''(f)`` (unsprung) and ``X2''(f) / X0''(f)`` (sprung). [-]
    """
    car.require_linear("the frequency-domain path")
    nd = len(car.shape)
    freqs: FloatArray = np.asarray(f, dtype=float)
    s = (2j * math.pi * freqs).reshape((1,) * nd + np.shape(f))

    def ex(v: FloatArray) -> FloatArray:
        return np.asarray(np.broadcast_to(v, car.shape)).reshape(car.shape + (1,) * np.ndim(f))

    w1, w2, mu = ex(car.omega1), ex(car.omega2), ex(car.mu)
    z1, z2 = ex(car.zeta1), ex(car.zeta2)
    t1 = 2.0 * z1 * w1 * s + w1**2  # tire force per unsprung mass, per unit deflection
    t2 = 2.0 * z2 * w2 * s + w2**2  # strut force per sprung mass, per unit stroke
    s2 = s * s
    det = (s2 + t1) * (s2 + (1.0 + mu) * t2) - mu * t1 * t2
    y1 = -(s2 + (1.0 + mu) * t2) / det  # Y1 / X0''
    y2 = -t1 / det  # Y2 / X0''
    # x1'' = -f1 - w1^2 y1 + mu (f2 + w2^2 y2) and x2'' = -(f2 + w2^2 y2): equivalent to eq. (2).
    h1 = -t1 * y1 + mu * t2 * y2
    h2 = -t2 * y2
    return h1, h2
