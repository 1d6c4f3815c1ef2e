"""``armctl.tuning.tune``: a scenario's saturated-PBC gains by batched simulation.

The search (:mod:`armctl.tuning.search`) runs Sobol/random/ES candidates with alpha within
the saturation bound (5.7), torque limits and positivity as hard constraints; the
scenario's own gains (the *baseline*) are always evaluated and reported beside the winner.
A winner that does not beat the baseline is said to be worse and is not written as the
tuned scenario unless ``accept_worse``.  The result (:class:`TuneResult`) holds the report
(``tuning.json``), every sample (``samples.npz``), the winner's run (``winner.npz``), the
tuned scenario's text (``tuned.toml``) and the figures, and saves itself atomically.
"""

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._arguments import bool_arg, choice_arg, int_arg, number_arg, overrides_arg, path_arg
from .._io import make_out, write_json, write_npz, write_text
from ..errors import InputError, ScenarioError
from ..progress import as_progress

#: What a tuning folder holds; an existing one is not overwritten without force.
TUNE_FILES = ("tuning.json", "samples.npz", "tuned.toml", "winner.npz")


@dataclass(frozen=True)
class TuneResult:
    """A finished (or partly finished) tuning run.

    ``record``: the report (``tuning.json``); ``status``: ``"tuned"`` (the winner beats the
    scenario's gains), ``"baseline_better"`` (no candidate does; nothing written as tuned
    unless ``accept_worse``), ``"infeasible"`` (no candidate met the constraints) or
    ``"incomplete"`` (a cluster failed; what finished is kept).
    """

    record: dict[str, Any]
    samples: dict[str, np.ndarray] = field(repr=False)
    winner_arrays: dict[str, np.ndarray] | None = field(default=None, repr=False)
    tuned_toml: str | None = field(default=None, repr=False)
    evaluation: Any = field(default=None, repr=False)
    baseline: dict | None = field(default=None, repr=False)

    @property
    def status(self) -> str:
        return str(self.record["status"])

    def figures(self) -> dict[str, Any]:
        from . import report

        ev, base = self.evaluation, self.baseline
        if ev is None or not len(ev):
            return {}
        best = ev.best_index()
        cost = None if base is None else base["cost"]
        return {
            "history.png": report.plot_history(ev, None, self.record["objective"], cost),
            "tradeoff.png": report.plot_tradeoff(ev, None, best, base),
        }

    def save(self, out: str | Path, *, figures: bool = True) -> list[str]:
        """The report, the samples, the winner's run, the tuned scenario and the figures."""
        out = make_out(Path(out))
        written = []
        if len(self.samples.get("cost", [])):
            write_npz(out / "samples.npz", self.samples)
            written.append("samples.npz")
        if self.winner_arrays is not None:
            write_npz(out / "winner.npz", self.winner_arrays)
            written.append("winner.npz")
        if self.tuned_toml is not None:
            write_text(out / "tuned.toml", self.tuned_toml)
            written.append("tuned.toml")
        write_json(out / "tuning.json", self.record)
        written.insert(0, "tuning.json")
        if figures:
            for name, fig in self.figures().items():
                fig.savefig(out / name, dpi=120)
                written.append(name)
        return written

    def check(self) -> "TuneResult":
        """``self``, unless no candidate met the constraints (a ScenarioError)."""
        if self.status == "infeasible":
            raise ScenarioError(
                f"tune: none of the {self.record['evaluations']} candidates met the constraints"
            )
        return self


def _gains_of(ctrl) -> dict[str, np.ndarray]:
    return {
        "alpha": np.asarray(ctrl.alpha, dtype=float),
        "beta": np.asarray(ctrl.beta, dtype=float),
        "Kc": np.diag(np.asarray(ctrl.Kc, dtype=float)),
        "Rc": np.diag(np.asarray(ctrl.Rc, dtype=float)),
    }


def _check_types(*, numbers: dict[str, Any], progress: Any, cluster: Any, out: Any,
                 accept_worse: Any, objective: Any, method: Any, **counts: Any) -> None:  # fmt: skip
    """Every argument of :func:`tune` of the type it takes, or one InputError line."""
    from ..cluster import Cluster
    from ..progress import Progress
    from .search import METHODS, OBJECTIVES

    fn = "tune"
    for name, value in counts.items():
        int_arg(fn, name, value)
    for name, value in numbers.items():
        number_arg(fn, name, value)
    choice_arg(fn, "objective", objective, OBJECTIVES)
    choice_arg(fn, "method", method, METHODS)
    path_arg(fn, "out", out, optional=True)
    bool_arg(fn, "accept_worse", accept_worse)
    if not (progress is None or callable(progress) or isinstance(progress, Progress)):
        raise InputError(
            f"{fn}: progress must be None, a callable say(text) or an armctl.progress.Progress, "
            f"got {type(progress).__name__}"
        )
    if cluster is not None and not isinstance(cluster, Cluster):
        raise InputError(
            f"{fn}: cluster must be an open armctl.cluster.Cluster, got {type(cluster).__name__}"
        )


