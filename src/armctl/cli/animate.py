"""``armctl animate``: a run (saved, or a scenario run now) as a GIF or MP4 of the arm."""

import argparse

from ._common import TerminalProgress


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "animate",
        help="animate a run: the arm with its trail and desired path, or a drawing (GIF/MP4)",
        description=(
            "Animate a saved run (a folder written by 'armctl run --out', holding "
            "metrics.json) or a scenario (a shipped name or a .toml file, run first): a 3-D "
            "arm with its end-effector trail and desired path, a planar arm over the velocity "
            "field its law uses, or a drawing's canvas, ink and pen.  Each frame is stamped "
            "with its time."
        ),
    )
    p.add_argument("source", metavar="RUN_OR_SCENARIO",
                   help="a saved run's folder, or a scenario name or .toml file")  # fmt: skip
    p.add_argument("--out", required=True, metavar="FILE",
                   help="the animation: FILE.gif or FILE.mp4 (H.264)")  # fmt: skip
    p.add_argument("--speed", type=float, default=1.0, metavar="S",
                   help="simulated seconds per second of animation (default 1: real time)")  # fmt: skip
    p.add_argument("--fps", type=int, default=15, metavar="N",
                   help="frames per second (default 15)")  # fmt: skip
    p.add_argument("--size", type=int, default=480, metavar="PX",
                   help="frame side in pixels (default 480)")  # fmt: skip
    p.add_argument("--method", metavar="M", help="a drawing's run: plain, heuristic or force")
    p.add_argument("--offset", type=float, metavar="MM",
                   help="a drawing's run: the canvas offset in mm (write a negative one as --offset=-4)")  # fmt: skip
    p.add_argument("--member", type=int, metavar="I", help="a sweep's member (0, 1, ...)")
    p.add_argument("--set", dest="overrides", action="append", default=[],
                   metavar="SECTION.KEY=VALUE",
                   help="a scenario: override one entry before it runs (e.g. --set "
                   "simulation.duration=5); repeatable")  # fmt: skip
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages on stderr")
    p.set_defaults(func=cmd_animate)


def cmd_animate(args: argparse.Namespace) -> int:
    import os

    from ..scenario import animate

    progress = TerminalProgress(args.quiet)
    path = animate(
        args.source,
        args.out,
        speed=args.speed,
        fps=args.fps,
        size=args.size,
        method=args.method,
        offset=args.offset,
        member=args.member,
        overrides=args.overrides,
        progress=progress,
    )
    print(f"wrote {path} ({os.path.getsize(path) / 1e6:.2f} MB)")
    progress.done()
    return 0
