"""URDF import (to standard DH) and export, by round trips and against Pinocchio."""

import math
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from _dynamics_helpers import configurations, fast_jit, max_abs
from armctl.errors import DescriptionError
from armctl.robots import get_robot
from armctl.robots._urdf import (
    load_urdf,
    matrix_rpy,
    robot_from_urdf,
    robot_to_urdf,
    rpy_matrix,
)

SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "robots" / "wam"
TOL = 1e-12


def shared(name: str) -> Path:
    path = SHARED / name
    if not path.exists():
        pytest.skip(f"{path} not found (../shared is not beside the repository)")
    return path


def model_values(robot, Q):
    """M, V and the tool frame at each q (one compiled function per robot structure)."""

    def f(q):
        return robot.mass_matrix(q), robot.potential_energy(q), robot.tool_frame(q)

    return [np.asarray(x) for x in fast_jit(jax.vmap(f))(jnp.asarray(Q))]


@pytest.mark.parametrize(
    ("file", "key"),
    [
        ("wam7dof_dh.urdf", "wam7"),
        pytest.param("wam4dof_dh_negprod.urdf", "wam4-negprod", marks=pytest.mark.slow),
    ],
)
def test_shared_wam_urdfs_import_to_barretts_dh_rows(file, key):
    imported, ours = load_urdf(shared(file), check=False, representation="dh"), get_robot(key)
    for field in ("dh", "mass", "com", "inertia", "joint_limits"):
        a, b = np.asarray(getattr(imported, field)), np.asarray(getattr(ours, field))
        assert max_abs(a - b) < TOL, field
    assert imported.convention == "standard"
    # the URDFs put DH frame 0 at Barrett's 0.346 m above the mount; armctl's wam is at frame 0
    assert np.allclose(np.asarray(imported.base), np.asarray(jnp.eye(4).at[2, 3].set(0.346)))
    assert max_abs(np.asarray(imported.tool) - np.asarray(ours.tool)) < TOL
    # URDF effort = libbarrett's PID limits
    assert np.asarray(imported.torque_limits)[:4].tolist() == [25, 20, 15, 15]


def test_standard_dh_round_trip_is_exact():
    """Export then import gives the same standard-DH description back, field by field."""
    robot = get_robot("wam7")
    back = robot_from_urdf(robot_to_urdf(robot), "<export>", check=False, representation="dh")
    for field in ("dh", "tool", "base", "mass", "com", "inertia", "joint_limits", "torque_limits"):
        a, b = np.asarray(getattr(back, field)), np.asarray(getattr(robot, field))
        assert max_abs(a - b) < TOL, field
    assert back.joint_names == robot.joint_names


@pytest.mark.slow
@pytest.mark.parametrize("key", ["pera3"])
def test_modified_dh_round_trip(key):
    """A modified-DH robot comes back in standard DH with the same M, V and tool frame."""
    robot = get_robot(key).replace(inertia_model="rigid-body")
    back = robot_from_urdf(robot_to_urdf(robot), "<export>", representation="dh")
    assert back.convention == "standard"
    Q = configurations(robot, n=8, seed=3)
    for a, b in zip(model_values(robot, Q), model_values(back, Q)):
        assert max_abs(a - b) < 1e-12 * max(1.0, max_abs(a))
    assert np.allclose(np.asarray(back.joint_limits), np.asarray(robot.joint_limits))
    assert np.allclose(np.asarray(back.torque_limits), np.asarray(robot.torque_limits))
    assert back.joint_names == robot.joint_names


def test_rpy_round_trip():
    rng = np.random.default_rng(0)
    for rpy in rng.uniform(-3, 3, size=(50, 3)):
        R = rpy_matrix(*rpy)
        assert max_abs(rpy_matrix(*matrix_rpy(R)) - R) < 1e-12
    R = rpy_matrix(0.3, math.pi / 2, 0.2)  # gimbal lock
    assert max_abs(rpy_matrix(*matrix_rpy(R)) - R) < 1e-12