def check_options(budget: int, batch: int, robust: int, refine: int, seed: int, **numbers) -> None:
    """Refuse, in one line, tuning options that make no sense (before any work)."""
    if budget < 1:
        raise InputError(f"--budget must be at least 1, got {budget}")
    if batch < 1:
        raise InputError(f"--batch must be at least 1, got {batch}")
    for name, v in numbers.items():
        if not math.isfinite(v) or v < 0:
            raise InputError(f"--{name.replace('_', '-')}: must be finite and >= 0, got {v}")
    if robust < 0:
        raise InputError(f"--robust must be >= 0, got {robust}")
    if refine < 0:
        raise InputError(f"--refine must be >= 0, got {refine}")
    if seed < 0:
        raise InputError(f"--seed must be >= 0, got {seed}")


def _candidate(ev, i: int) -> dict[str, Any]:
    return {
        "gains": ev.gains[i],
        "cost": ev.cost[i],
        "tracking": ev.tracking[i],
        "energy": ev.energy[i],
        "overshoot": ev.overshoot[i],
        "max_abs_u": ev.max_u[i],
        "feasible": ev.feasible[i],
        "phase": ev.phase[i],
        "index": i,
    }


def tune(
    scenario,
    *,
    budget: int,
    objective: str = "tracking",
    method: str = "sobol",
    seed: int = 0,
    batch: int = 32,
    window: float = 1.0,
    max_error: float = 0.05,
    robust: int = 0,
    mass_range: float = 0.2,
    viscous_max: float = 0.5,
    viscous_scale: float = 0.0,
    refine: int = 0,
    overrides=None,
    progress: Any = None,
    cluster: Any = None,
    out: str | Path | None = None,
    accept_worse: bool = False,
    limits: dict[str, float] | None = None,
) -> TuneResult:
    """Tune the saturated PBC's gains of ``scenario`` (a name, a path or a Scenario).

    ``budget`` candidates in batches of ``batch``, by ``method`` (``sobol``, ``random``,
    ``es``), scored by ``objective`` (``tracking``: max error on ``[window, T]`` rad;
    ``energy``, ``overshoot`` with the error bound ``max_error``); ``robust`` > 1 scores
    the worst of that many plants (mass ``1 +- mass_range``, extra viscous damping up to
    ``viscous_max`` or the plant's own scaled by ``1 +- viscous_scale``); ``refine`` adds
    gradient steps from the best candidate.  ``cluster``: an open
    :class:`armctl.cluster.Cluster` for the batches.  ``out``: where a cluster failure's
    finished candidates are kept.  See the module docstring for ``accept_worse``.
    """
    from ..cluster import LOCAL, ClusterError
    from ..scenario import build, check_limits, check_tuning_resources, load
    from . import report
    from ._experiment import scaled_family
    from .search import (
        check_tunable,
        default_space,
        evaluate,
        plant_family,
        problem_from_setup,
        record_candidates,
        search,
    )

    numbers = dict(window=window, max_error=max_error, mass_range=mass_range,
                   viscous_max=viscous_max, viscous_scale=viscous_scale)  # fmt: skip
    _check_types(budget=budget, batch=batch, robust=robust, refine=refine, seed=seed,
                 objective=objective, method=method, numbers=numbers, progress=progress,
                 cluster=cluster, out=out, accept_worse=accept_worse)  # fmt: skip
    check_options(budget, batch, robust, refine, seed, **numbers)
    prog = as_progress(progress)
    cluster = LOCAL if cluster is None else cluster
    lim = check_limits(limits, "tune")
    scn = load(scenario, overrides_arg("tune", overrides), limits=lim)
    if scn.members:
        raise ScenarioError(f"{scn.name}: a [sweep] scenario; tune one plain scenario")
    if scn.kind == "drawing":
        raise ScenarioError(f"{scn.name}: a drawing scenario; tune a closed-loop scenario")
    check_tuning_resources(scn, budget, batch, max(robust, 1), lim)
    setup = build(scn)
    check_tunable(setup, objective, batch, scn)
    family, family_desc = [setup.plant], [(1.0, 0.0)]
    if robust > 1 and viscous_scale > 0:
        family, family_desc = scaled_family(setup.plant, robust, mass_range, viscous_scale, seed)
    elif robust > 1:
        family, family_desc = plant_family(setup.plant, robust, mass_range, viscous_max, seed)
    problem = prog.stage(
        "alpha bound (5.7) on the controller's model",
        lambda: problem_from_setup(setup, objective, window, max_error, batch, family, scn=scn),
    )
    if refine:
        from .refine import check_refinable

        check_refinable(problem)
    space = default_space(problem.alpha_max, problem.ranges)
    baseline = _gains_of(setup.controller)
    prog.say(
        f"{scn.name}: {method} search, {budget} candidates in batches of {batch}, objective "
        f"{objective}, {len(family)} plant(s); alpha bound "
        f"{np.round(problem.alpha_max, 4).tolist()}"
    )
    finished: list = []  # (gains, result) of every evaluation, kept if the cluster fails

    def evaluator(problem, gains, each=None):
        try:
            r = evaluate(problem, gains, cluster=cluster, each=each)
        except ClusterError as err:
            if err.partial is not None:
                finished.append(err.partial)
            raise
        finished.append((gains, r))
        return r

    base_info: dict[str, Any] = {
        "scenario_name": scn.name,
        "scenario_file": str(scn.path) if scn.path else None,
        "objective": objective,
        "method": method,
        "budget": budget,
        "seed": seed,
        "refine_steps": refine,
        "batch": batch,
    }
    t0 = time.perf_counter()
    try:
        ev, base = prog.stage(f"{method} search", lambda: search(
            problem, space, budget, method=method, seed=seed, baseline=baseline, say=prog.say,
            evaluator=evaluator))  # fmt: skip
    except ClusterError as err:
        raise _kept(err, out, finished, base_info) from None
    if refine and ev.best_index() is not None:
        from .refine import refine as refine_steps

        start = ev.gains[ev.best_index()]  # type: ignore[index]
        steps = prog.stage(
            f"refining the best candidate ({refine} gradient steps)",
            lambda: refine_steps(problem, space, start, refine, say=prog.say),
        )
        for gains, res in zip(steps.gains, steps.results):
            record_candidates(ev, [gains], res, "refine")
    wall = time.perf_counter() - t0
    best = ev.best_index()
    base_rec = None
    if base is not None:
        base_rec = {
            "gains": baseline,
            **{k: base[k] for k in ("cost", "tracking", "energy", "overshoot", "feasible")},
            "max_abs_u": base["max_u"],
        }
    order = [int(i) for i in np.argsort(np.asarray(ev.cost)) if math.isfinite(ev.cost[i])]
    record: dict[str, Any] = {
        **base_info,
        "status": "infeasible" if best is None else "tuned",
        "window_start_s": window,
        "max_error": max_error if objective != "tracking" else None,
        "alpha_bound": problem.alpha_max,
        "torque_limits": problem.torque_limits,
        "search_space_log10": {k: [space.lo[k], space.hi[k]] for k in space.lo},
        "plants": [
            {"mass_scale": s, ("viscous_scale" if viscous_scale > 0 else "extra_viscous"): v}
            for s, v in family_desc
        ],
        "evaluations": len(ev),
        "feasible": int(np.sum(ev.feasible)),
        "wall_time_s": wall,
        "baseline": base_rec,
        "best": _candidate(ev, best) if best is not None else None,
        "top": [_candidate(ev, i) for i in order[:5]],
        "history_best_so_far": ev.history(),
    }
    from .. import __version__

    record["armctl_version"] = __version__
    samples = report.samples_arrays(ev)
    if best is None:
        return TuneResult(record, samples, evaluation=ev, baseline=base)
    base_cost = None if base_rec is None else float(base_rec["cost"])
    worse = base_cost is not None and math.isfinite(base_cost) and ev.cost[best] >= base_cost
    record["beats_baseline"] = not worse
    if worse:
        record["status"] = "baseline_better"
        record["note"] = (
            f"no candidate beats the scenario's own gains ({objective} {ev.cost[best]:.5g} vs "
            f"{base_cost:.5g})"
        )
    winner = report.rounded_gains(ev.gains[best])
    winner = report.rounded_gains(
        {**winner, "alpha": np.minimum(winner["alpha"], problem.alpha_max)}
    )
    win_traj, base_traj = prog.stage(
        "the winner and the scenario's gains on the nominal plant",
        lambda: _pair_runs(problem, setup, winner, baseline, batch),
    )
    from ..analysis import linearize, summary

    record["winner_run"] = summary(win_traj)
    record["baseline_run"] = summary(base_traj)
    win_ctrl = type(setup.controller)(robot=setup.controller.robot, **winner)  # type: ignore[attr-defined]
    lin = linearize(setup.plant, win_ctrl, setup.reference, t=float(setup.sim["t1"]))
    h = float(setup.sim.get("dt", 0.005))
    record["winner_linearization"] = {
        "t": lin.t,
        "verdict": lin.verdict,
        "max_real_part": lin.max_real,
        "h_times_max_abs_eigenvalue": h * float(np.max(lin.frequency)),
    }
    record["tuned_gains"] = winner
    tuned = None
    if not worse or accept_worse:
        tuned = _tuned_text(scn, overrides, winner, objective, budget, seed, refine)
    return TuneResult(record, samples, win_traj.arrays(), tuned, evaluation=ev, baseline=base)


