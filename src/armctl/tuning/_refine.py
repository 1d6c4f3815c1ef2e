"""Gradient refinement of tuned gains through the simulator.

After the batched search (:mod:`armctl.tuning.search`) has found a good candidate, the
run is differentiable in the gains wherever the simulation is (a fixed-step integration of
the smooth closed loop of 000 Theorem 4.3): ``jax.value_and_grad`` through the whole
closed-loop run gives the gradient of a smooth surrogate of the objective with respect to
the search coordinates (the unit cube of log10 gains, :class:`~armctl.tuning.search.Space`).

* ``tracking``: the surrogate is the L^p mean of ``|q - q_d|`` over the window (all samples
  and joints, ``p = 16``), a smooth stand-in for the max; the *true* max is what is scored.
* ``energy``: ``int sum_i u_i^2 dt`` itself (smooth); the tracking bound stays a hard
  constraint, checked on every step.

The step is projected gradient descent in the unit cube with the gradient scaled to unit
max-norm (the coordinate with the largest sensitivity moves by ``step``) and a trust
region: a step that is infeasible or does not lower the true cost is undone and the step
halved; an accepted one grows it by 1.2.  The cube's bounds keep the hard constraints that
the search builds in (positivity, alpha within the saturation bound (5.7)); the others
(torque limits, divergence, the tracking bound of ``energy``) are scored on every step as
in the search (:func:`~armctl.tuning.search.score`).  So the refined best is never worse
than the start.

Not differentiable, hence refused: experiment scenarios (quantised encoders and counts
rounded to integers make the measured run piecewise constant in the gains) and the
``overshoot`` objective (a max over a first crossing).
"""

from collections.abc import Callable
from dataclasses import dataclass, field

import jax
import jax.numpy as jnp
import numpy as np

from ..errors import InputError
from ._search import GAINS, Problem, Space, score

#: exponent of the L^p surrogate of the max tracking error
SURROGATE_P = 16
#: first step, in unit-cube coordinates (a fraction of each log10 range)
STEP0 = 0.05
#: below this step (unit-cube coordinates) the refinement stops
STEP_MIN = 1e-4
REFINABLE = ("tracking", "energy")


@dataclass
class Refinement:
    """Every refinement step: the gains tried, the search's metrics for each and the
    surrogate's value and gradient norm there."""

    gains: list[dict[str, np.ndarray]] = field(default_factory=list)
    results: list[dict] = field(default_factory=list)
    surrogate: list[float] = field(default_factory=list)
    accepted: list[bool] = field(default_factory=list)


def check_refinable(problem: Problem) -> None:
    """One line for what cannot be refined by gradient (before any work)."""
    if problem.standin is not None:
        raise InputError(
            "--refine: an experiment scenario's measured run is not differentiable in the "
            "gains (quantised encoders, counts rounded to integers); tune it without --refine"
        )
    if problem.objective not in REFINABLE:
        raise InputError(
            f"--refine: the '{problem.objective}' objective is not differentiable; "
            f"use one of {', '.join(REFINABLE)}"
        )
    if problem.sim.get("adaptive"):
        raise InputError("--refine: adaptive steps are not differentiable here; use fixed steps")


def _gains_of_unit(space: Space, u):
    """JAX version of :meth:`Space.from_unit` for one point."""
    g = {}
    for i, name in enumerate(GAINS):
        x = u[i * space.n : (i + 1) * space.n]
        lo, hi = jnp.asarray(space.lo[name]), jnp.asarray(space.hi[name])
        g[name] = 10.0 ** (lo + x * (hi - lo))
    return g


