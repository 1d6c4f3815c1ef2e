"""``armctl studio``: design a controller by hand in the browser (docs/studio.md)."""

import argparse


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("studio", help="tune a law's gains in the browser and watch the arm "
                       "answer (served on 127.0.0.1; needs armctl[studio])")  # fmt: skip
    p.add_argument("scenario", nargs="?", default="pera3-circle-sim",
                   help="a shipped scenario or a .toml file (default pera3-circle-sim)")  # fmt: skip
    p.add_argument("--port", type=int, help="the port (default: a free one)")
    p.add_argument("--no-browser", action="store_true", help="print the address, open nothing")
    p.set_defaults(func=cmd_studio)


def cmd_studio(args: argparse.Namespace) -> int:
    from ..studio import studio

    studio(args.scenario, port=args.port, open_browser=not args.no_browser)
    return 0
