"""``armctl worker start|stop|status``: the resident worker (``armctl.resident``)."""

import argparse
import sys


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("worker", help="a resident process that keeps JAX and the programs "
                       "loaded: while it runs, armctl run hands its work to it")  # fmt: skip
    p.add_argument("action", choices=("start", "stop", "status", "serve"),
                   help="serve: be the worker, in this process (what start launches)")  # fmt: skip
    p.add_argument("--idle", type=float, metavar="S", help="stop after S s idle (1800)")
    p.set_defaults(func=cmd_worker)


def cmd_worker(args: argparse.Namespace) -> int:
    from ..resident import IDLE, command, serve

    if args.action == "serve":  # ``args.entry``: the command line's main (armctl.cli.main)
        return serve(args.entry, idle=IDLE if args.idle is None else args.idle)
    launch = [sys.executable, "-m", "armctl.cli.main", "worker", "serve"]
    text, code = command(args.action, launch, args.idle)
    print(f"armctl worker: {text}")
    return code
