"""Every touchdown in a flight: the physical impact, confirmed by the events the log carries.

Input is one boot segment's :class:`FlightSignals` (SI, autopilot clock): the CG vertical load
factor, the height above home, the events (land complete, arm, disarm) and the armed spans.

The method, step by step:

1. **Flights.** The armed spans (the whole segment when the log says nothing of arming). A span
   whose height never rises ``LIFTOFF_HEIGHT`` above its lowest value never left the ground: an
   arm/disarm cycle on the ground is not a landing.
2. **Anchors.** Each land-complete event inside a flight (ArduPilot EV 18, EV 17 when no 18 follows,
   STATUSTEXT "Land complete", EXTENDED_SYS_STATE / ULog vehicle_land_detected turning to landed), and
   the disarm ending a flight that has no such event. The vehicle is on the ground at the anchor,
   the land detectors report some seconds after the touchdown (``docs/analyze.md``).
3. **Settling.** Looking back from an anchor, the touchdown is where the height last came within
   ``HEIGHT_SETTLE`` of its level at the anchor (the height stops falling at the ground).
4. **Impact.** Within ``IMPACT_BEFORE`` / ``IMPACT_AFTER`` of the settling time (and before the
   anchor), the largest load-factor deviation from its running mean, if it reaches ``IMPACT_MIN``;
   on an IMU of ``SIGNATURE_RATE`` or more, a larger peak within ``BOUNCE_GAP`` before it, where
   the height was within ``HEIGHT_SETTLE`` of its lowest up to the anchor, is the first contact
   (a bounce: JSBSim's pa28 climbs a metre off its first impact, and the height settles only
   after the window). The touchdown is the impact's onset
   (:func:`impact_onset`: the first sample of the rise that leads to the peak, off the noise).
   Otherwise (a slow IMU, a soft landing) the settling time stands.
5. **Touchdowns without events** (a touch-and-go, a log without land detector), from the signature
   alone, on an IMU of ``SIGNATURE_RATE`` or more: an impact of at least ``SIGNATURE_MIN`` inside an
   armed flight, the height falling at ``DESCENT_MIN`` or more just before it, within
   ``SIGNATURE_HEIGHT`` of the flight's lowest height, and then holding within ``HEIGHT_SETTLE`` for
   ``GROUND_HOLD`` (on the ground, rolling). **At the log's end**: in a flight that is still armed
   when the log ends, with no land event after the impact, an impact at the end of a descent after
   which the height holds within ``HEIGHT_SETTLE`` until the log ends (at least ``GROUND_HOLD``, from
   at most ``END_SETTLE`` after the impact) is a landing wherever its level is: the height may have
   drifted from the flight's lowest (a baro over minutes), above it or below; it
   carries the note :data:`UNCONFIRMED_NOTE`, as does every landing no event confirms.
6. **Bounces.** Touchdowns less than ``BOUNCE_GAP`` apart are one landing; its time is the first
   contact, the later ones are its bounces.
7. A landing after which the height rises ``LIFTOFF_HEIGHT`` again within the same flight is a
   touch-and-go.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.peaks import find_peaks

#: A flight's height must rise this much above its lowest value to count as airborne. [m]
LIFTOFF_HEIGHT = 1.0
#: The height is settled on the ground when within this of its level at the anchor. [m]
HEIGHT_SETTLE = 0.3
#: How far back from an anchor the settling is searched (a disarm may come minutes after). [s]
SETTLE_LOOKBACK = 300.0
#: The anchor's ground level is the median height over this span just before it. [s]
LEVEL_SPAN = 0.5
#: The impact is searched from this long before to this long after the settling time. [s]
IMPACT_BEFORE = 1.0
IMPACT_AFTER = 1.5
#: An impact refines the touchdown time when its load-factor deviation reaches this. [g]
IMPACT_MIN = 0.15
#: The touchdown is the impact's onset (:func:`impact_onset`): back from the peak, within
#: ``ONSET_SPAN``, while the deviation exceeds this fraction of the peak's, then on along the rise
#: while the deviation keeps falling and stays above the noise. [-], [s]
ONSET_FRACTION = 0.2
ONSET_SPAN = 0.5
#: The noise of the deviation: this many of its standard deviations over the ``REFERENCE_SPAN``
#: before the onset search (from its median), at least ``ONSET_FLOOR`` (SCALED_IMU's 1 mG step). [-], [g]
ONSET_NOISE_FACTOR = 3.0
ONSET_FLOOR = 0.001
_HALF_NORMAL_MEDIAN = 0.6745
#: A touchdown found from the signature alone needs a deviation of at least this. [g]
SIGNATURE_MIN = 0.3
#: ... the height falling at least this fast over ``DESCENT_SPAN`` before the impact. [m/s]
DESCENT_MIN = 0.2
DESCENT_SPAN = (2.0, 0.2)
#: ... the height within this of the flight's lowest height ... [m]
SIGNATURE_HEIGHT = 1.5
#: ... then holding (on the ground) this long after the impact, from 0.2 s after it. [s]
GROUND_HOLD = 1.0
#: At the log's end the height may settle for this long after the impact before it holds (a
#: barometer's step as the rotor wash on the ground stops, the strut's rebound). [s]
END_SETTLE = 2.0
#: The signature needs an IMU at least this fast (slower ones alias the impact into noise). [Hz]
SIGNATURE_RATE = 20.0
#: The load-factor reference is the mean over this span before each sample. [s]
REFERENCE_SPAN = 2.0
#: Touchdowns closer than this are one landing (bounces). [s]
BOUNCE_GAP = 5.0
#: Impacts whose onsets are closer than this are one impact. [s]
IMPACT_MERGE = 0.5
#: Peaks of the load-factor deviation closer than this are one peak. [s]
PEAK_SPACING = 0.3
#: The note of a landing that no land event or disarm confirms (found from the signature alone).
UNCONFIRMED_NOTE = (
    "no land event or disarm confirms this landing: found from the impact at the end of the descent, "
    "the height then holding at ground level"
)


@dataclass(frozen=True)
class Event:
    """Something the autopilot reported.

    Attributes
    ----------
    time : float
        Autopilot clock. [s]
    kind : str
        ``"land"`` (land complete), ``"arm"`` or ``"disarm"``.
    source : str
        Where it comes from, e.g. ``"EV 18"``, ``"STATUSTEXT 'Land complete'"``.
    """

    time: float
    kind: str
    source: str


@dataclass(frozen=True)
class FlightSignals:
    """What the detector reads from one boot segment of a log (SI units, autopilot clock).

    Attributes
    ----------
    segment : int
        Boot segment number (0 until the first reboot).
    start, end : float
        Span of the segment's clock. [s]
    t_load, load_factor : numpy.ndarray
        CG vertical load factor (1 at rest, up positive) and its times; may be empty. [s], [g]
    t_height, height : numpy.ndarray
        Height above home, up positive, and its times; may be empty. [s], [m]
    events : tuple of Event
        Land-complete, arm and disarm events, in time order.
    armed : tuple of (float, float) or None
        Armed spans; None when the log says nothing of arming. [s]
    sources : tuple of str
        Which log streams gave the load factor and the height (for reports).
    t_climb, climb : numpy.ndarray
        The log's own vertical speed, up positive, and its times; may be empty. [s], [m/s]
    climb_source : str
        The stream and field of ``climb`` (``"GLOBAL_POSITION_INT.vz"``), empty without one.
    height_source : str
        The stream and field of ``height`` (``"CTUN.Alt"``), empty without one.
    """

    segment: int
    start: float
    end: float
    t_load: FloatArray
    load_factor: FloatArray
    t_height: FloatArray
    height: FloatArray
    events: tuple[Event, ...] = ()
    armed: tuple[tuple[float, float], ...] | None = None
    sources: tuple[str, ...] = ()
    t_climb: FloatArray = field(default_factory=lambda: np.zeros(0))
    climb: FloatArray = field(default_factory=lambda: np.zeros(0))
    climb_source: str = ""
    height_source: str = ""


@dataclass(frozen=True)
class Touchdown:
    """One landing.

    Attributes
    ----------
    time : float
        First contact, autopilot clock. [s]
    segment : int
        Boot segment.
    method : str
        ``"impact"`` (the load factor's impact), or ``"height"`` (the height settling; no impact visible).
    confirmed_by : tuple of str
        The events and signatures that found it.
    bounces : tuple of float
        Times of later contacts of the same landing. [s]
    touch_and_go : bool
        The vehicle climbed away again without disarming.
    notes : tuple of str
        What the reader of the result should know (:data:`UNCONFIRMED_NOTE`).
    """

    time: float
    segment: int
    method: str
    confirmed_by: tuple[str, ...] = ()
    bounces: tuple[float, ...] = field(default_factory=tuple)
    touch_and_go: bool = False
    notes: tuple[str, ...] = ()


Flight = tuple[float, float, bool]


def _window(t: FloatArray, t0: float, t1: float) -> slice:
    """The samples of the sorted times ``t`` in ``[t0, t1]``, as a slice (``(t >= t0) & (t <= t1)``)."""
    return slice(int(np.searchsorted(t, t0, "left")), int(np.searchsorted(t, t1, "right")))


class _Segment:
    """One segment's signals with what every landing reads, computed once (module notes, and
    the detector's cost: linear in the log, every per-landing window found by ``searchsorted``).

    ``t_height`` and ``height`` in time order (stable); the IMU clock's median interval ``dt``
    [s]; the load-factor deviation ``dev`` [g]; the height's running extremes from each sample to
    the end (``tail_max``, ``tail_min`` [m]) and its maxima over blocks of ``BLOCK`` samples.
    """

    BLOCK = 256

    def __init__(self, sig: FlightSignals) -> None:
        self.sig = sig
        t_h, h = sig.t_height, sig.height
        if t_h.size > 1 and not bool(np.all(t_h[1:] >= t_h[:-1])):
            order = np.argsort(t_h, kind="stable")
            t_h, h = t_h[order], h[order]
        self.t_h, self.h = t_h, h
        self.t = sig.t_load
        self.dt = float(np.median(np.diff(self.t))) if self.t.size > 1 else math.nan
        self.fast = self.t.size > 2 and 1.0 / self.dt >= SIGNATURE_RATE
        self.dev = _deviation(sig)
        if h.size:
            self.tail_max = np.maximum.accumulate(h[::-1])[::-1]
            self.tail_min = np.minimum.accumulate(h[::-1])[::-1]
            pad = -(-h.size // self.BLOCK) * self.BLOCK - h.size
            self.block_max = np.fmax.reduce(np.concatenate([h, np.full(pad, -np.inf)]).reshape(-1, self.BLOCK), axis=1)

    def height_window(self, t0: float, t1: float) -> slice:
        """The height samples in ``[t0, t1]``. [s]"""
        return _window(self.t_h, t0, t1)

    def height_at(self, t: float) -> float:
        """The height at ``t``, linearly interpolated. [m]"""
        return float(np.interp(t, self.t_h, self.h))

    def any_above(self, w: slice, level: float) -> bool:
        """Whether some height sample of the window ``w`` exceeds ``level`` [m]: whole blocks by
        their maxima, the partial blocks at the ends sample by sample."""
        lo, hi = w.start, w.stop
        if hi - lo <= 2 * self.BLOCK:
            return bool(np.any(self.h[lo:hi] > level))
        b0, b1 = -(-lo // self.BLOCK), hi // self.BLOCK
        return bool(
            np.any(self.h[lo : b0 * self.BLOCK] > level)
            or np.any(self.block_max[b0:b1] > level)
            or np.any(self.h[b1 * self.BLOCK : hi] > level)
        )


def _flights(seg: _Segment) -> list[Flight]:
    """(start, end, ends with a disarm) of every span that left the ground."""
    sig = seg.sig
    spans = [(sig.start, sig.end, False)] if sig.armed is None else [(a, b, b < sig.end) for a, b in sig.armed]
    out = []
    for a, b, disarmed in spans:
        w = seg.height_window(a, b)
        if seg.h.size == 0:
            out.append((a, b, disarmed))  # no height: the events alone decide
        elif w.stop - w.start >= 2 and float(np.ptp(seg.h[w])) > LIFTOFF_HEIGHT:
            out.append((a, b, disarmed))
    return out


def _settle(seg: _Segment, anchor: float, not_before: float) -> float | None:
    """Where the height last came within ``HEIGHT_SETTLE`` of its level at ``anchor``. [s]"""
    t, h = seg.t_h, seg.h
    near = seg.height_window(anchor - LEVEL_SPAN, anchor)
    if near.start >= near.stop:
        if near.stop == 0:  # no sample at or before the anchor
            return None
        level = float(h[near.stop - 1])
    else:
        level = float(np.median(h[near]))
    m = seg.height_window(max(anchor - SETTLE_LOOKBACK, not_before), anchor)
    if m.start >= m.stop:
        return None
    outside = np.flatnonzero(np.abs(h[m] - level) > HEIGHT_SETTLE)
    if outside.size == 0:
        return float(t[m.start])
    last = m.start + int(outside[-1])
    return float(t[min(last + 1, m.stop - 1)])


def _deviation(sig: FlightSignals) -> FloatArray:
    """Load-factor deviation from its running mean over the preceding ``REFERENCE_SPAN``. [g]"""
    t, n = sig.t_load, sig.load_factor
    if n.size == 0:
        return np.zeros(0)
    c = np.concatenate([[0.0], np.cumsum(n)])
    lo = np.searchsorted(t, t - REFERENCE_SPAN)
    hi = np.arange(t.size)
    count = hi - lo
    ref = np.where(count > 0, (c[hi] - c[lo]) / np.maximum(count, 1), n)
    return np.asarray(np.abs(n - ref))


def _impact(seg: _Segment, t0: float, t1: float) -> int | None:
    """The impact in ``[t0, t1]``: the sample of the largest deviation, if it reaches ``IMPACT_MIN``. [-]"""
    m = _window(seg.t, t0, t1)
    if m.start >= m.stop:
        return None
    d = seg.dev[m]
    if float(np.max(d)) < IMPACT_MIN:
        return None
    return m.start + int(np.argmax(d))


def _first_contact(seg: _Segment, i: int, anchor: float) -> int:
    """The landing's first impact: the earliest peak larger than impact ``i``'s within ``BOUNCE_GAP``
    before it, at a height within ``HEIGHT_SETTLE`` of the lowest up to the anchor; ``i`` itself if
    there is none. [-]"""
    t, dev = seg.t, seg.dev
    lo = int(np.searchsorted(t, t[i] - BOUNCE_GAP))
    near = seg.height_window(float(t[lo]), max(anchor, float(t[i])))
    if lo >= i or near.stop - near.start < 2:
        return i
    floor = float(np.min(seg.h[near]))
    peaks = find_peaks(dev[lo:i], height=float(dev[i]) * (1.0 + 1e-9), distance=max(1, int(PEAK_SPACING / seg.dt)))
    for k in (peaks + lo).tolist():
        if seg.height_at(float(t[k])) - floor <= HEIGHT_SETTLE:
            return int(k)
    return i


def impact_onset(t: FloatArray, dev: FloatArray, i: int) -> float:
    """The first contact of the impact peaking at sample ``i``. [s]

    Two walks back from the peak, within ``ONSET_SPAN``: first while the deviation stays above
    ``ONSET_FRACTION`` of the peak's, bridging a single sample below (an aliased impact: at 50 Hz
    a spike, a sample near the mean, then the peak); then on along the rise while the deviation
    keeps falling and stays above the noise (a smooth rise that starts far below the fraction:
    a nose wheel's shock through its strut). The noise is
    ``ONSET_NOISE_FACTOR`` standard deviations of the deviation over the ``REFERENCE_SPAN``
    before the span (from its median), at least ``ONSET_FLOOR``. The onset is the first sample of the rise off the noise: on a
    noise-free record, the first sample that moved.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times of the load factor. [s]
    dev : numpy.ndarray
        Load-factor deviation from its running mean (:func:`_deviation`). [g]
    i : int
        Index of the impact's peak. [-]
    """
    lo = int(np.searchsorted(t, t[i] - ONSET_SPAN))
    ref = dev[int(np.searchsorted(t, t[lo] - REFERENCE_SPAN)) : lo]
    # the noise's standard deviation from the median deviation (|N(0, s)| has median 0.674 s): an
    # impact just before, inside the reference span, does not raise it
    noise = max(ONSET_NOISE_FACTOR * float(np.median(ref)) / _HALF_NORMAL_MEDIAN if ref.size else 0.0, ONSET_FLOOR)
    level = ONSET_FRACTION * float(dev[i])
    j = i
    while j > lo:
        if dev[j - 1] > level:
            j -= 1
        elif j - 2 >= lo and dev[j - 2] > level:
            j -= 2
        else:
            break
    while j > lo and noise < dev[j - 1] < dev[j]:
        j -= 1
    return float(t[j])


def _climb(seg: _Segment, t0: float, t1: float) -> float:
    """Mean climb rate between two times from the height samples (NaN without two samples). [m/s]"""
    m = seg.height_window(t0, t1)
    if m.stop - m.start < 2:
        return math.nan
    tt, hh = seg.t_h[m], seg.h[m]
    return float((hh[-1] - hh[0]) / (tt[-1] - tt[0])) if tt[-1] > tt[0] else math.nan


def _land_anchors(events: Sequence[Event]) -> list[Event]:
    """The land events, dropping a "maybe" (EV 17) that a land-complete confirms within 3 s (one
    sorted pass: the first confirming event at or after each EV 17 decides)."""
    lands = [e for e in events if e.kind == "land"]
    confirm = np.sort(np.array([f.time for f in lands if f.source != "EV 17" and math.isfinite(f.time)], dtype=float))
    out = []
    for e in lands:
        if e.source == "EV 17" and confirm.size:
            j = int(np.searchsorted(confirm, e.time, "left"))
            if j < confirm.size and 0 <= confirm[j] - e.time <= 3.0:
                continue
        out.append(e)
    return out


class _Times:
    """A growing set of times [s] that answers "is one of you in ``[t0, t1]``" by bisection."""

    def __init__(self, times: Sequence[float]) -> None:
        self.sorted = sorted(t for t in times if not math.isnan(t))

    def add(self, t: float) -> None:
        bisect.insort(self.sorted, t)

    def any_in(self, t0: float, t1: float) -> bool:
        j = bisect.bisect_left(self.sorted, t0)
        return j < len(self.sorted) and self.sorted[j] <= t1


class _Flights:
    """The flights, and which one holds a time: ``f[0] - margin <= t <= f[1] + margin``, the first
    in order; by bisection when the flights are in time order and apart, else by a scan."""

    def __init__(self, flights: Sequence[Flight], margin: float) -> None:
        self.flights = list(flights)
        self.lo = [f[0] - margin for f in self.flights]
        self.hi = [f[1] + margin for f in self.flights]
        self.ordered = all(a <= b for a, b in zip(self.lo, self.lo[1:])) and all(a <= b for a, b in zip(self.hi, self.hi[1:]))

    def of(self, t: float) -> Flight | None:
        if not self.ordered:
            return next((f for f, a, b in zip(self.flights, self.lo, self.hi) if a <= t <= b), None)
        j = bisect.bisect_left(self.hi, t)
        return self.flights[j] if j < len(self.flights) and self.lo[j] <= t else None


def find_touchdowns(sig: FlightSignals) -> list[Touchdown]:
    """Every touchdown of a boot segment, in time order (see the module notes for the method).

    Parameters
    ----------
    sig : FlightSignals
        The segment's signals.
    """
    seg = _Segment(sig)
    flights = _Flights(_flights(seg), 1.0)
    # (time, method, source)
    found: list[tuple[float, str, str]] = []

    anchors = [(e.time, e.source) for e in _land_anchors(sig.events) if math.isfinite(e.time)]
    known = _Times([t for t, _ in anchors])
    for a, b, disarmed in flights.flights:
        if disarmed and not known.any_in(a, b + 1.0):
            anchors.append((b, "disarm"))
            known.add(b)
    for anchor, source in sorted(anchors):
        flight = flights.of(anchor)
        if flight is None:
            continue  # a land event on the ground (e.g. after a ground arm cycle)
        settle = _settle(seg, anchor, flight[0]) if seg.h.size else None
        if settle is None:
            t0, t1 = anchor - 4.0, anchor
            settle_time = anchor
        else:
            t0, t1 = settle - IMPACT_BEFORE, settle + IMPACT_AFTER
            settle_time = settle
        t1 = min(t1, anchor)
        hit = _impact(seg, t0, t1) if seg.dev.size else None
        if hit is not None:
            if seg.fast and seg.h.size:
                hit = _first_contact(seg, hit, anchor)
            found.append((impact_onset(seg.t, seg.dev, hit), "impact", source))
        else:
            found.append((settle_time, "height", source))

    # the signature alone: strong impacts at the bottom of a descent, then on the ground
    if seg.fast and seg.h.size:
        found += _signature_hits(seg, flights.flights, known)

    found.sort()
    return _group(seg, found, flights)


def _signature_hits(seg: _Segment, flights: Sequence[Flight], anchors: _Times) -> list[tuple[float, str, str]]:
    """Touchdowns from the signature alone (step 5 of the module notes): (onset [s], "impact", "impact")."""
    found: list[tuple[float, str, str]] = []
    # every peak of the deviation (peaks closer than PEAK_SPACING are one), then the checks
    peaks = find_peaks(seg.dev, height=SIGNATURE_MIN, distance=max(1, int(PEAK_SPACING / seg.dt)))
    within = _Flights(flights, 0.0)
    floors: dict[Flight, float] = {}
    for i_peak in peaks:
        t_hit = impact_onset(seg.t, seg.dev, int(i_peak))
        flight = within.of(t_hit)
        if flight is None:
            continue
        climb = _climb(seg, t_hit - DESCENT_SPAN[0], t_hit - DESCENT_SPAN[1])
        if not (climb <= -DESCENT_MIN):
            continue
        if flight not in floors:
            floors[flight] = float(np.min(seg.h[seg.height_window(flight[0], flight[1])]))
        h_hit = seg.height_at(t_hit)
        hold = seg.height_window(t_hit + 0.2, t_hit + 0.2 + GROUND_HOLD)
        holds = hold.stop - hold.start >= 2 and float(np.ptp(seg.h[hold])) <= HEIGHT_SETTLE
        if (holds and h_hit - floors[flight] <= SIGNATURE_HEIGHT) or _holds_to_the_end(seg, flight, t_hit, anchors):
            found.append((t_hit, "impact", "impact"))
    return found


def _group(seg: _Segment, found: list[tuple[float, str, str]], flights: _Flights) -> list[Touchdown]:
    """The touchdowns found, in time order, grouped into landings (steps 6 and 7 of the module notes)."""
    landings: list[list[tuple[float, str, str]]] = []
    for item in found:
        if landings and item[0] - landings[-1][-1][0] < BOUNCE_GAP:
            landings[-1].append(item)
        else:
            landings.append([item])
    out = []
    for group in landings:
        impacts: list[float] = []
        for t_imp in sorted({t for t, method, _ in group if method == "impact"}):
            if not impacts or t_imp - impacts[-1] > IMPACT_MERGE:
                impacts.append(t_imp)
        times = impacts or sorted({t for t, _, _ in group})
        first = times[0]
        bounces = tuple(impacts[1:])
        sources = tuple(dict.fromkeys(s for _, _, s in group))
        flight = flights.of(first)
        touch_and_go = False
        if flight is not None and seg.h.size and all(s == "impact" for s in sources):
            # no land event nor disarm: did it climb away again?
            last = bounces[-1] if bounces else first
            after = slice(int(np.searchsorted(seg.t_h, last, "right")), _window(seg.t_h, last, flight[1]).stop)  # (last, end]
            touch_and_go = after.start < after.stop and seg.any_above(after, seg.height_at(first) + LIFTOFF_HEIGHT)
        out.append(
            Touchdown(
                time=float(first),
                segment=seg.sig.segment,
                method="impact" if impacts else "height",
                confirmed_by=sources,
                bounces=bounces,
                touch_and_go=touch_and_go,
                notes=(UNCONFIRMED_NOTE,) if sources == ("impact",) and not touch_and_go else (),
            )
        )
    return out


def _holds_to_the_end(seg: _Segment, flight: Flight, t_hit: float, anchors: _Times) -> bool:
    """Whether the height holds within ``HEIGHT_SETTLE`` from a sample at most ``END_SETTLE`` after
    ``t_hit`` (0.2 s at the earliest) until the log ends, for at least ``GROUND_HOLD``, in a flight
    still armed then, with no land event after ``t_hit``: at whatever level it holds."""
    if flight[2] or flight[1] < seg.sig.end or anchors.any_in(t_hit, flight[1] + 1.0):
        return False
    first = int(np.searchsorted(seg.t_h, t_hit + 0.2, "left"))
    last = int(np.searchsorted(seg.t_h, t_hit + END_SETTLE, "right"))
    n = seg.h.size
    for j in range(first, min(last, n - 1)):  # the tail's spread from each candidate start, O(1) each
        if float(seg.t_h[-1] - seg.t_h[j]) < GROUND_HOLD:
            return False
        if float(seg.tail_max[j] - seg.tail_min[j]) <= HEIGHT_SETTLE:
            return True
    return False
