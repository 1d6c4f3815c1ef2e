"""Any serial robot as a :class:`ChainRobot`: a DH table rewritten as fixed transforms and axes.

* **Modified DH** (``T_{i-1,i} = Rx(alpha) Tx(a) Tz(d) Rz(offset) Rz(q)``): joint i sits at
  ``origin_i = Rx(alpha) Tx(a) Tz(d) Rz(offset)`` with axis +z, and body i keeps its frame.
* **Standard DH** (``T_{i-1,i} = Rz(q) D_i`` with ``D_i = Rz(offset) Tz(d) Tx(a) Rx(alpha)``):
  the chain's frame i' is ``T_{0,i} D_i^-1`` (the joint frame, turned by q_i about z of frame
  i-1), so ``origin_1 = I``, ``origin_{i+1} = D_i``, the tool becomes ``D_n tool`` and body i's
  CoM and tensor are carried by ``D_i``.

The two robots have the same M, V, frames of the tool and the same bodies, to rounding.
"""

import jax.numpy as jnp
import numpy as np

from ._chain import ChainRobot
from ._robot import DHRobot
from ._urdf_tree import homog


def _rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return homog(np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]]), np.zeros(3))


def _rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return homog(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]), np.zeros(3))


def _t(x: float, y: float, z: float) -> np.ndarray:
    return homog(np.eye(3), [x, y, z])


def _field(robot, key: str, default: float) -> np.ndarray:
    value = getattr(robot, key, None)
    return np.full(robot.n, default) if value is None else np.asarray(value, dtype=float)


def chain_from_dh(robot: DHRobot, joint_types: tuple[str, ...] | None = None) -> ChainRobot:
    """The :class:`ChainRobot` with the kinematics and dynamics of a DH robot (see module).

    ``joint_types``: per row ``"revolute"`` (default) or ``"prismatic"``: a prismatic row's
    q slides along the same z the revolute row turns about (modified: ``Tz(d + q)``,
    ``theta = theta_offset``; standard: ``Tz(q) D_i``), so its origin is the same."""
    dh = np.asarray(robot.dh, dtype=float)
    n = robot.n
    com = np.asarray(robot.com, dtype=float)
    inertia = np.asarray(robot.body_inertia(), dtype=float)
    tool = np.asarray(robot.tool, dtype=float)
    origins = []
    if robot.convention == "modified":
        for alpha, a, d, offset in dh:
            origins.append(_rx(alpha) @ _t(a, 0, d) @ _rz(offset))
    else:
        D = [_rz(off) @ _t(0, 0, d) @ _t(a, 0, 0) @ _rx(alpha) for alpha, a, d, off in dh]
        origins = [np.eye(4), *D[:-1]]
        com = np.array([D[i][:3, :3] @ com[i] + D[i][:3, 3] for i in range(n)])
        inertia = np.array([D[i][:3, :3] @ inertia[i] @ D[i][:3, :3].T for i in range(n)])
        tool = D[-1] @ tool
    return ChainRobot(
        name=robot.name,
        joint_types=tuple(joint_types) if joint_types is not None else ("revolute",) * n,
        origin=jnp.asarray(np.array(origins)),
        axis=jnp.asarray(np.tile([0.0, 0.0, 1.0], (n, 1))),
        tool=jnp.asarray(tool),
        base=robot.base,
        mass=robot.mass,
        com=jnp.asarray(com),
        inertia=jnp.asarray(inertia),
        joint_limits=robot.joint_limits,
        torque_limits=robot.torque_limits,
        velocity_limits=jnp.asarray(_field(robot, "velocity_limits", np.inf)),
        armature=jnp.asarray(_field(robot, "armature", 0.0)),
        viscous=jnp.asarray(_field(robot, "viscous", 0.0)),
        coulomb=jnp.asarray(_field(robot, "coulomb", 0.0)),
        gravity=robot.gravity,
        joint_names=robot.joint_names or tuple(f"q{i + 1}" for i in range(n)),
        link_names=tuple(f"link_{i + 1}" for i in range(n)),
        tip_link="tool",
        summary=robot.summary,
    )


def as_chain(robot) -> ChainRobot:
    """``robot`` itself if a :class:`ChainRobot`, its chain form if a :class:`DHRobot`."""
    if isinstance(robot, ChainRobot):
        return robot
    if isinstance(robot, DHRobot):
        return chain_from_dh(robot)
    from ..errors import DescriptionError

    raise DescriptionError(
        f"robot '{robot.name}' ({type(robot).__name__}) has no joint frames to write"
    )
