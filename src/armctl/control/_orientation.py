"""End-effector orientation: SO(3) potentials, errors and gyroscopic forces (thesis 001 §4.2-4.4).

Notation: ``R(q) = [n, s, a]`` is the tool frame's rotation in the world frame (001 (4.6)),
``Rbar = [nbar, sbar, abar]`` the target, ``omega = J_o(q) qdot`` the tool's angular velocity in
the world frame (001 (2.2)).

* :func:`orientation_error` -- ``e_o = 1/2 (n x nbar + s x sbar + a x abar)`` (4.7); equals
  ``r sin(phi)`` for the relative rotation ``Rbar R^T = exp(phi [r]x)``.
* :func:`so3_potential` -- ``U_o = 1/2 Tr(K_o (I - Rbar^T R))`` (4.9); with ``K_o = gamma I`` it is
  ``gamma (1 - cos phi)``.
* Theorem 4.1 with the sign corrected (notes §0.4): ``grad_q U_o = -gamma J_o^T e_o``, so the
  transpose-Jacobian torque ``-grad_q U_o = +gamma J_o^T e_o`` is (4.8) and drives R to Rbar.
  The thesis's proof ends with ``+gamma J_o^T e_o``; its own second-to-last line equals
  ``(gamma/2) J_o^T sum(nbar x n) = -gamma J_o^T e_o``.  (Checked by autodiff in the tests.)
* :func:`axis_potential` -- ``U_o(a) = gamma/2 (1 - abar^T a)`` (4.23) for one body axis;
  ``grad_q U_o = -(gamma/2) J_o^T (a x abar)``, so the restoring torque is
  ``+(gamma/2) J_o^T (a x abar)``.  The printed single-axis law (4.12) has
  ``gamma J_o^T (abar x a)``: the opposite sign (with it a = abar is a maximum) and twice the
  gain of (4.23).
* :func:`desired_angular_velocity` -- ``omega_bar = (Rbar R^T - I)^vee`` (4.15)/(4.22), the
  antisymmetric part, which equals e_o; :func:`axis_angular_velocity` -- ``omega_bar = a x abar``
  (4.24)/(4.25), which is ``+2 e_o`` of the a-axis alone (the thesis says -2 e_o, notes §0.3).
* :func:`orientation_gyroscopic_force` -- ``F_o = k_o omega x (omega_bar x omega)`` (4.14), the
  cross-product form (the printed matrix form has the opposite sign, notes §0.2); workless:
  ``omega^T F_o = 0`` for every omega_bar.
* :class:`OrientationGyroscopic` -- the joint torque ``J_o^T F_o`` as a gyroscopic term for
  :class:`~armctl.control.WithGyroscopic`; its work ``qdot^T J_o^T F_o = omega^T F_o = 0``.
* :func:`rpy_matrix`, :func:`matrix_rpy` -- roll-pitch-yaw angles, URDF's convention: fixed
  (extrinsic) axes x, then y, then z, ``R = Rz(yaw) Ry(pitch) Rx(roll)``; pitch in
  [-pi/2, pi/2].  :data:`BODY_AXES` names the tool axes (x n, y s, z a).
"""

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, ArrayLike, Float

from .._linalg import vee
from .._types import as_float
from ..errors import InputError
from ..robots import AbstractRobot, tool_kinematics
from ._gyroscopic import AbstractGyroscopicTerm, gyroscopic_force
from ._potentials import AbstractPotential, AbstractTaskMap


def _gain_matrix(K) -> Array:
    K = jnp.asarray(K, dtype=float)
    if K.ndim == 0:
        return K * jnp.eye(3)
    if K.ndim == 1:
        return jnp.diag(K)
    return K


#: |cos(pitch)| below which roll and yaw are not separable (gimbal lock)
_GIMBAL_LOCK = 1e-12
#: The tool's body axes by name: the columns n, s, a of R = [n, s, a] (001 (4.6)).
BODY_AXES = {"x": 0, "y": 1, "z": 2}


# ---------------------------------------------------------------------------
# roll-pitch-yaw
# ---------------------------------------------------------------------------


def rpy_matrix(rpy: Float[ArrayLike, "... 3"]) -> Float[Array, "... 3 3"]:
    """``R = Rz(yaw) Ry(pitch) Rx(roll)`` from ``rpy = (roll, pitch, yaw)``, rad (URDF's rpy)."""
    rpy = jnp.asarray(rpy, dtype=float)
    cr, sr = jnp.cos(rpy[..., 0]), jnp.sin(rpy[..., 0])
    cp, sp = jnp.cos(rpy[..., 1]), jnp.sin(rpy[..., 1])
    cy, sy = jnp.cos(rpy[..., 2]), jnp.sin(rpy[..., 2])
    rows = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    return jnp.stack([jnp.stack(r, axis=-1) for r in rows], axis=-2)


