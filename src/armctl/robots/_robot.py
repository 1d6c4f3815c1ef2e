"""Robots as immutable pytrees: the abstract interface and the DH-described robot.

A robot is data.  :class:`DHRobot` holds a Denavit-Hartenberg table, a tool
transform and per-body inertial data; everything else (frames, Jacobians,
M(q), V(q), gravity, Coriolis, Psi, J(q,p), u_d) is derived from it by the
functions of :mod:`armctl.robots` and :mod:`armctl.hamiltonian`, by JAX
autodiff where a derivative is needed.

Arrays are leaves, names and conventions are static, so a robot can be
``vmap``-ed over (say) link masses for robust tuning.
"""

import abc
from typing import Literal

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from ._file_format import INERTIA_MODELS as INERTIA_MODELS
from ._kinematics import Convention, _compose_arrays, chain_arrays, chain_frames, joint_axes
from .numeric import thesis_izz

InertiaModel = Literal["rigid-body", "thesis"]


class AbstractRobot(eqx.Module):
    """What every robot provides.  Subclasses are final.

    Units: metres, kilograms, radians, newton-metres, seconds.
    """

    name: eqx.AbstractVar[str]
    joint_limits: eqx.AbstractVar[Float[Array, "n 2"]]
    torque_limits: eqx.AbstractVar[Float[Array, " n"]]

    @property
    def n(self) -> int:
        """Number of joints (degrees of freedom)."""
        return int(self.joint_limits.shape[0])

    @property
    def prismatic(self) -> tuple[bool, ...]:
        """Per joint: does it slide (True, metres and newtons) or turn (False, radians)."""
        return (False,) * self.n

    # Optional data, declared here with their defaults (a subclass overrides the property,
    # or declares a field of the same name with a default).  A field without a default
    # cannot share a name with a property of its base class, so the chains' required
    # arrays (``base``, ``armature``, ...) are read through the ``*_of`` properties below.

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The joints' names (a URDF's, or a robot file's), or () for unnamed joints."""
        return ()

    @property
    def link_names(self) -> tuple[str, ...]:
        """The bodies' names, base first (a URDF's), or () where they have none."""
        return ()

    @property
    def collision(self) -> tuple:
        """The collision primitives of the bodies (for figures), or () where there are none."""
        return ()

    @property
    def base_of(self) -> Float[Array, "4 4"]:
        """The world-to-frame-0 transform (identity unless the description sets one)."""
        return jnp.eye(4)

    @property
    def armature_of(self) -> Float[Array, " n"] | None:
        """The reflected rotor inertias J_m G^2 on M's diagonal (kg m^2), or None."""
        return None

    @property
    def friction_of(self) -> tuple[Float[Array, " n"] | None, Float[Array, " n"] | None]:
        """The joints' stated friction ``(viscous, coulomb)`` (N m s/rad, N m), None each
        where unstated."""
        return None, None

    @property
    def kinematic_chain(self) -> "AbstractRobot | None":
        """The DH or chain description whose frames this robot has (itself for one, a
        printed model's ``kinematics``), or None."""
        return None

    @abc.abstractmethod
    def link_frames(self, q: Float[Array, " n"]) -> Float[Array, "n 4 4"]:
        """Base-to-frame transforms of the n joint frames (thesis 000 eq 2.27)."""

    @abc.abstractmethod
    def tool_frame(self, q: Float[Array, " n"]) -> Float[Array, "4 4"]:
        """Base-to-end-effector transform."""

    @abc.abstractmethod
    def mass_matrix(self, q: Float[Array, " n"]) -> Float[Array, "n n"]:
        """Inertia matrix M(q), kg m^2."""

    @abc.abstractmethod
    def potential_energy(self, q: Float[Array, " n"]) -> Float[Array, ""]:
        """Potential energy V(q), J."""


