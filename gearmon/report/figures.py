"""The report's plots, as PNG bytes (matplotlib, Agg canvas, no pyplot state).

* :func:`trend_figure`: one strut's health over landings, measured points, the Kalman estimate
  with its 1-sigma band, the service threshold and the forecast crossing with its 90 % interval;
* :func:`records_figure`: the latest landing's raw and band-pass filtered gear and fuselage
  accelerations of one strut (the paper's Fig. 9);
* :func:`damper_figure`: the damper force against stroke velocity as the analysis identified it in
  the latest landing (its stored health and stiffness), beside the nominal curve, with the measured
  restoring force from its records (the fuselage acceleration less the identified spring, times the
  sprung mass);
* :func:`calibration_figure`: the strut's ``Id -> zeta2`` calibration with the airframe's landings
  placed on it at their identified zeta2, coloured by identified health (the paper's Fig. 10);
* :func:`landings_figure`: sink rate and peak load factor per landing against the hard-landing limits.

Every function only reads what it is given and returns PNG bytes; :func:`data_uri` embeds them.

References
----------
T. Sireteanu, A.-M. Mitu, G. Ghita, *Condition monitoring of vehicle dampers using shock
excitation*, Figs. 9 and 10.
"""

from __future__ import annotations

import base64
import io
import json
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from gearmon.core import identify
from gearmon.core.assess import PRE_CONTACT
from gearmon.core.calibration import Calibration
from gearmon.fleet.tracking import Forecast
from gearmon.report.plots import FIG9_WINDOW
from gearmon.report.records import StrutRecords

#: Resolution of the embedded PNGs (a 7.2 in wide figure is about 790 px). [dots per inch]
DPI = 110
#: Width of every figure, the printable width of A4 and Letter with 12 mm margins. [in]
WIDTH = 7.2
#: The forecast is drawn at most this far past the latest landing, relative to the landings shown
#: (at least ``FORECAST_MIN``): a crossing further away is said, not drawn. [-], [landings]
FORECAST_SPAN = 1.0
FORECAST_MIN = 100.0


#: PNG text keys: the landing axis's tick labels as drawn (space separated), and the calibration figure's
#: landings as plotted (``Id zeta2 health`` per landing, ``;`` between): what a reader without OCR can
#: check a figure by (the report's tests read them back). [-]
LANDING_TICKS_KEY = "gearmon landing ticks"
CALIBRATION_POINTS_KEY = "gearmon calibration landings"
#: PNG text key of a trend figure: what it drew, read from its artists (JSON, :func:`_trend_drawn`). [-]
TREND_DRAWN_KEY = "gearmon trend drawn"


def _png(fig: Figure, text: dict[str, str] | None = None) -> bytes:
    """PNG bytes of ``fig``, with ``text`` as its tEXt chunks."""
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, metadata=text)
    return buf.getvalue()


def _landing_axis(ax: Axes, lo: float, hi: float) -> str:
    """The landing-number x axis from ``lo`` to ``hi`` [landings]: integer ticks only, at least one (with
    matplotlib's default of two, a lone landing's axis 0.5-1.5 fell back to 0.5, 0.6, ..., 1.5). Its tick
    labels inside the axis, as the axis draws them, space separated."""
    ax.set_xlim(lo, hi)
    ax.xaxis.set_major_locator(MaxNLocator(integer=True, min_n_ticks=1))
    locs = [float(at) for at in ax.xaxis.get_majorticklocs()]
    labels = ax.xaxis.get_major_formatter().format_ticks(locs)
    return " ".join(label for at, label in zip(locs, labels, strict=True) if lo <= at <= hi)


