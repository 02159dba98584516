"""Issue 26, acceptance 2: the rate-aware peak's interval covers the 200 Hz peak at 8 and 16 Hz.

The worlds: every shipped airframe's main strut (its quarter car, :func:`gearmon.core.strut_simulation.simulate`,
at 200 Hz) with its damper worn to a random health in 0.5-1.0 and its spring to a random stiffness
in 0.7-1.0 of nominal, a random shock width within the airframe's calibration range, sink rates
1-3 m/s (seeded). The estimator knows none of these: it models the *nominal* strut at the sink rate
the log would give (the truth times 0.9-1.1). Each landing is recorded at 8 and 16 Hz at a random
sampling phase. Limitation, stated: the worlds are the quarter-car family (not the JSBSim airframe).

Closed-form checks of the interval's pieces: a cosine pulse sampled at ``fs`` reads at worst
``cos(pi f / fs)`` of its increment (:func:`gearmon.core.hard_landing.cosine_ratios`).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearmon.core import hard_landing as hl
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar
from gearmon.core.strut_simulation import simulate
from gearmon.core.units import STANDARD_GRAVITY
from gearmon.pipeline.hard_landing import pulse_ratios
from gearmon.sim.airframe import list_airframes, load_airframe

#: The issue's requirement: the interval covers the 200 Hz peak in at least 90 % of landings. [-]
COVERAGE_MIN = 0.90
#: Landings per airframe, and the truth's rate. [-], [Hz]
PER_AIRFRAME = 6
TRUTH_RATE = 200.0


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


def _worlds(name: str, rng: np.random.Generator) -> tuple[list[float], np.ndarray]:
    """Sink rates [m/s] and the load factor [g] at 200 Hz of PER_AIRFRAME worn landings of the airframe's main strut."""
    frame = load_airframe(name)
    shares = frame.load_shares()
    main = max(frame.struts, key=lambda s: shares[s.name])
    nominal = frame.quarter_car(main)
    cars, pulses, sinks = [], [], []
    for _ in range(PER_AIRFRAME):
        v0 = float(rng.uniform(1.0, 3.0))
        sigma = float(rng.uniform(min(frame.calibration_sigma), max(frame.calibration_sigma)))
        car = nominal.with_stiffness(float(rng.uniform(0.7, 1.0)))
        cars.append(car.replace(a2=float(np.asarray(car.a2)) * float(rng.uniform(0.5, 1.0))))
        pulses.append(GaussianPulse(V0=v0, sigma=sigma, tc=0.1 + 3 * sigma).sample(TRUTH_RATE, 2.5))
        sinks.append(v0)
    x2dd = np.asarray(simulate(QuarterCar.stack(cars), np.stack(pulses), TRUTH_RATE).x2dd)
    return sinks, 1.0 + x2dd / STANDARD_GRAVITY


@pytest.fixture(scope="module")
def outcomes() -> dict[float, list[tuple[str, float, hl.PeakInterval]]]:
    rng = np.random.default_rng(26)
    out: dict[float, list[tuple[str, float, hl.PeakInterval]]] = {8.0: [], 16.0: []}
    for name in list_airframes():
        frame = load_airframe(name)
        sinks, loads = _worlds(name, rng)
        for v0, load in zip(sinks, loads, strict=True):
            truth = float(load.max())
            measured_sink = v0 * float(rng.uniform(0.9, 1.1))
            for fs in out:
                step = TRUTH_RATE / fs
                idx = np.round(np.arange(rng.uniform(0, step), load.size - 1, step)).astype(int)
                ratios, _ = pulse_ratios(frame, measured_sink, fs)
                out[fs].append((name, truth, hl.peak_interval(float(load[idx].max()), fs, ratios)))
    return out


@pytest.mark.parametrize("fs", [8.0, 16.0])
def test_interval_covers_the_200_hz_peak(outcomes: dict[float, list[tuple[str, float, hl.PeakInterval]]], fs: float) -> None:
    rows = outcomes[fs]
    assert len(rows) == PER_AIRFRAME * len(list_airframes())
    covered = [iv.low <= truth <= iv.high for _, truth, iv in rows]
    assert np.mean(covered) >= COVERAGE_MIN, [(n, t, iv) for (n, t, iv), c in zip(rows, covered, strict=True) if not c]
    # the recorded peak never exceeds the truth (the interval's lower end is a reading of the same pulse)
    assert all(iv.low <= truth + 1e-9 for _, truth, iv in rows)


def test_interval_is_useful_at_16_hz(outcomes: dict[float, list[tuple[str, float, hl.PeakInterval]]]) -> None:
    """Not vacuous: at 16 Hz the interval's upper end lies within 50 % of the increment above the truth in most
    landings (a maintenance engineer can tell 2.0 g from 2.5 g); at 8 Hz it is wider than at 16 Hz."""
    width = {fs: np.median([(iv.high - iv.low) / (truth - 1.0) for _, truth, iv in rows]) for fs, rows in outcomes.items()}
    over = [(iv.high - truth) / (truth - 1.0) for _, truth, iv in outcomes[16.0]]
    assert np.median(over) < 0.5, over
    assert width[8.0] > width[16.0]
