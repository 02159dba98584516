"""A landing's hard-landing verdict from its records, under the airframe's rule (:mod:`gearmon.core.hard_landing`).

:func:`landing_verdict` reads what the rule needs from the log around the touchdown:

* the load-factor record's sample rate (the median interval over the landing's window) [Hz];
* the roll at touchdown (``ATTITUDE.roll``, interpolated) [deg];
* a gap in the load-factor record over the touchdown (longer than ``GAP_FACTOR`` intervals and
  ``GAP_MIN``, from ``GAP_BEFORE`` before the touchdown to ``GAP_AFTER`` after it): then no verdict
  can be made (``unknown``), the peak may have fallen in it;
* the rate-aware peak: the recorded peak's interval from the phases' ratios of the airframe's
  nominal load pulse (its main strut's quarter car at the landing's sink rate, at the two ends of
  the calibration's shock widths, simulated at ``PULSE_RATE``); without an airframe a cosine pulse
  of ``GENERIC_FREQUENCY``;
* a Boeing-style rule on a record faster than its table's fastest rate is judged as a recorder at
  that rate reads the record: the median over the sampling phases of the decimated peak.

Units: SI inside, load factors in g, roll in degrees in the verdict.
"""

from __future__ import annotations

import math

import numpy as np

from gearmon.core import hard_landing as hl
from gearmon.core.arrays import FloatArray
from gearmon.core.shock import GaussianPulse
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.pipeline.detect import FlightSignals, Touchdown
from gearmon.pipeline.gates import GAP_FACTOR, GAP_MIN, longest_gap
from gearmon.pipeline.streams import in_segment
from gearmon.sim.airframe import Airframe
from gearmon.sim.manual import manual_of
from gearmon.telemetry.readers import LogData

#: The gap check spans this long before the touchdown and after it. [s]
GAP_BEFORE = 0.6
GAP_AFTER = 1.0
#: The nominal pulse is simulated at this rate. [Hz]
PULSE_RATE = 2000.0
#: Records at or above this rate need no pulse model: the cosine pulse of the strut's frequency bounds them. [Hz]
FAST_RATE = 100.0
#: Without an airframe the load pulse is taken as a cosine of this frequency. [Hz]
GENERIC_FREQUENCY = 3.0
#: The pulse model's sink rate is the landing's, clipped to this range. [m/s]
PULSE_SINK = (0.3, 6.0)


def generic_rule(sink_rate: float, load_factor: float) -> hl.Rule:
    """The ``limits`` rule without an airframe (``GENERIC_SINK_RATE``, ``GENERIC_LOAD_FACTOR`` of :mod:`.analyze`)."""
    source = "14 CFR 25.473(a)(2); 2.6 g"
    return hl.Rule("limits", "generic limits (no --aircraft)", source, sink_rate=sink_rate, load_factor=load_factor)


def record_rate(t: FloatArray, start: float, stop: float) -> float:
    """The median sample rate of ``t`` over ``[start, stop]`` (NaN with fewer than two samples). [Hz]"""
    m = (t >= start) & (t <= stop)
    d = np.diff(t[m])
    d = d[d > 0]
    return 1.0 / float(np.median(d)) if d.size else math.nan


def roll_at(log: LogData, segment: int, t: float) -> float:
    """The roll angle at ``t`` from ``ATTITUDE.roll`` [rad] (NaN when not recorded near it). [deg]"""
    stream = log.streams.get("ATTITUDE")
    if stream is None or "roll" not in stream.fields:
        return math.nan
    ts, f = in_segment(stream, segment)
    roll = np.asarray(f["roll"], dtype=float)
    ok = np.isfinite(roll)
    ts, roll = ts[ok], roll[ok]
    if ts.size < 2 or t < ts[0] or t > ts[-1] or np.min(np.abs(ts - t)) > 0.5:
        return math.nan
    return math.degrees(float(np.interp(t, ts, roll)))


def pulse_ratios(airframe: Airframe | None, sink: float, fs: float) -> tuple[FloatArray, str]:
    """The ratios recorded / true peak increment over the sampling phases at ``fs`` [Hz], and what they came from."""
    if airframe is None:
        return hl.cosine_ratios(GENERIC_FREQUENCY, fs), f"a cosine pulse of {GENERIC_FREQUENCY:g} Hz (no airframe)"
    shares = airframe.load_shares()
    main = max(airframe.struts, key=lambda s: shares.get(s.name, 0.0))
    car = airframe.quarter_car(main)
    if fs >= FAST_RATE:
        f = float(np.asarray(car.fc))
        return hl.cosine_ratios(2.0 * f, fs), f"a cosine pulse of twice {main.name}'s {f:.2g} Hz"
    from gearmon.core.strut_simulation import simulate

    v0 = min(max(sink, PULSE_SINK[0]), PULSE_SINK[1]) if math.isfinite(sink) else 2.0
    out = []
    for sigma in (min(airframe.calibration_sigma), max(airframe.calibration_sigma)):
        x0 = GaussianPulse(V0=v0, sigma=sigma, tc=0.1 + 3.0 * sigma).sample(PULSE_RATE, 2.0)
        load = 1.0 + np.asarray(simulate(car, x0, PULSE_RATE).x2dd, dtype=float) / STANDARD_GRAVITY
        out.append(hl.sampled_ratios(load, PULSE_RATE, fs))
    return np.concatenate(out), f"{main.name}'s nominal load pulse at {v0:.2f} m/s"


def landing_verdict(
    log: LogData,
    sig: FlightSignals,
    td: Touchdown,
    airframe: Airframe | None,
    sink: float,
    peak: float,
    *,
    generic: hl.Rule,
    peak_window: tuple[float, float],
) -> hl.HardLandingVerdict:
    """The landing's verdict (see the module notes); ``peak_window`` [s] is where ``peak`` [g] was taken."""
    rule = generic if airframe is None else manual_of(airframe).rule
    start, stop = peak_window
    rate = record_rate(sig.t_load, start, stop)
    roll = roll_at(log, sig.segment, td.time)
    if sig.t_load.size == 0 or not math.isfinite(rate):
        return hl.unknown(rule, rate, "no load-factor record over the landing", roll_deg=roll)
    gap, at = longest_gap(sig.t_load, td.time - GAP_BEFORE, td.time + GAP_AFTER)
    if gap > max(GAP_FACTOR / rate, GAP_MIN):
        return hl.unknown(
            rule,
            rate,
            f"the load-factor record has a gap of {gap:.2f} s at t = {at:.2f} s, over the touchdown at {td.time:.2f} s: "
            "its peak may be in the gap",
            roll_deg=roll,
        )
    m = (sig.t_load >= start) & (sig.t_load <= stop)
    ratios, what = pulse_ratios(airframe, sink, rate)
    interval = hl.peak_interval(peak, rate, ratios)
    verdict = hl.judge_record(rule, sink, sig.load_factor[m], rate, roll_deg=roll)
    notes = list(verdict.notes)
    if math.isfinite(interval.high):
        notes.append(f"rate-aware peak: {interval.low:.2f} to {interval.high:.2f} g at {rate:.3g} Hz, from {what}")
    else:
        notes.append(f"rate-aware peak: at least {interval.low:.2f} g; {rate:.3g} Hz is too slow to bound the true peak ({what})")
    return hl.HardLandingVerdict(verdict.status, rule, rate, verdict.checks, verdict.reason, interval, roll, tuple(notes))


__all__ = ["generic_rule", "landing_verdict", "pulse_ratios", "record_rate", "roll_at"]
