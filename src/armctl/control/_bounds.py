"""Saturation bounds on alpha (000 section 4.3.1, eq 5.7, 5.43).

The saturated law (4.42) commands ``u = dV/dq(q) + gamma - alpha tanh(beta z)``;
|u_i| stays within the torque limit u_max,i for every state in the joint range if

    alpha_i <= u_max,i - max_q |dV/dq_i(q)| - max_t |gamma_i(t)|.

Both maxima are computed without compiling a search: for a DH or URDF robot by the
recursive algorithms in NumPy (:mod:`armctl.robots.numeric`), for a printed model (whose V
is an expression) with its derivatives by JAX autodiff, in small compiled functions of one
shape.  Both are kept by :mod:`armctl._memo`, in memory and under ``$ARMCTL_CACHE_DIR``: the
gravity maximum per robot (its numbers and joint box) and search settings, the gamma
maximum per robot, reference and sample times.
"""

from collections.abc import Callable

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .._memo import cached
from ..robots import AbstractRobot, gravity_torque, numeric, robot_arrays
from ._feedforward import gamma_inverse_dynamics

#: The 2^n corners of the joint box are candidates while they are at most this many
#: (n <= 10); beyond, only the centre and its axis points join the random samples.
MAX_CORNERS = 1024
#: Newton starts per joint: that joint's best candidates.
STARTS = 8
#: At most this many Newton steps per start; a start stops once its step moves it less
#: than STEP_TOL (rad), or once no step halved HALVINGS times gains more than ASCENT_TOL
#: relative (what is left to gain is round-off).  From a start in the basin of a regular
#: maximum the ascent converges quadratically: a handful of steps.
NEWTON_STEPS = 100
STEP_TOL = 1e-13
HALVINGS = 30
ASCENT_TOL = 1e-15
#: Eigenvalues of |H| are raised to this fraction of its largest (and at least EIG_FLOOR,
#: N m / rad^2), so that a flat direction gives a long but finite step, which the
#: projection and the halving then cut back.
EIG_FRACTION = 1e-10
EIG_FLOOR = 1e-12


def _box(robot: AbstractRobot) -> tuple[np.ndarray, np.ndarray]:
    """The joint box searched, rad: the joint limits, within [-pi, pi] (V is 2 pi periodic)."""
    lo, hi = np.asarray(robot.joint_limits, dtype=float).T
    return np.maximum(lo, -np.pi), np.minimum(hi, np.pi)


def _candidates(lo: np.ndarray, hi: np.ndarray, samples: int, seed: int) -> np.ndarray:
    """The states evaluated before the ascent, (m, n) rad: ``samples`` uniform random states,
    the 2^n corners while 2^n <= MAX_CORNERS (the maximum of a trigonometric potential often
    sits on one), the centre and the centre with one coordinate at either end (2n + 1
    states): at most samples + MAX_CORNERS + 2n + 1 states for any n, no grid."""
    n = len(lo)
    rng = np.random.default_rng(seed)
    parts = [rng.uniform(lo, hi, size=(samples, n))]
    if 2**n <= MAX_CORNERS:
        pick = (np.arange(2**n)[:, None] >> np.arange(n)) & 1
        parts.append(np.where(pick == 1, hi, lo))
    centre = 0.5 * (lo + hi)
    axes = np.repeat(centre[None], 2 * n, axis=0)
    axes[np.arange(n), np.arange(n)] = lo
    axes[n + np.arange(n), np.arange(n)] = hi
    parts += [centre[None], axes]
    return np.concatenate(parts)