#: link frames that are not DH frames: joints along x, y and -z, offsets in every direction,
#: a fixed sensor link beside the chain and a tool link, rotated inertials
GENERIC_URDF = """<?xml version="1.0"?>
<robot name="generic">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0.1 0.02 -0.03" rpy="0.2 0.1 -0.3"/><mass value="2.0"/>
    <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0005" izz="0.025"/></inertial></link>
  <link name="sensor"><inertial><origin xyz="0 0.05 0"/><mass value="0.3"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.2 0 0.01" rpy="0 0.4 0"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0.001" iyy="0.04" iyz="0" izz="0.035"/></inertial></link>
  <link name="c"><inertial><origin xyz="0.05 0.1 0" rpy="0 0 0"/><mass value="0.7"/>
    <inertia ixx="0.004" ixy="0.0002" ixz="0" iyy="0.002" iyz="0" izz="0.005"/></inertial></link>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.1 0.2 0.3"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="1"/></joint>
  <joint name="fixed_sensor" type="fixed"><parent link="a"/><child link="sensor"/>
    <origin xyz="0 0 0.1" rpy="0 0 1"/></joint>
  <joint name="j2" type="continuous"><parent link="a"/><child link="b"/>
    <origin xyz="0.25 0.05 -0.04" rpy="0.5 -0.2 0.1"/><axis xyz="0 1 0"/></joint>
  <joint name="j3" type="revolute"><parent link="b"/><child link="c"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-1" upper="1.5" effort="5" velocity="1"/></joint>
  <joint name="tool" type="fixed"><parent link="c"/><child link="tip"/>
    <origin xyz="0.12 0.03 0.01" rpy="0.3 0 0"/></joint>
</robot>
"""


def test_generic_urdf_matches_pinocchio():
    """A URDF whose frames are not DH frames: the DH chain built from its axes has the same
    M, gravity and tool position as Pinocchio's model of the URDF itself."""
    pin = pytest.importorskip("pinocchio")
    robot = robot_from_urdf(GENERIC_URDF, "generic.urdf", representation="dh")
    assert robot.n == 3 and robot.joint_names == ("j1", "j2", "j3")
    assert np.allclose(np.asarray(robot.joint_limits)[1], [-math.pi, math.pi])
    assert np.isinf(np.asarray(robot.torque_limits)[1])
    # Pinocchio's continuous joint has (cos, sin) coordinates: give it a revolute one
    urdf = GENERIC_URDF.replace(
        'type="continuous"><parent link="a"/><child link="b"/>',
        'type="revolute"><parent link="a"/><child link="b"/><limit lower="-3" upper="3" effort="1" velocity="1"/>',
    )
    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    tip = model.getFrameId("tip")
    Q = configurations(robot, n=10, seed=5)
    M, _, T = model_values(robot, Q)

    G = np.asarray(jax.jit(jax.vmap(jax.grad(robot.potential_energy)))(jnp.asarray(Q)))
    for i, q in enumerate(np.asarray(Q)):
        M_pin = np.triu(pin.crba(model, data, q).copy())
        M_pin = M_pin + np.triu(M_pin, 1).T
        assert max_abs(M[i] - M_pin) < 1e-12
        assert max_abs(G[i] - pin.computeGeneralizedGravity(model, data, q)) < 1e-12
        pin.framesForwardKinematics(model, data, q)
        assert max_abs(T[i] - data.oMf[tip].homogeneous) < 1e-12


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (('type="continuous"', 'type="prismatic"'), "revolute joints only"),
        (('<axis xyz="1 0 0"/>', '<axis xyz="2 0 0"/>'), "not a unit vector"),
        (
            ('<parent link="b"/><child link="c"/>', '<parent link="a"/><child link="c"/>'),
            "branches",
        ),
        (("</robot>", ""), "XML syntax"),
        (('lower="-1" upper="1.5"', 'lower="1" upper="-1.5"'), "lower < upper"),
    ],
)
# the prismatic joint has no <limit>, which is warned before the joint is refused
@pytest.mark.filterwarnings("ignore:.*without <limit>:armctl.errors.DescriptionWarning")
def test_refusals(change, message):
    with pytest.raises(DescriptionError, match=message):
        robot_from_urdf(GENERIC_URDF.replace(*change), "bad.urdf", representation="dh")


def test_get_robot_loads_a_urdf_path():
    """A URDF path loads as written (a ChainRobot), with the same model as its DH import."""
    path = shared("wam4dof_dh.urdf")
    robot = get_robot(str(path))
    dh = load_urdf(path, check=False, representation="dh")
    assert robot.n == 4 and type(robot).__name__ == "ChainRobot"
    Q = configurations(dh, n=4, seed=2)
    for a, b in zip(model_values(robot, Q), model_values(dh, Q)):
        assert max_abs(a - b) < TOL * max(1.0, max_abs(b))
