"""The log pipeline: from a read flight log to each landing's per-strut assessment.

``detect`` finds touchdowns in the flight signals, ``impact`` fits each strut's contact and shock,
``gates`` refuses records that are saturated, dead or inconsistent, ``analyze`` runs the whole
pipeline on one log (``analyze_log``) and ``cache`` keeps calibrations between runs. Modules here
may import ``gearmon.core``, ``gearmon.telemetry`` and ``gearmon.sim.airframe``; never JSBSim (a log's
analysis does not simulate a touchdown), a database or a plotting library.
"""
