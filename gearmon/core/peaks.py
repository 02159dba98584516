"""Peaks of a sampled signal above a height, at least a distance apart: scipy's ``find_peaks`` rule.

:func:`find_peaks` gives the indices :func:`scipy.signal.find_peaks` gives for its ``height`` and
``distance`` conditions (its plateau midpoints, its priority by height, its tie order), in numpy
alone. Touchdown detection needs only this, and importing :mod:`scipy.signal` costs a process more
than the whole analysis of a small log (BENCHMARKS.md, "Process start-up"). ``tests/test_peaks.py``
checks it against scipy's function on random signals with plateaus and ties.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError


def local_maxima(x: FloatArray) -> NDArray[np.intp]:
    """Indices of the local maxima of ``x`` (a flat top: its middle sample, rounded down). [-]

    A maximum rises from the sample before it and falls to the sample after its flat top; the first
    and last samples are never maxima, nor is a flat top that reaches the end.
    """
    d = np.diff(x)
    steps = np.flatnonzero(d != 0)  # where the signal moves (NaN steps count and are neither up nor down)
    if steps.size < 2:
        return np.zeros(0, dtype=np.intp)
    up, down = d[steps[:-1]] > 0, d[steps[1:]] < 0
    hit = np.flatnonzero(up & down)
    left, right = steps[hit] + 1, steps[hit + 1]  # the flat top between a rise and the next fall
    return ((left + right) // 2).astype(np.intp)


def find_peaks(x: FloatArray, *, height: float | None = None, distance: float | None = None) -> NDArray[np.intp]:
    """Indices of the peaks of ``x`` at least ``height`` high, higher peaks first kept ``distance`` apart.

    Parameters
    ----------
    x : array
        The signal (one dimension; any unit).
    height : float, optional
        Smallest peak value kept (the unit of ``x``).
    distance : float, optional
        Smallest distance between kept peaks, at least 1 (rounded up). [samples]

    Returns
    -------
    array of int
        The kept peaks' indices, in increasing order.
    """
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 1:
        raise ParameterError(f"find_peaks needs a one-dimensional signal, got shape {x.shape}")
    if distance is not None and not distance >= 1:
        raise ParameterError(f"the distance between peaks must be at least 1 sample, got {distance!r}")
    peaks = local_maxima(x)
    if height is not None:
        peaks = peaks[height <= x[peaks]]
    if distance is None or peaks.size < 2:
        return peaks
    return peaks[_apart(peaks, x[peaks], math.ceil(distance))]


def _apart(peaks: NDArray[np.intp], priority: FloatArray, distance: int) -> NDArray[np.bool_]:
    """Which peaks to keep: from the highest down, each removes its neighbours closer than ``distance``."""
    keep = np.ones(peaks.size, dtype=bool)
    position = peaks.tolist()
    for j in np.argsort(priority)[::-1].tolist():  # the same sort as scipy's, walked from its end
        if not keep[j]:
            continue
        k = j - 1
        while k >= 0 and position[j] - position[k] < distance:
            keep[k] = False
            k -= 1
        k = j + 1
        while k < len(position) and position[k] - position[j] < distance:
            keep[k] = False
            k += 1
    return keep


__all__ = ["find_peaks", "local_maxima"]
