"""Orientation potentials, errors and gyroscopic forces of thesis 001 §4.2-4.4 on the 7-DoF WAM.

Theorem 4.1 with the sign corrected: grad_q 1/2 Tr(gamma (I - Rbar^T R(q))) = -gamma J_o^T e_o,
by reverse-mode autodiff of the potential against J_o (forward-mode) and e_o (4.7).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from _dynamics_helpers import configurations, fast_jit, max_abs, velocities
from armctl.control._orientation import (
    OrientationGyroscopic,
    angular_jacobian,
    angular_velocity,
    axis_angular_velocity,
    axis_potential_q,
    axis_torque,
    desired_angular_velocity,
    orientation_error,
    orientation_gyroscopic_force,
    orientation_torque,
    so3_potential,
    so3_potential_q,
    tilt_deg,
    tool_rotation,
)
from armctl.errors import InputError
from armctl.robots import get_robot
from helpers import ALGEBRAIC

N = 25


def rotation(axis, angle):
    """Rodrigues: exp(angle [axis]x)."""
    r = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def random_rotations(n, seed):
    rng = np.random.default_rng(seed)
    return jnp.asarray([rotation(rng.normal(size=3), rng.uniform(0, np.pi)) for _ in range(n)])


@pytest.fixture(scope="module")
def wam7():
    return get_robot("wam7")


@pytest.fixture(scope="module")
def states(wam7):
    Q = configurations(wam7, n=N, seed=40)
    QD = velocities(wam7, n=N, seed=41, scale=1.5)
    return Q, QD, random_rotations(N, 42)


def test_error_is_r_sin_phi_and_potential_is_one_minus_cos():
    rng = np.random.default_rng(0)
    for _ in range(20):
        R = rotation(rng.normal(size=3), rng.uniform(0, np.pi))
        r, phi = rng.normal(size=3), rng.uniform(0, np.pi)
        r /= np.linalg.norm(r)
        Rbar = rotation(r, phi) @ R  # Rbar R^T = exp(phi [r]x)
        assert max_abs(orientation_error(R, Rbar) - r * np.sin(phi)) < ALGEBRAIC
        assert (
            max_abs(desired_angular_velocity(R, Rbar) - r * np.sin(phi)) < ALGEBRAIC
        )  # (4.22) = e_o
        gamma = 2.5
        assert abs(so3_potential(R, Rbar, gamma) - gamma * (1 - np.cos(phi))) < ALGEBRAIC
        assert abs(so3_potential(R, R, np.diag([1.0, 2.0, 3.0]))) < ALGEBRAIC


def test_theorem_4_1_gradient_is_minus_gamma_Jo_T_eo(wam7, states):
    Q, _, Rbars = states
    gamma = 1.7

    def both(q, Rbar):
        grad = jax.grad(lambda q_: so3_potential_q(wam7, q_, Rbar, gamma))(q)
        e = orientation_error(tool_rotation(wam7, q), Rbar)
        return (
            grad,
            gamma * angular_jacobian(wam7, q).T @ e,
            orientation_torque(wam7, q, Rbar, gamma),
        )

    grad, gJe, tau = (np.asarray(x) for x in fast_jit(jax.vmap(both))(Q, Rbars))
    scale = max_abs(grad)
    assert scale > 0.1
    assert max_abs(grad + gJe) < ALGEBRAIC * scale  # grad U_o = -gamma J_o^T e_o
    assert max_abs(grad - gJe) > 0.1 * scale  # the printed +gamma J_o^T e_o is wrong
    assert max_abs(tau + grad) < ALGEBRAIC * scale  # (4.8)'s torque is -grad U_o


def test_single_axis_gradient_and_the_printed_sign_of_4_12(wam7, states):
    Q, _, Rbars = states
    gamma = 1.0
    abars = Rbars[:, :, 2]

    def both(q, abar):
        grad = jax.grad(lambda q_: axis_potential_q(wam7, q_, abar, gamma))(q)
        a = tool_rotation(wam7, q)[:, 2]
        printed = gamma * angular_jacobian(wam7, q).T @ jnp.cross(abar, a)  # (4.12) as printed
        return grad, axis_torque(wam7, q, abar, gamma), printed

    grad, tau, printed = (np.asarray(x) for x in fast_jit(jax.vmap(both))(Q, abars))
    assert max_abs(tau + grad) < ALGEBRAIC * max_abs(grad)
    # the printed torque climbs the potential (4.23): its power against -grad U is negative
    assert np.all(np.einsum("bi,bi->b", printed, -grad) <= 1e-15)
    assert max_abs(printed - (-2 * tau)) < ALGEBRAIC * max_abs(printed)


def test_axis_angular_velocity_is_plus_two_e_o_of_one_axis():
    rng = np.random.default_rng(3)
    for _ in range(10):
        a, abar = rng.normal(size=3), rng.normal(size=3)
        a, abar = a / np.linalg.norm(a), abar / np.linalg.norm(abar)
        e_single = 0.5 * np.cross(a, abar)
        assert max_abs(axis_angular_velocity(a, abar) - 2 * e_single) < ALGEBRAIC
    assert abs(tilt_deg(jnp.array([0.0, 0, 1]), jnp.array([0.0, 1, 1])) - 45.0) < 1e-12


def test_angular_jacobian_matches_rdot(wam7, states):
    Q, QD, _ = states

    def both(q, qd):
        return angular_jacobian(wam7, q) @ qd, angular_velocity(wam7, q, qd)

    a, b = (np.asarray(x) for x in fast_jit(jax.vmap(both))(Q, QD))
    assert max_abs(a - b) < ALGEBRAIC * max_abs(a)


@pytest.mark.parametrize("mode", ["rotation", "axis"])
def test_gyroscopic_orientation_force_is_workless(wam7, states, mode):
    Q, QD, Rbars = states
    k = 10.0

    def work(q, qd, Rbar):
        if mode == "rotation":
            term = OrientationGyroscopic(wam7, k, target_rotation=Rbar)
        else:
            term = OrientationGyroscopic(wam7, k, target_axis=Rbar[:, 2])
        tau = term.torque(0.0, q, qd)
        F = term.force(q, qd)
        omega = angular_velocity(wam7, q, qd)
        return qd @ tau, omega @ F, jnp.linalg.norm(tau) * jnp.linalg.norm(qd)

    joint_work, task_work, scale = (np.asarray(x) for x in fast_jit(jax.vmap(work))(Q, QD, Rbars))
    assert np.min(scale) > 0
    assert max_abs(joint_work) < ALGEBRAIC * max_abs(scale)
    assert max_abs(task_work) < ALGEBRAIC * max_abs(scale)


def test_gyroscopic_force_turns_omega_toward_omega_bar():
    """k w x (wbar x w): w = x, wbar = y gives +y (the printed matrix form gives -y)."""
    F = orientation_gyroscopic_force(1.0, jnp.array([0.0, 1, 0]), jnp.array([1.0, 0, 0]))
    assert np.allclose(np.asarray(F), [0, 1, 0])


def test_term_needs_exactly_one_target(wam7):
    with pytest.raises(InputError, match="exactly one"):
        OrientationGyroscopic(wam7, 1.0)


def test_pose_transpose_jacobian_is_4_11_with_4_8(wam7, states):
    """TransposeJacobian(Pose3D, PosePotential) = N + J_p^T K_p (xbar - x) + gamma J_o^T e_o
    - C_d qdot (001 (4.11) with (4.9) and (4.8)); single axis: + (gamma/2) J_o^T (a x abar)."""
    from armctl.control import QuadraticPotential, StateMeasurement, TransposeJacobian
    from armctl.control._orientation import Pose3D, PosePotential
    from armctl.robots import gravity_torque, jacobian

    Q, QD, Rbars = states
    xbar = jnp.array([-0.5, -0.5, 0.2])
    Cd = jnp.diag(jnp.array([2.5, 2.5, 0.5, 0.5, 0.1, 0.1, 0.1]))
    gamma = 1.3

    def both(q, qd, Rbar):
        position = QuadraticPotential(xbar, 10.0)
        full = TransposeJacobian(
            wam7, PosePotential(position, target_rotation=Rbar, Ko=gamma), Cd, task=Pose3D()
        )
        single = TransposeJacobian(
            wam7, PosePotential(position, target_axis=Rbar[:, 2], gamma=gamma), Cd, task=Pose3D()
        )
        m = StateMeasurement(q, qd)
        Jp = jacobian(wam7, q)[:3]
        x = wam7.tool_frame(q)[:3, 3]
        common = gravity_torque(wam7, q) + Jp.T @ (10.0 * (xbar - x)) - Cd @ qd
        return (
            full(0.0, m, None, None)[0] - (common + orientation_torque(wam7, q, Rbar, gamma)),
            single(0.0, m, None, None)[0] - (common + axis_torque(wam7, q, Rbar[:, 2], gamma)),
            common,
        )

    d_full, d_single, common = (np.asarray(x) for x in fast_jit(jax.vmap(both))(Q, QD, Rbars))
    assert max_abs(d_full) < ALGEBRAIC * max_abs(common)
    assert max_abs(d_single) < ALGEBRAIC * max_abs(common)


def test_rpy_matrix_is_a_rotation_and_composes_like_urdf():
    """rpy_matrix: orthonormal, det +1, batched; R = Rz(yaw) Ry(pitch) Rx(roll) by Rodrigues."""
    from armctl.control._orientation import matrix_rpy, pose_matrix, rpy_matrix

    rng = np.random.default_rng(11)
    rpy = rng.uniform(-1.5, 1.5, size=(8, 3))
    R = np.asarray(rpy_matrix(jnp.asarray(rpy)))
    assert R.shape == (8, 3, 3)
    assert max_abs(np.einsum("bji,bjk->bik", R, R) - np.eye(3)) < ALGEBRAIC
    assert max_abs(np.linalg.det(R) - 1.0) < ALGEBRAIC
    for (r, p, y), Ri in zip(rpy, R):
        expect = rotation([0, 0, 1], y) @ rotation([0, 1, 0], p) @ rotation([1, 0, 0], r)
        assert max_abs(Ri - expect) < ALGEBRAIC
    assert max_abs(np.asarray(matrix_rpy(R)) - rpy) < ALGEBRAIC
    T = np.asarray(pose_matrix([0.1, 0.2, 0.3], rpy[0]))
    assert max_abs(T[:3, :3] - R[0]) < ALGEBRAIC and max_abs(T[3] - [0, 0, 0, 1]) == 0
