"""Data-quality gates of a landing: records unfit for assessment are refused, with the reason named.

A landing's struts are assessed from the gear and fuselage records around its touchdown
(``gearmon.analyze``). Before an assessment is kept, :func:`check_landing` looks at the records
themselves; each gate that fails gives a landing note beginning ``data quality:`` (text and JSON) and
marks every strut it concerns not assessable with that reason, so nothing unfit enters a fleet track:

* **clock backwards**: within the landing's boot segment a stream's autopilot clock steps back by
  more than ``BACKWARD_TOLERANCE`` and the step's span overlaps the landing's window (from
  ``WINDOW_BEFORE`` before the touchdown to the next touchdown or the segment's end): the records'
  order, and so every interval, is unknown;
* **gap**: an accelerometer stream used by a strut (or the CG IMU) has no sample for longer than
  ``GAP_FACTOR`` of its median interval (and at least ``GAP_MIN``) inside the record window;
* **noise**: the accelerometer's white-noise level over the landing's record (:func:`noise_level`,
  from the sample-to-sample differences, robust to the impact) is more than ``NOISE_FACTOR`` times
  the airframe's ``noise_rms``.

Gates on saturation (clipped values) and on a fuselage record inconsistent with the gear record are
not here yet (issue 13 lists them).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from gearmon.errors import AirframeError
from gearmon.landing import DEFAULT_DURATION

if TYPE_CHECKING:  # gearmon.analyze imports this module
    from gearmon.airframe import Airframe
    from gearmon.analyze import StrutResult
    from gearmon.detect import Touchdown
    from gearmon.telemetry.readers import LogData

FloatArray = NDArray[np.float64]

#: A clock step back larger than this is a fault (smaller: timestamp jitter). [s]
BACKWARD_TOLERANCE = 0.001
#: The landing's window starts this long before the touchdown. [s]
WINDOW_BEFORE = 2.0
#: A gap is an interval longer than this many median intervals ... [-]
GAP_FACTOR = 10.0
#: ... and longer than this. [s]
GAP_MIN = 0.1
#: Streams slower than this are not checked for gaps (events, heartbeats). [Hz]
GAP_RATE_MIN = 5.0
#: Noise above this many times the airframe's ``noise_rms`` makes the records unfit. [-]
NOISE_FACTOR = 10.0


def backward_steps(t: FloatArray, tolerance: float = BACKWARD_TOLERANCE) -> list[tuple[int, float, float]]:
    """Where a clock in record order steps back: (index of the later record, time before, time after). [-, s, s]"""
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        return []
    d = np.diff(t)
    where = np.flatnonzero(np.isfinite(d) & (d < -tolerance))
    return [(int(i) + 1, float(t[i]), float(t[i + 1])) for i in where]


def longest_gap(t: FloatArray, start: float, stop: float) -> tuple[float, float]:
    """The longest interval between consecutive samples (sorted) touching ``[start, stop]``: (length, its start). [s]"""
    t = np.sort(np.asarray(t, dtype=float)[np.isfinite(t)])
    if t.size < 2:
        return 0.0, math.nan
    lo = max(int(np.searchsorted(t, start)) - 1, 0)
    hi = min(int(np.searchsorted(t, stop, side="right")) + 1, t.size)
    seg = t[lo:hi]
    if seg.size < 2:
        return 0.0, math.nan
    d = np.diff(seg)
    k = int(np.argmax(d))
    return float(d[k]), float(seg[k])


#: Normal consistency of the median absolute value: sigma = MAD_TO_SIGMA * median(|x|) for N(0, sigma). [-]
MAD_TO_SIGMA = 1.482602218505602


def noise_level(t: FloatArray, x: FloatArray, start: float, stop: float) -> float:
    """White-noise 1-sigma of ``x`` over ``[start, stop]`` from its sample-to-sample differences (NaN under 8 samples).

    White noise of 1-sigma ``s`` gives differences of 1-sigma ``s sqrt 2``; a motion sampled well
    above its bandwidth barely changes between samples, and the median of the absolute differences
    (times ``MAD_TO_SIGMA``) ignores the few samples of an impact. [units of x]
    """
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    sel = (t >= start) & (t <= stop) & np.isfinite(x)
    if int(sel.sum()) < 8:
        return math.nan
    order = np.argsort(t[sel])
    d = np.diff(x[sel][order])
    return float(MAD_TO_SIGMA * np.median(np.abs(d)) / math.sqrt(2.0))


def _refused(result: StrutResult, reason: str) -> StrutResult:
    from gearmon.analyze import StrutResult
    from gearmon.assess import StrutAssessment

    a = result.assessment
    return StrutResult(
        StrutAssessment(name=a.name, assessable=False, reason=reason, fc=a.fc),
        "NOT ASSESSED",
        contact_time=result.contact_time,
        frequency_nominal=result.frequency_nominal,
        rate=result.rate,
        fuselage_source=result.fuselage_source,
    )


def _segment_times(log: LogData, segment: int) -> dict[str, FloatArray]:
    """Each stream's clock in record order, within one boot segment. [s]"""
    out = {}
    for name, stream in log.streams.items():
        t = np.asarray(stream.t, dtype=float)
        if stream.segment.size == t.size:
            t = t[np.asarray(stream.segment) == segment]
        out[name] = t
    return out


