"""Figures of the seed paper (Figs. 6-12) drawn from library results, one PNG per figure.

Every ``fig*`` function only reads results it is given (pulses, strut responses, calibrations,
Table 1, polynomial coefficients) and writes one PNG; :func:`draw_paper_figures` computes those
results with the library and draws them all. Figures are built on :class:`matplotlib.figure.Figure`
(no pyplot, no global backend state); PNGs are rendered by the Agg canvas.

References
----------
T. Sireteanu, A.-M. Mitu, G. Ghita, *Condition monitoring of vehicle dampers using shock
excitation*, Figs. 6-12, eq. (13), (17), (19), (21).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.polynomial import polynomial as P
from numpy.typing import ArrayLike

from gearmon.core import calibration, dsp, paper, strut
from gearmon.core.arrays import FloatArray
from gearmon.core.calibration import Calibration
from gearmon.core.errors import ParameterError
from gearmon.core.shock import MINUS_3_DB, GaussianPulse

#: Resolution of the PNG files. [dots per inch]
DPI = 120
#: Pulse widths of Figs. 7-8 (the paper does not list them). [s]
FIG7_SIGMAS = (0.005, 0.01, 0.015, 0.02)
#: Strut and tire damping ratios of the case of eq. (17), Fig. 9. [-]
EQ17_ZETA2 = 0.3
EQ17_ZETA1 = 0.05
#: Time shown in Fig. 9. [s]
FIG9_WINDOW = 5.0
#: Exponents of section 5 (Figs. 11-12). [-]
POWER_LAW_ALPHAS = (0.5, 2.0)
#: One colour per damper exponent, alpha = 0.5, 1, 2.
ALPHA_COLORS = {0.5: "tab:green", 1.0: "tab:blue", 2.0: "tab:red"}


def _save(fig: Figure, path: str | Path) -> Path:
    """Render ``fig`` to a PNG at ``path`` with the Agg canvas (parent directories created)."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    fig.savefig(out, dpi=DPI)
    return out


def _pulse_times(pulses: Sequence[GaussianPulse]) -> FloatArray:
    """A fine time axis covering every pulse from 0 to 4 sigma past its centre. [s]"""
    end = max(float(np.max(p.tc)) + 4.0 * float(np.max(p.sigma)) for p in pulses)
    return np.linspace(0.0, max(end, 0.1), 1201)


def fig6_pulse(pulse: GaussianPulse, path: str | Path) -> Path:
    """Fig. 6: acceleration, velocity and displacement of one Gaussian pulse, with eq. (13) annotated.

    Parameters
    ----------
    pulse : GaussianPulse
        A single (scalar) pulse, e.g. ``V0 = 1 m/s``, ``sigma = 0.01 s``, ``tc = 0.05 s``.
    path : str or pathlib.Path
        PNG file to write.
    """
    t = _pulse_times([pulse])
    sigma, tc = float(np.asarray(pulse.sigma)), float(np.asarray(pulse.tc))
    width, peak, average = float(pulse.width), float(pulse.peak), float(pulse.average)
    t0, t1 = tc - width / 2, tc + width / 2

    fig = Figure(figsize=(8, 8), layout="constrained")
    ax_a, ax_v, ax_x = fig.subplots(3, 1, sharex=True)
    ax_a.plot(t, pulse.acceleration(t), color="tab:blue", label=r"$\ddot{x}_0(t)$, eq. (10)")
    ax_a.axhline(peak, color="tab:red", ls="--", lw=1)
    ax_a.text(tc + 1.6 * sigma, peak, rf"peak $V_0/(\sigma\sqrt{{2\pi}})$ = {peak:.1f} m/s$^2$", va="bottom", color="tab:red")
    ax_a.hlines(average, t0, t1, color="tab:green", ls="-.", lw=1.5)
    ax_a.text(tc + 1.8 * sigma, average, rf"average $V_0/(6\sigma)$ = {average:.1f} m/s$^2$", va="bottom", color="tab:green")
    ax_a.annotate("", xy=(t0, 0.25 * peak), xytext=(t1, 0.25 * peak), arrowprops={"arrowstyle": "<->", "color": "k"})
    ax_a.text(tc, 0.25 * peak + 1.0, rf"$\Delta t = 6\sigma$ = {width:.2f} s", ha="center", va="bottom")
    ax_a.set_ylabel("acceleration [m/s$^2$]")
    ax_a.set_ylim(0, 1.15 * peak)
    ax_a.legend(loc="upper left")
    ax_v.plot(t, pulse.velocity(t), color="tab:blue")
    ax_v.set_ylabel("velocity [m/s]")
    ax_x.plot(t, pulse.displacement(t), color="tab:blue")
    ax_x.set_ylabel("displacement [m]")
    ax_x.set_xlabel("time t [s]")
    for ax in (ax_a, ax_v, ax_x):
        for edge in (t0, t1):
            ax.axvline(edge, color="0.6", ls=":", lw=1)
        ax.grid(alpha=0.3)
    ax_x.set_xlim(t[0], t[-1])
    fig.suptitle(
        rf"Fig. 6 - Gaussian shock pulse, $V_0$ = {float(np.asarray(pulse.V0)):g} m/s, "
        rf"$\sigma$ = {sigma:g} s, $t_c$ = {tc:g} s (dotted: $t_c \pm 3\sigma$)"
    )
    return _save(fig, path)