def matrix_rpy(R: Float[ArrayLike, "... 3 3"]) -> Float[Array, "... 3"]:
    """(roll, pitch, yaw), rad, with ``R = Rz(yaw) Ry(pitch) Rx(roll)``; pitch in [-pi/2, pi/2].

    The inverse of :func:`rpy_matrix`.  At pitch = +-pi/2 (gimbal lock) only roll -+ yaw is
    defined: there yaw = 0 and roll carries the whole turn, so ``rpy_matrix`` gives R back.
    """
    R = jnp.asarray(R, dtype=float)
    cp = jnp.hypot(R[..., 0, 0], R[..., 1, 0])
    pitch = jnp.arctan2(-R[..., 2, 0], cp)
    lock = cp < _GIMBAL_LOCK
    roll = jnp.where(
        lock,
        jnp.arctan2(jnp.sign(-R[..., 2, 0]) * R[..., 0, 1], R[..., 1, 1]),
        jnp.arctan2(R[..., 2, 1], R[..., 2, 2]),
    )
    yaw = jnp.where(lock, 0.0, jnp.arctan2(R[..., 1, 0], R[..., 0, 0]))
    return jnp.stack([roll, pitch, yaw], axis=-1)


def pose_matrix(xyz, rpy=(0.0, 0.0, 0.0)) -> Float[Array, "4 4"]:
    """The homogeneous transform ``[rpy_matrix(rpy), xyz; 0, 1]`` (URDF's ``<origin>``)."""
    T = jnp.eye(4).at[:3, :3].set(rpy_matrix(jnp.asarray(rpy, dtype=float)))
    return T.at[:3, 3].set(jnp.asarray(xyz, dtype=float))


# ---------------------------------------------------------------------------
# kinematics
# ---------------------------------------------------------------------------


def tool_rotation(robot: AbstractRobot, q: Float[ArrayLike, " n"]) -> Float[Array, "3 3"]:
    """R(q): the tool frame's rotation in the world frame."""
    return robot.tool_frame(jnp.asarray(q, dtype=float))[:3, :3]


def angular_jacobian(robot: AbstractRobot, q: Float[ArrayLike, " n"]) -> Float[Array, "3 n"]:
    """J_o(q) with ``omega = J_o qdot``: column j is ``vee(dR/dq_j R^T)`` = the axis z_j (2.28)."""
    return tool_kinematics(robot, jnp.asarray(q, dtype=float))[2][3:]


def angular_velocity(robot: AbstractRobot, q, qd) -> Float[Array, "3"]:
    """omega = J_o(q) qdot, from ``Rdot R^T`` (one Jacobian-vector product)."""
    q, qd = jnp.asarray(q, dtype=float), jnp.asarray(qd, dtype=float)
    R, Rdot = jax.jvp(lambda q_: tool_rotation(robot, q_), (q,), (qd,))
    return vee(Rdot @ R.T)


# ---------------------------------------------------------------------------
# errors, potentials, desired angular velocities, forces
# ---------------------------------------------------------------------------


def orientation_error(
    R: Float[ArrayLike, "3 3"], Rbar: Float[ArrayLike, "3 3"]
) -> Float[Array, "3"]:
    """``e_o = 1/2 (n x nbar + s x sbar + a x abar)`` (001 (4.7)); ``r sin(phi)`` of ``Rbar R^T``."""
    R, Rbar = jnp.asarray(R, dtype=float), jnp.asarray(Rbar, dtype=float)
    return 0.5 * jnp.sum(jnp.cross(R.T, Rbar.T), axis=0)


def so3_potential(
    R: Float[ArrayLike, "3 3"], Rbar: Float[ArrayLike, "3 3"], Ko=1.0
) -> Float[Array, ""]:
    """``U_o = 1/2 Tr(K_o (I - Rbar^T R))`` (001 (4.9)); ``K_o`` a scalar, diagonal or 3x3."""
    R, Rbar = jnp.asarray(R, dtype=float), jnp.asarray(Rbar, dtype=float)
    return 0.5 * jnp.trace(_gain_matrix(Ko) @ (jnp.eye(3) - Rbar.T @ R))


