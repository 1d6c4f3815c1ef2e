"""Batched gain search: constraints, metrics, the global and local phases, TOML output.

The searches here run on stand-in evaluators (a quadratic in the unit cube), on the space
and problem of a real tiny scenario (nothing simulates)."""

import tomllib

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest

import armctl  # noqa: F401
from armctl.errors import InputError
from armctl.scenario import scenario_from_dict
from armctl.tuning import (
    Evaluation,
    SimulationProblem,
    TuneOptions,
    best_known,
    feasibility_first,
    plan,
    plant_family,
    rounded_gains,
    run_metrics,
    search,
    to_toml,
    tuned_scenario,
)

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


@pytest.fixture(scope="module")
def tiny():
    """The plan of the tiny scenario (its saturation bound computed, nothing simulated)."""
    scn = scenario_from_dict(tomllib.loads(TINY), name="tiny")
    return plan(scn, TuneOptions(budget=4, batch=16))


def test_run_metrics_by_hand():
    t = np.linspace(0, 2, 5)  # 0, 0.5, 1, 1.5, 2
    q_ref = np.zeros((2, 5, 1))
    q = np.array([[1.0, -0.3, 0.1, -0.05, 0.02], [1.0, 0.5, 0.2, 0.1, 0.0]])[:, :, None]
    u = np.ones((2, 5, 1)) * np.array([[1.0], [2.0]])[:, :, None]
    m = run_metrics(t, q, q_ref, u, np.array([np.nan, np.nan]), window=1.0, members=2)
    np.testing.assert_allclose(m["tracking"], [0.1, 0.2])
    np.testing.assert_allclose(m["energy"], [2.0, 8.0])  # int u^2 over 2 s
    # member 0 crosses at t = 0.5 and reaches -0.3 on the far side; member 1 never crosses
    np.testing.assert_allclose(m["overshoot"], [0.3, 0.0])
    assert not m["diverged"].any()


def test_history_is_the_running_best():
    ev = Evaluation(cost=[np.inf, 3.0, 5.0, 1.0, np.inf])
    np.testing.assert_array_equal(ev.history(), [np.inf, 3.0, 3.0, 1.0, 1.0])
    assert ev.best_index() == 3
    assert Evaluation(cost=[np.inf]).best_index() is None


def test_plant_family_spans_the_box():
    from armctl.robots import get_robot
    from armctl.sim import Plant

    plant = Plant(robot=get_robot("pera3-thesis"))
    fam, desc = plant_family(plant, 6, 0.2, 0.5, seed=0)
    assert len(fam) == 6 and desc[0] == (1.0, 0.0)
    s = np.array([d[0] for d in desc])
    v = np.array([d[1] for d in desc])
    assert s.min() == pytest.approx(0.8) and s.max() == pytest.approx(1.2)
    assert v.min() == 0.0 and v.max() == pytest.approx(0.5)
    m0 = float(fam[0].robot.mass_matrix(jnp.zeros(3))[1, 1])
    for p, (sc, vi) in zip(fam, desc):
        assert float(p.robot.mass_matrix(jnp.zeros(3))[1, 1]) == pytest.approx(sc * m0)
        np.testing.assert_allclose(np.asarray(p.viscous), vi)
    with pytest.raises(InputError):
        plant_family(plant, 3, 1.5, 0.1, seed=0)


def test_tuned_scenario_round_trips_through_the_loader():
    raw = {
        "description": "x",
        "robot": {"name": "pera3-thesis"},
        "controller": {
            "type": "saturated_pbc",
            "alpha": [11.0, 1.7, 6.0],
            "beta": [40, 30, 30],
            "Kc": [1, 2, 0.1],
            "Rc": [0.4, 0.11, 0.5],
        },
        "reference": {"type": "circle", "radius": 0.2, "period": 15, "length": 0.48},
        "initial": {"q": [0, 0, 0]},
        "simulation": {"duration": 2, "mode": "continuous", "solver": "dopri8", "dt": 0.005},
    }
    gains = {
        "alpha": np.array([5.123456789, 1.0, 2.0]),
        "beta": np.array([10.0, 20.0, 30.0]),
        "Kc": np.array([0.5, 0.25, 0.125]),
    }
    d = tuned_scenario(raw, gains, "test", None)
    parsed = tomllib.loads(to_toml(d))
    assert parsed["controller"]["alpha"] == [5.12346, 1.0, 2.0]
    assert parsed["controller"]["Rc"] == [0.4, 0.11, 0.5]  # not searched: as it was
    scn = scenario_from_dict(parsed, name="tuned")
    assert scn.data["controller"]["beta"] == [10.0, 20.0, 30.0]
    assert "tuned: test" in scn.data["description"]
    # a scalar gain is written as a number
    assert tuned_scenario({"controller": {}}, {"k": np.array(2.5)}, "x", None)["controller"] == {
        "k": 2.5
    }


