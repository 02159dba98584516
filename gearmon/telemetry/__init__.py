"""Telemetry adapters: flight records in SI units and the MAVLink logs that carry them.

* :mod:`gearmon.telemetry.records` -- :class:`Channel`, :class:`StreamSpec`, :class:`FlightRecord`,
  plain dataclasses with no pymavlink import;
* :mod:`gearmon.telemetry.writer` -- :func:`write_tlog` (MAVLink 2 ``.tlog``, needs pymavlink) and
  :func:`write_csv` (one SI table).

Units and message fields: ``docs/telemetry.md``.
"""

from __future__ import annotations

from gearmon.telemetry.records import Channel, FlightRecord, StreamSpec
from gearmon.telemetry.writer import TlogSummary, write_csv, write_tlog

__all__ = ["Channel", "FlightRecord", "StreamSpec", "TlogSummary", "write_csv", "write_tlog"]
