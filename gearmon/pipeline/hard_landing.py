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
#: The nominal pulse is simulated at this rate, over this span. [Hz], [s]
PULSE_RATE = 800.0
PULSE_SPAN = 1.5
#: Its sink rate is the landing's rounded to this step (the pulses are cached). [m/s]
PULSE_SINK_STEP = 0.1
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
    if fs >= FAST_RATE:
        f = float(np.asarray(airframe.quarter_car(main).fc))
        return hl.cosine_ratios(2.0 * f, fs), f"a cosine pulse of twice {main.name}'s {f:.2g} Hz"
    v0 = min(max(sink, PULSE_SINK[0]), PULSE_SINK[1]) if math.isfinite(sink) else 2.0
    v0 = round(v0 / PULSE_SINK_STEP) * PULSE_SINK_STEP
    loads = _nominal_pulses(airframe, main.name, v0)
    ratios = np.concatenate([hl.sampled_ratios(load, PULSE_RATE, fs) for load in loads])
    return ratios, f"{main.name}'s nominal load pulse at {v0:.1f} m/s"


#: The nominal pulses computed so far, by strut model and sink rate.
_PULSES: dict[tuple[float, ...], tuple[FloatArray, ...]] = {}


def _nominal_pulses(airframe: Airframe, strut: str, v0: float) -> tuple[FloatArray, ...]:
    """The strut's nominal load factor [g] at ``PULSE_RATE`` after a shock of ``v0`` [m/s], at the two ends of the
    calibration's shock widths (one batch; cached by the model's parameters)."""
    from gearmon.core.strut import QuarterCar
    from gearmon.core.strut_simulation import simulate

    car = airframe.quarter_car(airframe.strut(strut))
    sigmas = (min(airframe.calibration_sigma), max(airframe.calibration_sigma))
    params = (car.m, car.M, car.k1, car.c1, car.k2, car.a2, car.alpha, car.gas_length, car.gas_exponent)
    key = (*(float(np.asarray(p)) for p in params), *sigmas, v0)
    if key not in _PULSES:
        x0 = np.stack([GaussianPulse(V0=v0, sigma=s, tc=0.1 + 3.0 * s).sample(PULSE_RATE, PULSE_SPAN) for s in sigmas])
        x2dd = np.asarray(simulate(QuarterCar.stack([car, car]), x0, PULSE_RATE).x2dd, dtype=float)
        if len(_PULSES) > 512:
            _PULSES.clear()
        _PULSES[key] = tuple(1.0 + x2dd[k] / STANDARD_GRAVITY for k in range(len(sigmas)))
    return _PULSES[key]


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
