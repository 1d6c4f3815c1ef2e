"""Gradient refinement through the simulator: the gradient is the
simulator's own (finite differences agree), the refined best never gets worse and does
improve a poor start, and what is not differentiable is refused in one line."""

import tomllib

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest

import armctl  # noqa: F401
from armctl.errors import InputError
from armctl.scenario import scenario_from_dict
from armctl.tuning import TuneOptions, evaluate, plan, refine, value_and_grad_fn

TINY = """\
description = "planar2 saturated PBC tracking a sinusoid"
[robot]
name = "planar2"
[controller]
type = "saturated_pbc"
alpha = [1.0, 0.5]
beta = [2.0, 2.0]
Kc = [1.0, 1.0]
Rc = [0.5, 0.5]
[reference]
type = "sinusoid"
amplitude = [0.3, 0.2]
omega = 3.0
[simulation]
duration = 0.6
dt = 0.01
solver = "rk4"
"""
#: central differences of a 60-step RK4 run against its reverse-mode gradient
FD_RTOL = 1e-5
FD_H = 1e-6


@pytest.fixture(scope="module")
def problem_space():
    """The tiny problem, its space and the compiled gradient (compiled on first call)."""
    scn = scenario_from_dict(tomllib.loads(TINY), name="tiny")
    problem = plan(scn, TuneOptions(budget=1, batch=1, window=0.2, refine=1)).problem
    return problem, problem.space, value_and_grad_fn(problem)


@pytest.mark.long  # one reverse-mode compile of the closed loop: about a minute here
def test_gradient_and_refinement(problem_space):
    """The reverse-mode gradient agrees with central differences of the same run; the
    refinement improves a poor start, each kept step is better than the last, and the
    batched search scores the refined best the same."""
    problem, space, grad = problem_space
    u = jnp.full(space.dim, 0.45)
    (v, _), g = grad(u)
    assert float(v) > 0
    for i in (0, 3, 5, 7):  # an alpha, a beta, a K_c and an R_c coordinate
        e = jnp.zeros(space.dim).at[i].set(FD_H)
        fd = (grad(u + e)[0][0] - grad(u - e)[0][0]) / (2 * FD_H)
        assert abs(float(g[i]) - float(fd)) <= FD_RTOL * max(abs(float(fd)), 1e-8), (i, g[i], fd)

    start = space.from_unit(np.full((1, space.dim), 0.45))[0]
    r0 = evaluate(problem, [start])
    assert bool(r0["feasible"][0])
    ref = refine(problem, start, steps=6, grad=grad)
    costs = [float(r["cost"][0]) for r in ref.results]
    kept = [c for c, a in zip(costs, ref.accepted) if a]
    assert kept, "no step was accepted"
    assert np.all(np.diff([float(r0["cost"][0])] + kept) < 0)  # each kept step is better
    best = ref.gains[int(np.flatnonzero(ref.accepted)[-1])]
    again = evaluate(problem, [best])
    np.testing.assert_allclose(float(again["cost"][0]), kept[-1], rtol=1e-9)
    assert kept[-1] < 0.9 * float(r0["cost"][0])


def test_refuses_what_is_not_differentiable(problem_space):
    problem, space, _ = problem_space
    over = eqx.tree_at(lambda p: p.scoring.objective, problem, "overshoot")
    with pytest.raises(InputError, match="not differentiable"):
        refine(over, space.from_unit(np.full((1, space.dim), 0.5))[0], steps=1)
    scn = scenario_from_dict(tomllib.loads(TINY), name="tiny")
    with pytest.raises(InputError, match="'overshoot' objective is not differentiable"):
        plan(scn, TuneOptions(budget=1, objective="overshoot", refine=1))
