"""A column map: the CSV exports of other flight-data tools read into gearmon's streams.

A flight-data export (an FDR/QAR decode, a ground station's CSV, a spreadsheet) holds one column
per parameter in the tool's own names and units. A :class:`ColumnMap` names, for each quantity
gearmon needs, the column that holds it and its unit::

    time=TIME:ms,nz=NZ:g,q=PITCH_RATE:deg/s,p=ROLL_RATE:deg/s,height=ALT:ft

or the same in a small TOML file (``[columns]`` with ``nz = "NZ:g"``, optional ``delimiter``).
:func:`read_columns` reads the table, converts every mapped column to SI once, here (factors from
:mod:`gearmon.core.units`), and returns a :class:`~gearmon.telemetry.readers.LogData` of format
``"csv"`` with the streams of gearmon's own CSV tables (``IMU``, ``GLOBAL_POSITION_INT``,
``VFR_HUD``, ``STATE``, ``UTC``), so that the landing detection, the sink rate and the CG-only
identification run on it unchanged. Every bad map, missing column, non-numeric cell or implausible
unit raises one :class:`~gearmon.core.errors.TelemetryError` line naming the file, the column and what
was expected. ``docs/readers.md`` lists the quantities and units.
"""

from __future__ import annotations

import csv
import io
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import TelemetryError
from gearmon.core.units import DEG_TO_RAD, FPS_TO_MPS, FT_TO_M, MS_TO_S, STANDARD_GRAVITY, US_TO_S
from gearmon.telemetry.readers import LogData, Stream
from gearmon.telemetry.records import LANDED_STATE_IN_AIR, LANDED_STATE_ON_GROUND

_ACCELERATION = {"m/s2": 1.0, "m/s^2": 1.0, "g": STANDARD_GRAVITY, "ft/s2": FT_TO_M, "ft/s^2": FT_TO_M}
_RATE = {"rad/s": 1.0, "deg/s": DEG_TO_RAD}
#: Each quantity: (stream, field, units -> factor to SI, what it is). ``az`` is stored as is (body
#: z down, the accelerometer's -1 g at rest); ``nz`` (up positive, +1 g at rest) is stored negated
#: into the same field. [-]
QUANTITIES: dict[str, tuple[str, str, dict[str, float], str]] = {
    "time": ("", "", {"s": 1.0, "ms": MS_TO_S, "us": US_TO_S}, "time since the recording's start or boot"),
    "az": ("IMU", "zacc", _ACCELERATION, "CG specific force along body z, down positive (about -1 g at rest)"),
    "nz": ("IMU", "zacc", _ACCELERATION, "CG normal acceleration, up positive (about +1 g at rest)"),
    "p": ("IMU", "xgyro", _RATE, "roll rate, right wing down positive"),
    "q": ("IMU", "ygyro", _RATE, "pitch rate, nose up positive"),
    "height": ("GLOBAL_POSITION_INT", "relative_alt", {"m": 1.0, "ft": FT_TO_M}, "height above the landing field, up positive"),
    "climb": (
        "VFR_HUD",
        "climb",
        {"m/s": 1.0, "ft/s": FPS_TO_MPS, "ft/min": FT_TO_M / 60.0, "fpm": FT_TO_M / 60.0},
        "vertical speed, up positive",
    ),
    "armed": ("STATE", "armed", {"": 1.0}, "armed state, 1 armed, 0 disarmed"),
    "ground": (
        "STATE",
        "landed_state",
        {"": 1.0, "inverted": 1.0},
        "air/ground discrete (weight on wheels), 1 on the ground, 0 in the air; :inverted for 0 on the ground",
    ),
    "roll": ("ATTITUDE", "roll", {"rad": 1.0, "deg": DEG_TO_RAD}, "roll angle, right wing down positive"),
    "utc": ("UTC", "unix", {"s": 1.0}, "UNIX time of the row"),
}
#: Quantities a map must give: the clock, the CG IMU (one of az, nz; both rates) and the height. [-]
REQUIRED = ("time", "p", "q", "height")
#: A CG IMU whose median reading (converted) lies outside this span at rest is in another unit
#: than declared (g declared as m/s^2 reads 1, m/s^2 declared as g reads 96). [m/s^2]
REST_SPAN = (4.0, 20.0)
#: Gyros declared in rad/s above this are in deg/s (1150 deg/s). [rad/s]
GYRO_MAX = 20.0
#: The IMU's median time step must lie within this span (a time in ms declared as s gives 1000 times the step). [s]
STEP_SPAN = (1e-4, 1.0)
#: Recorders' dropouts: an exact value that recurs at least ``SENTINEL_COUNT`` times, each run of it
#: jumping from the samples on both sides by more than ``SENTINEL_JUMP`` times the column's sample-to-
#: sample spread (a fixed out-of-range word such as -3.375 g in a normal acceleration). [-]
SENTINEL_COUNT = 3
SENTINEL_JUMP = 20.0
#: A frozen parameter: at least this many equal consecutive samples of a noisy quantity (the CG
#: accelerometer); all but the first are removed. [-]
FROZEN_RUN = 16
#: Quantities checked for sentinels, and for frozen runs. [-]
SENTINEL_QUANTITIES = ("az", "nz", "p", "q", "height", "climb", "roll")
FROZEN_QUANTITIES = ("az", "nz")


