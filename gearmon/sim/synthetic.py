"""A simulated landing as the autopilot would stream it: a :class:`FlightRecord` for the writers.

The autopilot boots ``BOOT_LEAD`` before the JSBSim release, armed and in the air, and flies a
steady approach until the release (the released state held: attitude, rates zero, 1 g, the
position extrapolated back along the release velocity, so that the log shows the descent from
about ``BOOT_LEAD`` x sink rate); the JSBSim run then gives the attitude, position, air data and
throttle; the airframe's heave, pitch and roll accelerations fitted to the struts
(``SimulatedLanding.rigid_body``) give the CG IMU, so that the fuselage acceleration above each
strut can be recovered from the IMU by rigid-body transfer; each strut's gear (and, where the
airframe file names one, fuselage) accelerometer streams 1 g from the release on, then its oleo
model's record. The land detector reports "on ground" ``LAND_DETECT_DELAY`` after the first
gear contact and the vehicle disarms ``DISARM_BEFORE_END`` before the end of the record, as
ArduPilot and PX4 do. Noise (when the landing has some) is seeded from the landing's seed.
"""

from __future__ import annotations

import math

import numpy as np

from gearmon.core.arrays import FloatArray
from gearmon.core.errors import TelemetryError
from gearmon.core.units import EARTH_RADIUS, STANDARD_GRAVITY
from gearmon.sim.landing import SimulatedLanding, quarter_car_rates, sensor_samples
from gearmon.sim.touchdown_run import TouchdownRun
from gearmon.telemetry.records import LANDED_STATE_IN_AIR, LANDED_STATE_ON_GROUND, Channel, FlightRecord, StreamSpec

#: The autopilot boots this long before the JSBSim release. [s]
BOOT_LEAD = 60.0
#: UTC of the autopilot boot in synthetic logs (2026-01-01T00:00:00Z, fixed: the logs are deterministic). [s]
BOOT_TIME_UTC = 1767225600.0
#: Rates of ATTITUDE and of GLOBAL_POSITION_INT / VFR_HUD. [Hz]
ATTITUDE_RATE = 50.0
POSITION_RATE = 10.0
#: Land-detector delay after the first gear contact. [s]
LAND_DETECT_DELAY = 1.5
#: Disarm this long before the end of the record. [s]
DISARM_BEFORE_END = 1.0
#: A flight-mode number (ArduPlane AUTO = 10).
MODE_AUTO = 10
#: MAV_TYPE_FIXED_WING.
FIXED_WING = 1


def _every(fs_in: float, fs_out: float) -> int:
    step = round(fs_in / fs_out)
    if step < 1 or abs(fs_in / step - fs_out) > 1e-6 * fs_out:
        raise TelemetryError(
            f"a {fs_out:g} Hz stream cannot be sampled from the {fs_in:g} Hz simulation: the rate must divide it"
        )
    return step


def flight_record(landing: SimulatedLanding, *, boot_time_utc: float = BOOT_TIME_UTC) -> FlightRecord:
    """The landing as a flight record (SI units, autopilot clock from boot).

    Parameters
    ----------
    landing : SimulatedLanding
        The simulated landing.
    boot_time_utc : float
        UTC of the autopilot boot, UNIX (default ``BOOT_TIME_UTC``; ``gearmon simulate --utc``). [s]
    """
    if not (math.isfinite(boot_time_utc) and boot_time_utc >= 0):
        raise TelemetryError(f"the boot time must be a finite UTC from 1970 on, got {boot_time_utc!r} s")
    run, frame = landing.run, landing.airframe
    rng = np.random.default_rng(landing.seed + 1)  # the struts' noise used landing.seed itself
    t_run = np.asarray(run.t)
    attitude = _attitude(run, t_run)
    position, vfr_hud = _position_and_hud(run, t_run, landing.estimate)
    acc_noise = landing.noise
    gyro_noise = frame.gyro_noise_rms if landing.noise > 0 else 0.0
    # the random draws in this order: the IMU from the release on, the struts, the IMU's approach
    imu, t_imu, p, q = _imu_record(landing, t_run, rng, acc_noise, gyro_noise)
    accelerometers = _strut_streams(landing, rng, acc_noise)
    imu = _imu_approach(landing, imu, t_imu, p, q, rng, acc_noise, gyro_noise)
    touchdown = BOOT_LEAD + run.touchdown_time
    end = BOOT_LEAD + float(t_run[-1])
    landed = [(0.0, LANDED_STATE_IN_AIR)]
    if math.isfinite(touchdown) and touchdown + LAND_DETECT_DELAY < end:
        landed.append((touchdown + LAND_DETECT_DELAY, LANDED_STATE_ON_GROUND))
    return FlightRecord(
        boot_time_utc=boot_time_utc,
        system_id=1,
        component_id=1,
        vehicle_type=FIXED_WING,
        attitude=attitude,
        position=position,
        vfr_hud=vfr_hud,
        imu=imu,
        imu_message=frame.imu_message,
        accelerometers=accelerometers,
        armed=[(0.0, True), (end - DISARM_BEFORE_END, False)],
        mode=[(0.0, MODE_AUTO)],
        landed_state=landed,
    )