def fig7_pulses(pulses: Sequence[GaussianPulse], path: str | Path) -> Path:
    """Fig. 7: acceleration time histories of pulses of several widths.

    Parameters
    ----------
    pulses : sequence of GaussianPulse
        Scalar pulses, one curve each.
    path : str or pathlib.Path
        PNG file to write.
    """
    t = _pulse_times(pulses)
    fig = Figure(figsize=(8, 5), layout="constrained")
    ax = fig.subplots()
    for p in pulses:
        ax.plot(t, p.acceleration(t), label=rf"$\sigma$ = {float(np.asarray(p.sigma)):g} s (peak {float(p.peak):.1f} m/s$^2$)")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(r"shock acceleration $\ddot{x}_0$ [m/s$^2$]")
    ax.set_xlim(t[0], t[-1])
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend()
    v0 = float(np.asarray(pulses[0].V0))
    ax.set_title(rf"Fig. 7 - Gaussian shock accelerations, $V_0$ = {v0:g} m/s, $t_c$ = {float(np.asarray(pulses[0].tc)):g} s")
    return _save(fig, path)


def fig8_spectra(pulses: Sequence[GaussianPulse], path: str | Path, f_max: float = 60.0) -> Path:
    """Fig. 8: amplitude spectra of the pulses, with their -3 dB cut-off frequencies marked.

    Parameters
    ----------
    pulses : sequence of GaussianPulse
        Scalar pulses, one curve each.
    path : str or pathlib.Path
        PNG file to write.
    f_max : float
        Highest frequency shown. [Hz]
    """
    f = np.linspace(0.0, f_max, 1201)
    fig = Figure(figsize=(8, 5), layout="constrained")
    ax = fig.subplots()
    level = MINUS_3_DB * float(np.max([np.abs(np.asarray(p.V0)) for p in pulses]))
    for p in pulses:
        fc = float(p.cutoff_frequency)
        (line,) = ax.plot(
            f, p.amplitude_spectrum(f), label=rf"$\sigma$ = {float(np.asarray(p.sigma)):g} s, $f_{{-3dB}}$ = {fc:.2f} Hz"
        )
        ax.plot([fc], [float(p.amplitude_spectrum(fc))], "o", color=line.get_color())
        ax.axvline(fc, color=line.get_color(), ls=":", lw=1)
    ax.axhline(level, color="0.4", ls="--", lw=1)
    ax.text(f_max, level, "-3 dB ", ha="right", va="bottom", color="0.3")
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel(r"amplitude $|X_0(f)|$ [m/s]")
    ax.set_xlim(0, f_max)
    ax.set_ylim(0, 1.05 * float(np.max([np.abs(np.asarray(p.V0)) for p in pulses])))
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Fig. 8 - Amplitude spectra of the shock accelerations (dots: -3 dB cut-offs)")
    return _save(fig, path)


