"""armctl against MuJoCo and Pinocchio on models generated from the same description:
M, gravity, C qd and forward dynamics at random states, and a closed-loop run with MuJoCo
as the plant.

The MuJoCo model is armctl's URDF export (``robot_to_urdf``) loaded by MuJoCo's own URDF
parser; the Pinocchio model is built from the description with NumPy only
(``test_pinocchio_crosscheck.pinocchio_model``).  Tolerances are relative to the largest
entry of each compared quantity.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from test_pinocchio_crosscheck import pinocchio_model, robot_for

from _dynamics_helpers import configurations, fast_jit, max_abs, velocities
from armctl.robots import coriolis_vector, forward_dynamics, gravity_torque, robot_to_urdf

mujoco = pytest.importorskip("mujoco")
pin = pytest.importorskip("pinocchio")

TOL_ENGINE = 1e-9
#: closed loop, MuJoCo's RK4 vs armctl's sampled RK4 at the same 1 ms step and hold
TOL_CLOSED_LOOP = 1e-7
N_STATES = 30
#: pera3 is not here: its first body has no inertia, which MuJoCo refuses for a moving body
ROBOTS = ["planar2", "planar3", "planar3-standard"]


def mujoco_model(robot):
    model = mujoco.MjModel.from_xml_string(robot_to_urdf(robot))
    model.opt.gravity[:] = np.asarray(robot.gravity)
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert model.nv == robot.n and not model.dof_armature.any() and not model.dof_damping.any()
    return model


def _robot(key):
    """The robot as Pinocchio's cross-check uses it (planar arms stood up, rigid-body)."""
    if key == "planar2":
        from armctl.robots import get_robot

        robot = get_robot("planar2")
        return robot.replace(gravity=jnp.array([0.0, -9.81, 0.0]), inertia_model="rigid-body")
    return robot_for(key)


@pytest.mark.parametrize("key", ROBOTS)
def test_dynamics_and_forward_dynamics_match_mujoco_and_pinocchio(key):
    robot = _robot(key)
    Q = configurations(robot, n=N_STATES, seed=70)
    QD = velocities(robot, n=N_STATES, seed=71, scale=2.0)
    TAU = velocities(robot, n=N_STATES, seed=72, scale=3.0)

    def ours(q, qd, tau):
        return (
            robot.mass_matrix(q),
            gravity_torque(robot, q),
            coriolis_vector(robot, q, qd),
            forward_dynamics(robot, q, qd, tau),
        )

    M, g, c, qdd = (np.asarray(x) for x in fast_jit(jax.vmap(ours))(Q, QD, TAU))
    model = mujoco_model(robot)
    data = mujoco.MjData(model)
    pm = pinocchio_model(robot)
    pd = pm.createData()
    mj = {"M": [], "g": [], "c": [], "qdd": []}
    pn = []
    for q, qd, tau in zip(np.asarray(Q), np.asarray(QD), np.asarray(TAU)):
        data.qpos[:], data.qvel[:], data.qfrc_applied[:] = q, 0.0, 0.0
        mujoco.mj_forward(model, data)
        Mm = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, Mm)
        gm = data.qfrc_bias.copy()
        data.qvel[:], data.qfrc_applied[:] = qd, tau
        mujoco.mj_forward(model, data)
        mj["M"].append(Mm)
        mj["g"].append(gm)
        mj["c"].append(data.qfrc_bias.copy() - gm)
        mj["qdd"].append(data.qacc.copy())
        pn.append(pin.aba(pm, pd, q, qd, tau).copy())
    mj = {k: np.array(v) for k, v in mj.items()}
    errors = {
        "M (MuJoCo)": max_abs(M - mj["M"]) / max_abs(mj["M"]),
        "gravity (MuJoCo)": max_abs(g - mj["g"]) / max(max_abs(mj["g"]), 1e-300),
        "C qd (MuJoCo)": max_abs(c - mj["c"]) / max_abs(mj["c"]),
        "forward dynamics (MuJoCo)": max_abs(qdd - mj["qdd"]) / max_abs(mj["qdd"]),
        "forward dynamics (Pinocchio aba)": max_abs(qdd - np.array(pn)) / max_abs(np.array(pn)),
    }
    assert all(v < TOL_ENGINE for v in errors.values()), f"{key}: {errors}"
    assert max_abs(mj["c"]) > 0.01 and max_abs(mj["qdd"]) > 0.1  # nothing trivially zero


@pytest.mark.slow
def test_closed_loop_on_mujoco_matches_armctl():
    """Saturated PBC on planar2, 1 s at 1 kHz: MuJoCo (RK4, torque held per step) as the
    plant vs armctl's sampled-data simulation with the same step and hold."""
    from armctl.control import PositionMeasurement, SaturatedPBC
    from armctl.references import Sinusoid
    from armctl.sim import Plant, simulate

    robot = _robot("planar2")
    ctrl = SaturatedPBC(robot, alpha=[8, 4], beta=[20, 20], Kc=[1, 1], Rc=[0.5, 0.5])
    ref = Sinusoid(amplitude=[0.3, 0.2], omega=[2.0, 3.0], offset=[0.5, -0.3])
    q0 = np.array([0.2, 0.1])
    h, K = 1e-3, 1000
    tr = simulate(
        Plant(robot), ctrl, ref, q0, t1=K * h, mode="sampled", rate=1 / h, substeps=1, solver="rk4"
    )
    model = mujoco_model(robot)
    model.opt.timestep = h
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    data = mujoco.MjData(model)
    data.qpos[:] = q0
    step = jax.jit(lambda t, q, x: ctrl(t, PositionMeasurement(q=q), ref.sample(t), x))
    x = np.zeros(2)
    q_mj = [data.qpos.copy()]
    for k in range(K):
        u, xd = step(k * h, jnp.asarray(data.qpos), jnp.asarray(x))
        data.qfrc_applied[:] = np.asarray(u)
        mujoco.mj_step(model, data)
        x = x + h * np.asarray(xd)
        q_mj.append(data.qpos.copy())
    q_mj = np.array(q_mj)
    q_ar = np.asarray(tr.q)
    dev = max_abs(q_mj - q_ar[: K + 1])
    assert dev < TOL_CLOSED_LOOP, dev
    assert max_abs(q_ar - q_ar[0]) > 0.1  # the arm moved
