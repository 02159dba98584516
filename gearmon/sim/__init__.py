"""Simulation: airframe definitions, the JSBSim touchdown adapter, simulated landings and their telemetry.

``airframe`` reads an airframe's ``gearmon.toml`` (strut models, gear streams, thresholds) and is
imported by every layer above; it does not load JSBSim. The JSBSim adapter is three modules, the
only ones of gearmon that import ``jsbsim`` (ft, lbf and slug converted to SI there):
``touchdown`` (the entry point ``run_touchdown`` and the landing configurations),
``jsbsim_session`` (a loaded model: trim, release, the recorded descent) and ``touchdown_run``
(the SI results ``TouchdownRun`` and ``ContactRun``; it does not import ``jsbsim`` itself);
``landing`` turns a touchdown run into per-strut records and assesses them; ``synthetic`` writes
the flight record of a simulated landing for ``gearmon.telemetry``'s writers. Modules here may
import ``gearmon.core`` and ``gearmon.telemetry``; importing this package loads none of its modules.
"""