@dataclass(frozen=True)
class Column:
    """One mapped column: the quantity, the table's column name, its unit and sign.

    Attributes
    ----------
    quantity : str
        A key of :data:`QUANTITIES`. [-]
    name : str
        The column's header in the table. [-]
    unit : str
        Its unit, a key of the quantity's units. [-]
    sign : float
        -1 when the unit was given with a leading ``-`` (the column's axis is the opposite one). [-]
    """

    quantity: str
    name: str
    unit: str
    sign: float = 1.0

    @property
    def factor(self) -> float:
        """Factor (with sign) from the column's unit to SI. [SI/unit]"""
        return self.sign * QUANTITIES[self.quantity][2][self.unit]


@dataclass(frozen=True)
class ColumnMap:
    """Which column of a CSV export holds each quantity, and its unit (see the module notes).

    Attributes
    ----------
    columns : tuple of Column
        The mapped columns. [-]
    delimiter : str
        The field separator. [-]
    source : str
        Where the map came from (the option's text or the file), for messages. [-]
    """

    columns: tuple[Column, ...]
    delimiter: str = ","
    source: str = "--columns"

    def get(self, quantity: str) -> Column | None:
        """The column mapped to ``quantity``, None when not mapped."""
        return next((c for c in self.columns if c.quantity == quantity), None)


def _expected() -> str:
    return "; ".join(f"{q}=COLUMN:{'|'.join(u for u in units if u) or '(no unit)'}" for q, (_, _, units, _) in QUANTITIES.items())


def _column(source: str, quantity: str, text: str) -> Column:
    quantity = quantity.strip()
    if quantity not in QUANTITIES:
        raise TelemetryError(f"{source}: unknown quantity {quantity!r}; expected one of {', '.join(QUANTITIES)}")
    units = QUANTITIES[quantity][2]
    name, colon, unit = text.strip().rpartition(":")
    if not colon:
        name, unit = unit, ""
    unit = unit.strip()
    sign = -1.0 if unit.startswith("-") else 1.0
    unit = unit.removeprefix("-").strip()
    if not name.strip():
        raise TelemetryError(f"{source}: {quantity}={text!r} names no column; expected {quantity}=COLUMN:UNIT")
    if unit not in units:
        choices = ", ".join(u for u in units if u) or "none (give the column alone)"
        got = f"unit {unit!r}" if unit else "no unit"
        raise TelemetryError(f"{source}: {quantity}={text.strip()} has {got}; expected one of {choices}")
    return Column(quantity, name.strip(), unit, sign)


def _check(source: str, columns: list[Column]) -> ColumnMap:
    seen: dict[str, Column] = {}
    for c in columns:
        if c.quantity in seen:
            raise TelemetryError(f"{source}: {c.quantity} is mapped twice ({seen[c.quantity].name}, {c.name})")
        seen[c.quantity] = c
    if "az" in seen and "nz" in seen:
        raise TelemetryError(f"{source}: map az (body z, down positive) or nz (up positive), not both")
    missing = [q for q in REQUIRED if q not in seen]
    if "az" not in seen and "nz" not in seen:
        missing.insert(1, "az or nz")
    if missing:
        raise TelemetryError(f"{source}: no column for {', '.join(missing)}; expected {_expected()}")
    return ColumnMap(tuple(columns), source=source)


