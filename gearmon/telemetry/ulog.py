"""PX4 ULog files (``.ulg``), read through pyulog (imported lazily).

Each topic instance becomes a stream named ``topic`` or ``topic[i]``, on its ``timestamp`` [us]
converted to seconds; the numeric fields are kept as PX4 logs them (SI: m/s^2, rad/s, m); the
FIFO topics ``sensor_accel_fifo`` / ``sensor_gyro_fifo`` become one sample per row at its own time
(:mod:`gearmon.telemetry.highrate`); the parameters become :attr:`LogData.parameters`; the GPS
receiver's ``time_utc_usec`` becomes a ``UTC`` stream (field ``unix`` [s], on the log's clock), as
the CSV reader's, from which ``gearmon analyze`` gives the touchdown's UTC. pyulog's complaints
about corrupt data become warnings, and a read budget [bytes] stops pyulog where it would loop.
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np

from gearmon.core.errors import TelemetryError
from gearmon.core.units import US_TO_S
from gearmon.telemetry import highrate
from gearmon.telemetry.logdata import LogData, Stream, _absent

_ULOG_XYZ = ("[0]", "[1]", "[2]")

#: ULog topics read by default.
ULOG_DEFAULTS: dict[str, tuple[str, ...]] = {
    "sensor_combined": tuple(f"accelerometer_m_s2{i}" for i in _ULOG_XYZ) + tuple(f"gyro_rad{i}" for i in _ULOG_XYZ),
    "vehicle_attitude": ("q[0]", "q[1]", "q[2]", "q[3]"),
    "vehicle_local_position": ("z", "vz"),
    "vehicle_global_position": ("lat", "lon", "alt"),
    "vehicle_land_detected": ("landed", "maybe_landed", "ground_contact"),
    "vehicle_status": ("arming_state", "nav_state"),
    # the high-rate logging profile's raw sensor FIFOs (:func:`gearmon.telemetry.highrate.fifo_stream`)
    "sensor_accel_fifo": (),
    "sensor_gyro_fifo": (),
    # the GPS receiver's UTC (PX4 writes 0 until it has one) with its fix, for the ``UTC`` stream
    "vehicle_gps_position": ("time_utc_usec", "fix_type"),
    "sensor_gps": ("time_utc_usec", "fix_type"),
}
#: Topics whose ``time_utc_usec`` [us since 1970] gives the ``UTC`` stream, the first one present
#: (``vehicle_gps_position``: the selected or blended receiver; ``sensor_gps``: each receiver). [-]
_ULOG_UTC_TOPICS = ("vehicle_gps_position", "sensor_gps")
#: A GPS UTC counts from a 2D fix on (``fix_type`` >= 2; PX4 sets ``time_utc_usec`` 0 before). [-]
_ULOG_UTC_FIX = 2
#: FIFO topics flattened to one sample per row, fields ``x``, ``y``, ``z`` [m/s^2 or rad/s]. [-]
_ULOG_FIFOS = ("sensor_accel_fifo", "sensor_gyro_fifo")

_ULOG_MAGIC = b"ULog\x01\x12\x35"


class _ReadBudgetExceeded(RuntimeError):
    """pyulog kept reading far past the file's size: it loops on some corrupt files."""


class _Budgeted(io.BytesIO):
    """The file's bytes, refusing more than a few passes over them (pyulog can loop on corrupt data)."""

    def __init__(self, data: bytes) -> None:
        super().__init__(data)
        self.calls_left = 2 * len(data) + 10_000
        self.bytes_left = 8 * len(data) + (1 << 20)

    def read(self, size: int | None = -1, /) -> bytes:
        out = super().read(size)
        self.calls_left -= 1
        self.bytes_left -= len(out)
        if self.calls_left < 0 or self.bytes_left < 0:
            raise _ReadBudgetExceeded("it keeps re-reading the same bytes (corrupt file)")
        return out


