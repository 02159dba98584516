"""Data-quality gates of a landing: records unfit for assessment are refused, with the reason named.

A landing's struts are assessed from the gear and fuselage records around its touchdown
(``gearmon.pipeline.analyze``). Before an assessment is kept, :func:`check_landing` looks at the records
themselves; each gate that fails gives a landing note beginning ``data quality:`` (text and JSON) and
marks every strut it concerns not assessable with that reason, so nothing unfit enters a fleet track:

* **clock backwards**: within the landing's boot segment a stream's autopilot clock steps back by
  more than ``BACKWARD_TOLERANCE`` and the step's span overlaps the landing's window (from
  ``WINDOW_BEFORE`` before the touchdown to the next touchdown or the segment's end): the records'
  order, and so every interval, is unknown;
* **gap**: a strut's gear stream or its fuselage record (its fuselage stream, else the CG IMU) has no
  sample for longer than ``GAP_FACTOR`` of its median interval (and ``GAP_MIN``) inside the window;
* **noise**: the accelerometer's white-noise level over the landing's record (:func:`noise_level`,
  from the sample-to-sample differences, robust to the impact) is more than ``NOISE_FACTOR`` times
  the airframe's ``noise_rms``;
* **dead channel**: a strut's gear accelerometer or its fuselage sensor (its fuselage stream or the
  CG IMU) holds one value over the whole window;
* **saturation**: one of them sits at its extreme for ``SATURATION_RUN`` consecutive samples or more,
  entered and left by more than ``SATURATION_DROP`` of its resolution steps, and longer than its noise
  repeats a value by chance (``SATURATION_CHANCE``; :func:`flat_top`, :func:`clipped`): a sensor at
  its clip code (no file or log format declares a range: the record's own extreme is the clip level).
  A clipped CG IMU refuses every strut whose fuselage comes from it;
* **fuselage against gear** (:func:`consistency`, struts with a gear accelerometer): both the gear
  and the sprung mass above it stop the strut's contact sink rate, so their velocity changes over
  the impact must agree (``VELOCITY_RATIO_RANGE``: a sign or a g-against-m/s^2 scale error, a dead
  or another landing's record), and the fuselage makes its change after the gear, through the strut
  (``LAG_MIN``: swapped channels).

The thresholds come from ``scripts/study_gates.py`` (figures in ``docs/analyze.md``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import AirframeError, SignalError
from gearmon.core.rules import DEFAULT_DURATION

if TYPE_CHECKING:  # gearmon.pipeline.analyze imports this module
    from gearmon.pipeline.analyze import CgImu, StrutResult
    from gearmon.pipeline.detect import Touchdown
    from gearmon.sim.airframe import Airframe, StrutDefinition
    from gearmon.telemetry.readers import LogData
    from gearmon.telemetry.records import StreamSpec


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
# The thresholds below rest on scripts/study_gates.py (docs/analyze.md, "Data-quality gates"): 90 valid
# landings (every shipped airframe, 1-3 m/s, health 1.0/0.5/0.05, default noise and none) against the
# same landings with their records altered.
#: A run of this many samples or more exactly at a record's extreme ... (longer than valid noisy landings
#: hold theirs: docs/analyze.md, "Data-quality gates") [-]
SATURATION_RUN = 3
#: ... entered and left by more than this many of the record's resolution steps is a clip (the same table). [-]
SATURATION_DROP = 4.0
#: ... and which the record's noise would give by chance less often than this (a quantized, noisy CG IMU
#: can hold its maximum for a few samples: the same section). [-]
SATURATION_CHANCE = 1e-3
#: The consistency check's level reference: this long before the strut's contact ... [s]
CONSISTENCY_PRE = 0.5
#: ... or as much as the streams hold, at least this (else the check is not made). [s]
CONSISTENCY_PRE_MIN = 0.05
#: The fuselage's velocity change over the gear's must lie in this range (about 1 on valid landings, lower
#: on the 737 nose, its fuselage the CG IMU moved 12 m: docs/analyze.md; a factor 1.67 either way: a sign
#: error gives -1, a record in g 9.8 or 0.1, another landing is caught if its sink rate differs more). [-]
VELOCITY_RATIO_RANGE = (0.6, 1.67)
#: The fuselage must make half its velocity change at least this long after the gear (it lags on valid
#: landings, leads on swapped records). [s]
LAG_MIN = 0.0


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


# ============================================================================================
# saturation


@dataclass(frozen=True)
class FlatTop:
    """The longest flat-topped run of a record at its extreme (:func:`flat_top`).

    Attributes
    ----------
    length : int
        Consecutive samples exactly at the window's maximum or minimum (0: none). [-]
    value : float
        That extreme. [units of x]
    time : float
        The run's first sample. [s]
    drop : float
        The larger of the steps into and out of the run, in the record's resolution (its smallest
        step between distinct values: the quantum of an integer field; infinite for a record that
        is constant over the window). A clipped run is entered and left along the signal's slope; a
        smooth peak that a coarse quantum makes flat is left by a step or two. [-]
    constant : bool
        The record holds one value over the whole window: a dead channel.
    noise : float
        The record's white noise over the window (:func:`noise_level`) in resolution steps. [-]
    """

    length: int = 0
    value: float = math.nan
    time: float = math.nan
    drop: float = math.nan
    constant: bool = False
    noise: float = math.nan


def flat_top(t: FloatArray, x: FloatArray, start: float, stop: float) -> FlatTop:
    """The longest run of consecutive samples (time order) of ``x`` over ``[start, stop]`` exactly at
    the window's maximum or minimum, with the step into and out of it (:class:`FlatTop`). [-]

    A sensor that saturates outputs its clip code, the same number, for as long as the true value
    lies beyond it; real motion sampled with noise never repeats its extreme exactly.
    """
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    sel = (t >= start) & (t <= stop) & np.isfinite(x)
    if int(sel.sum()) < 8:
        return FlatTop()
    order = np.argsort(t[sel], kind="stable")
    tw, xw = t[sel][order], x[sel][order]
    levels = np.unique(xw)
    if levels.size == 1:
        return FlatTop(length=xw.size, value=float(levels[0]), time=float(tw[0]), drop=math.inf, constant=True)
    steps = np.diff(levels)
    resolution = float(steps.min()) if steps.size else math.inf
    noise = noise_level(tw, xw, -math.inf, math.inf) / resolution
    best = FlatTop(noise=noise)
    for extreme in (float(levels[-1]), float(levels[0])):
        at = np.concatenate([[False], xw == extreme, [False]])
        edges = np.flatnonzero(np.diff(at.astype(np.int8)))
        starts, ends = edges[::2], edges[1::2]  # run k covers samples starts[k] .. ends[k] - 1
        k = int(np.argmax(ends - starts))
        i, j = int(starts[k]), int(ends[k])
        if j - i <= best.length:
            continue
        # the larger of the steps into and out of the run (the one there is at the window's edge)
        sides = [abs(float(xw[k]) - extreme) for k in (i - 1, j) if 0 <= k < xw.size]
        drop = max(sides) / resolution if sides and resolution > 0 else math.inf
        best = FlatTop(length=j - i, value=extreme, time=float(tw[i]), drop=drop, noise=noise)
    return best


def clipped(top: FlatTop) -> bool:
    """True when a flat top is a clip: ``SATURATION_RUN`` samples or more, entered and left by more than
    ``SATURATION_DROP`` resolutions, and longer than the record's noise makes likely.

    Noise of ``s`` resolution steps (``s`` >= 1) makes two neighbouring samples of a slow signal equal
    with a chance of about ``1 / (2 sqrt(pi) s)`` (two quantised Gaussians, their difference 0); a run of
    ``n`` equal samples has about that chance to the power ``n - 1``, which must fall below
    ``SATURATION_CHANCE`` (the default noise of a 1 mG int16 IMU, 5 steps: 4 samples).
    """
    if top.length < SATURATION_RUN or not top.drop > SATURATION_DROP:
        return False
    if math.isfinite(top.noise) and top.noise >= 1.0:
        tie = min(1.0, 1.0 / (2.0 * math.sqrt(math.pi) * top.noise))
        return bool(tie ** (top.length - 1) < SATURATION_CHANCE)
    return True


# ============================================================================================
# fuselage against gear


@dataclass(frozen=True)
class Consistency:
    """How a strut's fuselage record goes with its gear record over a landing (:func:`consistency`).

    Attributes
    ----------
    gear_dv, fuselage_dv : float
        Each record's vertical velocity change over the impact: the integral of its specific force
        less its level before the contact, averaged from ``1/f_c`` to ``3/f_c`` after the contact
        (whole periods of the strut, so that an undamped oscillation averages out). Both are the
        strut's contact sink rate when the records are the strut's: gear and fuselage both come to
        rest. [m/s]
    velocity_ratio : float
        ``fuselage_dv / gear_dv``: 1 for a consistent pair; -1 for a sign error, 10 or 0.1 for a
        scale error (g against m/s^2), 0 for a dead fuselage channel, the ratio of two sink rates
        for another landing's record. [-]
    lag : float
        When the fuselage has made half its velocity change, less when the gear has, from the
        contact: positive for a consistent pair (the strut passes the gear's deceleration on to the
        sprung mass over a fraction of its period), negative when the records are swapped. [s]
    """

    gear_dv: float = math.nan
    fuselage_dv: float = math.nan
    velocity_ratio: float = math.nan
    lag: float = math.nan


def consistency(gear: FloatArray, fuselage: FloatArray, fs: float, fc: float, pre: float) -> Consistency:
    """The consistency figures of a strut's two records (:class:`Consistency`).

    Parameters
    ----------
    gear, fuselage : numpy.ndarray
        Gear and fuselage vertical specific force, up positive, on one grid starting ``pre`` before
        the strut's contact and lasting at least ``pre + 3/fc``. [m/s^2]
    fs : float
        Their rate. [Hz]
    fc : float
        The strut's nominal suspension frequency. [Hz]
    pre : float
        Record before the contact: the level reference. [s]
    """
    g, f = np.asarray(gear, dtype=float), np.asarray(fuselage, dtype=float)
    k0 = round(pre * fs)
    k1, k2 = k0 + round(fs / fc), min(k0 + round(3.0 * fs / fc), g.size)
    if k0 < 4 or k2 - k1 < 4 or f.size != g.size:
        return Consistency()
    dv, half = [], []
    for x in (g, f):
        level = float(np.mean(x[:k0]))
        v = np.cumsum(x - level) / fs
        change = float(np.mean(v[k1:k2]) - v[k0 - 1])
        dv.append(change)
        # when the record has made half its velocity change (from the contact on)
        reached = np.flatnonzero((v[k0:k2] - v[k0 - 1]) * math.copysign(1.0, change) >= 0.5 * abs(change))
        half.append(float(reached[0]) / fs if reached.size and change != 0 else math.nan)
    ratio = dv[1] / dv[0] if dv[0] != 0 else math.inf
    return Consistency(gear_dv=dv[0], fuselage_dv=dv[1], velocity_ratio=ratio, lag=half[1] - half[0])


def _refused(result: StrutResult, reason: str) -> StrutResult:
    from gearmon.core.assess import StrutAssessment
    from gearmon.pipeline.analyze import StrutResult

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
    from gearmon.core.assess import StrutAssessment
    from gearmon.pipeline.analyze import StrutResult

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
    clock = clock if clock is not None else clock_fault(log, td, until)
    if clock is not None:
        why = clock.removesuffix(", no strut assessed")
        refused = tuple(_refused(s, why) for s in struts) if struts else _not_assessed(airframe, why)
        return refused, (clock,)
    notes: list[str] = []
    out: list[StrutResult] = []
    sources = _Sources(log, airframe, td)
    for result in struts:
        try:
            strut = airframe.strut(result.assessment.name)
        except AirframeError:  # a strut the airframe does not name: nothing to check
            out.append(result)
            continue
        reason = strut_fault(sources, strut, result, until)
        if reason is None:
            out.append(result)
            continue
        notes.append(f"data quality: {result.assessment.name}: {reason}; not assessed")
        out.append(_refused(result, f"data quality: {reason}"))
    return tuple(out), tuple(notes)


class _Sources:
    """A landing's accelerometer streams, each read once: the gear streams, the fuselage streams and the CG IMU."""

    def __init__(self, log: LogData, airframe: Airframe, td: Touchdown) -> None:
        self.log, self.airframe, self.td = log, airframe, td
        self._streams: dict[str, tuple[FloatArray, FloatArray, float] | None] = {}
        self._imu: list[CgImu | None] = []

    def stream(self, spec: StreamSpec) -> tuple[FloatArray, FloatArray, float] | None:
        """(t [s], up specific force [m/s^2], rate [Hz]) of an accelerometer stream in the landing's segment."""
        from gearmon.pipeline.analyze import gear_stream

        key = str(spec)
        if key not in self._streams:
            self._streams[key] = gear_stream(self.log, spec, self.td.segment)
        return self._streams[key]

    @property
    def imu(self) -> CgImu | None:
        """The CG IMU of the landing's segment (``gearmon.pipeline.analyze.cg_imu``)."""
        from gearmon.pipeline.analyze import cg_imu

        if not self._imu:
            self._imu.append(cg_imu(self.log, self.td.segment, self.airframe))
        return self._imu[0]