def clock_fault(log: LogData, td: Touchdown, until: float) -> str | None:
    """The landing note when a stream's clock steps back within the landing's window, else None.

    Checked before any strut is assessed: with the records' order unknown there is nothing to assess
    (and an identification of such records may take long to fail).

    Parameters
    ----------
    log : LogData
        The log.
    td : Touchdown
        The landing's touchdown (its ``time`` [s] and boot ``segment``).
    until : float
        End of the landing's window. [s]
    """
    start, stop = td.time - WINDOW_BEFORE, until
    for name, t in sorted(_segment_times(log, td.segment).items()):
        # the step's span [after, before] overlaps the landing's window
        steps = [(before, after) for _, before, after in backward_steps(t) if after <= stop and before >= start]
        if steps:
            before, after = steps[0]
            return (
                f"data quality: the clock goes back {before - after:.3f} s at t = {before:.3f} s ({name}); "
                "the records' order is unknown, no strut assessed"
            )
    return None


def _not_assessed(airframe: Airframe, reason: str) -> tuple[StrutResult, ...]:
    from gearmon.analyze import StrutResult
    from gearmon.assess import StrutAssessment

    out = []
    for strut in airframe.struts:
        fc = float(airframe.quarter_car(strut).fc)
        out.append(StrutResult(StrutAssessment(name=strut.name, assessable=False, reason=reason, fc=fc), "NOT ASSESSED"))
    return tuple(out)


def check_landing(
    log: LogData,
    airframe: Airframe,
    td: Touchdown,
    until: float,
    struts: Sequence[StrutResult],
    *,
    clock: str | None = None,
) -> tuple[tuple[StrutResult, ...], tuple[str, ...]]:
    """The landing's struts with those whose records fail a gate refused, and the landing notes saying why.

    Parameters
    ----------
    log : LogData
        The log.
    airframe : Airframe
        Its airframe (``noise_rms``, the struts' streams).
    td : Touchdown
        The landing's touchdown (its ``time`` [s] and boot ``segment``).
    until : float
        End of the landing's window: the next touchdown or the segment's end. [s]
    struts : sequence of StrutResult
        The struts as assessed.
    clock : str, optional
        :func:`clock_fault`'s note, when the struts were not assessed for it: every strut of the
        airframe is then NOT ASSESSED with it.

    Returns
    -------
    tuple of StrutResult, tuple of str
        The struts (unchanged when every gate passes) and the notes (``data quality: ...``).
    """
    from gearmon.analyze import gear_stream
    from gearmon.telemetry.records import StreamSpec

    clock = clock if clock is not None else clock_fault(log, td, until)
    if clock is not None:
        why = clock.removesuffix(", no strut assessed")
        refused = tuple(_refused(s, why) for s in struts) if struts else _not_assessed(airframe, why)
        return refused, (clock,)
    stop = until
    notes: list[str] = []
    out: list[StrutResult] = []
    limit = NOISE_FACTOR * airframe.noise_rms
    for result in struts:
        reason: str | None = None
        try:
            strut = airframe.strut(result.assessment.name)
        except AirframeError:  # a strut the airframe does not name: nothing to check
            out.append(result)
            continue
        if not strut.gear_stream:  # no gear accelerometer (identified from the CG IMU): nothing to check here
            out.append(result)
            continue
        spec = StreamSpec.parse(strut.gear_stream, strut.gear_rate or 1.0)
        gear = gear_stream(log, spec, td.segment)
        if gear is not None:
            t, x, rate = gear
            gap, at = longest_gap(t, td.time - WINDOW_BEFORE, min(td.time + DEFAULT_DURATION, stop))
            if rate >= GAP_RATE_MIN and gap > max(GAP_FACTOR / rate, GAP_MIN):
                reason = f"a gap of {gap:.3f} s at t = {at:.3f} s in {spec}"
            noise = noise_level(t, x, td.time - WINDOW_BEFORE, min(td.time + DEFAULT_DURATION, stop))
            if reason is None and math.isfinite(noise) and limit > 0 and noise > limit:
                reason = (
                    f"accelerometer noise {noise:.3g} m/s^2 RMS in {spec} over the landing, "
                    f"{noise / airframe.noise_rms:.0f} times the airframe's {airframe.noise_rms:g} m/s^2 "
                    f"(limit {NOISE_FACTOR:g} times)"
                )
        if reason is None:
            out.append(result)
            continue
        notes.append(f"data quality: {result.assessment.name}: {reason}; not assessed")
        out.append(_refused(result, f"data quality: {reason}"))
    return tuple(out), tuple(notes)


__all__ = ["backward_steps", "check_landing", "clock_fault", "longest_gap", "noise_level"]
