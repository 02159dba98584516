"""Telemetry adapters: flight records in SI units and the MAVLink logs that carry them.

* :mod:`gearmon.telemetry.records` -- :class:`Channel`, :class:`StreamSpec`, :class:`FlightRecord`,
  plain dataclasses with no pymavlink import;
* :mod:`gearmon.telemetry.writer` -- :func:`write_tlog` (MAVLink 2 ``.tlog``, needs pymavlink) and
  :func:`write_csv` (one SI table);
* :mod:`gearmon.telemetry.readers` -- :func:`read_log`: ``.tlog``, DataFlash ``.bin``, ULog and our
  CSV, chosen by content, decoded into numpy streams on the autopilot clock [s], in SI.
  One reader module per format behind it: :mod:`~gearmon.telemetry.tlog` (MAVLink, CRC included),
  :mod:`~gearmon.telemetry.dataflash`, :mod:`~gearmon.telemetry.ulog` (pyulog) and
  :mod:`~gearmon.telemetry.csvlog`, over :mod:`~gearmon.telemetry.logdata` (:class:`LogData`,
  :class:`Stream`), :mod:`~gearmon.telemetry.clock` (boot segments, gaps) and
  :mod:`~gearmon.telemetry.walk` (the byte walk that finds frames and resynchronises);
* :mod:`gearmon.telemetry.link` -- a live MAVLink link (pymavlink), for ``gearmon watch``;
* :mod:`gearmon.telemetry.columns` -- other tools' CSV exports through a column map.

Units and message fields: ``docs/telemetry.md``, ``docs/readers.md``. This is the only layer that
imports pymavlink and pyulog (MAVLink mG, cm/s, mm converted to SI here); modules here may import
``gearmon.core`` only.
"""

from __future__ import annotations

from gearmon.telemetry.readers import LogData, Stream, read_log
from gearmon.telemetry.records import Channel, FlightRecord, StreamSpec
from gearmon.telemetry.writer import TlogSummary, write_csv, write_tlog

__all__ = ["Channel", "FlightRecord", "LogData", "Stream", "StreamSpec", "TlogSummary", "read_log", "write_csv", "write_tlog"]
