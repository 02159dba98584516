"""Struts identified from the CG IMU alone (issue 16, acceptance 1): ``gearmon.core.cg_only``.

Every shipped airframe (``template_ga`` is ``pa28``'s file without its gear streams, which
``cg_only=True`` ignores anyway: the same case) at sink rates 1 and 3 m/s (one JSBSim run each, reused over the strut
conditions), every strut worn to h in {0.05, 0.2, 0.45, 0.8, 1.2}, the airframe's default noise on
every sensor (the gyros' included, which the rigid-body transfer differentiates). Each landing is
written as a MAVLink log by ``gearmon simulate --tlog``'s writer and analysed by ``analyze_log``
with ``cg_only=True``: the gear streams in the log are ignored. The truth is the health each oleo
model was simulated with and its physical zeta2 (eq. 8 at the simulated peak stroke velocity).
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np
import pytest

AIRFRAMES = ("737", "pa28", "uav20", "template_uav")
SINK_RATES = (1.0, 3.0)
HEALTH = (0.05, 0.2, 0.45, 0.8, 1.2)
#: Noise seeds: landing k of each series uses SEED + k (k = 0..4). The CG-only standard errors (the
#: rest samples' noise plus the residual's Newey-West beyond it, ``cg_only._fitted``;
#: ``assess.MODEL_ERROR``) and the precision gate were set on seeds 16-20; this sweep runs on
#: 1016-1020, held out from them. [-]
SEED = 1016
#: Issue 16, acceptance 1: zeta2 within 0.05 and health within 0.15 of the physical truth. [-]
ZETA_LIMIT = 0.05
HEALTH_LIMIT = 0.15
#: ... and the standard error covering the truth: within 1.645 sigma (the two-sided 90 % normal
#: interval, as the two-accelerometer tests read "covering") in 85-97 % of the struts read (issue 27,
#: acceptance 3: below 85 % the intervals are too narrow, above 97 % too wide: 1.4 times the right width
#: covers 98 %). Over about 115 struts the binomial spread of a true 90 % is 2.8 %. [-]
COVERAGE_BOUNDS = (0.85, 0.97)
Z90 = 1.645


def _one_airframe_sink(args: tuple[str, float, str]) -> list[dict[str, Any]]:
    """Every health for one airframe at one sink rate (one JSBSim run), analysed from the CG IMU."""
    aircraft, sink, tmp = args
    from gearmon.pipeline.analyze import analyze_log
    from gearmon.sim.airframe import load_airframe
    from gearmon.sim.landing import simulate_landing
    from gearmon.sim.synthetic import flight_record
    from gearmon.telemetry.writer import write_tlog

    frame = load_airframe(aircraft)
    rows: list[dict[str, Any]] = []
    run = None
    for k, h in enumerate(HEALTH):
        landing = simulate_landing(
            frame, sink_rate=sink, health={s.name: h for s in frame.struts}, noise=frame.noise_rms, seed=SEED + k, run=run
        )
        run = landing.run
        path = Path(tmp) / f"{aircraft}-{sink:g}-{h:g}.tlog"
        write_tlog(path, flight_record(landing))
        (analysed,) = analyze_log(path, frame, cg_only=True).landings
        path.unlink()
        got = {s.assessment.name: s.to_dict() for s in analysed.struts}
        for s in landing.struts:
            rows.append(
                {
                    "aircraft": aircraft, "sink": sink, "health_true": h, "strut": s.name, "service": frame.service_health,
                    "zeta2_true": s.zeta2_true, "contact_sink_rate": s.contact_sink_rate, "cg": got[s.name],
                }
            )  # fmt: skip
    return rows


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> list[dict[str, Any]]:
    """6 JSBSim runs x 5 healths on two processes."""
    tmp = str(tmp_path_factory.mktemp("cg"))
    jobs = [(a, s, tmp) for a in AIRFRAMES for s in SINK_RATES]
    with ProcessPoolExecutor(max_workers=2, mp_context=get_context("spawn")) as pool:
        return [row for rows in pool.map(_one_airframe_sink, jobs) for row in rows]


def _label(r: dict[str, Any]) -> tuple[Any, ...]:
    c = r["cg"]
    return (r["aircraft"], r["sink"], r["strut"], r["health_true"], c["health"], c["health_sigma"], r["zeta2_true"], c["zeta2"])


def test_every_strut_is_identified_from_the_cg_imu_or_refused_with_why(sweep: list[dict[str, Any]]) -> None:
    assert len(sweep) == len(AIRFRAMES) * len(SINK_RATES) * len(HEALTH) * 3
    for r in sweep:
        c = r["cg"]
        if c["assessable"]:
            assert c["method"] == "cg_only" and c["identification_method"] == "cg_only", c
            # the paper's index needs the gear record: not computed
            assert c["damping_index"] is None and c["paper_zeta2"] is None, c
        else:
            assert c["verdict"] == "NOT ASSESSED" and c["reason"], c
    # the main struts carry the landing: every one of them is identified
    mains = [r for r in sweep if r["strut"].endswith("main")]
    refused = [(_label(r), r["cg"]["reason"]) for r in mains if not r["cg"]["assessable"]]
    assert not refused, refused


def test_cg_only_reads_the_truth(sweep: list[dict[str, Any]]) -> None:
    """Every strut the CG IMU reads is within the issue's limits. A reading whose own 90 % interval
    is wider than them is refused as imprecise (``assess.CG_ONLY_HEALTH_PRECISION``): measured, 5 of
    40 noses, all healthy, none failed, no main (the mains are all read, the test above)."""
    assessed = [r for r in sweep if r["cg"]["assessable"]]

    def within(r: dict[str, Any]) -> bool:
        return abs(r["cg"]["health"] - r["health_true"]) <= HEALTH_LIMIT and abs(r["cg"]["zeta2"] - r["zeta2_true"]) <= ZETA_LIMIT

    bad = [_label(r) for r in assessed if not within(r)]
    assert not bad, f"{len(bad)} struts beyond health {HEALTH_LIMIT} or zeta2 {ZETA_LIMIT}: {bad}"
    imprecise = [r for r in sweep if "imprecise" in (r["cg"]["reason"] or "")]
    # the gate refuses healthy noses only: a failed strut is never hidden behind "imprecise"
    assert all(r["strut"] == "nose" and r["health_true"] >= r["service"] for r in imprecise), [_label(r) for r in imprecise]
    noses = [r for r in sweep if r["strut"] == "nose"]
    # the CG IMU must still read most noses: issue 24's acceptance 1 lets a nose be refused as
    # imprecise on at most 20 % of noses
    assert len(imprecise) <= len(noses) // 5, [_label(r) for r in imprecise]


def test_no_failed_strut_reads_ok_from_the_cg_imu(sweep: list[dict[str, Any]]) -> None:
    for r in sweep:
        if r["health_true"] < r["service"]:
            assert r["cg"]["verdict"] != "OK", _label(r)


def test_cg_only_standard_errors_cover_the_truth(sweep: list[dict[str, Any]]) -> None:
    assessed = [r for r in sweep if r["cg"]["assessable"]]
    for key, truth in (("health", "health_true"), ("zeta2", "zeta2_true")):
        covered = [abs(r["cg"][key] - r[truth]) <= Z90 * r["cg"][f"{key}_sigma"] for r in assessed]
        misses = [_label(r) for r, ok in zip(assessed, covered, strict=True) if not ok]
        share = float(np.mean(covered))
        print(f"CG-only {key} coverage {share:.3f} of {len(assessed)} struts (seeds {SEED}-{SEED + len(HEALTH) - 1})")
        low, high = COVERAGE_BOUNDS
        assert low <= share <= high, f"{key}: {share:.3f} of {len(assessed)} within 1.645 sigma: {misses}"


def test_a_record_too_slow_for_the_strut_is_refused_with_the_rate_it_needs() -> None:
    from gearmon.core import cg_only
    from gearmon.sim.airframe import load_airframe

    frame = load_airframe("737")
    nose = next(s for s in frame.struts if s.name == "nose")
    car = frame.quarter_car(nose)
    fc = float(car.fc)
    # RATE_FACTOR times the nominal suspension frequency: the 737 nose's 2.1 Hz needs 16.8 Hz
    assert cg_only.min_rate(fc) == pytest.approx(cg_only.RATE_FACTOR * fc)
    fit = cg_only.identify_cg_only(np.zeros(160), 16.0, car, pre_contact=0.5, sink_rate=1.0, sigmas=frame.calibration_sigma)
    assert not fit.identified and fit.reason == f"not assessable at 16 Hz, needs {cg_only.RATE_FACTOR * fc:.0f} Hz"


def test_a_record_without_a_response_is_not_identified() -> None:
    from gearmon.core import cg_only
    from gearmon.sim.airframe import load_airframe

    frame = load_airframe("pa28")
    car = frame.quarter_car(frame.struts[1])
    rng = np.random.default_rng(SEED)
    quiet = 9.80665 + rng.normal(0.0, 0.05, 1200)  # 1 g and noise, no impact
    fit = cg_only.identify_cg_only(quiet, 200.0, car, pre_contact=0.5, sink_rate=1.0, sigmas=frame.calibration_sigma)
    assert not fit.identified and fit.reason, fit
    # and the onset search finds no impact above the noise in it
    t = np.arange(quiet.size) / 200.0
    onset, snr = cg_only.find_onset(t, quiet, float(car.fc), 2.0, 5.0)
    assert onset is None and snr < cg_only.ONSET_SNR


def test_cg_only_onset_refuses_a_record_with_nan() -> None:
    """A NaN sample in the fuselage record (a blank cell of a CSV export) is a clear SignalError, not an
    IndexError from an empty search (it was: issue 26's helper found it)."""
    from gearmon.core.cg_only import find_onset
    from gearmon.core.errors import SignalError

    t = np.arange(400) / 200.0
    up = 9.80665 + np.where(t > 1.0, np.sin(2 * np.pi * 2.0 * (t - 1.0)), 0.0)
    contact, _ = find_onset(t, up, 2.0, 0.9, 1.5)
    assert contact is not None and abs(contact - 1.0) < 0.05  # the clean record's onset, where the motion starts
    up[250] = np.nan
    with pytest.raises(SignalError, match="NaN or infinite"):
        find_onset(t, up, 2.0, 0.9, 1.5)