def _pair_runs(problem, setup, winner, baseline, batch: int):
    """The winner (as written) and the scenario's gains on the nominal plant, one batch."""
    import jax
    import jax.numpy as jnp

    from ..sim import simulate_batch
    from ._metrics import controllers_for

    if problem.standin is not None:  # experiment: the measured runs, by the loop's stand-in
        from ._experiment import standin_trajectories

        return tuple(standin_trajectories(problem, [winner, baseline]))
    keep = ("t1", "dt", "mode", "rate", "substeps", "solver", "save_every")
    kw = {k: v for k, v in setup.sim.items() if k in keep}
    pair = ([winner, baseline] + [winner] * max(0, batch - 2))[: max(2, batch)]
    trajs = simulate_batch(setup.plant, controllers_for(problem, pair), setup.reference,
                           jnp.asarray(setup.q0), jnp.asarray(setup.qd0), **kw)  # fmt: skip
    return (
        jax.tree_util.tree_map(lambda a: a[0], trajs),
        jax.tree_util.tree_map(lambda a: a[1], trajs),
    )


def _tuned_text(scn, overrides, winner, objective, budget, seed, refine) -> str:
    """The tuned scenario file: the scenario as read (overrides applied), the winner's
    gains in [controller]; checked to load and build."""
    import tempfile

    from ..scenario import apply_overrides, build, load_scenario, read_toml, scenario_path
    from . import report

    if scn.path is not None:
        raw, _ = read_toml(scenario_path(scn.path))
        raw, _ = apply_overrides(raw, list(overrides or ()))
    else:  # a scenario built from a dict: its resolved table is a valid scenario file
        raw = scn.data
    note = f"armctl tune --objective {objective} --budget {budget} --seed {seed}"
    note += f" --refine {refine}" if refine else ""
    tuned = report.tuned_scenario(raw, winner, note, scn.path.parent if scn.path else None)
    text = f"# Written by armctl tune ({scn.name}); see tuning.json beside this file.\n"
    text += report.to_toml(tuned)
    with tempfile.TemporaryDirectory() as tmp:  # the text is a valid, buildable scenario
        p = Path(tmp) / "tuned.toml"
        p.write_text(text, encoding="utf-8")
        build(load_scenario(p, allow_outside=True))  # its robot file path is absolute
    return text


def _kept(err, out, finished: list, info: dict):
    """After a cluster failure: write the candidates finished before it (samples.npz,
    tuning.json with status 'incomplete') when ``out`` is given; the error to raise."""
    from ..cluster import ClusterError
    from . import report
    from .search import Evaluation, record_candidates

    if not finished or out is None:
        return err
    base = finished[0]
    ev = Evaluation()
    for gains, res in finished[1:]:
        record_candidates(ev, gains, res, "finished")
    best = ev.best_index()
    result = TuneResult(
        {
            **info,
            "status": "incomplete",
            "error": str(err),
            "evaluations": len(ev),
            "baseline_cost": float(base[1]["cost"][0]),
            "best": None if best is None else {"gains": ev.gains[best], "cost": ev.cost[best]},
            "history_best_so_far": ev.history(),
        },
        report.samples_arrays(ev) if len(ev) else {},
    )
    result.save(out, figures=False)
    return ClusterError(
        f"{err}; the {len(ev)} candidates finished are kept in {out}/tuning.json"
        + (" and samples.npz" if len(ev) else "")
    )
