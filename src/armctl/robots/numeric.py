"""The recursive algorithms in NumPy: one evaluation, or a batch of states, without JAX.

What ``armctl model``, the saturation bound and the dynamics checks of a loaded robot
evaluate at given states; the same algorithms as the JAX kernels of
:mod:`armctl.robots._dynamics` (which the tests compare them with on random robots), written
batch-first: ``q`` has shape ``(..., n)`` and every result gains the same leading axes.
Importing this module imports no JAX.

**Data** (:class:`RobotArrays`): a serial chain as NumPy arrays, either DH rows (standard or
modified convention, body i attached to frame i) or a URDF chain's fixed joint transforms
and axes (:mod:`armctl.robots._chain`), with the bodies' masses, centres of mass and inertia
tensors about them in their frames, the armatures, the tool, the base and gravity.

**One forward pass** (:class:`Pass`) gives, in world coordinates, the frames of the bodies,
the joint axes z_j through the points o_j, the unit twists ``S_j = (z_j, o_j x z_j)``
(revolute) or ``(0, z_j)`` (prismatic) about the world origin, the bodies' centres of mass
c_b and inertia tensors I_b.  From it (Featherstone 2008, ch. 5-6):

* ``M(q)`` by the composite-rigid-body algorithm: ``M_ij = S_i^T F_j`` (i <= j) with
  ``F_j = I^c_j S_j``, I^c_j the spatial inertia of the bodies j.. n about the origin, plus
  the armatures on the diagonal;
* ``N(q) = dV/dq``, ``C(q, qd) qd``, the inverse dynamics and ``dT/dq`` by the recursive
  Newton-Euler algorithm (the same recursion as :func:`armctl.robots.inverse_dynamics`);
* the first and second derivatives of N (:func:`gravity_derivatives`), exactly, from the
  chain's first moments and axes (what the saturation bound's Newton ascent steps with);
* the geometric Jacobian of the tool, ``[S_v + S_w x p; S_w]`` per joint;
* ``dM/dq``, and with it the gyroscopic matrix J(q, p) of ``armctl model``, by the
  complex-step derivative of the recursive M: ``dM/dq_k = Im M(q + i h e_k) / h`` with
  h = 1e-30, which every operation above carries exactly (no difference is taken, so it is
  exact to round-off).
"""

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

#: the complex step of the derivatives (see the module docstring)
COMPLEX_STEP = 1e-30


# -- closed forms shared with the JAX kernels (``xp``: numpy or jax.numpy) ----------------------


def dh_entries(alpha, a, d, theta, convention: str, xp=np):
    """The rotation (3x3 nested lists) and translation (3 list) of one DH row, in closed form.

    ``modified`` (000 eq 2.26): ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``; ``standard``:
    ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``.
    """
    ca, sa = xp.cos(alpha), xp.sin(alpha)
    ct, st = xp.cos(theta), xp.sin(theta)
    zero = xp.zeros_like(ct)
    if convention == "modified":
        R = [[ct, -st, zero], [st * ca, ct * ca, -sa], [st * sa, ct * sa, ca]]
        p = [a + zero, -sa * d, ca * d]
    else:
        R = [[ct, -st * ca, st * sa], [st, ct * ca, -ct * sa], [zero, sa + zero, ca + zero]]
        p = [a * ct, a * st, d + zero]
    return R, p