def _fuselage(sources: _Sources, strut: StrutDefinition) -> tuple[str, FloatArray, FloatArray, FloatArray | None] | None:
    """The fuselage sensor of a strut as recorded, and the fuselage above the strut from it.

    Returns
    -------
    tuple or None
        (the sensor's name, t [s], its up specific force [m/s^2], the up specific force above the
        strut on the same clock [m/s^2], None when it cannot be derived); None without a sensor.
    """
    from gearmon.core.kinematics import vertical_at_point
    from gearmon.telemetry.records import StreamSpec

    if strut.fuselage_stream:
        spec = StreamSpec.parse(strut.fuselage_stream, strut.fuselage_rate or strut.gear_rate or 1.0)
        fus = sources.stream(spec)
        return None if fus is None else (str(spec), fus[0], fus[1], fus[1])
    imu = sources.imu
    if imu is None:
        return None
    above = None
    if imu.p is not None and imu.q is not None:
        try:
            above = vertical_at_point(imu.t, imu.f_up, imu.p, imu.q, strut.position)
        except SignalError:
            above = None
    return f"the CG IMU ({imu.name})", imu.t, imu.f_up, above


def strut_consistency(
    gear: tuple[FloatArray, FloatArray, float], t_f: FloatArray, above: FloatArray | None, fc: float, contact: float, until: float
) -> Consistency | None:
    """:func:`consistency` of a strut's gear stream and the fuselage above it around its contact (None
    when the streams do not span the check: ``CONSISTENCY_PRE_MIN`` before the contact to ``3/fc`` after).

    Parameters
    ----------
    gear : tuple
        The gear stream: t [s], up specific force [m/s^2], rate [Hz]; its rate is the check's.
    t_f, above : numpy.ndarray
        The fuselage's clock [s] and up specific force above the strut (None: none). [m/s^2]
    fc : float
        The strut's nominal suspension frequency. [Hz]
    contact : float
        The strut's contact. [s]
    until : float
        End of the landing's window. [s]
    """
    from gearmon.pipeline.analyze import on_grid

    if above is None or not math.isfinite(contact):
        return None
    t_g, up_g, fs = gear
    # the level reference: up to CONSISTENCY_PRE before the contact, as much as both streams hold
    t0 = max(contact - CONSISTENCY_PRE, float(t_g[0]), float(t_f[0]))
    pre = math.floor((contact - t0) * fs + 1e-9) / fs
    t1 = contact + 3.0 / fc
    if pre < CONSISTENCY_PRE_MIN or t_g[-1] < t1 or t_f[-1] < t1 or t1 > until:
        return None
    n = round((pre + 3.0 / fc) * fs) + 1
    t0 = contact - pre
    return consistency(on_grid(t_g, up_g, t0, fs, n), on_grid(t_f, above, t0, fs, n), fs, fc, pre)


