"""``gearmon.core.peaks.find_peaks`` against :func:`scipy.signal.find_peaks`, the rule it reproduces.

The reference is scipy's own function, on the same signals: random noise, signals quantised so
that flat tops and equal heights (ties of the priority sort) are common, random walks, runs of
repeated samples, and the edge cases (empty, one or two samples, flat signals, a flat top reaching
the end). Exact equality of the indices is the only acceptable answer: the touchdown detector's
output depends on every one of them.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from gearmon.core.errors import ParameterError
from gearmon.core.peaks import find_peaks, local_maxima

SEED = 20261215


def _signals(rng: np.random.Generator) -> list[np.ndarray]:
    out = []
    for k in range(2000):
        n = int(rng.integers(0, 500))
        kind = k % 4
        if kind == 0:
            x = rng.normal(size=n)
        elif kind == 1:
            x = np.round(2 * rng.normal(size=n))  # many flat tops and equal peaks
        elif kind == 2:
            x = np.round(np.cumsum(rng.normal(size=n)))
        else:
            x = np.repeat(np.round(rng.normal(size=max(n // 5, 1))), 5)  # every sample in a run of 5
        out.append(x)
    return out


def test_the_peaks_are_scipys_for_every_height_and_distance() -> None:
    rng = np.random.default_rng(SEED)
    compared = 0
    for k, x in enumerate(_signals(rng)):
        height = None if k % 3 == 0 else float(rng.normal())
        distance = None if k % 5 == 0 else float(rng.uniform(1.0, 40.0))
        expected = signal.find_peaks(x, height=height, distance=distance)[0]
        got = find_peaks(x, height=height, distance=distance)
        np.testing.assert_array_equal(got, expected, err_msg=f"signal {k}: height {height}, distance {distance}")
        compared += expected.size
    assert compared > 10_000  # the comparison covered many peaks, not only empty answers


@pytest.mark.parametrize(
    "x",
    [
        [],
        [1.0],
        [1.0, 2.0],
        [0.0, 1.0, 0.0],
        [0.0, 1.0, 1.0],
        [2.0, 2.0, 2.0],
        [0.0, 1.0, 1.0, 1.0, 0.0],
        [0.0, 1.0, 1.0, 0.0, 1.0],
    ],
)
def test_edge_cases_match_scipy(x: list[float]) -> None:
    a = np.array(x, dtype=float)
    np.testing.assert_array_equal(local_maxima(a), signal.find_peaks(a)[0])
    np.testing.assert_array_equal(find_peaks(a, distance=2), signal.find_peaks(a, distance=2)[0])


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(ParameterError, match="one-dimensional"):
        find_peaks(np.zeros((3, 3)))
    with pytest.raises(ParameterError, match="at least 1 sample"):
        find_peaks(np.zeros(5), distance=0.5)
