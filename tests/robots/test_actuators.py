"""Actuators as robot data: rotor inertia through the gear, friction, physical-consistency checks."""

import warnings

import jax.numpy as jnp
import numpy as np
import pytest

from _dynamics_helpers import max_abs
from armctl.errors import DescriptionError, DescriptionWarning
from armctl.robots import get_robot, inverse_dynamics, joint_friction, robot_from_dict
from armctl.robots._dynamics import _inverse_dynamics_autodiff

#: agreement of M with Robotics Toolbox and Pinocchio, relative to the largest entry
TOL = 1e-12
N_STATES = 50


def puma_states(n=N_STATES, seed=0):
    robot = get_robot("puma560")
    lo, hi = np.asarray(robot.joint_limits).T
    return robot, np.random.default_rng(seed).uniform(lo, hi, (n, 6))


def test_puma560_mass_matrix_matches_robotics_toolbox():
    """M(q) with J_m G^2 on the diagonal against roboticstoolbox's Puma560 (same parameters)."""
    rtb = pytest.importorskip("roboticstoolbox")
    robot, Q = puma_states()
    reference = rtb.models.DH.Puma560()
    for q in Q:
        M, Mr = np.asarray(robot.mass_matrix(q)), reference.inertia(q)
        assert max_abs(M - Mr) < TOL * max_abs(Mr)
        assert max_abs(np.asarray(robot.tool_frame(q)) - reference.fkine(q).A) < TOL


def test_puma560_rotor_inertia_matches_pinocchio_armature():
    """The same with Pinocchio's armature (an independent implementation) on the exported URDF."""
    pin = pytest.importorskip("pinocchio")
    from armctl.robots import robot_to_urdf

    robot, Q = puma_states(seed=1)
    model = pin.buildModelFromXML(robot_to_urdf(robot))
    model.armature[:] = np.asarray(robot.armature)
    data = model.createData()
    share = []
    for q in Q:
        M, Mp = np.asarray(robot.mass_matrix(q)), pin.crba(model, data, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        assert max_abs(M - Mp) < TOL * max_abs(Mp)
        share.append(np.asarray(robot.armature) / np.diag(M))
    # the reflected rotor inertia is a large part of M's diagonal (a geared arm)
    assert np.max(share) > 0.4


def test_armature_enters_inverse_dynamics_like_the_mass_matrix():
    robot, Q = puma_states(n=1, seed=2)
    q, qd, qdd = jnp.asarray(Q[0]), jnp.full(6, 0.3), jnp.linspace(-1, 1, 6)
    a, b = inverse_dynamics(robot, q, qd, qdd), _inverse_dynamics_autodiff(robot, q, qd, qdd)
    assert max_abs(a - b) < TOL * max_abs(b)


def test_joint_friction_is_the_files():
    robot = get_robot("puma560")
    viscous, coulomb = joint_friction(robot)
    assert float(viscous[0]) == pytest.approx(1.48e-3 * 62.6111**2)
    assert np.all(np.asarray(coulomb) == 0)
    zero_v, _ = joint_friction(get_robot("wam7"))
    assert np.all(np.asarray(zero_v) == 0)


BAD_INERTIA = {
    "name": "tri",
    "joint": [
        {"dh": [0, 0, 0, 0], "mass": 1.0, "inertia": [0.001, 0.001, 0.01, 0, 0, 0]},
        {"dh": [0, 0.3, 0, 0], "mass": 1.0, "cuboid": [0.3, 0.05, 0.05]},
    ],
}


def test_triangle_inequality_warns_with_the_numbers_by_default():
    with pytest.warns(DescriptionWarning, match=r"0\.001 \+ 0\.001 < 0\.01"):
        robot_from_dict(BAD_INERTIA)


def test_triangle_inequality_accept_and_strict():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        robot_from_dict({**BAD_INERTIA, "inertia_check": "accept"})
    with pytest.raises(DescriptionError, match="triangle inequality"):
        robot_from_dict({**BAD_INERTIA, "inertia_check": "strict"})
    with pytest.raises(DescriptionError, match="inertia_check must be one of"):
        robot_from_dict({**BAD_INERTIA, "inertia_check": "maybe"})


@pytest.mark.parametrize(
    ("joint", "message"),
    [
        ({"rotor_inertia": -1e-5}, "rotor_inertia must be non-negative"),
        ({"viscous": "nan"}, "viscous"),
        ({"armature": 0.1, "gear_ratio": 10}, "give 'armature' or"),
        ({"velocity_limit": 0}, "velocity_limit must be positive"),
    ],
)
def test_bad_actuator_keys(joint, message):
    data = {"name": "x", "joint": [{"dh": [0, 0, 0, 0], "mass": 1.0, "cuboid": [0.1] * 3, **joint}]}
    with pytest.raises(DescriptionError, match=message):
        robot_from_dict(data)


def test_actuator_keys_reach_the_robot():
    data = {
        "name": "geared",
        "joint": [
            {
                "dh": [0, 0, 0, 0],
                "mass": 1.0,
                "cuboid": [0.1, 0.1, 0.1],
                "gear_ratio": -50,
                "rotor_inertia": 2e-5,
                "viscous": 0.4,
                "coulomb": 0.2,
                "velocity_limit": 3.0,
            }
        ],
    }
    robot = robot_from_dict(data)
    assert float(robot.armature[0]) == pytest.approx(2e-5 * 2500)
    base = robot_from_dict(
        {
            **data,
            "joint": [{k: v for k, v in data["joint"][0].items() if k in ("dh", "mass", "cuboid")}],
        }
    )
    assert base.armature is None
    q = jnp.zeros(1)
    assert float(robot.mass_matrix(q)[0, 0] - base.mass_matrix(q)[0, 0]) == pytest.approx(0.05)
    assert np.asarray(robot.velocity_limits).tolist() == [3.0]
