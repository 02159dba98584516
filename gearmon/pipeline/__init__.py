"""The log pipeline: from a read flight log to each landing's per-strut assessment.

``signals`` takes the flight signals (height, climb, load, events) out of a log, ``detect`` finds
the touchdowns in them, ``impact`` fits each strut's contact and shock, ``streams`` cuts the gear and
CG IMU streams to a landing, ``gates`` refuses records that are saturated, dead or inconsistent,
``struts`` assesses one strut of one landing, ``analyze`` runs the whole pipeline on one log
(``analyze_log``) into the ``results`` dataclasses, and ``cache`` keeps calibrations between runs.
Modules here may import ``gearmon.core``, ``gearmon.telemetry`` and ``gearmon.sim.airframe``; never
JSBSim (a log's analysis does not simulate a touchdown), a database or a plotting library.
"""
