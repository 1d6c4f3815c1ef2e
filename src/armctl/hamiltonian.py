"""The port-Hamiltonian view of a robot (thesis 000 sections 2.3 and 4.1).

Canonical coordinates (q, p) with p = M(q) qd and
``H(q, p) = 1/2 p^T M^-1(q) p + V(q)`` (2.16); the dynamics (2.15) with input
matrix G = I, damping D(q) and passive output y = qd (2.15), so that
``Hdot = -qd^T D qd + y^T u`` (2.18).

The PLvCC transform (2.20)-(2.23): Psi(q) is the lower Cholesky factor of
M^-1(q), ``P = Psi^T p`` (so ``qd = Psi P``), ``Hbar = 1/2 P^T P + V`` and

    qd = Psi P,   Pdot = -Psi^T dV/dq + (J(q, p) - Dbar) P + Psi^T u      (2.21)

with the skew gyroscopic matrix ``J_ij = -p^T [Psi_i, Psi_j]`` (2.23), where
Psi_i is the i-th column of Psi seen as a vector field on q and the Lie bracket
is ``[X, Y] = (dY/dq) X - (dX/dq) Y``, and ``Dbar = Psi^T D Psi``.
Every derivative is by JAX autodiff of the robot's M(q) and V(q).
"""

import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from ._precision import configure_jax as _configure_jax

_configure_jax()  # float64 before any array of this module

from . import _linalg
from .robots import AbstractRobot, gravity_torque, kinetic_energy_gradient


def momentum(robot: AbstractRobot, q, qd) -> Float[Array, " n"]:
    """Generalised momentum p = M(q) qd."""
    return robot.mass_matrix(q) @ qd


def velocity(robot: AbstractRobot, q, p) -> Float[Array, " n"]:
    """Joint velocity qd = M^-1(q) p = dH/dp."""
    return _linalg.solve_spd(robot.mass_matrix(q), p)


def hamiltonian(robot: AbstractRobot, q, p) -> Float[Array, ""]:
    """Total energy H(q, p) = 1/2 p^T M^-1 p + V(q) (2.16), J."""
    return 0.5 * p @ velocity(robot, q, p) + robot.potential_energy(q)


def psi(robot: AbstractRobot, q: Float[Array, " n"]) -> Float[Array, "n n"]:
    """Psi(q): the lower Cholesky factor of M^-1(q), ``Psi Psi^T = M^-1`` (2.20)."""
    return _linalg.cholesky(_linalg.inv_spd(robot.mass_matrix(q)))


def canonical_momentum(robot: AbstractRobot, q, p) -> Float[Array, " n"]:
    """P = Psi^T(q) p (section 2.3.2)."""
    return psi(robot, q).T @ p


def lie_brackets(robot: AbstractRobot, q: Float[Array, " n"]) -> Float[Array, "n n n"]:
    """``B[:, i, j] = [Psi_i, Psi_j](q)`` with ``[X, Y] = (dY/dq) X - (dX/dq) Y``."""
    q = jnp.asarray(q, dtype=float)
    Ps = psi(robot, q)
    dPs = jax.jacfwd(lambda q: psi(robot, q))(q)  # dPs[a, i, k] = d Psi_ai / d q_k
    DY = jnp.einsum("ajk,ki->aij", dPs, Ps)  # (dPsi_j/dq) Psi_i
    return DY - jnp.swapaxes(DY, 1, 2)


def gyroscopic_matrix(robot: AbstractRobot, q, p) -> Float[Array, "n n"]:
    """J(q, p) with ``J_ij = -p^T [Psi_i, Psi_j]`` (2.23); skew-symmetric."""
    return -jnp.einsum("a,aij->ij", p, lie_brackets(robot, q))


def canonical_dynamics(
    robot: AbstractRobot, q, p, u, damping: Float[Array, "n n"] | None = None
) -> tuple[Float[Array, " n"], Float[Array, " n"]]:
    """(qd, pdot) of (2.15)/(2.17): ``pdot = -dH/dq - D qd + u``."""
    M = robot.mass_matrix(q)
    qd = _linalg.solve_spd(M, p)
    # dH/dq at fixed p equals -d/dq (1/2 qd^T M(q) qd) at fixed qd, plus dV/dq.
    dT = kinetic_energy_gradient(robot, q, qd)
    pdot = dT - gravity_torque(robot, q) + u
    if damping is not None:
        pdot = pdot - damping @ qd
    return qd, pdot


def plvcc_dynamics(
    robot: AbstractRobot, q, P, u, damping: Float[Array, "n n"] | None = None
) -> tuple[Float[Array, " n"], Float[Array, " n"]]:
    """(qd, Pdot) in the PLvCC coordinates (2.21)."""
    Ps = psi(robot, q)
    qd = Ps @ P
    p = _linalg.solve_upper(Ps.T, P)
    J = gyroscopic_matrix(robot, q, p)
    Pdot = -Ps.T @ gravity_torque(robot, q) + J @ P + Ps.T @ u
    if damping is not None:
        Pdot = Pdot - Ps.T @ damping @ Ps @ P
    return qd, Pdot


def model_quantities(robot: AbstractRobot, q, qd) -> dict[str, Array]:
    """Every model quantity at (q, qd): M, V, dV/dq, Psi, J(q, p), C(q, qd) qd, the
    end-effector position and rotation and the geometric Jacobian (what ``armctl model``
    prints)."""
    from .robots import (
        coriolis_vector,
        end_effector_position,
        end_effector_rotation,
        jacobian,
    )

    q, qd = jnp.asarray(q, dtype=float), jnp.asarray(qd, dtype=float)
    M = robot.mass_matrix(q)
    p = M @ qd
    return {
        "M": M,
        "V": robot.potential_energy(q),
        "dVdq": gravity_torque(robot, q),
        "Psi": psi(robot, q),
        "J": gyroscopic_matrix(robot, q, p),
        "Cqdot": coriolis_vector(robot, q, qd),
        "ee_position": end_effector_position(robot, q),
        "ee_rotation": end_effector_rotation(robot, q),
        "jacobian": jacobian(robot, q),
    }
