"""The rigid airframe's strut forces (gearmon.core.rigid_body) and its mass properties (gearmon.sim.mass_properties).

Truths: a rigid body integrated forward from known forces (Euler's equations by RK4, independent of
the inverse); the coupled world's legs' own strut forces, with JSBSim's aerodynamic and propulsion
forces and moments (the one input the IMU cannot give) taken from JSBSim; JSBSim's own inertia of
the model loaded to the landing mass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gearmon.core import dsp
from gearmon.core import identify as ID
from gearmon.core.errors import AirframeError
from gearmon.core.rigid_body import body_loads, force_rows, inertia_tensor, strut_forces
from gearmon.core.units import FT_TO_M, LBF_TO_N
from gearmon.sim.airframe import Airframe, load_airframe
from gearmon.sim.coupled import LEG_COLUMNS, CoupledRaw, run_coupled
from gearmon.sim.coupled_landing import CoupledColumns, _touchdown_run, coupled_columns, legs_of, specific_force
from gearmon.sim.landing import simulate_landing
from gearmon.sim.mass_properties import XML_INERTIA_UNCERTAINTY, mass_properties


def _rk4_body(force, positions, attitude, mass, inertia, t):  # type: ignore[no-untyped-def]
    """Euler's equations stepped forward by RK4 from rest under the forces ``force(t)`` (n,) [N] at
    the attitude ``attitude(t)`` (pitch, roll) [rad]; the specific force by Newton at the samples."""
    Iinv = np.linalg.inv(inertia)
    r = np.asarray(positions)

    def up(tk: float) -> np.ndarray:
        th, ph = attitude(tk)
        return np.array([math.sin(th), -math.sin(ph) * math.cos(th), -math.cos(ph) * math.cos(th)])

    def f(tk: float, wk: np.ndarray) -> np.ndarray:
        u, F = up(tk), force(tk)
        moment = sum(F[s] * np.cross(r[s], u) for s in range(r.shape[0]))
        return Iinv @ (moment - np.cross(wk, inertia @ wk))

    w = np.zeros((3, t.size))
    dt = t[1] - t[0]
    for k in range(t.size - 1):
        tk, wk = t[k], w[:, k]
        a = f(tk, wk)
        b = f(tk + dt / 2, wk + dt / 2 * a)
        c = f(tk + dt / 2, wk + dt / 2 * b)
        d = f(tk + dt, wk + dt * c)
        w[:, k + 1] = wk + dt / 6 * (a + 2 * b + 2 * c + d)
    fz = np.array([np.sum(force(tk) * up(tk)[2]) / mass for tk in t])
    return fz, w


def test_forces_of_a_rigid_body_integrated_forward() -> None:
    """Three struts' known forces drive a rigid body (RK4 on Euler's equations, gyroscopic terms and a
    product of inertia included); the inverse from its specific force and rates gives them back."""
    rng = np.random.default_rng(7)
    dt, n = 1e-3, 3000
    t = np.arange(n) * dt
    freq, phase = rng.uniform(0.5, 3.0, 3), rng.uniform(0.0, 6.0, 3)

    def force(tk: float) -> np.ndarray:  # smooth forces, like landing impacts [N]
        return np.asarray(2e4 + 1e4 * np.sin(2 * np.pi * freq * tk + phase))

    def attitude(tk: float) -> tuple[float, float]:
        return 0.08 + 0.02 * math.sin(tk), 0.03 * math.cos(2 * tk)

    positions = [(12.0, 0.0, 1.1), (-1.0, -2.5, 1.2), (-1.0, 2.5, 1.2)]
    tensor = inertia_tensor(8e5, 2.1e6, 2.7e6, 3e4)
    fz, w = _rk4_body(force, positions, attitude, 52000.0, tensor, t)
    pitch, roll = np.array([attitude(tk) for tk in t]).T
    got = strut_forces(body_loads(fz, w, t, 52000.0, tensor), force_rows(positions, pitch, roll))
    F = np.array([force(tk) for tk in t]).T
    inner = slice(5, n - 5)  # np.gradient's one-sided ends
    # the rates' central difference is second order: (2 pi 3 Hz)^2 dt^2 / 6 = 6e-5 of the moment at 1 kHz
    err = np.max(np.abs(got[:, inner] - F[:, inner])) / np.max(np.abs(F))
    assert err < 2e-4, err


def test_three_strut_solution_is_lapacks() -> None:
    """Three struts' forces by the closed form equal numpy's batched LU solve (``np.linalg.solve``)
    within rounding on tilted, well-conditioned rows; rows of struts in line give non-finite forces,
    which :func:`gearmon.pipeline.rigid.rigid_segment` refuses."""
    rng = np.random.default_rng(3)
    n = 500
    positions = [(12.0, 0.0, 1.1), (-1.0, -2.5, 1.2), (-1.0, 2.5, 1.2)]
    rows = force_rows(positions, rng.uniform(-0.2, 0.2, n), rng.uniform(-0.2, 0.2, n))
    loads = rng.normal(size=(n, 3)) * np.array([5e5, 2e6, 1e6])  # [N], [N m], [N m]
    expected = np.linalg.solve(rows, loads[..., None])[..., 0].T
    np.testing.assert_allclose(strut_forces(loads, rows), expected, rtol=1e-12, atol=1e-9 * np.max(np.abs(expected)))
    in_line = force_rows([(2.0, 0.0, 1.0), (0.0, 0.0, 1.0), (-2.0, 0.0, 1.0)], np.zeros(4), np.zeros(4))
    assert not np.any(np.isfinite(strut_forces(loads[:4], in_line)))


@dataclass(frozen=True)
class Landing:
    frame: Airframe
    raw: CoupledRaw
    cols: CoupledColumns


@pytest.fixture(scope="module", params=["pa28", "737"])
def landing(request: pytest.FixtureRequest) -> Landing:
    frame = load_airframe(request.param)
    raw = run_coupled(
        frame.jsbsim_model, legs=legs_of(frame, frame.mass, {"left_main": 0.3}, {}),
        strut_contacts=[s.contact for s in frame.struts], main_contacts=frame.main_contacts, sink_rate=2.0,
        mass=frame.mass, speed=frame.approach_speed, aircraft_path=frame.jsbsim_root, duration=4.0, rate=1000.0,
    )  # fmt: skip
    return Landing(frame, raw, coupled_columns(raw))


def _recovered(lg: Landing, *, aero: bool) -> np.ndarray:
    """The struts' forces from the world's CG IMU and gyros, the estimator's inertias and the world's
    strut positions; ``aero``: JSBSim's aerodynamic and propulsion loads subtracted first."""
    raw, cols, frame = lg.raw, lg.cols, lg.frame
    run = _touchdown_run(raw, cols, frame, raw.mass)
    t = np.arange(cols.legs.shape[2]) / raw.fs
    f = specific_force(cols, raw, (0.0, 0.0, 0.0))
    w = np.stack([cols.props[f"velocities/{a}i-rad_sec"] for a in "pqr"])
    mp = mass_properties(frame, raw.mass)
    assert mp is not None
    loads = body_loads(f[2], w, t, raw.mass, mp.tensor())
    if aero:
        p = cols.props
        fz = (p["forces/fbz-aero-lbs"] + p["forces/fbz-prop-lbs"]) * LBF_TO_N
        m_y = (p["moments/m-aero-lbsft"] + p["moments/m-prop-lbsft"]) * LBF_TO_N * FT_TO_M
        m_x = (p["moments/l-aero-lbsft"] + p["moments/l-prop-lbsft"]) * LBF_TO_N * FT_TO_M
        loads = loads - np.stack([-fz, m_y, m_x], axis=1)
    return strut_forces(loads, force_rows(raw.positions, run.pitch, run.roll))