def _on_clock(run: TouchdownRun, t_run: FloatArray, fs_out: float) -> tuple[FloatArray, slice]:
    """The autopilot clock [s] of a ``fs_out`` [Hz] stream taken from the run, and its slice of the run."""
    sl = slice(None, None, _every(run.fs, fs_out))
    return BOOT_LEAD + t_run[sl], sl


def _with_approach(channel: Channel, fs_out: float, slopes: dict[str, float] | None = None) -> Channel:
    """The channel preceded by the steady approach from boot: each value held at its release
    value, or moved back along ``slopes`` (value per second) from it."""
    lead = np.arange(math.ceil(BOOT_LEAD * fs_out)) / fs_out
    lead = lead[lead < channel.t[0] - 0.5 / fs_out]
    back = channel.t[0] - lead
    values = {}
    for k, v in channel.values.items():
        rate = (slopes or {}).get(k, 0.0)
        values[k] = np.concatenate([v[0] - rate * back, v])
    return Channel(np.concatenate([lead, channel.t]), values)


def _attitude(run: TouchdownRun, t_run: FloatArray) -> Channel:
    """ATTITUDE from boot: angles [rad] and rates [rad/s]."""
    t_att, sa = _on_clock(run, t_run, ATTITUDE_RATE)
    attitude = Channel(
        t_att,
        {
            "roll": run.roll[sa],
            "pitch": run.pitch[sa],
            "yaw": run.heading[sa],
            "rollspeed": run.p[sa],
            "pitchspeed": run.q[sa],
            "yawspeed": run.r[sa],
        },
    )
    return _with_approach(attitude, ATTITUDE_RATE)


def _position_and_hud(
    run: TouchdownRun, t_run: FloatArray, estimate: dict[str, FloatArray] | None = None
) -> tuple[Channel, Channel]:
    """GLOBAL_POSITION_INT (deg, m, m/s, rad) and VFR_HUD (m/s, deg, m) from boot; height and
    vertical speed from ``estimate`` (the autopilot's, coupled world) where given, else JSBSim's."""
    t_pos, sp = _on_clock(run, t_run, POSITION_RATE)
    height = np.asarray(run.cg_height if estimate is None else estimate["height"])
    sink = np.asarray(run.vertical_speed if estimate is None else estimate["vertical_speed"])
    relative = height - height[-1]  # home is the CG height at rest on the runway
    heading = np.asarray(run.heading)
    ground = np.asarray(run.groundspeed)
    position = Channel(
        t_pos,
        {
            "lat": run.latitude[sp],
            "lon": run.longitude[sp],
            "alt": (run.altitude_msl - run.cg_height + height)[sp],
            "relative_alt": relative[sp],
            "vx": (ground * np.cos(heading))[sp],
            "vy": (ground * np.sin(heading))[sp],
            "vz": sink[sp],
            "hdg": heading[sp],
        },
    )
    # steady approach: the release velocity (north, east, down) carried back
    north, east, down = float(position.values["vx"][0]), float(position.values["vy"][0]), float(position.values["vz"][0])
    lat0 = math.radians(float(position.values["lat"][0]))
    slopes = {
        "lat": math.degrees(north / EARTH_RADIUS),
        "lon": math.degrees(east / (EARTH_RADIUS * math.cos(lat0))),
        "alt": -down,
        "relative_alt": -down,
    }
    position = _with_approach(position, POSITION_RATE, slopes)
    vfr_hud = Channel(
        t_pos,
        {
            "airspeed": run.airspeed[sp],
            "groundspeed": ground[sp],
            "heading": np.degrees(heading[sp]) % 360.0,
            "throttle": np.clip(run.throttle[sp], 0.0, 1.0),
            "alt": (run.altitude_msl - run.cg_height + height)[sp],
            "climb": -sink[sp],
        },
    )
    return position, _with_approach(vfr_hud, POSITION_RATE, {"alt": -down})


def _imu_record(
    landing: SimulatedLanding, t_run: FloatArray, rng: np.random.Generator, acc_noise: float, gyro_noise: float
) -> tuple[Channel, FloatArray, FloatArray, FloatArray]:
    """The CG IMU from the release on [m/s^2, rad/s], its clock [s] and the roll and pitch rates [rad/s] on the run's grid."""
    run, frame = landing.run, landing.airframe
    if landing.imu is not None:
        return _coupled_imu(landing, t_run, rng, acc_noise, gyro_noise)
    # CG IMU: specific force -g n (body z down) and the rates (quarter_car_rates)
    p, q = quarter_car_rates(run, landing.rigid_body, landing.struts)
    t_imu, si = _on_clock(run, t_run, frame.imu_rate)
    n = t_imu.size

    def imu_samples(x: FloatArray) -> FloatArray:
        # the IMU's own anti-alias filter and decimation, as for the strut accelerometers
        return sensor_samples(np.asarray(x, dtype=float), run.fs, frame.imu_rate)[:n]

    imu = Channel(
        t_imu,
        {
            "xacc": rng.normal(0.0, acc_noise, n) if acc_noise else np.zeros(n),
            "yacc": rng.normal(0.0, acc_noise, n) if acc_noise else np.zeros(n),
            "zacc": -STANDARD_GRAVITY * imu_samples(landing.load_factor) + (rng.normal(0.0, acc_noise, n) if acc_noise else 0.0),
            "xgyro": imu_samples(p) + (rng.normal(0.0, gyro_noise, n) if gyro_noise else 0.0),
            "ygyro": imu_samples(q) + (rng.normal(0.0, gyro_noise, n) if gyro_noise else 0.0),
            "zgyro": run.r[si] + (rng.normal(0.0, gyro_noise, n) if gyro_noise else 0.0),
        },
    )
    return imu, t_imu, p, q


