"""URDF import as written (ChainRobot): zero-mass links, round trips, tips, locks, joint kinds."""

import math
import warnings

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from _corpus import package_root, pinocchio_q

from _dynamics_helpers import fast_jit, max_abs
from armctl.errors import DescriptionError
from armctl.robots import (
    ChainRobot,
    coriolis_vector,
    get_robot,
    gravity_torque,
    inverse_dynamics,
    jacobian,
)
from armctl.robots._dynamics import (
    _coriolis_vector_autodiff,
    _gravity_torque_autodiff,
    _inverse_dynamics_autodiff,
    _jacobian_autodiff,
    _kinetic_energy_gradient_autodiff,
    kinetic_energy_gradient,
)
from armctl.robots._urdf import robot_from_urdf, robot_to_urdf
from helpers import ROUNDOFF

#: agreement with Pinocchio and of round trips, relative to the largest entry
TOL = 1e-12

#: a two-link arm whose first link has no mass but an inertia tensor (a rotor, a thin disc)
ZERO_MASS_URDF = """<?xml version="1.0"?>
<robot name="zero_mass">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0.2 0 0"/><mass value="0"/>
    <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.5"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="1 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
</robot>
"""

#: a vertical slide, then two revolute joints (the first about a CAD-rounded axis)
PRISMATIC_URDF = """<?xml version="1.0"?>
<robot name="slide_arm">
  <link name="base"/>
  <link name="carriage"><inertial><origin xyz="0 0.05 0"/><mass value="3"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.02"/></inertial></link>
  <link name="upper"><inertial><origin xyz="0.2 0 0.01"/><mass value="1.5"/>
    <inertia ixx="0.004" ixy="0.0003" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="fore"><inertial><origin xyz="0.15 0 0"/><mass value="0.8"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/></inertial></link>
  <link name="tip"/>
  <joint name="lift" type="prismatic"><parent link="base"/><child link="carriage"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0.4" effort="200" velocity="0.5"/>
    <dynamics damping="20" friction="1.5"/></joint>
  <joint name="shoulder" type="revolute"><parent link="carriage"/><child link="upper"/>
    <origin xyz="0.05 0 0.1" rpy="0.1 0 0"/><axis xyz="0.70711 0 0.70711"/>
    <limit lower="-2" upper="2" effort="40" velocity="2"/>
    <actuator gear_ratio="100" rotor_inertia="1e-5"/></joint>
  <joint name="elbow" type="continuous"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/><limit effort="20" velocity="3"/></joint>
  <joint name="tool" type="fixed"><parent link="fore"/><child link="tip"/>
    <origin xyz="0.3 0 0"/></joint>
</robot>
"""


def pinocchio_values(pin, text, robot, Q, Qd, tip):
    model = pin.buildModelFromXML(text)
    if getattr(robot, "armature", None) is not None:
        model.armature[:] = np.asarray(robot.armature)
    data = model.createData()
    fid = model.getFrameId(tip)
    out = []
    for q, qd in zip(Q, Qd):
        qp = pinocchio_q(model, q)
        M = pin.crba(model, data, qp)
        g = pin.computeGeneralizedGravity(model, data, qp)
        c = pin.rnea(model, data, qp, qd, np.zeros(robot.n)) - g
        pin.computeJointJacobians(model, data, qp)
        pin.framesForwardKinematics(model, data, qp)
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        out.append((np.triu(M) + np.triu(M, 1).T, g, c, J, data.oMf[fid].homogeneous))
    return [np.array(x) for x in zip(*out)]


def armctl_values(robot, Q, Qd):
    def f(q, qd):
        return (
            robot.mass_matrix(q),
            gravity_torque(robot, q),
            coriolis_vector(robot, q, qd),
            jacobian(robot, q),
            robot.tool_frame(q),
        )

    return [np.asarray(x) for x in fast_jit(jax.vmap(f))(jnp.asarray(Q), jnp.asarray(Qd))]


def assert_close(ours, theirs, tol=TOL):
    for name, a, b in zip(("M", "g", "C qd", "J", "FK"), ours, theirs):
        assert max_abs(a - b) <= tol * max(1.0, max_abs(b)), name


def states(n_joints, n=8, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.5, 1.5, (n, n_joints)), rng.normal(size=(n, n_joints))


@pytest.mark.parametrize("representation", ["chain", "dh"])
def test_zero_mass_link_keeps_its_inertia(representation):
    pin = pytest.importorskip("pinocchio")
    robot = robot_from_urdf(ZERO_MASS_URDF, "zm.urdf", representation=representation)
    Q, Qd = states(2)
    model = pin.buildModelFromXML(ZERO_MASS_URDF)
    data = model.createData()
    M = np.asarray(jax.vmap(robot.mass_matrix)(jnp.asarray(Q)))
    for q, Mq in zip(Q, M):
        Mp = pin.crba(model, data, q)
        assert max_abs(Mq - (np.triu(Mp) + np.triu(Mp, 1).T)) < TOL * max_abs(Mp)
    assert M[0, 0, 0] > 0.5  # link a's izz = 0.5 turns with joint 1


@pytest.mark.parametrize("exporter", ["dh", "chain"])
def test_puma560_export_reimport_matches_pinocchio(exporter):
    """PUMA 560 (a zero-mass link 1, rotor inertia) -> URDF -> armctl and Pinocchio."""
    pin = pytest.importorskip("pinocchio")
    from armctl.robots import chain_from_dh

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        puma = get_robot("puma560")
    text = robot_to_urdf(puma if exporter == "dh" else chain_from_dh(puma))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        back = robot_from_urdf(text, "puma.urdf", tip="tool", inertia_check="accept")
    assert isinstance(back, ChainRobot)
    assert np.array_equal(np.asarray(back.armature), np.asarray(puma.armature))
    Q, Qd = states(6, seed=4)
    ours = armctl_values(puma, Q, Qd)
    assert_close(armctl_values(back, Q, Qd), ours)
    assert_close(pinocchio_values(pin, text, puma, Q, Qd, "tool"), ours)