def axis_rotation(axis, angle, xp=np):
    """Rodrigues' formula ``R = I + sin(q) K + (1 - cos(q)) K^2`` with K = [axis]x (unit axis);
    ``axis`` (..., 3) and ``angle`` (...) give (..., 3, 3)."""
    x, y, z = axis[..., 0], axis[..., 1], axis[..., 2]
    c, s = xp.cos(angle), xp.sin(angle)
    v = 1.0 - c
    rows = [
        [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
        [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
        [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
    ]
    return xp.stack([xp.stack(r, axis=-1) for r in rows], axis=-2)


def thesis_izz(mass, cuboid):
    """The moment about z of the ``thesis`` inertia model, ``m / 12 (x^2 + y^2)`` (000 eq
    2.29) of each body's cuboid (x, y, z sizes), kg m^2."""
    x, y = cuboid[..., 0], cuboid[..., 1]
    return mass / 12.0 * (x**2 + y**2)


# -- the data ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class RobotArrays:
    """A serial chain as NumPy arrays (see the module docstring); n joints.

    ``kind``: ``"standard"`` or ``"modified"`` (DH rows ``dh`` (n, 4): alpha, a, d, theta
    offset) or ``"chain"`` (``origin`` (n, 4, 4), ``axis`` (n, 3) and ``prismatic``).
    ``prismatic``: per joint, does it slide (a DH robot's joints all turn).
    ``inertia``: the tensors the dynamics use (for a DH robot's ``thesis`` model the cuboid
    moment about z only), about the centres of mass, in the body frames.
    """

    name: str
    kind: str
    base: np.ndarray
    tool: np.ndarray
    mass: np.ndarray
    com: np.ndarray
    inertia: np.ndarray
    gravity: np.ndarray
    joint_limits: np.ndarray
    torque_limits: np.ndarray
    armature: np.ndarray
    dh: np.ndarray | None = None
    origin: np.ndarray | None = None
    axis: np.ndarray | None = None
    prismatic: tuple[bool, ...] = ()
    joint_names: tuple[str, ...] = field(default=())
    link_names: tuple[str, ...] = field(default=())

    @property
    def n(self) -> int:
        return int(self.mass.shape[0])

    @property
    def slides(self) -> np.ndarray:
        """(n,) bool: which joints are prismatic."""
        return np.asarray(self.prismatic or (False,) * self.n, dtype=bool)


def _f(x) -> np.ndarray:
    return np.array(x, dtype=float)


def robot_arrays(robot) -> RobotArrays | None:
    """The arrays of a DH or chain robot (``DHRobot``, ``ChainRobot``); None for any other
    (a printed model, whose M and V are given expressions, has no recursive form)."""
    kind = type(robot).__name__
    if kind not in ("DHRobot", "ChainRobot"):
        return None
    n = int(np.shape(robot.joint_limits)[0])
    common = dict(
        name=robot.name, base=_f(robot.base), tool=_f(robot.tool), mass=_f(robot.mass),
        com=_f(robot.com), gravity=_f(robot.gravity), joint_limits=_f(robot.joint_limits),
        torque_limits=_f(robot.torque_limits),
        armature=np.zeros(n) if robot.armature is None else _f(robot.armature),
        joint_names=tuple(robot.joint_names),
        link_names=tuple(robot.link_names),
    )  # fmt: skip
    if kind == "DHRobot":
        inertia = _f(robot.inertia)
        if robot.inertia_model == "thesis":
            inertia = np.zeros((n, 3, 3))
            inertia[:, 2, 2] = thesis_izz(_f(robot.mass), _f(robot.cuboid))
        return RobotArrays(
            kind=robot.convention,
            inertia=inertia,
            dh=_f(robot.dh),
            prismatic=(False,) * n,
            **common,
        )
    return RobotArrays(
        kind="chain", inertia=_f(robot.inertia), origin=_f(robot.origin), axis=_f(robot.axis),
        prismatic=tuple(bool(p) for p in robot.prismatic), **common,
    )  # fmt: skip


def kinematic_arrays(robot) -> RobotArrays | None:
    """The arrays of ``robot``'s frames: its own (:func:`robot_arrays`), or, for a printed
    model, those of the DH description its frames come from; None where neither exists."""
    arrays = robot_arrays(robot)
    if arrays is None and robot.kinematic_chain is not None:
        arrays = robot_arrays(robot.kinematic_chain)
    return arrays


# -- one forward pass -------------------------------------------------------------------------


def _matmul(A, B):
    return np.einsum("...ij,...jk->...ik", A, B)


def _matvec(A, v):
    return np.einsum("...ij,...j->...i", A, v)


class Pass:
    """The kinematics of ``robot`` at ``q`` (..., n), real or complex (see the module)."""

    def __init__(self, robot: RobotArrays, q):
        q = np.asarray(q)
        self.robot, self.n = robot, robot.n
        lead = q.shape[:-1]
        dtype = np.result_type(q, float)
        R = np.broadcast_to(robot.base[:3, :3], (*lead, 3, 3)).astype(dtype)
        p = np.broadcast_to(robot.base[:3, 3], (*lead, 3)).astype(dtype)
        Rs, ps, zs, os_ = [R], [p], [], []
        if robot.kind == "chain":
            assert robot.origin is not None and robot.axis is not None
            turn = axis_rotation(robot.axis, q)  # (..., n, 3, 3)
            for i, slides in enumerate(robot.slides):
                Rj = _matmul(R, robot.origin[i, :3, :3])
                pj = _matvec(R, robot.origin[i, :3, 3]) + p
                zs.append(_matvec(Rj, robot.axis[i]))
                os_.append(pj)
                if slides:
                    R, p = Rj, pj + zs[-1] * q[..., i, None]
                else:
                    R, p = _matmul(Rj, turn[..., i, :, :]), pj
                Rs.append(R)
                ps.append(p)
        else:
            assert robot.dh is not None
            dh = robot.dh
            Rl, pl = dh_entries(dh[:, 0], dh[:, 1], dh[:, 2], q + dh[:, 3], robot.kind)
            shape = np.shape(q)

            def full(x):
                return np.broadcast_to(x, shape)

            Rl = np.stack([np.stack([full(x) for x in r], axis=-1) for r in Rl], axis=-2)
            pl = np.stack([full(x) for x in pl], axis=-1)  # (..., n, 3, 3) and (..., n, 3)
            for i in range(self.n):
                p = _matvec(R, pl[..., i, :]) + p
                R = _matmul(R, Rl[..., i, :, :])
                Rs.append(R)
                ps.append(p)
            k = slice(1, None) if robot.kind == "modified" else slice(0, self.n)
            zs = [r[..., :, 2] for r in Rs[k]]
            os_ = ps[k]
        self.R = np.stack(Rs, axis=-3)  # (..., n+1, 3, 3); entry 0 is the base
        self.p = np.stack(ps, axis=-2)  # (..., n+1, 3)
        self.z = np.stack(zs, axis=-2)  # (..., n, 3)
        self.o = np.stack(os_, axis=-2)
        slide = robot.slides[:, None]
        self.sw = np.where(slide, 0.0, self.z)
        self.sv = np.where(slide, self.z, np.cross(self.o, self.z))
        self.c = _matvec(self.R[..., 1:, :, :], robot.com) + self.p[..., 1:, :]

    @cached_property
    def I(self):  # noqa: E743 -- the inertia tensors' usual name
        """The bodies' inertia tensors about their centres of mass, world axes (..., n, 3, 3);
        computed on first use (the gravity terms need none)."""
        Rb = self.R[..., 1:, :, :]
        return np.einsum("...bij,bjk,...blk->...bil", Rb, self.robot.inertia, Rb)

    def tool(self):
        """Rotation (..., 3, 3) and position (..., 3) of the tool frame."""
        T = self.robot.tool
        R, p = self.R[..., -1, :, :], self.p[..., -1, :]
        return _matmul(R, T[:3, :3]), _matvec(R, T[:3, 3]) + p

    def frames(self):
        """The (..., n, 4, 4) base-to-frame transforms of the n body frames."""
        out = np.zeros((*self.R.shape[:-3], self.n, 4, 4), dtype=self.R.dtype)
        out[..., :3, :3] = self.R[..., 1:, :, :]
        out[..., :3, 3] = self.p[..., 1:, :]
        out[..., 3, 3] = 1.0
        return out


def _suffix(x):
    """``sum_{b>=k} x_b`` along the joints axis (-2 of (..., n, 3), -3 of (..., n, 3, 3))."""
    return np.flip(np.cumsum(np.flip(x, axis=-2), axis=-2), axis=-2)


def _suffix_along(x, axis: int):
    return np.flip(np.cumsum(np.flip(x, axis=axis), axis=axis), axis=axis)


def _project(ch: Pass, F, Mu):
    """Joint torques ``S_k . (suffix sums of the body wrenches (Mu, F) about the origin)``."""
    return np.sum(ch.sw * _suffix(Mu) + ch.sv * _suffix(F), axis=-1)


def _twists(ch: Pass, qd):
    """Body twists (w, nu) about the origin and ``Sdot_j = V_j x S_j`` (angular, linear)."""
    w = np.cumsum(ch.sw * qd[..., None], axis=-2)
    nu = np.cumsum(ch.sv * qd[..., None], axis=-2)
    sd_w = np.cross(w, ch.sw)
    sd_v = np.cross(w, ch.sv) + np.cross(nu, ch.sw)
    return w, nu, sd_w, sd_v


def _rnea(ch: Pass, qd, qdd, gravity: bool):
    """Joint torques of the recursive Newton-Euler algorithm; ``qd``/``qdd`` None for zero."""
    robot = ch.robot
    zeros = np.zeros(ch.sw.shape, dtype=ch.sw.dtype)
    wd, nud = zeros, zeros
    if qd is not None:
        w, nu, sd_w, sd_v = _twists(ch, qd)
        wd, nud = wd + sd_w * qd[..., None], nud + sd_v * qd[..., None]
    if qdd is not None:
        wd, nud = wd + ch.sw * qdd[..., None], nud + ch.sv * qdd[..., None]
    wd, nud = np.cumsum(wd, axis=-2), np.cumsum(nud, axis=-2)
    if gravity:
        nud = nud - robot.gravity
    a_c = nud + np.cross(wd, ch.c)
    n_c = _matvec(ch.I, wd)
    if qd is not None:
        v_c = nu + np.cross(w, ch.c)
        a_c = a_c + np.cross(w, v_c)
        n_c = n_c + np.cross(w, _matvec(ch.I, w))
    F = a_c * robot.mass[:, None]
    tau = _project(ch, F, n_c + np.cross(ch.c, F))
    if qdd is not None:
        tau = tau + robot.armature * qdd
    return tau


# -- the kernels ------------------------------------------------------------------------------


def mass_matrix(robot: RobotArrays, q, ch: Pass | None = None):
    """M(q) by the composite-rigid-body algorithm (see the module docstring), (..., n, n)."""
    ch = Pass(robot, q) if ch is None else ch
    m = robot.mass[:, None]
    h = ch.c * m  # first moments about the origin
    eye = np.eye(3)
    cc = np.einsum("...bi,...bj->...bij", ch.c, ch.c)
    Io = ch.I + robot.mass[:, None, None] * (np.sum(ch.c**2, -1)[..., None, None] * eye - cc)
    Mc, hc, Ioc = _suffix_along(robot.mass, -1), _suffix(h), _suffix_along(Io, -3)
    # F_j = I^c_j S_j: angular momentum about the origin K and linear momentum L of the
    # bodies j.. n moving with the unit twist S_j = (w, v)
    K = _matvec(Ioc, ch.sw) + np.cross(hc, ch.sv)
    L = ch.sv * Mc[:, None] - np.cross(hc, ch.sw)
    U = np.einsum("...ik,...jk->...ij", ch.sw, K) + np.einsum("...ik,...jk->...ij", ch.sv, L)
    upper = np.triu(np.ones((robot.n, robot.n), dtype=bool))
    M = np.where(upper, U, np.swapaxes(U, -1, -2))  # U[i, j] = S_i . F_j, valid for i <= j
    return M + np.diag(robot.armature)


def gravity_torque(robot: RobotArrays, q, ch: Pass | None = None):
    """N(q) = dV/dq: the weights' moments about the joint axes, N m."""
    ch = Pass(robot, q) if ch is None else ch
    F = -robot.mass[:, None] * robot.gravity
    F = np.broadcast_to(F, ch.c.shape)
    return _project(ch, F, np.cross(ch.c, F))


def potential_energy(robot: RobotArrays, q, ch: Pass | None = None):
    """V(q) = -sum_b m_b g . c_b, J."""
    ch = Pass(robot, q) if ch is None else ch
    return -np.sum(robot.mass * (ch.c @ robot.gravity), axis=-1)


def gravity_moments(robot: RobotArrays, q, ch: Pass | None = None):
    """``(u, Y)``, each (..., n, 3), of :func:`gravity_derivatives`: ``u_k = G x z_k`` (0 for
    a prismatic joint) and ``Y_k = d(sum_{b>=k} m_b c_b)/dq_k``, kg m."""
    ch = Pass(robot, q) if ch is None else ch
    m = robot.mass
    Mk = _suffix_along(m, -1)  # the mass of the bodies k.. n
    W = _suffix(ch.c * m[:, None]) - Mk[:, None] * ch.o  # sum_{b>=k} m_b (c_b - o_k)
    slide = robot.slides[:, None]
    Y = np.where(slide, Mk[:, None] * ch.z, np.cross(ch.z, W))
    u = np.where(slide, 0.0, np.cross(-robot.gravity, ch.z))
    return u, Y


def gravity_derivatives(robot: RobotArrays, q, joint):
    """``N_i``, ``dN_i/dq`` and ``d^2 N_i/dq^2`` (N = dV/dq: the second and third derivatives
    of V) of the joints ``i = joint`` (...,) at ``q`` (..., n): shapes (...), (..., n) and
    (..., n, n), N m per rad^0, ^1, ^2 (per m for a prismatic joint).

    With ``G = -g``, ``Y_k = z_k x sum_{b>=k} m_b (c_b - o_k)`` (revolute joint k) or
    ``z_k sum_{b>=k} m_b`` (prismatic) and the derivative of a free vector under joint a,
    ``D_a v = z_a x v`` (revolute; 0 for prismatic):

        N_k = G . Y_k,   dN_i/dq_j = G . D_a Y_k,   d^2 N_i/dq_j dq_l = G . D_a D_b Y_k

    with (a, k) the sorted (i, j) and (a, b, k) the sorted (i, j, l): turning joint j moves
    the bodies outboard of it about its axis and turns every vector fixed in them.
    ``G . D_a v = u_a . v`` with ``u_a = G x z_a``.  Exact to round-off (no difference is
    taken); the tests compare it with ``jax.hessian`` of the JAX kernel.
    """
    q = np.asarray(q, dtype=float)
    n, lead = robot.n, q.shape[:-1]
    ch = Pass(robot, q)
    u, Y = gravity_moments(robot, q, ch)
    i = np.broadcast_to(np.asarray(joint), lead)

    def rows(x, index):  # x (..., n, 3) at the joints index (..., m): (..., m, 3)
        return np.take_along_axis(x, index[..., None], axis=-2)

    value = np.sum(-robot.gravity * rows(Y, i[..., None])[..., 0, :], axis=-1)
    idx = np.broadcast_to(np.arange(n), (*lead, n))
    a, k = np.minimum(i[..., None], idx), np.maximum(i[..., None], idx)
    grad = np.sum(rows(u, a) * rows(Y, k), axis=-1)
    # A[b, k] = D_b Y_k, flattened to (..., n n, 3); H[j, l] = u_s1 . A[s2, s3], s sorted
    A = np.cross(ch.z[..., :, None, :], Y[..., None, :, :])
    A = np.where(robot.slides[:, None, None], 0.0, A).reshape(*lead, n * n, 3)
    triple = np.broadcast_arrays(i[..., None, None], idx[..., :, None], idx[..., None, :])
    s = np.sort(np.stack(triple, axis=-1), axis=-1).reshape(*lead, n * n, 3)
    hess = np.sum(rows(u, s[..., 0]) * rows(A, s[..., 1] * n + s[..., 2]), axis=-1)
    return value, grad, hess.reshape(*lead, n, n)


def coriolis_vector(robot: RobotArrays, q, qd, ch: Pass | None = None):
    """C(q, qd) qd: the RNEA with qdd = 0 and no gravity, N m."""
    ch = Pass(robot, q) if ch is None else ch
    return _rnea(ch, np.asarray(qd), None, False)


def inverse_dynamics(robot: RobotArrays, q, qd, qdd, ch: Pass | None = None):
    """``tau = M qdd + C qd + N``, N m."""
    ch = Pass(robot, q) if ch is None else ch
    return _rnea(ch, np.asarray(qd), np.asarray(qdd), True)


def inertial_torque(robot: RobotArrays, q, qd, qdd, ch: Pass | None = None):
    """``M qdd + C qd`` (the gamma term of 000 (5.34)), N m."""
    ch = Pass(robot, q) if ch is None else ch
    return _rnea(ch, np.asarray(qd), np.asarray(qdd), False)


def kinetic_energy_gradient(robot: RobotArrays, q, qd, ch: Pass | None = None):
    """``d/dq (1/2 qd^T M qd)`` at fixed qd: ``Sdot_k . h_k`` (the momentum of bodies k.. n)."""
    ch = Pass(robot, q) if ch is None else ch
    w, nu, sd_w, sd_v = _twists(ch, np.asarray(qd))
    L = (nu + np.cross(w, ch.c)) * robot.mass[:, None]
    K = _matvec(ch.I, w) + np.cross(ch.c, L)
    return np.sum(sd_w * _suffix(K) + sd_v * _suffix(L), axis=-1)


def tool_frame(robot: RobotArrays, q, ch: Pass | None = None):
    """The (..., 4, 4) base-to-end-effector transform."""
    ch = Pass(robot, q) if ch is None else ch
    R, p = ch.tool()
    out = np.zeros((*p.shape[:-1], 4, 4), dtype=p.dtype)
    out[..., :3, :3], out[..., :3, 3], out[..., 3, 3] = R, p, 1.0
    return out


def jacobian(robot: RobotArrays, q, ch: Pass | None = None):
    """The geometric Jacobian ``[Jv; Jw]`` (..., 6, n) of the tool point (000 eq 2.28)."""
    ch = Pass(robot, q) if ch is None else ch
    p = ch.tool()[1]
    Jv = ch.sv + np.cross(ch.sw, p[..., None, :])
    return np.swapaxes(np.concatenate([Jv, ch.sw], axis=-1), -1, -2)


def _cholesky(A):
    """Lower Cholesky factor of symmetric A (..., n, n), without conjugation (so that the
    complex step goes through it)."""
    n = A.shape[-1]
    L = np.zeros_like(A)
    for j in range(n):
        s = A[..., j:, j] - np.einsum("...ik,...k->...i", L[..., j:, :j], L[..., j, :j])
        d = np.sqrt(s[..., 0])
        L[..., j, j] = d
        L[..., j + 1 :, j] = s[..., 1:] / d[..., None]
    return L


def psi_of_mass_matrix(M):
    """Psi: the lower Cholesky factor of M^-1 (000 eq 2.20), from M (..., n, n)."""
    X = np.linalg.inv(M)
    return _cholesky(0.5 * (X + np.swapaxes(X, -1, -2)))


def mass_matrix_derivative(robot: RobotArrays, q):
    """``dM[..., i, j, k] = d M_ij / d q_k`` by the complex step (see the module docstring)."""
    q = np.asarray(q, dtype=float)
    n = robot.n
    steps = q[..., None, :] + 1j * COMPLEX_STEP * np.eye(n)  # (..., k, n)
    return np.moveaxis(mass_matrix(robot, steps).imag / COMPLEX_STEP, -3, -1)


def gyroscopic_matrix(robot: RobotArrays, q, p):
    """J(q, p) with ``J_ij = -p^T [Psi_i, Psi_j]`` (000 eq 2.23), ``[X, Y] = (dY/dq) X -
    (dX/dq) Y``; dPsi/dq by the complex step through M, its inverse and the Cholesky factor."""
    q, p = np.asarray(q, dtype=float), np.asarray(p, dtype=float)
    n = robot.n
    steps = q[..., None, :] + 1j * COMPLEX_STEP * np.eye(n)
    Ps = psi_of_mass_matrix(mass_matrix(robot, q))
    dPs = np.moveaxis(psi_of_mass_matrix(mass_matrix(robot, steps)).imag / COMPLEX_STEP, -3, -1)
    DY = np.einsum("...ajk,...ki->...aij", dPs, Ps)  # (dPsi_j/dq) Psi_i
    B = DY - np.swapaxes(DY, -1, -2)
    return -np.einsum("...a,...aij->...ij", p, B)


def kinematics(robot: RobotArrays, q, qd=None, ch: Pass | None = None) -> dict[str, np.ndarray]:
    """What ``armctl model --kinematics`` prints: the tool's position and rotation and the
    Jacobian (``qd`` is not used)."""
    ch = Pass(robot, np.asarray(q, dtype=float)) if ch is None else ch
    R, pos = ch.tool()
    return {"ee_position": pos, "ee_rotation": R, "jacobian": jacobian(robot, q, ch)}


def model_quantities(robot: RobotArrays, q, qd) -> dict[str, np.ndarray]:
    """What ``armctl model`` prints, the keys of :func:`armctl.hamiltonian.model_quantities`:
    M, V, dV/dq, Psi, J(q, p), C(q, qd) qd, the tool's position and rotation, the Jacobian."""
    q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
    ch = Pass(robot, q)
    M = mass_matrix(robot, q, ch)
    return {
        "M": M,
        "V": potential_energy(robot, q, ch),
        "dVdq": gravity_torque(robot, q, ch),
        "Psi": psi_of_mass_matrix(M),
        "J": gyroscopic_matrix(robot, q, M @ qd),
        "Cqdot": coriolis_vector(robot, q, qd, ch),
        **kinematics(robot, q, qd, ch),
    }
