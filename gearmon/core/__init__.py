"""The physics and the estimators: what gearmon computes, free of files, logs and simulators.

Here live the units, errors and array types; the shock and strut models (``shock``, ``strut`` with
its time-domain ``strut_simulation`` and ``strut_frequency`` response, ``damping``); the band-pass
and correlation of the paper (``dsp``), its calibration and Table 1 (``calibration``, ``paper``); the
physical identification of a strut (``identify`` and its ``identify_*`` parts, ``cg_only`` from the
CG IMU alone); the kinematics of a point of the airframe, peak finding (``peaks``), the per-strut
assessment that combines them (``assess``, ``assess_calibration``) and the rules that turn a health
into a status (``rules``). Modules here import numpy, scipy and each other only: no other gearmon
layer, no JSBSim, pymavlink, database or plotting library. scipy's subpackages are imported inside
the functions that use them, so that reading a log without struts to assess never loads them.
"""