def _band_error(lg: Landing, got: np.ndarray) -> list[float]:
    """Per main strut: the band-limited (0.3-3 f_c) rms error over its band-limited force, from its contact."""
    out = []
    for j, s in enumerate(lg.frame.struts):
        if s.name == "nose":
            continue  # the nose touches later, by the derotation, than this record reaches
        true = lg.cols.legs[j, LEG_COLUMNS.index("strut_force")]
        k0 = int(np.flatnonzero(lg.cols.legs[j, LEG_COLUMNS.index("tire_force")] > 0)[0])
        fc = float(lg.frame.quarter_car(s).fc)
        sos = dsp.butter_sos(2, (0.3 * fc, 3.0 * fc), "bandpass", lg.raw.fs)
        e, ref = (dsp.sosfiltfilt(sos, x)[k0:] for x in (got[j] - true, true))
        out.append(float(np.std(e) / np.std(ref)))
    return out


def test_coupled_world_forces_with_aero_known(landing: Landing) -> None:
    """The kinematics and the mass matrix are right: with the aerodynamic loads known, the mains' forces
    recovered from the IMU are within 4 % (band-limited rms) of the legs' own. Measured: 0.5 % (737),
    1.8-2.5 % (pa28); the rest is the estimator's inertia (0.4-5 % off JSBSim's loaded one) and the
    rolling resistance's moment. 4 %: a force 4 % off moves a damper's reading by about as much, under
    the 0.05 a health reading needs."""
    errors = _band_error(landing, _recovered(landing, aero=True))
    assert max(errors) < 0.04, errors