def fig9_filtered_response(
    response: strut.StrutResponse,
    filtered: tuple[ArrayLike, ArrayLike],
    sigmas: Sequence[float],
    band: tuple[float, float],
    path: str | Path,
    window: float = FIG9_WINDOW,
) -> Path:
    """Fig. 9: unfiltered and band-pass filtered gear and fuselage accelerations, one column per pulse.

    Parameters
    ----------
    response : gearmon.core.strut.StrutResponse
        Simulated response, batch of one strut per pulse (shape ``(len(sigmas), N)``).
    filtered : tuple of array
        Band-pass filtered ``x1''`` and ``x2''``, each of shape ``(len(sigmas), N)``. [m/s^2]
    sigmas : sequence of float
        Pulse width of each column. [s]
    band : tuple of float
        Edges of the pass band, for the title. [Hz]
    path : str or pathlib.Path
        PNG file to write.
    window : float
        Time shown. [s]
    """
    t = response.t
    shown = t <= window
    x1f, x2f = (np.asarray(a, dtype=float) for a in filtered)
    fig = Figure(figsize=(11, 8.5), layout="constrained")
    axes = fig.subplots(3, len(sigmas), sharex=True, squeeze=False)
    for j, sigma in enumerate(sigmas):
        ax1, ax2, ax3 = axes[:, j]
        ax1.plot(t[shown], response.x1dd[j, shown], color="tab:blue", lw=0.8)
        ax1.set_title(rf"$\sigma$ = {sigma:g} s")
        ax2.plot(t[shown], response.x2dd[j, shown], color="tab:orange", lw=1.0)
        ax3.plot(t[shown], x1f[j, shown], color="tab:blue", lw=1.0, label=r"$\ddot{x}_{1f}$ (gear)")
        ax3.plot(t[shown], x2f[j, shown], color="tab:orange", lw=1.0, label=r"$\ddot{x}_{2f}$ (fuselage)")
        ax3.set_xlabel("time t [s]")
        for ax in (ax1, ax2, ax3):
            ax.grid(alpha=0.3)
            ax.set_xlim(0, window)
        if j == 0:
            ax1.set_ylabel("unfiltered $\\ddot{x}_1$\n(gear) [m/s$^2$]")
            ax2.set_ylabel("unfiltered $\\ddot{x}_2$\n(fuselage) [m/s$^2$]")
            ax3.set_ylabel("band-pass filtered\n[m/s$^2$]")
            ax3.legend(loc="upper right")
    fig.suptitle(
        rf"Fig. 9 - Unfiltered and filtered accelerations, eq. (17): $\zeta_2$ = {EQ17_ZETA2:g}, $\zeta_1$ = {EQ17_ZETA1:g}, "
        rf"$\omega_2$ = {paper.OMEGA2:g} rad/s, $\omega_1$ = {paper.OMEGA1:g} rad/s, $\mu$ = {paper.MU:g}"
        "\n"
        rf"brick-wall (FFT, zero-phase, non-causal) band {band[0]:.2f}-{band[1]:.2f} Hz"
        rf" over the {response.x1dd.shape[-1] / response.fs:g} s record"
    )
    return _save(fig, path)


def _polyline(ax: Axes, coeffs: ArrayLike, lo: float, hi: float, **style: object) -> None:
    """Draw ``c0 + c1 x + ...`` over ``[lo, hi]``."""
    x = np.linspace(lo, hi, 300)
    ax.plot(x, P.polyval(x, np.asarray(coeffs, dtype=float)), **style)  # type: ignore[arg-type]


