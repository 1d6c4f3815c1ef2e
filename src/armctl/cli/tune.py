"""``armctl tune SCENARIO``: search the saturated PBC's gains by batched simulation."""

import argparse
import math
import time
from pathlib import Path

import numpy as np

from ..errors import InputError, ScenarioError

#: What a tuning folder holds; an existing one is not overwritten without --force.
TUNE_FILES = ("tuning.json", "samples.npz", "tuned.toml", "winner.npz")


def add_parsers(sub: argparse._SubParsersAction) -> None:
    from ..tuning.search import METHODS, OBJECTIVES

    p = sub.add_parser(
        "tune",
        help="tune a saturated PBC's gains by batched simulation; write a report and a scenario",
        description=(
            "Search alpha, beta, K_c, R_c of a saturated-PBC scenario (000 Theorem 4.3) "
            "against a cost on simulated runs, with alpha within the saturation bound (5.7), "
            "torque limits and positivity as hard constraints.  Writes tuning.json, "
            "samples.npz, history.png, tradeoff.png, winner.npz and tuned.toml to DIR."
        ),
    )
    p.add_argument("scenario", metavar="NAME_OR_PATH", help="scenario name or .toml file")
    p.add_argument("--objective", choices=OBJECTIVES, default="tracking")
    p.add_argument("--budget", type=int, required=True, metavar="N", help="candidates to run")
    p.add_argument("--method", choices=METHODS, default="sobol",
                   help="sobol (default), random, or es: Sobol for half the budget, then an "
                   "elitist evolution strategy")  # fmt: skip
    p.add_argument("--seed", type=int, default=0, metavar="S")
    p.add_argument("--batch", type=int, default=32, metavar="B", help="runs per vmapped batch")
    p.add_argument("--window", type=float, default=1.0, metavar="T0",
                   help="tracking error measured on [T0, T] s (default 1)")  # fmt: skip
    p.add_argument("--max-error", type=float, default=0.05, metavar="RAD",
                   help="energy/overshoot: required tracking error bound (default 0.05 rad)")  # fmt: skip
    p.add_argument("--robust", type=int, default=0, metavar="K",
                   help="score the worst of K plants (nominal + mass/damping perturbations)")  # fmt: skip
    p.add_argument("--mass-range", type=float, default=0.2, help="robust: mass scale 1 +- this")
    p.add_argument("--viscous-max", type=float, default=0.5,
                   help="robust: extra viscous damping up to this, N m s/rad (default 0.5)")  # fmt: skip
    p.add_argument("--viscous-scale", type=float, default=0.0, metavar="R",
                   help="robust: scale the plant's viscous damping by 1 +- R instead of adding "
                   "--viscous-max (an experiment scenario's friction is an estimate)")  # fmt: skip
    p.add_argument("--refine", type=int, default=0, metavar="K",
                   help="then K projected-gradient steps from the best candidate, by reverse-mode "
                   "autodiff through the simulator (tracking and energy objectives; not for "
                   "experiment scenarios)")  # fmt: skip
    p.add_argument("--out", metavar="DIR", help="results folder (default: out/tune-NAME)")
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override one scenario entry (value as TOML), e.g. simulation.duration=10",
    )
    p.add_argument("--force", action="store_true", help="overwrite results already in DIR")
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages on stderr")
    add_cluster_argument(p, "the batches")
    p.set_defaults(func=cmd_tune)


