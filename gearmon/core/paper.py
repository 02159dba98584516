"""The seed paper's numerical cases, recomputed by the library (Table 1, eq. 19 and 21).

The published values ship with the package (``gearmon/reference/``) so that
``scripts/reproduce_paper.py`` and the tests can print and check them beside the recomputed ones.

Case of eq. (18): ``V0 = 1 m/s``, ``sigma = 0.01, 0.02 s``, ``T = 15 s``, ``t_c = 0.05 s``,
``zeta1 = 0, 0.05, 0.1``, ``f1 = 9.95, 10, 10.05 Hz`` (the table header; the text's "10.5" is a
typo of the transcription note), ``zeta2 = 0.1 ... 0.5``, ``mu = 10``, ``omega2 = 6.28 rad/s``. The
paper does not state its sampling rate; 1 kHz is used.

References
----------
T. Sireteanu, A.-M. Mitu, G. Ghita, *Condition monitoring of vehicle dampers using shock
excitation*, eq. (17)-(21), Table 1, Fig. 10.
"""

from __future__ import annotations

import csv
import functools
import math
from dataclasses import dataclass
from importlib import resources
from typing import Any

import numpy as np

from gearmon.core import calibration, dsp
from gearmon.core.arrays import FloatArray
from gearmon.core.calibration import Calibration
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import QuarterCar
from gearmon.core.strut_frequency import frequency_response

#: Shock velocity of eq. (18). [m/s]
V0 = 1.0
#: Pulse centre of eq. (18). [s]
TC = 0.05
#: Pulse widths of eq. (18). [s]
SIGMAS = (0.01, 0.02)
#: Record length of eq. (18). [s]
DURATION = 15.0
#: Mass ratio of eq. (18). [-]
MU = 10.0
#: Suspension frequency of eq. (17)-(18). [rad/s]
OMEGA2 = 6.28
#: Tire frequency of eq. (17). [rad/s]
OMEGA1 = 62.8
#: Sampling rate used to recompute the paper (not stated there). [Hz]
FS = 1000.0
#: Tire damping ratios of Table 1. [-]
ZETA1 = (0.0, 0.05, 0.1)
#: Tire frequencies of Table 1. [Hz]
F1 = (9.95, 10.0, 10.05)
#: Strut damping ratios of Table 1. [-]
ZETA2 = tuple(round(0.1 + 0.05 * i, 2) for i in range(9))
#: The eq. (21) fits span zeta2e = lambda2 >= 0.2 (section 5). [-]
EQ21_MIN_DAMPING = 0.2


@functools.lru_cache(maxsize=8)
def _read(name: str) -> tuple[tuple[str, ...], ...]:
    """The rows of a reference table (parsed once per process; immutable, so the cache is safe)."""
    return tuple(tuple(row) for row in _parse(name))


def _parse(name: str) -> list[list[str]]:
    text = resources.files("gearmon.reference").joinpath(name).read_text(encoding="utf-8")
    return [row for row in csv.reader(line for line in text.splitlines() if line and not line.startswith("#"))]


def published_table1() -> tuple[FloatArray, list[str], FloatArray]:
    """Table 1 as published: ``(zeta2 (9,), column names (11,), Id (9, 11))``. [-]"""
    header, *rows = _read("table1.csv")
    data = np.array([[float(v) for v in row] for row in rows])
    return data[:, 0], list(header[1:]), data[:, 1:]


def published_regressions() -> dict[str, FloatArray]:
    """Coefficients ``c0..c3`` of eq. (19) and eq. (21), by name (``eq19``, ``eq21_alpha1``, ...). [-]"""
    header, *rows = _read("regressions.csv")
    cols = {name: i for i, name in enumerate(header)}
    return {row[cols["name"]]: np.array([float(row[cols[c]]) for c in ("c0", "c1", "c2", "c3")]) for row in rows}


def shocks() -> tuple[GaussianPulse, ...]:
    """The two Gaussian pulses of eq. (18). [m/s^2]"""
    return tuple(GaussianPulse(V0=V0, sigma=s, tc=TC) for s in SIGMAS)


def _nuisance(fs: float) -> dict[str, Any]:
    """Table 1's nuisance set for the calibrations: its tire cases and both pulses, 15 s at ``fs`` [Hz].

    Table 1 spans f1 = 9.95, 10, 10.05 Hz: tire stiffness factors (f1 / 10 Hz)^2 about 2 pi 10 Hz.
    """
    return {
        "fs": fs,
        "duration": DURATION,
        "zeta1": ZETA1,
        "tire_stiffness_factors": tuple((f / 10.0) ** 2 for f in F1),
        "shocks": shocks(),
    }


@dataclass(frozen=True)
class Table1:
    """Table 1 recomputed.

    Attributes
    ----------
    zeta2 : numpy.ndarray, shape (9,)
        Strut damping ratios. [-]
    columns : list of str
        The 11 column names of ``table1.csv``.
    index : numpy.ndarray, shape (9, 11)
        ``Id`` in the layout of ``table1.csv``. [-]
    """

    zeta2: FloatArray
    columns: list[str]
    index: FloatArray

    @property
    def averaged(self) -> FloatArray:
        """``Id~ = 0.5 (Id~1 + Id~2)`` of Fig. 10 and eq. (19), per row. [-]"""
        return np.asarray(0.5 * (self.index[:, -2] + self.index[:, -1]))

    def to_dict(self) -> dict[str, Any]:
        """``{"zeta2": [...9], "columns": [...11], "Id": [[...11] x 9]}``."""
        return {"zeta2": self.zeta2.tolist(), "columns": list(self.columns), "Id": self.index.tolist()}