def fig10_eq19(
    linear: Calibration,
    table: paper.Table1,
    published_averaged: ArrayLike,
    refit: ArrayLike,
    published: ArrayLike,
    path: str | Path,
    index_range: tuple[float, float] = (0.41, 0.70),
) -> Path:
    """Fig. 10: ``zeta2`` against ``Id~`` - dense calibration, Table 1 points, eq. (19) refitted and published.

    Parameters
    ----------
    linear : Calibration
        Dense linear calibration (its mean index is ``Id~``).
    table : gearmon.core.paper.Table1
        Table 1 recomputed.
    published_averaged : array
        ``Id~`` of the published Table 1, per row. [-]
    refit, published : array
        Coefficients ``c0..c3`` of eq. (19). [-]
    path : str or pathlib.Path
        PNG file to write.
    index_range : tuple of float
        ``Id~`` interval over which the two eq. (19) curves are drawn. [-]
    """
    start, stop = linear.branch
    fig = Figure(figsize=(8, 6), layout="constrained")
    ax = fig.subplots()
    ax.plot(
        linear.mean_index[start:stop],
        linear.grid[start:stop],
        color="0.2",
        lw=2.5,
        alpha=0.35,
        label="dense calibration (rising branch)",
    )
    ax.plot(
        linear.mean_index[: start + 1],
        linear.grid[: start + 1],
        color="0.2",
        lw=1.5,
        ls=":",
        alpha=0.6,
        label="dense calibration (below the minimum)",
    )
    _polyline(ax, refit, *index_range, color="tab:blue", lw=1.5, label="eq. (19) refitted")
    _polyline(ax, published, *index_range, color="tab:red", lw=1.5, ls="--", label="eq. (19) published")
    ax.plot(table.averaged, table.zeta2, "o", color="tab:blue", mfc="none", ms=8, label="Table 1 recomputed")
    ax.plot(np.asarray(published_averaged, dtype=float), table.zeta2, "x", color="tab:red", ms=7, label="Table 1 published")
    ax.set_xlim(index_range[0] - 0.01, index_range[1] + 0.02)
    ax.set_ylim(0.05, 0.55)
    ax.set_xlabel(r"damping efficiency index $\tilde{I}_d$ [-]")
    ax.set_ylabel(r"strut damping ratio $\zeta_2$ [-]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left")
    ax.set_title(r"Fig. 10 - Damping ratio $\zeta_2$ vs. damping efficiency index $\tilde{I}_d$ (eq. 19)")
    return _save(fig, path)


def fig11_linearization_velocity(curves: Mapping[float, tuple[ArrayLike, ArrayLike, ArrayLike]], path: str | Path) -> Path:
    """Fig. 11: linearization velocity ``ydot_max`` against ``Id~`` for power-law dampers.

    Parameters
    ----------
    curves : mapping of float to (index, ydot_max, in_range)
        Per exponent alpha: ``Id~`` [-], ``ydot_max`` [m/s] and whether ``Id~`` lies inside the
        linear calibration (points outside are drawn hollow: ``zeta2e`` is clipped there).
    path : str or pathlib.Path
        PNG file to write.
    """
    fig = Figure(figsize=(8, 5), layout="constrained")
    ax = fig.subplots()
    for alpha, (idx, ydot, ok) in curves.items():
        idx_, ydot_, ok_ = np.asarray(idx, float), np.asarray(ydot, float), np.asarray(ok, bool)
        color = ALPHA_COLORS.get(alpha)
        ax.plot(idx_[ok_], ydot_[ok_], "o-", color=color, label=rf"$\alpha$ = {alpha:g}")
        if np.any(~ok_):
            ax.plot(
                idx_[~ok_], ydot_[~ok_], "o", color=color, mfc="none", label=rf"$\alpha$ = {alpha:g}, outside linear calibration"
            )
    ax.set_xlabel(r"damping efficiency index $\tilde{I}_d$ [-]")
    ax.set_ylabel(r"linearization velocity $\dot{y}_{max}$ [m/s]")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(r"Fig. 11 - Maximum linearization velocity $\dot{y}_{max}$ vs. $\tilde{I}_d$ ($\lambda_2$ at 1 m/s)")
    return _save(fig, path)


