"""The physics and the estimators: what gearmon computes, free of files, logs and simulators.

Here live the units and errors, the shock and strut models (``shock``, ``strut``, ``damping``), the
band-pass and correlation of the paper (``dsp``), its calibration and Table 1 (``calibration``,
``paper``), the physical identification of a strut (``identify``, ``cg_only``), the kinematics of a
point of the airframe, the per-strut assessment that combines them (``assess``) and the rules that
turn a health into a status (``rules``). Modules here import numpy, scipy and each other only: no
other gearmon layer, no JSBSim, pymavlink, database or plotting library.
"""
