"""A landing's hard-landing verdict from its records, under the airframe's rule (:mod:`gearmon.core.hard_landing`).

:func:`landing_verdict` reads what the rule needs from the log around the touchdown:

* the load-factor record's sample rate (the median interval over the landing's window) [Hz];
* the roll at touchdown (``ATTITUDE.roll``, interpolated) [deg];
* a gap in the load-factor record over the touchdown (longer than ``GAP_FACTOR`` intervals and
  ``GAP_MIN``, from ``GAP_BEFORE`` before the touchdown to ``GAP_AFTER`` after it): then no verdict
  can be made (``unknown``), the peak may have fallen in it;
* the rate-aware peak: the recorded peak's interval from the phases' ratios of the airframe's
  nominal touchdown pulse (:func:`touchdown_pulse`: its main leg, nominal, from full extension onto
  the runway at the landing's sink rate under its share of the airframe, lift holding the weight,
  simulated at ``PULSE_RATE``); without an airframe a cosine pulse of ``GENERIC_FREQUENCY``. A
  touchdown is not the quarter car's shock: the leg meets the runway topped out against its gas
  preload and the load rises at once (the tire, then the preload overcome), where the quarter car
  strokes about its static position under a smooth shock; the quarter car's pulse, wider at its
  top, stated too small an interval at 8 Hz (``tests/test_rate_aware_peak.py``);
* a Boeing-style rule on a record faster than its table's fastest rate is judged as a recorder at
  that rate reads the record: the median over the sampling phases of the decimated peak.

Units: SI inside, load factors in g, roll in degrees in the verdict.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from gearmon.core import hard_landing as hl
from gearmon.core.arrays import FloatArray
from gearmon.core.leg import Leg, advance, hanging, substeps_for
from gearmon.core.sensor_checks import GainCheck
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.pipeline.detect import FlightSignals, Touchdown
from gearmon.pipeline.gates import GAP_FACTOR, GAP_MIN, longest_gap
from gearmon.pipeline.streams import in_segment
from gearmon.sim.airframe import Airframe, StrutDefinition
from gearmon.sim.manual import manual_of
from gearmon.telemetry.readers import LogData

#: The gap check spans this long before the touchdown and after it. [s]
GAP_BEFORE = 0.6
GAP_AFTER = 1.0
#: The nominal pulse is simulated at this rate (the leg's coupling step to its share of the airframe;
#: the leg sub-steps its stiff tire itself), over this span after the contact. [Hz], [s]
PULSE_RATE = 2000.0
PULSE_SPAN = 1.0
#: The leg starts topped out this far above the runway. [m]
PULSE_CLEARANCE = 0.005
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
    main = main_strut(airframe)
    if fs >= FAST_RATE:
        f = float(np.asarray(airframe.quarter_car(main).fc))
        return hl.cosine_ratios(2.0 * f, fs), f"a cosine pulse of twice {main.name}'s {f:.2g} Hz"
    v0 = min(max(sink, PULSE_SINK[0]), PULSE_SINK[1]) if math.isfinite(sink) else 2.0
    v0 = round(v0 / PULSE_SINK_STEP) * PULSE_SINK_STEP
    key = (repr(nominal_leg(airframe, main)), airframe.sprung_mass(main, airframe.mass), round(v0, 6))
    if key not in _PULSES:
        if len(_PULSES) > 512:
            _PULSES.clear()
        _PULSES[key] = touchdown_pulse(airframe, main, v0)
    ratios = hl.sampled_ratios(_PULSES[key], PULSE_RATE, fs)
    return ratios, f"{main.name}'s nominal touchdown at {v0:.1f} m/s"


#: The nominal touchdown pulses computed so far, by leg, sprung mass and sink rate.
_PULSES: dict[tuple[str, float, float], FloatArray] = {}


def main_strut(airframe: Airframe) -> StrutDefinition:
    """The strut carrying the largest static share of the weight (the first of equals)."""
    shares = airframe.load_shares()
    return max(airframe.struts, key=lambda s: shares.get(s.name, 0.0))


def nominal_leg(airframe: Airframe, strut: StrutDefinition) -> Leg:
    """The strut's leg as the airframe file gives it, nominal (health and charge 1), at the file's mass: its unsprung
    mass and tire, its gas spring from the charge at full extension (or its linear spring), its damper, the full
    stroke at the static compression plus the travel (SI)."""
    mass = airframe.mass
    c1 = 2.0 * strut.tire_damping_ratio * math.sqrt(strut.tire_stiffness * strut.unsprung_mass)
    leg = functools.partial(
        Leg, name=strut.name, m=strut.unsprung_mass, k1=strut.tire_stiffness, c1=c1, a2=strut.damper_a2, alpha=strut.damper_alpha
    )
    gas = airframe.gas_spring(strut, mass)
    if gas is not None and strut.gas_precharge and strut.gas_area and strut.gas_volume and strut.gas_exponent:
        return leg(
            stroke_max=gas.static_compression + airframe.travel(strut, mass),
            gas_force0=strut.gas_precharge * strut.gas_area,
            gas_length0=strut.gas_volume / strut.gas_area,
            gas_exponent=strut.gas_exponent,
        )
    k2 = float(strut.strut_stiffness or math.nan)
    static = airframe.sprung_mass(strut, mass) * STANDARD_GRAVITY / k2
    return leg(stroke_max=static + airframe.travel(strut, mass), k2=k2)


def touchdown_pulse(airframe: Airframe, strut: StrutDefinition, v0: float) -> FloatArray:
    """The CG load factor [g] at ``PULSE_RATE`` [Hz] of a nominal touchdown on ``strut`` at ``v0`` [m/s].

    The leg (:func:`nominal_leg`) hangs topped out ``PULSE_CLEARANCE`` above the runway below its
    sprung mass ``M`` (its static share of the airframe), descending at ``v0``; lift holds ``M`` and
    the leg (``(M + m) g``) throughout the impact, so that the load factor is
    ``1 + (F_strut + m g) / (M g)`` (1 in the air). The sprung mass moves under the leg's strut force
    (:func:`gearmon.core.leg.advance`: the step's mean force advances its velocity, the end force
    its next step's acceleration) for ``PULSE_SPAN`` [s] after the contact.
    """
    leg = nominal_leg(airframe, strut)
    sprung = airframe.sprung_mass(strut, airframe.mass)
    g, dt = STANDARD_GRAVITY, 1.0 / PULSE_RATE
    over = (leg.spring0 + leg.m * g) / leg.k_stop
    h, v, a = PULSE_CLEARANCE + over, -v0, 0.0
    states = [hanging(leg, h)]
    substeps = substeps_for([leg], dt)
    n = round((PULSE_SPAN + PULSE_CLEARANCE / v0) * PULSE_RATE)
    out = np.empty(n)
    for k in range(n):
        step = advance([leg], states, [h], [v], [a], dt, substeps)[0]
        h += v * dt + 0.5 * a * dt * dt
        v += (step.strut_force + leg.m * g) / sprung * dt
        a = (step.strut_force_end + leg.m * g) / sprung
        out[k] = 1.0 + (step.strut_force_end + leg.m * g) / (sprung * g)
    return out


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
    imu_gain: GainCheck | None = None,
) -> hl.HardLandingVerdict:
    """The landing's verdict (see the module notes); ``peak_window`` [s] is where ``peak`` [g] was taken;
    ``imu_gain``: the load record's accelerometer gain read where the airframe is steady
    (:func:`gearmon.pipeline.rigid.imu_gain`): a faulty one leaves the verdict "cannot be judged",
    as a scale error moves the peak by as much (a 0.7 gain reads a 3 g landing as 2.1 g)."""
    rule = generic if airframe is None else manual_of(airframe).rule
    start, stop = peak_window
    rate = record_rate(sig.t_load, start, stop)
    roll = roll_at(log, sig.segment, td.time)
    if sig.t_load.size == 0 or not math.isfinite(rate):
        return hl.unknown(rule, rate, "no load-factor record over the landing", roll_deg=roll)
    if imu_gain is not None and imu_gain.faulty:
        return hl.unknown(rule, rate, imu_gain.describe("the load factor's accelerometer"), roll_deg=roll)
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


__all__ = [
    "generic_rule",
    "landing_verdict",
    "main_strut",
    "nominal_leg",
    "pulse_ratios",
    "record_rate",
    "roll_at",
    "touchdown_pulse",
]
