"""Flight records: what an autopilot streams over MAVLink, as plain dataclasses in SI units.

A :class:`FlightRecord` holds the sampled streams of one flight (:class:`Channel`), each on the
autopilot clock (time since boot), the state transitions (armed, flight mode, landed state), and
where each gear or fuselage accelerometer is carried in MAVLink (:class:`StreamSpec`). Writers in
:mod:`gearmon.telemetry.writer` turn a record into a telemetry log; readers turn a log back into one.
Nothing here imports pymavlink: the MAVLink names below are plain strings.

Units are SI except where MAVLink's own convention is kept on purpose and the name says so:
latitude and longitude in degrees, the VFR_HUD heading in degrees, the throttle as a fraction.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import ParameterError, SignalError, TelemetryError

#: Keys of :attr:`FlightRecord.attitude`: roll, pitch, yaw [rad]; body rates [rad/s].
ATTITUDE_KEYS = ("roll", "pitch", "yaw", "rollspeed", "pitchspeed", "yawspeed")
#: Keys of :attr:`FlightRecord.position`: lat, lon [deg]; alt [m MSL]; relative_alt [m];
#: vx, vy, vz [m/s, NED]; hdg [rad].
POSITION_KEYS = ("lat", "lon", "alt", "relative_alt", "vx", "vy", "vz", "hdg")
#: Keys of :attr:`FlightRecord.vfr_hud`: airspeed, groundspeed [m/s]; heading [deg];
#: throttle [-, 0..1]; alt [m MSL]; climb [m/s, up positive].
VFR_HUD_KEYS = ("airspeed", "groundspeed", "heading", "throttle", "alt", "climb")
#: Keys of :attr:`FlightRecord.imu`: specific force xacc, yacc, zacc [m/s^2, body FRD, zacc = -g at
#: rest]; xgyro, ygyro, zgyro [rad/s].
IMU_KEYS = ("xacc", "yacc", "zacc", "xgyro", "ygyro", "zgyro")
#: Key of each accelerometer channel: vertical specific force [m/s^2, body z down, -g at rest].
ACCELEROMETER_KEY = "acc"

#: MAVLink messages that may carry the centre-of-gravity IMU.
IMU_MESSAGES = ("SCALED_IMU", "HIGHRES_IMU")

#: MAV_LANDED_STATE values. [-]
LANDED_STATE_UNDEFINED = 0
LANDED_STATE_ON_GROUND = 1
LANDED_STATE_IN_AIR = 2
LANDED_STATE_TAKEOFF = 3
LANDED_STATE_LANDING = 4
#: A STATUSTEXT (DataFlash MSG) holding this, in any case, is a land event (ArduPilot "Land complete").
LAND_COMPLETE_TEXT = "land complete"


def _readonly(values: ArrayLike, name: str) -> FloatArray:
    try:
        array = np.array(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise SignalError(f"{name} is not an array of numbers: {exc}") from exc
    if array.ndim != 1:
        raise SignalError(f"{name} must be one-dimensional, got shape {array.shape}")
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class Channel:
    """One sampled stream on the autopilot clock.

    Parameters
    ----------
    t
        Autopilot time since boot of each sample, strictly increasing, non-negative. [s]
    values
        Named arrays of the same length as ``t``, in SI units; which names and units each stream
        carries is listed with its use in :class:`FlightRecord`. [SI]

    Notes
    -----
    The arrays are copied to read-only float64 arrays. Two channels compare equal only if they
    are the same object (numpy arrays have no single truth value).
    """

    t: FloatArray
    values: dict[str, FloatArray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = _readonly(self.t, "Channel.t")
        if not np.all(np.isfinite(t)):
            raise SignalError("Channel.t holds NaN or infinite times")
        if t.size and t[0] < 0.0:
            raise SignalError(f"Channel.t starts at {t[0]} s: autopilot time since boot cannot be negative")
        if np.any(np.diff(t) <= 0.0):
            raise SignalError("Channel.t must be strictly increasing")
        values: dict[str, FloatArray] = {}
        for key, array in dict(self.values).items():
            values[key] = _readonly(array, f"Channel.values[{key!r}]")
            if values[key].shape != t.shape:
                raise SignalError(f"Channel.values[{key!r}] has {values[key].size} samples, Channel.t has {t.size}")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "values", values)

    def __len__(self) -> int:
        return int(self.t.size)

    def require(self, keys: Sequence[str], name: str) -> None:
        """Raise :class:`SignalError` if any of ``keys`` is missing.

        Parameters
        ----------
        keys
            Value names the stream must carry. [-]
        name
            The stream's name, for the message. [-]
        """
        missing = [key for key in keys if key not in self.values]
        if missing:
            raise SignalError(f"{name} channel lacks {', '.join(missing)} (has {', '.join(self.values) or 'nothing'})")


@dataclass(frozen=True)
class StreamSpec:
    """Where one gear or fuselage accelerometer is carried in MAVLink.

    Parameters
    ----------
    message
        ``"SCALED_IMU2"``, ``"SCALED_IMU3"``, ``"HIGHRES_IMU"`` (instance ``id`` 0) or
        ``"NAMED_VALUE_FLOAT"``. [-]
    field
        ``"zacc"`` for the IMU messages, else the NAMED_VALUE_FLOAT name: printable ASCII, 1 to 10
        characters, e.g. ``"GEAR_N"``. [-]
    rate
        Nominal sampling rate of the stream. [Hz]
    """

    message: str
    field: str
    rate: float

    #: Messages whose ``zacc`` field may carry an accelerometer.
    IMU_STREAMS: ClassVar[tuple[str, ...]] = ("SCALED_IMU2", "SCALED_IMU3", "HIGHRES_IMU")
    NAMED: ClassVar[str] = "NAMED_VALUE_FLOAT"
    #: NAMED_VALUE_FLOAT.name is char[10].
    NAME_LENGTH: ClassVar[int] = 10
    FORMS: ClassVar[str] = (
        "'SCALED_IMU2.zacc', 'SCALED_IMU3.zacc', 'HIGHRES_IMU.zacc' or 'NAMED_VALUE_FLOAT:<name of 1-10 characters>'"
    )
    _NAME = re.compile(r"[\x21-\x7e]{1,10}")

    def __post_init__(self) -> None:
        if self.message in self.IMU_STREAMS:
            if self.field != "zacc":
                raise TelemetryError(f"{self.message} carries an accelerometer in 'zacc', not {self.field!r}; use {self.FORMS}")
        elif self.message == self.NAMED:
            if not self._NAME.fullmatch(self.field):
                raise TelemetryError(
                    f"NAMED_VALUE_FLOAT name {self.field!r} must be 1 to {self.NAME_LENGTH} printable ASCII "
                    f"characters without spaces; use {self.FORMS}"
                )
        else:
            raise TelemetryError(f"no accelerometer stream in MAVLink message {self.message!r}; use {self.FORMS}")
        rate = float(self.rate)
        if not np.isfinite(rate) or rate <= 0.0:
            raise TelemetryError(f"stream {self.label} needs a positive rate, got {self.rate} Hz")
        object.__setattr__(self, "rate", rate)

    @classmethod
    def parse(cls, text: str, rate: float) -> StreamSpec:
        """Read a stream from ``"SCALED_IMU2.zacc"`` or ``"NAMED_VALUE_FLOAT:GEAR_N"``.

        Parameters
        ----------
        text
            The stream: ``MESSAGE.zacc`` for SCALED_IMU2, SCALED_IMU3 and HIGHRES_IMU, or
            ``NAMED_VALUE_FLOAT:<name>``. [-]
        rate
            Nominal sampling rate of the stream. [Hz]

        Returns
        -------
        StreamSpec
            The stream.

        Raises
        ------
        TelemetryError
            If ``text`` is neither form; the message names the text and the accepted forms.
        """
        text = text.strip()
        named = re.fullmatch(r"NAMED_VALUE_FLOAT:(.*)", text)
        imu = re.fullmatch(r"([A-Z0-9_]+)\.([a-z]+)", text)
        try:
            if named:
                return cls(cls.NAMED, named.group(1), rate)
            if imu:
                return cls(imu.group(1), imu.group(2), rate)
        except TelemetryError as exc:
            raise TelemetryError(f"cannot read accelerometer stream {text!r}: {exc}") from exc
        raise TelemetryError(f"cannot read accelerometer stream {text!r}: use {cls.FORMS}")

    @property
    def label(self) -> str:
        """The stream's own name: the NAMED_VALUE_FLOAT name, else the message name. [-]"""
        return self.field if self.message == self.NAMED else self.message

    def __str__(self) -> str:
        return f"{self.NAMED}:{self.field}" if self.message == self.NAMED else f"{self.message}.{self.field}"


