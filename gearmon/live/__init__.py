"""Live monitoring: landings assessed as the telemetry arrives.

``watch`` listens to a MAVLink stream (pymavlink) and analyses each landing as it completes;
``mavproxy`` is the MAVProxy module (``module load gearmon``) built on it. Modules here may import
``gearmon.fleet`` and the layers below it; not the report or the CLI.
"""