def parse_columns(text: str) -> ColumnMap:
    """A column map from ``--columns``: ``QUANTITY=COLUMN:UNIT,...`` or the path of a TOML file.

    Parameters
    ----------
    text : str
        ``time=TIME:ms,nz=NZ:g,...`` (a leading ``-`` on the unit flips the column's sign), or a
        file holding ``[columns]`` with ``nz = "NZ:g"`` entries and an optional top-level
        ``delimiter``. [-]

    Raises
    ------
    TelemetryError
        One line naming the map, the entry and what was expected.
    """
    if "=" not in text:
        return _read_map_file(Path(text))
    entries = [e for e in text.split(",") if e.strip()]
    columns = []
    for entry in entries:
        quantity, eq, rest = entry.partition("=")
        if not eq:
            raise TelemetryError(f"--columns: entry {entry.strip()!r} is not QUANTITY=COLUMN:UNIT")
        columns.append(_column("--columns", quantity, rest))
    return _check("--columns", columns)


def _read_map_file(path: Path) -> ColumnMap:
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise TelemetryError(
            f"--columns {path}: cannot read the column map ({exc.strerror or exc}); expected QUANTITY=COLUMN:UNIT,... "
            "or a TOML file"
        ) from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise TelemetryError(f"{path}: the column map is not valid TOML: {exc}") from None
    table = doc.get("columns")
    if not isinstance(table, dict) or not table:
        raise TelemetryError(f'{path}: no [columns] table; expected [columns] with entries like nz = "NZ:g"')
    columns = []
    for quantity, value in table.items():
        if not isinstance(value, str):
            raise TelemetryError(f'{path}: [columns] {quantity} = {value!r}; expected a string "COLUMN:UNIT"')
        columns.append(_column(str(path), quantity, value))
    delimiter = doc.get("delimiter", ",")
    if not isinstance(delimiter, str) or len(delimiter) != 1:
        raise TelemetryError(f'{path}: delimiter = {delimiter!r}; expected one character such as "," or ";"')
    out = _check(str(path), columns)
    return ColumnMap(out.columns, delimiter, str(path))


def _numbers(path: Path, name: str, cells: list[str], first_row: int) -> FloatArray:
    """A column's cells as floats, blank cells NaN; one error line on the first bad cell."""
    out = np.full(len(cells), np.nan)
    for i, cell in enumerate(cells):
        cell = cell.strip()
        if not cell:
            continue
        try:
            out[i] = float(cell)
        except ValueError:
            raise TelemetryError(
                f"{path}: column {name!r}, row {first_row + i}: {cell[:20]!r} is not a number (blank for no sample)"
            ) from None
    return out


