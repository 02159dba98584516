"""gearmon's airframe definitions (installed as the package ``gearmon.aircraft_data``).

One folder per airframe holds ``gearmon.toml`` (struts, sensors, thresholds; format in
``docs/airframe.md``) and, where the JSBSim model is not one bundled with the ``jsbsim`` package,
the JSBSim model itself: this folder doubles as a JSBSim aircraft root.
"""
