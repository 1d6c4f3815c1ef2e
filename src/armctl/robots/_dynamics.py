"""Quantities derived from any :class:`AbstractRobot`: recursive for serial chains, else autodiff.

Euler-Lagrange view (001 section 2.1.2): ``M(q) qdd + C(q, qd) qd + N(q) = tau``
with ``N = dV/dq`` and C from the Christoffel symbols of M.

For a :class:`DHRobot` or a :class:`ChainRobot` (for a DH robot either inertia model: the
``thesis`` model of 000 eq 2.30 is the rigid-body model with the inertia tensor
``diag(0, 0, I_zz)`` of eq 2.29, which is how :meth:`DHRobot.body_inertia` states it and :meth:`DHRobot.mass_matrix` uses it) the
torques ``C qd``, ``N``, ``M qdd + C qd (+ N)``, the derivative ``dT/dq`` of the kinetic
energy at fixed qd and the Jacobians come from one forward pass over the joints in explicit
3-vector arithmetic (the recursive Newton-Euler algorithm, RNEA, in world-frame spatial
vectors, Featherstone 2008 ch. 5) and the geometric Jacobian formula (000 eq 2.28).  Every
other robot (e.g. the printed PERA-3 model, whose M and V are given expressions) uses the
autodiff definitions, which stay available as ``_*_autodiff`` and against which the tests
check the recursive forms.  The Christoffel symbols and C(q, qd) itself are always by
autodiff of M(q): they are the definition.

Notation of the recursion (all in world coordinates, about the world origin): joint j has unit
axis z_j through the point o_j and the twist ``S_j = (z_j, o_j x z_j)`` (revolute) or
``(0, z_j)`` (prismatic); a reflected rotor inertia (armature) adds ``armature_j qdd_j`` to
``tau_j``, as it adds to M's diagonal; body b moves with the
twist ``V_b = (omega_b, nu_b) = sum_{j<=b} S_j qd_j`` (nu_b: the velocity of the body point at
the origin) and the spatial acceleration ``A_b = sum_{j<=b} S_j qdd_j + V_j x S_j qd_j``.
"""

import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from .. import _linalg
from ._chain import ChainRobot
from ._kinematics import _compose_arrays, chain_arrays
from ._robot import AbstractRobot, DHRobot

# ---------------------------------------------------------------------------
# the recursion, vectorised over the joints: (n, 3) arrays, prefix and suffix sums
# ---------------------------------------------------------------------------


def _cross(a, b):
    """Cross product of 3-vectors held as component lists (each an (n,) array or a scalar)."""
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def _sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def _scale(a, k):
    return [a[0] * k, a[1] * k, a[2] * k]


def _matvec(A, v):
    """``A v`` for a 3x3 component list A (entries (n,) arrays) and a component list v."""
    return [A[i][0] * v[0] + A[i][1] * v[1] + A[i][2] * v[2] for i in range(3)]


def _prefix(x):
    """``sum_{j<=k} x_j`` along the joints (the last axis), unrolled (n is static and small)."""
    acc, out = x[..., 0], [x[..., 0]]
    for j in range(1, x.shape[-1]):
        acc = acc + x[..., j]
        out.append(acc)
    return jnp.stack(out, axis=-1)


def _suffix(x):
    """``sum_{j>=k} x_j`` along the joints (the last axis), unrolled."""
    n = x.shape[-1]
    acc, out = x[..., n - 1], [x[..., n - 1]]
    for j in reversed(range(n - 1)):
        acc = acc + x[..., j]
        out.append(acc)
    return jnp.stack(out[::-1], axis=-1)


