"""A serial chain held as written in a URDF: per-joint fixed transforms, axes and joint types.

Joint i (1-based) sits at the fixed transform ``origin_i`` from the frame of body i-1 (body 0
is the root link, at ``base`` in the world) and moves body i by ``X_i(q_i)``:

* revolute: ``X_i = Rot(a_i, q_i)``, a turn by q_i (rad) about the unit axis a_i;
* prismatic: ``X_i = Trans(a_i q_i)``, a slide by q_i (m) along a_i.

So ``T_{0,i} = base origin_1 X_1(q_1) ... origin_i X_i(q_i)``, exactly the composition Pinocchio
and MuJoCo evaluate for the same file; no Denavit-Hartenberg construction is involved.  Body i's
centre of mass, inertia tensor about it and the tool are given in frame i (the joint's child
link frame).  Units: m, kg, rad, N m (N for a prismatic joint), s.

Actuator data per joint: ``armature`` (the rotor inertia reflected through the gear,
``J_m G^2``, kg m^2 or kg for a prismatic joint) adds to the diagonal of M(q); ``viscous``
(N m s/rad) and ``coulomb`` (N m) are the joint's friction, for the plant
(:func:`armctl.robots.joint_friction`); ``velocity_limits`` (rad/s or m/s, ``inf`` when
unstated).
"""

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, ArrayLike, Float

from . import numeric
from ._kinematics import _compose_arrays
from ._robot import AbstractRobot
from ._shapes import CollisionShape

JOINT_TYPES = ("revolute", "prismatic")


def axis_rotation(axis: Float[ArrayLike, "3"], angle: Float[ArrayLike, ""]) -> Float[Array, "3 3"]:
    """Rodrigues' formula ``R = I + sin(q) K + (1 - cos(q)) K^2`` with K = [axis]x (unit axis)
    (:func:`armctl.robots.numeric.axis_rotation` in JAX)."""
    return numeric.axis_rotation(axis, angle, jnp)


