"""``armctl.tuning.tune``: a scenario's declared gains, by batched simulation.

:func:`tune` runs five stages, each a function of its own:

1. :func:`~armctl.tuning.plan`: the scenario loaded, built and checked; the search space
   from the law's declaration; the problem.
2. :func:`~armctl.tuning.search`: the scenario's own gains (the *baseline*), a global
   sample, then a local one around the best points known.
3. :func:`~armctl.tuning.refine` (``refine`` > 0): gradient steps from the best point known
   (:func:`best_known`: the best candidate or the baseline, whichever is better).
4. :func:`rerun`: the winner, as written, and the baseline on the nominal plant.
5. :func:`write_back`: the report and the tuned scenario's text, as a :class:`TuneResult`.

A winner that does not beat the baseline is said to be worse and is not written as the
tuned scenario unless ``accept_worse``.  A candidate that fails is data; ``tune`` raises
(:class:`~armctl.errors.TuningFailed`, what was computed attached) only when no point met
the constraints or when the winner's re-run fails.
"""

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..cluster import Cluster, ClusterError
from ..errors import InputError, TuningFailed
from ..progress import Progress, as_progress
from ..sim import Trajectory
from . import _report as report
from ._metrics import Metrics
from ._plan import Plan, TuneOptions, plan
from ._refine import refine as refine_from
from ._result import TuneResult, candidate, kept_after_cluster_failure
from ._search import Evaluation, evaluate, search
from ._space import Gains, Ranges


def best_known(ev: Evaluation, baseline: Gains, base: Metrics | None) -> Gains | None:
    """The best feasible point known: the best candidate of ``ev`` or the baseline (scored
    ``base``), whichever costs less (the candidate on a tie); None if neither is feasible."""
    known = []
    best = ev.best_index()
    if best is not None:
        known.append((ev.cost[best], ev.gains[best]))
    if base is not None and math.isfinite(float(base["cost"])):
        known.append((float(base["cost"]), baseline))
    return min(known, key=lambda k: k[0])[1] if known else None


def refine_best(plan_: Plan, ev: Evaluation, base: Metrics | None, steps: int,
                say: Callable[[str], None]) -> str | None:  # fmt: skip
    """``steps`` gradient steps from :func:`best_known`, recorded in ``ev`` (phase
    ``refine``); returns where they started (``"baseline"`` or ``"candidate"``), None when
    no point is feasible."""
    start = best_known(ev, plan_.baseline, base)
    if start is None:
        return None
    steps_ = refine_from(plan_.problem, start, steps, say=say)
    for gains, res in zip(steps_.gains, steps_.results):
        ev.record([gains], res, "refine")
    return "baseline" if start is plan_.baseline else "candidate"


@dataclass(frozen=True)
class Rerun:
    """The winner as written to the file (``gains``) and the baseline, run again on the
    nominal plant, with the records ``tuning.json`` keeps of them."""

    gains: Gains
    winner: Trajectory
    baseline: Trajectory
    record: dict[str, Any]


def rerun(plan_: Plan, gains: Gains) -> Rerun:
    """The winner ``gains``, rounded as the file writes them (the saturated gain down, within
    its bound), and the baseline, on the nominal plant; their summaries and the winner's
    linearisation.  :class:`~armctl.errors.TuningFailed` when the winner's run diverges."""
    from ..analysis import linearize, summary

    problem, setup = plan_.problem, plan_.setup
    sat = problem.space.saturated
    bound = problem.scoring.bound
    caps = {sat.name: bound} if sat is not None and bound is not None else {}
    winner = report.rounded_gains(gains, caps)
    win, base = problem.trajectories([winner, plan_.baseline])
    if np.isfinite(float(np.asarray(win.diverged_at))):
        raise TuningFailed(
            f"tune: the winner's re-run (gains as written) diverged at "
            f"t = {float(np.asarray(win.diverged_at)):.4g} s"
        )
    ctrl = problem.space.apply(setup.controller, winner)
    lin = linearize(setup.plant, ctrl, setup.reference, t=float(setup.sim["t1"]))
    h = float(setup.sim.get("dt", 0.005))
    record = {
        "winner_run": summary(win),
        "baseline_run": summary(base),
        "winner_linearization": {
            "t": lin.t,
            "verdict": lin.verdict,
            "max_real_part": lin.max_real,
            "h_times_max_abs_eigenvalue": h * float(np.max(lin.frequency)),
        },
        "tuned_gains": winner,
    }
    return Rerun(winner, win, base, record)