class _Chain:
    """One forward-kinematics pass of a DH robot, as per-joint component arrays.

    Every 3-vector is a list of three (n,) arrays (x, y, z components over the joints),
    every 3x3 matrix a nested list of (n,) arrays: elementwise arithmetic only.  ``z, o``:
    axis and point of joint j (0-based); ``sw, sv``: its unit twist about the world origin,
    ``(z, o x z)`` for a revolute and ``(0, z)`` for a prismatic joint; ``c``, ``I``: centre of
    mass and inertia tensor about it (world axes) of body j (attached to frame j + 1).
    """

    def __init__(self, robot, q):
        q = jnp.asarray(q, dtype=float)
        self.robot = robot
        self.n = n = robot.n
        if isinstance(robot, ChainRobot):
            Rf, pf, z, o = robot.chain_arrays(q)
            sw, sv = robot.twist_axes(z, o)
            self.z = [z[:, i] for i in range(3)]
            self.o = [o[:, i] for i in range(3)]
            self.sw = [sw[:, i] for i in range(3)]
            self.sv = [sv[:, i] for i in range(3)]
            self.general = True
        else:
            Rf, pf = chain_arrays(robot.dh, q, robot.convention, robot.base)
            k = slice(1, None) if robot.convention == "modified" else slice(0, n)
            self.z = [Rf[k, i, 2] for i in range(3)]
            self.o = [pf[k, i] for i in range(3)]
            self.sw, self.sv = self.z, _cross(self.o, self.z)
            self.general = False
        self.Rf, self.pf = Rf, pf
        R = [[Rf[1:, i, j] for j in range(3)] for i in range(3)]
        p = [pf[1:, i] for i in range(3)]
        com = [robot.com[:, i] for i in range(3)]
        self.c = _add(_matvec(R, com), p)
        Ib = robot.body_inertia()
        Ib_ = [[Ib[:, i, j] for j in range(3)] for i in range(3)]
        # I_world = R I R^T entry by entry
        RI = [[sum(R[i][k] * Ib_[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
        self.I = [[sum(RI[i][k] * R[j][k] for k in range(3)) for j in range(3)] for i in range(3)]

    def tool(self):
        """Rotation (3, 3) and position (3,) of the tool frame."""
        T = self.robot.tool
        return _compose_arrays(self.Rf[-1], self.pf[-1], T[:3, :3], T[:3, 3])

    def frame_origin(self, k: int):
        return self.pf[k]


def _twists(ch: _Chain, qd):
    """Body twists (omega, nu) and ``Sdot_j = V_j x S_j`` (angular, linear), per joint."""
    w = [_prefix(ch.sw[i] * qd) for i in range(3)]
    nu = [_prefix(ch.sv[i] * qd) for i in range(3)]
    sd_w = _cross(w, ch.sw)
    sd_v = _add(_cross(w, ch.sv), _cross(nu, ch.sw))
    return w, nu, sd_w, sd_v


def _project(ch: _Chain, F, Mu):
    """Joint torques ``S_k^T`` (suffix sums of the body wrenches about the origin)."""
    return _dot(ch.sw, [_suffix(m) for m in Mu]) + _dot(ch.sv, [_suffix(f) for f in F])


def _rnea(ch: _Chain, qd, qdd, with_gravity: bool, with_velocity: bool, with_accel: bool):
    """Joint torques of the recursive Newton-Euler algorithm (world-frame spatial vectors)."""
    robot = ch.robot
    wd_terms: list = [0.0, 0.0, 0.0]
    nud_terms: list = [0.0, 0.0, 0.0]
    if with_velocity:
        w, nu, sd_w, sd_v = _twists(ch, qd)
        wd_terms = _add(wd_terms, _scale(sd_w, qd))
        nud_terms = _add(nud_terms, _scale(sd_v, qd))
    if with_accel:
        wd_terms = _add(wd_terms, _scale(ch.sw, qdd))
        nud_terms = _add(nud_terms, _scale(ch.sv, qdd))
    wd = [_prefix(x) for x in wd_terms]
    nud = [_prefix(x) for x in nud_terms]
    if with_gravity:
        nud = [nud[i] - robot.gravity[i] for i in range(3)]
    a_c = _add(nud, _cross(wd, ch.c))
    n_c = _matvec(ch.I, wd)
    if with_velocity:
        v_c = _add(nu, _cross(w, ch.c))
        a_c = _add(a_c, _cross(w, v_c))
        n_c = _add(n_c, _cross(w, _matvec(ch.I, w)))
    F = _scale(a_c, robot.mass)
    tau = _project(ch, F, _add(n_c, _cross(ch.c, F)))
    armature = _armature(robot)
    if with_accel and armature is not None:
        tau = tau + armature * qdd
    return tau


def _dT_dq(ch: _Chain, qd):
    """``dT/dq`` at fixed qd: ``Sdot_k^T h_k`` with h_k the momentum of the bodies k.. n.

    Turning joint k by dq rotates the bodies outboard of it about the axis of joint k; the
    kinetic energy then changes by ``(V_k x S_k)^T h_k dq`` with h_k their total momentum
    (linear L and angular K about the world origin), checked against autodiff in the tests.
    """
    w, nu, sd_w, sd_v = _twists(ch, qd)
    L = _scale(_add(nu, _cross(w, ch.c)), ch.robot.mass)
    K = _add(_matvec(ch.I, w), _cross(ch.c, L))
    return _dot(sd_w, [_suffix(k) for k in K]) + _dot(sd_v, [_suffix(x) for x in L])


def _gravity_rnea(ch: _Chain):
    """N(q): the RNEA with qd = qdd = 0 (the weights' moments about the joint axes)."""
    F = [-ch.robot.mass * ch.robot.gravity[i] for i in range(3)]
    return _project(ch, F, _cross(ch.c, F))


def _geometric_jacobian(ch: _Chain, point, upto: int):
    """[Jv; Jw] of a point moved by joints 0..upto-1 (000 eq 2.28), (6, n)."""
    if ch.general:  # Sv + Sw x p: the velocity of the point under each unit twist
        Jv = _add(ch.sv, _cross(ch.sw, [point[i] for i in range(3)]))
    else:
        Jv = _cross(ch.z, _sub([point[i] for i in range(3)], ch.o))
    J = jnp.stack(Jv + ch.sw, axis=-2)
    if upto < ch.n:
        J = J * jnp.broadcast_to(jnp.arange(ch.n) < upto, J.shape).astype(J.dtype)
    return J


def _armature(robot) -> Float[Array, " n"] | None:
    """The reflected rotor inertias ``J_m G^2`` on M's diagonal, or None where there are none."""
    return robot.armature_of


def _recursive(robot: AbstractRobot) -> bool:
    """Does ``robot`` have the data of the recursive pass (a DH or a general serial chain)?"""
    return isinstance(robot, (DHRobot, ChainRobot))


def _dh_of(robot: AbstractRobot) -> DHRobot | ChainRobot | None:
    """The chain whose kinematics ``robot`` has (itself, or a printed model's), else None."""
    if _recursive(robot):
        return robot  # type: ignore[return-value]
    kin = robot.kinematic_chain
    return kin if isinstance(kin, (DHRobot, ChainRobot)) else None


# ---------------------------------------------------------------------------
# public kernels
# ---------------------------------------------------------------------------


def end_effector_position(robot: AbstractRobot, q: Float[Array, " n"]) -> Float[Array, "3"]:
    """End-effector position in the world frame, m."""
    return robot.tool_frame(q)[:3, 3]


def end_effector_rotation(robot: AbstractRobot, q: Float[Array, " n"]) -> Float[Array, "3 3"]:
    """End-effector orientation (rotation matrix) in the world frame."""
    return robot.tool_frame(q)[:3, :3]


def _frame_of(robot: AbstractRobot, q, frame: int | None):
    return robot.tool_frame(q) if frame is None else robot.link_frames(q)[frame]


def tool_kinematics(robot: AbstractRobot, q: Float[Array, " n"]):
    """``(p, R, J)``: tool position, rotation and geometric Jacobian ``[Jv; Jw]`` from one pass."""
    dh = _dh_of(robot)
    q = jnp.asarray(q, dtype=float)
    if dh is None:
        T = robot.tool_frame(q)
        return T[:3, 3], T[:3, :3], _jacobian_autodiff(robot, q)
    ch = _Chain(dh, q)
    R, p = ch.tool()
    return p, R, _geometric_jacobian(ch, p, ch.n)


def jacobian(
    robot: AbstractRobot, q: Float[Array, " n"], frame: int | None = None
) -> Float[Array, "6 n"]:
    """Geometric Jacobian ``[Jv; Jw]`` of a frame's origin (000 eq 2.28).

    ``frame=None`` is the end effector, an integer k the joint frame k (0-based).
    Rows 0-2 map qd to the origin's linear velocity, rows 3-5 to the angular
    velocity, both in world coordinates.  Column j is ``[z_j x (o - o_j); z_j]`` for the
    joints that move the frame, from the joint axes of one forward-kinematics pass.
    """
    dh = _dh_of(robot)
    if dh is None:
        return _jacobian_autodiff(robot, q, frame)
    ch = _Chain(dh, q)
    if frame is None:
        point, upto = ch.tool()[1], ch.n
    else:
        k = frame % ch.n
        point, upto = ch.frame_origin(k + 1), k + 1
    return _geometric_jacobian(ch, point, upto)


def _jacobian_autodiff(
    robot: AbstractRobot, q: Float[Array, " n"], frame: int | None = None
) -> Float[Array, "6 n"]:
    """:func:`jacobian` by forward-mode autodiff of the frame (the definition)."""
    q = jnp.asarray(q, dtype=float)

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
    if _recursive(robot):
        return _gravity_rnea(_Chain(robot, q))
    return _gravity_torque_autodiff(robot, q)


def _gravity_torque_autodiff(robot: AbstractRobot, q: Float[Array, " n"]) -> Float[Array, " n"]:
    """:func:`gravity_torque` as the gradient of V(q) (the definition)."""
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
    """C(q, qd) qd: the RNEA with qdd = 0 and no gravity (DH robots), N m."""
    if _recursive(robot):
        qd = jnp.asarray(qd, dtype=float)
        return _rnea(_Chain(robot, q), qd, None, False, True, False)
    return _coriolis_vector_autodiff(robot, q, qd)


def _coriolis_vector_autodiff(
    robot: AbstractRobot, q: Float[Array, " n"], qd: Float[Array, " n"]
) -> Float[Array, " n"]:
    """C(q, qd) qd = Mdot qd - 1/2 d/dq (qd^T M qd), without forming C (the definition)."""
    q, qd = jnp.asarray(q, dtype=float), jnp.asarray(qd, dtype=float)
    _, Mdot_qd = jax.jvp(lambda q: robot.mass_matrix(q) @ qd, (q,), (qd,))
    dT = jax.grad(lambda q: 0.5 * qd @ robot.mass_matrix(q) @ qd)(q)
    return Mdot_qd - dT


def kinetic_energy_gradient(
    robot: AbstractRobot, q: Float[Array, " n"], qd: Float[Array, " n"]
) -> Float[Array, " n"]:
    """``d/dq (1/2 qd^T M(q) qd)`` at fixed qd (= -dH/dq at fixed p, without V), N m."""
    qd = jnp.asarray(qd, dtype=float)
    if _recursive(robot):
        return _dT_dq(_Chain(robot, q), qd)
    return _kinetic_energy_gradient_autodiff(robot, q, qd)


def _kinetic_energy_gradient_autodiff(robot: AbstractRobot, q, qd) -> Float[Array, " n"]:
    """:func:`kinetic_energy_gradient` by autodiff of M(q) (the definition)."""
    q, qd = jnp.asarray(q, dtype=float), jnp.asarray(qd, dtype=float)
    return jax.grad(lambda q_: 0.5 * qd @ robot.mass_matrix(q_) @ qd)(q)


def kinetic_energy(robot: AbstractRobot, q, qd) -> Float[Array, ""]:
    """T = 1/2 qd^T M(q) qd, J."""
    return 0.5 * qd @ robot.mass_matrix(q) @ qd


def forward_dynamics(
    robot: AbstractRobot, q: Float[Array, " n"], qd: Float[Array, " n"], tau: Float[Array, " n"]
) -> Float[Array, " n"]:
    """Joint accelerations ``qdd = M^-1 (tau - C qd - N)``, rad/s^2."""
    if _recursive(robot):
        qd = jnp.asarray(qd, dtype=float)
        bias = _rnea(_Chain(robot, q), qd, None, True, True, False)
        return _linalg.solve_spd(robot.mass_matrix(q), tau - bias)
    rhs = tau - coriolis_vector(robot, q, qd) - gravity_torque(robot, q)
    return _linalg.solve_spd(robot.mass_matrix(q), rhs)


def inverse_dynamics(robot: AbstractRobot, q, qd, qdd) -> Float[Array, " n"]:
    """Joint torques ``tau = M qdd + C qd + N`` (the RNEA for DH robots), N m."""
    if _recursive(robot):
        qd, qdd = jnp.asarray(qd, dtype=float), jnp.asarray(qdd, dtype=float)
        return _rnea(_Chain(robot, q), qd, qdd, True, True, True)
    return _inverse_dynamics_autodiff(robot, q, qd, qdd)


def _inverse_dynamics_autodiff(robot: AbstractRobot, q, qd, qdd) -> Float[Array, " n"]:
    """:func:`inverse_dynamics` from M(q), autodiff C qd and N (the definition)."""
    return (
        robot.mass_matrix(q) @ qdd
        + _coriolis_vector_autodiff(robot, q, qd)
        + _gravity_torque_autodiff(robot, q)
    )


def inertial_torque(robot: AbstractRobot, q, qd, qdd) -> Float[Array, " n"]:
    """``M(q) qdd + C(q, qd) qd`` without gravity (the gamma term of 000 (5.34)), N m."""
    if _recursive(robot):
        qd, qdd = jnp.asarray(qd, dtype=float), jnp.asarray(qdd, dtype=float)
        return _rnea(_Chain(robot, q), qd, qdd, False, True, True)
    return robot.mass_matrix(q) @ qdd + _coriolis_vector_autodiff(robot, q, qd)
