"""``armctl tune SCENARIO``: search a law's declared gains by batched simulation."""

import argparse

from ._common import (
    add_cluster_argument,
    add_limit_argument,
    add_set_argument,
    load_from_args,
    terminal_progress,
)

#: what ``--objective`` and ``--method`` accept (checked again by the library)
OBJECTIVES = ("tracking", "energy", "overshoot")
METHODS = ("sobol", "random", "es")


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "tune",
        help="tune a law's gains by batched simulation; write a report and a scenario",
        description=(
            "Search the gains the scenario's law declares (their ranges from the declaration, "
            "or --range) against a cost on simulated runs, with torque limits, the saturation "
            "bound (5.7) where the law has a saturated gain, and positivity as hard "
            "constraints.  The scenario's own gains are always evaluated beside the "
            "candidates, and the search looks around the best points known as well as "
            "globally.  Writes tuning.json, samples.npz, history.png, tradeoff.png, winner.npz "
            "and tuned.toml to DIR (tuned.toml only when the winner beats the scenario's "
            "gains, unless --accept-worse)."
        ),
    )
    p.add_argument("scenario", metavar="NAME_OR_PATH", help="scenario name or .toml file")
    p.add_argument("--objective", choices=OBJECTIVES, default="tracking")
    p.add_argument("--budget", type=int, required=True, metavar="N", help="candidates to run")
    p.add_argument("--method", choices=METHODS, default="sobol",
                   help="sobol (default), random, or es: the global sample (Sobol or uniform), "
                   "then around the best point (es: an elitist evolution strategy)")  # fmt: skip
    p.add_argument("--local", type=float, default=0.5, metavar="F",
                   help="share of the budget spent around the best points known (default 0.5)")  # fmt: skip
    p.add_argument("--range", dest="ranges", action="append", default=[], metavar="NAME=LO:HI",
                   help="search NAME in [LO, HI] (a fraction of the bound for a saturated "
                   "gain); needed for a gain without a declared range; repeatable")  # fmt: skip
    p.add_argument("--hold", action="append", default=[], metavar="NAME",
                   help="keep NAME at the scenario's value; repeatable")  # fmt: skip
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
                   help="then K projected-gradient steps from the best point known, by reverse-mode "
                   "autodiff through the simulator (tracking and energy objectives; not for "
                   "experiment scenarios)")  # fmt: skip
    p.add_argument("--accept-worse", action="store_true",
                   help="write tuned.toml even when no candidate beats the scenario's gains")  # fmt: skip
    p.add_argument("--out", metavar="DIR", help="results folder (default: out/tune-NAME)")
    add_set_argument(p)
    p.add_argument("--force", action="store_true", help="overwrite results already in DIR")
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages on stderr")
    add_cluster_argument(p, "the batches")
    add_limit_argument(p)
    p.set_defaults(func=cmd_tune)


def cmd_tune(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .._io import check_out
    from ..cluster import Cluster
    from ..errors import TuningFailed
    from ..scenario.parts import parse_limits
    from ..tuning import TUNE_FILES, parse_ranges, tune

    scn = load_from_args(args)
    out = Path(args.out) if args.out else Path("out") / f"tune-{scn.name}"
    check_out(out, TUNE_FILES, args.force)
    progress = terminal_progress(args.quiet)
    options = dict(
        budget=args.budget, objective=args.objective, method=args.method, seed=args.seed,
        batch=args.batch, window=args.window, max_error=args.max_error, robust=args.robust,
        mass_range=args.mass_range, viscous_max=args.viscous_max,
        viscous_scale=args.viscous_scale, refine=args.refine, accept_worse=args.accept_worse,
        limits=parse_limits(args.limit), local=args.local, ranges=parse_ranges(args.ranges),
        hold=args.hold,
    )  # fmt: skip
    from .._io import results_lock

    with results_lock(out), Cluster(args.cluster) as cluster:
        try:
            result = tune(scn, progress=progress, cluster=cluster, out=out, **options)
        except TuningFailed as err:  # nothing computed is lost
            if err.partial is None:
                raise
            err.partial.save(out, figures=False)
            raise TuningFailed(f"{err}; what was computed is in {out}/") from None
        written = progress.stage(
            "writing the results" + ("" if args.no_plots else " and figures"),
            lambda: result.save(out, figures=not args.no_plots),
        )
    rec = result.record
    print(result.summary())
    if result.status == "baseline_better":
        what = (
            "tuned.toml written anyway (--accept-worse)"
            if args.accept_worse
            else ("tuned.toml not written (--accept-worse writes the best candidate anyway)")
        )
        progress.say(f"warning: {rec['note']}; {what}")
    print(f"wrote {out}/: {', '.join(written)}")
    progress.done()
    return 0
