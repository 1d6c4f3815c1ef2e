"""The workloads and peers of ``armctl bench`` (docs/performance.md).

* :mod:`.suite` -- W1-W7 as harness workloads (armctl through its public API first, then
  every peer), the time budgets and the speed targets;
* :mod:`.pera3_numpy` -- the PERA-3 closed loop in NumPy/SciPy (RK4 loop, ``solve_ivp``);
* :mod:`.wam_law`, :mod:`.wam_mujoco`, :mod:`.wam_rtb` -- the 7-DoF WAM pose law and its
  MuJoCo and roboticstoolbox-python peers;
* :mod:`.pinocchio_peers` -- Pinocchio dynamics kernels and the PERA-5 control step.

The peer modules import no armctl: they get numbers (model data, gains) and return arrays.
Each peer imports its tool (SciPy, MuJoCo, roboticstoolbox-python, Pinocchio) only when it
is prepared; a tool that is not installed is a skipped entry, not an error.
"""