def test_stock_panda_with_tip_hand_locks_the_fingers():
    root = package_root()
    if root is None:
        pytest.skip("example-robot-data is not installed")
    from armctl.robots import load_urdf

    path = root / "panda_description/urdf/panda.urdf"
    with pytest.raises(DescriptionError, match="choose the tip link"):
        load_urdf(path, check=False)
    robot = load_urdf(path, tip="panda_hand", check=False)
    assert robot.n == 7 and robot.tip_link == "panda_hand"
    assert robot.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    # the locked fingers' mass is in body 7 (link7 + link8 + hand + 2 fingers)
    opened = load_urdf(path, tip="panda_hand", check=False, locked={"panda_finger_joint1": 0.04})
    assert float(robot.mass[-1]) == pytest.approx(float(opened.mass[-1]))
    # finger 2 mimics finger 1: both open, the CoM stays on the hand's axis, the inertia grows
    assert max_abs(robot.com[-1] - opened.com[-1]) < TOL
    assert float(opened.inertia[-1, 0, 0]) > float(robot.inertia[-1, 0, 0])


def test_prismatic_chain_matches_pinocchio_and_its_own_definitions():
    pin = pytest.importorskip("pinocchio")
    robot = robot_from_urdf(PRISMATIC_URDF, "slide.urdf")
    assert robot.joint_types == ("prismatic", "revolute", "revolute")
    assert robot.prismatic == (True, False, False)
    assert np.isinf(np.asarray(robot.joint_limits)[2]).all()  # continuous: unbounded
    assert np.linalg.norm(np.asarray(robot.axis)[1]) == pytest.approx(1.0, abs=ROUNDOFF)
    assert np.asarray(robot.viscous).tolist() == [20.0, 0.0, 0.0]
    assert np.asarray(robot.coulomb).tolist() == [1.5, 0.0, 0.0]
    assert np.asarray(robot.velocity_limits).tolist() == [0.5, 2.0, 3.0]
    assert float(robot.armature[1]) == pytest.approx(1e-5 * 100**2)
    # Pinocchio normalises the axis too; it reads the file as written
    Q, Qd = states(3, seed=2)
    assert_close(
        armctl_values(robot, Q, Qd), pinocchio_values(pin, PRISMATIC_URDF, robot, Q, Qd, "tip")
    )
    # the recursive kernels against autodiff of M(q) and V(q)
    q, qd, qdd = (jnp.asarray(x) for x in (Q[0], Qd[0], Qd[1]))
    pairs = [
        (gravity_torque(robot, q), _gravity_torque_autodiff(robot, q)),
        (coriolis_vector(robot, q, qd), _coriolis_vector_autodiff(robot, q, qd)),
        (inverse_dynamics(robot, q, qd, qdd), _inverse_dynamics_autodiff(robot, q, qd, qdd)),
        (kinetic_energy_gradient(robot, q, qd), _kinetic_energy_gradient_autodiff(robot, q, qd)),
        (jacobian(robot, q), _jacobian_autodiff(robot, q)),
    ]
    for a, b in pairs:
        assert max_abs(a - b) < TOL * max(1.0, max_abs(b))


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (('lower="-0.2" upper="0.4"', 'lower="0" upper="0"'), None),
        (('lower="-2" upper="2"', 'lower="0.5" upper="0.5"'), "lower < upper"),
        (('<axis xyz="0 1 0"/>', '<axis xyz="0 1.01 0"/>'), "not a unit vector"),
        (('<axis xyz="0 1 0"/>', '<axis xyz="0 nan 0"/>'), "must be finite"),
    ],
)
def test_limits_and_axes(change, message):
    text = PRISMATIC_URDF.replace(*change)
    if message is None:
        robot = robot_from_urdf(text, "s.urdf", check=False)
        assert np.isinf(np.asarray(robot.joint_limits)[0]).all()
    else:
        with pytest.raises(DescriptionError, match=message):
            robot_from_urdf(text, "s.urdf", check=False)


def test_mimic_on_the_chain_is_refused_and_locking_it_works():
    text = PRISMATIC_URDF.replace(
        '<axis xyz="0 1 0"/><limit effort="20" velocity="3"/>',
        '<axis xyz="0 1 0"/><limit effort="20" velocity="3"/><mimic joint="shoulder" multiplier="2"/>',
    )
    with pytest.raises(DescriptionError, match="mimics 'shoulder'.*no joint constraints"):
        robot_from_urdf(text, "m.urdf", check=False)
    robot = robot_from_urdf(text, "m.urdf", check=False, locked={"elbow": 0.3})
    assert robot.joint_names == ("lift", "shoulder")
    full = robot_from_urdf(PRISMATIC_URDF, "s.urdf", check=False)
    q = jnp.array([0.1, 0.2])
    assert max_abs(robot.tool_frame(q) - full.tool_frame(jnp.array([0.1, 0.2, 0.3]))) < TOL


def test_continuous_joint_is_unbounded_in_simulation_checks():
    robot = robot_from_urdf(PRISMATIC_URDF, "s.urdf", check=False)
    lo, hi = np.asarray(robot.joint_limits)[2]
    assert lo == -math.inf and hi == math.inf
