"""``armctl sweep SCENARIO``: ``armctl run`` of a ``[sweep]`` scenario (optionally on a cluster)."""

import argparse

from ..errors import ScenarioError
from ._common import add_run_arguments, load_from_args, run_and_report


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sweep",
        help="run a [sweep] scenario (as armctl run), optionally sharded over a Ray cluster",
        description=(
            "Run every member of a [sweep] scenario, as 'armctl run' does; with --cluster "
            "the members (or --batch chunks of them) run on a Ray cluster with results "
            "identical to the single-machine run."
        ),
    )
    add_run_arguments(p)
    p.set_defaults(func=cmd_sweep)


def cmd_sweep(args: argparse.Namespace) -> int:
    scn = load_from_args(args)
    if not scn.is_sweep:
        raise ScenarioError(
            f"armctl sweep: {args.scenario} has no [sweep] table; run it with 'armctl run'"
        )
    return run_and_report(args, scn)