def _quadratic(target_unit):
    """An evaluator standing in for the simulations: squared distance in the unit cube."""

    def run(problem, gains, each=None):
        u = np.array([problem.space.to_unit(g) for g in gains])
        c = np.sum((u - target_unit) ** 2, axis=1)
        c[u[:, 0] > 0.95] = np.inf  # an infeasible corner
        z = np.zeros(len(gains))
        return {
            "cost": c,
            "tracking": c,
            "energy": z,
            "overshoot": z,
            "max_u": np.zeros((len(gains), 2)),
            "feasible": np.isfinite(c),
        }

    return run


def test_evolution_strategy_improves_on_its_sobol_start_within_budget(tiny):
    problem = tiny.problem
    target = np.random.default_rng(1).uniform(0.2, 0.8, size=problem.space.dim)
    ev, base = search(problem, 160, method="es", seed=0, evaluator=_quadratic(target))
    assert len(ev) == 160 and base is None
    c = np.asarray(ev.cost)
    phase = np.asarray(ev.phase)
    sobol_best = np.min(c[phase == "sobol"])
    assert np.min(c[phase == "es"]) < ES_GAIN * sobol_best
    assert ev.best_index() == int(np.argmin(c))
    # the same seed gives the same search
    ev2, _ = search(problem, 160, method="es", seed=0, evaluator=_quadratic(target))
    np.testing.assert_array_equal(np.asarray(ev2.cost), c)


#: The ES phase must at least halve the best squared distance of the Sobol phase.
ES_GAIN = 0.5
#: Around a good baseline, the local phase must at least halve the global sample's best.
LOCAL_GAIN = 0.5


@pytest.mark.parametrize("method", ["sobol", "random", "es"])
def test_the_local_phase_searches_around_the_best_point_known(tiny, method):
    """With the optimum at the scenario's own gains, every method's local half lands far
    closer to it than its global half: the baseline is among the points it starts from."""
    problem = tiny.problem
    target = np.clip(problem.space.to_unit(tiny.baseline), 0.0, 1.0)
    baseline = problem.space.from_unit(target[None])[0]  # the scenario's gains, in the box
    ev, base = search(problem, 64, method=method, seed=0, baseline=baseline,
                      evaluator=_quadratic(target))  # fmt: skip
    assert base is not None and float(base["cost"]) == pytest.approx(0.0, abs=1e-20)
    c, phase = np.asarray(ev.cost), np.asarray(ev.phase)
    local = "es" if method == "es" else "local"
    assert (phase == local).sum() == 32
    assert np.min(c[phase == local]) < LOCAL_GAIN * np.min(c[phase != local])
    # without a local share the search is the global sample alone
    ev0, _ = search(problem, 64, method=method, seed=0, baseline=baseline, local=0.0,
                    evaluator=_quadratic(target))  # fmt: skip
    assert set(ev0.phase) == {"random" if method == "random" else "sobol"}
    with pytest.raises(InputError, match="--local"):
        search(problem, 4, local=1.5, evaluator=_quadratic(target))


def test_the_best_point_known_may_be_the_baseline():
    ev = Evaluation(gains=[{"k": np.array(1.0)}, {"k": np.array(2.0)}], cost=[0.5, np.inf],
                    tracking=[0.5, 0.1])  # fmt: skip
    baseline = {"k": np.array(3.0)}
    assert best_known(ev, baseline, {"cost": np.float64(0.2)}) is baseline
    assert best_known(ev, baseline, {"cost": np.float64(0.7)}) is ev.gains[0]
    assert best_known(ev, baseline, {"cost": np.float64(np.inf)}) is ev.gains[0]
    assert best_known(Evaluation(cost=[np.inf]), baseline, None) is None


def test_written_saturated_gain_never_rounds_above_the_bound():
    bound = np.array([11.028529539324063, 1.7181, 6.148529539324062])
    g = {"alpha": bound.copy(), "beta": np.ones(3), "Kc": np.ones(3), "Rc": np.array([2.0] * 3)}
    r = rounded_gains(g, {"alpha": bound})
    assert np.all(r["alpha"] <= bound)
    np.testing.assert_allclose(r["alpha"], bound, rtol=1e-5)
    # what the file holds is what was checked: 6 digits survive the TOML writer unchanged
    d = tuned_scenario({"controller": {}}, r, "x", None)
    np.testing.assert_array_equal(d["controller"]["alpha"], r["alpha"])
    # a candidate above the bound is capped
    assert np.all(rounded_gains({"alpha": bound * 1.1}, {"alpha": bound})["alpha"] <= bound)