def fig12_eq21(
    table: paper.Table1,
    power_law: Mapping[float, Calibration],
    refits: Mapping[float, ArrayLike],
    published: Mapping[float, ArrayLike],
    path: str | Path,
) -> Path:
    """Fig. 12: damping (``zeta2``, or ``lambda2`` for power laws) against ``Id~``, eq. (21) refitted and published.

    Parameters
    ----------
    table : gearmon.core.paper.Table1
        Table 1 recomputed (the alpha = 1 points, rows ``zeta2 >= 0.2``).
    power_law : mapping of float to Calibration
        Power-law calibrations by exponent alpha.
    refits, published : mapping of float to array
        Eq. (21) coefficients ``c0..c2`` by exponent alpha (1 included). [-]
    path : str or pathlib.Path
        PNG file to write.
    """
    rows = table.zeta2 >= paper.EQ21_MIN_DAMPING - 1e-12
    lo1, hi1 = float(table.averaged[rows].min()), float(table.averaged[rows].max())
    fig = Figure(figsize=(8.5, 6), layout="constrained")
    ax = fig.subplots()
    points: dict[float, tuple[FloatArray, FloatArray, tuple[float, float]]] = {
        1.0: (table.averaged[rows], table.zeta2[rows], (lo1, hi1))
    }
    for alpha, cal in power_law.items():
        start, stop = cal.branch
        points[alpha] = (cal.mean_index[start:stop], cal.grid[start:stop], cal.valid_index_range)
    for alpha in sorted(points):
        idx, damp, (lo, hi) = points[alpha]
        color = ALPHA_COLORS.get(alpha)
        name = r"$\zeta_2$" if alpha == 1.0 else r"$\lambda_2$"
        ax.plot(idx, damp, "o", color=color, mfc="none", label=rf"$\alpha$ = {alpha:g}: computed {name}")
        if alpha in refits:
            _polyline(ax, refits[alpha], lo, hi, color=color, lw=1.5, label=rf"$\alpha$ = {alpha:g}: eq. (21) refitted")
        if alpha in published:
            _polyline(
                ax, published[alpha], lo1, hi1, color=color, lw=1.5, ls="--", label=rf"$\alpha$ = {alpha:g}: eq. (21) published"
            )
    ax.set_xlabel(r"damping efficiency index $\tilde{I}_d$ [-]")
    ax.set_ylabel(r"$\zeta_2$ ($\alpha$ = 1) or $\lambda_2$ at 1 m/s ($\alpha \neq 1$) [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small", loc="upper left")
    ax.set_title(r"Fig. 12 - Linear and power-law damping vs. $\tilde{I}_d$ (eq. 21)")
    return _save(fig, path)


def _eq17_response(fs: float) -> tuple[strut.StrutResponse, tuple[FloatArray, FloatArray], tuple[float, float]]:
    """Simulate the case of eq. (17) for both pulses of eq. (18) and band-pass filter the outputs."""
    car = strut.QuarterCar.from_ratios(mu=paper.MU, omega1=paper.OMEGA1, omega2=paper.OMEGA2, zeta1=EQ17_ZETA1, zeta2=EQ17_ZETA2)
    samples = np.stack([p.sample(fs, paper.DURATION) for p in paper.shocks()])
    response = strut.simulate(car, samples, fs)
    fc = float(car.fc)
    filtered = (dsp.bandpass(response.x1dd, fs, fc), dsp.bandpass(response.x2dd, fs, fc))
    return response, filtered, dsp.band_edges(fc)


