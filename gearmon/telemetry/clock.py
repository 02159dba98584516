"""The autopilot clock of a log: boot segments (reboots), clock gaps and the time of unclocked records.

:class:`_Clock` holds the byte offset [bytes] and autopilot time [s] of every record that carries a
time, in file order. From them it finds the reboots (a drop of more than ``REBOOT_DROP`` [s] that
``REBOOT_CONFIRM`` [-] entries confirm), gives each record its boot segment [-], lends records
without a time that of the nearest preceding one [s], and sums the duration [s] with warnings for
reboots and gaps over ``GAP`` [s]. Shared by the tlog and DataFlash readers.
"""

from __future__ import annotations

from typing import cast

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


#: The reboot search runs over chunks of this many clock entries. [-]
_REBOOT_CHUNK = 1 << 16


class _Clock:
    """File-order autopilot clock: (byte offset, time) of every record carrying a time."""

    def __init__(self, offsets: NDArray[np.int64], times: FloatArray, ordered: bool = False) -> None:
        order = slice(None) if ordered else np.argsort(offsets, kind="stable")
        self.offsets = offsets[order]
        self.times = times[order]
        self.boundaries = self._reboots()

    def _reboots(self) -> NDArray[np.int64]:
        """Offsets where the clock restarts: a drop by more than REBOOT_DROP that the next records confirm."""
        out: list[int] = []
        start, search = 0, 1
        while search < self.times.size:
            found = self._next_reboot(start, search)
            if found < 0:
                break
            out.append(int(self.offsets[found]))
            start, search = found, found + 1
        return np.asarray(out, dtype=np.int64)

    def _next_reboot(self, start: int, search: int) -> int:
        """The first entry from ``search`` on that lies more than REBOOT_DROP below the clock's peak
        since ``start``, the next REBOOT_CONFIRM entries too; -1 if none. The peak is carried
        chunk by chunk (``_REBOOT_CHUNK`` entries): no whole-log temporaries, and the search ends
        at the reboot found (linear in the log, however many reboots). [-]"""
        times = self.times
        n = times.size
        carry = -np.inf
        at = start
        while at < n:
            end = min(at + _REBOOT_CHUNK, n)
            peak = np.maximum(np.maximum.accumulate(times[at:end]), carry)  # peak[j]: max of times[start .. at + j]
            hi = min(end + 1, n)
            for j in np.flatnonzero(times[at + 1 : hi] < peak[: hi - at - 1] - REBOOT_DROP).tolist():
                i = at + 1 + j
                # a reboot, not a burst of late messages: the clock stays down for the next entries
                if i >= search and np.all(times[i : i + REBOOT_CONFIRM] < peak[j] - REBOOT_DROP):
                    return i
            carry = float(peak[-1])
            at = end
        return -1

    def forget_times(self) -> None:
        """Let the clocked records' offsets and times go, keeping the reboots: :meth:`segment` still
        works, :meth:`fill` and :meth:`duration_and_warnings` see no clock (the working set)."""
        self.offsets = self.offsets[:0].copy()
        self.times = self.times[:0].copy()

    def segment(self, offsets: NDArray[np.int64]) -> NDArray[np.int64]:
        """The boot segment of each record at ``offsets`` [bytes], in the narrowest signed integer
        type that holds the segment count (8-bit below 127 reboots: an eighth of int64's memory). [-]"""
        count = self.boundaries.size + 1
        kind = next(k for k in (np.int8, np.int16, np.int32, np.int64) if count <= np.iinfo(k).max)
        return cast(NDArray[np.int64], np.searchsorted(self.boundaries, offsets, side="right").astype(kind))

    def fill(self, offsets: NDArray[np.int64]) -> FloatArray:
        """Time of the nearest preceding clocked record, NaN before the first."""
        index = np.searchsorted(self.offsets, offsets, side="right") - 1
        out = self.times[np.clip(index, 0, None)] if self.times.size else np.full(offsets.shape, np.nan)
        return np.where(index >= 0, out, np.nan)

    def duration_and_warnings(self, in_place: bool = False) -> tuple[float, list[str]]:
        """The duration [s] (the sum of the segments' spans) and the reboot and gap warnings; with
        ``in_place`` each segment's times are sorted where they are (no copy: the working set),
        which leaves the clock for :meth:`segment` only."""
        if self.times.size == 0:
            return 0.0, []
        # the offsets are in file order: each segment is one slice of the entries
        cuts = np.concatenate([[0], np.searchsorted(self.offsets, self.boundaries, side="left"), [self.times.size]])
        warnings: list[str] = []
        duration = 0.0
        gaps: list[str] = []
        for k in range(cuts.size - 1):
            t = self.times[int(cuts[k]) : int(cuts[k + 1])]
            duration += float(t.max() - t.min())
            if in_place:
                t.sort()
            order = t if in_place else np.sort(t)
            jumps = np.concatenate(
                [
                    np.flatnonzero(np.diff(order[a : a + _REBOOT_CHUNK + 1]) > GAP) + a
                    for a in range(0, max(order.size - 1, 1), _REBOOT_CHUNK)
                ]
            )
            gaps += [f"{order[j + 1] - order[j]:.1f} s at t = {order[j]:.1f} s (segment {k})" for j in jumps.tolist()]
            if k:
                warnings.append(f"autopilot reboot: the clock restarts at t = {t.min():.3f} s (segment {k})")
        if gaps:
            more = f" and {len(gaps) - MAX_LISTED} more" if len(gaps) > MAX_LISTED else ""
            warnings.append(f"autopilot clock gaps over {GAP:g} s: {'; '.join(gaps[:MAX_LISTED])}{more}")
        return duration, warnings
