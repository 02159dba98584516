"""Rigid-body transfer of the CG IMU to a point of the airframe (the fuselage above a strut).

For a rigid airframe, the vertical (body z, up positive) specific force at a point ``(x, y)`` in
body axes (x forward, y right) is, for small angles and with the gyro rates ``p`` (roll, right wing
down positive) and ``q`` (pitch, nose up positive),

    f(x, y) = f_cg + x q' - y p'

(the centripetal terms ``(p^2 + q^2) z``-type are second order for a landing's small rates and are
left out). ``q'`` and ``p'`` are the time derivatives of the gyro rates (central differences).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import SignalError


def vertical_at_point(
    t: ArrayLike, f_cg: ArrayLike, p: ArrayLike, q: ArrayLike, position: tuple[float, float, float]
) -> FloatArray:
    """Vertical specific force at ``position`` from the CG's and the roll and pitch rates. [m/s^2]

    Parameters
    ----------
    t : array
        Sample times, increasing. [s]
    f_cg : array
        Vertical specific force at the CG, up positive. [m/s^2]
    p, q : array
        Roll and pitch rates. [rad/s]
    position : tuple of float
        The point relative to the CG, body axes x forward, y right, z down. [m]
    """
    tt = np.asarray(t, dtype=float)
    arrays = [np.asarray(a, dtype=float) for a in (f_cg, p, q)]
    if any(a.shape != tt.shape for a in arrays) or tt.ndim != 1 or tt.size < 3:
        raise SignalError("CG specific force, roll and pitch rates need one common time base of 3 or more samples")
    if np.any(np.diff(tt) <= 0):
        raise SignalError("the IMU time base is not increasing")
    f, pp, qq = arrays
    x, y, _ = position
    return np.asarray(f + x * np.gradient(qq, tt) - y * np.gradient(pp, tt))
