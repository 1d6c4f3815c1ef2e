"""Peer: MuJoCo stepping the WAM with the pose law in a Python control callback.

The model is the shared URDF of the arm (``shared/robots/wam/wam7dof_dh.urdf``, the file
armctl's own MuJoCo cross-check loads), with MuJoCo's RK4 integrator at the control period,
joint stops and limits off (armctl's plant has none), gravity compensated by MuJoCo itself
(``body_gravcomp = 1``, the N(q) term of the law), and the rest of the law evaluated in
``mjcb_control``, which MuJoCo calls at every RK4 stage: control inside the integrator, as
armctl's continuous mode.  The tool point is the wrist centre with frame 7's axes (the
origin of body ``theta_7``), as in armctl's reproduction of 001 §4.3.
"""

import numpy as np

from .wam_law import PoseLaw


def load_model(urdf_path: str, dt: float):
    """The URDF compiled through ``MjSpec`` with gravity compensation on and limits off."""
    import mujoco

    spec = mujoco.MjSpec.from_file(str(urdf_path))
    for body in spec.bodies:
        body.gravcomp = 1.0
    for joint in spec.joints:
        joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.timestep = dt
    model = spec.compile()
    if model.dof_armature.any() or model.dof_damping.any():
        raise ValueError("the arm's URDF has armature or damping: not the same plant as armctl's")
    return model


def simulate(model, law: PoseLaw, q0, t1: float, base=(0.0, 0.0, 0.346), every: int = 1):
    """Run ``t1`` seconds; return (t, q) sampled every ``every`` steps."""
    import mujoco

    data = mujoco.MjData(model)
    data.qpos[:] = q0
    data.qvel[:] = 0.0
    body = model.nbody - 1  # the last body: theta_7
    base = np.asarray(base, dtype=float)
    jacp = np.zeros((3, model.nv))
    jacr = np.zeros((3, model.nv))

    def control(m, d):
        mujoco.mj_jacBody(m, d, jacp, jacr, body)
        x = d.xpos[body] - base
        R = d.xmat[body].reshape(3, 3)
        d.qfrc_applied[:] = law.torque(x, R, jacp, jacr, d.qvel)

    n = int(round(t1 / model.opt.timestep))
    out = [data.qpos.copy()]
    mujoco.set_mjcb_control(control)
    try:
        for k in range(n):
            mujoco.mj_step(model, data)
            if (k + 1) % every == 0:
                out.append(data.qpos.copy())
    finally:
        mujoco.set_mjcb_control(None)
    t = np.arange(len(out)) * model.opt.timestep * every
    return t, np.array(out)