def test_hard_constraints_make_candidates_infeasible(tiny):
    problem: SimulationProblem = tiny.problem
    bound = problem.scoring.bound
    assert bound is not None
    base = tiny.baseline
    over = {**base, "alpha": bound * 1.01}  # member 2 breaks the saturation bound
    spd = {**base, "Kc": np.array([1.0, -1.0])}  # member 5: K_c not positive definite
    gains = [base, base, over, base, base, spd]
    lim = problem.scoring.torque_limits
    res = {
        "tracking": np.array([0.01, 0.01, 0.01, 0.2, 0.01, 0.01]),
        "energy": np.array([5.0, 1.0, 1.0, 0.5, 2.0, 1.0]),
        "overshoot": np.zeros(6),
        # member 1 commands more than the limit on joint 2
        "max_u": np.array([[0, 0], [0, 2 * lim[1]], [0, 0], [0, 0], [0, 0], [0, 0]], float),
        "bad": np.array([False, False, False, False, True, False]),  # member 4 diverged
    }
    energy = eqx.tree_at(lambda p: p.scoring.objective, problem, "energy")
    out = energy.score(gains, {k: v.copy() for k, v in res.items()})  # max_error 0.05
    np.testing.assert_array_equal(out["feasible"], [True, False, False, False, False, False])
    np.testing.assert_array_equal(out["cost"], [5.0] + [np.inf] * 5)
    # for tracking the error bound does not apply (member 3)
    out = problem.score(gains, {k: v.copy() for k, v in res.items()})
    np.testing.assert_array_equal(out["feasible"], [True, False, False, True, False, False])
    np.testing.assert_allclose(out["cost"][[0, 3]], [0.01, 0.2])


def test_feasibility_first_ranking():
    ev = Evaluation(
        cost=[np.inf, 4.0, np.inf, 1.0, np.inf],
        tracking=[0.3, 0.01, 0.1, 0.02, np.inf],  # member 4 diverged
    )
    np.testing.assert_array_equal(feasibility_first(ev), [3, 1, 2, 0])


def _timed(evaluator, clock, per_candidate, chunk=None):
    """``evaluator`` taking ``per_candidate`` s of fake time each, reporting chunks of ``chunk``."""

    def run(problem, gains, each=None):
        if each is None:  # the baseline (search counts it apart): compiling, 100 s
            clock[0] += 100.0
        for start in range(0, len(gains), chunk or len(gains)):
            m = min(chunk or len(gains), len(gains) - start)
            clock[0] += per_candidate * m
            if each is not None and chunk is not None:
                each(m)
        return evaluator(problem, gains)

    return run


def test_search_says_the_candidates_evaluated_and_about_how_long_the_rest_takes(tiny):
    problem = tiny.problem
    target = np.full(problem.space.dim, 0.5)
    clock, said = [0.0], []
    quiet, _ = search(problem, 64, method="es", seed=0, baseline=tiny.baseline,
                      evaluator=_quadratic(target))  # fmt: skip
    run = _timed(_quadratic(target), clock, 0.5, chunk=16)
    ev, base = search(problem, 64, method="es", seed=0, say=said.append, evaluator=run,
                      baseline=tiny.baseline, clock=lambda: clock[0])  # fmt: skip
    assert base is not None
    # the Sobol half in chunks of 16, a line each; then one ES generation of 16 per line
    assert said[:2] == [
        "candidates 16 of 64 evaluated; about 24 s left",  # 0.5 s each, 48 left, no 100 s
        "candidates 32 of 64 evaluated; about 16 s left",
    ]
    assert said[2].startswith("32 candidates in ")
    assert said[3].startswith("ES generation 1: candidates 48 of 64 evaluated, sigma ")
    assert said[3].endswith("; about 8.0 s left") and said[4].startswith("ES generation 2: ")
    assert "left" not in said[4] and len(said) == 5
    # counting changes nothing the search computes
    np.testing.assert_array_equal(np.asarray(ev.cost), np.asarray(quiet.cost))


def test_an_evaluator_that_does_not_report_its_chunks_is_counted_per_call(tiny):
    problem = tiny.problem
    clock, said = [0.0], []
    run = _timed(_quadratic(np.full(problem.space.dim, 0.5)), clock, 0.25)
    search(problem, 40, method="sobol", seed=0, say=said.append, evaluator=run, local=0.0,
           clock=lambda: clock[0])  # fmt: skip
    assert said[0] == "candidates 40 of 40 evaluated" and said[1].startswith("40 candidates in")


def test_evaluate_reports_each_chunk_as_it_finishes(tiny, monkeypatch):
    import armctl.tuning._search as search_mod

    monkeypatch.setattr(search_mod, "_chunk", lambda problem, chunk: {"m": [chunk[1]]})
    monkeypatch.setattr(search_mod, "_scored", lambda problem, gains, parts: parts)
    seen: list[int] = []
    problem = eqx.tree_at(lambda p: p.batch, tiny.problem, 2)
    parts = search_mod.evaluate(problem, [tiny.baseline] * 5, each=seen.append)
    assert seen == [2, 2, 1] and parts == [{"m": [2]}, {"m": [2]}, {"m": [1]}]