def data_uri(png: bytes) -> str:
    """A ``data:image/png;base64,...`` URI of PNG bytes."""
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def _draw_forecast(
    ax: Axes, last: float, latest: float, threshold: float, drift: float, forecast: Forecast, right: float
) -> float:
    """The forecast from the latest estimate ``latest`` at landing ``last`` to the threshold; the new right edge.

    A crossing within ``FORECAST_SPAN`` of the landings shown is drawn with its 90 % interval; one
    further away is drawn as the drift to the plot's edge and said in words.
    """
    cross = last + forecast.landings
    span = FORECAST_SPAN * max(last, FORECAST_MIN)
    reach = last + span
    if cross <= reach:
        # draw to the crossing, the interval up to the plot's edge (its upper end may be unbounded)
        edge = last + min(forecast.high, 1.5 * forecast.landings + 10.0)
        ax.plot([last, cross], [latest, threshold], color="tab:purple", ls=":", lw=1.8, label="forecast")
        ax.plot([cross], [threshold], "D", color="tab:purple", ms=6, zorder=4)
        ax.hlines(threshold, last + forecast.low, edge, color="tab:purple", lw=4, alpha=0.45, label="90 % interval")
        ax.annotate(
            f"about {forecast.landings:.0f} landings", (cross, threshold), textcoords="offset points", xytext=(7, 5),
            ha="left", color="tab:purple", fontsize=8,
        )  # fmt: skip
        return max(right, edge * 1.02)
    ax.plot([last, reach], [latest, latest + drift * span], color="tab:purple", ls=":", lw=1.8, label="forecast")
    ax.annotate(
        f"crossing in about {forecast.landings:.0f} landings (beyond the plot)", (reach, latest + drift * span),
        textcoords="offset points", xytext=(-4, 6), ha="right", color="tab:purple", fontsize=8,
    )  # fmt: skip
    return max(right, reach * 1.01)


#: The health axis of a trend never goes beyond the health's domain (gearmon simulate's 0.02-2). [-]
TREND_HEALTH_RANGE = (0.0, 2.0)


def trend_limits(
    measured: np.ndarray, measured_sigma: np.ndarray, tracked: np.ndarray, tracked_sigma: np.ndarray, threshold: float
) -> tuple[float, float]:
    """The health axis of a trend: every reading with its 1-sigma bar, the Kalman band and the threshold inside,
    with a margin, within ``TREND_HEALTH_RANGE``. NaN values (not assessed) are left out. [-]"""
    ok = np.isfinite(measured)
    bars = np.nan_to_num(measured_sigma[ok])
    band = np.isfinite(tracked) & np.isfinite(tracked_sigma)
    shown = np.concatenate(
        [
            measured[ok] - bars,
            measured[ok] + bars,
            tracked[band] - tracked_sigma[band],
            tracked[band] + tracked_sigma[band],
            [threshold],
        ]
    )
    lo, hi = float(np.min(shown)), float(np.max(shown))
    pad = 0.08 * max(hi - lo, 0.2)
    return max(lo - pad, TREND_HEALTH_RANGE[0]), min(hi + pad, TREND_HEALTH_RANGE[1])


