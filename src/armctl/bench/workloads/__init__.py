"""The workloads and peers of ``armctl bench`` (docs/performance.md).

* :mod:`.suite` -- the workloads in running order; :mod:`.targets` -- the speed targets,
  agreement tolerances and time budgets; :mod:`._common` -- the seed, the agreement check
  and the scenarios' set-ups the workloads share;
* one module per workload: :mod:`.w1_pera3` (W1 and W7's horizons), :mod:`.w2_batch` (W2
  and W7's batches), :mod:`.w3_step`, :mod:`.w4_first_run`, :mod:`.w5_wam`,
  :mod:`.w6_kernels`;
* :mod:`.pera3_numpy` -- the PERA-3 closed loop in NumPy/SciPy (RK4 loop, ``solve_ivp``);
* :mod:`.wam_law`, :mod:`.wam_mujoco`, :mod:`.wam_rtb` -- the 7-DoF WAM pose law and its
  MuJoCo and roboticstoolbox-python peers;
* :mod:`.pinocchio_peers` -- Pinocchio dynamics kernels and the PERA-5 control step.

The peer modules import no armctl: they get numbers (model data, gains) and return arrays.
Each peer imports its tool (SciPy, MuJoCo, roboticstoolbox-python, Pinocchio) only when it
is prepared; a tool that is not installed is a skipped entry, not an error.
"""
