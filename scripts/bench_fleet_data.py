"""The synthetic fleet of scripts/bench_fleet.py, and what its SQLite and PostgreSQL runs share.

:func:`build_fleet` builds the fleet in memory (one-landing :class:`gearmon.pipeline.analyze.LogAnalysis`
objects dealt round-robin to the tails; ``bench_fleet.py``'s notes describe the workload), and
:func:`measurements` gives what the store tracks from it; :func:`ingest_fleet` ingests it into an
open store, timed, and :func:`states_equal` compares a stored tracked state with
``gearmon.fleet.tracking.track``'s. The workload's constants and the issues' targets live here too.
``tests/test_bench_fleet.py`` and ``tests/test_store_pg.py`` reach the builder as ``bench_fleet.build_fleet``.
"""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gearmon.core.assess import StrutAssessment
from gearmon.core.rules import verdict
from gearmon.fleet import tracking as hl
from gearmon.pipeline.analyze import LandingResult, LogAnalysis, StrutResult
from gearmon.pipeline.detect import Touchdown
from gearmon.sim.airframe import Airframe, load_airframe
from gearmon.telemetry.readers import LogData

AIRCRAFT = "737"
DEFAULT_LANDINGS = 10_000
DEFAULT_AIRFRAMES = 100
DEFAULT_REPEAT = 5
SEED = 20261213
#: The acceptance of issue 5. [s]
INGEST_TARGET_SECONDS = 30.0
INGEST_TARGET_LANDINGS = 10_000
STATUS_TARGET_SECONDS = 1.0
STATUS_TARGET_AIRFRAMES = 100
#: First landing (2026-01-01T00:00:00Z) and the UTC step between consecutive landings of the fleet. [s]
START_UTC = 1_767_225_600.0
LANDING_SPACING_S = 180.0
#: Touchdown on the autopilot clock (the log's own time) and the log's duration. [s]
TOUCHDOWN_TIME_S = 540.0
LOG_DURATION_S = 600.0
#: Stated size of each log (nothing is read: the store only records it). [bytes]
LOG_SIZE_BYTES = 2_000_000
#: Measurement noise of the assessed health and the range of its reported spread. [-]
HEALTH_NOISE = 0.035
HEALTH_SIGMA = (0.01, 0.02)
#: Share of tails with one fast-degrading strut, of hard landings, of strut assessments not assessable. [-]
DEGRADING_FRACTION = 0.2
HARD_FRACTION = 0.01
NOT_ASSESSED_FRACTION = 0.02
#: Nominal suspension frequency written into the results (not used by the store). [Hz]
FREQUENCY_HZ = 1.6
#: The acceptance of issue 14: 10,000 landings ingested into PostgreSQL. [s]
PG_INGEST_TARGET_SECONDS = 60.0


@dataclass(frozen=True)
class FleetLog:
    """One built log: its tail, the analysis and its identity."""

    tail: str
    analysis: LogAnalysis
    digest: str
    size: int


# -- the builder ----------------------------------------------------------------------------------
def tail_name(k: int) -> str:
    """Tail number of the k-th airframe of the synthetic fleet."""
    return f"N{k:03d}BF"


def _strut(frame: Airframe, name: str, h: float, sigma: float, assessable: bool, contact: float) -> StrutResult:
    if not assessable:
        a = StrutAssessment(name, False, reason="gear record too short after contact (synthetic)")
    else:
        zeta2 = 0.3 * h
        a = StrutAssessment(
            name,
            True,
            damping_index=0.35 + 0.4 * zeta2,
            zeta2=zeta2,
            zeta2_sigma=0.3 * sigma,
            health=h,
            health_sigma=sigma,
            a2=h * next(s.damper_a2 for s in frame.struts if s.name == name),
            paper_zeta2=zeta2,
            paper_in_range=True,
            stiffness_ratio=1.0,
            stiffness_ratio_sigma=sigma,
            fit_quality=0.999,
            fc=FREQUENCY_HZ,
        )
    return StrutResult(
        a,
        verdict(a, frame.service_health),
        contact_time=contact,
        frequency=FREQUENCY_HZ if assessable else math.nan,
        frequency_nominal=FREQUENCY_HZ,
        rate=200.0,
        fuselage_source="CG IMU transfer (SCALED_IMU)",
    )


