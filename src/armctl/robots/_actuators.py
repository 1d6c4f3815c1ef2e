"""Actuator data of a robot as the plant takes it: the joint friction.

The reflected rotor inertia (``armature``, ``J_m G^2``) needs nothing here: it is part of M(q)
(:meth:`DHRobot.mass_matrix`, :meth:`ChainRobot.mass_matrix`) and of the recursive inverse
dynamics, so the plant and any controller whose model is the robot use it.
"""

import jax.numpy as jnp
from jaxtyping import Array, Float

from ._robot import AbstractRobot


def joint_friction(robot: AbstractRobot) -> tuple[Float[Array, " n"], Float[Array, " n"]]:
    """The robot's joint friction ``(viscous, coulomb)`` (N m s/rad, N m; zeros if unstated).

    For the plant: ``Plant(robot, viscous=..., coulomb=...)`` makes ``<dynamics damping
    friction>`` of a URDF, or ``viscous``/``coulomb`` of a robot file, the simulated friction.
    """
    zero = jnp.zeros(robot.n)
    viscous, coulomb = robot.friction_of
    return (zero if viscous is None else viscous), (zero if coulomb is None else coulomb)
