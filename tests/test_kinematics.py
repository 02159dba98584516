"""Rigid-body transfer of the CG IMU: closed form and the simulated landing's own struts."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gearmon.core import dsp
from gearmon.core.assess_calibration import PRE_CONTACT
from gearmon.core.errors import SignalError
from gearmon.core.kinematics import vertical_at_point
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.sim.airframe import load_airframe
from gearmon.sim.landing import simulate_landing
from gearmon.sim.synthetic import BOOT_LEAD, flight_record


def test_closed_form_pitch_and_roll():
    """q = Q sin(w t) gives q' = Q w cos(w t): the point (x, y, z) sees f + x Q w cos - y P w cos + z (P^2 + Q^2) sin^2."""
    t = np.linspace(0.0, 2.0, 2001)
    w, Q, P = 5.0, 0.1, 0.05
    f = np.full_like(t, 9.8)
    out = vertical_at_point(t, f, P * np.sin(w * t), Q * np.sin(w * t), (2.0, -1.5, 0.3))
    expected = 9.8 + (2.0 * Q * w + 1.5 * P * w) * np.cos(w * t) + 0.3 * (P**2 + Q**2) * np.sin(w * t) ** 2
    # central differences on a 1 ms grid: relative error (w dt)^2 / 6 ~ 4e-6 inside, first order at the ends
    assert_allclose(out[1:-1], expected[1:-1], rtol=1e-5)


def test_closed_form_centripetal():
    """A steady roll rate P and pitch rate Q: no angular acceleration, and a point ``z`` below the CG
    sees the centripetal ``z (P^2 + Q^2)`` up; with a yaw rate R also ``-R (x P + y Q)``
    (``f + w x (w x r)``, body z, up positive, by hand)."""
    t = np.linspace(0.0, 1.0, 101)
    f = np.full_like(t, 9.8)
    P, Q, R = 0.6, -0.2, 0.05
    x, y, z = 1.3, -1.5, 1.08
    ones = np.ones_like(t)
    assert_allclose(vertical_at_point(t, f, P * ones, Q * ones, (x, y, z)), 9.8 + z * (P**2 + Q**2), rtol=1e-12)
    w, r = np.array([P, Q, R]), np.array([x, y, z])
    by_hand = 9.8 - np.cross(w, np.cross(w, r))[2]
    assert_allclose(vertical_at_point(t, f, P * ones, Q * ones, (x, y, z), R * ones), by_hand, rtol=1e-12)


def test_coupled_world_struts_from_the_cg_imu():
    """The coupled world (JSBSim's rigid airframe on gearmon's legs), whose pa28 rolls at up to 0.6
    rad/s after a worn main's touchdown: the CG IMU's record (200 Hz, noise-free) moved to each strut
    against the world's own specific force there (JSBSim's force, angular accelerations and rates,
    ``f + w' x r + w x (w x r)``). What the stroke needs is the difference's integral over the
    landing: within 0.02 m/s over the 8 s after the contact (2 % of a 1 m/s stroke velocity; without
    the centripetal terms 0.18-0.22 m/s)."""
    from gearmon.sim.coupled_landing import coupled_landing

    frame = load_airframe("pa28")
    landing = coupled_landing(frame, sink_rate=1.5, health={"left_main": 0.5}, seed=700)
    imu = flight_record(landing).imu
    f_cg = -imu.values["zacc"]
    rates = [imu.values[k] for k in ("xgyro", "ygyro", "zgyro")]
    assert np.max(np.abs(rates[0])) > 0.3  # the roll this test is about [rad/s]
    for strut in landing.struts:
        moved = vertical_at_point(imu.t, f_cg, rates[0], rates[1], strut.definition.position, rates[2])
        t = BOOT_LEAD + strut.record_start + np.arange(strut.fuselage.size) / strut.fs
        after = slice(round(PRE_CONTACT * strut.fs), round((PRE_CONTACT + 8.0) * strut.fs))  # from the contact, 8 s
        error = np.cumsum(np.interp(t, imu.t, moved)[after] - strut.fuselage[after]) / strut.fs
        assert np.max(np.abs(error)) < 0.02, (strut.name, float(np.max(np.abs(error))))


def test_simulated_struts_are_recovered_from_the_cg_imu():
    """The synthetic CG IMU of a quarter-car world's landing, moved to each strut, is that strut's
    fuselage record (noise-free; that world's heave takes the centripetal term off at the struts'
    mean depth, :func:`gearmon.sim.landing._rigid_body`, which on the 737 leaves nothing): pointwise
    within 1 % of its peak (the gyro is integrated, sampled at 200 Hz and differentiated again:
    (omega dt)^2 / 6 is 3 % at the 14 Hz tire mode, 12 m ahead of the CG for the nose) and with the
    same damping index within 1e-4."""
    frame = load_airframe("737")
    landing = simulate_landing(frame, sink_rate=2.0, duration=10.0)
    imu = flight_record(landing).imu
    f_cg = -imu.values["zacc"]
    for strut in landing.struts:
        moved = vertical_at_point(imu.t, f_cg, imu.values["xgyro"], imu.values["ygyro"], strut.definition.position)
        t = BOOT_LEAD + strut.record_start + np.arange(strut.fuselage.size) / strut.fs
        got = np.interp(t, imu.t, moved)
        peak = np.max(np.abs(strut.fuselage - STANDARD_GRAVITY))
        assert np.max(np.abs(got - strut.fuselage)) < 0.01 * peak, strut.name
        fc = float(strut.car.fc)
        direct = dsp.damping_index(strut.gear, strut.fuselage, strut.fs, fc)
        assert abs(dsp.damping_index(strut.gear, got, strut.fs, fc) - direct) < 1e-4, strut.name


def test_bad_time_base():
    with pytest.raises(SignalError, match="common time base"):
        vertical_at_point([0.0, 1.0], [1.0, 1.0], [0.0, 0.0], [0.0, 0.0], (1.0, 0.0, 0.0))
    with pytest.raises(SignalError, match="not increasing"):
        vertical_at_point([0.0, 1.0, 1.0], [1.0] * 3, [0.0] * 3, [0.0] * 3, (1.0, 0.0, 0.0))
