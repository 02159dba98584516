"""The only home of non-SI conversion factors.

gearmon computes in SI (m, s, kg, N, rad). Adapters convert once, at the edge, by multiplying a
non-SI value by the factor named ``<UNIT>_TO_<SI UNIT>`` (or dividing to go back).
"""

from __future__ import annotations

#: Standard gravity. [m/s^2]
STANDARD_GRAVITY = 9.80665

FT_TO_M = 0.3048
"""Feet to metres. [m/ft]"""
IN_TO_M = 0.0254
"""Inches (JSBSim structural frame) to metres. [m/in]"""
FPS_TO_MPS = 0.3048
"""Feet per second to metres per second. [(m/s)/(ft/s)]"""
KT_TO_MPS = 1852.0 / 3600.0
"""Knots to metres per second. [(m/s)/kt]"""
LBF_TO_N = 4.4482216152605
"""Pound-force to newtons. [N/lbf]"""
LB_TO_KG = 0.45359237
"""Pound (mass) to kilograms. [kg/lb]"""
SLUG_TO_KG = 14.593902937206364
"""Slug to kilograms. [kg/slug]"""
MG_TO_MPS2 = STANDARD_GRAVITY / 1000.0
"""Milli-g (MAVLink SCALED_IMU) to metres per second squared. [(m/s^2)/mG]"""
MM_TO_M = 1e-3
"""Millimetres (MAVLink altitudes) to metres. [m/mm]"""
CMPS_TO_MPS = 1e-2
"""Centimetres per second (MAVLink velocities) to metres per second. [(m/s)/(cm/s)]"""
MRADPS_TO_RADPS = 1e-3
"""Milliradians per second (MAVLink SCALED_IMU gyros) to radians per second. [(rad/s)/(mrad/s)]"""
MS_TO_S = 1e-3
"""Milliseconds (MAVLink ``time_boot_ms``) to seconds. [s/ms]"""
US_TO_S = 1e-6
"""Microseconds (MAVLink ``time_usec``, tlog receive stamps) to seconds. [s/us]"""
DEGE7_TO_DEG = 1e-7
"""Degrees times 1e7 (MAVLink latitude, longitude) to degrees. [deg/degE7]"""
CDEG_TO_RAD = 3.141592653589793 / 18000.0
"""Centidegrees (MAVLink GLOBAL_POSITION_INT heading) to radians. [rad/cdeg]"""
PERCENT_TO_FRACTION = 1e-2
"""Percent (MAVLink VFR_HUD throttle) to a fraction. [1/%]"""
DEG_TO_RAD = 3.141592653589793 / 180.0
"""Degrees (DataFlash ATT angles) to radians. [rad/deg]"""
EARTH_RADIUS = 6371008.8
"""Mean radius of the Earth (IUGG), for small position offsets. [m]"""