def test_coupled_world_aero_is_in_band(landing: Landing) -> None:
    """The reason a joint fit needs aerodynamic nuisance terms: without them, JSBSim's lift and pitching
    moment reach the mains' recovered forces within their band by more than 5 % (measured 12-45 %)."""
    errors = _band_error(landing, _recovered(landing, aero=False))
    assert min(errors) > 0.05, errors


def test_inertias_from_the_model_cover_jsbsims_loaded_airframe(landing: Landing) -> None:
    """The XML's empty inertia with the load at the CG against JSBSim's own inertia of the model loaded
    to the landing mass: within one stated standard deviation (measured: pa28 0.4 %, 737 5 %)."""
    mp = mass_properties(landing.frame, landing.raw.mass)
    assert mp is not None and mp.inertia_uncertainty == XML_INERTIA_UNCERTAINTY
    truth = landing.raw.inertia
    for got, want in ((mp.ixx, truth[0, 0]), (mp.iyy, truth[1, 1])):
        assert abs(got / want - 1.0) < mp.inertia_uncertainty, (got, want)


def test_mass_properties_section(tmp_path: Path) -> None:
    """A file's [mass_properties] is read as given, and a bad value says which file, key and range."""
    uav = load_airframe("uav20").path
    source = uav.read_text(encoding="utf-8").replace('jsbsim_root = ".."', f'jsbsim_root = "{uav.parent.parent}"')
    good = tmp_path / "good.toml"
    section = "\n[mass_properties]\nixx = 2.5\niyy = 2.6\nixz = 0.1\ninertia_uncertainty = 0.08\n"
    good.write_text(source + section, encoding="utf-8")
    mp = mass_properties(load_airframe(good))
    assert mp is not None
    assert (mp.ixx, mp.iyy, mp.izz, mp.ixz, mp.inertia_uncertainty) == (2.5, 2.6, 5.1, 0.1, 0.08)
    assert "airframe file" in mp.source
    bad = tmp_path / "bad.toml"
    bad.write_text(source + "\n[mass_properties]\nixx = -1.0\niyy = 2.6\n", encoding="utf-8")
    with pytest.raises(AirframeError, match=r"bad\.toml: \[mass_properties\] ixx = -1.0: expected a number in"):
        mass_properties(load_airframe(bad))


def test_identify_with_its_own_target_and_nuisance() -> None:
    """The joint path's plumbing: the fuselage record given as the target reads the same coefficients,
    and a nuisance column added to the target is taken by it. Least squares takes it exactly on a given
    window; the fit window follows the target's band power, which the column moves, and a noise-free
    fit holds on any window up to its model error (fit quality 0.999998 here): 1e-4 of the coefficients."""
    frame = load_airframe("pa28")
    ld = simulate_landing(frame, sink_rate=2.0, noise=0.0, seed=1)
    s = ld.struts[1]
    car = frame.quarter_car(s.definition)
    fc, rest = float(car.fc), round(0.1 * s.fs)
    base = ID.identify(s.gear, s.fuselage, s.fs, fc, alpha=car.alpha, rest_samples=rest)
    same = ID.identify_target(s.gear, s.fuselage, s.fuselage, s.fs, fc, alpha=car.alpha, rest_samples=rest)
    assert same.damping_per_mass == pytest.approx(base.damping_per_mass, rel=1e-9)
    assert same.omega2_squared == pytest.approx(base.omega2_squared, rel=1e-9)
    t = np.arange(s.gear.size) / s.fs
    z = np.sin(2 * np.pi * 1.3 * fc * t) * np.exp(-t)  # in the band, not in the strut's equation
    kw: dict[str, Any] = {"alpha": car.alpha, "rest_samples": rest, "nuisance": z}
    plain = ID.identify_target(s.gear, s.fuselage, s.fuselage, s.fs, fc, **kw)
    took = ID.identify_target(s.gear, s.fuselage, s.fuselage + 3.0 * z, s.fs, fc, **kw)
    assert took.samples != plain.samples  # the window the column moved (636 and 545 samples)
    assert took.damping_per_mass == pytest.approx(plain.damping_per_mass, rel=1e-4)
    assert took.omega2_squared == pytest.approx(plain.omega2_squared, rel=1e-4)
