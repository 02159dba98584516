"""The paper reproduced: Table 1, eq. (19) and eq. (21) (alpha = 1) against the published values."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gearmon.core import dsp, paper
from gearmon.core.strut import QuarterCar, simulate

ROOT = Path(__file__).resolve().parents[1]
P = np.polynomial.polynomial

#: Table 1 is printed to 3 decimals; the issue asks for every cell within 0.005.
TABLE1_TOLERANCE = 0.005


@pytest.fixture(scope="module")
def computed():
    return paper.table1()


@pytest.fixture(scope="module")
def published_table1():
    """Table 1 of the paper (gearmon/reference/table1.csv)."""
    return paper.published_table1()


def test_packaged_reference_is_the_shared_transcription(shared_dir):
    for name in ("table1.csv", "regressions.csv"):
        packaged = (ROOT / "gearmon" / "reference" / name).read_bytes()
        assert packaged == (shared_dir / "reference" / name).read_bytes(), name


def test_table1_all_99_cells(computed, published_table1):
    zeta2, columns, index = published_table1
    assert index.shape == (9, 11)
    assert computed.columns == columns
    assert_allclose(computed.zeta2, zeta2, rtol=0)
    assert_allclose(computed.index, index, atol=TABLE1_TOLERANCE)


def test_table1_equals_the_whole_record_fft_path(computed):
    """paper.table1 sums the pulses' spectra directly at the band's bins (issue 28); the library's
    general path (``calibration.linear_damping_index``: whole-record rfft) gives every cell within
    1e-12 (rounding: the index is a ratio of sums of about ten products)."""
    from gearmon.core import calibration

    z1 = np.repeat(paper.ZETA1, 3)
    f1 = np.tile(paper.F1, 3)
    car = QuarterCar.from_ratios(
        mu=paper.MU, omega1=2 * math.pi * f1[None, :, None], omega2=paper.OMEGA2, zeta1=z1[None, :, None],
        zeta2=np.asarray(paper.ZETA2)[None, None, :],
    )  # fmt: skip
    pulses = np.stack([p.sample(paper.FS, paper.DURATION) for p in paper.shocks()])[:, None, None, :]
    idx = calibration.linear_damping_index(car, pulses, paper.FS)  # (2, 9, 9): sigma, tire case, zeta2
    whole = np.concatenate([idx[0].T, idx.mean(axis=1).T], axis=1)
    assert np.max(np.abs(computed.index - whole)) < 1e-12


def test_table1_in_the_time_domain(computed):
    """All 162 cases simulated with RK4 and brick-wall filtered agree with the exact path within 1e-3."""
    z1 = np.repeat(paper.ZETA1, 3)
    f1 = np.tile(paper.F1, 3)
    car = QuarterCar.from_ratios(
        mu=paper.MU,
        omega1=2 * math.pi * f1[None, :, None],
        omega2=paper.OMEGA2,
        zeta1=z1[None, :, None],
        zeta2=np.asarray(paper.ZETA2),
    )
    pulses = np.stack([p.sample(paper.FS, paper.DURATION) for p in paper.shocks()])[:, None, None, :]
    r = simulate(car, pulses, paper.FS)
    fc = paper.OMEGA2 / (2 * math.pi)
    idx = dsp.damping_index(r.x1dd, r.x2dd, paper.FS, fc)  # (2, 9, 9): sigma, tire case, zeta2
    table = np.concatenate([idx[0].T, idx.mean(axis=1).T], axis=1)
    assert_allclose(table, computed.index, atol=1e-3)
    # the paper's other reading, a 2nd-order Butterworth octave band, misses Table 1 by several 1e-2
    butter = dsp.damping_index(r.x1dd, r.x2dd, paper.FS, fc, filter="butterworth")
    miss = np.abs(np.concatenate([butter[0].T, butter.mean(axis=1).T], axis=1) - computed.index).max()
    assert miss > 0.02


def test_eq19_refit(computed):
    """The cubic refitted on the computed table gives zeta2 within 0.01 of eq. (19) over Id in [0.41, 0.70]."""
    coef = paper.refit_eq19(computed, paper.linear_calibration())
    x = np.linspace(0.41, 0.70, 291)
    published = paper.published_regressions()["eq19"]
    assert np.abs(P.polyval(x, coef) - P.polyval(x, published)).max() < 0.01


def test_eq19_rising_branch_starts_near_zeta2_0_11():
    """Id(zeta2) has its minimum between the first two rows of Table 1; the refit leaves row 0.1 out."""
    dense = paper.linear_calibration()
    assert 0.1 < dense.valid_grid_range[0] < 0.15


def test_eq21_alpha1_refit(computed):
    """Quadratic over zeta2 >= 0.2 within 0.01 of eq. (21), alpha = 1, over its Id range."""
    coef = paper.refit_eq21_linear(computed)
    rows = computed.zeta2 >= 0.2 - 1e-12
    x = np.linspace(computed.averaged[rows].min(), computed.averaged[rows].max(), 200)
    published = paper.published_regressions()["eq21_alpha1"]
    assert np.abs(P.polyval(x, coef) - P.polyval(x, published)).max() < 0.01


def test_published_eq21_power_law_lines_are_the_linear_line_rescaled():
    """The published alpha = 0.5 and 2 lines equal (alpha + 1)/2 times the alpha = 1 line within 3 % and 1 %:
    the paper's lambda2 is taken at the equivalence velocity, where zeta2e = 2 lambda2 / (alpha + 1)."""
    reg = paper.published_regressions()
    x = np.linspace(0.453, 0.706, 50)
    linear = P.polyval(x, reg["eq21_alpha1"])
    for alpha, tol in ((0.5, 0.03), (2.0, 0.01)):
        assert_allclose(P.polyval(x, reg[f"eq21_alpha{alpha:g}"]), (alpha + 1) / 2 * linear, rtol=tol)


def test_reproduce_script_json(published_table1):
    """`scripts/reproduce_paper.py --json` prints one JSON object whose table1 matches the paper."""
    out = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "reproduce_paper.py"), "--json"],
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    )
    doc = json.loads(out.stdout)
    zeta2, columns, index = published_table1
    assert doc["table1"]["columns"] == columns
    assert_allclose(doc["table1"]["zeta2"], zeta2, rtol=0)
    assert_allclose(np.array(doc["table1"]["Id"]), index, atol=TABLE1_TOLERANCE)
