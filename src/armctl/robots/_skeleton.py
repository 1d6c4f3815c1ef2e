"""What a drawing of the arm needs at a configuration: joint axes and collision shapes in the world.

Both come from the robot's own forward kinematics (the recursive pass of a chain, the DH frames
of a DH robot), so a figure shows the same arm the controllers and the simulator use.
"""

import jax.numpy as jnp
from jaxtyping import Array, Float

from ._chain import ChainRobot
from ._kinematics import joint_axes
from ._robot import AbstractRobot, DHRobot


def _kinematic_model(robot: AbstractRobot) -> AbstractRobot:
    """The robot whose frames ``robot`` has: itself, or a printed model's DH description."""
    if isinstance(robot, (ChainRobot, DHRobot)):
        return robot
    kinematics = robot.kinematic_chain
    return kinematics if isinstance(kinematics, (ChainRobot, DHRobot)) else robot


def joint_axis_points(
    robot: AbstractRobot, q: Float[Array, " n"]
) -> tuple[Float[Array, "n 3"], Float[Array, "n 3"]]:
    """``(points, axes)``: a point on every joint's axis and its unit direction, world frame.

    The point of joint i is the origin of the frame it turns (or slides) in: for a
    :class:`ChainRobot` the joint frame ``base origin_1 X_1 ... origin_i`` (unmoved by q_i), for a
    modified-DH robot frame i, for a standard-DH one frame i-1; m.  A figure draws link i from
    joint i's point to joint i+1's, and the last link to the end effector.  A robot of another
    kind: the origins and z axes of its link frames.
    """
    model = _kinematic_model(robot)
    q = jnp.asarray(q, dtype=float)
    if isinstance(model, ChainRobot):
        _, _, z, o = model.chain_arrays(q)
        return o, z
    frames = model.link_frames(q)
    if isinstance(model, DHRobot):
        z, o = joint_axes(frames, model.base, model.convention)
        return o, z
    return frames[:, :3, 3], frames[:, :3, 2]


def collision_poses(robot: AbstractRobot, q: Float[Array, " n"]) -> Float[Array, "k 4 4"]:
    """World poses of ``robot.collision`` (in its order) at q; (0, 4, 4) for a robot without.

    Shape k's pose is its body's frame (the base for body 0) times its ``origin``; m.
    """
    if not isinstance(robot, ChainRobot) or not robot.collision:  # only URDF chains have shapes
        return jnp.zeros((0, 4, 4))
    shapes = robot.collision
    frames = jnp.concatenate([robot.base[None], robot.link_frames(jnp.asarray(q, dtype=float))])
    body = jnp.asarray([s.body for s in shapes])
    local = jnp.asarray([s.origin for s in shapes], dtype=float)
    return jnp.einsum("kij,kjl->kil", frames[body], local)