def draw_paper_figures(
    out_dir: str | Path,
    *,
    table: paper.Table1 | None = None,
    linear: Calibration | None = None,
    power_law: Mapping[float, Calibration] | None = None,
    fs: float = paper.FS,
) -> list[Path]:
    """Write Figs. 6-12 of the paper as PNG files into ``out_dir`` (created if missing).

    Results not given are computed with the library (the power-law calibrations take about 1 s each).

    Parameters
    ----------
    out_dir : str or pathlib.Path
        Directory for the PNG files.
    table : gearmon.core.paper.Table1, optional
        Table 1 recomputed (``paper.table1()``).
    linear : Calibration, optional
        Dense linear calibration (``paper.linear_calibration()``).
    power_law : mapping of float to Calibration, optional
        Power-law calibrations by exponent (``paper.power_law_calibration(alpha)`` for 0.5 and 2).
    fs : float
        Sampling rate of the Fig. 9 simulation. [Hz]

    Returns
    -------
    list of pathlib.Path
        The files written, in figure order.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"figure directory {str(out)!r} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    table = paper.table1() if table is None else table
    linear = paper.linear_calibration() if linear is None else linear
    if power_law is None:
        power_law = {alpha: paper.power_law_calibration(alpha) for alpha in POWER_LAW_ALPHAS}
    regressions = paper.published_regressions()
    _, _, published_index = paper.published_table1()

    base = GaussianPulse(V0=paper.V0, sigma=0.01, tc=paper.TC)
    pulses = [GaussianPulse(V0=paper.V0, sigma=s, tc=paper.TC) for s in FIG7_SIGMAS]
    response, filtered, band = _eq17_response(fs)
    curves = {}
    lo, hi = linear.valid_index_range
    for alpha, cal in power_law.items():
        idx, ydot = calibration.linearization_velocity_curve(linear, cal)
        curves[alpha] = (idx, ydot, (idx >= lo) & (idx <= hi))
    refits = {1.0: paper.refit_eq21_linear(table), **{a: paper.refit_eq21_power_law(c) for a, c in power_law.items()}}
    published = {a: regressions[f"eq21_alpha{a:g}"] for a in (1.0, *power_law) if f"eq21_alpha{a:g}" in regressions}

    return [
        fig6_pulse(base, out / "fig06_pulse.png"),
        fig7_pulses(pulses, out / "fig07_pulses.png"),
        fig8_spectra(pulses, out / "fig08_spectra.png"),
        fig9_filtered_response(response, filtered, paper.SIGMAS, band, out / "fig09_filtered_response.png"),
        fig10_eq19(
            linear,
            table,
            0.5 * (published_index[:, -2] + published_index[:, -1]),
            paper.refit_eq19(table, linear),
            regressions["eq19"],
            out / "fig10_eq19.png",
        ),
        fig11_linearization_velocity(curves, out / "fig11_linearization_velocity.png"),
        fig12_eq21(table, power_law, refits, published, out / "fig12_eq21.png"),
    ]


def plot_calibrations(curves: Mapping[str, Calibration], path: str | Path, title: str = "") -> Path:
    """Each strut's ``zeta2(Id)`` curve with the nuisance band, one panel (like the paper's Fig. 10).

    Parameters
    ----------
    curves : mapping of str to Calibration
        Linear calibrations by strut name.
    path : str or pathlib.Path
        PNG file to write.
    title : str
        Figure title.
    """
    fig = Figure(figsize=(8.0, 5.5))
    ax = fig.add_subplot(1, 1, 1)
    for name, cal in curves.items():
        start, stop = cal.branch
        grid = cal.grid[start:stop]
        mean = cal.mean_index[start:stop]
        (line,) = ax.plot(mean, grid, label=f"{name} (f_c {cal.omega2 / (2 * np.pi):.2f} Hz, mu {cal.mu:.1f})")
        ax.fill_betweenx(
            grid, cal.index[:, start:stop].min(axis=0), cal.index[:, start:stop].max(axis=0), color=line.get_color(), alpha=0.2
        )
    ax.set_xlabel(r"damping efficiency index $I_d$ [-]")
    ax.set_ylabel(r"strut damping ratio $\zeta_2$ [-]")
    ax.set_title(title or "Calibration curves (band: nuisance spread)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", fontsize=9)
    return _save(fig, path)