def _newton(values: Callable, derivatives: Callable, q: np.ndarray, joint: np.ndarray,
            lo: np.ndarray, hi: np.ndarray) -> np.ndarray:  # fmt: skip
    """The largest |N_i| reached from each start (q (m, n), i = joint (m,)) by a projected
    Newton ascent within the box [lo, hi], N m.

    Each start ascends s N_i, s the sign of N_i at the start.  A step solves ``|H_ff| d =
    g_f`` on the free joints (those not held at a bound by their gradient g; |H| the
    Hessian H with its eigenvalues made positive, so that d ascends where N_i is not
    concave), is projected onto the box and halved until it ascends.  Every value counted is
    N_i itself at a state inside the box, so the result can only fall short of the true
    maximum.  ``values(q, joint)`` gives N_i, ``derivatives(q, joint)`` (N_i, g, H)."""
    start = values(q, joint)
    sign = np.where(start < 0, -1.0, 1.0)
    best = np.abs(start)
    active = np.ones(len(q), dtype=bool)
    eye = np.eye(q.shape[1])
    for _ in range(NEWTON_STEPS):
        if not active.any():
            break
        # every start is evaluated: one shape for the compiled derivatives of a printed model
        f, g, H = derivatives(q, joint)
        f, g, H = sign * f, sign[:, None] * g, sign[:, None, None] * H
        held = ((q <= lo) & (g < 0)) | ((q >= hi) & (g > 0))
        free = ~held
        Hf = np.where(free[:, :, None] & free[:, None, :], -H, 0.0) + held[:, :, None] * eye
        w, V = np.linalg.eigh(Hf)
        floor = np.maximum(EIG_FRACTION * np.max(np.abs(w), axis=1, keepdims=True), EIG_FLOOR)
        Vg = np.matmul(np.swapaxes(V, 1, 2), (free * g)[:, :, None])[:, :, 0]
        d = np.matmul(V, (Vg / np.maximum(np.abs(w), floor))[:, :, None])[:, :, 0]
        t = np.where(active, 1.0, 0.0)  # the step length tried, per start
        moved = np.zeros(len(q), dtype=bool)
        trial = q.copy()
        for _ in range(HALVINGS):
            todo = np.flatnonzero(~moved & (t > 0))
            if not todo.size:
                break
            cand = np.clip(q[todo] + t[todo, None] * d[todo], lo, hi)
            gain = sign[todo] * values(cand, joint[todo]) - f[todo]
            up = gain > ASCENT_TOL * np.abs(f[todo])
            trial[todo[up]], moved[todo[up]] = cand[up], True
            t[todo[~up]] *= 0.5
        step = np.max(np.abs(trial - q), axis=1)
        q = trial
        best = np.maximum(best, np.abs(values(q, joint)))
        active &= moved & (step >= STEP_TOL)
    return best


def _numpy_kernels(arrays: numeric.RobotArrays):
    """N of every candidate, N_i and (N_i, dN_i/dq, d^2 N_i/dq^2) by the recursive algorithms."""

    def all_values(qs):
        return numeric.gravity_torque(arrays, qs)

    def values(q, joint):
        return np.take_along_axis(all_values(q), joint[:, None], axis=1)[:, 0]

    def derivatives(q, joint):
        return numeric.gravity_derivatives(arrays, q, joint)

    return all_values, values, derivatives


@eqx.filter_jit
def _jax_values(robot: AbstractRobot, qs):
    return jax.vmap(lambda q: gravity_torque(robot, q))(qs)


@eqx.filter_jit
def _jax_derivatives(robot: AbstractRobot, qs, joint):
    def one(q, i):
        def f(y):
            return gravity_torque(robot, y)[i]

        return f(q), jax.grad(f)(q), jax.hessian(f)(q)

    return jax.vmap(one)(qs, joint)


