"""Batched gain search: space, constraints, metrics, ES, TOML output."""

import jax.numpy as jnp
import numpy as np
import pytest

import armctl  # noqa: F401
from armctl.errors import InputError
from armctl.scenario._spec._loader import scenario_from_dict
from armctl.tuning import report
from armctl.tuning.search import (
    GAINS,
    Evaluation,
    default_space,
    plant_family,
    run_metrics,
    sample_unit,
)


class _Traj:
    """A stand-in for a batched Trajectory with just the arrays run_metrics reads."""

    def __init__(self, t, q, q_ref, u, diverged):
        self.t = np.broadcast_to(t, (q.shape[0], t.size))
        self.q, self.q_ref, self.u = q, q_ref, u
        self.diverged_at = diverged


def test_space_respects_the_alpha_bound_and_positivity():
    bound = np.array([11.0285, 1.7181, 6.1485])
    space = default_space(bound)
    pts = space.from_unit(sample_unit("sobol", 64, space.dim, seed=3))
    a = np.array([g["alpha"] for g in pts])
    assert np.all(a <= bound * (1 + 1e-12)) and np.all(a > 0)
    for name in GAINS:
        assert np.all(np.array([g[name] for g in pts]) > 0)
    # the unit-cube map inverts
    np.testing.assert_allclose(space.to_unit(pts[5]), sample_unit("sobol", 64, space.dim, 3)[5])
    with pytest.raises(InputError, match="not positive"):
        default_space(np.array([1.0, -0.2, 3.0]))


def test_run_metrics_by_hand():
    t = np.linspace(0, 2, 5)  # 0, 0.5, 1, 1.5, 2
    q_ref = np.zeros((2, 5, 1))
    q = np.array([[1.0, -0.3, 0.1, -0.05, 0.02], [1.0, 0.5, 0.2, 0.1, 0.0]])[:, :, None]
    u = np.ones((2, 5, 1)) * np.array([[1.0], [2.0]])[:, :, None]
    m = run_metrics(_Traj(t, q, q_ref, u, np.array([np.nan, np.nan])), window=1.0, members=2)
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
        "Rc": np.array([0.1, 0.2, 0.3]),
    }
    d = report.tuned_scenario(raw, gains, "test", None)
    import tomllib

    parsed = tomllib.loads(report.to_toml(d))
    assert parsed["controller"]["alpha"] == [5.12346, 1.0, 2.0]
    scn = scenario_from_dict(parsed, name="tuned")
    assert scn.data["controller"]["beta"] == [10.0, 20.0, 30.0]
    assert "tuned: test" in scn.data["description"]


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
            "max_u": np.zeros((len(gains), 3)),
            "feasible": np.isfinite(c),
        }

    return run


def test_evolution_strategy_improves_on_its_sobol_start_within_budget():
    from types import SimpleNamespace

    from armctl.tuning.search import search

    space = default_space(np.array([10.0, 2.0, 5.0]))
    target = np.random.default_rng(1).uniform(0.2, 0.8, size=space.dim)
    problem = SimpleNamespace(batch=16, space=space)
    ev, base = search(problem, space, 160, method="es", seed=0, evaluator=_quadratic(target))
    assert len(ev) == 160 and base is None
    c = np.asarray(ev.cost)
    phase = np.asarray(ev.phase)
    sobol_best = np.min(c[phase == "sobol"])
    assert np.min(c[phase == "es"]) < ES_GAIN * sobol_best
    assert ev.best_index() == int(np.argmin(c))
    # the same seed gives the same search
    ev2, _ = search(problem, space, 160, method="es", seed=0, evaluator=_quadratic(target))
    np.testing.assert_array_equal(np.asarray(ev2.cost), c)


#: The ES phase must at least halve the best squared distance of the Sobol phase.
ES_GAIN = 0.5


def test_written_alpha_never_rounds_above_the_bound():
    bound = np.array([11.028529539324063, 1.7181, 6.148529539324062])
    g = {"alpha": bound.copy(), "beta": np.ones(3), "Kc": np.ones(3), "Rc": np.array([2.0] * 3)}
    r = report.rounded_gains(g)
    assert np.all(r["alpha"] <= bound)
    np.testing.assert_allclose(r["alpha"], bound, rtol=1e-5)
    # what the file holds is what was checked: 6 digits survive the TOML writer unchanged
    d = report.tuned_scenario({"controller": {}}, r, "x", None)
    np.testing.assert_array_equal(d["controller"]["alpha"], r["alpha"])


