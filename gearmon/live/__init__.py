"""Live monitoring: landings assessed as the telemetry arrives.

``monitor`` keeps the latest seconds of a MAVLink stream and analyses each landing as it completes
(``LiveMonitor``); ``watch`` runs it on a link opened by :mod:`gearmon.telemetry.link` and stores
the landings; ``mavproxy`` is the MAVProxy module (``module load gearmon``) built on it. Modules here
may import ``gearmon.fleet`` and the layers below it; not the report or the CLI.
"""