def table1(fs: float = FS, half_width: float = dsp.DEFAULT_HALF_WIDTH) -> Table1:
    """Recompute Table 1 (162 cases) by the exact frequency-domain path.

    The brick-wall index of eq. (16) from the spectra at the band's bins (Parseval), as
    :func:`gearmon.core.calibration.linear_damping_index` takes it, with the pulses' spectra summed
    directly over their non-zero samples at those few bins (:func:`gearmon.core.dsp.rfft_at`) rather
    than by whole-record FFTs: every case of the table has the same ``f_c`` and so the same band.

    Parameters
    ----------
    fs : float
        Sampling rate. [Hz]
    half_width : float
        Band half-width relative to ``f_c``. [-]
    """
    z1 = np.repeat(ZETA1, len(F1))
    f1 = np.tile(F1, len(ZETA1))
    zeta2 = np.asarray(ZETA2)
    car = QuarterCar.from_ratios(
        mu=MU, omega1=2 * math.pi * f1[None, :, None], omega2=OMEGA2, zeta1=z1[None, :, None], zeta2=zeta2[None, None, :]
    )
    pulses = np.stack([p.sample(fs, DURATION) for p in shocks()])  # (2, N)
    n = pulses.shape[-1]
    fc = OMEGA2 / (2.0 * math.pi)
    dsp.check_sampling(fs, n, fc, half_width, "shock input")
    bins = np.flatnonzero(dsp.band_mask(n, fs, fc, half_width))
    x0 = dsp.rfft_at(pulses, bins)[:, None, None, :]  # (2, 1, 1, bins)
    h1, h2 = frequency_response(car, bins * (fs / n))  # (1, 9, 9, bins)
    idx = dsp.damping_index_from_spectra(h1 * x0, h2 * x0)  # (2, 9, 9)
    per_case = idx[0].T  # sigma = 0.01 s columns, rows zeta2
    averages = idx.mean(axis=1).T  # (9, 2)
    _, names, _ = published_table1()
    return Table1(zeta2=zeta2, columns=names, index=np.concatenate([per_case, averages], axis=1))


def linear_calibration(fs: float = FS, zeta2: FloatArray | None = None) -> Calibration:
    """The paper's nuisance set (Table 1's nine tire cases, both pulses) on a dense ``zeta2`` grid."""
    grid = np.round(np.arange(0.05, 1.5001, 0.005), 4) if zeta2 is None else zeta2
    return calibration.calibrate_linear(MU, 2 * math.pi * 10.0, OMEGA2, zeta2=grid, **_nuisance(fs))


def power_law_calibration(alpha: float, fs: float = FS, lambda2: FloatArray | None = None) -> Calibration:
    """Section 5: the paper's nuisance set with a power-law damper, ``lambda2`` at ``ydot_ref = V0``.

    Reading of eq. (20)-(21): section 5 leaves open at which ``ydot_max`` the ``lambda2`` of its
    simulations is taken. gearmon takes the shock velocity ``V0 = 1 m/s``, the velocity of Figs. 2-3,
    so that each ``lambda2`` is one fixed damper ``a2 = 2 omega2 M lambda2 (1 m/s)^(1-alpha)``.

    Result (``scripts/reproduce_paper.py``): the quadratics refitted under this reading miss the
    published eq. (21) lines by up to 0.066 in lambda2 (alpha = 0.5) and 0.11 (alpha = 2; there the
    index barely moves, 0.457-0.508 for lambda2 = 0.25-0.5, a quadratic damper being weak at the
    small velocities of the ringing that the band keeps). The published alpha = 0.5 and 2 lines are
    (alpha + 1)/2 times the published alpha = 1 line within 3.1 % and 0.6 %: the paper evidently took
    lambda2 at the equivalence velocity itself, where ``zeta2e = 2 lambda2 / (alpha + 1)`` holds by
    construction. gearmon keeps the fixed-damper reading and does not tune to the published lines.
    """
    grid = np.round(np.arange(0.2, 0.5001, 0.05), 4) if lambda2 is None else lambda2
    return calibration.calibrate_power_law(
        MU, 2 * math.pi * 10.0, OMEGA2, alpha, lambda2=grid, reference_velocity=V0, **_nuisance(fs)
    )


def refit_eq19(table: Table1, dense: Calibration) -> FloatArray:
    """Eq. (19) refitted: cubic ``zeta2(Id~)`` over the rows of ``table`` on the rising branch.

    ``Id(zeta2)`` has a minimum near ``zeta2 = 0.11`` for the paper's case, so rows below the
    minimum of the dense calibration ``dense`` are left out: no monotone inverse exists there.

    Returns
    -------
    numpy.ndarray
        ``c0..c3``. [-]
    """
    lowest = dense.valid_grid_range[0]
    keep = table.zeta2 >= lowest
    return np.asarray(np.polynomial.polynomial.polyfit(table.averaged[keep], table.zeta2[keep], 3))


def refit_eq21_linear(table: Table1) -> FloatArray:
    """Eq. (21), alpha = 1: quadratic ``zeta2(Id~)`` over the rows with ``zeta2 >= 0.2``. ``c0..c2`` [-]"""
    keep = table.zeta2 >= EQ21_MIN_DAMPING - 1e-12
    return np.asarray(np.polynomial.polynomial.polyfit(table.averaged[keep], table.zeta2[keep], 2))


def refit_eq21_power_law(cal: Calibration) -> FloatArray:
    """Eq. (21), alpha != 1: quadratic ``lambda2(Id~)`` over the grid's rising branch. ``c0..c2`` [-]"""
    return cal.polynomial(degree=2)
