"""Issue 27: the report's trend axis holds every error bar and the Kalman band; one time format.

The limits are checked against the values drawn, computed here (reading +- sigma, band +- sigma);
the time format against ``datetime`` directly.
"""

from __future__ import annotations

import datetime as dt

import numpy as np

from gearmon.report.build import _utc
from gearmon.report.figures import TREND_HEALTH_RANGE, trend_limits


def test_the_health_axis_holds_every_bar_and_the_band() -> None:
    # the 737 nose read through the CG IMU: sigma 0.33 (the bar once ran off the axis); a landing not assessed (NaN)
    h = np.array([1.04, 0.98, np.nan, 1.01])
    hs = np.array([0.33, 0.30, np.nan, 0.31])
    th = np.array([1.0, 0.99, 0.99, 1.0])
    ts = np.array([0.3, 0.2, 0.2, 0.15])  # the band's top at 1.3 (it was clipped)
    lo, hi = trend_limits(h, hs, th, ts, 0.7)
    ok = np.isfinite(h)
    assert lo <= float(np.min(h[ok] - hs[ok])) and hi >= float(np.max(h[ok] + hs[ok]))
    assert lo <= float(np.min(th - ts)) and hi >= float(np.max(th + ts))
    assert lo <= 0.7 <= hi
    # and no wider than needed: a margin of 8 % of the span on each side
    span = float(np.max(h[ok] + hs[ok])) - float(np.min(h[ok] - hs[ok]))
    assert hi - lo <= 1.16 * span + 1e-12


def test_the_health_axis_stays_in_the_health_domain() -> None:
    lo, hi = trend_limits(np.array([1.9, 0.05]), np.array([0.5, 0.2]), np.array([1.5, 0.1]), np.array([0.6, 0.3]), 0.7)
    assert (lo, hi) == TREND_HEALTH_RANGE


def test_every_time_in_the_report_has_one_format() -> None:
    stamp = "2026-12-22T01:54:12.846+00:00"  # the store's audit times (inspections, actions, removals)
    unix = dt.datetime.fromisoformat(stamp).timestamp()
    assert _utc(stamp) == _utc(unix) == "2026-12-22 01:54"
    assert _utc("2026-12-22T01:54:12") == "2026-12-22 01:54"  # no zone: UTC
    assert _utc(None) == "\u2013"
