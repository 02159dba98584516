"""The number of sensor samples taken from a simulated record (issue 28's helper, the off-by-one of
``sim/synthetic.flight_record`` at some durations): counted in integers, never short of the clock."""

from __future__ import annotations

import numpy as np
import pytest

from gearmon.sim.airframe import load_airframe
from gearmon.sim.landing import sensor_samples, simulate_landing
from gearmon.sim.synthetic import flight_record


@pytest.mark.parametrize(("fs_out", "down"), [(200.0, 5), (50.0, 20)])
def test_one_sample_per_output_instant_over_a_range_of_durations(fs_out, down):
    """For every record of 16,252-18,252 samples at 1 kHz (the quarter-car world's runs of
    ``--duration`` 6-8 s), one output per instant k / fs_out up to the last input's: as many as
    the decimated clock ``t[::down]`` holds (the synthetic IMU's clock). Before the fix 64 of these
    2,001 lengths lost their last sample at 200 Hz ((n - 1) / 1000 * 200 rounding below a whole number)."""
    x = np.zeros(18252)
    for n in range(16252, 18253):
        assert sensor_samples(x[:n], 1000.0, fs_out).size == np.arange(n)[::down].size, n


@pytest.mark.parametrize("name", ["uav20", "template_uav"])
def test_flight_record_at_a_duration_that_failed(name):
    """``--duration 6.079`` (a 16,331-sample run) raised "operands could not be broadcast together
    with shapes (3266,) (3267,)" with noise on: now every IMU field has one value per IMU time."""
    landing = simulate_landing(load_airframe(name), sink_rate=2.0, duration=6.079, noise=0.05)
    assert len(landing.run.t) == 16331  # the length that failed (its last 200 Hz sample was lost)
    record = flight_record(landing)
    assert {v.size for v in record.imu.values.values()} == {record.imu.t.size}
    assert np.all(np.diff(record.imu.t) > 0)
