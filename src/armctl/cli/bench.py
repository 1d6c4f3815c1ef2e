"""``armctl bench [--json] [--quick] [--only W1,W3]``: the benchmark suite (docs/performance.md)."""

import argparse
import json
import sys

from .._io import to_jsonable


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "bench",
        help="benchmark armctl against NumPy/SciPy, roboticstoolbox, MuJoCo and Pinocchio",
        description=(
            "Run the workloads W1-W7 with armctl and every installed peer (pip install "
            "'armctl[bench]'), check that the peers agree with armctl, and time them."
        ),
    )
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--quick", action="store_true", help="fewer repeats and sizes (under 5 minutes)")
    p.add_argument("--only", metavar="W1,W3", help="run only these workloads")
    p.set_defaults(func=cmd_bench)


def cmd_bench(args: argparse.Namespace) -> int:
    from ..bench import parse_only, render_table, run_bench

    only = parse_only(args.only)

    def progress(text: str) -> None:
        print(f"armctl bench: {text}", file=sys.stderr, flush=True)

    result = run_bench(quick=args.quick, only=only, progress=progress)
    if args.json:
        print(json.dumps(to_jsonable(result), indent=1))
    else:
        print(render_table(result))
    return 0
