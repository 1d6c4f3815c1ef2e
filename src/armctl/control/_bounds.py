"""Saturation bounds on alpha (000 section 4.3.1, eq 5.7, 5.43).

The saturated law (4.42) commands ``u = dV/dq(q) + gamma - alpha tanh(beta z)``;
|u_i| stays within the torque limit u_max,i for every state in the joint range if

    alpha_i <= u_max,i - max_q |dV/dq_i(q)| - max_t |gamma_i(t)|.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from ..robots import AbstractRobot, gravity_torque
from ._feedforward import gamma_bound

#: Projected gradient ascent in gravity_bound: fixed step size and number of steps.
#: A weakly coupled joint converges slowly (PERA-5's wrist bends |dV/dq2| by only
#: m3 g L3 / 3 = 0.13 N m, a contraction of about 1 - STEP * 0.13 per step); 200 steps
#: left |dV/dq2| 5e-4 N m short of its maximum 1.41264, 2000 reach it to 1e-12.
STEP = 0.05
ASCENT_STEPS = 2000


@eqx.filter_jit
def _gravity_abs(robot: AbstractRobot, qs):
    """|dV/dq(q)| at each row of qs."""
    return jnp.abs(jax.vmap(lambda q: gravity_torque(robot, q))(qs))


@eqx.filter_jit
def _ascend(robot: AbstractRobot, starts, lo, hi):
    """Projected gradient ascent of |dV/dq_i| from starts[i] (8 states per joint i), all
    joints at once; returns the largest value reached for each joint."""

    def joint(i, start):
        def f(q):
            return jnp.abs(gravity_torque(robot, q)[i])

        step = jax.vmap(lambda q: jnp.clip(q + STEP * jax.grad(f)(q), lo, hi))
        q = jax.lax.fori_loop(0, ASCENT_STEPS, lambda _, q: step(q), start)
        return jnp.max(jax.vmap(f)(q))

    return jax.vmap(joint)(jnp.arange(starts.shape[0]), starts)


def gravity_bound(robot: AbstractRobot, samples: int = 20000, seed: int = 0) -> np.ndarray:
    """max over the joint-limit box of |dV/dq_i|, per joint, N m.

    Dense random sampling, then projected gradient ascent from the best samples
    of each joint (the maximum of a trigonometric potential often sits on a
    face or corner of the box, which the projection reaches exactly).  The result
    is the largest value found, so it can only fall short of the true maximum.
    The two steps are compiled once per robot structure (the robot's numbers are
    arguments, so the persistent compilation cache serves every robot of that shape).
    """
    lo, hi = np.asarray(robot.joint_limits, dtype=float).T
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    rng = np.random.default_rng(seed)
    corners = (
        np.array(np.meshgrid(*[[a, 0.5 * (a + b), b] for a, b in zip(lo, hi)]))
        .reshape(len(lo), -1)
        .T
    )
    qs = np.concatenate([rng.uniform(lo, hi, size=(samples, len(lo))), corners])
    vals = np.asarray(_gravity_abs(robot, jnp.asarray(qs)))
    best = vals.max(axis=0)
    starts = np.stack([qs[np.argsort(vals[:, i])[-8:]] for i in range(len(lo))])
    ascended = np.asarray(_ascend(robot, jnp.asarray(starts), jnp.asarray(lo), jnp.asarray(hi)))
    return np.maximum(best, ascended)


_gamma_bound_jit = eqx.filter_jit(gamma_bound)


def alpha_bound(
    robot: AbstractRobot,
    reference,
    t: Float[Array, " k"],
    torque_limits: Float[Array, " n"] | None = None,
) -> dict[str, np.ndarray]:
    """The alpha bound and its two ingredients: ``{"alpha", "gravity", "gamma"}``."""
    u_max = np.asarray(robot.torque_limits if torque_limits is None else torque_limits)
    grav = gravity_bound(robot)
    gam = np.asarray(_gamma_bound_jit(robot, reference, jnp.asarray(t, dtype=float)))
    return {"alpha": u_max - grav - gam, "gravity": grav, "gamma": gam}
