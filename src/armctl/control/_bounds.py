"""Saturation bounds on alpha (000 section 4.3.1, eq 5.7, 5.43).

The saturated law (4.42) commands ``u = dV/dq(q) + gamma - alpha tanh(beta z)``;
|u_i| stays within the torque limit u_max,i for every state in the joint range if

    alpha_i <= u_max,i - max_q |dV/dq_i(q)| - max_t |gamma_i(t)|.

Both maxima are kept by :mod:`armctl._memo`, in memory and under ``$ARMCTL_CACHE_DIR``:
the gravity maximum per robot (its numbers and joint box) and search settings, the gamma
maximum per robot, reference and sample times.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .._memo import cached
from ..robots import AbstractRobot, gravity_torque
from ._feedforward import gamma_bound

#: Projected gradient ascent in gravity_bound: fixed step size (rad per N m of gradient)
#: and the most steps.  A weakly coupled joint converges slowly (PERA-5's wrist bends
#: |dV/dq2| by only m3 g L3 / 3 = 0.13 N m, a contraction of about 1 - STEP * 0.13 per
#: step); 200 steps left |dV/dq2| 5e-4 N m short of its maximum 1.41264, 2000 reach it to
#: 1e-12.
STEP = 0.05
ASCENT_STEPS = 2000
#: The ascent stops early once no start moves more than this in one step, rad.  Where the
#: steps shrink geometrically along a curvature c (N m / rad^2) the steps left would add at
#: most ASCENT_TOL^2 / (2 STEP^2 c) to the value: 1.5e-17 N m on PERA-5's wrist.
ASCENT_TOL = 1e-10
#: Central-difference step of the ascent's gradient, rad: its truncation error (h^2 / 6
#: times a third derivative of a few N m) and round-off (1e-16 |dV/dq| / h) stay near
#: 1e-10 N m / rad, below what moves a step by ASCENT_TOL.
FD_STEP = 1e-5
#: The lattice {lo, centre, hi}^n of the joint box is a candidate set while it has at most
#: this many states (n <= 7), the 2^n corners while they are at most MAX_CORNERS (n <= 10).
#: The lattice holds the states where a potential of links that hang or stand (a joint at
#: an end or mid-range) peaks; without it the ascents on wam7's wrist end 1e-7 short, on a
#: ridge where they creep.  Its size is capped: it grows as 3^n.
MAX_LATTICE = 3**7
MAX_CORNERS = 1024
#: Ascent starts per joint: that joint's best candidates.
STARTS = 8


def _box(robot: AbstractRobot) -> tuple[np.ndarray, np.ndarray]:
    """The joint box searched, rad: the joint limits, within [-pi, pi] (V is 2 pi periodic)."""
    lo, hi = np.asarray(robot.joint_limits, dtype=float).T
    return np.maximum(lo, -np.pi), np.minimum(hi, np.pi)


def _candidates(lo: np.ndarray, hi: np.ndarray, samples: int, seed: int) -> np.ndarray:
    """The states evaluated before the ascent, (m, n) rad.

    ``samples`` uniform random states, then the lattice {lo, centre, hi}^n while 3^n <=
    MAX_LATTICE; for more joints, the 2^n corners while 2^n <= MAX_CORNERS (the maximum
    of a trigonometric potential often sits on one), the centre, and the centre with one
    coordinate at either end (2n + 1 states)."""
    n = len(lo)
    rng = np.random.default_rng(seed)
    parts = [rng.uniform(lo, hi, size=(samples, n))]
    centre = 0.5 * (lo + hi)
    if 3**n <= MAX_LATTICE:
        levels = np.stack([lo, centre, hi])  # (3, n)
        index = np.array(np.meshgrid(*[np.arange(3)] * n)).reshape(n, -1)
        parts.append(levels[index, np.arange(n)[:, None]].T)
        return np.concatenate(parts)
    if 2**n <= MAX_CORNERS:
        pick = (np.arange(2**n)[:, None] >> np.arange(n)) & 1
        parts.append(np.where(pick == 1, hi, lo))
    axes = np.repeat(centre[None], 2 * n, axis=0)
    axes[np.arange(n), np.arange(n)] = lo
    axes[n + np.arange(n), np.arange(n)] = hi
    parts += [centre[None], axes]
    return np.concatenate(parts)


@eqx.filter_jit
def _search(robot: AbstractRobot, qs, lo, hi):
    """max |dV/dq_i| over the candidates qs and the ascents from each joint's best ones.

    One compiled function per robot structure and candidate count: the robot's numbers
    and the box are arguments.  The ascent's gradient is the central difference of
    |dV/dq_i| (2n + 1 evaluations of dV/dq per start and step), which compiles as the
    plain potential gradient: a reverse- or forward-mode derivative of it compiles three
    or two times longer, a cost paid on every cold start.  It only steers the ascent;
    every value counted is dV/dq itself at a state inside the box."""
    n = qs.shape[1]
    vals = jnp.abs(jax.vmap(lambda q: gravity_torque(robot, q))(qs))
    k = min(STARTS, qs.shape[0])
    starts = qs[jax.lax.top_k(vals.T, k)[1]].reshape(n * k, n)
    joint = jnp.repeat(jnp.arange(n), k)
    probe = jnp.concatenate([jnp.zeros((1, n)), FD_STEP * jnp.eye(n), -FD_STEP * jnp.eye(n)])

    def value_and_grad(q, i):
        a = jnp.abs(jax.vmap(lambda d: gravity_torque(robot, q + d)[i])(probe))
        return a[0], (a[1 : n + 1] - a[n + 1 :]) / (2 * FD_STEP)

    batched = jax.vmap(value_and_grad)

    def going(carry):
        step, _, _, moved = carry
        return (step < ASCENT_STEPS) & (moved > ASCENT_TOL)

    def ascend(carry):
        step, q, best, _ = carry
        v, g = batched(q, joint)
        q_next = jnp.clip(q + STEP * g, lo[None, :], hi[None, :])  # the box of every start
        return step + 1, q_next, jnp.maximum(best, v), jnp.max(jnp.abs(q_next - q))

    init = (0, starts, jnp.zeros(n * k), jnp.asarray(jnp.inf))
    _, q, best, _ = jax.lax.while_loop(going, ascend, init)
    # every state visited counts, the last one too
    best = jnp.maximum(best, batched(q, joint)[0])
    return jnp.maximum(vals.max(axis=0), best.reshape(n, k).max(axis=1))


def gravity_bound(robot: AbstractRobot, samples: int = 20000, seed: int = 0) -> np.ndarray:
    """max over the joint-limit box of |dV/dq_i| (the N(q) of 000 eq 2.34), per joint, N m.

    Candidates (:func:`_candidates`: ``samples`` random states and the lattice
    {lo, centre, hi}^n of the box while it has at most MAX_LATTICE states, else its corners
    while at most MAX_CORNERS, its centre and axis points), then projected
    gradient ascent of |dV/dq_i| from the STARTS best candidates of each joint i, with
    ``q <- clip(q + STEP d|dV/dq_i|/dq, lo, hi)`` (the derivative by central differences)
    until no start moves more than
    ASCENT_TOL (at most ASCENT_STEPS steps; the projection reaches a face or corner of the
    box exactly).  The result is the largest value found at any candidate or step, so it
    can only fall short of the true maximum.  Cached per robot (numbers and joint box),
    ``samples`` and ``seed`` (:mod:`armctl._memo`).
    """
    lo, hi = _box(robot)

    def compute():
        qs = _candidates(lo, hi, samples, seed)
        return _search(robot, jnp.asarray(qs), jnp.asarray(lo), jnp.asarray(hi))

    return cached("gravity_bound", (robot, lo, hi, samples, seed), compute, len(lo))


def alpha_bound(
    robot: AbstractRobot,
    reference,
    t: Float[Array, " k"],
    torque_limits: Float[Array, " n"] | None = None,
) -> dict[str, np.ndarray]:
    """The alpha bound of (5.7) and its two ingredients, N m: ``{"alpha", "gravity", "gamma"}``.

    ``alpha = u_max - max_q |dV/dq| - max_t |gamma(t)|`` with u_max the robot's torque
    limits unless ``torque_limits`` is given; the gamma maximum (5.6, 5.42) is over the
    sample times ``t`` (s) and cached per robot, reference and ``t``."""
    u_max = np.asarray(robot.torque_limits if torque_limits is None else torque_limits)
    grav = gravity_bound(robot)
    times = np.asarray(t, dtype=float)
    gam = cached(
        "gamma_bound",
        (robot, reference, times),
        lambda: gamma_bound(robot, reference, jnp.asarray(times)),
        robot.n,
    )
    return {"alpha": u_max - grav - gam, "gravity": grav, "gamma": gam}


def saturation_bound(controller, reference, t: Float[Array, " k"]) -> np.ndarray | None:
    """The bound (5.7) on the law's saturated gain (``type(controller).saturated_gain``) for
    its internal model over the sample times ``t``, N m per joint; None for a law without one.
    """
    if type(controller).saturated_gain is None:
        return None
    return np.asarray(alpha_bound(controller.robot, reference, t)["alpha"], dtype=float)
