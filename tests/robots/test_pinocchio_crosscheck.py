"""Cross-check of M(q), gravity and C(q, qd) qd against Pinocchio (rigid-body formulation).

A Pinocchio model is built from the DHRobot's data with no armctl code involved: one revolute
Z joint per row, its placement from the DH transform at q = 0 (written out below with NumPy),
each body's spatial inertia from its mass, CoM and tensor about the CoM.

* modified DH (Craig): joint i turns about z of frame i and body i is attached to frame i,
  so the placement of joint i in joint i-1's frame is Rx(alpha) Tx(a) Rz(offset) Tz(d)
  (the base transform in front of joint 1);
* standard DH: joint i turns about z of frame i-1, so joint i's frame is frame i-1 turned by
  the offset, and body i sits at X_i = Tz(d_i) Tx(a_i) Rx(alpha_i) in it; the placement of
  joint i+1 in joint i's frame is X_i Rz(offset_{i+1}).

Pinocchio's crba gives M (upper triangle), computeGeneralizedGravity g = dV/dq and
nonLinearEffects C qd + g.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from _dynamics_helpers import configurations, fast_jit, max_abs, velocities
from armctl.robots import coriolis_vector, get_robot, gravity_torque, robot_from_dict

pin = pytest.importorskip("pinocchio")

#: armctl vs Pinocchio, relative to the largest entry of the compared quantity.
TOL_PINOCCHIO = 1e-9
N_STATES = 50


def _rot_x(a):
    c, s = np.cos(a), np.sin(a)
    T = np.eye(4)
    T[1:3, 1:3] = [[c, -s], [s, c]]
    return T


def _rot_z(a):
    c, s = np.cos(a), np.sin(a)
    T = np.eye(4)
    T[0:2, 0:2] = [[c, -s], [s, c]]
    return T


def _trans(x, y, z):
    T = np.eye(4)
    T[:3, 3] = [x, y, z]
    return T


def _se3(T):
    return pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())


def pinocchio_model(robot):
    """A Pinocchio model of a DHRobot, rigid-body inertia."""
    model = pin.Model()
    model.gravity = pin.Motion(np.asarray(robot.gravity, dtype=float), np.zeros(3))
    dh = np.asarray(robot.dh, dtype=float)
    mass = np.asarray(robot.mass, dtype=float)
    com = np.asarray(robot.com, dtype=float)
    inertia = np.asarray(robot.body_inertia(), dtype=float)
    before = np.asarray(robot.base, dtype=float)  # parent joint frame -> this joint's DH frame
    parent = 0
    for i, (alpha, a, d, offset) in enumerate(dh):
        if robot.convention == "modified":
            placement = before @ _rot_x(alpha) @ _trans(a, 0, 0) @ _rot_z(offset) @ _trans(0, 0, d)
            body = np.eye(4)  # body i in joint i's frame
            after = np.eye(4)
        else:
            placement = before @ _rot_z(offset)
            body = _trans(0, 0, d) @ _trans(a, 0, 0) @ _rot_x(alpha)
            after = body
        joint = model.addJoint(parent, pin.JointModelRZ(), _se3(placement), f"joint{i + 1}")
        spatial = pin.Inertia(mass[i], com[i], inertia[i])
        model.appendBodyToJoint(joint, _se3(body).act(spatial), pin.SE3.Identity())
        parent, before = joint, after
    return model


def pinocchio_dynamics(model, Q, QD):
    data = model.createData()
    Ms, gs, cs = [], [], []
    for q, qd in zip(np.asarray(Q), np.asarray(QD)):
        M = np.triu(pin.crba(model, data, q).copy())
        Ms.append(M + np.triu(M, 1).T)
        g = pin.computeGeneralizedGravity(model, data, q).copy()
        gs.append(g)
        cs.append(pin.nonLinearEffects(model, data, q, qd).copy() - g)
    return np.array(Ms), np.array(gs), np.array(cs)


def planar3_standard():
    """planar3 described with standard DH rows: frame i at the end of link i."""
    robot = get_robot("planar3")
    lengths = [0.32, 0.21, 0.21]
    joints = []
    for i, length in enumerate(lengths):
        com = np.asarray(robot.com[i]) - [length, 0, 0]
        I = np.asarray(robot.inertia[i])
        joints.append(
            {
                "dh": [0, length, 0, 0],
                "limits": [-6.2, 6.2],
                "mass": float(robot.mass[i]),
                "com": com.tolist(),
                "inertia": I.tolist(),
            }
        )
    return robot_from_dict(
        {
            "name": "planar3-standard",
            "convention": "standard",
            "gravity": [0, -9.81, 0],
            "joint": joints,
        }
    )


def robot_for(key):
    if key == "planar3-standard":
        return planar3_standard()
    robot = get_robot(key)
    if key == "planar3":  # stand it up, so that gravity is tested too
        robot = robot.replace(gravity=jnp.array([0.0, -9.81, 0.0]))
    return robot.replace(inertia_model="rigid-body")


@pytest.mark.parametrize("key", ["planar3", "pera3", "planar3-standard"])
def test_matches_pinocchio(key):
    robot = robot_for(key)
    Q = configurations(robot, n=N_STATES, seed=50)
    QD = velocities(robot, n=N_STATES, seed=51, scale=2.0)

    def armctl_dynamics(q, qd):
        return robot.mass_matrix(q), gravity_torque(robot, q), coriolis_vector(robot, q, qd)

    M, g, c = (np.asarray(x) for x in fast_jit(jax.vmap(armctl_dynamics))(Q, QD))
    M_pin, g_pin, c_pin = pinocchio_dynamics(pinocchio_model(robot), Q, QD)
    errors = {
        "M": max_abs(M - M_pin) / max_abs(M_pin),
        "gravity": max_abs(g - g_pin) / max_abs(g_pin),
        "C qd": max_abs(c - c_pin) / max_abs(c_pin),
    }
    assert all(v < TOL_PINOCCHIO for v in errors.values()), f"{key}: {errors}"
    assert max_abs(g_pin) > 0.1 and max_abs(c_pin) > 0.01  # nothing compared is trivially zero