def build_fleet(landings: int, airframes: int, seed: int = SEED, frame: Airframe | None = None) -> list[FleetLog]:
    """``landings`` one-landing logs dealt round-robin to ``airframes`` tails, in UTC order (see the module notes)."""
    if landings < 1 or airframes < 1:
        raise ValueError("need at least one landing and one airframe")
    frame = load_airframe(AIRCRAFT) if frame is None else frame
    names = [s.name for s in frame.struts]
    rng = np.random.default_rng(seed)
    h0 = rng.uniform(0.92, 1.02, (airframes, len(names)))
    wear = rng.uniform(-5e-4, 0.0, (airframes, len(names)))  # per landing
    per_tail = -(-landings // airframes)
    degrading = rng.random(airframes) < DEGRADING_FRACTION
    for d in np.flatnonzero(degrading):
        # one strut reaches about 0.65 by the tail's last landing
        wear[d, rng.integers(len(names))] = -(h0[d].max() - 0.65) / per_tail * rng.uniform(0.8, 1.2)
    thresholds = {"sink_rate": frame.sink_rate_limit, "load_factor": frame.load_factor_limit, "source": frame.name}
    out = []
    for i in range(landings):
        k, n = i % airframes, i // airframes
        tail = tail_name(k)
        utc = START_UTC + i * LANDING_SPACING_S
        hard = rng.random() < HARD_FRACTION
        sink = float(rng.uniform(3.1, 3.6) if hard else rng.uniform(1.0, 3.0))
        peak = float(1.0 + 0.35 * sink + rng.normal(0.0, 0.05))
        reasons = []
        if sink > frame.sink_rate_limit:
            reasons.append(f"sink rate {sink:.2f} m/s > {frame.sink_rate_limit:g} m/s")
        if peak > frame.load_factor_limit:
            reasons.append(f"peak load factor {peak:.2f} g > {frame.load_factor_limit:g} g")
        struts = []
        for j, name in enumerate(names):
            truth = h0[k, j] + wear[k, j] * n
            h = float(np.clip(truth + rng.normal(0.0, HEALTH_NOISE), 0.05, 2.0))
            sigma = float(rng.uniform(*HEALTH_SIGMA))
            assessable = bool(rng.random() >= NOT_ASSESSED_FRACTION)
            struts.append(_strut(frame, name, h, sigma, assessable, TOUCHDOWN_TIME_S + 0.01 * j))
        td = Touchdown(TOUCHDOWN_TIME_S, 0, "impact", confirmed_by=("EV LAND_COMPLETE",))
        landing = LandingResult(td, utc, sink, peak, tuple(reasons), tuple(struts))
        path = Path(f"/fleet/{tail}/{n:05d}.bin")
        log = LogData(path, "dataflash", LOG_DURATION_S)
        analysis = LogAnalysis(path, log, (landing,), frame, thresholds)
        digest = hashlib.sha256(f"bench_fleet {seed} {i}".encode()).hexdigest()
        out.append(FleetLog(tail, analysis, digest, LOG_SIZE_BYTES))
    return out


def measurements(fleet: Sequence[FleetLog]) -> dict[str, dict[str, list[tuple[float | None, float | None]]]]:
    """Per tail and strut, ``(health, sigma)`` per landing in order (None when not assessed): what the store tracks."""
    out: dict[str, dict[str, list[tuple[float | None, float | None]]]] = {}
    for item in sorted(fleet, key=lambda f: f.analysis.landings[0].touchdown_utc):
        per_strut = out.setdefault(item.tail, {})
        for landing in item.analysis.landings:
            for s in landing.struts:
                a = s.assessment
                per_strut.setdefault(a.name, []).append((a.health, a.health_sigma) if a.assessable else (None, None))
    return out


# -- shared by both backends' runs ------------------------------------------------------------------
def states_equal(a: hl.TrackState, b: hl.TrackState) -> bool:
    """Whether two tracked states agree (to rounding) and count the same landings."""
    fields = ("health", "drift", "p_hh", "p_hd", "p_dd")
    close = all(math.isclose(getattr(a, f), getattr(b, f), rel_tol=1e-12, abs_tol=1e-15) for f in fields)
    return close and a.landings == b.landings and a.assessed == b.assessed


def ingest_fleet(store: Any, fleet: Sequence[FleetLog]) -> tuple[float, int, int]:
    """``Store.ingest`` of every log, timed: (seconds, landings stored, new logs). [s], [-], [-]"""
    stored = new = 0
    t0 = time.perf_counter()
    for item in fleet:
        result = store.ingest(item.analysis, tail=item.tail, aircraft=AIRCRAFT, digest=item.digest, size=item.size)
        new += result.status == "new"
        stored += result.landings
    return time.perf_counter() - t0, stored, new