def _read_ulog(path: Path, data: bytes, wanted: dict[str, tuple[str, ...]], explicit: bool, start: int = 0) -> LogData:
    try:
        from pyulog import ULog
    except ImportError as exc:  # pragma: no cover - pyulog is a dependency
        raise TelemetryError(f"reading the ULog {path} needs pyulog: {exc}") from exc
    said = io.StringIO()  # pyulog prints its complaints about corrupt data: keep them as warnings
    try:
        with contextlib.redirect_stdout(said):
            log = ULog(_Budgeted(data), message_name_filter_list=list(wanted), disable_str_exceptions=True)
    except Exception as exc:  # pyulog raises many kinds on a damaged file; the caller gets one
        raise TelemetryError(f"cannot read the ULog {path}: {type(exc).__name__}: {exc}") from exc
    warnings: list[str] = []
    lines = [line.strip() for line in said.getvalue().splitlines() if line.strip()]
    if lines:
        more = f" and {len(lines) - 1} more messages" if len(lines) > 1 else ""
        warnings.append(f"pyulog: {lines[0]}{more}")
    if getattr(log, "file_corruption", False):
        warnings.append("pyulog found corrupt data and skipped it")
    dropouts = getattr(log, "dropouts", [])
    if dropouts:
        total = sum(getattr(d, "duration", 0) for d in dropouts)
        warnings.append(f"{len(dropouts)} logging dropouts, {total} ms in all")
    streams: dict[str, Stream] = {}
    params = {str(k): float(v) for k, v in getattr(log, "initial_parameters", {}).items() if isinstance(v, int | float)}
    for item in log.data_list:
        name = item.name if item.multi_id == 0 else f"{item.name}[{item.multi_id}]"
        if "timestamp" not in item.data:
            continue
        if item.name in _ULOG_FIFOS:
            fifo = highrate.fifo_stream(item.data)
            if fifo is None:
                warnings.append(f"{name} lacks the FIFO columns (timestamp_sample, dt, scale, samples, x[0..31]): not read")
            else:
                streams[name] = fifo
            continue
        t = np.asarray(item.data["timestamp"], dtype=np.float64) * US_TO_S
        fields_wanted = wanted.get(item.name, ())
        fields = {
            k: np.asarray(v, dtype=np.float64)
            for k, v in item.data.items()
            if k != "timestamp" and (not fields_wanted or k in fields_wanted) and np.asarray(v).dtype.kind in "biuf"
        }
        info = highrate.ulog_filter_info(params) if item.name == "sensor_combined" else {}
        streams[name] = Stream(t, fields, np.zeros(t.size, dtype=np.int64), info)
    if explicit:
        warnings += _absent(wanted, streams, "messages")
    utc = _utc_stream(streams)
    if utc is not None:
        streams["UTC"] = utc
    first = float(getattr(log, "start_timestamp", 0))
    last = float(getattr(log, "last_timestamp", first))
    return LogData(path, "ulog", max(last - first, 0.0) * US_TO_S, 0, warnings, streams, params)


def _utc_stream(streams: dict[str, Stream]) -> Stream | None:
    """``UTC`` (field ``unix`` [s since 1970]) on the log's clock [s] from the first GPS topic of
    ``_ULOG_UTC_TOPICS`` with a UTC: the rows with a fix (``fix_type`` >= 2, where the topic has it)
    and a non-zero ``time_utc_usec``; None where no row has one. PX4's ``time_ref_utc`` info field is
    not a clock: it is the offset of local time from UTC (``SDLOG_UTC_OFFSET``)."""
    for name in _ULOG_UTC_TOPICS:
        gps = streams.get(name)
        if gps is None or "time_utc_usec" not in gps.fields:
            continue
        usec = gps.fields["time_utc_usec"]
        ok = np.isfinite(gps.t) & (usec > 0)
        if "fix_type" in gps.fields:
            ok &= gps.fields["fix_type"] >= _ULOG_UTC_FIX
        if np.any(ok):
            return Stream(gps.t[ok], {"unix": usec[ok] * US_TO_S}, gps.segment[ok])
    return None
