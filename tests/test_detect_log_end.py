"""A landing at the log's end whose height has drifted from the take-off level (module notes of
gearmon.pipeline.detect, step 5), on a real log cut as a log that stops on the ground, still armed.

The log: ../shared/logs/joeydouglas_2014-10-18_20-04-24.bin (README: one landing, a touchdown spike
of about -30 m/s^2 about 2.4 s before EV 18, IMU at 50 Hz). Its land events and its disarm are cut
away, as if the log had stopped 6 s after the touchdown with the vehicle armed; the barometric
height drifts a further 8.16 m down over the flight (0.025 m/s, a barometer over 5 minutes), so
that it ends 2 m below the take-off level instead of 6 m above it.
"""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from gearmon.pipeline.detect import UNCONFIRMED_NOTE, FlightSignals, find_touchdowns
from gearmon.pipeline.signals import flight_signals
from gearmon.telemetry.readers import read_log

LOGS = Path(__file__).resolve().parents[1].parent / "shared" / "logs"
LOG = LOGS / "joeydouglas_2014-10-18_20-04-24.bin"
pytestmark = pytest.mark.skipif(not LOG.is_file(), reason=f"the real flight logs are not at {LOGS} (../shared/logs)")
#: The log's own spike, by eye in its IMU records, and the tolerance on the onset found. [s]
SPIKE, SPIKE_TOLERANCE = 643.07, 0.2


@pytest.fixture(scope="module")
def signals() -> FlightSignals:
    (sig,) = flight_signals(read_log(LOG))
    return sig


def cut(sig: FlightSignals, end: float, drift: float) -> FlightSignals:
    """The log up to ``end`` [s], armed to the end, no land or disarm event, the height drifting
    linearly by ``drift`` [m] from the arming to the touchdown and held there after."""
    keep = {"t_load": sig.t_load <= end, "t_height": sig.t_height <= end, "t_climb": sig.t_climb <= end}
    arm = sig.armed[0][0]
    t_h = sig.t_height[keep["t_height"]]
    ramp = np.interp(t_h, [arm, SPIKE], [0.0, drift])
    return dataclasses.replace(
        sig,
        end=end,
        t_load=sig.t_load[keep["t_load"]],
        load_factor=sig.load_factor[keep["t_load"]],
        t_height=t_h,
        height=sig.height[keep["t_height"]] + ramp,
        t_climb=sig.t_climb[keep["t_climb"]],
        climb=sig.climb[keep["t_climb"]],
        events=tuple(e for e in sig.events if e.kind == "arm"),
        armed=((arm, end),),
    )


def test_the_cut_log_ends_below_the_take_off_level(signals):
    """The workload is what it says: the height ends 2 m below its value at the arming."""
    log = cut(signals, SPIKE + 6.0, -8.16)
    take_off = float(np.interp(log.armed[0][0], log.t_height, log.height))
    assert -2.1 < float(log.height[-1]) - take_off < -1.9


def test_drifted_landing_at_the_log_end_is_found_with_the_note(signals):
    (td,) = find_touchdowns(cut(signals, SPIKE + 6.0, -8.16))
    assert abs(td.time - SPIKE) < SPIKE_TOLERANCE
    assert td.confirmed_by == ("impact",) and td.notes == (UNCONFIRMED_NOTE,) and not td.touch_and_go


def test_a_settling_step_after_the_impact_is_allowed(signals):
    """A barometer's step of 0.6 m half a second after the contact (the rotor wash on the ground
    stopping), then flat: still the one landing, the hold read from after the step."""
    log = cut(signals, SPIKE + 6.0, -8.16)
    stepped = dataclasses.replace(log, height=log.height + np.where(log.t_height > SPIKE + 0.5, 0.6, 0.0))
    (td,) = find_touchdowns(stepped)
    assert abs(td.time - SPIKE) < SPIKE_TOLERANCE and td.notes == (UNCONFIRMED_NOTE,)


def test_landing_above_the_lowest_height_is_found_at_the_log_end(signals):
    """Undrifted, the log's own barometer ends 6 m above the take-off level, far above the flight's
    lowest height: only the log-end rule can find this landing, and it does."""
    log = cut(signals, SPIKE + 6.0, 0.0)
    assert float(log.height[-1]) - float(np.min(log.height)) > 5.0
    (td,) = find_touchdowns(log)
    assert abs(td.time - SPIKE) < SPIKE_TOLERANCE and td.notes == (UNCONFIRMED_NOTE,)


def test_no_landing_when_the_height_does_not_hold(signals):
    """The failure cases of the log-end rule (the height 6 m above the flight's lowest, as
    recorded): the height climbing away at 0.5 m/s after the impact, or the log ending 1 s after
    it (less than GROUND_HOLD of hold once the step is allowed for), gives no landing."""
    log = cut(signals, SPIKE + 6.0, 0.0)
    climbing = dataclasses.replace(log, height=log.height + 0.5 * np.clip(log.t_height - SPIKE - 0.2, 0.0, None))
    assert find_touchdowns(climbing) == []
    assert find_touchdowns(cut(signals, SPIKE + 1.0, 0.0)) == []
