"""The struts' forces from a rigid airframe's motion: heave, pitch and roll with the mass matrix.

Each strut pushes the airframe up (earth vertical, as the ground's reaction through a light leg) with
a force ``F_j`` at its attachment ``r_j`` about the CG. In body axes (x forward, y right, z down)
the up direction is ``u = (sin theta, -sin phi cos theta, -cos phi cos theta)`` for the pitch
``theta`` and roll ``phi``. Newton and Euler:

    m f_z            = sum_j F_j u_z                    + aerodynamic force   (body z)
    I w' + w x I w   = sum_j F_j (r_j x u)              + aerodynamic moment  (roll, pitch)

with ``f`` the CG's specific force (what the CG IMU reads) and ``w`` the inertial rates (the gyros).
Three rows (heave, pitch, roll) and, on a tricycle, three unknowns: the forces follow exactly
(:func:`strut_forces`); with more struts the rows leave them underdetermined and the least-norm
solution is returned (a fit of the force laws on the rows is what they need).

The aerodynamic force and moment are not known from the IMU. They are not slow: measured on the
coupled world (``--world coupled``), JSBSim's lift and pitching moment change within the struts'
band by 17 % of a 737 main's band-limited force and 75 % of a pa28 main's (the angle of attack
follows the heave and pitch rates). With them subtracted the recovery is within 0.5 % (737 mains)
and 1.8-2.5 % (pa28) of the legs' own force; callers that cannot subtract them must fit them as
nuisance terms of the aerodynamic states. SI throughout: [kg], [kg m^2], [m], [m/s^2], [rad], [N].
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, SignalError


def inertia_tensor(ixx: float, iyy: float, izz: float, ixz: float = 0.0) -> FloatArray:
    """The inertia tensor about the CG in body axes, JSBSim's sign of the product (``I[0, 2] = -ixz``). [kg m^2]"""
    return np.array([[ixx, 0.0, -ixz], [0.0, iyy, 0.0], [-ixz, 0.0, izz]], dtype=float)