def axis_potential(
    a: Float[ArrayLike, "3"], abar: Float[ArrayLike, "3"], gamma=1.0
) -> Float[Array, ""]:
    """``U_o(a) = gamma/2 (1 - abar^T a)`` (001 (4.23))."""
    return 0.5 * jnp.asarray(gamma, dtype=float) * (1.0 - jnp.asarray(abar) @ jnp.asarray(a))


def desired_angular_velocity(
    R: Float[ArrayLike, "3 3"], Rbar: Float[ArrayLike, "3 3"]
) -> Float[Array, "3"]:
    """``omega_bar = (Rbar R^T - I)^vee`` (001 (4.15)/(4.22)), vee of the antisymmetric part."""
    return vee(jnp.asarray(Rbar, dtype=float) @ jnp.asarray(R, dtype=float).T)


def axis_angular_velocity(
    a: Float[ArrayLike, "3"], abar: Float[ArrayLike, "3"]
) -> Float[Array, "3"]:
    """``omega_bar = a x abar`` (001 (4.24)/(4.25)): turns a toward abar."""
    return jnp.cross(jnp.asarray(a, dtype=float), jnp.asarray(abar, dtype=float))


def orientation_gyroscopic_force(k, omega_bar, omega) -> Float[Array, "3"]:
    """``F_o = k omega x (omega_bar x omega)`` (001 (4.14), cross-product form); ``omega^T F_o = 0``."""
    return gyroscopic_force(as_float(k), as_float(omega_bar), as_float(omega))


def tilt_deg(a: Float[ArrayLike, "3"], abar: Float[ArrayLike, "3"]) -> Float[Array, ""]:
    """Angle between a body axis and its target, degrees (001 Figures 4.4, 4.6)."""
    a, abar = jnp.asarray(a, dtype=float), jnp.asarray(abar, dtype=float)
    c = a @ abar / (jnp.linalg.norm(a) * jnp.linalg.norm(abar))
    s = jnp.linalg.norm(jnp.cross(a, abar)) / (jnp.linalg.norm(a) * jnp.linalg.norm(abar))
    return jnp.degrees(jnp.arctan2(s, c))


# ---------------------------------------------------------------------------
# joint-space forms
# ---------------------------------------------------------------------------


def so3_potential_q(robot: AbstractRobot, q, Rbar, Ko=1.0) -> Float[Array, ""]:
    """U_o(R(q)) (001 (4.9)) as a function of the joint positions."""
    return so3_potential(tool_rotation(robot, q), Rbar, Ko)


def axis_potential_q(robot: AbstractRobot, q, abar, gamma=1.0, axis: int = 2) -> Float[Array, ""]:
    """U_o(a(q)) (001 (4.23)); ``axis`` picks the body axis (0 n, 1 s, 2 a)."""
    return axis_potential(tool_rotation(robot, q)[:, axis], abar, gamma)


def orientation_torque(robot: AbstractRobot, q, Rbar, gamma=1.0) -> Float[Array, " n"]:
    """The transpose-Jacobian orientation torque ``gamma J_o^T e_o`` (001 (4.8)) = -grad U_o."""
    q = jnp.asarray(q, dtype=float)
    e = orientation_error(tool_rotation(robot, q), Rbar)
    return jnp.asarray(gamma, dtype=float) * angular_jacobian(robot, q).T @ e


def axis_torque(robot: AbstractRobot, q, abar, gamma=1.0, axis: int = 2) -> Float[Array, " n"]:
    """The single-axis restoring torque ``(gamma/2) J_o^T (a x abar)`` = -grad U_o(a) (4.23).

    (001 (4.12) prints ``gamma J_o^T (abar x a)``: opposite sign, twice the gain.)
    """
    q = jnp.asarray(q, dtype=float)
    a = tool_rotation(robot, q)[:, axis]
    w = jnp.cross(a, jnp.asarray(abar, dtype=float))
    return 0.5 * jnp.asarray(gamma, dtype=float) * angular_jacobian(robot, q).T @ w


