"""Simulation: airframe definitions, the JSBSim touchdown adapter, simulated landings and their telemetry.

``airframe`` reads an airframe's ``gearmon.toml`` (strut models, gear streams, thresholds) and is
imported by every layer above; it does not load JSBSim. ``touchdown`` is the only module of gearmon
that imports ``jsbsim`` (ft, lbf and slug converted to SI there); ``landing`` turns a touchdown run
into per-strut records and assesses them; ``synthetic`` writes the flight record of a simulated
landing for ``gearmon.telemetry``'s writers. Modules here may import ``gearmon.core`` and
``gearmon.telemetry``; importing this package loads none of its modules.
"""
