"""The per-strut assessment: sampling refusals, calibration failures, the cache."""

from __future__ import annotations

import math

import numpy as np

from gearmon import assess
from gearmon.calibration import Calibration
from gearmon.shock import GaussianPulse
from gearmon.strut import QuarterCar, simulate

CAR = QuarterCar.from_ratios(mu=8.0, omega1=2 * math.pi * 12, omega2=2 * math.pi * 1.5, zeta1=0.05, zeta2=0.5, M=400.0)


def records(fs: float, car: QuarterCar = CAR) -> tuple[np.ndarray, np.ndarray]:
    r = simulate(car, GaussianPulse(1.5, 0.015, assess.PRE_CONTACT + 0.045).sample(1000.0, 15.0), 1000.0)
    step = round(1000.0 / fs)
    return r.x1dd[::step], r.x2dd[::step]


def run(gear, fuselage, fs, car=CAR, cache=None):
    nuisance = {"zeta1": (0.0, 0.1), "sigmas": (0.01, 0.02), "contact_sink_rate": 1.5}
    return assess.assess_strut("s", gear, fuselage, fs, car, nominal_a2=float(car.a2), cache=cache, **nuisance)


def test_too_slow_a_sampling_rate_is_not_assessable():
    """f_c = 1.5 Hz needs 4 x 1.35 x 1.5 = 8.1 Hz; 5 Hz is refused with both figures."""
    gear, fus = records(5.0)
    a = run(gear, fus, 5.0)
    assert not a.assessable and a.reason.startswith("not assessable at 5 Hz, needs 8.1 Hz")
    assert a.to_dict()["zeta2"] is None


def test_linear_strut_reads_back_and_the_cache_is_used():
    """A linear strut: zeta2 within its nuisance spread (3 sigma) of 0.5 and health = zeta2 / 0.5."""
    gear, fus = records(200.0)
    cache: dict[str, Calibration] = {}
    a = run(gear, fus, 200.0, cache=cache)
    assert a.assessable and abs(a.zeta2 - 0.5) <= 3 * a.zeta2_sigma + 1e-3
    assert math.isclose(a.health, a.zeta2 / 0.5, rel_tol=1e-12)
    assert len(cache) == 1
    (cal,) = cache.values()
    again = run(gear, fus, 200.0, cache=cache)
    assert len(cache) == 1 and next(iter(cache.values())) is cal and again == a


def test_a_calibration_that_cannot_be_inverted_is_reported(monkeypatch):
    """A power-law strut whose index falls with health at this sink rate: not assessable, with the reason."""
    car = CAR.replace(alpha=1.5)
    gear, fus = records(200.0, car)

    def falling(*args, **kwargs):
        grid = np.asarray(assess.HEALTH_GRID)
        return Calibration("health", grid, np.linspace(0.9, 0.5, grid.size)[None, :], {}, 9.42, 8.0, 500.0, 15.0, 1.5)

    monkeypatch.setattr(assess, "health_calibration", falling)
    a = run(gear, fus, 200.0, car)
    assert not a.assessable and "no rising branch" in a.reason and "1.50 m/s contact" in a.reason
    assert math.isfinite(a.damping_index)
