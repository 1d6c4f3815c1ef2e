"""``armctl animate``: a saved run, or a scenario run now, as a GIF or MP4 (docs/animations.md)."""

import argparse

from ._common import terminal_progress


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("animate", help="animate a run: the arm with its trail and desired path, "
                       "or a drawing's canvas, ink and pen (GIF or MP4)")  # fmt: skip
    p.add_argument("source", metavar="RUN_OR_SCENARIO",
                   help="a saved run's folder (holds metrics.json), or a scenario name or .toml")  # fmt: skip
    p.add_argument("--out", required=True, metavar="FILE", help="FILE.gif or FILE.mp4")
    p.add_argument("--speed", type=float, default=1.0, help="simulated s per s (default 1)")
    p.add_argument("--fps", type=int, default=15, help="frames per second (default 15)")
    p.add_argument("--size", type=int, default=480, metavar="PX", help="frame side (default 480)")
    p.add_argument("--method", help="a drawing's run: plain, heuristic or force")
    p.add_argument("--offset", type=float, metavar="MM", help="a drawing's run: canvas offset, mm")
    p.add_argument("--member", type=int, metavar="I", help="a sweep's member (0, 1, ...)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="a scenario: override an entry before it runs; repeatable")  # fmt: skip
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages on stderr")
    p.set_defaults(func=cmd_animate)


def cmd_animate(args: argparse.Namespace) -> int:
    import os

    from ..scenario import animate

    progress = terminal_progress(args.quiet)
    path = animate(args.source, args.out, speed=args.speed, fps=args.fps, size=args.size,
                   method=args.method, offset=args.offset, member=args.member,
                   overrides=args.overrides, progress=progress)  # fmt: skip
    print(f"wrote {path} ({os.path.getsize(path) / 1e6:.2f} MB)")
    progress.done()
    return 0
