"""Rigid-body transfer of the CG IMU to a point of the airframe (the fuselage above a strut).

For a rigid airframe the specific force at a point ``r = (x, y, z)`` in body axes (x forward, y
right, z down) is ``f_cg + w' x r + w x (w x r)``. Its body-z component, up positive, with the gyro
rates ``p`` (roll, right wing down positive), ``q`` (pitch, nose up positive) and ``r_z`` (yaw), is

    f(x, y, z) = f_cg + x q' - y p' + z (p^2 + q^2) - r_z (x p + y q)

``q'`` and ``p'`` are the time derivatives of the gyro rates (central differences). The centripetal
terms are not small on a landing: the coupled world's pa28 rolls at up to 0.6 rad/s after its
touchdown, and ``z p^2`` is then 0.4 m/s^2 at a main 1.08 m below the CG; integrated over the
contact, 0.2 m/s of stroke velocity (``tests/test_kinematics.py``). Without a yaw gyro the last
term is left out (a 0.05 rad/s yaw rate there gives 0.05 m/s^2).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import SignalError


def vertical_at_point(
    t: ArrayLike,
    f_cg: ArrayLike,
    p: ArrayLike,
    q: ArrayLike,
    position: tuple[float, float, float],
    r: ArrayLike | None = None,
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
    r : array, optional
        Yaw rate, same time base; None: taken as zero. [rad/s]
    """
    tt = np.asarray(t, dtype=float)
    arrays = [np.asarray(a, dtype=float) for a in (f_cg, p, q)]
    if any(a.shape != tt.shape for a in arrays) or tt.ndim != 1 or tt.size < 3:
        raise SignalError("CG specific force, roll and pitch rates need one common time base of 3 or more samples")
    if np.any(np.diff(tt) <= 0):
        raise SignalError("the IMU time base is not increasing")
    f, pp, qq = arrays
    x, y, z = position
    out = f + x * np.gradient(qq, tt) - y * np.gradient(pp, tt) + z * (pp * pp + qq * qq)
    if r is not None:
        rr = np.asarray(r, dtype=float)
        if rr.shape != tt.shape:
            raise SignalError("the yaw rate needs the CG specific force's time base")
        out = out - rr * (x * pp + y * qq)
    return np.asarray(out)
