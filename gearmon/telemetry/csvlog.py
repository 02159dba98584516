"""gearmon's own CSV tables (:func:`gearmon.telemetry.writer.write_csv`): one SI table, ``t_s`` first.

Columns named ``<stream>_<field>_<unit>`` (``att``, ``pos``, ``hud``, ``imu``), ``gear_<label>_mps2``
and the states become streams on the ``t_s`` clock [s], already in SI; each stream keeps the rows
where one of its columns holds a number. Other tools' CSV exports go through
:mod:`gearmon.telemetry.columns` instead.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import TelemetryError
from gearmon.telemetry.logdata import LogData, Stream

_CSV_STREAMS = {"att": "ATTITUDE", "pos": "GLOBAL_POSITION_INT", "hud": "VFR_HUD", "imu": "IMU"}
_CSV_STATE = ("armed", "mode", "landed_state")


def _read_csv(path: Path, data: bytes, wanted: dict[str, tuple[str, ...]], explicit: bool, start: int = 0) -> LogData:
    try:
        rows = list(csv.reader(io.StringIO(data.decode("utf-8"))))
        header = rows[0]
        table = np.array([[float(x) for x in row] for row in rows[1:] if row], dtype=np.float64).reshape(-1, len(header))
    except (UnicodeDecodeError, ValueError, IndexError) as exc:
        raise TelemetryError(f"cannot read the CSV table {path}: {exc}") from exc
    cols = {name: table[:, i] for i, name in enumerate(header)}
    t = cols["t_s"]
    groups: dict[str, dict[str, FloatArray]] = {"STATE": {k: cols[k] for k in _CSV_STATE if k in cols}}
    if "utc_s" in cols:
        groups["UTC"] = {"unix": cols["utc_s"]}
    for name, values in cols.items():
        prefix, _, rest = name.partition("_")
        if prefix in _CSV_STREAMS:
            groups.setdefault(_CSV_STREAMS[prefix], {})[rest.rsplit("_", 1)[0]] = values
        elif prefix == "gear":
            groups.setdefault(f"gear:{rest.rsplit('_', 1)[0]}", {})["acc"] = values
    streams: dict[str, Stream] = {}
    for name, fields in groups.items():
        if not fields:
            continue
        have = np.any(np.isfinite(np.column_stack(list(fields.values()))), axis=1)
        streams[name] = Stream(t[have], {k: v[have] for k, v in fields.items()}, np.zeros(int(have.sum()), dtype=np.int64))
    duration = float(t.max() - t.min()) if t.size else 0.0
    return LogData(path, "csv", duration, 0, [], streams)
