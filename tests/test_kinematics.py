"""Rigid-body transfer of the CG IMU: closed form and the simulated landing's own struts."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gearmon.core import dsp
from gearmon.core.errors import SignalError
from gearmon.core.kinematics import vertical_at_point
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.sim.airframe import load_airframe
from gearmon.sim.landing import simulate_landing
from gearmon.sim.synthetic import BOOT_LEAD, flight_record


def test_closed_form_pitch_and_roll():
    """q = Q sin(w t) gives q' = Q w cos(w t): the point (x, y) sees f + x Q w cos - y P w cos."""
    t = np.linspace(0.0, 2.0, 2001)
    w, Q, P = 5.0, 0.1, 0.05
    f = np.full_like(t, 9.8)
    out = vertical_at_point(t, f, P * np.sin(w * t), Q * np.sin(w * t), (2.0, -1.5, 0.3))
    expected = 9.8 + (2.0 * Q * w + 1.5 * P * w) * np.cos(w * t)
    # central differences on a 1 ms grid: relative error (w dt)^2 / 6 ~ 4e-6 inside, first order at the ends
    assert_allclose(out[1:-1], expected[1:-1], rtol=1e-5)


def test_simulated_struts_are_recovered_from_the_cg_imu():
    """The synthetic CG IMU of a simulated landing, moved to each strut, is that strut's fuselage
    record (noise-free): pointwise within 1 % of its peak (the gyro is integrated, sampled at 200 Hz
    and differentiated again: (omega dt)^2 / 6 is 3 % at the 14 Hz tire mode, 12 m ahead of the CG
    for the nose) and with the same damping index within 1e-4."""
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
