"""The latest landing's gear and fuselage records, re-read from its stored log (for the Fig. 9 plots).

The store keeps each landing's figures and assessments, not the accelerometer samples. The report
re-reads the log from ``logs.path`` and cuts each strut's records exactly as
:func:`gearmon.pipeline.analyze.analyze_data` did: from ``PRE_CONTACT`` before the strut's stored contact
time, at the gear stream's rate, for the longest multiple of ``RECORD_STEP`` up to
``DEFAULT_DURATION`` that the log (and the next touchdown) leaves. It then recomputes the damping
index of those records, which must equal the stored one: the report shows both.

When the log is no longer at its path, cannot be read, or its bytes changed since it was ingested
(SHA-256), no records are shown and :attr:`LatestRecords.note` says why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gearmon.core import dsp
from gearmon.core.arrays import FloatArray
from gearmon.core.assess import PRE_CONTACT
from gearmon.core.errors import GearmonError
from gearmon.core.kinematics import vertical_at_point
from gearmon.core.rules import DEFAULT_DURATION

# analyze's own record cutting, reused so that the plotted records are the assessed ones
from gearmon.pipeline.analyze import RECORD_STEP, cg_imu, gear_stream, on_grid
from gearmon.sim.airframe import Airframe, StrutDefinition
from gearmon.telemetry.readers import LogData, read_log
from gearmon.telemetry.records import StreamSpec


@dataclass(frozen=True)
class StrutRecords:
    """One strut's records in the latest landing, raw and band-pass filtered.

    Attributes
    ----------
    strut : str
        Strut name.
    t : numpy.ndarray
        Time from the record's start (``PRE_CONTACT`` before the contact). [s]
    gear, fuselage : numpy.ndarray
        Gear (unsprung) and fuselage-above-the-strut (sprung) vertical accelerations. [m/s^2]
    gear_filtered, fuselage_filtered : numpy.ndarray
        The same, band-pass filtered around ``fc`` (:func:`gearmon.core.dsp.bandpass`, brick-wall). [m/s^2]
    fs : float
        Rate of the records. [Hz]
    fc : float
        Band centre, the strut's nominal suspension frequency. [Hz]
    band : tuple of float
        Edges of the pass band. [Hz]
    index : float
        Damping index recomputed from these records (eq. 16). [-]
    fuselage_source : str
        The fuselage stream, or the CG IMU it was moved from.
    """

    strut: str
    t: FloatArray
    gear: FloatArray
    fuselage: FloatArray
    gear_filtered: FloatArray
    fuselage_filtered: FloatArray
    fs: float
    fc: float
    band: tuple[float, float]
    index: float
    fuselage_source: str


@dataclass(frozen=True)
class LatestRecords:
    """The records of one landing, or why there are none.

    Attributes
    ----------
    log : str
        The log's stored path.
    struts : dict of str to StrutRecords
        Per strut whose records could be cut.
    missing : dict of str to str
        Per strut without records: why.
    note : str or None
        Why no strut has records (log gone, unreadable, changed), else None.
    """

    log: str
    struts: dict[str, StrutRecords] = field(default_factory=dict)
    missing: dict[str, str] = field(default_factory=dict)
    note: str | None = None


def _fuselage(log: LogData, frame: Airframe, strut: StrutDefinition, segment: int) -> tuple[FloatArray, FloatArray, str] | str:
    """(t, up acceleration [m/s^2], source) of the fuselage above the strut, or why not."""
    if strut.fuselage_stream:
        spec = StreamSpec.parse(strut.fuselage_stream, strut.fuselage_rate or strut.gear_rate or 1.0)
        found = gear_stream(log, spec, segment)
        if found is None:
            return f"fuselage stream {spec} is not in the log"
        return found[0], found[1], str(spec)
    imu = cg_imu(log, segment, frame)
    if imu is None or imu.p is None or imu.q is None:
        return "no fuselage stream and no CG IMU with gyros to derive it from"
    try:
        up = vertical_at_point(imu.t, imu.f_up, imu.p, imu.q, strut.position)
    except GearmonError as exc:
        return f"cannot move the CG IMU to the strut: {exc}"
    return imu.t, np.asarray(up, dtype=float), f"CG IMU transfer ({imu.name})"


def cut_records(
    log: LogData, frame: Airframe, strut: StrutDefinition, segment: int, contact_time: float, until: float
) -> StrutRecords | str:
    """One strut's records from ``PRE_CONTACT`` before its contact, as the analysis cut them, or why not.

    Parameters
    ----------
    log : LogData
        The log as read.
    frame : Airframe
        The airframe it was analysed with.
    strut : StrutDefinition
        The strut.
    segment : int
        Boot segment of the landing.
    contact_time : float
        The strut's contact time as stored (autopilot clock). [s]
    until : float
        End of the usable span (the next touchdown less ``PRE_CONTACT``, or inf). [s]
    """
    if not math.isfinite(contact_time):
        return "no contact time stored (the strut was not assessed)"
    if not strut.gear_stream:
        return "the airframe declares no gear stream for this strut (identified from the CG IMU alone)"
    spec = StreamSpec.parse(strut.gear_stream, strut.gear_rate or 1.0)
    gear = gear_stream(log, spec, segment)
    if gear is None:
        return f"gear stream {spec} is not in the log"
    t_g, up_g, fs = gear
    fus = _fuselage(log, frame, strut, segment)
    if isinstance(fus, str):
        return fus
    t_f, up_f, source = fus
    fc = float(frame.quarter_car(strut).fc)
    start = contact_time - PRE_CONTACT
    stop = min(float(t_g[-1]), float(t_f[-1]), until)
    duration = math.floor(min(DEFAULT_DURATION, stop - start) / RECORD_STEP + 1e-9) * RECORD_STEP
    n = round(duration * fs)
    try:
        dsp.check_sampling(fs, n, fc, name=strut.name)
        g = on_grid(t_g, up_g, start, fs, n)
        f = on_grid(t_f, up_f, start, fs, n)
        index = float(dsp.damping_index(g, f, fs, fc))
        g_f, f_f = dsp.bandpass(g, fs, fc), dsp.bandpass(f, fs, fc)
    except GearmonError as exc:
        return str(exc)
    return StrutRecords(strut.name, np.arange(n) / fs, g, f, g_f, f_f, fs, fc, dsp.band_edges(fc), index, source)


def latest_records(
    path: str,
    digest: str,
    frame: Airframe,
    segment: int,
    touchdown_time: float,
    later_touchdowns: list[float],
    contacts: dict[str, float | None],
) -> LatestRecords:
    """Re-read a landing's log and cut every strut's records (see the module notes).

    Parameters
    ----------
    path : str
        The log's stored path.
    digest : str
        Its stored SHA-256 (hex); a file whose bytes differ is not used.
    frame : Airframe
        The airframe.
    segment : int
        Boot segment of the landing.
    touchdown_time : float
        The landing's touchdown (autopilot clock). [s]
    later_touchdowns : list of float
        Touchdowns after it in the same log and segment (they end its records). [s]
    contacts : dict of str to float or None
        Per strut, the stored contact time (None when none was found). [s]
    """
    from gearmon.fleet.store import file_digest

    file = Path(path)
    if not file.is_file():
        return LatestRecords(path, note=f"the log {path} is no longer there: the raw records cannot be shown")
    try:
        found, _ = file_digest(file)
    except OSError as exc:
        return LatestRecords(path, note=f"the log {path} cannot be read ({exc.strerror or exc})")
    if found != digest:
        return LatestRecords(path, note=f"the log {path} has changed since it was ingested (SHA-256 differs): records not shown")
    try:
        log = read_log(file)
    except GearmonError as exc:
        return LatestRecords(path, note=f"the log {path} cannot be read: {exc}")
    nxt = [t for t in later_touchdowns if t > touchdown_time]
    until = min(nxt) - PRE_CONTACT if nxt else math.inf
    struts: dict[str, StrutRecords] = {}
    missing: dict[str, str] = {}
    for strut in frame.struts:
        contact = contacts.get(strut.name)
        got: StrutRecords | str = (
            "not in the stored landing"
            if strut.name not in contacts
            else cut_records(log, frame, strut, segment, math.nan if contact is None else float(contact), until)
        )
        if isinstance(got, str):
            missing[strut.name] = got
        else:
            struts[strut.name] = got
    return LatestRecords(path, struts, missing)
