"""Inverse kinematics for position tasks: damped least squares on the autodiff Jacobian.

The thesis used the Robotics Toolbox's masked ``ikine`` (000 Appendix F: position only,
``'mask', [1 1 1 0 0 0]``), one point at a time from q = 0.  armctl solves the same
problem for any :class:`~armctl.robots.AbstractRobot`, redundant or not:

    minimise  |p(q) - x|^2 (+ w^2 |a(q) x a*|^2 for an optional tool-axis target)
    over q in the joint-limit box,

by Levenberg-Marquardt: the step ``dq = J^T (J J^T + lambda^2 I)^-1 e`` (damped least
squares; for a redundant arm the minimum-norm step), accepted only if it lowers the
residual (lambda shrinks) and retried with more damping otherwise (lambda grows), each
iterate projected onto the joint limits (clipping).  ``J`` is the position rows of
:func:`armctl.robots.jacobian` (autodiff of the forward kinematics).

Along a curve every point starts from the previous solution (warm start, ``lax.scan``),
which keeps the solution on one branch and makes it continuous; a point that fails from
the warm start is retried from a few fixed seeds.  A point that still misses by more than
``tol`` raises :class:`UnreachableError` naming the point and the distance.
"""

from dataclasses import dataclass

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .. import _linalg
from ..errors import InputError
from ..robots import AbstractRobot, jacobian


class UnreachableError(InputError):
    """A target the arm cannot reach within its joint limits (names the point and the miss)."""


class IKSettings(eqx.Module):
    """Levenberg-Marquardt settings (all static: part of the compiled solver).

    - ``tol``: accepted residual, m (the thesis's toolbox default is about 1e-10 of
      its own norm; 1e-9 m here).
    - ``max_iter``: iterations per point.
    - ``damping``: initial lambda, m (the damping of the least-squares step).
    - ``axis_weight``: weight of the tool-axis residual (m per unit of sin(angle)).
    """

    tol: float = eqx.field(static=True, default=1e-9)
    max_iter: int = eqx.field(static=True, default=100)
    damping: float = eqx.field(static=True, default=1e-3)
    axis_weight: float = eqx.field(static=True, default=0.1)


@dataclass(frozen=True)
class IKReport:
    """The result of :func:`solve_ik` along a list of targets.

    - ``q`` (k, n): joint solutions, rad; ``residual`` (k,): |p(q) - x| in m (with the
      weighted axis residual if an axis was asked); ``iterations`` (k,);
    - ``max_residual``: the largest residual, m; ``worst``: its index.
    """

    q: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray
    position_error: np.ndarray

    @property
    def max_residual(self) -> float:
        return float(np.max(self.residual))

    @property
    def worst(self) -> int:
        return int(np.argmax(self.residual))

    def summary(self) -> str:
        return (
            f"{len(self.q)} points, max residual {self.max_residual:.3g} m (point "
            f"{self.worst + 1}), max position error {float(np.max(self.position_error)):.3g} m"
        )


def _residual(robot: AbstractRobot, q, x, axis_target, axis_local, w):
    T = robot.tool_frame(q)
    e = x - T[:3, 3]
    if axis_target is None:
        return e
    a = T[:3, :3] @ axis_local
    return jnp.concatenate([e, w * jnp.cross(a, axis_target)])


def _solve_point(robot, q0, x, axis_target, axis_local, settings: IKSettings):
    """LM iterations from q0 to target x (a lax.while_loop); returns (q, |e|, iterations)."""
    lo, hi = robot.joint_limits[:, 0], robot.joint_limits[:, 1]
    w = settings.axis_weight

    def res(q):
        return _residual(robot, q, x, axis_target, axis_local, w)

    def jac(q):
        if axis_target is None:
            return jacobian(robot, q)[:3]
        return jax.jacfwd(lambda q_: -res(q_))(q)

    def cond(state):
        q, e2, lam, k = state
        return (e2 > settings.tol**2) & (k < settings.max_iter)

    def body(state):
        q, e2, lam, k = state
        e = res(q)
        J = jac(q)
        m = J.shape[0]
        A = J @ J.T + lam**2 * jnp.eye(m)
        dq = J.T @ _linalg.solve_spd(A, e)
        q_new = jnp.clip(q + dq, lo, hi)
        e_new = res(q_new)
        e2_new = e_new @ e_new
        better = e2_new < e2
        q = jnp.where(better, q_new, q)
        e2 = jnp.where(better, e2_new, e2)
        lam = jnp.where(better, jnp.maximum(lam * 0.3, 1e-12), lam * 4.0)
        return q, e2, lam, k + 1

    q0 = jnp.clip(q0, lo, hi)
    e0 = res(q0)
    state = (q0, e0 @ e0, jnp.asarray(settings.damping), jnp.asarray(0))
    q, e2, _, k = jax.lax.while_loop(cond, body, state)
    return q, jnp.sqrt(e2), k


@eqx.filter_jit
def _solve_curve(robot, q0, targets, axis_targets, axis_local, settings):
    def step(q_prev, inp):
        x, a = inp
        q, r, k = _solve_point(robot, q_prev, x, a, axis_local, settings)
        p_err = jnp.linalg.norm(robot.tool_frame(q)[:3, 3] - x)
        return q, (q, r, k, p_err)

    if axis_targets is None:
        _, out = jax.lax.scan(lambda c, x: step(c, (x, None)), q0, targets)
    else:
        _, out = jax.lax.scan(step, q0, (targets, axis_targets))
    return out


