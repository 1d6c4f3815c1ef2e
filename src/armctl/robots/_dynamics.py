"""Quantities derived from any :class:`AbstractRobot` by autodiff.

Euler-Lagrange view (001 section 2.1.2): ``M(q) qdd + C(q, qd) qd + N(q) = tau``
with ``N = dV/dq`` and C from the Christoffel symbols of M.
"""

import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from .. import _linalg
from ._robot import AbstractRobot


def end_effector_position(robot: AbstractRobot, q: Float[Array, " n"]) -> Float[Array, "3"]:
    """End-effector position in the world frame, m."""
    return robot.tool_frame(q)[:3, 3]


def end_effector_rotation(robot: AbstractRobot, q: Float[Array, " n"]) -> Float[Array, "3 3"]:
    """End-effector orientation (rotation matrix) in the world frame."""
    return robot.tool_frame(q)[:3, :3]


def _frame_of(robot: AbstractRobot, q, frame: int | None):
    return robot.tool_frame(q) if frame is None else robot.link_frames(q)[frame]


def jacobian(
    robot: AbstractRobot, q: Float[Array, " n"], frame: int | None = None
) -> Float[Array, "6 n"]:
    """Geometric Jacobian ``[Jv; Jw]`` of a frame's origin (000 eq 2.28).

    ``frame=None`` is the end effector, an integer k the joint frame k (0-based).
    Rows 0-2 map qd to the origin's linear velocity, rows 3-5 to the angular
    velocity, both in world coordinates.
    """
    q = jnp.asarray(q)

    def pose(q):
        T = _frame_of(robot, q, frame)
        return T[:3, :3], T[:3, 3]

    R, _ = pose(q)
    dR, do = jax.jacfwd(pose)(q)  # (3,3,n), (3,n)
    W = jnp.einsum("ikj,lk->ilj", dR, R)
    Jw = 0.5 * jnp.stack([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
    return jnp.concatenate([do, Jw], axis=0)


def gravity_torque(robot: AbstractRobot, q: Float[Array, " n"]) -> Float[Array, " n"]:
    """N(q) = dV/dq (000 eq 2.34, 3.4), N m."""
    return jax.grad(robot.potential_energy)(jnp.asarray(q, dtype=float))


def mass_matrix_derivative(robot: AbstractRobot, q: Float[Array, " n"]) -> Float[Array, "n n n"]:
    """``dM[i, j, k] = d M_ij / d q_k``."""
    return jax.jacfwd(robot.mass_matrix)(jnp.asarray(q, dtype=float))


def christoffel(robot: AbstractRobot, q: Float[Array, " n"]) -> Float[Array, "n n n"]:
    """Christoffel symbols ``c[i, j, k] = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i)``."""
    dM = mass_matrix_derivative(robot, q)  # dM[i, j, k] = dM_ij / dq_k
    return 0.5 * (dM + jnp.einsum("ikj->ijk", dM) - jnp.einsum("jki->ijk", dM))


def coriolis_matrix(
    robot: AbstractRobot, q: Float[Array, " n"], qd: Float[Array, " n"]
) -> Float[Array, "n n"]:
    """C(q, qd) with ``C_ij = sum_k c_ijk qd_k`` (001 section 2.1.2); Mdot - 2C is skew."""
    return jnp.einsum("ijk,k->ij", christoffel(robot, q), jnp.asarray(qd, dtype=float))


def coriolis_vector(
    robot: AbstractRobot, q: Float[Array, " n"], qd: Float[Array, " n"]
) -> Float[Array, " n"]:
    """C(q, qd) qd = Mdot qd - 1/2 d/dq (qd^T M qd), without forming C."""
    q, qd = jnp.asarray(q, dtype=float), jnp.asarray(qd, dtype=float)
    _, Mdot_qd = jax.jvp(lambda q: robot.mass_matrix(q) @ qd, (q,), (qd,))
    dT = jax.grad(lambda q: 0.5 * qd @ robot.mass_matrix(q) @ qd)(q)
    return Mdot_qd - dT


def kinetic_energy(robot: AbstractRobot, q, qd) -> Float[Array, ""]:
    """T = 1/2 qd^T M(q) qd, J."""
    return 0.5 * qd @ robot.mass_matrix(q) @ qd


def forward_dynamics(
    robot: AbstractRobot, q: Float[Array, " n"], qd: Float[Array, " n"], tau: Float[Array, " n"]
) -> Float[Array, " n"]:
    """Joint accelerations ``qdd = M^-1 (tau - C qd - N)``, rad/s^2."""
    rhs = tau - coriolis_vector(robot, q, qd) - gravity_torque(robot, q)
    return _linalg.solve_spd(robot.mass_matrix(q), rhs)


def inverse_dynamics(robot: AbstractRobot, q, qd, qdd) -> Float[Array, " n"]:
    """Joint torques ``tau = M qdd + C qd + N``, N m."""
    return robot.mass_matrix(q) @ qdd + coriolis_vector(robot, q, qd) + gravity_torque(robot, q)
