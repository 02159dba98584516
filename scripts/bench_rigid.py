"""The ``rigid_joint`` case of scripts/bench.py: the rigid airframe's joint identification per landing.

Issue 24, acceptance 7: the two-accelerometer joint identification at most 10 ms (CPU) per
landing. One coupled-world landing per airframe (``gearmon.sim.coupled_landing``, 2 m/s, healthy
struts, the airframe's default noise) is simulated, written as a tlog and read back once, outside
the timing; one untimed ``analyze_data`` of it with ``airframe_model="rigid"`` records the inputs
the pipeline hands the joint path (the segment's CG IMU, and per strut its gear and fuselage
records, contact, end and rate), and one with the default ``"quarter-car"`` records the quarter
car's per-strut ``assess_strut`` calls. Timed: the joint identification of the landing, that is the
struts' forces from the airframe's motion (``gearmon.pipeline.rigid.rigid_segment``) and each
strut's force-law fits (``gearmon.pipeline.struts._rigid_assessment``: its records on one grid and
``gearmon.core.assess_joint.assess_strut_joint``), the contact search and shock fit both paths share
left out. Beside it, interleaved in the same run, the quarter car's identification of the same
landing's struts (``gearmon.core.assess.assess_strut`` with the analysis's arguments, its
calibration cache warm): the default path, not a baseline of the same algorithm. No plainly written
version of the joint algorithm exists to compare with, so none is reported. Both timed readings
must equal the analysis's (an error otherwise), so that the figures are of the work analyze does.
"""

from __future__ import annotations

import dataclasses
import math
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import partial
from pathlib import Path
from typing import Any

from bench_common import time_interleaved, verdict

from gearmon.core.assess import StrutAssessment
from gearmon.pipeline import analyze as analyze_mod
from gearmon.pipeline import struts as struts_mod
from gearmon.sim.airframe import Airframe, load_airframe
from gearmon.sim.coupled_landing import coupled_landing
from gearmon.sim.synthetic import flight_record
from gearmon.telemetry.readers import LogData, read_log
from gearmon.telemetry.writer import write_tlog

RIGID_AIRFRAMES = ("pa28", "uav20", "737")
RIGID_SINK = 2.0  # CG sink rate at the first contact [m/s]
RIGID_SEED = 100  # the landing's noise seed (tests/test_rigid_landing.py's first)
RIGID_INNER = 10  # landings identified per timed run (one lasts about 10 ms)
RIGID_QUARTER_INNER = 1  # the quarter car's: one landing per timed run (one lasts seconds)
RIGID_TARGET_CPU_SECONDS = 0.010  # issue 24, acceptance 7: per landing
#: The timed readings must equal the analysis's within this (relative; the same code on the same inputs). [-]
RIGID_AGREEMENT_TOL = 1e-12
_READINGS = ("health", "health_sigma", "zeta2", "stiffness_ratio")


@dataclasses.dataclass
class JointInputs:
    """What the pipeline hands the joint path and the quarter car's identification for one landing."""

    airframe: Airframe
    log: LogData
    segment_args: tuple[Any, ...] = ()  # rigid_segment(log, airframe, segment, imu)
    strut_args: list[tuple[Any, ...]] = dataclasses.field(default_factory=list)  # _rigid_assessment's, ``rigid`` left out
    joint_readings: list[StrutAssessment] = dataclasses.field(default_factory=list)
    quarter_calls: list[tuple[tuple[Any, ...], dict[str, Any]]] = dataclasses.field(default_factory=list)
    quarter_readings: list[StrutAssessment] = dataclasses.field(default_factory=list)


@contextmanager
def _recording(module: Any, name: str, record: Callable[[tuple[Any, ...], dict[str, Any], Any], None]) -> Iterator[None]:
    """``module.name`` wrapped for the block: each call's arguments and result go to ``record``."""
    original = getattr(module, name)

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        result = original(*args, **kwargs)
        record(args, kwargs, result)
        return result

    setattr(module, name, wrapper)
    try:
        yield
    finally:
        setattr(module, name, original)


def joint_inputs(aircraft: str, cache: dict[str, Any]) -> JointInputs:
    """One coupled-world landing of ``aircraft`` read as analyze reads it, and the calls both paths make."""
    frame = load_airframe(aircraft)
    landing = coupled_landing(frame, sink_rate=RIGID_SINK, noise=frame.noise_rms, seed=RIGID_SEED)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "landing.tlog"
        write_tlog(path, flight_record(landing))
        log = read_log(path)
    inputs = JointInputs(frame, log)

    def on_segment(args: tuple[Any, ...], kwargs: dict[str, Any], result: Any) -> None:
        if not inputs.segment_args:  # the first segment: the landing's
            inputs.segment_args = args

    def on_strut(args: tuple[Any, ...], kwargs: dict[str, Any], result: Any) -> None:
        inputs.strut_args.append(args[:2] + args[3:])
        inputs.joint_readings.append(None if result is None else result[0])

    def on_quarter(args: tuple[Any, ...], kwargs: dict[str, Any], result: Any) -> None:
        inputs.quarter_calls.append((args, kwargs))
        inputs.quarter_readings.append(result)

    with _recording(analyze_mod, "rigid_segment", on_segment), _recording(struts_mod, "_rigid_assessment", on_strut):
        analyze_mod.analyze_data(log, frame, airframe_model="rigid", cache=cache)
    with _recording(struts_mod, "assess_strut", on_quarter):
        analyze_mod.analyze_data(log, frame, airframe_model="quarter-car", cache=cache)
    if not (inputs.segment_args and inputs.strut_args and inputs.quarter_calls):
        raise RuntimeError(f"{aircraft}: the analysis made no joint or quarter-car identification")
    return inputs