def test_hard_constraints_make_candidates_infeasible():
    from types import SimpleNamespace

    from armctl.tuning.search import score

    def g(alpha):
        return {"alpha": np.array(alpha), "beta": np.ones(2), "Kc": np.ones(2), "Rc": np.ones(2)}

    gains = [g([1.0, 1.0]), g([1.0, 1.0]), g([3.0, 1.0]), g([1.0, 1.0]), g([1.0, 1.0])]
    res = {
        "tracking": np.array([0.01, 0.01, 0.01, 0.2, 0.01]),
        "energy": np.array([5.0, 1.0, 1.0, 0.5, 2.0]),
        "overshoot": np.zeros(5),
        # member 1 commands more than the limit on joint 2
        "max_u": np.array([[1, 1], [1, 2.5], [1, 1], [1, 1], [1, 1]], dtype=float),
        "bad": np.array([False, False, False, False, True]),  # member 4 diverged
    }
    prob = SimpleNamespace(
        torque_limits=np.array([10.0, 2.0]),
        alpha_max=np.array([2.0, 2.0]),  # member 2 breaks the saturation bound
        objective="energy",
        max_error=0.05,  # member 3 tracks too poorly for an energy objective
    )
    out = score(prob, gains, {k: v.copy() for k, v in res.items()})
    np.testing.assert_array_equal(out["feasible"], [True, False, False, False, False])
    np.testing.assert_array_equal(out["cost"], [5.0, np.inf, np.inf, np.inf, np.inf])
    # for tracking the error bound does not apply
    prob.objective = "tracking"
    out = score(prob, gains, {k: v.copy() for k, v in res.items()})
    np.testing.assert_array_equal(out["feasible"], [True, False, False, True, False])
    np.testing.assert_allclose(out["cost"][[0, 3]], [0.01, 0.2])


def test_feasibility_first_ranking():
    from armctl.tuning.search import feasibility_first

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


def test_search_says_the_candidates_evaluated_and_about_how_long_the_rest_takes():
    from types import SimpleNamespace

    from armctl.tuning.search import search

    space = default_space(np.array([10.0, 2.0, 5.0]))
    target = np.full(space.dim, 0.5)
    problem = SimpleNamespace(batch=16, space=space)
    clock, said = [0.0], []
    quiet, _ = search(problem, space, 64, method="es", seed=0, evaluator=_quadratic(target))
    run = _timed(_quadratic(target), clock, 0.5, chunk=16)
    baseline = {"alpha": np.ones(3), "beta": np.ones(3), "Kc": np.ones(3), "Rc": np.ones(3)}
    ev, base = search(problem, space, 64, method="es", seed=0, say=said.append, evaluator=run,
                      baseline=baseline, clock=lambda: clock[0])  # fmt: skip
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


def test_an_evaluator_that_does_not_report_its_chunks_is_counted_per_call():
    from types import SimpleNamespace

    from armctl.tuning.search import search

    space = default_space(np.array([10.0, 2.0, 5.0]))
    problem = SimpleNamespace(batch=16, space=space)
    clock, said = [0.0], []
    run = _timed(_quadratic(np.full(space.dim, 0.5)), clock, 0.25)
    search(problem, space, 40, method="sobol", seed=0, say=said.append, evaluator=run,
           clock=lambda: clock[0])  # fmt: skip
    assert said[0] == "candidates 40 of 40 evaluated" and said[1].startswith("40 candidates in")


def test_evaluate_reports_each_chunk_as_it_finishes(monkeypatch):
    from types import SimpleNamespace

    import armctl.tuning.search as search_mod

    monkeypatch.setattr(search_mod, "chunk_metrics", lambda problem, chunk: {"m": [chunk[1]]})
    monkeypatch.setattr(search_mod, "_scored", lambda problem, gains, parts: parts)
    seen: list[int] = []
    parts = search_mod.evaluate(SimpleNamespace(batch=2), [{}] * 5, each=seen.append)
    assert seen == [2, 2, 1] and parts == [{"m": [2]}, {"m": [2]}, {"m": [1]}]