def _gap(t: FloatArray, rate: float, start: float, stop: float, name: str) -> str | None:
    """Record ``name``'s gap over ``[start, stop]`` [s] beyond ``GAP_FACTOR`` intervals of ``rate`` [Hz] and
    ``GAP_MIN`` (streams of ``GAP_RATE_MIN`` or faster; ``t`` its sample times [s]), or None."""
    gap, at = longest_gap(t, start, stop)
    if rate >= GAP_RATE_MIN and gap > max(GAP_FACTOR / rate, GAP_MIN):
        return f"a gap of {gap:.3f} s at t = {at:.3f} s in {name}"
    return None


def strut_fault(sources: _Sources, strut: StrutDefinition, result: StrutResult, until: float) -> str | None:
    """Why a strut's records are unfit (the first gate each fails, in the order gap, noise, dead channel, saturation,
    consistency), or None. [-]

    Parameters
    ----------
    sources : _Sources
        The landing's streams.
    strut : StrutDefinition
        The strut.
    result : StrutResult
        Its assessment (``contact_time`` [s] places the impact).
    until : float
        End of the landing's window. [s]
    """
    from gearmon.telemetry.records import StreamSpec

    td, airframe = sources.td, sources.airframe
    contact = result.contact_time
    start = td.time - WINDOW_BEFORE
    stop = min(max(td.time, contact if math.isfinite(contact) else td.time) + DEFAULT_DURATION, until)
    gear = None
    if strut.gear_stream and result.assessment.identification_method != "cg_only":
        spec = StreamSpec.parse(strut.gear_stream, strut.gear_rate or 1.0)
        gear = sources.stream(spec)
    if gear is not None:
        t, x, rate = gear
        if (gap := _gap(t, rate, start, stop, str(spec))) is not None:
            return gap
        noise = noise_level(t, x, start, stop)
        limit = NOISE_FACTOR * airframe.noise_rms
        if math.isfinite(noise) and limit > 0 and noise > limit:
            return (
                f"accelerometer noise {noise:.3g} m/s^2 RMS in {spec} over the landing, "
                f"{noise / airframe.noise_rms:.0f} times the airframe's {airframe.noise_rms:g} m/s^2 "
                f"(limit {NOISE_FACTOR:g} times)"
            )
    fuselage = _fuselage(sources, strut)
    if fuselage is not None and result.assessment.assessable:
        # the fuselage record too, where it gave a reading: a gear record may simply start after a gap the
        # CG IMU shows, and the impact found at its first samples is then another moment's
        step = float(np.median(np.diff(fuselage[1]))) if fuselage[1].size > 1 else math.nan
        rate = 1.0 / step if step > 0 else math.inf if step == 0 else 0.0  # repeated stamps: GAP_MIN alone
        if (gap := _gap(fuselage[1], rate, start, stop, fuselage[0])) is not None:
            return gap
    records = [(str(spec), gear[0], gear[1])] if gear is not None else []
    if fuselage is not None:
        records.append((fuselage[0], fuselage[1], fuselage[2]))
    for name, t_r, x_r in records:
        top = flat_top(t_r, x_r, start, stop)
        if top.constant:
            return f"dead channel: {name} reads {top.value:.4g} m/s^2 throughout the landing"
        if clipped(top):
            return (
                f"saturated: {name} sits at {top.value:.4g} m/s^2 for {top.length} consecutive samples from "
                f"t = {top.time:.3f} s (a sensor at its clip value)"
            )
    if gear is None or fuselage is None or result.assessment.identification_method == "rigid body":
        # the pair's consistency is a quarter car's (the fuselage takes the strut's impulse alone); on a
        # rigid airframe lift, rotation and the other struts share it (docs/identification.md)
        return None
    c = strut_consistency(gear, fuselage[1], fuselage[3], float(airframe.quarter_car(strut).fc), contact, until)
    if c is None:
        return None
    lo, hi = VELOCITY_RATIO_RANGE
    if not lo <= c.velocity_ratio <= hi:
        return (
            f"the fuselage record ({fuselage[0]}) does not go with the gear record ({spec}): its velocity change over "
            f"the impact is {c.velocity_ratio:.2f} times the gear's ({c.fuselage_dv:.3f} against {c.gear_dv:.3f} m/s; "
            f"a consistent pair gives {lo:g}-{hi:g}): a sign or scale error, a dead channel or another landing's record"
        )
    if not c.lag >= LAG_MIN:
        return (
            f"the fuselage record ({fuselage[0]}) does not go with the gear record ({spec}): it makes half its velocity "
            f"change {abs(c.lag) * 1000:.0f} ms {'before' if c.lag < 0 else 'after'} the gear (a consistent pair: after "
            f"it, by at least {LAG_MIN * 1000:.0f} ms, the strut passing the impact on to the fuselage): swapped or "
            "mislabelled channels"
        )
    return None


__all__ = [
    "Consistency",
    "FlatTop",
    "backward_steps",
    "check_landing",
    "clipped",
    "clock_fault",
    "consistency",
    "flat_top",
    "longest_gap",
    "noise_level",
    "strut_consistency",
    "strut_fault",
]
