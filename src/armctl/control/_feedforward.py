"""The feed-forward u_d and the gamma term, online, for any number of joints.

From the PLvCC dynamics (000 eq 2.21) evaluated on the desired trajectory with
``P_d = Psi^-1(q_d) qd_d`` and ``p_d = M(q_d) qd_d``:

    u_d = dV/dq(q_d) + gamma,
    gamma = Psi^-T(q_d) [ d/dt(Psi^-1(q_d) qd_d) - J(q_d, p_d) Psi^-1(q_d) qd_d ]   (5.34)

which is (4.9) when J = 0.  ``d/dt`` is a forward-mode derivative along
(q_d, qd_d) -> (qd_d, qdd_d).  The thesis precomputed gamma offline for 5 DoF;
here it is evaluated at every call.

:func:`gamma` is the (5.34) form.  It equals the inverse dynamics without gravity,
``M(q_d) qdd_d + C(q_d, qd_d) qd_d`` (tests compare both with a finite-difference
evaluation of (5.34)); the controllers use that second form,
:func:`gamma_inverse_dynamics`, in their loop because it needs one derivative of M
instead of the derivative of a Cholesky factor of M^-1 (J), which makes the compiled
control step several times smaller for 5 and more joints.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from .. import _linalg
from ..hamiltonian import gyroscopic_matrix, psi
from ..references import JointSample
from ..robots import AbstractRobot, gravity_torque, inertial_torque


def desired_canonical_momentum(robot: AbstractRobot, ref: JointSample) -> Float[Array, " n"]:
    """P_d = Psi^-1(q_d) qd_d."""
    return _linalg.solve_lower(psi(robot, ref.q), ref.qd)


def gamma(robot: AbstractRobot, ref: JointSample) -> Float[Array, " n"]:
    """The gamma term of (5.34) (for J = 0 the second term of (4.9)), N m."""

    def P_of(q, qd):
        return _linalg.solve_lower(psi(robot, q), qd)

    P_d, P_d_dot = jax.jvp(P_of, (ref.q, ref.qd), (ref.qd, ref.qdd))
    Psi_d = psi(robot, ref.q)
    p_d = robot.mass_matrix(ref.q) @ ref.qd
    J = gyroscopic_matrix(robot, ref.q, p_d)
    return _linalg.solve_upper(Psi_d.T, P_d_dot - J @ P_d)


def gamma_inverse_dynamics(robot: AbstractRobot, ref: JointSample) -> Float[Array, " n"]:
    """gamma as ``M(q_d) qdd_d + C(q_d, qd_d) qd_d``: the same torque as (5.34), cheaper, N m.

    One recursive Newton-Euler pass without gravity for DH robots (M and autodiff C qd else).
    """
    return inertial_torque(robot, ref.q, ref.qd, ref.qdd)


def desired_input(robot: AbstractRobot, ref: JointSample) -> Float[Array, " n"]:
    """u_d = dV/dq(q_d) + gamma (4.9)/(5.34), N m."""
    return gravity_torque(robot, ref.q) + gamma(robot, ref)


def canonical_momentum_error(robot: AbstractRobot, q, p, ref: JointSample) -> Float[Array, " n"]:
    """P_tilde = Psi^T(q) p - Psi^-1(q_d) qd_d (section 4.1.3)."""
    return psi(robot, q).T @ p - desired_canonical_momentum(robot, ref)


@eqx.filter_jit
def gamma_bound(robot: AbstractRobot, reference, t: Float[Array, " k"]) -> Float[Array, " n"]:
    """max_t |gamma_i(t)| over the sample times t (000 eq 5.6, 5.42)."""
    g = jax.vmap(lambda s: gamma(robot, reference.sample(s)))(jnp.asarray(t))
    return jnp.max(jnp.abs(g), axis=0)