def write_back(plan_: Plan, ev: Evaluation, base: Metrics | None, again: Rerun | None,
               *, wall: float = math.nan, refined_from: str | None = None) -> TuneResult:  # fmt: skip
    """The report (``tuning.json``), the samples and, when the winner beats the baseline
    (or ``accept_worse``), the tuned scenario's text; ``again``: the winner's re-run."""
    from .. import __version__

    problem, o = plan_.problem, plan_.options
    best = ev.best_index()
    sat = problem.space.saturated
    base_rec = None
    if base is not None:
        base_rec = {
            "gains": plan_.baseline,
            **{k: base[k] for k in ("cost", "tracking", "energy", "overshoot", "feasible")},
            "max_abs_u": base["max_u"],
        }
    base_cost = math.inf if base is None else float(base["cost"])
    order = [int(i) for i in np.argsort(np.asarray(ev.cost)) if math.isfinite(ev.cost[i])]
    worse = best is None or ev.cost[best] >= base_cost
    if best is None and not math.isfinite(base_cost):
        status = "infeasible"
    elif worse:
        status = "baseline_better"
    else:
        status = "tuned"
    record: dict[str, Any] = {
        **plan_.settings(),
        "status": status,
        "window_start_s": o.window,
        "max_error": o.max_error if o.objective != "tracking" else None,
        "saturated_gain": None if sat is None else sat.name,
        "saturation_bound": problem.scoring.bound,
        "torque_limits": problem.scoring.torque_limits,
        "search_space": problem.space.record(),
        "plants": [
            {"mass_scale": s, ("viscous_scale" if o.viscous_scale > 0 else "extra_viscous"): v}
            for s, v in plan_.family
        ],
        "evaluations": len(ev),
        "feasible": int(np.sum(ev.feasible)),
        "wall_time_s": wall,
        "refined_from": refined_from,
        "baseline": base_rec,
        "best": candidate(ev, best) if best is not None else None,
        "top": [candidate(ev, i) for i in order[:5]],
        "history_best_so_far": ev.history(),
        "armctl_version": __version__,
    }
    if best is not None:
        record["beats_baseline"] = not worse
    if status == "baseline_better":
        found = "no feasible candidate" if best is None else f"{o.objective} {ev.cost[best]:.5g}"
        record["note"] = f"no candidate beats the scenario's own gains ({found} vs {base_cost:.5g})"
    samples = report.samples_arrays(ev)
    if again is None:
        return TuneResult(record, samples, evaluation=ev, baseline=base)
    record.update(again.record)
    tuned = None
    if not worse or o.accept_worse:
        tuned = _tuned_text(plan_, again.gains)
    return TuneResult(record, samples, again.winner.arrays(), tuned, evaluation=ev, baseline=base)


def _ranges_arg(ranges: Any) -> dict:
    """``ranges`` of :func:`tune`: a dict of parameter names to ``(lo, hi)``, or None."""
    from collections.abc import Mapping

    if ranges is None:
        return {}
    if not isinstance(ranges, Mapping):
        raise InputError(
            f"tune: ranges must be a dict of NAME -> (lo, hi), got {type(ranges).__name__}"
        )
    for name, r in ranges.items():
        ok = isinstance(r, tuple | list) and len(r) == 2
        if not ok or not all(isinstance(x, int | float) and not isinstance(x, bool) for x in r):
            raise InputError(f"tune: ranges[{name!r}] must be (lo, hi), two numbers, got {r!r}")
    return dict(ranges)