def _jax_kernels(robot: AbstractRobot, size: int):
    """The same for a robot without a recursive form (a printed model), by autodiff; the
    Newton calls are padded to ``size`` states (one shape: compiled once)."""

    def padded(x):
        return jnp.asarray(np.concatenate([x, np.repeat(x[:1], size - len(x), axis=0)]))

    def all_values(qs):
        return np.asarray(_jax_values(robot, jnp.asarray(qs)))

    def values(q, joint):
        N = np.asarray(_jax_values(robot, padded(q)))[: len(q)]
        return np.take_along_axis(N, joint[:, None], axis=1)[:, 0]

    def derivatives(q, joint):
        out = _jax_derivatives(robot, padded(q), padded(joint))
        return tuple(np.asarray(x)[: len(q)] for x in out)

    return all_values, values, derivatives


def _search(robot: AbstractRobot, qs: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """max |dV/dq_i| over the candidates qs and the Newton ascents from each joint's best."""
    n = qs.shape[1]
    k = min(STARTS, qs.shape[0])
    arrays = robot_arrays(robot)
    if arrays is not None:
        all_values, values, derivatives = _numpy_kernels(arrays)
    else:
        all_values, values, derivatives = _jax_kernels(robot, n * k)
    vals = np.abs(all_values(qs))
    order = np.argsort(-vals, axis=0, kind="stable")[:k]  # (k, n): each joint's best
    starts = qs[order.T.reshape(-1)]
    joint = np.repeat(np.arange(n), k)
    best = _newton(values, derivatives, starts, joint, lo, hi)
    return np.maximum(vals.max(axis=0), best.reshape(n, k).max(axis=1))


def gravity_bound(robot: AbstractRobot, samples: int = 20000, seed: int = 0) -> np.ndarray:
    """max over the joint-limit box of |dV/dq_i| (the N(q) of 000 eq 2.34), per joint, N m.

    Candidates (:func:`_candidates`: ``samples`` random states, the box's corners while
    there are at most MAX_CORNERS, its centre and axis points), then a projected Newton
    ascent of |dV/dq_i| (:func:`_newton`) from the STARTS best candidates of each joint i,
    with the exact gradient and Hessian of dV/dq_i (the recursive formulas of
    :func:`armctl.robots.numeric.gravity_derivatives`, or autodiff for a printed model).  The
    result is the largest value found at a candidate or a step, so it can only fall short of
    the true maximum; the tests compare it with dense searches of the box.  Nothing is
    compiled for a DH or URDF robot, and a step costs O(n^3) per start: nothing grows as a
    grid.  Cached per robot (numbers and joint box), ``samples`` and ``seed``
    (:mod:`armctl._memo`).
    """
    lo, hi = _box(robot)

    def compute():
        return _search(robot, _candidates(lo, hi, samples, seed), lo, hi)

    return cached("gravity_bound", (robot, lo, hi, samples, seed), compute, len(lo))


@eqx.filter_jit
def _reference_samples(reference, times):
    return jax.vmap(reference.sample)(times)


@eqx.filter_jit
def _jax_gammas(robot: AbstractRobot, reference, times):
    return jax.vmap(lambda s: gamma_inverse_dynamics(robot, reference.sample(s)))(times)


def _gamma_maximum(robot: AbstractRobot, reference, times: np.ndarray) -> np.ndarray:
    """max_t |gamma_i(t)| over the sample times (000 eq 5.6, 5.42), N m, gamma as the inverse
    dynamics without gravity ``M(q_d) qdd_d + C(q_d, qd_d) qd_d`` (equal to the (5.34) form of
    :func:`armctl.control.gamma` to round-off): the reference sampled in one small compiled
    call, the torques by the NumPy recursive Newton-Euler algorithm (for a printed model, the
    JAX kernel)."""
    t = jnp.asarray(times)
    arrays = robot_arrays(robot)
    if arrays is None:
        g = np.asarray(_jax_gammas(robot, reference, t))
    else:
        s = _reference_samples(reference, t)
        q, qd, qdd = (np.asarray(x) for x in (s.q, s.qd, s.qdd))
        g = numeric.inertial_torque(arrays, q, qd, qdd)
    return np.max(np.abs(g), axis=0)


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
        lambda: _gamma_maximum(robot, reference, times),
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