def _coupled_imu(
    landing: SimulatedLanding, t_run: FloatArray, rng: np.random.Generator, acc_noise: float, gyro_noise: float
) -> tuple[Channel, FloatArray, FloatArray, FloatArray]:
    """The coupled world's CG IMU (``landing.imu``, JSBSim's airframe) at the IMU rate, noise added:
    the channel [m/s^2, rad/s], its clock [s] and the roll and pitch rates on the run's grid [rad/s]."""
    run, frame, imu = landing.run, landing.airframe, landing.imu
    assert imu is not None
    values = {k: sensor_samples(np.asarray(v, dtype=float), run.fs, frame.imu_rate) for k, v in imu.items()}
    n = min(v.size for v in values.values())
    t_imu = BOOT_LEAD + np.arange(n) / frame.imu_rate
    for key in values:
        sd = acc_noise if key.endswith("acc") else gyro_noise
        values[key] = values[key][:n] + (rng.normal(0.0, sd, n) if sd else 0.0)
    return Channel(t_imu, values), t_imu, np.asarray(imu["xgyro"]), np.asarray(imu["ygyro"])


def _strut_streams(landing: SimulatedLanding, rng: np.random.Generator, acc_noise: float) -> list[tuple[StreamSpec, Channel]]:
    """Each strut's gear and fuselage accelerometer streams from the release on. [m/s^2]"""
    accelerometers: list[tuple[StreamSpec, Channel]] = []
    for s in landing.struts:
        if s.gear is None or s.fuselage is None:
            continue
        # the accelerometers stream from the release on: 1 g (plus noise) in the steady approach,
        # then the strut's record, which starts PRE_CONTACT before its contact
        first = math.floor(s.record_start * s.fs)
        lead = np.arange(max(first, 0)) / s.fs
        t = BOOT_LEAD + np.concatenate([lead, s.record_start + np.arange(s.gear.size) / s.fs])
        for stream, rate, values, gain in (
            (s.definition.gear_stream, s.definition.gear_rate, s.gear, s.gains[0]),
            (s.definition.fuselage_stream, s.definition.fuselage_rate, s.fuselage, s.gains[1]),
        ):
            if stream is None or rate is None:
                continue
            # a scale error is the sensor's: it reads the approach's 1 g scaled as it reads the record
            approach = STANDARD_GRAVITY * gain + (rng.normal(0.0, acc_noise, lead.size) if acc_noise else np.zeros(lead.size))
            channel = Channel(t, {"acc": -np.concatenate([approach, values])})
            accelerometers.append((StreamSpec.parse(stream, rate), channel))
    return accelerometers


def _imu_approach(
    landing: SimulatedLanding,
    imu: Channel,
    t_imu: FloatArray,
    p: FloatArray,
    q: FloatArray,
    rng: np.random.Generator,
    acc_noise: float,
    gyro_noise: float,
) -> Channel:
    """``imu`` preceded by the steady approach from boot: 1 g and the release rates, with noise."""
    run, frame = landing.run, landing.airframe
    g_imu = STANDARD_GRAVITY * landing.imu_gain  # 1 g as the IMU reads it (its scale error included)
    lead = np.arange(math.ceil(BOOT_LEAD * frame.imu_rate)) / frame.imu_rate
    lead = lead[lead < t_imu[0] - 0.5 / frame.imu_rate]
    k = lead.size
    steady = {
        "xacc": float(imu.values["xacc"][0]) if landing.imu is not None else 0.0,
        "yacc": float(imu.values["yacc"][0]) if landing.imu is not None else 0.0,
        "zacc": float(imu.values["zacc"][0]) if not acc_noise else -g_imu * float(landing.load_factor[0]),
        "xgyro": float(p[0]),
        "ygyro": float(q[0]),
        "zgyro": float(run.r[0]),
    }
    return Channel(
        np.concatenate([lead, t_imu]),
        {
            key: np.concatenate(
                [value + (rng.normal(0.0, acc_noise if key.endswith("acc") else gyro_noise, k) if acc_noise else np.zeros(k)),
                 imu.values[key]]
            )
            for key, value in steady.items()
        },
    )  # fmt: skip
