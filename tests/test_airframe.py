"""Airframe definitions: shipped files, their consistency with the JSBSim models, bad files."""

from __future__ import annotations

import math
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import jsbsim
import numpy as np
import pytest
from numpy.testing import assert_allclose

from gearmon.core.damping import equivalent_zeta2
from gearmon.core.errors import AirframeError
from gearmon.core.shock import GaussianPulse
from gearmon.core.strut import simulate
from gearmon.core.units import FT_TO_M, STANDARD_GRAVITY
from gearmon.sim.airframe import DEFAULT_AIRFRAME, list_airframes, load_airframe, shipped_root

ROOT = Path(__file__).resolve().parents[1]
INCH = FT_TO_M / 12.0


#: The airframes shipped: three models and the two templates without gear streams (issue 16).
SHIPPED = ["737", "pa28", "template_ga", "template_uav", "uav20"]


def test_shipped_airframes():
    assert list_airframes() == SHIPPED
    assert DEFAULT_AIRFRAME in list_airframes()


def _jsbsim_geometry(xml_path: Path) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Contact locations and the CG from a JSBSim file, in metres (structural frame: x aft, z up)."""
    text = xml_path.read_text()

    def location(block: str) -> np.ndarray:
        m = re.search(
            r'<location[^>]*unit="(\w+)"[^>]*>\s*<x>\s*([-\d.eE+]+)\s*</x>\s*<y>\s*([-\d.eE+]+)\s*</y>\s*<z>\s*([-\d.eE+]+)',
            block,
        )
        assert m, block[:200]
        scale = {"IN": INCH, "M": 1.0, "FT": FT_TO_M}[m.group(1).upper()]
        return np.array([float(m.group(i)) for i in (2, 3, 4)]) * scale

    mass = text[text.index("<mass_balance") : text.index("</mass_balance>")]
    cg = location(mass[mass.index('name="CG"') - 20 :])
    contacts = {}
    for block in re.findall(r"<contact[^>]*>.*?</contact>", text, re.S):
        name = re.search(r'name="([^"]+)"', block).group(1)
        contacts[name] = location(block)
    return contacts, cg


@pytest.mark.parametrize("name", SHIPPED)
def test_positions_match_the_jsbsim_model(name):
    """Each strut's position is its JSBSim contact about the model's CG, in body axes (to 1 mm)."""
    frame = load_airframe(name)
    root = Path(jsbsim.get_default_root_dir()) / "aircraft" if frame.jsbsim_root is None else frame.jsbsim_root
    contacts, cg = _jsbsim_geometry(root / frame.jsbsim_model / f"{frame.jsbsim_model}.xml")
    for strut in frame.struts:
        structural = contacts[strut.contact] - cg
        body = np.array([-structural[0], structural[1], -structural[2]])  # x aft -> forward, z up -> down
        assert_allclose(strut.position, body, atol=1e-3, err_msg=strut.name)


@pytest.mark.parametrize("name", SHIPPED)
def test_static_shares_balance_the_weight(name):
    """Force and moment balance about the CG: sum w = 1, sum w x = 0, sum w y = 0."""
    frame = load_airframe(name)
    w = frame.load_shares()
    x = {s.name: s.position[0] for s in frame.struts}
    y = {s.name: s.position[1] for s in frame.struts}
    assert_allclose(sum(w.values()), 1.0, rtol=1e-12)
    assert abs(sum(w[k] * x[k] for k in w)) < 1e-12
    assert abs(sum(w[k] * y[k] for k in w)) < 1e-12
    for strut in frame.struts:
        assert_allclose(frame.sprung_mass(strut), w[strut.name] * frame.mass - strut.unsprung_mass, rtol=1e-12)


def test_quarter_car_scales_the_damper_with_health():
    frame = load_airframe("737")
    strut = frame.strut("left_main")
    car = frame.quarter_car(strut, health=0.6)
    assert_allclose(car.a2, 0.6 * strut.damper_a2, rtol=1e-12)
    # the file's comments: mains f_c = 1.0 Hz at rest (gas spring); nose f_c = 2.1 Hz, zeta2 = 0.70 (linear)
    assert_allclose(float(car.fc), 1.0, atol=0.005)
    nose = frame.quarter_car(frame.strut("nose"))
    assert_allclose([float(nose.fc), float(nose.zeta2)], [2.1, 0.70], atol=0.005)
    assert_allclose(float(car.zeta1), strut.tire_damping_ratio, rtol=1e-12)


def test_737_main_gas_spring_matches_its_derivation():
    """The file's comments: F_s = M g, Currey's 1500 psi at rest, L_s = 0.3228 m, 0.225 m static
    compression, travel to the 3:1 compressed:static ratio, tangent k2 = n F_s / L_s (f_c = 1.0 Hz)."""
    frame = load_airframe("737")
    strut = frame.strut("left_main")
    gas = frame.gas_spring(strut)
    M = frame.sprung_mass(strut)
    assert_allclose(gas.static_force, M * STANDARD_GRAVITY, rtol=1e-12)
    assert_allclose(gas.static_pressure, 1500 * 6894.757, rtol=0.002)
    assert_allclose([gas.gas_length, gas.static_compression], [0.3228, 0.225], atol=5e-4)
    assert_allclose(gas.pressure(strut.travel) / gas.static_pressure, 3.0**1.3, rtol=0.01)  # 3:1 isothermal
    car = frame.quarter_car(strut)
    assert_allclose(car.k2, 1.3 * gas.static_force / gas.gas_length, rtol=1e-12)
    assert_allclose([car.gas_length, car.gas_exponent, car.alpha], [gas.gas_length, 1.3, 2.0], rtol=1e-12)
    assert frame.gas_spring(frame.strut("nose")) is None


def test_heavier_gas_strut_sits_lower_and_stiffer():
    """A larger load compresses the gas further at rest: less travel (the full-stroke point is fixed), a
    shorter column and k2 = n F_s / L_s up; the linear nose keeps its travel."""
    frame = load_airframe("737")
    strut = frame.strut("left_main")
    light, heavy = frame.gas_spring(strut, 45000.0), frame.gas_spring(strut, 60000.0)
    assert_allclose(
        frame.travel(strut, 45000.0) + light.static_compression,
        frame.travel(strut, 60000.0) + heavy.static_compression,
        rtol=1e-12,
    )
    assert frame.travel(strut, 60000.0) < strut.travel < frame.travel(strut, 45000.0)
    assert float(frame.quarter_car(strut, mass=60000.0).k2) > float(frame.quarter_car(strut, mass=45000.0).k2)
    assert frame.travel(frame.strut("nose"), 60000.0) == frame.strut("nose").travel


def test_quarter_car_scales_the_spring_with_stiffness():
    """stiffness = 0.5: half the spring force at every stroke, the gas column and damper kept."""
    frame = load_airframe("737")
    for name in ("left_main", "nose"):
        strut = frame.strut(name)
        nominal, weak = frame.quarter_car(strut), frame.quarter_car(strut, stiffness=0.5, health=0.8)
        y = np.linspace(-0.9 * strut.travel, 0.1, 21)
        assert_allclose(weak.spring_force(y), 0.5 * nominal.spring_force(y), rtol=1e-12, atol=1e-9)
        assert weak.gas_length == nominal.gas_length
        assert_allclose(weak.a2, 0.8 * strut.damper_a2, rtol=1e-12)


def test_737_landings_stay_within_the_travel():
    """Health 1, 1-3 m/s contacts at the calibration's shock widths (one batch): the stroke stays within
    the travel, and the eq. (8) equivalent damping ratio at the peak stroke velocity is healthy
    (0.35-0.9, above the paper's index minimum near 0.23 for this strut), as the file's comments say."""
    frame = load_airframe("737")
    strut = frame.strut("left_main")
    car = frame.quarter_car(strut)
    v0 = np.array([1.0, 2.0, 3.0])[:, None]
    sigma = np.array(frame.calibration_sigma)[None, :]
    fs = 1000.0
    r = simulate(car, GaussianPulse(v0, sigma, 0.05 + 3 * sigma).sample(fs, 3.0), fs)
    stroke = r.stroke.max(axis=-1)
    assert np.all(stroke < strut.travel) and stroke.max() > 0.7 * strut.travel
    zeta = equivalent_zeta2(car.a2, car.alpha, np.abs(r.stroke_rate).max(axis=-1), float(car.omega2), float(car.M))
    assert np.all((zeta > 0.35) & (zeta < 0.9))
    assert np.all(np.diff(zeta, axis=0) > 0)  # an orifice: more damping at a faster landing


def _write(tmp_path: Path, text: str) -> Path:
    folder = tmp_path / "myplane"
    folder.mkdir(exist_ok=True)
    (folder / "gearmon.toml").write_text(text)
    return folder


def _shipped_text(name: str = "737") -> str:
    return (shipped_root() / name / "gearmon.toml").read_text()


def test_a_user_folder_loads(tmp_path):
    folder = _write(tmp_path, _shipped_text())
    frame = load_airframe(folder)
    assert frame.name == "myplane" and frame.jsbsim_model == "737"
    assert load_airframe(folder / "gearmon.toml").path == frame.path


def test_missing_value_names_file_key_and_range(tmp_path):
    text = re.sub(r"^mass = .*$", "", _shipped_text(), count=1, flags=re.M)
    folder = _write(tmp_path, text)
    with pytest.raises(AirframeError) as exc:
        load_airframe(folder)
    message = str(exc.value)
    assert str(folder / "gearmon.toml") in message and "'mass'" in message and "1 to 1e+06" in message


def test_out_of_range_value_names_file_key_and_range(tmp_path):
    text = _shipped_text().replace("strut_stiffness = 1.41e5", "strut_stiffness = -1.41e5", 1)
    folder = _write(tmp_path, text)
    with pytest.raises(AirframeError, match=r"struts #1\] strut_stiffness = -141000.0 is out of range \(allowed 1 to 1e\+09\)"):
        load_airframe(folder)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("gas_exponent = 1.3 ", "gas_exponent = 0.9 "), r"struts #2\] gas_exponent = 0.9 is out of range \(allowed 1 to 1.67\)"),
        (("gas_area = 0.0236 ", "gas_area = 236.0 "), r"struts #2\] gas_area = 236.0 is out of range"),
        (("gas_volume = 0.01293 ", ""), r"struts #2\] a gas spring needs all of .*; missing gas_volume"),
        (
            ("gas_exponent = 1.3 ", "strut_stiffness = 9.82e5\ngas_exponent = 1.3 "),
            r"struts #2\] give strut_stiffness .* not both",
        ),
        (("strut_stiffness = 1.41e5 ", ""), r"struts #1\] is missing 'strut_stiffness' .* or the gas spring keys"),
        # a precharge of 11 MPa x 0.0236 m^2 = 260 kN holds the 244 kN static load
        (
            ("gas_precharge = 6.09e6 ", "gas_precharge = 1.1e7 "),
            r"strut left_main gas_precharge at 52000 kg: .*rest fully extended",
        ),
        (("travel = 0.215 ", "travel = 0.33 "), r"struts #2\] travel = 0.33 reaches the gas column at rest \(0.3228 m"),
    ],
)
def test_bad_gas_spring(tmp_path, change, message):
    old, new = change
    text = _shipped_text()
    assert old in text
    with pytest.raises(AirframeError, match=message) as exc:
        load_airframe(_write(tmp_path, text.replace(old, new, 1)))
    assert str(tmp_path / "myplane" / "gearmon.toml") in str(exc.value)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (('imu = "HIGHRES_IMU"', 'imu = "FAST_IMU"'), "expected one of SCALED_IMU, HIGHRES_IMU"),
        (("[thresholds]", "[thresholdz]"), "missing table \\[thresholds\\]"),
        (('main_contacts = ["Left Main Gear", "Right Main Gear"]', 'main_contacts = ["Tail"]'), "must be contacts of the struts"),
        (("position = [12.217, 0.0, 1.118]", "position = [12.217, 0.0]"), "expected 3 numbers"),
        (("sink_rate = 3.048", 'sink_rate = "fast"'), "sink_rate = 'fast' is out of range"),
    ],
)
def test_bad_values(tmp_path, change, message):
    old, new = change
    text = _shipped_text()
    assert old in text
    with pytest.raises(AirframeError, match=message):
        load_airframe(_write(tmp_path, text.replace(old, new, 1)))


def test_not_toml_and_unknown_name(tmp_path):
    with pytest.raises(AirframeError, match="not valid TOML"):
        load_airframe(_write(tmp_path, "this is [not toml"))
    with pytest.raises(AirframeError, match=r"unknown aircraft 'a380'.*737, pa28, template_ga, template_uav, uav20"):
        load_airframe("a380")


def test_definitions_ship_in_the_wheel(tmp_path):
    """Installed from a wheel, gearmon still finds its airframes: they are package data."""
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(tmp_path), str(ROOT)],
        check=True,
        capture_output=True,
        timeout=300,
    )
    (wheel,) = tmp_path.glob("gearmon-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for name in SHIPPED:
        assert f"gearmon/aircraft_data/{name}/gearmon.toml" in names
    assert "gearmon/aircraft_data/uav20/uav20.xml" in names
    assert any(n.startswith("gearmon/aircraft_data/uav20/Engines/") for n in names)
    assert math.isfinite(load_airframe("uav20").mass)


# ----------------------------------------------------------------------------------------------
# airframes without gear streams (issue 16): the templates, and a leg's gear_stream / gear_rate pair


@pytest.mark.parametrize(("name", "model"), [("template_uav", "uav20"), ("template_ga", "pa28")])
def test_templates_declare_no_gear_stream(name, model):
    """The templates are the model airframe's geometry and JSBSim model (so `gearmon simulate` runs
    them), with no gear accelerometer on any leg (identified from the CG IMU alone)."""
    frame, base = load_airframe(name), load_airframe(model)
    assert frame.jsbsim_model == base.jsbsim_model and frame.mass == base.mass
    assert [s.name for s in frame.struts] == [s.name for s in base.struts]
    for strut, ref in zip(frame.struts, base.struts, strict=True):
        assert strut.gear_stream is None and strut.gear_rate is None and strut.fuselage_stream is None
        assert strut.position == ref.position and strut.contact == ref.contact


def test_template_uav_legs_match_their_comments():
    """The file's comments: sprung legs, linear springs at f_c 3.0 Hz (mains) and 3.5 Hz (nose),
    linear dampers at zeta2 = a2 / (2 sqrt(k2 M)) = 0.3 (to the printed 3 digits of a2)."""
    frame = load_airframe("template_uav")
    for strut, fc in (("left_main", 3.0), ("right_main", 3.0), ("nose", 3.5)):
        car = frame.quarter_car(frame.strut(strut))
        assert car.alpha == 1.0 and not frame.strut(strut).has_gas_spring
        assert_allclose(float(car.fc), fc, atol=0.005)  # k2 printed to 4 digits
        assert_allclose(float(car.zeta2), 0.3, atol=0.002)  # a2 printed to 3 digits


def test_gear_stream_and_rate_go_together(tmp_path):
    """A leg gives both (a gear accelerometer and its rate) or neither; a fuselage stream needs a gear stream."""
    text = _shipped_text()
    folder = _write(tmp_path, text.replace("gear_rate = 200.0", "", 1))
    with pytest.raises(AirframeError, match=r"struts #1\] gear_stream and gear_rate go together"):
        load_airframe(folder)
    folder = _write(tmp_path, text.replace('gear_stream = "SCALED_IMU2.zacc"', "", 1))
    with pytest.raises(AirframeError, match=r"struts #1\] gear_stream and gear_rate go together"):
        load_airframe(folder)
    both = text.replace('gear_stream = "SCALED_IMU2.zacc"', "", 1).replace("gear_rate = 200.0", "", 1)
    frame = load_airframe(_write(tmp_path, both))
    assert frame.strut("nose").gear_stream is None and frame.strut("left_main").gear_stream == "SCALED_IMU3.zacc"
    fuselage = both.replace(
        "travel = 0.40 ", 'fuselage_stream = "NAMED_VALUE_FLOAT:FUS_N"\nfuselage_rate = 200.0\ntravel = 0.40 ', 1
    )
    with pytest.raises(AirframeError, match=r"struts #1\] fuselage_stream needs a gear_stream"):
        load_airframe(_write(tmp_path, fuselage))