def up_direction(pitch: ArrayLike, roll: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The earth's up direction in body axes, ``(sin theta, -sin phi cos theta, -cos phi cos theta)``,
    for the pitch ``theta`` and roll ``phi`` [rad]; ``-u_z`` is the attitude's cosine product. [-]"""
    theta, phi = np.asarray(pitch, dtype=float), np.asarray(roll, dtype=float)
    c = np.cos(theta)
    return np.sin(theta), -np.sin(phi) * c, -np.cos(phi) * c


def force_rows(positions: ArrayLike, pitch: ArrayLike, roll: ArrayLike) -> FloatArray:
    """How each strut's upward force enters the heave, pitch and roll rows, (N, 3, n_struts). [-], [m]

    Row 0: the body-z-up force (``-u_z``, N per N); row 1: the pitching moment ``(r x u)_y``;
    row 2: the rolling moment ``(r x u)_x`` (N m per N).
    """
    r = np.asarray(positions, dtype=float)
    if r.ndim != 2 or r.shape[1] != 3:
        raise ParameterError(f"strut positions must be (n_struts, 3) [m], got {r.shape}")
    u = np.stack(up_direction(pitch, roll))  # (3, N)
    x, y, z = (r[:, k][None, :] for k in range(3))
    ux, uy, uz = (u[k][:, None] for k in range(3))
    heave = np.broadcast_to(-uz, (u.shape[1], r.shape[0]))
    pitch_arm = z * ux - x * uz
    roll_arm = y * uz - z * uy
    return np.stack([heave, pitch_arm, roll_arm], axis=1)


def body_loads(
    specific_force_z: ArrayLike,
    rates: ArrayLike,
    t: ArrayLike,
    mass: float,
    inertia: ArrayLike,
    rates_derivative: FloatArray | None = None,
) -> FloatArray:
    """The heave force and the pitching and rolling moments the airframe's motion needs, (N, 3). [N], [N m]

    ``-m f_z`` (up positive) and ``(I w' + w x I w)`` about y and x, the rates' derivative by
    central differences.

    Parameters
    ----------
    specific_force_z : array
        The CG's body-z specific force (z down: about ``-g`` at rest). [m/s^2]
    rates : array, shape (3, N)
        Inertial roll, pitch and yaw rates (the gyros). [rad/s]
    t : array
        Sample times, increasing. [s]
    mass : float
        Airframe mass. [kg]
    inertia : array, shape (3, 3)
        Inertia tensor about the CG (:func:`inertia_tensor`). [kg m^2]
    rates_derivative : array, shape (3, N), optional
        ``numpy.gradient(rates, t, axis=1)`` where the caller has it already. [rad/s^2]
    """
    fz = np.asarray(specific_force_z, dtype=float)
    w = np.asarray(rates, dtype=float)
    tt = np.asarray(t, dtype=float)
    inertia_ = np.asarray(inertia, dtype=float)
    if w.shape != (3, tt.size) or fz.shape != tt.shape or tt.size < 3:
        raise SignalError(f"specific force {fz.shape}, rates {w.shape} and clock {tt.shape} need one time base of 3+ samples")
    if np.any(np.diff(tt) <= 0):
        raise SignalError("the IMU time base is not increasing")
    if not (mass > 0 and inertia_.shape == (3, 3)):
        raise ParameterError(f"mass must be > 0 kg and the inertia a 3x3 tensor, got {mass!r} and {inertia_.shape}")
    wd = np.gradient(w, tt, axis=1) if rates_derivative is None else np.asarray(rates_derivative, dtype=float)
    spin = inertia_ @ w
    change = inertia_ @ wd
    # (w x I w) about x and y, as numpy.cross forms them
    roll = change[0] + (w[1] * spin[2] - w[2] * spin[1])
    pitch = change[1] + (w[2] * spin[0] - w[0] * spin[2])
    return np.stack([-mass * fz, pitch, roll], axis=1)


def strut_forces(loads: ArrayLike, rows: ArrayLike) -> FloatArray:
    """Each strut's upward force from the airframe's loads (:func:`body_loads`) and the rows
    (:func:`force_rows`), (n_struts, N): exact for three struts, least-norm for more. [N]

    Three struts: each sample's 3 x 3 system solved in closed form, ``x = (b_0 (a_1 x a_2) +
    b_1 (a_2 x a_0) + b_2 (a_0 x a_1)) / det`` with ``a_i`` the rows and ``det = a_0 . (a_1 x a_2)``
    (the adjugate, :func:`_solve3`), on whole arrays: numpy's batched ``solve`` takes several times
    as long on a long log. A singular sample (struts in line) gives non-finite forces, which callers
    check.
    """
    b = np.asarray(loads, dtype=float)
    A = np.asarray(rows, dtype=float)
    if A.ndim != 3 or A.shape[1] != 3 or b.shape != A.shape[:2]:
        raise ParameterError(f"loads (N, 3) and rows (N, 3, n_struts) must match, got {b.shape} and {A.shape}")
    if A.shape[2] == 3:
        return _solve3(A, b)
    return np.asarray((np.linalg.pinv(A) @ b[..., None])[..., 0].T)


def strut_forces_tricycle(
    loads: ArrayLike, positions: ArrayLike, up: tuple[FloatArray, FloatArray, FloatArray]
) -> tuple[FloatArray, FloatArray]:
    """Three struts' upward forces, ``strut_forces(loads, force_rows(positions, pitch, roll))``, and
    the part of them the heave row gives (the same with the loads' moments zero), each (3, N). [N]

    ``up``: :func:`up_direction` of the attitude. The same arithmetic, element for element, as those
    two calls (the rows' expressions, the adjugate, :func:`_solve3`), without the (N, 3, 3) rows or
    a second solve: the rows are formed per component and the heave part is ``b_0 (a_1 x a_2) /
    det``. Positions (3, 3) [m] and the loads (N, 3) [N], [N m] as for those functions.
    """
    r = np.asarray(positions, dtype=float)
    b = np.asarray(loads, dtype=float)
    ux, uy, uz = up
    if r.shape != (3, 3) or b.ndim != 2 or b.shape != (ux.size, 3) or not ux.shape == uy.shape == uz.shape:
        raise ParameterError(
            f"three strut positions (3, 3) [m] and loads (N, 3) on the up direction's samples, got {r.shape}, {b.shape}"
        )
    heave = -uz
    rows = [
        [heave, heave, heave],
        [r[j, 2] * ux - r[j, 0] * uz for j in range(3)],
        [r[j, 1] * uz - r[j, 2] * uy for j in range(3)],
    ]
    adjugate, det = _adjugate(rows)
    b0, b1, b2 = b.T
    x = np.stack([b0 * c0 + b1 * c1 + b2 * c2 for c0, c1, c2 in zip(*adjugate, strict=True)])
    part = np.stack([b0 * c0 for c0 in adjugate[0]])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(x / det), np.asarray(part / det)


def _adjugate(a: list[list[FloatArray]]) -> tuple[list[list[FloatArray]], FloatArray]:
    """The adjugate's entries ``c[i][j]`` (``x_j = sum_i b_i c[i][j] / det``) and the determinant of
    every sample's 3 x 3 matrix with entries ``a[i][j]`` (the rows ``a_i``), elementwise."""
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = a
    # the adjugate's columns: a_1 x a_2, a_2 x a_0, a_0 x a_1 (a_i the rows)
    c00, c01, c02 = a11 * a22 - a12 * a21, a12 * a20 - a10 * a22, a10 * a21 - a11 * a20
    c10, c11, c12 = a21 * a02 - a22 * a01, a22 * a00 - a20 * a02, a20 * a01 - a21 * a00
    c20, c21, c22 = a01 * a12 - a02 * a11, a02 * a10 - a00 * a12, a00 * a11 - a01 * a10
    det = a00 * c00 + a01 * c01 + a02 * c02
    return [[c00, c01, c02], [c10, c11, c12], [c20, c21, c22]], det


def _solve3(A: FloatArray, b: FloatArray) -> FloatArray:
    """``A x = b`` for every sample of ``A`` (N, 3, 3) and ``b`` (N, 3) by the adjugate, (3, N)."""
    adjugate, det = _adjugate([list(row) for row in np.moveaxis(A, 0, -1)])
    b0, b1, b2 = b.T
    x = np.stack([b0 * c0 + b1 * c1 + b2 * c2 for c0, c1, c2 in zip(*adjugate, strict=True)])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(x / det)


__all__ = ["body_loads", "force_rows", "inertia_tensor", "strut_forces", "strut_forces_tricycle", "up_direction"]
