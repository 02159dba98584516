"""The column map (``gearmon.telemetry.columns``): other tools' CSV exports read into gearmon's streams.

The expected values are the tables' own numbers times the unit definitions (1 g = 9.80665 m/s^2,
1 ft = 0.3048 m, 1 deg = pi/180 rad), written here from those definitions rather than read back
from ``gearmon.core.units``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from gearmon.cli import main
from gearmon.core.errors import TelemetryError
from gearmon.telemetry.columns import parse_columns, read_columns
from gearmon.telemetry.records import LANDED_STATE_IN_AIR, LANDED_STATE_ON_GROUND

G0 = 9.80665  # [m/s^2] standard gravity, by definition (CGPM 1901)
FT = 0.3048  # [m] the international foot, by definition (1959)

#: An export in the units of a flight-data tool: ms, g up positive, deg/s, ft, ft/min. The IMU at
#: every row; the height, the vertical speed and the states at every other (blank in between).
TABLE = """# exported by some FDM tool
TIME,NZ,Q,P,ALT,VS,ARM,WOW,UNIX
0,1.0,0.5,-1.0,100.0,-600.0,1,0,1700000000.0
50,1.1,1.0,0.0,,,,,
100,0.9,-2.0,2.0,99.0,-540.0,1,1,1700000000.1
150,1.0,0.0,0.0,,,,,
200,1.0,0.0,0.0,98.5,0,0,,1700000000.2
"""
MAP = "time=TIME:ms,nz=NZ:g,q=Q:deg/s,p=P:deg/s,height=ALT:ft,climb=VS:ft/min,armed=ARM,ground=WOW,utc=UNIX:s"


def _table(tmp_path: Path, text: str = TABLE, name: str = "export.csv") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_columns_convert_to_si_once(tmp_path):
    log = read_columns(_table(tmp_path), parse_columns(MAP))
    assert log.format == "csv" and log.segments == 1 and log.warnings == []
    assert log.duration == pytest.approx(0.2, abs=1e-12)
    imu = log.streams["IMU"]
    assert_allclose(imu.t, [0.0, 0.05, 0.1, 0.15, 0.2], rtol=0, atol=1e-15)
    # body z down: an up-positive 1.1 g is -1.1 g0 on the accelerometer's z
    assert_allclose(imu.fields["zacc"], -G0 * np.array([1.0, 1.1, 0.9, 1.0, 1.0]), rtol=1e-15)
    assert_allclose(imu.fields["ygyro"], np.radians([0.5, 1.0, -2.0, 0.0, 0.0]), rtol=1e-15)
    assert_allclose(imu.fields["xgyro"], np.radians([-1.0, 0.0, 2.0, 0.0, 0.0]), rtol=1e-15)
    # the height and vertical speed keep their own rows (blank cells are no sample)
    pos, hud = log.streams["GLOBAL_POSITION_INT"], log.streams["VFR_HUD"]
    assert_allclose(pos.t, [0.0, 0.1, 0.2], atol=1e-15)
    assert_allclose(pos.fields["relative_alt"], FT * np.array([100.0, 99.0, 98.5]), rtol=1e-15)
    assert_allclose(hud.fields["climb"], FT / 60.0 * np.array([-600.0, -540.0, 0.0]), rtol=1e-15)
    assert_allclose(log.streams["UTC"].fields["unix"], [1700000000.0, 1700000000.1, 1700000000.2], rtol=1e-15)
    # the states are held from their last sample in every row; 1 on the ground is MAV_LANDED_STATE 1
    state = log.streams["STATE"]
    assert_array_equal(state.fields["armed"], [1, 1, 1, 1, 0])
    ground, air = LANDED_STATE_ON_GROUND, LANDED_STATE_IN_AIR
    assert_array_equal(state.fields["landed_state"], [air, air, ground, ground, ground])


def test_body_z_down_and_a_flipped_sign_give_the_same_streams(tmp_path):
    """nz=NZ:g (up positive), az on a body-z-down column in m/s^2 and az=NZ:-g all read alike."""
    base = read_columns(_table(tmp_path), parse_columns(MAP)).streams["IMU"].fields["zacc"]
    lines = TABLE.splitlines()
    body = [lines[1].replace("NZ", "AZ")] + [
        ",".join([r.split(",")[0], repr(-G0 * float(r.split(",")[1])), *r.split(",")[2:]]) for r in lines[2:]
    ]
    down = _table(tmp_path, "\n".join([lines[0], *body]) + "\n", "down.csv")
    got = read_columns(down, parse_columns(MAP.replace("nz=NZ:g", "az=AZ:m/s2"))).streams["IMU"].fields["zacc"]
    assert_allclose(got, base, rtol=1e-15)
    flipped = read_columns(_table(tmp_path), parse_columns(MAP.replace("nz=NZ:g", "az=NZ:-g"))).streams["IMU"].fields["zacc"]
    assert_array_equal(flipped, base)


def test_a_toml_map_file_reads_like_the_option(tmp_path):
    semicolons = _table(tmp_path, TABLE.replace(",", ";"), "semi.csv")
    entries = "\n".join(f'{k} = "{v}"' for k, v in (e.split("=", 1) for e in MAP.split(",")))
    (tmp_path / "map.toml").write_text(f'delimiter = ";"\n\n[columns]\n{entries}\n')
    via_file = read_columns(semicolons, parse_columns(str(tmp_path / "map.toml")))
    inline = read_columns(_table(tmp_path), parse_columns(MAP))
    assert set(via_file.streams) == set(inline.streams)
    for name, stream in inline.streams.items():
        assert_array_equal(via_file.streams[name].t, stream.t)
        for key, values in stream.fields.items():
            assert_array_equal(via_file.streams[name].fields[key], values)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("time=TIME:ms,nz=NZ:g,q=Q:deg/s,p=P:deg/s,alt=ALT:ft", r"unknown quantity 'alt'; expected one of time, az, nz"),
        ("time=TIME,nz=NZ:g,q=Q:deg/s,p=P:deg/s,height=ALT:ft", r"time=TIME has no unit; expected one of s, ms, us"),
        ("time=TIME:ms,nz=NZ:gee,q=Q:deg/s,p=P:deg/s,height=ALT:ft", r"nz=NZ:gee has unit 'gee'; expected one of m/s2"),
        ("time=TIME:ms,nz=NZ:g,q=Q:deg/s,height=ALT:ft", r"no column for p; expected time=COLUMN:s\|ms\|us"),
        ("time=TIME:ms,q=Q:deg/s,p=P:deg/s,height=ALT:ft", r"no column for az or nz"),
        ("time=TIME:ms,nz=NZ:g,az=NZ:g,q=Q:deg/s,p=P:deg/s,height=ALT:ft", r"map az .* or nz .*, not both"),
        ("time=TIME:ms,nz=NZ:g,q=Q:deg/s,q=P:deg/s,p=P:deg/s,height=ALT:ft", r"q is mapped twice \(Q, P\)"),
        ("time=TIME:ms,nz=:g,q=Q:deg/s,p=P:deg/s,height=ALT:ft", r"nz=':g' names no column"),
        ("time=TIME:ms,NZ,q=Q:deg/s,p=P:deg/s,height=ALT:ft", r"entry 'NZ' is not QUANTITY=COLUMN:UNIT"),
    ],
)
def test_bad_maps_are_one_line_errors(text, message):
    with pytest.raises(TelemetryError, match=message) as exc:
        parse_columns(text)
    assert "\n" not in str(exc.value) and str(exc.value).startswith("--columns: ")


def test_bad_map_files(tmp_path):
    with pytest.raises(TelemetryError, match=r"--columns .*nothing.toml: cannot read the column map"):
        parse_columns(str(tmp_path / "nothing.toml"))
    (tmp_path / "bad.toml").write_text("[columns\n")
    with pytest.raises(TelemetryError, match=r"bad.toml: the column map is not valid TOML"):
        parse_columns(str(tmp_path / "bad.toml"))
    (tmp_path / "empty.toml").write_text('delimiter = ","\n')
    with pytest.raises(TelemetryError, match=r"empty.toml: no \[columns\] table"):
        parse_columns(str(tmp_path / "empty.toml"))
    (tmp_path / "num.toml").write_text("[columns]\ntime = 3\n")
    with pytest.raises(TelemetryError, match=r"num.toml: \[columns\] time = 3; expected a string"):
        parse_columns(str(tmp_path / "num.toml"))


#: Rates of 25-40 deg/s, a flare's, for the deg/s-declared-as-rad/s case. [deg/s]
FAST_Q = TABLE.replace("1.0,0.5,", "1.0,25,").replace("1.1,1.0,", "1.1,30,").replace("0.9,-2.0,", "0.9,-40,")


@pytest.mark.parametrize(
    ("spec", "table", "message"),
    [
        # the map names a column the export does not have: the file, the column, what it was for, the header
        (
            MAP.replace("p=P:", "p=ROLL:"),
            TABLE,
            r"export.csv: no column 'ROLL' \(mapped to p, roll rate.*the header has TIME, NZ",
        ),
        (MAP, TABLE.replace("1.1,1.0,0.0", "1.1,one,0.0"), r"export.csv: column 'Q', row 4: 'one' is not a number"),
        # 1 g declared as m/s^2 reads 0.102 g (1/9.80665)
        (MAP.replace("nz=NZ:g", "nz=NZ:m/s2"), TABLE, r"column 'NZ' \(nz=NZ:m/s2\) reads a median 0.102 g .*is the unit right"),
        (
            MAP.replace("nz=", "az="),
            TABLE,
            r"column 'NZ' \(az=NZ:g\) reads 1.00 g of the wrong sign \(about \+1 g at rest: map it as nz",
        ),
        # 40 deg/s declared as rad/s: the 99th percentile of |q| (linear interpolation) 30 + 0.96 x 10 = 39.6
        (MAP.replace("q=Q:deg/s", "q=Q:rad/s"), FAST_Q, r"column 'Q' \(q=Q:rad/s\) reaches 39.6 rad/s; .*is it in deg/s"),
        # ms declared as s: a 50 s step
        (MAP.replace("time=TIME:ms", "time=TIME:s"), TABLE, r"column 'TIME' \(time=TIME:s\): the IMU's median time step is 50 s"),
    ],
)
def test_bad_columns_are_one_line_errors(tmp_path, spec, table, message):
    with pytest.raises(TelemetryError, match=message) as exc:
        read_columns(_table(tmp_path, table), parse_columns(spec))
    assert "\n" not in str(exc.value)


def test_the_same_rates_in_deg_s_pass(tmp_path):
    """The FAST_Q table declared in its true unit reads 40 deg/s as 0.698 rad/s, no error."""
    imu = read_columns(_table(tmp_path, FAST_Q), parse_columns(MAP)).streams["IMU"]
    assert_allclose(imu.fields["ygyro"][:3], np.radians([25.0, 30.0, -40.0]), rtol=1e-15)


def test_unreadable_exports(tmp_path):
    spec = parse_columns(MAP)
    with pytest.raises(TelemetryError, match=r"cannot read the log .*missing.csv"):
        read_columns(tmp_path / "missing.csv", spec)
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(TelemetryError, match=r"bin.csv: not a text CSV"):
        read_columns(tmp_path / "bin.csv", spec)
    with pytest.raises(TelemetryError, match=r"head.csv: a header but no rows"):
        read_columns(_table(tmp_path, "TIME,NZ\n", "head.csv"), spec)
    with pytest.raises(TelemetryError, match=r"void.csv: no header row"):
        read_columns(_table(tmp_path, "# nothing\n\n", "void.csv"), spec)


def test_cli_maps_bad_columns_to_exit_8(tmp_path, capsys):
    """A bad map stops before any log; a bad column fails its log: one error line each, exit code 8."""
    path = _table(tmp_path)
    code = main(["analyze", "--columns", "time=TIME:ms,nz=NZ:gee", str(path)])
    err = capsys.readouterr().err.strip()
    assert code == 8 and err.count("\n") == 0 and err.startswith("gearmon analyze: error: --columns: nz=NZ:gee has unit")
    code = main(["analyze", "--columns", MAP.replace("ALT", "HEIGHT"), str(path)])
    out, err = capsys.readouterr()
    assert code == 8 and err.strip().count("\n") == 0 and "no column 'HEIGHT' (mapped to height" in err
    code = main(["analyze", "--columns", MAP, str(path), "--json"])
    out, err = capsys.readouterr()
    assert code == 0 and err == ""
    assert '"format": "csv"' in out


def test_rows_out_of_order_are_sorted_with_a_warning(tmp_path):
    lines = TABLE.splitlines()
    shuffled = "\n".join([*lines[:2], lines[4], lines[2], lines[3], *lines[5:]]) + "\n"
    log = read_columns(_table(tmp_path, shuffled), parse_columns(MAP))
    assert log.warnings == ["the rows of export.csv are not in time order: each stream was sorted by time"]
    ordered = read_columns(_table(tmp_path, TABLE, "ordered.csv"), parse_columns(MAP))
    for name, stream in ordered.streams.items():
        assert_array_equal(log.streams[name].t, stream.t)
        for key, values in stream.fields.items():
            assert_array_equal(log.streams[name].fields[key], values, err_msg=f"{name}.{key}")