def _transitions(entries: Sequence[tuple[float, Any]], name: str, kind: type) -> list[tuple[float, Any]]:
    out: list[tuple[float, Any]] = []
    for entry in entries:
        t, value = entry
        out.append((float(t), kind(value)))
    if not out:
        raise SignalError(f"{name} needs at least one (t, value) entry, the state from t = 0")
    times = np.array([t for t, _ in out])
    if not np.all(np.isfinite(times)) or times[0] < 0.0 or np.any(np.diff(times) < 0.0):
        raise SignalError(f"{name} transition times must be finite, non-negative and in order")
    return out


@dataclass(frozen=True, eq=False)
class FlightRecord:
    """One flight as the autopilot streams it, in SI units on the autopilot clock.

    Parameters
    ----------
    boot_time_utc
        UTC of the autopilot boot; SYSTEM_TIME.time_unix_usec is ``boot_time_utc + t``. [s since epoch]
    system_id
        MAVLink system id of the vehicle, 1 to 255. [-]
    component_id
        MAVLink component id of the autopilot, 0 to 255 (1 for an autopilot). [-]
    vehicle_type
        MAV_TYPE of the vehicle (1 fixed wing). [-]
    attitude
        ``roll``, ``pitch``, ``yaw`` [rad]; ``rollspeed``, ``pitchspeed``, ``yawspeed`` [rad/s].
    position
        ``lat``, ``lon`` [deg]; ``alt`` [m MSL]; ``relative_alt`` [m above home]; ``vx``, ``vy``, ``vz``
        [m/s, NED]; ``hdg`` [rad, NaN if unknown].
    vfr_hud
        ``airspeed``, ``groundspeed`` [m/s]; ``heading`` [deg]; ``throttle`` [-, 0..1]; ``alt``
        [m MSL]; ``climb`` [m/s, up positive].
    imu
        Centre-of-gravity IMU: specific force ``xacc``, ``yacc``, ``zacc`` [m/s^2, body FRD, zacc = -g
        at rest]; ``xgyro``, ``ygyro``, ``zgyro`` [rad/s].
    imu_message
        MAVLink message of the CG IMU: ``"SCALED_IMU"`` or ``"HIGHRES_IMU"``. [-]
    accelerometers
        Gear and fuselage accelerometers: each stream with its channel, whose only needed value is
        ``acc``, the vertical specific force [m/s^2, body z down, -g at rest].
    armed
        ``(t, armed)`` transitions, in time order, the first at or before the first sample
        (normally t = 0). [s, -]
    mode
        ``(t, custom_mode)`` transitions (autopilot-specific flight mode numbers). [s, -]
    landed_state
        ``(t, MAV_LANDED_STATE)`` transitions: 1 on ground, 2 in air, 3 takeoff, 4 landing. [s, -]
    heartbeat_rate
        Rate of HEARTBEAT. [Hz]
    system_time_rate
        Rate of SYSTEM_TIME. [Hz]
    extended_sys_state_rate
        Rate of EXTENDED_SYS_STATE. [Hz]

    Raises
    ------
    SignalError
        A channel lacks a value it needs, or a transition list is empty, out of order or starts
        after the first sample.
    ParameterError
        An id, the IMU message or a rate is out of its domain.
    """

    boot_time_utc: float
    system_id: int
    component_id: int
    vehicle_type: int
    attitude: Channel
    position: Channel
    vfr_hud: Channel
    imu: Channel
    imu_message: str
    accelerometers: list[tuple[StreamSpec, Channel]]
    armed: list[tuple[float, bool]]
    mode: list[tuple[float, int]]
    landed_state: list[tuple[float, int]]
    heartbeat_rate: float = 1.0
    system_time_rate: float = 1.0
    extended_sys_state_rate: float = 1.0

    def __post_init__(self) -> None:
        if not np.isfinite(self.boot_time_utc) or self.boot_time_utc < 0.0:
            raise ParameterError(f"boot_time_utc must be a non-negative UTC time, got {self.boot_time_utc} s")
        if not 1 <= self.system_id <= 255:
            raise ParameterError(f"system_id must be 1 to 255, got {self.system_id}")
        if not 0 <= self.component_id <= 255:
            raise ParameterError(f"component_id must be 0 to 255, got {self.component_id}")
        if not 0 <= self.vehicle_type <= 255:
            raise ParameterError(f"vehicle_type (MAV_TYPE) must be 0 to 255, got {self.vehicle_type}")
        if self.imu_message not in IMU_MESSAGES:
            raise ParameterError(f"imu_message must be one of {', '.join(IMU_MESSAGES)}, got {self.imu_message!r}")
        for name in ("heartbeat_rate", "system_time_rate", "extended_sys_state_rate"):
            rate = float(getattr(self, name))
            if not np.isfinite(rate) or rate <= 0.0:
                raise ParameterError(f"{name} must be positive, got {rate} Hz")
            object.__setattr__(self, name, rate)
        self.attitude.require(ATTITUDE_KEYS, "attitude")
        self.position.require(POSITION_KEYS, "position")
        self.vfr_hud.require(VFR_HUD_KEYS, "vfr_hud")
        self.imu.require(IMU_KEYS, "imu")
        accelerometers = []
        for spec, channel in self.accelerometers:
            if not isinstance(spec, StreamSpec) or not isinstance(channel, Channel):
                raise SignalError("accelerometers must be (StreamSpec, Channel) pairs")
            channel.require((ACCELEROMETER_KEY,), f"accelerometer {spec}")
            accelerometers.append((spec, channel))
        object.__setattr__(self, "accelerometers", accelerometers)
        object.__setattr__(self, "armed", _transitions(self.armed, "armed", bool))
        object.__setattr__(self, "mode", _transitions(self.mode, "mode", int))
        object.__setattr__(self, "landed_state", _transitions(self.landed_state, "landed_state", int))
        if self.channels():
            start, _ = self.span
            for name in ("armed", "mode", "landed_state"):
                first = getattr(self, name)[0][0]
                if first > start:
                    raise SignalError(f"{name} starts at t = {first} s, after the first sample at t = {start} s")

    def channels(self) -> Mapping[str, Channel]:
        """Every non-empty channel by name (``attitude`` ... ``imu``, then each accelerometer label)."""
        named = {"attitude": self.attitude, "position": self.position, "vfr_hud": self.vfr_hud, "imu": self.imu}
        named.update({spec.label: channel for spec, channel in self.accelerometers})
        return {name: channel for name, channel in named.items() if len(channel)}

    @property
    def span(self) -> tuple[float, float]:
        """First and last sample time over all channels. [s]

        Raises
        ------
        SignalError
            If no channel holds a sample.
        """
        channels = self.channels().values()
        if not channels:
            raise SignalError("the flight record holds no samples")
        return min(float(c.t[0]) for c in channels), max(float(c.t[-1]) for c in channels)


def state_at(transitions: Sequence[tuple[float, int]], t: ArrayLike) -> NDArray[np.int64]:
    """The state in force at each time: the value of the last transition at or before it.

    Parameters
    ----------
    transitions
        ``(t, value)`` pairs in time order, values integers or booleans. [s, -]
    t
        Times to look up, none before the first transition. [s]

    Returns
    -------
    numpy.ndarray
        The state at each time, as integers (booleans as 0 and 1). [-]
    """
    times = np.array([time for time, _ in transitions], dtype=np.float64)
    states = np.array([int(value) for _, value in transitions], dtype=np.int64)
    index = np.searchsorted(times, np.asarray(t, dtype=np.float64), side="right") - 1
    return states[np.clip(index, 0, None)]