def _trend_axes(ax: Axes, strut: str, limits: tuple[float, float], right: float) -> str:
    """Limits (:func:`trend_limits`), labels, grid and legend of a trend plot; the landing axis's tick labels."""
    ax.set_ylim(*limits)
    ticks = _landing_axis(ax, 0.5, right)
    ax.set_xlabel("landing of the airframe [-]")
    ax.set_ylabel(f"{strut} health a2/a2,nom [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=4, frameon=False, borderaxespad=0.2)
    return ticks


def trend_figure(
    strut: str,
    number: Sequence[int],
    measured: Sequence[float],
    measured_sigma: Sequence[float],
    tracked: Sequence[float],
    tracked_sigma: Sequence[float],
    threshold: float,
    drift: float,
    forecast: Forecast,
    hard: Sequence[int] = (),
    actions: Sequence[float] = (),
) -> bytes:
    """One strut's health over the airframe's landings.

    Parameters
    ----------
    strut : str
        Strut name (title).
    number : sequence of int
        Landing numbers. [-]
    measured, measured_sigma : sequence of float
        Measured health and spread per landing (NaN where not assessed). [-]
    tracked, tracked_sigma : sequence of float
        Kalman estimate after each landing and its 1-sigma. [-]
    threshold : float
        Service threshold. [-]
    drift : float
        Drift of the latest estimate. [1/landing]
    forecast : Forecast
        Landings from the latest one to the threshold (NaN: no significant decline). [landings]
    hard : sequence of int
        Numbers of hard landings (marked). [-]
    actions : sequence of float
        Maintenance actions on the strut, as a position on the landing axis (``k + 0.5``: after
        landing ``k``). [-]
    """
    n = np.asarray(number, dtype=float)
    h, hs = np.asarray(measured, dtype=float), np.asarray(measured_sigma, dtype=float)
    th, ts = np.asarray(tracked, dtype=float), np.asarray(tracked_sigma, dtype=float)
    fig = Figure(figsize=(WIDTH, 3.1))
    fig.subplots_adjust(left=0.09, right=0.985, bottom=0.15, top=0.86)
    ax = fig.subplots()
    ok = np.isfinite(h)
    small = 2.5 if ok.sum() <= 300 else 1.6
    bars = ax.errorbar(
        n[ok], h[ok], yerr=np.nan_to_num(hs[ok]), fmt="o", ms=small, color="0.45", ecolor="0.45", elinewidth=0.9,
        capsize=CAP_SIZE, zorder=4, label="measured +- 1 sigma",
    )  # fmt: skip
    band = ax.fill_between(n, th - ts, th + ts, color="tab:blue", alpha=0.3, lw=0, zorder=2, label="Kalman 1-sigma band")
    ax.plot(n, th, color="tab:blue", lw=1.6, zorder=3, label="tracked health")
    ax.axhline(threshold, color="tab:red", ls="--", lw=1.2, label=f"service threshold {threshold:g}")
    last = float(n[-1]) if n.size else 0.0
    right = max(last, 1.0) * 1.02 + 1.0
    if math.isfinite(forecast.landings) and forecast.landings > 0 and th.size:
        right = _draw_forecast(ax, last, float(th[-1]), threshold, drift, forecast, right)
    if len(hard):
        # ticks just inside the top edge (axes coordinates in y): visible without hiding the trend
        ax.plot(
            list(hard), [0.94] * len(hard), "v", color="tab:orange", ms=5, transform=ax.get_xaxis_transform(),
            ls="none", label="hard landing",
        )  # fmt: skip
    for k, at in enumerate(actions):
        ax.axvline(at, color="tab:green", lw=1.2, ls="-.", label="service" if k == 0 else None)
    ticks = _trend_axes(ax, strut, trend_limits(h, hs, th, ts, threshold), right)
    return _png(fig, {LANDING_TICKS_KEY: ticks, TREND_DRAWN_KEY: _trend_drawn(fig, ax, bars, band)})


#: Half-width of an error bar's caps, wider than a reading's marker (2.5 pt across) so that a bar shorter than
#: the marker still shows beside it. [pt]
CAP_SIZE = 3.0


def _trend_drawn(fig: Figure, ax: Axes, bars: Any, band: Any) -> str:
    """What a trend figure drew, from its artists, as JSON: ``ylim`` (the health axis) [-], ``axes_px`` (its
    height in the PNG) [px], ``marker_px`` and ``cap_px`` (a reading's marker radius and its caps' half-width in
    the PNG) [px], ``bars`` ([landing, low, high] per error bar) [-, -, -] and ``band`` ([low, high] of the Kalman
    band's outline) [-], at full precision."""
    data_line, caps, (lines,) = bars.lines
    px = DPI / 72.0  # points to the PNG's pixels
    segments = [(float(s[0][0]), float(min(s[0][1], s[1][1])), float(max(s[0][1], s[1][1]))) for s in lines.get_segments()]
    outline = np.concatenate([path.vertices[:, 1] for path in band.get_paths()] or [np.empty(0)])
    outline = outline[np.isfinite(outline)]
    doc = {
        "ylim": [float(v) for v in ax.get_ylim()],
        "axes_px": ax.get_position().height * fig.get_figheight() * DPI,
        "marker_px": data_line.get_markersize() / 2.0 * px,
        "cap_px": (caps[0].get_markersize() / 2.0 * px) if caps else 0.0,
        "bars": [list(b) for b in segments],
        "band": [float(outline.min()), float(outline.max())] if outline.size else None,
    }
    return json.dumps(doc, separators=(",", ":"))


def records_figure(rec: StrutRecords, window: float = FIG9_WINDOW) -> bytes:
    """Raw and band-pass filtered gear and fuselage accelerations of one strut (Fig. 9 style).

    Parameters
    ----------
    rec : StrutRecords
        The strut's records in the latest landing.
    window : float
        Time shown from the record's start. [s]
    """
    shown = rec.t <= window
    t = rec.t[shown]
    fig = Figure(figsize=(WIDTH, 4.6))
    fig.subplots_adjust(left=0.11, right=0.985, bottom=0.1, top=0.93, hspace=0.12)
    ax1, ax2, ax3 = fig.subplots(3, 1, sharex=True)
    ax1.plot(t, rec.gear[shown], color="tab:blue", lw=0.7)
    ax1.set_ylabel("gear x1''\nraw [m/s$^2$]", fontsize=8)
    ax2.plot(t, rec.fuselage[shown], color="tab:orange", lw=0.9)
    ax2.set_ylabel("fuselage x2''\nraw [m/s$^2$]", fontsize=8)
    ax3.plot(t, rec.gear_filtered[shown], color="tab:blue", lw=1.0, label="gear x1f''")
    ax3.plot(t, rec.fuselage_filtered[shown], color="tab:orange", lw=1.0, label="fuselage x2f''")
    ax3.set_ylabel("band-pass\n[m/s$^2$]", fontsize=8)
    ax3.set_xlabel("time from the record's start (0.1 s before contact) [s]")
    ax3.legend(fontsize=7, loc="upper right")
    for ax in (ax1, ax2, ax3):
        ax.grid(alpha=0.3)
        ax.set_xlim(0.0, min(window, float(rec.t[-1])))
        ax.tick_params(labelsize=8)
    fig.suptitle(
        f"{rec.strut}: latest landing at {rec.fs:.0f} Hz, band {rec.band[0]:.2f}-{rec.band[1]:.2f} Hz "
        f"(brick-wall, whole {rec.t.size / rec.fs:g} s record), Id = {rec.index:.4f}",
        fontsize=9,
    )
    return _png(fig)


#: The measured restoring force is shown over this long after the contact (the strut's motion). [s]
DAMPER_WINDOW = 3.0


def _restoring_force(
    rec: StrutRecords, stiffness_per_mass: float, sprung_mass: float, gas_length: float, gas_exponent: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The curve's velocity grid, and the measured stroke velocity and damper force over ``DAMPER_WINDOW``.

    The grid spans the record's peak high-passed stroke velocity [m/s]; the force is
    ``-M (x2'' - x2''_rest) - k2 g(y)`` with the identified spring ``stiffness_per_mass`` [1/s^2]. [N]
    """
    rest = round(PRE_CONTACT * rec.fs)
    sig = identify.stroke_signals(rec.gear, rec.fuselage, rec.fs, rec.fc, rest)
    vmax = float(np.max(np.abs(sig.velocity_hp)))
    v = np.linspace(-vmax, vmax, 201)
    shown = (rec.t >= PRE_CONTACT) & (rec.t <= PRE_CONTACT + DAMPER_WINDOW)
    fus = rec.fuselage - float(np.mean(rec.fuselage[:rest])) if rest > 0 else rec.fuselage
    spring = stiffness_per_mass * identify.spring_shape(sig.stroke, gas_length, gas_exponent)
    force = -sprung_mass * (fus + spring)
    return v, sig.velocity_hp[shown], force[shown]


def _damper_axes(ax: Axes) -> None:
    """Zero lines, labels, grid and legend of a damper plot."""
    ax.axhline(0.0, color="0.8", lw=0.6)
    ax.axvline(0.0, color="0.8", lw=0.6)
    ax.set_xlabel("stroke velocity, compression positive [m/s]", fontsize=8)
    ax.set_ylabel("damper force [kN]", fontsize=8)
    ax.tick_params(labelsize=8)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")


def damper_figure(
    rec: StrutRecords,
    *,
    alpha: float,
    nominal_a2: float,
    nominal_stiffness: float,
    sprung_mass: float,
    health: float,
    health_sigma: float,
    stiffness_ratio: float,
    fit_quality: float = math.nan,
    method: str | None = None,
    reason: str | None = None,
    gas_length: float = math.inf,
    gas_exponent: float = math.nan,
) -> bytes:
    """The stored identified damper against stroke velocity beside the nominal curve (latest landing).

    The curve is the analysis's own result for this landing (its ``health`` and ``stiffness_ratio``
    as stored, whichever fit made them: :func:`gearmon.core.assess.assess_strut`), not a fit made again
    here. The points are the measured damper force ``-M (x2'' - x2''_rest) - k2 g(y)`` from ``rec``
    with the identified spring: the restoring-force picture of Masri and Caughey, which lies along
    the curve when the strut model describes the fuselage record.

    Parameters
    ----------
    rec : StrutRecords
        The strut's records in the latest landing.
    alpha : float
        The damper exponent of the airframe file. [-]
    nominal_a2 : float
        Damper coefficient at health 1. [N (s/m)^alpha]
    nominal_stiffness : float
        Spring stiffness at stiffness ratio 1 (tangent at the static position). [N/m]
    sprung_mass : float
        The strut's sprung mass. [kg]
    health, health_sigma : float
        Identified ``a2 / a2_nominal`` and its standard error (NaN: not identified). [-]
    stiffness_ratio : float
        Identified tangent stiffness relative to nominal. [-]
    fit_quality : float
        The identification's fit quality. [-]
    method : str or None
        How it was identified (``equation error``, ``output error``, ``simulation``).
    reason : str or None
        Why the strut was not identified (shown instead of a plot).
    gas_length, gas_exponent : float
        The strut's gas spring as the analysis fits it (``inf``: a linear spring). [m], [-]
    """
    fig = Figure(figsize=(WIDTH, 3.2))
    fig.subplots_adjust(left=0.11, right=0.985, bottom=0.15, top=0.84)
    ax = fig.subplots()
    if not (math.isfinite(health) and math.isfinite(stiffness_ratio)):
        why = reason or "no identified health stored"
        ax.text(0.5, 0.5, f"not identified: {why}", ha="center", va="center", transform=ax.transAxes, fontsize=9)
        ax.set_axis_off()
        return _png(fig)
    v, velocity, force = _restoring_force(
        rec, stiffness_ratio * nominal_stiffness / sprung_mass, sprung_mass, gas_length, gas_exponent
    )
    law = np.sign(v) * np.abs(v) ** alpha
    a2 = health * nominal_a2
    a2_sigma = (health_sigma if math.isfinite(health_sigma) else 0.0) * nominal_a2
    # compression (stroke velocity y' < 0) drawn to the right, the damper force resisting it upward; the
    # measured points and the nominal curve over the identified one: for a healthy strut all three coincide
    band = (-(a2 - 2 * a2_sigma) * law / 1e3, -(a2 + 2 * a2_sigma) * law / 1e3)
    ax.fill_between(-v, *band, color="tab:blue", alpha=0.25, lw=0, zorder=1)
    label = f"identified a2 = {a2:.4g} +- {a2_sigma:.2g} (2 sigma band)"
    ax.plot(-v, -a2 * law / 1e3, color="tab:blue", lw=2.6, alpha=0.6, zorder=2, label=label)
    ax.plot(-velocity, -force / 1e3, ".", ms=2.0, color="0.3", zorder=3, label="measured (fuselage less spring)")
    ax.plot(-v, -nominal_a2 * law / 1e3, color="0.05", lw=1.1, ls="--", zorder=4, label=f"nominal a2 = {nominal_a2:.4g}")
    _damper_axes(ax)
    how = f" ({method})" if method else ""
    ax.set_title(
        f"{rec.strut}: damper F = a2 |v|^{alpha:g} sgn v identified{how} from the latest landing\n"
        f"health {health:.3f} +- {a2_sigma / nominal_a2:.3f}, stiffness {stiffness_ratio:.3f}, fit quality {fit_quality:.3f}",
        fontsize=9,
    )
    return _png(fig)


def calibration_figure(
    strut: str,
    cal: Calibration,
    damping_index: Sequence[float],
    zeta2: Sequence[float],
    health: Sequence[float],
) -> bytes:
    """The strut's ``Id -> zeta2`` calibration with the airframe's landings on it (Fig. 10 style).

    Parameters
    ----------
    strut : str
        Strut name (title).
    cal : Calibration
        The strut's linear calibration.
    damping_index, zeta2, health : sequence of float
        Per landing (NaN where not assessed), in order; the last finite one is the latest. ``zeta2``
        and ``health`` are the identified ones; a landing's height off the linear curve is its identified
        zeta2 less the curve's reading of its Id (a power-law damper's equivalent zeta2 is taken at the
        landing's own strut velocity, so a healthy one need not lie on the curve). [-]
    """
    start, stop = cal.branch
    grid = cal.grid[start:stop]
    idx, z, hh = (np.asarray(a, dtype=float) for a in (damping_index, zeta2, health))
    ok = np.isfinite(idx) & np.isfinite(z)
    fig = Figure(figsize=(WIDTH, 2.9))  # three struts' curves to a page (docs/report.md)
    fig.subplots_adjust(left=0.105, right=0.99, bottom=0.16, top=0.9)
    ax = fig.subplots()
    ax.fill_betweenx(
        grid, cal.index[:, start:stop].min(axis=0), cal.index[:, start:stop].max(axis=0), color="0.6", alpha=0.3,
        lw=0, label="nuisance spread (tire, shock width)",
    )  # fmt: skip
    ax.plot(cal.mean_index[start:stop], grid, color="0.15", lw=1.6, label="calibration Id -> zeta2 (mean, rising branch)")
    if start > 0:
        ax.plot(
            cal.mean_index[: start + 1], cal.grid[: start + 1], color="tab:red", lw=1.2, ls="--",
            label="Id below its minimum: rises again as zeta2 falls (not invertible)",
        )  # fmt: skip
    if np.any(ok):
        order = np.flatnonzero(ok)
        sc = ax.scatter(idx[ok], z[ok], c=hh[ok], cmap="viridis", s=14, zorder=3, edgecolors="none", label="landings")
        bar = fig.colorbar(sc, ax=ax, pad=0.01)
        bar.set_label("health [-]", fontsize=8)
        bar.ax.tick_params(labelsize=7)
        k = order[-1]
        ax.plot([idx[k]], [z[k]], "*", ms=13, mfc="none", mec="tab:red", mew=1.4, zorder=4, label="latest landing")
        lo_i, hi_i = float(np.min(idx[ok])), float(np.max(idx[ok]))
        lo_z, hi_z = float(np.min(z[ok])), float(np.max(z[ok]))
        # and the curve where the landings' Id read it: a landing far off it (its identified zeta2 far
        # from the curve's reading of its Id) stays in view with the reading the index gave
        rising = np.argsort(cal.mean_index[start:stop])
        paper = np.interp([lo_i, hi_i], cal.mean_index[start:stop][rising], grid[rising])
        lo_z, hi_z = min(lo_z, float(np.min(paper))), max(hi_z, float(np.max(paper)))
        span_i, span_z = max(hi_i - lo_i, 0.05), max(hi_z - lo_z, 0.1)
        ax.set_xlim(lo_i - 0.6 * span_i, hi_i + 0.6 * span_i)
        ax.set_ylim(max(lo_z - 0.6 * span_z, float(cal.grid[0])), hi_z + 0.6 * span_z)
    ax.set_xlabel("damping efficiency index Id [-]")
    ax.set_ylabel("strut damping ratio zeta2 [-]\n(landings: identified)", fontsize=8)
    ax.set_title(f"{strut}: calibration (f_c {cal.omega2 / (2 * math.pi):.2f} Hz, mu {cal.mu:.1f}) and landings", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    shown = ";".join(f"{i:.6g} {zz:.6g} {x:.6g}" for i, zz, x in zip(idx[ok], z[ok], hh[ok], strict=True))
    return _png(fig, {CALIBRATION_POINTS_KEY: shown})


def landings_figure(
    number: Sequence[int],
    sink_rate: Sequence[float],
    peak_load_factor: Sequence[float],
    hard: Sequence[bool],
    sink_limit: float,
    load_limit: float,
    sink_limits: Sequence[float] | None = None,
    load_limits: Sequence[float] | None = None,
) -> bytes:
    """Sink rate and peak load factor per landing against the hard-landing limits.

    ``sink_limits`` / ``load_limits`` (per landing, NaN for none) are the thresholds each landing's
    verdict was judged against (a rate- or roll-dependent rule); drawn as ticks instead of one line.

    Parameters
    ----------
    number : sequence of int
        Landing numbers. [-]
    sink_rate : sequence of float
        Sink rate at touchdown (NaN: unknown). [m/s]
    peak_load_factor : sequence of float
        Peak CG load factor. [g]
    hard : sequence of bool
        Hard landing per landing.
    sink_limit, load_limit : float
        The airframe's limits. [m/s], [g]
    """
    n = np.asarray(number, dtype=float)
    v, g = np.asarray(sink_rate, dtype=float), np.asarray(peak_load_factor, dtype=float)
    bad = np.asarray(hard, dtype=bool)
    fig = Figure(figsize=(WIDTH, 3.2))
    fig.subplots_adjust(left=0.09, right=0.985, bottom=0.14, top=0.91, hspace=0.1)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    per = (sink_limits, load_limits)
    panels = ((ax1, v, sink_limit, "sink rate [m/s]"), (ax2, g, load_limit, "peak load [g]"))
    for k, (ax, y, limit, label) in enumerate(panels):
        ax.plot(n[~bad], y[~bad], "o", ms=2.5, color="tab:blue")
        ax.plot(n[bad], y[bad], "o", ms=5, color="tab:red", label="hard landing")
        limits = per[k]
        if limits is not None:
            ax.plot(n, np.asarray(limits, dtype=float), "_", ms=9, mew=1.5, color="tab:red", label="the rule's threshold")
        elif math.isfinite(limit):
            ax.axhline(limit, color="tab:red", ls="--", lw=1.0, label=f"limits {sink_limit:g} m/s, {load_limit:g} g")
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
    ax1.legend(fontsize=7, loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=2, frameon=False, borderaxespad=0.2)
    ax2.set_xlabel("landing of the airframe [-]")
    ticks = _landing_axis(ax2, 0.5, float(n.max()) + 0.5 if n.size else 1.5)  # every marker inside the axes
    ax1.set_title("Touchdown figures per landing", fontsize=10, loc="left")
    return _png(fig, {LANDING_TICKS_KEY: ticks})
