"""Issue 26, acceptance 2: the rate-aware peak's interval covers the true peak at 8 and 16 Hz.

The world: the coupled landing (``gearmon simulate --world coupled``,
:func:`gearmon.sim.coupled_landing.coupled_landing`): JSBSim's 6-DOF rigid airframe on gearmon's three
legs, for every shipped airframe (each names a JSBSim model: the 737, pa28 and uav20, and the
templates on the pa28 and uav20 models with their own struts). Per airframe ``PER_AIRFRAME``
landings at sink rates drawn in 1-3 m/s (one in each third of the range per damper state), half
with healthy dampers and half worn to a health drawn in 0.5-0.8 (every strut), seeded.

The truth: the CG load factor at the world's own rate (``DEFAULT_RATE``, 1000 Hz, finer than the
issue's 200 Hz: its peak is at least any 200 Hz record's, so covering it is the harder test of the
upper end), ``-zacc / g`` of the world's CG IMU: JSBSim's total non-gravitational force on the
airframe over its mass, after JSBSim has integrated the attitude, the lift and the three legs'
forces. The estimator never sees it: it simulates one *nominal* leg under a point mass with constant
lift (:func:`gearmon.pipeline.hard_landing.touchdown_pulse`) at the sink rate the log gives (the
world's autopilot estimate at the touchdown), knowing neither the dampers' health nor the pitch,
roll, nose gear or aerodynamics. What the two share is the airframe file's strut (its force law,
:mod:`gearmon.core.leg`, is the world's leg too): the product's definition of the strut, not a
fitted model.

Each landing is recorded at 8 and 16 Hz at ``PHASES`` sampling phases spread over one interval
(a recorder samples the world at an unknown phase): the coverage is over landings and phases, as the
issue states it over every shipped airframe's landings; the figures per airframe are printed
(``pytest -s``). Not in the estimator's pulse, stated: the lift lost as the sink is arrested, which
sharpens a slow airframe's pulse (measured per airframe at 16 Hz: ``template_uav`` 0.88, the rest
0.96-1.00; the quarter car's shock gave the 737 0.88 at both rates).

Closed-form checks of the interval's pieces: a cosine pulse sampled at ``fs`` reads at worst
``cos(pi f / fs)`` of its increment (:func:`gearmon.core.hard_landing.cosine_ratios`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from gearmon.core import hard_landing as hl
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.pipeline.hard_landing import pulse_ratios
from gearmon.sim.airframe import list_airframes, load_airframe
from gearmon.sim.coupled_landing import coupled_landing

#: The issue's requirement: the interval covers the true peak in at least 90 % of landings. [-]
COVERAGE_MIN = 0.90
#: Landings per airframe (half healthy, half worn), sampling phases per landing and rate. [-]
PER_AIRFRAME = 6
PHASES = 16
#: The recorders' rates. [Hz]
RATES = (8.0, 16.0)
#: The peak is taken from this long before the first contact to this long after it. [s]
WINDOW = (0.2, 1.0)
#: Record after the contact: the window and the pulse's decay. [s]
DURATION = 1.5


@dataclass(frozen=True)
class Outcome:
    """One landing recorded at one rate and phase: the truth [g], the interval, the landing's own worst-phase ratio."""

    name: str
    healthy: bool
    truth: float
    interval: hl.PeakInterval
    true_worst: float
    model_worst: float

    @property
    def covered(self) -> bool:
        return self.interval.low <= self.truth <= self.interval.high


def _landings(name: str, rng: np.random.Generator) -> list[tuple[bool, float, float, np.ndarray, float]]:
    """(healthy, sink [m/s], the autopilot's sink at the touchdown [m/s], CG load factor [g], its rate [Hz]) per landing."""
    frame = load_airframe(name)
    out = []
    for k in range(PER_AIRFRAME):
        healthy = k % 2 == 0
        third = k // 2
        sink = float(rng.uniform(1.0 + 2.0 * third / 3.0, 1.0 + 2.0 * (third + 1) / 3.0))
        health = 1.0 if healthy else float(rng.uniform(0.5, 0.8))
        landing = coupled_landing(frame, sink_rate=sink, health={s.name: health for s in frame.struts}, duration=DURATION)
        fs = landing.run.fs
        k0 = round(landing.run.touchdown_time * fs)
        window = slice(max(0, k0 - round(WINDOW[0] * fs)), k0 + round(WINDOW[1] * fs))
        assert landing.imu is not None and landing.estimate is not None  # the coupled world records both
        load = -np.asarray(landing.imu["zacc"])[window] / STANDARD_GRAVITY
        measured = float(np.asarray(landing.estimate["vertical_speed"])[k0])
        out.append((healthy, sink, measured, load, fs))
    return out


