"""Recompute the seed paper with the library and set it beside the published values.

:func:`reproduce` is pure (no printing): it recomputes Table 1, refits eq. (19) and eq. (21), computes
the Fig. 11 linearization-velocity curves and returns one JSON-ready dict. ``scripts/reproduce_paper.py``
formats it as a text report or as JSON, and optionally writes the figures through :mod:`gearmon.report.plots`.

Keys of the returned dict
-------------------------
``parameters``
    The case of eq. (18) as computed (SI units).
``table1``, ``table1_published``, ``table1_max_abs_diff``
    Table 1 recomputed and as published, ``{"zeta2": [9], "columns": [11], "Id": [[11] x 9]}``, and
    the largest absolute difference of ``Id`` between them.
``eq19``
    Cubic ``zeta2(Id~)`` refitted over the rising branch of Table 1, the published coefficients and
    the largest difference of ``zeta2`` between the two curves over ``Id~`` in [0.41, 0.70].
``eq21``
    Quadratics of eq. (21) for ``alpha`` = 1, 0.5 and 2 (keys ``alpha1``, ``alpha0.5``, ``alpha2``):
    refitted and published coefficients, the ``Id~`` range compared over and the largest difference.
    For ``alpha != 1`` also the "identity" reading ``lambda2 = (alpha + 1)/2 zeta2_eq21_alpha1(Id~)``.
``fig11``
    Linearization velocity ``ydot_max`` against ``Id~`` for ``alpha`` = 0.5 and 2.
``plots``
    Paths of the PNG figures, when ``plots_dir`` is given.

References
----------
T. Sireteanu, A.-M. Mitu, G. Ghita, *Condition monitoring of vehicle dampers using shock
excitation*, eq. (18)-(21), Table 1, Figs. 6-12.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.polynomial import polynomial as P
from numpy.typing import ArrayLike

from gearmon.core import calibration, dsp, paper
from gearmon.core.arrays import FloatArray
from gearmon.core.calibration import Calibration

#: Exponents of the power-law dampers of section 5. [-]
POWER_LAW_ALPHAS = (0.5, 2.0)
#: ``Id~`` interval over which the refitted and published eq. (19) are compared (Fig. 10). [-]
EQ19_INDEX_RANGE = (0.41, 0.70)
#: Points at which two polynomials are compared over an interval. [-]
COMPARISON_POINTS = 1001


def _alpha_key(alpha: float) -> str:
    """``"alpha1"``, ``"alpha0.5"``, ``"alpha2"``: the suffix of ``published_regressions()`` keys."""
    return f"alpha{alpha:g}"


def _coefficients(c: ArrayLike) -> list[float]:
    """Polynomial coefficients as a list, trailing exact zeros dropped (eq. 21 has no ``c3``). [-]"""
    values = [float(v) for v in np.asarray(c, dtype=float)]
    while len(values) > 1 and values[-1] == 0.0:
        values.pop()
    return values


def _max_abs_diff(a: ArrayLike, b: ArrayLike, lo: float, hi: float) -> float:
    """Largest ``|a(x) - b(x)|`` of two polynomials ``c0 + c1 x + ...`` over ``x`` in ``[lo, hi]``. [-]

    Parameters
    ----------
    a, b : array
        Coefficients, lowest degree first. [-]
    lo, hi : float
        Interval of the damping index. [-]
    """
    x = np.linspace(lo, hi, COMPARISON_POINTS)
    return float(np.max(np.abs(P.polyval(x, np.asarray(a, float)) - P.polyval(x, np.asarray(b, float)))))


def _max_rel_diff(a: ArrayLike, reference: ArrayLike, lo: float, hi: float) -> float:
    """Largest ``|a(x) - r(x)| / |r(x)|`` over ``[lo, hi]``. [-]

    Parameters
    ----------
    a, reference : array
        Coefficients, lowest degree first. [-]
    lo, hi : float
        Interval of the damping index. [-]
    """
    x = np.linspace(lo, hi, COMPARISON_POINTS)
    r = P.polyval(x, np.asarray(reference, float))
    return float(np.max(np.abs(P.polyval(x, np.asarray(a, float)) - r) / np.abs(r)))


def _table_dict(zeta2: ArrayLike, columns: list[str], index: ArrayLike) -> dict[str, Any]:
    """Table 1 in the layout of ``table1.csv``: ``{"zeta2", "columns", "Id"}``. [-]"""
    return {"zeta2": np.asarray(zeta2, float).tolist(), "columns": list(columns), "Id": np.asarray(index, float).tolist()}


def _eq21_linear(table: paper.Table1, published: FloatArray) -> dict[str, Any]:
    """Eq. (21) for alpha = 1, compared over the ``Id~`` of the rows with ``zeta2 >= 0.2``."""
    refit = paper.refit_eq21_linear(table)
    rows = table.zeta2 >= paper.EQ21_MIN_DAMPING - 1e-12
    lo, hi = float(table.averaged[rows].min()), float(table.averaged[rows].max())
    return {
        "alpha": 1.0,
        "quantity": "zeta2",
        "refit": _coefficients(refit),
        "published": _coefficients(published),
        "index_range": [lo, hi],
        "max_abs_diff": _max_abs_diff(refit, published, lo, hi),
    }


def _eq21_power_law(
    alpha: float,
    cal: Calibration,
    published: FloatArray,
    alpha1_refit: ArrayLike,
    alpha1_published: ArrayLike,
    alpha1_range: tuple[float, float],
) -> dict[str, Any]:
    """Eq. (21) for a power-law damper: refit over the calibration's rising branch, and the identity reading.

    The identity reading is ``lambda2(Id~) = (alpha + 1)/2 zeta2_alpha1(Id~)``, i.e. eq. (20) with the
    equivalence velocity taken as the one at which ``lambda2`` is defined; it is compared with the
    published line over the ``Id~`` range of the alpha = 1 fit, once from the refitted and once from
    the published alpha = 1 line.
    """
    refit = paper.refit_eq21_power_law(cal)
    lo, hi = cal.valid_index_range
    factor = 0.5 * (alpha + 1.0)
    identity: dict[str, Any] = {"factor": factor, "index_range": list(alpha1_range)}
    for name, line in (("from_refit_alpha1", alpha1_refit), ("from_published_alpha1", alpha1_published)):
        coeffs = factor * np.asarray(line, dtype=float)
        identity[name] = {
            "coefficients": _coefficients(coeffs),
            "max_abs_diff": _max_abs_diff(coeffs, published, *alpha1_range),
            "max_rel_diff": _max_rel_diff(coeffs, published, *alpha1_range),
        }
    start, stop = cal.branch
    return {
        "alpha": float(alpha),
        "quantity": "lambda2",
        "refit": _coefficients(refit),
        "published": _coefficients(published),
        "index_range": [lo, hi],
        "max_abs_diff": _max_abs_diff(refit, published, lo, hi),
        "calibration": {
            "lambda2": cal.grid.tolist(),
            "mean_index": cal.mean_index.tolist(),
            "rising_branch": [int(start), int(stop)],
            "reference_velocity": cal.reference_velocity,
        },
        "identity": identity,
    }


def _fig11(linear: Calibration, cal: Calibration) -> dict[str, Any]:
    """Fig. 11 curve ``ydot_max(Id~)``; ``in_range`` is False where ``Id~`` lies outside the linear
    calibration (there ``zeta2e`` is clipped to the end of that calibration)."""
    idx, ydot = calibration.linearization_velocity_curve(linear, cal)
    lo, hi = linear.valid_index_range
    return {
        "alpha": cal.alpha,
        "index": np.asarray(idx).tolist(),
        "ydot_max": np.asarray(ydot).tolist(),
        "in_range": ((idx >= lo) & (idx <= hi)).tolist(),
    }


def reproduce(plots_dir: str | Path | None = None) -> dict[str, Any]:
    """Recompute Table 1, eq. (19), eq. (21) and Fig. 11 of the paper and compare with the published values.

    Each calibration is computed once: Table 1 and the dense linear calibration by the exact
    frequency-domain path, the power-law calibrations (alpha = 0.5, 2) by batched time-domain
    simulation (about 1 s each).

    Parameters
    ----------
    plots_dir : str or pathlib.Path, optional
        Directory to write the PNG figures into (created if missing); no figures when None.

    Returns
    -------
    dict
        JSON-ready results; the keys are described in the module docstring.
    """
    table = paper.table1()
    zeta2_pub, columns_pub, index_pub = paper.published_table1()
    linear = paper.linear_calibration()
    power_law = {alpha: paper.power_law_calibration(alpha) for alpha in POWER_LAW_ALPHAS}
    published = paper.published_regressions()

    eq19_refit = paper.refit_eq19(table, linear)
    eq21: dict[str, Any] = {_alpha_key(1.0): _eq21_linear(table, published["eq21_alpha1"])}
    alpha1 = eq21[_alpha_key(1.0)]
    alpha1_range = (alpha1["index_range"][0], alpha1["index_range"][1])
    for alpha, cal in power_law.items():
        eq21[_alpha_key(alpha)] = _eq21_power_law(
            alpha, cal, published[f"eq21_{_alpha_key(alpha)}"], alpha1["refit"], alpha1["published"], alpha1_range
        )

    result: dict[str, Any] = {
        "parameters": {
            "V0": paper.V0,
            "tc": paper.TC,
            "sigma": list(paper.SIGMAS),
            "T": paper.DURATION,
            "mu": paper.MU,
            "omega2": paper.OMEGA2,
            "zeta1": list(paper.ZETA1),
            "f1": list(paper.F1),
            "fs": paper.FS,
            "half_width": dsp.DEFAULT_HALF_WIDTH,
            "linear_index_range": list(linear.valid_index_range),
            "linear_zeta2_range": list(linear.valid_grid_range),
        },
        "table1": table.to_dict(),
        "table1_published": _table_dict(zeta2_pub, columns_pub, index_pub),
        "table1_max_abs_diff": float(np.max(np.abs(table.index - index_pub))),
        "eq19": {
            "refit": _coefficients(eq19_refit),
            "published": _coefficients(published["eq19"]),
            "index_range": list(EQ19_INDEX_RANGE),
            "max_abs_diff_zeta2": _max_abs_diff(eq19_refit, published["eq19"], *EQ19_INDEX_RANGE),
        },
        "eq21": eq21,
        "fig11": {_alpha_key(alpha): _fig11(linear, cal) for alpha, cal in power_law.items()},
    }
    if plots_dir is not None:
        from gearmon.report import plots  # matplotlib only when figures are asked for

        paths = plots.draw_paper_figures(plots_dir, table=table, linear=linear, power_law=power_law)
        result["plots"] = [str(p) for p in paths]
    return result


IDENTITY_NOTE = """\
Note on eq. (21), alpha = 0.5 and 2. The quadratics refitted here read lambda2 of eq. (20) at the
shock velocity V0 = 1 m/s, one fixed damper per grid value, and they do not reproduce the published
lines (see the max differences above). The published alpha = 0.5 and alpha = 2 lines are instead,
within the relative differences listed under "identity", (alpha + 1)/2 times the published alpha = 1
line: lambda2 = (alpha + 1)/2 zeta2e, i.e. eq. (20) with ydot_max equal to the velocity at which
lambda2 is defined. The paper evidently took lambda2 at the equivalence velocity itself; under that
reading lambda2(Id~) = (alpha + 1)/2 zeta2(Id~) holds by construction, so the two lines follow from
the alpha = 1 line. The paper does not say at which velocity its lambda2 is taken.
"""


def _coeffs(values: Sequence[float]) -> str:
    return "  ".join(f"{v:+10.5f}" for v in values)


def format_report(result: dict[str, Any]) -> str:
    """The text report of a :func:`gearmon.report.reproduce.reproduce` result."""
    lines: list[str] = []
    add = lines.append
    p = result["parameters"]
    add("Reproduction of Sireteanu, Mitu & Ghita, 'Condition monitoring of vehicle dampers using shock excitation'")
    add(
        f"case of eq. (18): V0 = {p['V0']:g} m/s, tc = {p['tc']:g} s, sigma = {', '.join(f'{s:g}' for s in p['sigma'])} s, "
        f"T = {p['T']:g} s, mu = {p['mu']:g}, omega2 = {p['omega2']:g} rad/s"
    )
    add(
        f"  zeta1 = {', '.join(f'{z:g}' for z in p['zeta1'])}, f1 = {', '.join(f'{f:g}' for f in p['f1'])} Hz; "
        f"fs = {p['fs']:g} Hz (not stated in the paper), brick-wall band f_c (1 +- {p['half_width']:g})"
    )
    add("")

    calc, pub = result["table1"], result["table1_published"]
    add("Table 1 - damping efficiency index Id: recomputed (calc), published (pub), calc - pub (diff)")
    add("  columns: " + ", ".join(calc["columns"]))
    add(f"{'zeta2':>6} {'':4} " + " ".join(f"{i + 1:>6d}" for i in range(len(calc["columns"]))))
    for z, row_c, row_p in zip(calc["zeta2"], calc["Id"], pub["Id"]):
        add(f"{z:6.2f} calc " + " ".join(f"{v:6.3f}" for v in row_c))
        add(f"{'':6} pub  " + " ".join(f"{v:6.3f}" for v in row_p))
        add(f"{'':6} diff " + " ".join(f"{c - q:+6.3f}" for c, q in zip(row_c, row_p)))
    add(f"  max |calc - pub| = {result['table1_max_abs_diff']:.4f} (published to 3 decimals)")
    add("")

    eq19 = result["eq19"]
    add("Eq. (19) - zeta2(Id~) = c0 + c1 Id~ + c2 Id~^2 + c3 Id~^3")
    add(f"  {'':10} " + "  ".join(f"{'c' + str(i):>10}" for i in range(len(eq19["refit"]))))
    add(f"  {'refit':10} " + _coeffs(eq19["refit"]))
    add(f"  {'published':10} " + _coeffs(eq19["published"]))
    lo, hi = eq19["index_range"]
    add(f"  max |zeta2 refit - zeta2 published| over Id~ in [{lo:.2f}, {hi:.2f}] = {eq19['max_abs_diff_zeta2']:.4f}")
    add("")

    add("Eq. (21) - quadratics zeta2(Id~) (alpha = 1) and lambda2(Id~) (alpha = 0.5, 2), lambda2 at 1 m/s")
    for entry in result["eq21"].values():
        lo, hi = entry["index_range"]
        add(f"  alpha = {entry['alpha']:g} ({entry['quantity']}):")
        add(f"    {'refit':10} " + _coeffs(entry["refit"]))
        add(f"    {'published':10} " + _coeffs(entry["published"]))
        add(f"    max |refit - published| over Id~ in [{lo:.3f}, {hi:.3f}] = {entry['max_abs_diff']:.4f}")
        identity = entry.get("identity")
        if identity:
            ilo, ihi = identity["index_range"]
            add(
                f"    identity reading lambda2 = {identity['factor']:g} zeta2_eq21_alpha1(Id~)"
                f" over Id~ in [{ilo:.3f}, {ihi:.3f}]:"
            )
            for name, label in (
                ("from_published_alpha1", "published alpha=1 line"),
                ("from_refit_alpha1", "refitted alpha=1 line"),
            ):
                d = identity[name]
                add(
                    f"      from the {label:22}: {_coeffs(d['coefficients'])}   max diff {d['max_abs_diff']:.4f} "
                    f"({100 * d['max_rel_diff']:.1f} %)"
                )
    add("")
    add(IDENTITY_NOTE.rstrip())
    add("")

    add("Fig. 11 - linearization velocity ydot_max against Id~ ('*': Id~ outside the linear calibration, zeta2e clipped)")
    for curve in result["fig11"].values():
        pairs = [f"{i:.3f}:{v:.3f}{'' if ok else '*'}" for i, v, ok in zip(curve["index"], curve["ydot_max"], curve["in_range"])]
        add(f"  alpha = {curve['alpha']:g}: " + "  ".join(pairs) + " [-]:[m/s]")
    if "plots" in result:
        add("")
        add("Figures written:")
        lines.extend(f"  {path}" for path in result["plots"])
    return "\n".join(lines)
