"""armctl -> URDF / MJCF -> Pinocchio / MuJoCo (and back into armctl) agree to 1e-12."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _corpus import package_root
from test_urdf_chain import PRISMATIC_URDF, armctl_values, assert_close, pinocchio_values, states

from _dynamics_helpers import max_abs
from armctl.errors import DescriptionError
from armctl.robots import (
    as_chain,
    chain_to_mjcf,
    chain_to_urdf,
    get_robot,
    load_urdf,
    robot_from_urdf,
)

#: agreement of the exported files' models with armctl's, relative to the largest entry
TOL = 1e-12


def robot_for(key):
    if key == "prismatic":
        return robot_from_urdf(PRISMATIC_URDF, "slide.urdf", check=False)
    if key == "panda":
        root = package_root()
        if root is None:
            pytest.skip("example-robot-data is not installed")
        return load_urdf(root / "panda_description/urdf/panda.urdf", tip="panda_hand", check=False)
    robot = get_robot(key)
    return robot.replace(inertia_model="rigid-body") if key.startswith("pera") else robot


KEYS = ["wam7", "pera3", "planar2", "prismatic", "panda"]


def mujoco_values(mujoco, xml, n, Q, Qd):
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    site = model.site("tool").id
    out = []
    for q, qd in zip(Q, Qd):
        data.qpos[:], data.qvel[:] = q, 0.0
        mujoco.mj_forward(model, data)
        M = np.zeros((n, n))
        mujoco.mj_fullM(model, data, M)
        g = data.qfrc_bias.copy()
        jp, jr = np.zeros((3, n)), np.zeros((3, n))
        mujoco.mj_jacSite(model, data, jp, jr, site)
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = data.site_xmat[site].reshape(3, 3), data.site_xpos[site]
        data.qvel[:] = qd
        mujoco.mj_forward(model, data)
        out.append((M, g, data.qfrc_bias - g, np.vstack([jp, jr]), T))
    return [np.array(x) for x in zip(*out)]


@pytest.mark.parametrize("key", KEYS)
def test_mjcf_export_matches_mujoco(key):
    mujoco = pytest.importorskip("mujoco")
    robot = robot_for(key)
    Q, Qd = states(robot.n, n=6, seed=11)
    ours = armctl_values(robot, Q, Qd)
    assert_close(mujoco_values(mujoco, chain_to_mjcf(robot), robot.n, Q, Qd), ours, TOL)


@pytest.mark.parametrize("key", KEYS)
def test_urdf_export_matches_pinocchio_and_reimports(key):
    pin = pytest.importorskip("pinocchio")
    robot = robot_for(key)
    text = chain_to_urdf(robot)
    Q, Qd = states(robot.n, n=6, seed=12)
    ours = armctl_values(robot, Q, Qd)
    assert_close(pinocchio_values(pin, text, robot, Q, Qd, "tool"), ours, TOL)
    back = robot_from_urdf(text, f"{key}.urdf", tip="tool", check=False, inertia_check="accept")
    assert_close(armctl_values(back, Q, Qd), ours, TOL)
    chain = as_chain(robot)
    for field in (
        "joint_limits",
        "torque_limits",
        "velocity_limits",
        "armature",
        "viscous",
        "coulomb",
    ):
        assert np.array_equal(
            np.asarray(getattr(back, field)), np.asarray(getattr(chain, field))
        ), field


def test_mjcf_refuses_what_mujoco_refuses():
    with pytest.raises(DescriptionError, match="triangle inequality, which MuJoCo refuses"):
        chain_to_mjcf(get_robot("puma560"))


def test_dh_and_chain_forms_agree():
    robot = get_robot("wam7")
    chain = as_chain(robot)
    q = jnp.linspace(-1, 1, 7)
    for f in (
        lambda r: r.mass_matrix(q),
        lambda r: r.tool_frame(q),
        lambda r: jax.grad(r.potential_energy)(q),
    ):
        a, b = f(robot), f(chain)
        assert max_abs(a - b) < TOL * max(1.0, max_abs(b))
