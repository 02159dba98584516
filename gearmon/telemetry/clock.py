"""The autopilot clock of a log: boot segments (reboots), clock gaps and the time of unclocked records.

:class:`_Clock` holds the byte offset [bytes] and autopilot time [s] of every record that carries a
time, in file order. From them it finds the reboots (a drop of more than ``REBOOT_DROP`` [s] that
``REBOOT_CONFIRM`` [-] entries confirm), gives each record its boot segment [-], lends records
without a time that of the nearest preceding one [s], and sums the duration [s] with warnings for
reboots and gaps over ``GAP`` [s]. Shared by the tlog and DataFlash readers.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from gearmon.core.arrays import FloatArray
from gearmon.telemetry.logdata import MAX_LISTED

#: A drop of the autopilot clock by more than this starts a new segment (a reboot). [s]
REBOOT_DROP = 1.0
#: A drop counts as a reboot only if this many clock entries from it all stay below the old peak. [-]
REBOOT_CONFIRM = 50
#: A forward jump of the autopilot clock by more than this within a segment is reported as a gap. [s]
GAP = 5.0


class _Clock:
    """File-order autopilot clock: (byte offset, time) of every record carrying a time."""

    def __init__(self, offsets: NDArray[np.int64], times: FloatArray, ordered: bool = False) -> None:
        order = slice(None) if ordered else np.argsort(offsets, kind="stable")
        self.offsets = offsets[order]
        self.times = times[order]
        self.boundaries = self._reboots()

    def _reboots(self) -> NDArray[np.int64]:
        """Offsets where the clock restarts: a drop by more than REBOOT_DROP that the next records confirm."""
        times = self.times
        if times.size < 2:
            return np.zeros(0, dtype=np.int64)
        out: list[int] = []
        start, search = 0, 1
        while search < times.size:
            peak = np.maximum.accumulate(times[start:])
            drops = np.flatnonzero(times[start + 1 :] < peak[:-1] - REBOOT_DROP) + start + 1
            found = -1
            for i in drops[drops >= search].tolist():
                # a reboot, not a burst of late messages: the clock stays down for the next entries
                if np.all(times[i : i + REBOOT_CONFIRM] < peak[i - 1 - start] - REBOOT_DROP):
                    found = i
                    break
            if found < 0:
                break
            out.append(int(self.offsets[found]))
            start, search = found, found + 1
        return np.asarray(out, dtype=np.int64)

    def segment(self, offsets: NDArray[np.int64]) -> NDArray[np.int64]:
        return np.searchsorted(self.boundaries, offsets, side="right").astype(np.int64)

    def fill(self, offsets: NDArray[np.int64]) -> FloatArray:
        """Time of the nearest preceding clocked record, NaN before the first."""
        index = np.searchsorted(self.offsets, offsets, side="right") - 1
        out = self.times[np.clip(index, 0, None)] if self.times.size else np.full(offsets.shape, np.nan)
        return np.where(index >= 0, out, np.nan)

    def duration_and_warnings(self) -> tuple[float, list[str]]:
        if self.times.size == 0:
            return 0.0, []
        seg = self.segment(self.offsets)
        warnings: list[str] = []
        duration = 0.0
        gaps: list[str] = []
        for k in range(int(seg.max()) + 1):
            t = self.times[seg == k]
            duration += float(t.max() - t.min())
            order = np.sort(t)
            jumps = np.flatnonzero(np.diff(order) > GAP)
            gaps += [f"{order[j + 1] - order[j]:.1f} s at t = {order[j]:.1f} s (segment {k})" for j in jumps.tolist()]
            if k:
                warnings.append(f"autopilot reboot: the clock restarts at t = {t.min():.3f} s (segment {k})")
        if gaps:
            more = f" and {len(gaps) - MAX_LISTED} more" if len(gaps) > MAX_LISTED else ""
            warnings.append(f"autopilot clock gaps over {GAP:g} s: {'; '.join(gaps[:MAX_LISTED])}{more}")
        return duration, warnings
