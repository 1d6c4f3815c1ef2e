"""Gradient refinement of tuned gains through the simulator.

After the batched search, the run is differentiable in the gains wherever the simulation
is (a fixed-step integration of a smooth closed loop): ``jax.value_and_grad`` through the
whole closed-loop run gives the gradient of a smooth surrogate of the objective with
respect to the search coordinates (the unit cube of :class:`~armctl.tuning.Space`).
:func:`armctl.tuning.tune` starts it from the best point known: the best candidate or the
scenario's own gains, whichever is better.

* ``tracking``: the surrogate is the L^p mean of ``|q - q_d|`` over the window (all samples
  and joints, ``p = 16``), a smooth stand-in for the max; the *true* max is what is scored.
* ``energy``: ``int sum_i u_i^2 dt`` itself (smooth); the tracking bound stays a hard
  constraint, checked on every step.

The step is projected gradient descent in the unit cube with the gradient scaled to unit
max-norm (the coordinate with the largest sensitivity moves by ``step``) and a trust
region: a step that is infeasible or does not lower the true cost is undone and the step
halved; an accepted one grows it by 1.2.  The cube's bounds keep the constraints that the
search builds in (positivity of a log-scaled gain, the saturation bound (5.7)); every step
is scored as the search scores it (:meth:`~armctl.tuning.AbstractProblem.score`: torque
limits, divergence, the law's checks, the tracking bound of ``energy``).  So the refined
best is never worse than the start.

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
from ..sim import reference_sample, run_states
from ._metrics import Metrics
from ._problem import AbstractProblem, SimulationProblem
from ._space import Gains

#: exponent of the L^p surrogate of the max tracking error
SURROGATE_P = 16
#: first step, in unit-cube coordinates (a fraction of each range)
STEP0 = 0.05
#: below this step (unit-cube coordinates) the refinement stops
STEP_MIN = 1e-4


@dataclass
class Refinement:
    """Every refinement step: the gains tried, the search's metrics for each and the
    surrogate's value there, and whether the step was kept."""

    gains: list[Gains] = field(default_factory=list)
    results: list[Metrics] = field(default_factory=list)
    surrogate: list[float] = field(default_factory=list)
    accepted: list[bool] = field(default_factory=list)


def check_refinable(problem: AbstractProblem) -> SimulationProblem:
    """``problem``, where gradient refinement applies; else one line why not."""
    return problem.refinable()


def objective_fn(problem: SimulationProblem) -> Callable:
    """``f(u) -> (surrogate, aux)`` of one candidate at unit-cube point ``u``: the worst
    surrogate over the plant family, and ``aux`` with the search's metrics (worst case)."""
    cfg = problem.config
    space, c = problem.space, problem.controller
    q0, qd0 = jnp.asarray(problem.q0), jnp.asarray(problem.qd0)
    window, p = float(problem.scoring.window), SURROGATE_P
    tracking = problem.scoring.objective == "tracking"

    def f(u):
        ctrl = space.apply(c, space.gains_at(u, jnp))
        worst = None
        for plant in problem.plants:
            out = run_states(plant, ctrl, problem.reference, q0, qd0, ctrl.init(), cfg)
            t, q, u_cmd = out["t"], out["q"], out["u"]
            q_ref = jax.vmap(lambda s: reference_sample(problem.reference, s).q)(t)
            inside = (t >= window - 1e-9)[:, None]
            e = jnp.where(inside, jnp.abs(q - q_ref), 0.0)
            e_max = jnp.max(e)
            scale = jax.lax.stop_gradient(jnp.maximum(e_max, 1e-300))
            count = jnp.sum(inside, dtype=float) * q.shape[1]
            soft = scale * (jnp.sum((e / scale) ** p) / count) ** (1.0 / p)
            u2 = jnp.sum(u_cmd**2, axis=-1)
            energy = jnp.sum(0.5 * (u2[1:] + u2[:-1]) * jnp.diff(t))
            bad = ~(jnp.all(jnp.isfinite(q)) & jnp.all(jnp.isfinite(out["qd"])))
            lo, hi = plant.robot.joint_limits.T
            bad |= jnp.any((q < lo[None, :] - 1.0) | (q > hi[None, :] + 1.0))
            m = {
                "surrogate": soft if tracking else energy,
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


def value_and_grad_fn(problem: SimulationProblem) -> Callable:
    """The compiled ``u -> ((surrogate, aux), gradient)`` that :func:`refine` steps with."""
    return jax.jit(jax.value_and_grad(objective_fn(problem), has_aux=True))


def refine(
    problem: AbstractProblem,
    start: Gains,
    steps: int,
    say: Callable[[str], None] | None = None,
    grad: Callable | None = None,
) -> Refinement:
    """``steps`` projected-gradient steps from the gains ``start`` (see the module text).

    Every step is one differentiated run per plant of the family; the returned
    :class:`Refinement` lists each point tried (the start not included) with its scored
    metrics, whether it was accepted, and the surrogate there.  ``grad``: a function from
    :func:`value_and_grad_fn` for this problem (compiled once, reused)."""
    sim = check_refinable(problem)
    if steps < 0:
        raise InputError(f"--refine must be >= 0, got {steps}")
    say = say or (lambda s: None)
    grad = grad or value_and_grad_fn(sim)
    space = sim.space

    def run(u):
        (val, aux), g = grad(jnp.asarray(u))
        res = {k: np.asarray(v, dtype=float)[None] for k, v in aux.items() if k != "surrogate"}
        res["overshoot"] = np.array([np.nan])
        res["bad"] = np.asarray(aux["bad"])[None]
        gains = [space.gains_at(np.asarray(u))]
        res = sim.score(gains, res)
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
