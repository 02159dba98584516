"""The servicing view of a gas-spring strut: its identified spring scale as a servicing state, and the chart.

A manual's servicing chart plots the strut's gas pressure against its extension, at rest under the
aircraft's weight, as a nominal curve with a tolerance band: a strut whose (extension, pressure) point
lies below the band is under-charged. gearmon identifies the spring's scale (``stiffness_ratio``, the
tangent stiffness relative to nominal): at the same gas volume the pressure scales with the charge,
so a strut at stiffness ratio ``k`` has the pressure curve ``k P(s)`` (a 15 % loss of stiffness is
about a 15 % loss of precharge, :data:`gearmon.core.rules.SERVICE_STIFFNESS`).

The curves are isothermal (a strut serviced at rest): ``P(s) = P0 V0 / (V0 - A s)`` with the file's
``gas_precharge`` ``P0`` [Pa], ``gas_volume`` ``V0`` [m^3] and ``gas_area`` ``A`` [m^2] at stroke ``s``
[m] from full extension; the extension shown is ``S - s`` with ``S`` the static compression plus
the travel. The strut's own point is where its curve carries the static load: ``k P(s) = F_s / A``.
The band is the airframe's ``[servicing] pressure_tolerance`` around the nominal curve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from gearmon.report.figures import WIDTH, _png
from gearmon.sim.manual import manual_of

#: Pascals per psi (servicing charts are in psi in most manuals; gearmon's files are SI). [Pa/psi]
PA_PER_PSI = 6894.757293168
#: Metres per inch. [m/in]
M_PER_IN = 0.0254
#: A state outside the band is stated when the identified ratio is this many standard errors beyond the band's edge. [-]
CONFIDENCE_SIGMAS = 2.0


@dataclass(frozen=True)
class ServicingState:
    """A gas-spring strut's servicing state from its identified spring scale.

    Attributes
    ----------
    strut : str
        The strut.
    ratio, ratio_sigma : float
        Identified stiffness relative to nominal and its standard error (NaN when not identified). [-]
    tolerance : float
        The band's half-width, a fraction of the nominal pressure. [-]
    state : str
        ``low`` (below the band by ``CONFIDENCE_SIGMAS`` standard errors), ``high`` (above it so),
        ``uncertain`` (outside the band, not by that much), ``within`` or ``unknown``.
    text : str
        What the report says: ``"charge low: service per <task>"`` or ``"within the servicing band"``.
    """

    strut: str
    ratio: float
    ratio_sigma: float
    tolerance: float
    state: str
    text: str


def servicing_state(strut: str, ratio: float, ratio_sigma: float, tolerance: float, task: str) -> ServicingState:
    """The state of a strut at stiffness ratio ``ratio`` [-] against the band ``1 +- tolerance`` [-]."""
    if not math.isfinite(ratio):
        return ServicingState(
            strut, ratio, ratio_sigma, tolerance, "unknown", "servicing state unknown: the spring was not identified"
        )
    margin = CONFIDENCE_SIGMAS * (ratio_sigma if math.isfinite(ratio_sigma) else 0.0)
    if ratio + margin < 1.0 - tolerance:
        return ServicingState(strut, ratio, ratio_sigma, tolerance, "low", f"charge low: service per {task}")
    if ratio - margin > 1.0 + tolerance:
        return ServicingState(strut, ratio, ratio_sigma, tolerance, "high", f"charge high: check the servicing per {task}")
    if abs(ratio - 1.0) > tolerance:  # outside the band, but not by CONFIDENCE_SIGMAS standard errors
        text = f"possibly {'low' if ratio < 1.0 else 'high'}: check the charge at the next servicing ({task})"
        return ServicingState(strut, ratio, ratio_sigma, tolerance, "uncertain", text)
    return ServicingState(strut, ratio, ratio_sigma, tolerance, "within", "within the servicing band")


def _curves(definition: Any, static_force: float, static_compression: float) -> dict[str, Any]:
    """Stroke grid [m], extension [m] and nominal pressure [Pa] of a gas strut; its static pressure [Pa]."""
    p0, a, v0 = definition.gas_precharge, definition.gas_area, definition.gas_volume
    full = static_compression + definition.travel
    s = np.linspace(0.0, full, 200)
    return {"s": s, "extension": full - s, "pressure": p0 * v0 / (v0 - a * s), "static": static_force / a, "full": full}


def strut_point(definition: Any, ratio: float, static_force: float, full: float) -> tuple[float, float]:
    """Where a strut at stiffness ratio ``ratio`` rests: its extension [m] and gas pressure [Pa] under ``static_force`` [N]."""
    p0, a, v0 = definition.gas_precharge, definition.gas_area, definition.gas_volume
    pressure = static_force / a
    s = (v0 - ratio * p0 * v0 / pressure) / a  # ratio p0 v0 / (v0 - a s) = F_s / A
    return full - s, pressure


def servicing_figure(frame: Any, strut: str, ratio: float, ratio_sigma: float) -> tuple[bytes, ServicingState] | None:
    """The servicing chart of a gas strut (PNG) and its state; None for a linear spring."""
    definition = frame.strut(strut)
    gas = frame.gas_spring(definition)
    if gas is None:
        return None
    manual = manual_of(frame)
    state = servicing_state(strut, ratio, ratio_sigma, manual.tolerance, manual.task)
    c = _curves(definition, gas.static_force, gas.static_compression)
    tol = manual.tolerance
    fig = Figure(figsize=(WIDTH, 3.2))
    ax = fig.add_subplot()
    x, p = c["extension"] / M_PER_IN, c["pressure"] / PA_PER_PSI
    ax.fill_between(x, (1 - tol) * p, (1 + tol) * p, color="tab:green", alpha=0.2, label=f"servicing band (+-{100 * tol:.0f} %)")
    ax.plot(x, p, color="tab:green", lw=1.5, label="nominal servicing curve")
    ax.axhline(c["static"] / PA_PER_PSI, color="0.5", lw=0.8, ls=":", label="static load / gas area")
    if math.isfinite(ratio):
        ax.plot(
            x,
            ratio * p,
            color="tab:red" if state.state != "within" else "tab:blue",
            lw=1.2,
            ls="--",
            label=f"identified (stiffness {ratio:.2f})",
        )
        ext, pres = strut_point(definition, ratio, gas.static_force, c["full"])
        ax.plot([ext / M_PER_IN], [pres / PA_PER_PSI], "o", color="black", ms=6, label="the strut at rest")
    ax.set_xlabel("strut extension [in]")
    ax.set_ylabel("gas pressure [psi]")
    ax.set_ylim(0, float(np.max(p)) * 1.15)
    ax.set_title(f"{strut}: {state.text}", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return _png(fig), state


__all__ = ["PA_PER_PSI", "ServicingState", "servicing_figure", "servicing_state", "strut_point"]