def objective_fn(problem: Problem, space: Space) -> Callable:
    """``f(u) -> (surrogate, aux)`` of one candidate at unit-cube point ``u``: the worst
    surrogate over the plant family, and ``aux`` with the search's metrics (worst case)."""
    from ..sim import SimConfig, reference_sample, run_states

    keep = ("t1", "dt", "mode", "rate", "substeps", "solver", "save_every")
    cfg = SimConfig(**{k: v for k, v in problem.sim.items() if k in keep})
    c = problem.controller
    q0, qd0 = jnp.asarray(problem.q0), jnp.asarray(problem.qd0)
    window, p = float(problem.window), SURROGATE_P

    def f(u):
        g = _gains_of_unit(space, u)
        ctrl = type(c)(robot=c.robot, **g)  # type: ignore[attr-defined]
        worst = None
        for plant in problem.plants:
            out = run_states(plant, ctrl, problem.reference, q0, qd0, ctrl.init(), cfg)
            t, q, u_cmd = out["t"], out["q"], out["u"]
            q_ref = jax.vmap(lambda s: reference_sample(problem.reference, s).q)(t)
            inside = (t >= window - 1e-9)[:, None]
            e = jnp.where(inside, jnp.abs(q - q_ref), 0.0)
            e_max = jnp.max(e)
            scale = jax.lax.stop_gradient(jnp.maximum(e_max, 1e-300))
            count = jnp.sum(inside) * q.shape[1]
            soft = scale * (jnp.sum((e / scale) ** p) / count) ** (1.0 / p)
            u2 = jnp.sum(u_cmd**2, axis=-1)
            energy = jnp.sum(0.5 * (u2[1:] + u2[:-1]) * jnp.diff(t))
            bad = ~(jnp.all(jnp.isfinite(q)) & jnp.all(jnp.isfinite(out["qd"])))
            lo, hi = plant.robot.joint_limits.T
            bad |= jnp.any((q < lo - 1.0) | (q > hi + 1.0))
            m = {
                "surrogate": soft if problem.objective == "tracking" else energy,
                "tracking": e_max,
                "energy": energy,
                "max_u": jnp.max(jnp.abs(u_cmd), axis=0),
                "bad": bad,
            }
            worst = m if worst is None else {
                k: (worst[k] | m[k]) if k == "bad" else jnp.maximum(worst[k], m[k]) for k in m
            }  # fmt: skip
        assert worst is not None
        return worst["surrogate"], worst

    return f


def value_and_grad_fn(problem: Problem, space: Space) -> Callable:
    """The compiled ``u -> ((surrogate, aux), gradient)`` that :func:`refine` steps with."""
    return jax.jit(jax.value_and_grad(objective_fn(problem, space), has_aux=True))


def refine(
    problem: Problem,
    space: Space,
    start: dict[str, np.ndarray],
    steps: int,
    say: Callable[[str], None] | None = None,
    grad: Callable | None = None,
) -> Refinement:
    """``steps`` projected-gradient steps from the gains ``start`` (see the module text).

    Every step is one differentiated run per plant of the family; the returned
    :class:`Refinement` lists each point tried (the start not included) with its scored
    metrics, whether it was accepted, and the surrogate there.  ``grad``: a function from
    :func:`value_and_grad_fn` for this problem and space (compiled once, reused)."""
    check_refinable(problem)
    if steps < 0:
        raise InputError(f"--refine must be >= 0, got {steps}")
    say = say or (lambda s: None)
    grad = grad or value_and_grad_fn(problem, space)

    def run(u):
        (val, aux), g = grad(jnp.asarray(u))
        res = {k: np.asarray(v, dtype=float)[None] for k, v in aux.items() if k != "surrogate"}
        res["overshoot"] = np.array([np.nan])
        res["bad"] = np.asarray(aux["bad"])[None]
        gains = [{k: np.asarray(v) for k, v in _gains_of_unit(space, jnp.asarray(u)).items()}]
        res = score(problem, gains, res)
        ok = bool(res["feasible"][0]) and np.all(np.isfinite(np.asarray(g)))
        return float(val), np.asarray(g, dtype=float), res, gains[0], ok

    u0 = np.clip(space.to_unit(start), 0.0, 1.0)
    val, g, res, _, ok = run(u0)
    if not ok:
        raise InputError("--refine: the starting gains are infeasible; nothing to refine")
    best_u, best_cost, best_g = u0, float(res["cost"][0]), g
    out = Refinement()
    step = STEP0
    for k in range(steps):
        gmax = float(np.max(np.abs(best_g)))
        if gmax == 0.0 or step < STEP_MIN:
            say(f"refine: stopped after {k} steps (gradient {gmax:.3g}, step {step:.3g})")
            break
        u = np.clip(best_u - step * best_g / gmax, 0.0, 1.0)
        val, g, res, gains, ok = run(u)
        cost = float(res["cost"][0])
        accepted = ok and cost < best_cost
        out.gains.append(gains)
        out.results.append(res)
        out.surrogate.append(val)
        out.accepted.append(accepted)
        if accepted:
            best_u, best_cost, best_g = u, cost, g
            step *= 1.2
        else:
            step *= 0.5
        say(f"refine step {k + 1}/{steps}: cost {cost:.4g} ({'kept' if accepted else 'undone'}), "
            f"best {best_cost:.4g}, step {step:.3g}")  # fmt: skip
    return out