@pytest.fixture(scope="module")
def outcomes() -> dict[float, list[Outcome]]:
    rng = np.random.default_rng(26)
    out: dict[float, list[Outcome]] = {fs: [] for fs in RATES}
    for name in list_airframes():
        frame = load_airframe(name)
        for healthy, _, measured, load, world_rate in _landings(name, rng):
            truth = float(load.max())
            for fs in RATES:
                step = world_rate / fs
                ratios, _ = pulse_ratios(frame, measured, fs)
                true_worst = float(hl.sampled_ratios(load, world_rate, fs).min())
                for phase in (np.arange(PHASES) + 0.5) / PHASES * step:
                    recorded = float(load[np.round(np.arange(phase, load.size - 0.5, step)).astype(int)].max())
                    iv = hl.peak_interval(recorded, fs, ratios)
                    out[fs].append(Outcome(name, healthy, truth, iv, true_worst, float(np.min(ratios))))
    for fs, rows in out.items():  # the measured figures, for the record (pytest -s)
        per = {n: np.mean([o.covered for o in rows if o.name == n]) for n in list_airframes()}
        print(
            f"{fs:g} Hz: coverage {np.mean([o.covered for o in rows]):.3f}; " + ", ".join(f"{n} {c:.2f}" for n, c in per.items())
        )
    return out


def test_cosine_pulse_closed_form() -> None:
    # f = 2 Hz at 8 Hz: the worst phase reads cos(pi / 4) = 0.7071 of the increment, the best 1
    # (1000 phase offsets at bin centres: the extreme offsets sit 1/2000 of a period inside the ends, which moves
    # the worst ratio by sin(pi/4) (pi/4) / 1000 = 5.6e-4: the tolerance)
    r = hl.cosine_ratios(2.0, 8.0, phases=1000)
    assert r.min() == pytest.approx(math.cos(math.pi / 4), abs=1e-3) and r.max() == pytest.approx(1.0, abs=1e-5)
    # recorded 1.5 g: the true increment 0.5 g lies in [0.5, 0.5 / cos(pi / 4)] g
    iv = hl.peak_interval(1.5, 8.0, r)
    assert iv.low == 1.5 and iv.high == pytest.approx(1.0 + 0.5 / math.cos(math.pi / 4), abs=1e-3)
    # the same pulse sampled explicitly (independent of the formula): a cosine of 2 Hz at 8000 Hz
    t = np.arange(-0.25, 0.25, 1 / 8000.0)
    pulse = 1.0 + 0.5 * np.cos(2 * math.pi * 2.0 * t)
    sampled = hl.sampled_ratios(pulse, 8000.0, 8.0)
    assert sampled.min() == pytest.approx(math.cos(math.pi / 4), abs=2e-3) and sampled.max() == pytest.approx(1.0, abs=1e-6)
    # a rate too slow to bound a pulse (fs <= 2 f): no upper end
    assert math.isinf(hl.peak_interval(1.5, 3.0, hl.cosine_ratios(2.0, 3.0)).high)


@pytest.mark.parametrize("fs", RATES)
def test_interval_covers_the_true_peak(outcomes: dict[float, list[Outcome]], fs: float) -> None:
    rows = outcomes[fs]
    assert len(rows) == PER_AIRFRAME * PHASES * len(list_airframes())
    coverage = float(np.mean([o.covered for o in rows]))
    missed = sorted({(o.name, o.healthy, round(o.truth, 2)) for o in rows if not o.covered})
    assert coverage >= COVERAGE_MIN, (coverage, missed)
    # the recorded peak never exceeds the truth (the interval's lower end is a reading of the same pulse)
    assert all(o.interval.low <= o.truth + 1e-9 for o in rows)


@pytest.mark.parametrize("fs", RATES)
def test_interval_is_as_wide_as_the_pulse_needs(outcomes: dict[float, list[Outcome]], fs: float) -> None:
    """Neither wider nor narrower than the landing needs, on every airframe. The tightest interval of the form
    ``[d, d / r]`` valid at every phase of a landing is the one with that landing's own worst-phase ratio ``r_true``
    (an oracle that knew the pulse); the stated upper increment is the oracle's times ``r_true / r_model``. For the
    healthy landings (the nominal pulse is the world's but for the rigid airframe) its median per airframe lies in
    0.8-1.25, 20 % either way in the log: the rigid airframe departs from the one-leg drop by the lift lost as the
    sink is arrested (the angle of attack falls by about sink / airspeed: at the peak 3 % of the weight on the 737,
    22 % on the uav20), the pitch and the nose gear, which move the ratio by up to about 12 % (the uav20); a pulse
    of another shape fails it (the quarter car's shock about its static position: the uav20 0.67 at 8 Hz). The worn
    landings' intervals are wider (their pulses are broader than the nominal one): bounded at 16 Hz below."""
    per = {}
    for name in list_airframes():
        per[name] = float(np.median([o.true_worst / o.model_worst for o in outcomes[fs] if o.healthy and o.name == name]))
    print(f"{fs:g} Hz: healthy landings' median r_true / r_model: " + ", ".join(f"{n} {v:.3f}" for n, v in per.items()))
    assert all(0.8 < v < 1.25 for v in per.values()), per


def test_interval_is_useful_at_16_hz(outcomes: dict[float, list[Outcome]]) -> None:
    """Not vacuous: at 16 Hz the interval's upper end lies within 50 % of the increment above the truth in most
    landings, worn ones included (a maintenance engineer can tell 2.0 g from 2.5 g); at 8 Hz it is wider."""
    width = {fs: np.median([(o.interval.high - o.interval.low) / (o.truth - 1.0) for o in rows]) for fs, rows in outcomes.items()}
    over = [(o.interval.high - o.truth) / (o.truth - 1.0) for o in outcomes[16.0]]
    print(f"median width / increment: {width}; 16 Hz median over-reach {np.median(over):.3f}")
    assert np.median(over) < 0.5, over
    assert width[8.0] > width[16.0]