class ChainRobot(AbstractRobot):
    """A serial arm of revolute and prismatic joints, each at a fixed transform (see module).

    **Fields** (n joints): ``origin`` (n, 4, 4) body i-1 -> joint i at q = 0; ``axis`` (n, 3)
    unit axes in the joint frames; ``joint_types`` ("revolute" or "prismatic" each); ``base``
    (4, 4) world -> body 0; ``tool`` (4, 4) body n -> end effector; ``mass`` (n,), ``com``
    (n, 3), ``inertia`` (n, 3, 3) of body i in frame i (about its CoM); ``joint_limits``
    (n, 2, ``+-inf`` for a continuous joint); ``torque_limits``, ``velocity_limits``,
    ``armature``, ``viscous``, ``coulomb`` (n,); ``gravity`` (3,), m/s^2; ``collision``: the
    URDF's collision primitives (:class:`~armctl.robots.CollisionShape`, static, for figures;
    empty for a robot not from URDF).
    """

    name: str = eqx.field(static=True)
    joint_types: tuple[str, ...] = eqx.field(static=True)
    origin: Float[Array, "n 4 4"]
    axis: Float[Array, "n 3"]
    tool: Float[Array, "4 4"]
    base: Float[Array, "4 4"]
    mass: Float[Array, " n"]
    com: Float[Array, "n 3"]
    inertia: Float[Array, "n 3 3"]
    joint_limits: Float[Array, "n 2"]
    torque_limits: Float[Array, " n"]
    velocity_limits: Float[Array, " n"]
    armature: Float[Array, " n"]
    viscous: Float[Array, " n"]
    coulomb: Float[Array, " n"]
    gravity: Float[Array, "3"]
    joint_names: tuple[str, ...] = eqx.field(static=True, default=())
    link_names: tuple[str, ...] = eqx.field(static=True, default=())
    tip_link: str = eqx.field(static=True, default="")
    summary: str = eqx.field(static=True, default="")
    collision: tuple[CollisionShape, ...] = eqx.field(static=True, default=(), repr=False)

    @property
    def base_of(self) -> Float[Array, "4 4"]:
        return self.base

    @property
    def armature_of(self) -> Float[Array, " n"] | None:
        return self.armature

    @property
    def friction_of(self) -> tuple[Float[Array, " n"] | None, Float[Array, " n"] | None]:
        return self.viscous, self.coulomb

    @property
    def kinematic_chain(self) -> "AbstractRobot | None":
        return self

    def __check_init__(self):
        from ..errors import DescriptionError

        n = self.origin.shape[0]
        want = {
            "origin": (n, 4, 4),
            "axis": (n, 3),
            "tool": (4, 4),
            "base": (4, 4),
            "mass": (n,),
            "com": (n, 3),
            "inertia": (n, 3, 3),
            "joint_limits": (n, 2),
            "torque_limits": (n,),
            "velocity_limits": (n,),
            "armature": (n,),
            "viscous": (n,),
            "coulomb": (n,),
            "gravity": (3,),
        }
        for key, shape in want.items():
            got = tuple(getattr(self, key).shape)
            if got != shape:
                raise DescriptionError(
                    f"robot '{self.name}': '{key}' has shape {got}, expected {shape}"
                )
        if len(self.joint_types) != n or any(t not in JOINT_TYPES for t in self.joint_types):
            raise DescriptionError(
                f"robot '{self.name}': joint_types must be {n} of {', '.join(JOINT_TYPES)}"
            )
        if any(not 0 <= s.body <= n for s in self.collision):
            raise DescriptionError(f"robot '{self.name}': a collision shape's body is not 0..{n}")

    @property
    def prismatic(self) -> tuple[bool, ...]:
        """Per joint: does it slide (True) or turn (False)."""
        return tuple(t == "prismatic" for t in self.joint_types)

    # -- kinematics -------------------------------------------------------
    def chain_arrays(self, q: Float[ArrayLike, " n"]):
        """World rotations (n+1, 3, 3), origins (n+1, 3) of bodies 0..n; joint axes, points (n, 3).

        Entry 0 is the base.  The axis of joint i in the world is ``R_{i-1} R_origin a_i`` and it
        passes through the origin of the joint frame (unchanged by the joint's own motion).
        """
        q = jnp.asarray(q, dtype=float)
        R, p = self.base[:3, :3], self.base[:3, 3]
        Rs, ps, zs, os_ = [R], [p], [], []
        for i, slides in enumerate(self.prismatic):
            Rj, pj = _compose_arrays(R, p, self.origin[i, :3, :3], self.origin[i, :3, 3])
            a = self.axis[i]
            zs.append(jnp.sum(Rj * a[None, :], axis=1))
            os_.append(pj)
            if slides:
                R, p = Rj, pj + zs[-1] * q[i]
            else:
                R, p = _compose_arrays(Rj, pj, axis_rotation(a, q[i]), jnp.zeros(3))
            Rs.append(R)
            ps.append(p)
        return jnp.stack(Rs), jnp.stack(ps), jnp.stack(zs), jnp.stack(os_)

    def link_frames(self, q):
        R, p, _, _ = self.chain_arrays(q)
        n = self.n
        top = jnp.concatenate([R[1:], p[1:, :, None]], axis=2)
        bottom = jnp.broadcast_to(jnp.array([0.0, 0.0, 0.0, 1.0], dtype=top.dtype), (n, 1, 4))
        return jnp.concatenate([top, bottom], axis=1)

    def tool_frame(self, q):
        R, p, _, _ = self.chain_arrays(q)
        Rt, pt = _compose_arrays(R[-1], p[-1], self.tool[:3, :3], self.tool[:3, 3])
        top = jnp.concatenate([Rt, pt[:, None]], axis=1)
        return jnp.concatenate([top, jnp.array([[0.0, 0.0, 0.0, 1.0]], dtype=top.dtype)], axis=0)

    def com_positions(self, q: Float[Array, " n"]) -> Float[Array, "n 3"]:
        """Centres of mass of the bodies in the world frame, m."""
        R, p, _, _ = self.chain_arrays(q)
        return jnp.einsum("nij,nj->ni", R[1:], self.com) + p[1:]

    def body_inertia(self) -> Float[Array, "n 3 3"]:
        """Inertia tensors about the CoMs in frame-i axes, kg m^2."""
        return self.inertia

    def twist_axes(self, z, o):
        """Unit twists ``S_j = (Sw_j, Sv_j)`` about the world origin: ``(z, o x z)`` or ``(0, z)``."""
        slide = jnp.asarray(self.prismatic)[:, None]
        sw = jnp.where(slide, 0.0, z)
        sv = jnp.where(slide, z, jnp.cross(o, z))
        return sw, sv

    # -- dynamics ---------------------------------------------------------
    def mass_matrix(self, q):
        """``M(q) = sum_b m_b Jv_b^T Jv_b + Jw_b^T R_b I_b R_b^T Jw_b + diag(armature)``.

        Column j of body b (j <= b): ``Jw = Sw_j``, ``Jv = Sv_j + Sw_j x c_b`` (the velocity of the
        CoM c_b under the unit twist S_j), kg m^2 (kg on a prismatic joint's diagonal).
        """
        R, p, z, o = self.chain_arrays(q)
        c = jnp.einsum("nij,nj->ni", R[1:], self.com) + p[1:]
        sw, sv = self.twist_axes(z, o)
        n = self.n
        below = jnp.tril(jnp.ones((n, n)))
        Jw = below[:, None, :] * sw.T[None, :, :]
        Jv = sv[None, :, :] + jnp.cross(sw[None, :, :], c[:, None, :])  # (b, j, 3)
        Jv = below[:, None, :] * jnp.swapaxes(Jv, 1, 2)
        I_world = jnp.einsum("bij,bjk,blk->bil", R[1:], self.inertia, R[1:])
        M = jnp.einsum("b,bin,bim->nm", self.mass, Jv, Jv)
        M = M + jnp.einsum("bin,bij,bjm->nm", Jw, I_world, Jw)
        return 0.5 * (M + M.T) + jnp.diag(self.armature)

    def potential_energy(self, q):
        """``V(q) = -sum_i m_i g . c_i(q)``, J."""
        return -jnp.sum(self.mass * (self.com_positions(q) @ self.gravity))

    def replace(self, **changes) -> "ChainRobot":
        """A copy with some fields changed."""
        import dataclasses

        return dataclasses.replace(self, **changes)
