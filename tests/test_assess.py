"""The per-strut assessment: sampling refusals, the paper's reading beside the identification, the
descending-branch warning, bottoming, the cache."""

from __future__ import annotations

import math

import numpy as np

from gearmon.core import assess
from gearmon.core.calibration import Calibration
from gearmon.core.rules import verdict
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar, simulate

CAR = QuarterCar.from_ratios(mu=8.0, omega1=2 * math.pi * 12, omega2=2 * math.pi * 1.5, zeta1=0.05, zeta2=0.5, M=400.0)
#: A transport main strut: mass ratio 38, where the paper's index has its minimum near zeta2 = 0.28.
HEAVY = QuarterCar.from_ratios(mu=38.0, omega1=2 * math.pi * 11.5, omega2=2 * math.pi * 1.0, zeta1=0.05, zeta2=0.7, M=25000.0)


def records(fs: float, car: QuarterCar = CAR, v0: float = 1.5) -> tuple[np.ndarray, np.ndarray]:
    r = simulate(car, GaussianPulse(v0, 0.015, assess.PRE_CONTACT + 0.045).sample(1000.0, 15.0), 1000.0)
    step = round(1000.0 / fs)
    return r.x1dd[::step], r.x2dd[::step]


def run(gear, fuselage, fs, car=CAR, cache=None, nominal=CAR, travel=math.inf):
    nuisance = {"zeta1": (0.0, 0.1), "sigmas": (0.01, 0.02)}
    return assess.assess_strut(
        "s", gear, fuselage, fs, nominal, nominal_a2=float(nominal.a2), cache=cache, travel=travel, **nuisance
    )


def test_too_slow_a_sampling_rate_is_not_assessable():
    """f_c = 1.5 Hz needs 4 x 1.35 x 1.5 = 8.1 Hz; 5 Hz is refused with both figures."""
    gear, fus = records(5.0)
    a = run(gear, fus, 5.0)
    assert not a.assessable and a.reason.startswith("not assessable at 5 Hz, needs 8.1 Hz")
    assert a.to_dict()["zeta2"] is None and a.to_dict()["health"] is None


def test_linear_strut_reads_back_both_ways_and_the_cache_is_used():
    """Healthy linear strut at the paper's kind of mass ratio: both readings agree with zeta2 = 0.5."""
    gear, fus = records(200.0)
    cache: dict[str, Calibration] = {}
    a = run(gear, fus, 200.0, cache=cache)
    # the paper's reading: within its nuisance spread (3 sigma) and the grid step
    assert a.assessable and abs(a.paper_zeta2 - 0.5) <= 3 * a.paper_zeta2_sigma + 1e-3
    # ... and that allowance itself within the 0.02 in zeta2 a noise-free reading must meet (issue 4's
    # acceptance, tests/test_analyze.py LIMITS), so a spread grown too wide cannot widen this check
    assert 3 * a.paper_zeta2_sigma + 1e-3 <= 0.02, a.paper_zeta2_sigma
    # the identification, noise-free on the model it fits: zeta2, health and stiffness to 0.5 %
    # (200 Hz records of a 1 kHz simulation; docs/identification.md)
    assert abs(a.zeta2 - 0.5) <= 0.0025 and abs(a.health - 1.0) <= 0.005 and abs(a.stiffness_ratio - 1.0) <= 0.005
    assert abs(a.frequency_identified - 1.5) <= 0.0075
    assert not a.warnings and not a.bottomed and verdict(a, 0.7) == "OK"
    assert len(cache) == 1
    (cal,) = cache.values()
    again = run(gear, fus, 200.0, cache=cache)
    assert len(cache) == 1 and next(iter(cache.values())) is cal and again == a


def test_a_failed_damper_on_a_heavy_strut_reads_failed_and_the_paper_index_is_flagged():
    """Mass ratio 38, damper at 5 % of nominal (zeta2 0.035): Id is on its descending branch and the
    calibration reads a healthy strut; the identification reads the truth and the verdict is SERVICE."""
    worn = HEAVY.replace(a2=0.05 * float(HEAVY.a2))
    gear, fus = records(200.0, worn, v0=2.0)
    a = run(gear, fus, 200.0, car=worn, nominal=HEAVY)
    assert a.paper_zeta2 > 0.5  # the paper's reading of a strut whose true zeta2 is 0.035
    assert abs(a.zeta2 - 0.035) <= 0.002 and abs(a.health - 0.05) <= 0.003
    assert verdict(a, 0.7) == "SERVICE"
    (warning,) = a.warnings
    assert warning.startswith("paper's index on its descending branch") and "0.035" in warning


def test_low_stiffness_is_serviced():
    soft = CAR.replace(k2=0.7 * float(CAR.k2))
    gear, fus = records(200.0, soft)
    a = run(gear, fus, 200.0, car=soft)
    # k2/M read to 0.5 %; the nominal fc is now 1/sqrt(0.7) = 1.2 times the strut's own frequency
    assert abs(a.stiffness_ratio - 0.7) <= 0.0035 and abs(a.health - 1.0) <= 0.005
    assert verdict(a, 0.7) == "SERVICE"


def test_a_stroke_beyond_the_travel_is_a_bottoming():
    gear, fus = records(200.0)
    free = run(gear, fus, 200.0)
    # the strut's own peak compression, from the model's states, against the integrated records
    r = simulate(CAR, GaussianPulse(1.5, 0.015, assess.PRE_CONTACT + 0.045).sample(1000.0, 15.0), 1000.0)
    assert abs(free.peak_stroke - float(np.max(r.stroke))) <= 1e-3
    a = run(gear, fus, 200.0, travel=0.5 * free.peak_stroke)
    assert a.bottomed and verdict(a, 0.7) == "INSPECT"
    assert any(w.startswith("bottomed out") for w in a.warnings)


def test_records_without_motion_are_not_identified():
    n = 3000
    a = run(np.full(n, 9.81), np.full(n, 9.81), 200.0)
    assert not a.assessable and a.reason
    assert math.isnan(a.health) and verdict(a, 0.7) == "NOT ASSESSED"
