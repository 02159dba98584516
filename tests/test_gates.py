"""The data-quality gates' measures (``gearmon.gates``) against records built here with known faults."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearmon import gates


def test_backward_steps_finds_each_step_back() -> None:
    t = np.concatenate([np.arange(0.0, 10.0, 0.1), np.arange(3.0, 5.0, 0.1), np.arange(20.0, 21.0, 0.1)])
    steps = gates.backward_steps(t)
    # one step back, from the first run's last sample (9.9) to the second run's first (3.0); the step
    # forward to 20 s is a gap, not a step back
    assert len(steps) == 1
    index, before, after = steps[0]
    assert index == 100 and before == pytest.approx(9.9, abs=1e-12) and after == pytest.approx(3.0, abs=1e-12)
    # jitter below the tolerance is not a step
    assert gates.backward_steps(np.array([0.0, 0.1, 0.0995, 0.2])) == []


def test_longest_gap() -> None:
    t = np.concatenate([np.arange(0.0, 5.0, 0.01), np.arange(5.5, 8.0, 0.01)])
    gap, at = gates.longest_gap(t, 4.0, 6.0)
    assert gap == pytest.approx(5.5 - 4.99, abs=1e-9) and at == pytest.approx(4.99, abs=1e-9)
    # outside the window the gap does not count
    gap, _ = gates.longest_gap(t, 6.0, 7.0)
    assert gap == pytest.approx(0.01, abs=1e-9)


@pytest.mark.parametrize("sigma", [0.05, 5.0])
def test_noise_level_reads_white_noise_under_a_landing(sigma: float) -> None:
    """White noise of 1-sigma ``sigma`` on a decaying 1 Hz strut oscillation (3 m/s^2) and a 0.1 s impact of
    100 m/s^2, 500 Hz, 17 s: the estimate within 5 % of sigma. The median of 8,500 differences has a
    relative spread of about 1.3 %; the oscillation changes by at most 2 pi x 1 Hz x 3 m/s^2 / 500 Hz =
    0.038 m/s^2 between samples (decaying by exp(-0.3 t)) and the impact's edges are two samples, which
    the median ignores."""
    fs = 500.0
    t = np.arange(0.0, 17.0, 1.0 / fs)
    motion = 3.0 * np.exp(-0.3 * t) * np.sin(2 * math.pi * 1.0 * t) + 100.0 * ((t > 2.0) & (t < 2.1))
    x = motion + np.random.default_rng(3).normal(0.0, sigma, t.size)
    assert gates.noise_level(t, x, 0.0, 17.0) == pytest.approx(sigma, rel=0.05)
    assert math.isnan(gates.noise_level(t[:5], x[:5], 0.0, 17.0))  # too few samples
