"""JSBSim touchdown runs (gearmon.sim.touchdown): sink rate, contacts, mass, load factor, bad input.

Three models: the pa28 and 737 bundled with JSBSim and the repository's own uav20
(``aircraft/uav20``). Short records (0.5 s after touchdown) cover every model at every sink rate;
one full 15 s record per model covers the rollout and the summary.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gearmon.core.errors import ParameterError, SimulationError
from gearmon.core.units import LB_TO_KG, STANDARD_GRAVITY
from gearmon.sim.touchdown import TouchdownRun, run_touchdown

AIRCRAFT = Path(__file__).resolve().parents[1] / "aircraft"

#: model -> (main contacts, aircraft path)
MODELS = {
    "pa28": (("LEFT_MAIN", "RIGHT_MAIN"), None),
    "737": (("Left Main Gear", "Right Main Gear"), None),
    "uav20": (("LEFT_MAIN", "RIGHT_MAIN"), AIRCRAFT),
}
SINK_RATES = (0.5, 1.0, 2.0, 3.0)

#: Requested gross masses, all different from the default loadings (pa28 1980 lb = 898 kg,
#: 737 107000 lb = 48.5 t, uav20 20 kg), so that the fuel (737), the point masses (pa28 pilot,
#: uav20 payload) or both are changed. [kg]
MASSES = {"pa28": 950.0, "737": 50000.0, "uav20": 22.0}

#: Default loadings from the model XML: empty weight + point masses + fuel. [kg]
DEFAULT_MASSES = {"pa28": (1650 + 180 + 150) * LB_TO_KG, "737": (83000 + 24000) * LB_TO_KG, "uav20": 17.0 + 3.0}

SHORT = 0.5  # record length after touchdown of the sink-rate sweep [s]


def _run(model: str, sink_rate: float, **kwargs) -> TouchdownRun:
    mains, path = MODELS[model]
    return run_touchdown(model, sink_rate=sink_rate, main_contacts=mains, aircraft_path=path, **kwargs)


@pytest.fixture(scope="module")
def sweep() -> dict[tuple[str, float], TouchdownRun]:
    """Every model at every sink rate, at the masses of MASSES, short records."""
    return {(m, s): _run(m, s, mass=MASSES[m], duration=SHORT) for m in MODELS for s in SINK_RATES}


@pytest.fixture(scope="module")
def full() -> dict[str, TouchdownRun]:
    """One full-length record (15 s after touchdown, 1000 Hz) per model, default mass and speed."""
    return {m: _run(m, 2.0) for m in MODELS}


CASES = [(m, s) for m in MODELS for s in SINK_RATES]
IDS = [f"{m}-{s:g}" for m, s in CASES]


def _first_contact_of_any(run: TouchdownRun) -> float:
    return min(c.first_contact_time for c in run.contacts.values() if math.isfinite(c.first_contact_time))


@pytest.mark.parametrize(("model", "sink_rate"), CASES, ids=IDS)
def test_sink_rate_is_reproduced(sweep, model, sink_rate):
    """The CG sink speed at the first main-wheel contact is within 5 % of the request."""
    run = sweep[model, sink_rate]
    assert abs(run.sink_rate - sink_rate) <= 0.05 * sink_rate
    # sink_rate is the recorded CG vertical speed at touchdown_time
    assert run.vertical_speed[run.touchdown_index] == run.sink_rate


@pytest.mark.parametrize(("model", "sink_rate"), CASES, ids=IDS)
def test_first_main_contact(sweep, model, sink_rate):
    """touchdown_time is the first weight-on-wheel sample of a main gear; both mains touch."""
    run = sweep[model, sink_rate]
    mains = [run.contacts[name] for name in MODELS[model][0]]
    times = [c.first_contact_time for c in mains]
    assert all(math.isfinite(t) for t in times)
    assert run.touchdown_time == min(times) > 0.0
    k = run.touchdown_index
    assert any(c.wow[k] for c in mains)
    assert not any(c.wow[:k].any() for c in mains)
    # weight on wheel means a compressed strut carrying an upward force
    for c in mains:
        k0 = round(c.first_contact_time * run.fs)
        assert c.compression[k0] > 0.0
        assert c.force[k0 + 1] > 0.0
        assert c.force_rise_time > 0.0


@pytest.mark.parametrize(("model", "sink_rate"), CASES, ids=IDS)
def test_main_contact_sink_rates_follow_the_cg(sweep, model, sink_rate):
    """Each main wheel meets the runway at the CG sink speed within 20 %.

    The contact point moves at the CG velocity plus (p, q, r) x its lever arm; the descent is
    trimmed with zero body rates, so the two differ only by the rates picked up on the way down:
    the pitch-up from a nose wheel that touches first (bundled pa28: q ~ 0.1 rad/s on a 0.6 m
    arm, about 0.06 m/s) and the roll from an off-centre CG, and for the second main by the CG
    deceleration in the milliseconds after the first one touched. 20 % bounds those with room
    (the largest seen is about 5 %, pa28).
    """
    run = sweep[model, sink_rate]
    for name in MODELS[model][0]:
        contact = run.contacts[name]
        assert abs(contact.contact_sink_rate - run.sink_rate) <= 0.2 * run.sink_rate, name


@pytest.mark.parametrize(("model", "sink_rate"), CASES, ids=IDS)
def test_mass_is_the_requested_mass(sweep, model, sink_rate):
    """The run flies the requested gross mass; the weight is mass x standard gravity."""
    run = sweep[model, sink_rate]
    assert_allclose(run.mass, MASSES[model], rtol=1e-6)  # JSBSim stores lb and slug in doubles
    assert_allclose(run.weight, run.mass * STANDARD_GRAVITY, rtol=1e-12)


@pytest.mark.parametrize(("model", "sink_rate"), CASES, ids=IDS)
def test_load_factor_is_one_g_before_touchdown(sweep, model, sink_rate):
    """nz is 1 g within 0.04 from release to the first contact of any wheel.

    In a steady straight descent the specific force balances gravity: nz = cos(pitch) cos(roll)
    (runway at 45 deg N, where JSBSim's effective gravity is standard gravity), at least
    cos(6 deg) = 0.9945 for the approach attitudes here. The only change before contact is the
    ground effect growing over the last release_height (0.5 m) at constant alpha: the models'
    lift factors kCLge rise from release to contact by 1.2 % (737: 1.118 -> 1.131), 2.4 % (uav20:
    1.009 -> 1.034) and 3.5 % (pa28: 1.088 -> 1.126). 0.04 covers -0.006 to +0.035.
    """
    run = sweep[model, sink_rate]
    before = run.t < _first_contact_of_any(run)
    assert before.sum() >= 0.05 * run.fs  # at least 50 ms of free descent (pa28 at 3 m/s: nose after 0.1 s)
    assert np.all(np.abs(run.nz[before] - 1.0) <= 0.04)
    # trimmed at release, in the ground effect there: the lift carries the weight less the thrust's
    # share T sin(alpha) (T / W up to 0.15 at alpha up to 7 deg: below 2 %) and 1 - cos(gamma) (< 0.2 %)
    assert abs(run.lift[0] / run.weight - 1.0) <= 0.025
    assert abs(run.nz[0] - 1.0) <= 0.006


@pytest.mark.parametrize("model", list(MODELS))
def test_full_record_length_and_fields(full, model):
    """A full run covers touchdown + 15 s at the JSBSim rate; every array has one sample per step."""
    run = full[model]
    assert run.fs == 1000.0
    n = run.touchdown_index + round(15.0 * run.fs) + 1
    assert run.t.size == n
    assert_allclose(np.diff(run.t), 1.0 / run.fs, rtol=1e-9)
    assert_allclose(run.t[-1], run.touchdown_time + 15.0, atol=1.5 / run.fs)
    arrays = [run.cg_height, run.vertical_speed, run.airspeed, run.groundspeed, run.roll, run.pitch, run.heading]
    arrays += [run.p, run.q, run.r, run.nz, run.lift, run.latitude, run.longitude, run.altitude_msl, run.throttle]
    for c in run.contacts.values():
        arrays += [c.wow, c.force, c.compression]
    assert all(a.shape == (n,) for a in arrays)
    assert all(np.all(np.isfinite(a)) for a in arrays)
    assert run.contacts["NOSE" if model != "737" else "Nose Gear"].wow.any()  # it rolls out on three wheels
    # default loading when no mass is given
    assert_allclose(run.mass, DEFAULT_MASSES[model], rtol=1e-6)
    # throttle closed at touchdown (JSBSim's throttle position follows the command within a step)
    assert np.all(run.throttle[run.touchdown_index + 2 :] == 0.0)
    # runway at sea level: the CG altitude above sea level is its height above the runway (to 0.1 mm:
    # JSBSim's sea-level and terrain radii differ in the sixth digit)
    assert_allclose(run.altitude_msl, run.cg_height, atol=1e-4)
    assert_allclose(run.latitude[0], 45.0, atol=1e-6)


@pytest.mark.parametrize("model", list(MODELS))
def test_summary_is_json_ready(full, model):
    """to_dict holds scalars and per-contact scalars only and goes through json unchanged."""
    run = full[model]
    doc = run.to_dict()
    assert json.loads(json.dumps(doc)) == doc
    assert doc["sink_rate"] == run.sink_rate
    assert set(doc["contacts"]) == set(run.contacts)
    main = doc["contacts"][MODELS[model][0][0]]
    assert main["first_contact_time"] == run.contacts[MODELS[model][0][0]].first_contact_time


def test_uav20_geometry_and_static_deflection(full):
    """uav20 contact positions follow its XML; its main struts settle a few centimetres deep.

    XML (structural, x aft, z up): CG (0.70, 0, 0), nose (0.10, 0, -0.313), mains (0.80, +-0.40,
    -0.35) -> body axes about the CG (x forward, z down). Static deflection by design 25 mm:
    84.0 N on 3360 N/m; after 15 s of rollout, with the wing near zero lift, each main carries
    close to that.
    """
    run = full["uav20"]
    assert_allclose(run.contacts["NOSE"].position, (0.60, 0.0, 0.313), atol=1e-6)
    assert_allclose(run.contacts["LEFT_MAIN"].position, (-0.10, -0.40, 0.35), atol=1e-6)
    assert_allclose(run.contacts["RIGHT_MAIN"].position, (-0.10, 0.40, 0.35), atol=1e-6)
    for name in ("LEFT_MAIN", "RIGHT_MAIN"):
        assert 0.015 <= run.contacts[name].compression[-1] <= 0.035
    assert 10.0 <= run.mass <= 50.0


def test_lower_rate_is_honoured():
    """At 500 Hz, the lowest rate accepted, the samples are 2 ms apart."""
    run = _run("uav20", 1.0, rate=500.0, duration=0.2)
    assert run.fs == 500.0
    assert_allclose(np.diff(run.t), 2e-3, rtol=1e-9)
    assert abs(run.sink_rate - 1.0) <= 0.05


@pytest.mark.parametrize("sink_rate", [0.0, -1.0, math.nan, math.inf])
def test_non_positive_sink_rate_is_rejected(sink_rate):
    with pytest.raises(ParameterError, match="sink_rate"):
        _run("pa28", sink_rate)


@pytest.mark.parametrize("rate", [499.0, 100.0, 0.0])
def test_rate_below_500_hz_is_rejected(rate):
    with pytest.raises(ParameterError, match="rate"):
        _run("pa28", 1.0, rate=rate)


@pytest.mark.parametrize(
    "kwargs",
    [{"speed": -30.0}, {"mass": 0.0}, {"duration": 0.0}, {"release_height": -0.1}, {"flaps": 1.5}, {"speed": 0.8}],
    ids=["speed", "mass", "duration", "release_height", "flaps", "sink-above-speed"],
)
def test_bad_arguments_are_rejected(kwargs):
    with pytest.raises(ParameterError):
        _run("pa28", 1.0, **kwargs)


def test_unknown_model_names_the_model():
    with pytest.raises(SimulationError, match="no_such_aircraft"):
        run_touchdown("no_such_aircraft", sink_rate=1.0, main_contacts=("LEFT_MAIN",))
    with pytest.raises(SimulationError, match="pa28"):  # not in the repository's aircraft folder
        run_touchdown("pa28", sink_rate=1.0, main_contacts=("LEFT_MAIN",), aircraft_path=AIRCRAFT / "uav20")


def test_unknown_main_contact_is_rejected():
    with pytest.raises(ParameterError, match="LEFT_MAIN"):
        run_touchdown("737", sink_rate=1.0, main_contacts=("LEFT_MAIN",))


def test_unreachable_mass_is_rejected():
    """The 737's tanks hold 35400 lb: 83000 + 35400 lb = 53.7 t is the most it can weigh."""
    with pytest.raises(ParameterError, match="53705"):
        _run("737", 1.0, mass=60000.0)


def test_untrimmable_descent_names_model_speed_and_sink_rate():
    """At 20 m/s the pa28 is far below its stall speed: the trim fails and says where."""
    with pytest.raises(SimulationError, match=r"pa28.*20 m/s.*1 m/s"):
        _run("pa28", 1.0, speed=20.0)


# --------------------------------------------------------------------------------------------
# the sink rate at the first gear contact (issue 17)

PA28_GEAR = ("NOSE", "LEFT_MAIN", "RIGHT_MAIN")


@pytest.fixture(scope="module")
def pa28_pair() -> tuple[TouchdownRun, TouchdownRun]:
    """The pa28 at 2.5 m/s, the sink rate asked at the first main-wheel contact, and at the first gear contact."""
    return _run("pa28", 2.5, duration=SHORT), _run("pa28", 2.5, duration=SHORT, gear_contacts=PA28_GEAR)


def test_pa28_touches_nose_first_and_the_nose_brakes_the_cg(pa28_pair):
    """Issue 17's question, which sink rate is right: the bundled pa28's nose wheel touches 40-60 ms
    before its mains, and between the two the nose strut slows the CG. Asked at the first main
    contact, the CG was still sinking 10 % faster when the first wheel touched: that, the CG sink
    rate at the first gear contact, is the landing's sink rate (the usual definition)."""
    mains_run, _ = pa28_pair
    nose = mains_run.contacts["NOSE"].first_contact_time
    assert 0.030 <= mains_run.touchdown_time - nose <= 0.070  # the issue: 40-60 ms
    at_nose = mains_run.vertical_speed[round(nose * mains_run.fs)]
    assert at_nose > 1.1 * mains_run.sink_rate  # 2.80 vs 2.50 m/s: faster when the first wheel touched


def test_sink_rate_asked_at_the_first_gear_contact(pa28_pair):
    """With gear_contacts, touchdown_time is the first weight on any of them and the CG sink speed
    there is the one asked (within SINK_RATE_TOLERANCE, 1 %)."""
    _, run = pa28_pair
    first = min(run.contacts[name].first_contact_time for name in PA28_GEAR)
    assert run.touchdown_time == first == run.contacts["NOSE"].first_contact_time
    k = run.touchdown_index
    assert any(run.contacts[name].wow[k] for name in PA28_GEAR)
    assert not any(run.contacts[name].wow[:k].any() for name in PA28_GEAR)
    assert run.sink_rate == run.vertical_speed[k]
    assert run.sink_rate == pytest.approx(2.5, rel=0.01)
    # the mains still touch, later, slower
    mains = [run.contacts[name] for name in MODELS["pa28"][0]]
    assert all(c.first_contact_time > run.touchdown_time for c in mains)


def test_unknown_gear_contact_is_rejected():
    with pytest.raises(ParameterError, match="TAIL"):
        _run("pa28", 1.0, duration=SHORT, gear_contacts=("TAIL", "LEFT_MAIN"))