def identify_joint_landing(inputs: JointInputs) -> list[StrutAssessment | None]:
    """The landing's joint identification: the struts' forces, then each strut's force-law fits."""
    rigid = analyze_mod.rigid_segment(*inputs.segment_args)
    if isinstance(rigid, str):
        raise RuntimeError(f"no strut forces: {rigid}")
    found = [struts_mod._rigid_assessment(a, s, rigid, *rest) for a, s, *rest in inputs.strut_args]
    return [None if f is None else f[0] for f in found]


def identify_quarter_landing(inputs: JointInputs, cache: dict[str, Any]) -> list[StrutAssessment]:
    """The quarter car's identification of the same landing's struts, with the analysis's arguments."""
    return [struts_mod.assess_strut(*args, **{**kwargs, "cache": cache}) for args, kwargs in inputs.quarter_calls]


def max_reading_diff(ours: list[Any], reference: list[Any]) -> float:
    """Largest relative difference of the readings (``_READINGS``) of two lists of assessments (NaN = NaN). [-]"""
    worst = 0.0 if len(ours) == len(reference) else math.inf
    for a, b in zip(ours, reference, strict=False):
        if a is None or b is None or a.assessable != b.assessable:
            if a is b:  # both None: the quarter car's path instead, as in the analysis
                continue
            return math.inf
        for key in _READINGS:
            x, y = float(getattr(a, key)), float(getattr(b, key))
            if math.isnan(x) and math.isnan(y):
                continue
            worst = max(worst, abs(x - y) / max(abs(y), 1e-300) if x != y else 0.0)
    return worst


def bench_rigid(repeat: int, log: Callable[[str], None]) -> dict[str, Any]:
    """The joint identification of one landing per airframe, CPU ms per landing, beside the quarter car's."""
    cache: dict[str, Any] = {}
    per: dict[str, dict[str, Any]] = {}
    for aircraft in RIGID_AIRFRAMES:
        inputs = joint_inputs(aircraft, cache)
        timed = time_interleaved(
            {
                "joint": (partial(identify_joint_landing, inputs), RIGID_INNER),
                "quarter": (partial(identify_quarter_landing, inputs, cache), RIGID_QUARTER_INNER),
            },
            repeat,
        )
        joint, quarter = timed["joint"], timed["quarter"]
        diffs = {
            "joint": max_reading_diff(joint["result"], inputs.joint_readings),
            "quarter": max_reading_diff(quarter["result"], inputs.quarter_readings),
        }
        if not max(diffs.values()) <= RIGID_AGREEMENT_TOL:
            raise RuntimeError(f"{aircraft}: the timed readings differ from the analysis's: {diffs}")
        read = sum(1 for a in joint["result"] if a is not None and a.assessable)
        per[aircraft] = {
            "cpu_seconds": joint["cpu_seconds"],
            "cpu_seconds_all": joint["cpu_times"],
            "seconds": joint["seconds"],
            "seconds_all": joint["times"],
            "quarter_car_cpu_seconds": quarter["cpu_seconds"],
            "quarter_car_cpu_seconds_all": quarter["cpu_times"],
            "quarter_car_seconds": quarter["seconds"],
            "rigid_over_quarter_car_cpu": joint["cpu_seconds"] / quarter["cpu_seconds"],
            "struts": len(inputs.strut_args),
            "struts_read": read,
            "readings_max_rel_diff": diffs,
            "meets_target": bool(joint["cpu_seconds"] <= RIGID_TARGET_CPU_SECONDS),
        }
        p = per[aircraft]
        log(
            f"  rigid joint {aircraft}: CPU {p['cpu_seconds'] * 1e3:.2f} ms per landing (wall {p['seconds'] * 1e3:.2f} ms; "
            f"target {RIGID_TARGET_CPU_SECONDS * 1e3:g} ms), quarter car {p['quarter_car_cpu_seconds'] * 1e3:.2f} ms, "
            f"rigid/quarter-car {p['rigid_over_quarter_car_cpu']:.2f}; {read} of {p['struts']} struts read"
        )
    worst = max(per, key=lambda k: per[k]["cpu_seconds"])
    w = per[worst]
    return {
        "seconds": w["seconds"],
        "cpu_seconds": w["cpu_seconds"],
        "baseline_seconds": w["quarter_car_seconds"],
        "baseline_cpu_seconds": w["quarter_car_cpu_seconds"],
        "ratio": w["quarter_car_seconds"] / w["seconds"],
        "cpu_ratio": w["quarter_car_cpu_seconds"] / w["cpu_seconds"],
        **verdict(max(p["cpu_seconds"] for p in per.values()), 0.0, RIGID_TARGET_CPU_SECONDS, 0.0),
        "target_is_cpu": True,
        "worst_airframe": worst,
        "airframes": per,
        "repeat": repeat,
        "calls_per_run": RIGID_INNER,
        "quarter_car_calls_per_run": RIGID_QUARTER_INNER,
        "workload": f"the joint identification of one coupled-world {RIGID_SINK:g} m/s landing (healthy, default noise, "
        f"seed {RIGID_SEED}) per airframe: rigid_segment + _rigid_assessment of every strut, the log read and the "
        "contacts found outside the timing; seconds per landing (median of the runs' means); the top-level figures "
        "are the slowest airframe's",
        "baseline": "not a baseline of the same algorithm (none written): the quarter car's assess_strut of the same "
        "struts (the default path), interleaved; ratio = quarter car / rigid",
    }
