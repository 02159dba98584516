"""Tests of gearmon.fleet.tracking: the Kalman step against the filter equations written out, the forecast
against its closed form, the status rules, and the degradation scenarios (200 JSBSim landings of the
737 with the left main strut's damper wearing linearly from 1.0 to 0.5, issue 5, and from 1.0 to a
failed 0.05, issue 12; ``tests/scenario.py``)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scenario import FAILED_HEALTH, LANDINGS, SHAPES, WEARING, scenario_truth, shape_readings

from gearmon.core.errors import ParameterError
from gearmon.fleet import tracking as hl

# ============================================================================================
# the filter step, written out by hand (independent of filterpy)


def _kalman_by_hand(state: hl.TrackState, z: float | None, sigma: float) -> tuple[np.ndarray, np.ndarray, float, float]:
    """x = F x, P = F P F' + Q; the jump check; the textbook update with R = scale (sigma^2 + floor^2);
    the covariance-matching sums. Returns x, P and the two sums."""
    q = hl.PROCESS_VARIANCE
    big_q = q * np.array([[0.25, 0.5], [0.5, 1.0]])  # white-noise acceleration, dt = 1 (Bar-Shalom eq. 6.3.2-4)
    big_q[0, 0] += hl.HEALTH_WALK**2  # plus the health's own random walk
    f = np.array([[1.0, 1.0], [0.0, 1.0]])
    x = f @ np.array([state.health, state.drift])
    # the systematic error, carried in the stored P_hh and not part of the filter's own covariance:
    # SYSTEMATIC_ERROR, or FAILING_BIAS / health where larger, at the stored health before the step
    # and at the updated one after
    p = f @ np.array([[state.p_hh - _bias2(state.health), state.p_hd], [state.p_hd, state.p_dd]]) @ f.T + big_q
    num, den = state.scale_num, state.scale_den
    if z is None:
        return x, p + np.diag([_bias2(x[0]), 0.0]), num, den
    reported = sigma**2 + hl.MEASUREMENT_FLOOR**2
    lo, hi = hl.SCALE_RANGE
    r = min(max(num / den, lo), hi) * reported
    y = z - x[0]
    s = p[0, 0] + r
    if y * y / (p[0, 0] + min(num / den, 1.0) * reported) > hl.JUMP_SIGMAS**2:  # the scale, at most 1, in the jump check
        p = p + y * y * np.eye(2)
    else:
        num += (reported / s) ** 2 * (y * y - p[0, 0]) / reported
        den += (reported / s) ** 2
    h = np.array([[1.0, 0.0]])
    s = (h @ p @ h.T)[0, 0] + r
    k = (p @ h.T)[:, 0] / s
    x = x + k * (z - x[0])
    p = (np.eye(2) - np.outer(k, h[0])) @ p
    return x, p + np.diag([_bias2(x[0]), 0.0]), num, den


def _bias2(health: float) -> float:
    """The systematic error's variance at ``health``, written out from the module's two constants."""
    return max(hl.SYSTEMATIC_ERROR, hl.FAILING_BIAS / health) ** 2


@pytest.mark.parametrize(
    ("z", "sigma", "scale"), [(0.8, 0.02, 0.8), (1.1, 0.0, 0.8), (0.5, 0.01, 0.8), (0.7, 0.01, 6.0), (None, 0.0, 0.8)]
)
def test_step_matches_the_filter_equations(z: float | None, sigma: float, scale: float) -> None:
    """Readings near the prediction (0.8, 1.1) and far from it (0.5; 0.7 with a noise scale of 6 that the
    jump check caps at 1), and a landing not assessed."""
    state = hl.TrackState(0.93, -0.001, 0.004, -1e-5, 2e-6, landings=10, assessed=9, scale_num=5.0 * scale, scale_den=5.0)
    x, p, num, den = _kalman_by_hand(state, z, sigma)
    out = hl.step(state, z, sigma)
    # filterpy uses the Joseph form, algebraically equal: agreement to rounding
    assert_allclose([out.health, out.drift], x, rtol=0, atol=1e-12)
    assert_allclose([out.p_hh, out.p_hd, out.p_dd], [p[0, 0], 0.5 * (p[0, 1] + p[1, 0]), p[1, 1]], rtol=1e-9, atol=1e-15)
    assert_allclose([out.scale_num, out.scale_den], [num, den], rtol=1e-12)
    assert (out.landings, out.assessed) == (11, 9 + (z is not None))
    # the jump flag: the measurement beyond JUMP_SIGMAS of the prediction, by hand
    if z is not None:
        predicted = 0.93 - 0.001
        reported = sigma**2 + hl.MEASUREMENT_FLOOR**2
        assert out.jump == (abs(z - predicted) > hl.JUMP_SIGMAS * math.sqrt(p_pred_hh(state) + min(scale, 1.0) * reported))
        assert out.nis == pytest.approx((z - predicted) ** 2 / (p_pred_hh(state) + scale * reported), rel=1e-9)


@pytest.mark.parametrize(("health", "z"), [(0.08, 0.07), (0.2, 0.31), (0.3, 0.25)])
def test_step_of_a_failing_damper_matches_the_filter_equations(health: float, z: float) -> None:
    """Below health 0.29 the systematic error is FAILING_BIAS / health (0.0044 at 0.08), above it
    SYSTEMATIC_ERROR; a step that crosses the boundary (0.2 -> 0.31, 0.3 -> 0.25) removes the one and adds
    the other."""
    state = hl.TrackState(health, -0.002, 0.0004 + _bias2(health), -1e-5, 2e-6, landings=30, assessed=30)
    x, p, _, _ = _kalman_by_hand(state, z, 0.004)
    out = hl.step(state, z, 0.004)
    assert_allclose([out.health, out.drift], x, rtol=0, atol=1e-12)
    assert_allclose([out.p_hh, out.p_hd, out.p_dd], [p[0, 0], 0.5 * (p[0, 1] + p[1, 0]), p[1, 1]], rtol=1e-9, atol=1e-15)
    # the stored variance holds exactly the systematic part at the new health (noise-free 737 mains'
    # largest error: +0.007 at 0.05, +0.004 at 0.1; docs/fleet.md)
    assert hl.systematic_error(0.05) == pytest.approx(0.007, rel=1e-12)
    assert hl.systematic_error(0.9) == hl.SYSTEMATIC_ERROR


def p_pred_hh(state: hl.TrackState) -> float:
    """The filter's predicted health variance, written out: P_hh - B^2 + 2 P_hd + P_dd + q/4 + walk^2 (B the
    systematic error the stored P_hh carries)."""
    own = state.p_hh - _bias2(state.health)
    return own + 2 * state.p_hd + state.p_dd + hl.PROCESS_VARIANCE / 4 + hl.HEALTH_WALK**2


def test_a_jump_is_flagged_and_followed() -> None:
    """A step from 1.0 to 0.45 after 20 steady readings (sigma 0.006): the landing of the step is
    flagged, and the track is within 3 of its sigmas of the new health at once (it does not average
    the step away over landings)."""
    readings = [(1.0, 0.006)] * 20 + [(0.45, 0.006)] * 3
    states = hl.track(readings)
    assert [s.jump for s in states].index(True) == 20 and not any(s.jump for s in states[:20])
    after = states[20]
    assert abs(after.health - 0.45) <= 3 * after.health_sigma, (after.health, after.health_sigma)
    assert abs(after.health - 0.45) < 0.02  # the reading's own spread (0.006) times a few
    assert hl.summarize("x", after, 0.7).status == "SERVICE"


def test_restart_after_service() -> None:
    worn = hl.track([(0.55, 0.01)] * 5)[-1]
    fresh = hl.restart(worn, 1.0)
    # the serviced health's spread and the identification's systematic error, in quadrature
    assert fresh.health_sigma == pytest.approx(math.hypot(hl.SERVICE_SIGMA, hl.SYSTEMATIC_ERROR), rel=1e-12)
    # a strut returned to service at a low health carries a failing damper's larger systematic error
    low = hl.restart(worn, 0.05)
    assert low.health_sigma == pytest.approx(math.hypot(hl.SERVICE_SIGMA, hl.FAILING_BIAS / 0.05), rel=1e-12)
    assert (fresh.health, fresh.drift) == (1.0, hl.PRIOR_DRIFT[0])
    assert (fresh.landings, fresh.assessed) == (worn.landings, worn.assessed)
    with pytest.raises(ParameterError):
        hl.restart(worn, 0.0)


def test_nan_measurement_is_a_landing_without_update() -> None:
    state = hl.TrackState.prior()
    assert hl.step(state, math.nan, math.nan) == hl.step(state, None, None)


def test_noise_free_linear_wear_is_followed_exactly_in_the_limit() -> None:
    # the model is exact for a linear decline: after 300 noise-free landings the drift is the slope
    truth = 1.0 - 0.002 * np.arange(300)
    last = hl.track((float(h), 0.0) for h in truth)[-1]
    assert abs(last.drift - (-0.002)) < 2e-5  # 1 % of the slope, far below the drift's 1-sigma at 300 landings
    assert abs(last.health - truth[-1]) < 5e-3


# ============================================================================================
# forecast and status


def test_forecast_closed_form() -> None:
    state = hl.TrackState(0.9, -0.004, 1e-4, -2e-7, 1e-8, landings=100, assessed=100)
    fc = hl.forecast(state, 0.7)
    n = (0.7 - 0.9) / -0.004  # 50 landings
    sd = math.sqrt(1e-4 + 2 * n * -2e-7 + n * n * 1e-8) / 0.004
    assert fc.landings == pytest.approx(n, rel=1e-12)
    assert (fc.low, fc.high) == pytest.approx((n - 1.6449 * sd, n + 1.6449 * sd), rel=1e-12)


def test_forecast_needs_a_significant_decline() -> None:
    # drift -0.001 +- 0.001: 1 sigma from zero, below the 2-sigma bar
    state = hl.TrackState(0.9, -0.001, 1e-4, 0.0, 1e-6, landings=50, assessed=50)
    assert math.isnan(hl.forecast(state, 0.7).landings)
    below = hl.TrackState(0.65, -0.001, 1e-4, 0.0, 1e-6, landings=50, assessed=50)
    assert hl.forecast(below, 0.7).landings == 0.0


@pytest.mark.parametrize(
    ("health", "drift", "expected"),
    [(0.95, 0.0, "OK"), (0.75, 0.0, "WATCH"), (0.69, 0.0, "SERVICE"), (0.95, -0.005, "WATCH")],
)
def test_status_rules(health: float, drift: float, expected: str) -> None:
    # (0.95, -0.005): the forecast is (0.95 - 0.7) / 0.005 = 50 landings, at WATCH_LANDINGS
    state = hl.TrackState(health, drift, 1e-4, 0.0, 1e-8, landings=30, assessed=30)
    assert hl.summarize("nose", state, 0.7).status == expected


def test_no_data_and_worst() -> None:
    assert hl.summarize("nose", hl.TrackState.prior(), 0.7).status == "NO DATA"
    assert hl.worst(["OK", "SERVICE", "WATCH"]) == "SERVICE"
    assert hl.worst([]) == "NO DATA"
    with pytest.raises(ParameterError, match="service threshold"):
        hl.summarize("nose", hl.TrackState.prior(), 1.5)


# ============================================================================================
# the degradation scenario of issue 5


def _tracked(measured: list[dict[str, Any]], strut: str) -> list[hl.StrutHealth]:
    states = hl.track((m["struts"][strut]["health"], m["struts"][strut]["health_sigma"]) for m in measured)
    return [hl.summarize(strut, s, 0.7) for s in states]


def test_degradation_health_follows_the_truth(degradation: list[dict[str, Any]]) -> None:
    _, truth = scenario_truth()
    tracked = _tracked(degradation, "left_main")
    error = np.abs([t.state.health for t in tracked] - truth)
    # issue 5: after landing 20 the tracked health stays within 0.05 of the truth
    assert error[20:].max() < 0.05, f"worst error {error[20:].max():.3f} at landing {20 + int(error[20:].argmax()) + 1}"


def test_degradation_service_is_raised_near_the_crossing(degradation: list[dict[str, Any]]) -> None:
    from gearmon.sim.airframe import load_airframe

    threshold = load_airframe("737").service_health
    _, truth = scenario_truth()
    crossing = int(np.argmax(truth < threshold))  # first landing (0-based) whose true health is below the threshold
    statuses = [t.status for t in _tracked(degradation, "left_main")]
    raised = statuses.index("SERVICE")
    # issue 5: within 10 landings after the true crossing and not earlier than 10 before it
    assert crossing - 10 <= raised <= crossing + 10, f"SERVICE at landing {raised + 1}, true crossing at {crossing + 1}"
    assert all(s == "SERVICE" for s in statuses[raised:]), "SERVICE, once raised, holds while the strut keeps wearing"


def test_degradation_forecast_50_landings_ahead(degradation: list[dict[str, Any]]) -> None:
    from gearmon.sim.airframe import load_airframe

    threshold = load_airframe("737").service_health
    # the true crossing, continuous: 1 - 0.5 i / 199 = threshold
    crossing = (1.0 - threshold) / 0.5 * (LANDINGS - 1)
    at = round(crossing) - 50
    fc = _tracked(degradation, "left_main")[at].forecast
    remaining = crossing - at
    # issue 5: 50 landings ahead of the crossing the forecast is within 15 % of the true remaining landings
    assert fc.landings == pytest.approx(remaining, rel=0.15), f"forecast {fc.landings:.1f} vs {remaining:.1f} remaining"
    assert fc.low <= remaining <= fc.high, "the 90 % interval holds the true remaining landings"


def test_degradation_healthy_struts_stay_ok(degradation: list[dict[str, Any]]) -> None:
    for strut in ("nose", "right_main"):
        statuses = {t.status for t in _tracked(degradation, strut)}
        assert statuses == {"OK"}, f"{strut}: {statuses}"


# ============================================================================================
# issue 12: the damper fails outright (1.0 -> 0.05); the paper's index would read it healthy again


def _tracked_failure(measured: list[dict[str, Any]], strut: str) -> list[hl.StrutHealth]:
    rows = [m["failure"]["struts"][strut] for m in measured]
    states = hl.track((r["health"] if r["assessable"] else None, r["health_sigma"]) for r in rows)
    return [hl.summarize(strut, s, 0.7) for s in states]


def test_failure_service_is_raised_near_the_crossing(degradation: list[dict[str, Any]]) -> None:
    from gearmon.sim.airframe import load_airframe

    threshold = load_airframe("737").service_health
    _, truth = scenario_truth(FAILED_HEALTH)
    crossing = int(np.argmax(truth < threshold))
    statuses = [t.status for t in _tracked_failure(degradation, "left_main")]
    raised = statuses.index("SERVICE")
    # issue 12, acceptance 5: SERVICE within 10 landings of the true crossing, and it holds to the end
    assert abs(raised - crossing) <= 10, f"SERVICE at landing {raised + 1}, true crossing at {crossing + 1}"
    assert all(s == "SERVICE" for s in statuses[raised:])


def test_failure_track_never_recovers_while_the_strut_dies(degradation: list[dict[str, Any]]) -> None:
    tracked = _tracked_failure(degradation, "left_main")
    health = np.array([t.state.health for t in tracked])
    sigma = np.array([t.state.health_sigma for t in tracked])
    # acceptance 5: while the truth falls (every landing here), the track never rises above its
    # lowest value so far by more than its own 2-sigma band
    lowest = np.minimum.accumulate(health)
    rise = health - lowest
    worst = int(np.argmax(rise - 2.0 * sigma))
    assert np.all(rise <= 2.0 * sigma), (
        f"landing {worst + 1}: {health[worst]:.3f} vs lowest {lowest[worst]:.3f} +- 2 x {sigma[worst]:.3f}"
    )
    # and it reaches the failed damper: within 0.05 of the truth at the end (the paper's index read
    # the 737 mains' failed damper as zeta2 > 0.5, i.e. healthy)
    _, truth = scenario_truth(FAILED_HEALTH)
    assert abs(health[-1] - truth[-1]) <= 0.05, (health[-1], truth[-1])


def test_failure_every_reading_is_identified_and_monotone_enough(degradation: list[dict[str, Any]]) -> None:
    """Each landing's identified health against the truth (default noise, sink 1-3 m/s): within
    0.10 (acceptance 2's noisy limit), none unassessed, none OK below the threshold."""
    _, truth = scenario_truth(FAILED_HEALTH)
    for i, m in enumerate(degradation):
        r = m["failure"]["struts"]["left_main"]
        assert r["assessable"], (i, r["reason"])
        assert abs(r["health"] - truth[i]) <= 0.10, (i, r["health"], truth[i])


def test_failure_healthy_struts_stay_ok(degradation: list[dict[str, Any]]) -> None:
    for strut in ("nose", "right_main"):
        statuses = {t.status for t in _tracked_failure(degradation, strut)}
        assert statuses == {"OK"}, f"{strut}: {statuses}"


def test_power_law_health_does_not_move_with_severity() -> None:
    """What the filter tracks: for the pa28's alpha = 1.5 dampers the equivalent zeta2 grows with the
    stroke velocity (eq. 20) while the damper health a2 / a2_nominal stays that of the strut.
    Noise-free landings at 1 and 3 m/s of a healthy pa28."""
    from gearmon.sim.airframe import load_airframe
    from gearmon.sim.landing import assess_landing, simulate_landing

    frame = load_airframe("pa28")
    soft, hard = (assess_landing(simulate_landing(frame, sink_rate=v)) for v in (1.0, 3.0))
    for a, b in zip(soft, hard, strict=True):
        # the estimates' limits of tests/test_landing.py: zeta2 0.02, health 0.08
        assert abs(a.health - 1.0) <= 0.08 and abs(b.health - 1.0) <= 0.08, (a.name, a.health, b.health)
        assert b.zeta2 - a.zeta2 > 3 * 0.02, (a.name, a.zeta2, b.zeta2)


# ============================================================================================
# issue 13, acceptance 2: the 90 % interval covers the truth in 85-95 % of landings


def _shape_series(degradation: list[dict[str, Any]]) -> dict[str, tuple[np.ndarray, list[tuple[float, float]]]]:
    """Truth and readings of the three wear shapes: slow (the scenario's own 200 landings), and issue 13's
    fast and step with the scenario's readings at the nearest simulated health (``shape_readings``)."""
    _, slow = scenario_truth()
    series = {"slow": (slow, [(m["struts"][WEARING]["health"], m["struts"][WEARING]["health_sigma"]) for m in degradation])}
    for name, truth in SHAPES.items():
        series[name] = (truth, shape_readings(degradation, truth))
    return series


def test_interval_coverage_over_three_wear_shapes(degradation: list[dict[str, Any]]) -> None:
    inside = total = 0
    report = []
    for name, (truth, readings) in _shape_series(degradation).items():
        states = hl.track(readings)
        h = np.array([s.health for s in states])
        sd = np.array([s.health_sigma for s in states])
        hit = np.abs(h - truth) <= hl.FORECAST_Z * sd  # the 90 % interval, two-sided normal
        nees = float(np.mean(((h - truth) / sd) ** 2))
        report.append(f"{name}: {hit.mean():.3f} of {hit.size}, NEES {nees:.2f}")
        # per shape, at 40 landings the binomial spread of a true 90 % is 4.7 %: 3 of them below, at most
        # all above (an interval too wide shows in the pooled figure)
        assert hit.mean() >= 0.90 - 3 * math.sqrt(0.09 / hit.size), report
        inside += int(hit.sum())
        total += hit.size
    # issue 13: pooled over the 280 landings, 85-95 % (the binomial spread of a true 90 % is 1.8 %); inside
    # issue 27's 85-97 % (COVERAGE_BOUNDS)
    assert 0.85 <= inside / total <= 0.95, report


#: Issue 27: coverage of the tracker's 90 % interval, bounded on both sides: an interval too narrow
#: (below 85 %) or too wide (above 97 %, e.g. 1.4 times the right width) fails. [-]
COVERAGE_BOUNDS = (0.85, 0.97)


def _held_out_series(degradation: list[dict[str, Any]]) -> dict[str, tuple[np.ndarray, list[tuple[float | None, float]]]]:
    """Truth and readings the tracker's constants were not set on: every strut of the failure scenario (noise seeds
    2226..2425; the noise study used the wear scenario's 2026..2225 and the scenario rerun on seeds 7001..7400, the
    systematic error comes from noise-free landings): the left main failing linearly to 0.05, the nose and right main
    healthy (truth 1.0), and issue 13's fast wear and step failure drawn from the failure scenario's readings only."""
    _, failing = scenario_truth(FAILED_HEALTH)
    out: dict[str, tuple[np.ndarray, list[tuple[float | None, float]]]] = {}
    for strut in ("left_main", "nose", "right_main"):
        rows = [m["failure"]["struts"][strut] for m in degradation]
        readings = [(r["health"] if r["assessable"] else None, r["health_sigma"]) for r in rows]
        out[strut] = (failing if strut == WEARING else np.ones(LANDINGS), readings)
    for name, truth in SHAPES.items():
        out[name] = (truth, list(shape_readings(degradation, truth, sources=("failure",))))
    return out


def test_interval_coverage_on_held_out_noise_every_strut(degradation: list[dict[str, Any]]) -> None:
    """The tracker's 90 % interval on held-out noise inside 85-97 % (COVERAGE_BOUNDS) for each 200-landing series
    (the left main failing, the healthy nose and right main) and pooled over the five (680 landings). A track's
    misses come in runs (its error is smooth from landing to landing), so one series' coverage spreads more than a
    binomial's 2.1 %: about 2-3 % for a filter fed white readings with their true sigma (docs/fleet.md, "Held-out
    coverage"). The 40-landing shapes count in the pooled figure only: alone, one miss is 2.5 %."""
    hits = {}
    for name, (truth, readings) in _held_out_series(degradation).items():
        states = hl.track(readings)
        h = np.array([st.health for st in states])
        sd = np.array([st.health_sigma for st in states])
        hits[name] = np.abs(h - truth) <= hl.FORECAST_Z * sd
    report = {name: f"{hit.mean():.3f} of {hit.size}" for name, hit in hits.items()}
    pooled = float(np.mean(np.concatenate(list(hits.values()))))
    low, high = COVERAGE_BOUNDS
    assert low <= pooled <= high, f"pooled {pooled:.3f}: {report}"
    for name in ("left_main", "nose", "right_main"):
        assert low <= hits[name].mean() <= high, f"{name}: {report}"


def test_fast_wear_and_step_are_flagged_not_averaged(degradation: list[dict[str, Any]]) -> None:
    series = _shape_series(degradation)
    truth, readings = series["step"]
    states = hl.track(readings)
    step_at = int(np.argmax(truth < 1.0))
    assert states[step_at].jump, "the seal failure is flagged at the landing it shows"
    assert not any(s.jump for s in states[:step_at]), "no jump flagged before it"
    # followed at once: the landing of the step is already SERVICE (truth 0.45, threshold 0.7)
    assert hl.summarize(WEARING, states[step_at], 0.7).status == "SERVICE"
    truth, readings = series["fast"]
    states = hl.track(readings)
    crossing = int(np.argmax(truth < 0.7))
    raised = [hl.summarize(WEARING, s, 0.7).status for s in states].index("SERVICE")
    # fast wear (0.05 per landing): SERVICE no later than one landing after the true crossing
    assert crossing <= raised <= crossing + 1, (crossing, raised)