@eqx.filter_jit
def _solve_each(robot, seeds, targets, axis_targets, axis_local, settings):
    """Every target from every seed, independently (vmapped): the retry for failed points."""

    def one(q0, x, a):
        q, r, k = _solve_point(robot, q0, x, a, axis_local, settings)
        return q, r, k, jnp.linalg.norm(robot.tool_frame(q)[:3, 3] - x)

    if axis_targets is None:
        f = jax.vmap(lambda x: jax.vmap(lambda s: one(s, x, None))(seeds))
        return f(targets)
    f = jax.vmap(lambda x, a: jax.vmap(lambda s: one(s, x, a))(seeds))
    return f(targets, axis_targets)


def _seeds(robot: AbstractRobot, q0) -> jnp.ndarray:
    lo, hi = np.asarray(robot.joint_limits, dtype=float).T
    lo, hi = np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi)
    mid = 0.5 * (lo + hi)
    rng = np.random.default_rng(0)
    rand = lo + (hi - lo) * rng.uniform(0.1, 0.9, size=(6, robot.n))
    return jnp.asarray(np.vstack([np.asarray(q0, dtype=float), np.zeros(robot.n), mid, rand]))


def solve_ik(
    robot: AbstractRobot,
    targets,
    q0=None,
    *,
    axis=None,
    tool_axis=(1.0, 0.0, 0.0),
    tol: float = 1e-9,
    max_iter: int = 100,
    damping: float = 1e-3,
    axis_weight: float = 0.1,
    accept: float | None = None,
    raise_on_failure: bool = True,
) -> IKReport:
    """Joint positions that put the tool point on each target, in order.

    **Arguments:**

    - ``robot``: any robot; ``targets``: (k, 3) world points, m (or one point (3,)).
    - ``q0``: the start of the first point (default: the middle of the joint limits,
      clipped; the thesis's toolbox starts at 0).
    - ``axis``: optional (3,) or (k, 3) world direction(s) the tool's ``tool_axis``
      (in the tool frame; default its x, the PERA's marker) should point along; two more
      equations, so a 5-joint arm is square (PERA-5: marker normal to the canvas).
    - ``tol``: residual at which a point is solved, m; ``max_iter``, ``damping``,
      ``axis_weight``: see :class:`IKSettings`.
    - ``accept``: residual above which a point counts as unreachable (default
      ``max(1e3 tol, 1e-6)`` m, i.e. 1 micrometre).
    - ``raise_on_failure``: raise :class:`UnreachableError` for the first point that
      misses by more than ``accept`` (else return the report and let the caller look).

    **Returns:** an :class:`IKReport`.
    """
    x = np.asarray(targets, dtype=float)
    if x.ndim == 1:
        x = x[None]
    if x.ndim != 2 or x.shape[1] != 3 or len(x) == 0:
        raise InputError(f"inverse kinematics: targets must be (k, 3) points, got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise InputError("inverse kinematics: targets contain NaN or Inf")
    lo, hi = np.asarray(robot.joint_limits, dtype=float).T
    lo, hi = np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi)
    q0 = 0.5 * (lo + hi) if q0 is None else np.asarray(q0, dtype=float)
    if q0.shape != (robot.n,):
        raise InputError(f"inverse kinematics: q0 must have {robot.n} entries, got {q0.shape}")
    axes = None
    if axis is not None:
        a = np.asarray(axis, dtype=float)
        a = np.broadcast_to(a, x.shape) if a.ndim == 1 else a
        if a.shape != x.shape:
            raise InputError(f"inverse kinematics: axis must be (3,) or (k, 3), got {a.shape}")
        axes = jnp.asarray(a / np.linalg.norm(a, axis=1, keepdims=True))
    settings = IKSettings(tol=tol, max_iter=max_iter, damping=damping, axis_weight=axis_weight)
    local = jnp.asarray(tool_axis, dtype=float)
    q, r, k, perr = (
        np.array(v)
        for v in _solve_curve(robot, jnp.asarray(q0), jnp.asarray(x), axes, local, settings)
    )
    accept = max(1e3 * tol, 1e-6) if accept is None else accept
    bad = np.flatnonzero(r > accept)
    if bad.size:  # retry those from fixed seeds, keep the best
        seeds = _seeds(robot, q0)
        qs, rs, ks, ps = (
            np.asarray(v)
            for v in _solve_each(
                robot,
                seeds,
                jnp.asarray(x[bad]),
                None if axes is None else axes[bad],
                local,
                settings,
            )
        )
        best = np.argmin(rs, axis=1)
        for j, i in enumerate(bad):
            if rs[j, best[j]] < r[i]:
                q[i], r[i], k[i], perr[i] = (
                    qs[j, best[j]],
                    rs[j, best[j]],
                    ks[j, best[j]],
                    ps[j, best[j]],
                )
    report = IKReport(q=q, residual=r, iterations=k, position_error=perr)
    bad = np.flatnonzero(r > accept)
    if bad.size and raise_on_failure:
        i = int(bad[0])
        reached = np.asarray(robot.tool_frame(jnp.asarray(q[i]))[:3, 3])
        raise UnreachableError(
            f"inverse kinematics: point {i + 1} of {len(x)} at ({x[i, 0]:.4g}, {x[i, 1]:.4g}, "
            f"{x[i, 2]:.4g}) m is out of reach of '{robot.name}' within its joint limits: the "
            f"closest the tool gets is {perr[i] * 1e3:.3g} mm away, at ({reached[0]:.4g}, "
            f"{reached[1]:.4g}, {reached[2]:.4g}) m ({bad.size} of {len(x)} points unreachable)"
        )
    return report
