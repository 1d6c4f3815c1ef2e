"""The workloads and peers of ``armctl bench`` (issue 8; docs/performance.md).

* :mod:`.workloads` -- W1-W7 as harness workloads (armctl through its public API first, then
  every peer), the time budgets and the speed targets;
* :mod:`.pera3_numpy` -- the PERA-3 closed loop in NumPy/SciPy (RK4 loop, ``solve_ivp``);
* :mod:`.wam_law`, :mod:`.wam_mujoco`, :mod:`.wam_rtb` -- the 7-DoF WAM pose law and its
  MuJoCo and roboticstoolbox-python peers;
* :mod:`.pinocchio_peers` -- Pinocchio dynamics kernels and the PERA-5 control step;
* :mod:`.plots` -- the W7 growth plots of docs/img/perf from a saved JSON record.

The peer modules import no armctl: they get numbers (model data, gains) and return arrays.
"""