class DHRobot(AbstractRobot):
    """A serial arm of revolute joints described by DH rows and per-body inertial data.

    **Fields** (n joints):

    - ``dh``: (n, 4) rows ``(alpha, a, d, theta_offset)`` in the ``convention``'s
      meaning (see :mod:`armctl.robots._kinematics`).
    - ``tool``: (4, 4) transform from frame n to the end-effector point.
    - ``base``: (4, 4) transform from the world to frame 0.
    - ``mass``: (n,) mass of body i (attached to frame i), kg.
    - ``com``: (n, 3) centre of mass of body i in frame i, m.
    - ``inertia``: (n, 3, 3) inertia tensor of body i about its CoM, frame-i axes.
    - ``cuboid``: (n, 3) box sizes (x, y, z) of body i in frame-i axes, used by the
      ``thesis`` formulation (principal moment about z, 000 eq 2.29).
    - ``joint_limits``: (n, 2) lower/upper joint positions, rad.
    - ``torque_limits``: (n,) symmetric actuator torque limits, N m.
    - ``gravity``: (3,) gravitational acceleration in the world frame, m/s^2.
    - ``inertia_model``: ``"rigid-body"`` (``inertia`` tensors, composite formula)
      or ``"thesis"`` (000 eq 2.30 with only the cuboid moment about z).
    - ``armature``: (n,) or None, reflected rotor inertia ``J_m G^2`` added to M's
      diagonal, kg m^2; ``viscous`` (N m s/rad), ``coulomb`` (N m): joint friction for the
      plant; ``velocity_limits``: rad/s.  None: not stated (zero, zero, zero, no limit).
    """

    name: str = eqx.field(static=True)
    convention: Convention = eqx.field(static=True)
    dh: Float[Array, "n 4"]
    tool: Float[Array, "4 4"]
    base: Float[Array, "4 4"]
    mass: Float[Array, " n"]
    com: Float[Array, "n 3"]
    inertia: Float[Array, "n 3 3"]
    cuboid: Float[Array, "n 3"]
    joint_limits: Float[Array, "n 2"]
    torque_limits: Float[Array, " n"]
    gravity: Float[Array, "3"]
    inertia_model: InertiaModel = eqx.field(static=True, default="rigid-body")
    joint_names: tuple[str, ...] = eqx.field(static=True, default=())
    summary: str = eqx.field(static=True, default="")
    armature: Float[Array, " n"] | None = None
    viscous: Float[Array, " n"] | None = None
    coulomb: Float[Array, " n"] | None = None
    velocity_limits: Float[Array, " n"] | None = None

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
        n = self.dh.shape[0]
        shapes = {
            "dh": (self.dh.shape, (n, 4)),
            "tool": (self.tool.shape, (4, 4)),
            "base": (self.base.shape, (4, 4)),
            "mass": (self.mass.shape, (n,)),
            "com": (self.com.shape, (n, 3)),
            "inertia": (self.inertia.shape, (n, 3, 3)),
            "cuboid": (self.cuboid.shape, (n, 3)),
            "joint_limits": (self.joint_limits.shape, (n, 2)),
            "torque_limits": (self.torque_limits.shape, (n,)),
            "gravity": (self.gravity.shape, (3,)),
        }
        for key in ("armature", "viscous", "coulomb", "velocity_limits"):
            value = getattr(self, key)
            if value is not None:
                shapes[key] = (value.shape, (n,))
        for key, (got, want) in shapes.items():
            if tuple(got) != want:
                from ..errors import DescriptionError

                raise DescriptionError(
                    f"robot '{self.name}': '{key}' has shape {tuple(got)}, expected {want}"
                )
        if self.convention not in ("modified", "standard"):
            from ..errors import DescriptionError

            raise DescriptionError(
                f"robot '{self.name}': DH convention must be 'modified' or 'standard', "
                f"not '{self.convention}'"
            )
        if self.inertia_model not in INERTIA_MODELS:
            from ..errors import DescriptionError

            raise DescriptionError(
                f"robot '{self.name}': inertia model must be one of {INERTIA_MODELS}"
            )

    # -- kinematics -------------------------------------------------------
    def link_frames(self, q):
        return chain_frames(self.dh, jnp.asarray(q), self.convention, self.base)

    def tool_frame(self, q):
        R, p = chain_arrays(self.dh, jnp.asarray(q), self.convention, self.base)
        Rt, pt = _compose_arrays(R[-1], p[-1], self.tool[:3, :3], self.tool[:3, 3])
        top = jnp.concatenate([Rt, pt[:, None]], axis=1)
        return jnp.concatenate([top, jnp.array([[0.0, 0.0, 0.0, 1.0]], dtype=top.dtype)], axis=0)

    def com_positions(self, q: Float[Array, " n"]) -> Float[Array, "n 3"]:
        """Centres of mass of the bodies in the world frame, m."""
        T = self.link_frames(q)
        return jnp.einsum("nij,nj->ni", T[:, :3, :3], self.com) + T[:, :3, 3]

    def body_inertia(self) -> Float[Array, "n 3 3"]:
        """Inertia tensors about the CoMs in frame-i axes, per ``inertia_model``."""
        if self.inertia_model == "thesis":
            izz = thesis_izz(self.mass, self.cuboid)  # 000 eq 2.29
            return jnp.zeros((self.n, 3, 3)).at[:, 2, 2].set(izz)
        return self.inertia

    # -- dynamics ---------------------------------------------------------
    def mass_matrix(self, q):
        """M(q) = sum_i m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i (000 eq 2.30) (+ armature).

        Jv_i is the Jacobian of body i's CoM, Jw_i its angular Jacobian, both from the
        joint axes of the forward kinematics by the geometric formula (2.28) applied with
        the right axis per convention (column j of body i: ``z_j x (c_i - o_j)`` and
        ``z_j`` for j <= i); derivatives of M are then taken by autodiff of this one
        function.  (``tests/robots`` check it against autodiff of the CoMs and Pinocchio.)
        """
        q = jnp.asarray(q)
        T = self.link_frames(q)
        R = T[:, :3, :3]
        c = jnp.einsum("nij,nj->ni", R, self.com) + T[:, :3, 3]
        z, o = joint_axes(T, self.base, self.convention)  # (n,3) axis and point of joint j
        n = self.n
        below = jnp.tril(jnp.ones((n, n)))  # below[b, j] = 1 if joint j moves body b
        Jw = below[:, None, :] * z.T[None, :, :]  # (b, 3, j)
        lever = c[:, None, :] - o[None, :, :]  # (b, j, 3)
        Jv = below[:, None, :] * jnp.swapaxes(jnp.cross(z[None, :, :], lever), 1, 2)
        I_world = jnp.einsum("bij,bjk,blk->bil", R, self.body_inertia(), R)
        M = jnp.einsum("b,bin,bim->nm", self.mass, Jv, Jv)
        M = M + jnp.einsum("bin,bij,bjm->nm", Jw, I_world, Jw)
        M = 0.5 * (M + M.T)
        return M if self.armature is None else M + jnp.diag(self.armature)

    def potential_energy(self, q):
        """V(q) = -sum_i m_i g . c_i(q) (000 eq 2.31-2.34 without the constant V_ref), J."""
        c = self.com_positions(q)
        return -jnp.sum(self.mass * (c @ self.gravity))

    def replace(self, **changes) -> "DHRobot":
        """A copy with some fields changed (e.g. ``inertia_model="thesis"``)."""
        import dataclasses

        return dataclasses.replace(self, **changes)