def _hold_arg(hold: Any) -> tuple[str, ...]:
    """``hold`` of :func:`tune`: parameter names (a list, not one string)."""
    if isinstance(hold, str) or not isinstance(hold, list | tuple):
        raise InputError(f"tune: hold must be a list of parameter names, got {hold!r}")
    if not all(isinstance(h, str) for h in hold):
        raise InputError(f"tune: hold must be a list of parameter names, got {hold!r}")
    return tuple(hold)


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
    local: float = 0.5,
    ranges: Ranges | None = None,
    hold: Sequence[str] = (),
    overrides=None,
    progress: Progress | None = None,
    cluster: Cluster | None = None,
    out: str | Path | None = None,
    accept_worse: bool = False,
    limits: dict[str, float] | None = None,
) -> TuneResult:
    """Tune the declared gains of ``scenario``'s law (a name, a path or a Scenario).

    ``budget`` candidates in batches of ``batch``, by ``method`` (``sobol``, ``random``,
    ``es``), ``local`` of them around the best points known, scored by ``objective``
    (``tracking``: max error on ``[window, T]`` rad; ``energy``, ``overshoot`` with the
    error bound ``max_error``); ``robust`` > 1 scores the worst of that many plants (mass
    ``1 +- mass_range``, extra viscous damping up to ``viscous_max`` or the plant's own
    scaled by ``1 +- viscous_scale``); ``refine`` adds gradient steps from the best point
    known.  ``ranges`` (``{name: (lo, hi)}``) set or override search ranges, ``hold`` keeps
    parameters at the scenario's values.  ``cluster``: an open
    :class:`armctl.cluster.Cluster` for the batches.  ``out``: where a cluster failure's
    finished candidates are kept.  See the module docstring for the rest.
    """
    from .._arguments import overrides_arg, path_arg

    path_arg("tune", "out", out, optional=True)
    overrides = overrides_arg("tune", overrides)
    ranges, hold = _ranges_arg(ranges), _hold_arg(hold)
    options = TuneOptions(
        budget=budget, objective=objective, method=method, seed=seed, batch=batch,
        window=window, max_error=max_error, robust=robust, mass_range=mass_range,
        viscous_max=viscous_max, viscous_scale=viscous_scale, refine=refine, local=local,
        ranges=ranges, hold=hold, accept_worse=accept_worse,
    )  # fmt: skip
    if cluster is not None and not isinstance(cluster, Cluster):
        raise InputError(
            f"tune: cluster must be an open armctl.cluster.Cluster, got {type(cluster).__name__}"
        )
    prog = as_progress(progress, "tune")
    p = plan(scenario, options, overrides=overrides, limits=limits, progress=prog)
    space, o = p.problem.space, p.options
    bound = p.problem.scoring.bound
    prog.say(
        f"{p.scenario.name}: {space.law}, {o.method} search of {', '.join(space.names)} "
        f"({space.dim} coordinates), {o.budget} candidates in batches of {o.batch}, objective "
        f"{o.objective}, {len(p.problem.plants)} plant(s)"
        + ("" if bound is None else f"; saturation bound {np.round(bound, 4).tolist()}")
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

    t0 = time.perf_counter()
    try:
        ev, base = prog.stage(f"{o.method} search", lambda: search(
            p.problem, o.budget, method=o.method, seed=o.seed, baseline=p.baseline,
            local=o.local, say=prog.say, evaluator=evaluator))  # fmt: skip
    except ClusterError as err:
        raise kept_after_cluster_failure(err, out, finished, p.settings()) from None
    start = None
    if o.refine:
        start = prog.stage(
            f"refining the best point known ({o.refine} gradient steps)",
            lambda: refine_best(p, ev, base, o.refine, prog.say),
        )
    wall = time.perf_counter() - t0
    best = ev.best_index()
    if best is None:
        result = write_back(p, ev, base, None, wall=wall, refined_from=start)
        if result.status == "infeasible":
            raise TuningFailed(
                f"tune: none of the {len(ev)} candidates nor the scenario's own gains met the "
                "constraints",
                partial=result,
            )
        return result
    try:
        again = prog.stage("the winner and the scenario's gains on the nominal plant",
                           lambda: rerun(p, ev.gains[best]))  # fmt: skip
    except TuningFailed as err:
        partial = write_back(p, ev, base, None, wall=wall, refined_from=start)
        raise TuningFailed(str(err), partial=partial) from None
    return write_back(p, ev, base, again, wall=wall, refined_from=start)


def _tuned_text(plan_: Plan, winner: Gains) -> str:
    """The tuned scenario file: the scenario as read (overrides applied), the winner's
    gains in [controller]; checked to load and build."""
    import tempfile

    from ..scenario import build, load_scenario
    from ..scenario.parts import apply_overrides, read_toml, scenario_path

    scn, o = plan_.scenario, plan_.options
    if scn.path is not None:
        raw, _ = read_toml(scenario_path(scn.path))
        raw, _ = apply_overrides(raw, list(plan_.overrides))
    else:  # a scenario built from a dict: its resolved table is a valid scenario file
        raw = scn.data
    note = f"armctl tune --objective {o.objective} --method {o.method} --budget {o.budget}"
    note += f" --seed {o.seed}" + (f" --refine {o.refine}" if o.refine else "")
    tuned = report.tuned_scenario(raw, winner, note, scn.path.parent if scn.path else None)
    text = f"# Written by armctl tune ({scn.name}); see tuning.json beside this file.\n"
    text += report.to_toml(tuned)
    with tempfile.TemporaryDirectory() as tmp:  # the text is a valid, buildable scenario
        path = Path(tmp) / "tuned.toml"
        path.write_text(text, encoding="utf-8")
        build(load_scenario(path, allow_outside=True))  # its robot file path is absolute
    return text