def add_cluster_argument(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("--cluster", nargs="?", const="local", metavar="ADDR",
                   help=f"run {what} on a Ray cluster: ray://HOST:PORT, HOST:PORT, or "
                   "nothing (or 'local') for one started on this machine; the results are "
                   "identical to a run without --cluster")  # fmt: skip


def _gains_of(ctrl) -> dict[str, np.ndarray]:
    return {
        "alpha": np.asarray(ctrl.alpha, dtype=float),
        "beta": np.asarray(ctrl.beta, dtype=float),
        "Kc": np.diag(np.asarray(ctrl.Kc, dtype=float)),
        "Rc": np.diag(np.asarray(ctrl.Rc, dtype=float)),
    }


def _check_args(args) -> None:
    if args.budget < 1:
        raise InputError(f"--budget must be at least 1, got {args.budget}")
    if args.batch < 1:
        raise InputError(f"--batch must be at least 1, got {args.batch}")
    for name in ("window", "max_error", "mass_range", "viscous_max", "viscous_scale"):
        v = getattr(args, name)
        if not math.isfinite(v) or v < 0:
            raise InputError(f"--{name.replace('_', '-')}: must be finite and >= 0, got {v}")
    if args.robust < 0:
        raise InputError(f"--robust must be >= 0, got {args.robust}")
    if args.refine < 0:
        raise InputError(f"--refine must be >= 0, got {args.refine}")


def cmd_tune(args: argparse.Namespace) -> int:
    from ..cluster import Cluster

    _check_args(args)
    with Cluster(args.cluster) as cluster:
        return _tune(args, cluster)


def _kept(err, out: Path, finished: list, has_baseline: bool):
    """After a cluster failure: write the candidates finished before it (samples.npz,
    tuning.json with status 'incomplete'); the one-line error to raise."""
    from ..cluster import ClusterError
    from ..tuning import report
    from ..tuning.search import Evaluation, _record
    from .run import _atomic_write, _write_json

    base = finished[0] if has_baseline and finished else None
    ev = Evaluation()
    for gains, res in finished[1 if base else 0 :]:
        _record(ev, gains, res, "finished")
    if not finished:
        return err
    if len(ev):
        arrays = report.samples_arrays(ev)
        _atomic_write(out / "samples.npz", lambda f: np.savez(f, **arrays))
    best = ev.best_index()
    _write_json(out / "tuning.json", {
        "status": "incomplete",
        "error": str(err),
        "evaluations": len(ev),
        "baseline_cost": None if base is None else float(base[1]["cost"][0]),
        "best": None if best is None else {"gains": ev.gains[best], "cost": ev.cost[best]},
        "history_best_so_far": ev.history(),
    })  # fmt: skip
    return ClusterError(
        f"{err}; the {len(ev)} candidates finished are kept in {out}/tuning.json"
        + (" and samples.npz" if len(ev) else "")
    )


def _tune(args: argparse.Namespace, cluster) -> int:
    import jax
    import jax.numpy as jnp

    from .. import __version__
    from ..analysis import linearize, summary
    from ..cluster import ClusterError
    from ..scenario import build, load_scenario
    from ..scenario._loader import apply_overrides, read_toml, scenario_path
    from ..sim import simulate_batch
    from ..tuning import report
    from ..tuning.search import (
        check_tunable,
        default_space,
        evaluate,
        plant_family,
        problem_from_setup,
        search,
    )
    from .run import _atomic_write, _make_out, _Progress, _write_json, _write_npz

    scn = load_scenario(args.scenario, args.overrides)
    if scn.members:
        raise ScenarioError(f"{scn.name}: a [sweep] scenario; tune one plain scenario")
    out = Path(args.out) if args.out else Path("out") / f"tune-{scn.name}"
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    existing = [f for f in TUNE_FILES if (out / f).exists()]
    if existing and not args.force:
        raise InputError(
            f"--out {out} already holds results ({', '.join(existing)}); use --force to overwrite"
        )
    progress = _Progress(args.quiet)
    setup = build(scn)
    check_tunable(setup, args.objective, args.batch, scn)
    family, family_desc = [setup.plant], [(1.0, 0.0)]
    if args.robust > 1 and args.viscous_scale > 0:
        from ..tuning._experiment import scaled_family

        family, family_desc = scaled_family(
            setup.plant, args.robust, args.mass_range, args.viscous_scale, args.seed
        )
    elif args.robust > 1:
        family, family_desc = plant_family(
            setup.plant, args.robust, args.mass_range, args.viscous_max, args.seed
        )
    (problem, secs) = progress.wait(
        "alpha bound (5.7) on the controller's model",
        lambda: problem_from_setup(
            setup, args.objective, args.window, args.max_error, args.batch, family, scn=scn
        ),
    )
    if args.refine:
        from ..tuning.refine import check_refinable

        check_refinable(problem)
    _make_out(out)
    space = default_space(problem.alpha_max, problem.ranges)
    baseline = _gains_of(setup.controller)
    progress.say(
        f"{scn.name}: {args.method} search, {args.budget} candidates in batches of "
        f"{args.batch}, objective {args.objective}, {len(family)} plant(s); "
        f"alpha bound {np.round(problem.alpha_max, 4).tolist()}"
    )
    finished: list = []  # (gains, result) of every evaluation, kept if the cluster fails

    def evaluator(problem, gains):
        try:
            r = evaluate(problem, gains, cluster=cluster)
        except ClusterError as err:
            if err.partial is not None:
                finished.append(err.partial)
            raise
        finished.append((gains, r))
        return r

    t0 = time.perf_counter()
    try:
        ev, base = search(
            problem,
            space,
            args.budget,
            method=args.method,
            seed=args.seed,
            baseline=baseline,
            say=progress.say,
            evaluator=evaluator,
        )
    except ClusterError as err:
        raise _kept(err, out, finished, baseline is not None) from None
    if args.refine and ev.best_index() is not None:
        from ..tuning.refine import refine
        from ..tuning.search import _record

        start = ev.gains[ev.best_index()]  # type: ignore[index]
        progress.say(f"refining the best candidate: {args.refine} gradient steps (compiling)")
        steps = refine(problem, space, start, args.refine, say=progress.say)
        for gains, res in zip(steps.gains, steps.results):
            _record(ev, [gains], res, "refine")
    wall = time.perf_counter() - t0
    best = ev.best_index()
    arrays = report.samples_arrays(ev)
    _atomic_write(out / "samples.npz", lambda f: np.savez(f, **arrays))

    def cand(i: int) -> dict:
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

    base_rec = None
    if base is not None:
        base_rec = {
            "gains": baseline,
            **{k: base[k] for k in ("cost", "tracking", "energy", "overshoot", "feasible")},
            "max_abs_u": base["max_u"],
        }
    order = [int(i) for i in np.argsort(np.asarray(ev.cost)) if math.isfinite(ev.cost[i])]
    record: dict = {
        "scenario_name": scn.name,
        "scenario_file": str(scn.path) if scn.path else None,
        "objective": args.objective,
        "method": args.method,
        "budget": args.budget,
        "seed": args.seed,
        "refine_steps": args.refine,
        "batch": args.batch,
        "window_start_s": args.window,
        "max_error": args.max_error if args.objective != "tracking" else None,
        "alpha_bound": problem.alpha_max,
        "torque_limits": problem.torque_limits,
        "search_space_log10": {k: [space.lo[k], space.hi[k]] for k in space.lo},
        "plants": [
            {"mass_scale": s, ("viscous_scale" if args.viscous_scale > 0 else "extra_viscous"): v}
            for s, v in family_desc
        ],
        "evaluations": len(ev),
        "feasible": int(np.sum(ev.feasible)),
        "wall_time_s": wall,
        "baseline": base_rec,
        "best": cand(best) if best is not None else None,
        "top": [cand(i) for i in order[:5]],
        "history_best_so_far": ev.history(),
        "armctl_version": __version__,
    }
    written = ["samples.npz"]
    if not args.no_plots:
        report.plot_history(
            ev, out / "history.png", args.objective, None if base is None else base["cost"]
        )
        report.plot_tradeoff(ev, out / "tradeoff.png", best, base)
        written += ["history.png", "tradeoff.png"]
    if best is None:
        _write_json(out / "tuning.json", record)
        raise ScenarioError(
            f"tune: none of the {len(ev)} candidates met the constraints; "
            f"report written to {out}/tuning.json"
        )
    winner = report.rounded_gains(ev.gains[best])
    winner = report.rounded_gains(
        {**winner, "alpha": np.minimum(winner["alpha"], problem.alpha_max)}
    )
    # the winner (as written) and the scenario's gains on the nominal plant, one batch
    keep = ("t1", "dt", "mode", "rate", "substeps", "solver", "save_every")
    kw = {k: v for k, v in setup.sim.items() if k in keep}
    from ..tuning.search import _controllers

    pair = [winner, baseline] + [winner] * max(0, args.batch - 2)
    pair = pair[: max(2, args.batch)]
    if problem.standin is not None:  # experiment: the measured runs, by the loop's stand-in
        from ..tuning._experiment import standin_trajectories

        win_traj, base_traj = standin_trajectories(problem, [winner, baseline])
    else:
        trajs = simulate_batch(
            setup.plant,
            _controllers(problem, pair),
            setup.reference,
            jnp.asarray(setup.q0),
            jnp.asarray(setup.qd0),
            **kw,
        )
        win_traj = jax.tree_util.tree_map(lambda a: a[0], trajs)
        base_traj = jax.tree_util.tree_map(lambda a: a[1], trajs)
    _write_npz(out / "winner.npz", win_traj)
    written.append("winner.npz")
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
    raw, _ = read_toml(scenario_path(args.scenario))
    raw, _ = apply_overrides(raw, args.overrides)
    note = f"armctl tune --objective {args.objective} --budget {args.budget} --seed {args.seed}"
    note += f" --refine {args.refine}" if args.refine else ""
    tuned = report.tuned_scenario(raw, winner, note, scn.path.parent if scn.path else None)
    text = f"# Written by armctl tune ({scn.name}); see tuning.json beside this file.\n"
    text += report.to_toml(tuned)
    _atomic_write(out / "tuned.toml", lambda f: f.write(text.encode()))
    build(load_scenario(str(out / "tuned.toml")))  # the file is a valid, buildable scenario
    written.append("tuned.toml")
    record["tuned_gains"] = winner
    _write_json(out / "tuning.json", record)
    written.insert(0, "tuning.json")
    n = scn.robot.n

    def row(name, v):
        return f"{name:10s}" + "".join(f"{x:>12.5g}" for x in np.asarray(v, dtype=float))

    print(f"{scn.name}: {args.objective} = {ev.cost[best]:.5g} after {len(ev)} candidates "
          f"({int(np.sum(ev.feasible))} feasible) in {wall:.1f} s")  # fmt: skip
    if base_rec is not None:
        b = base_rec["cost"]
        print(f"scenario's own gains: {args.objective} = {b:.5g}"
              + ("" if base_rec["feasible"] else " (infeasible)"))  # fmt: skip
    print(f"{'':10s}" + "".join(f"{f'q{i + 1}':>12s}" for i in range(n)))
    for k in ("alpha", "beta", "Kc", "Rc"):
        print(row(k, winner[k]))
    print(row("bound", problem.alpha_max) + "   (alpha bound, 5.7)")
    print(f"wrote {out}/: {', '.join(written)}")
    return 0