class OrientationGyroscopic(AbstractGyroscopicTerm):
    """``tau_g = J_o^T k_o omega x (omega_bar x omega)`` (001 (4.13)-(4.14)).

    ``omega_bar`` from the target rotation, ``(Rbar R^T - I)^vee`` (4.22), when
    ``target_rotation`` is given; otherwise from a body axis, ``a x abar`` (4.24), with
    ``target_axis`` and ``axis`` (0 n, 1 s, 2 a; default a).  Workless:
    ``qdot^T tau_g = omega^T F_o = 0``.
    """

    robot: AbstractRobot
    k: Float[Array, ""] = eqx.field(converter=as_float)
    target_rotation: Float[Array, "3 3"] | None = None
    target_axis: Float[Array, "3"] | None = None
    axis: int = eqx.field(static=True, default=2)

    def __check_init__(self):
        if (self.target_rotation is None) == (self.target_axis is None):
            raise InputError(
                "orientation gyroscopic term: give exactly one of target_rotation, target_axis"
            )

    def desired(self, R: Float[Array, "3 3"]) -> Float[Array, "3"]:
        """omega_bar at orientation R."""
        if self.target_rotation is not None:
            return desired_angular_velocity(R, self.target_rotation)
        assert self.target_axis is not None
        return axis_angular_velocity(R[:, self.axis], self.target_axis)

    def force(self, q, qd) -> Float[Array, "3"]:
        """F_o at (q, qdot)."""
        _, R, J = tool_kinematics(self.robot, jnp.asarray(q, dtype=float))
        return self._force(R, J[3:], qd)

    def _force(self, R, Jo, qd):
        omega = Jo @ jnp.asarray(qd, dtype=float)
        return orientation_gyroscopic_force(self.k, self.desired(R), omega)

    def torque(self, t, q, qd):
        # R, J_o and omega = J_o qdot from one kinematics pass
        _, R, J = tool_kinematics(self.robot, jnp.asarray(q, dtype=float))
        return J[3:].T @ self._force(R, J[3:], qd)


# ---------------------------------------------------------------------------
# pose task and potential for TransposeJacobian (001 (4.11), (4.12) corrected)
# ---------------------------------------------------------------------------


class Pose3D(AbstractTaskMap):
    """The tool pose as 12 task coordinates ``x = (p, R[0, :], R[1, :], R[2, :])`` (m, 1).

    With :class:`PosePotential`, :class:`~armctl.control.TransposeJacobian` gives the
    position-and-orientation law (001 (4.11)): ``-J^T dU/dx`` is ``-grad_q U(p(q), R(q))``.
    """

    @property
    def dim(self) -> int:
        return 12

    def __call__(self, robot, q):
        T = robot.tool_frame(q)
        return jnp.concatenate([T[:3, 3], T[:3, :3].reshape(9)])

    def value_and_jacobian(self, robot, q):
        """x(q) and J(q) from one kinematics pass: ``dR/dq_j = [z_j]x R`` (geometric)."""
        p, R, J = tool_kinematics(robot, jnp.asarray(q, dtype=float))
        Jw = J[3:]  # (3, n): the joint axes z_j (zero for joints that do not move the tool)
        # d R[a, b] / d q_j = (z_j x R[:, b])[a]
        zx = [
            [Jw[1] * R[2, b] - Jw[2] * R[1, b] for b in range(3)],
            [Jw[2] * R[0, b] - Jw[0] * R[2, b] for b in range(3)],
            [Jw[0] * R[1, b] - Jw[1] * R[0, b] for b in range(3)],
        ]
        dR = jnp.stack([zx[a][b] for a in range(3) for b in range(3)])
        return jnp.concatenate([p, R.reshape(9)]), jnp.concatenate([J[:3], dR], axis=0)


class PosePotential(AbstractPotential):
    """``U(x) = U_p(p) + U_o(R)`` on :class:`Pose3D` coordinates.

    ``position``: any 3-D potential (quadratic (3.2) or log-cosh (3.6)).  Orientation: the full
    (4.9) with ``target_rotation`` and ``Ko``, or the single axis (4.23) with ``target_axis``,
    ``gamma`` and ``axis`` (0 n, 1 s, 2 a).
    """

    position: AbstractPotential
    target_rotation: Float[Array, "3 3"] | None = None
    Ko: Float[Array, "3 3"] = eqx.field(default=1.0, converter=_gain_matrix)
    target_axis: Float[Array, "3"] | None = None
    gamma: Float[Array, ""] = eqx.field(default=1.0, converter=as_float)
    axis: int = eqx.field(static=True, default=2)

    def __check_init__(self):
        if (self.target_rotation is None) == (self.target_axis is None):
            raise InputError("pose potential: give exactly one of target_rotation, target_axis")

    def __call__(self, x):
        R = x[3:12].reshape(3, 3)
        if self.target_rotation is not None:
            U_o = so3_potential(R, self.target_rotation, self.Ko)
        else:
            assert self.target_axis is not None
            U_o = axis_potential(R[:, self.axis], self.target_axis, self.gamma)
        return self.position(x[:3]) + U_o