def _table(path: Path, columns: ColumnMap) -> tuple[int, list[str], list[list[str]]]:
    """The comment and blank lines skipped before the header, the header (stripped) and the rows."""
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except OSError as exc:
        raise TelemetryError(f"cannot read the log {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise TelemetryError(f"{path}: not a text CSV (not UTF-8); --columns reads CSV exports") from None
    lines = text.splitlines()
    skip = 0
    while skip < len(lines) and (not lines[skip].strip() or lines[skip].lstrip().startswith("#")):
        skip += 1
    rows = [r for r in csv.reader(io.StringIO("\n".join(lines[skip:])), delimiter=columns.delimiter) if any(x.strip() for x in r)]
    if not rows:
        raise TelemetryError(
            f"{path}: no header row; expected a CSV export with the columns {', '.join(c.name for c in columns.columns)}"
        )
    header = [h.strip() for h in rows[0]]
    body = rows[1:]
    if not body:
        raise TelemetryError(f"{path}: a header but no rows")
    return skip, header, body


def read_columns(path: str | Path, columns: ColumnMap) -> LogData:
    """Read a CSV export through a column map into gearmon's streams (SI, see the module notes).

    Parameters
    ----------
    path : str or pathlib.Path
        The table: a header row (after any ``#`` comment lines), then one row per time. A blank
        cell is no sample; each stream keeps the rows where one of its columns has one. The states
        (``armed``, ``ground``) are held from their last sample. [-]
    columns : ColumnMap
        Which column holds what, in which unit.

    Returns
    -------
    LogData
        Format ``"csv"``, one boot segment; streams ``IMU`` (``zacc`` body z down [m/s^2],
        ``xgyro``, ``ygyro`` [rad/s]), ``GLOBAL_POSITION_INT`` (``relative_alt`` [m]), and as
        mapped ``VFR_HUD`` (``climb`` [m/s]), ``STATE`` (``armed``, ``landed_state``), ``UTC``
        (``unix`` [s]).

    Raises
    ------
    TelemetryError
        If the file cannot be read, a mapped column is missing or holds text, or a unit is implausible.
    """
    path = Path(path)
    skip, header, body = _table(path, columns)
    where = {name: i for i, name in reversed(list(enumerate(header)))}
    data: dict[str, FloatArray] = {}
    for c in columns.columns:
        if c.name not in where:
            raise TelemetryError(
                f"{path}: no column {c.name!r} (mapped to {c.quantity}, {QUANTITIES[c.quantity][3]}); "
                f"the header has {', '.join(header[:12])}{' ...' if len(header) > 12 else ''}"
            )
        i = where[c.name]
        cells = [r[i] if i < len(r) else "" for r in body]
        values = _numbers(path, c.name, cells, skip + 2)
        if c.quantity == "ground" and c.unit == "inverted":  # weight on wheels 0 on the ground: flipped once, here
            values = np.where(np.isfinite(values), np.where(values > 0.5, 0.0, 1.0), np.nan)
        data[c.quantity] = values * c.factor
    t = data.pop("time")
    cleaning = _drop_sentinels_and_frozen(path, columns, data)
    keep = np.isfinite(t)
    if not np.any(keep):
        raise TelemetryError(f"{path}: column {columns.get('time').name!r} (time) holds no number")  # type: ignore[union-attr]
    warnings = cleaning
    if np.any(np.diff(t[keep]) < 0):
        warnings.append(f"the rows of {path.name} are not in time order: each stream was sorted by time")
    order = np.flatnonzero(keep)[np.argsort(t[keep], kind="stable")]  # in time order before the states are held
    t = t[order]
    data = {k: v[order] for k, v in data.items()}
    if "nz" in data:  # up positive: the accelerometer's body z is its opposite
        data["az"] = -data.pop("nz")
    _plausible(path, columns, t, data)
    return LogData(path, "csv", float(np.ptp(t)), 0, warnings, _streams(t, data))


def _runs(x: FloatArray) -> list[tuple[int, int]]:
    """The runs of equal finite values of ``x`` (NaN cells skipped): (first, last) indices into ``x``."""
    idx = np.flatnonzero(np.isfinite(x))
    if idx.size == 0:
        return []
    v = x[idx]
    breaks = np.flatnonzero(np.diff(v) != 0)
    starts = np.concatenate(([0], breaks + 1))
    ends = np.concatenate((breaks, [v.size - 1]))
    return [(int(idx[a]), int(idx[b])) for a, b in zip(starts, ends, strict=True)]


def _sentinels(x: FloatArray) -> tuple[FloatArray, float | None, int]:
    """``x`` with a recorder's dropout value removed (NaN), the value and how many cells held it."""
    finite = x[np.isfinite(x)]
    if finite.size < 8:
        return x, None, 0
    spread = 1.4826 * float(np.median(np.abs(np.diff(finite)))) / math.sqrt(2.0)
    values, counts = np.unique(finite, return_counts=True)
    for value in values[counts >= SENTINEL_COUNT][np.argsort(-counts[counts >= SENTINEL_COUNT])]:
        m = x == value
        others = np.where(m, np.nan, x)
        good = np.flatnonzero(np.isfinite(others))
        if good.size < 2:
            continue
        hits = np.flatnonzero(m)
        before = np.searchsorted(good, hits) - 1
        after = before + 1
        lo = others[good[np.clip(before, 0, good.size - 1)]]
        hi = others[good[np.clip(after, 0, good.size - 1)]]
        jump = np.minimum(np.abs(lo - value), np.abs(hi - value))
        if spread > 0 and bool(np.all(jump > SENTINEL_JUMP * spread)):
            return np.where(m, np.nan, x), float(value), int(m.sum())
    return x, None, 0


def _drop_sentinels_and_frozen(path: Path, columns: ColumnMap, data: dict[str, FloatArray]) -> list[str]:
    """Recorders' dropout values and frozen runs removed from the mapped columns (in place), with a warning each."""
    warnings = []
    for q in SENTINEL_QUANTITIES:
        if q not in data:
            continue
        c = columns.get(q)
        name = c.name if c else q
        cleaned, value, count = _sentinels(data[q])
        if value is not None and c is not None:
            data[q] = cleaned
            warnings.append(
                f"{path.name}: column {name!r}: {count} sample(s) at {value / c.factor:g} {c.unit} (a recorder's dropout "
                "value, far from the samples around each) removed"
            )
        if q in FROZEN_QUANTITIES:
            frozen = [(a, b) for a, b in _runs(data[q]) if np.count_nonzero(np.isfinite(data[q][a : b + 1])) >= FROZEN_RUN]
            if frozen:
                x = data[q].copy()
                for a, b in frozen:
                    x[a + 1 : b + 1] = np.nan
                data[q] = x
                warnings.append(
                    f"{path.name}: column {name!r}: {len(frozen)} frozen run(s) of {FROZEN_RUN} or more equal samples "
                    f"(the longest {max(b - a + 1 for a, b in frozen)} rows): all but the first sample of each removed"
                )
    return warnings


def _streams(t: FloatArray, data: dict[str, FloatArray]) -> dict[str, Stream]:
    """The converted columns grouped into streams on the time column ``t`` [s], states held."""
    groups: dict[str, dict[str, FloatArray]] = {}
    for quantity, values in data.items():
        stream, key, _, _ = QUANTITIES[quantity]
        if quantity == "ground":
            values = np.where(np.isfinite(values), np.where(values > 0.5, LANDED_STATE_ON_GROUND, LANDED_STATE_IN_AIR), np.nan)
        elif quantity == "armed":
            values = np.where(np.isfinite(values), (values > 0.5).astype(float), np.nan)
        groups.setdefault(stream, {})[key] = values
    streams: dict[str, Stream] = {}
    for name, fields in groups.items():
        if name == "STATE":  # held from the last sample; a state not mapped: armed, in the air throughout
            fields = {k: _hold(v) for k, v in fields.items()}
            fields.setdefault("armed", np.ones(t.size))
            fields.setdefault("landed_state", np.full(t.size, float(LANDED_STATE_IN_AIR)))
            have = np.all(np.isfinite(np.column_stack(list(fields.values()))), axis=1)
        elif name == "IMU":  # an IMU record is whole or none: a dropped accelerometer sample drops the row's rates too
            have = np.all(np.isfinite(np.column_stack(list(fields.values()))), axis=1)
        else:
            have = np.any(np.isfinite(np.column_stack(list(fields.values()))), axis=1)
        streams[name] = Stream(t[have], {k: v[have] for k, v in fields.items()}, np.zeros(int(have.sum()), dtype=np.int64))
    return streams


def _hold(values: FloatArray) -> FloatArray:
    """Each NaN replaced by the last sample before it (NaN before the first)."""
    index = np.where(np.isfinite(values), np.arange(values.size), -1)
    index = np.maximum.accumulate(index)
    return np.where(index >= 0, values[np.clip(index, 0, None)], np.nan)


def _plausible(path: Path, columns: ColumnMap, t: FloatArray, data: dict[str, FloatArray]) -> None:
    """One error line where a converted column cannot be what it is declared to be."""

    def name(q: str) -> str:
        c = columns.get(q)
        return f"{c.name!r} ({q}={c.name}:{'-' if c.sign < 0 else ''}{c.unit})" if c else q

    acc = "nz" if columns.get("nz") else "az"
    az = data["az"]
    imu = np.isfinite(az)
    if np.count_nonzero(imu) < 3:
        raise TelemetryError(f"{path}: column {name(acc)} holds fewer than 3 numbers; expected the CG IMU's samples")
    level = float(np.median(az[imu]))
    if not REST_SPAN[0] <= abs(level) <= REST_SPAN[1]:
        raise TelemetryError(
            f"{path}: column {name(acc)} reads a median {abs(level) / STANDARD_GRAVITY:.3g} g "
            f"({abs(level):.3g} m/s^2); expected about 1 g: is the unit right?"
        )
    if level > 0:
        expected = "about +1 g at rest: map it as nz (up positive)" if acc == "az" else "about -1 g at rest: map it as az"
        raise TelemetryError(
            f"{path}: column {name(acc)} reads {abs(level) / STANDARD_GRAVITY:.2f} g of the wrong sign ({expected})"
        )
    for q in ("p", "q"):
        x = data[q][np.isfinite(data[q])]
        if x.size and float(np.percentile(np.abs(x), 99)) > GYRO_MAX:
            raise TelemetryError(
                f"{path}: column {name(q)} reaches {float(np.percentile(np.abs(x), 99)):.3g} rad/s; expected rates below "
                f"{GYRO_MAX:g} rad/s: is it in deg/s?"
            )
    steps = np.diff(np.sort(t[imu]))
    steps = steps[steps > 0]
    step = float(np.median(steps)) if steps.size else math.nan
    if not STEP_SPAN[0] <= step <= STEP_SPAN[1]:
        raise TelemetryError(
            f"{path}: column {name('time')}: the IMU's median time step is {step:.3g} s; expected "
            f"{STEP_SPAN[0]:g}-{STEP_SPAN[1]:g} s: is the time unit right (s, ms, us)?"
        )


__all__ = ["QUANTITIES", "Column", "ColumnMap", "parse_columns", "read_columns"]
