"""``armctl reproduce``: every thesis claim beside armctl's number, as one HTML page."""

import argparse


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "reproduce",
        help="run the scenarios of the theses' claims and write one HTML reproduction report",
        description=(
            "Run every shipped scenario that the claims registry (armctl.report) names, "
            "reusing finished runs of the same scenario and armctl source in DIR/runs/, judge "
            "each thesis claim against the run's metrics.json and write DIR/index.html (self-"
            "contained: no network) and DIR/report.json."
        ),
    )
    p.add_argument("--out", metavar="DIR", default="out/reproduce",
                   help="the report's folder (default: out/reproduce)")  # fmt: skip
    p.add_argument("--quick", action="store_true",
                   help="leave out the long runs (experiments, drawings, the 7-DoF WAM): "
                   "their claims are listed as not run")  # fmt: skip
    p.add_argument("--only", nargs="+", action="extend", metavar="NAME",
                   help="only these topics (claims file names) or scenarios; repeatable, "
                   "commas allowed")  # fmt: skip
    p.add_argument("--claims", metavar="DIR",
                   help="read the claims files of DIR instead of the shipped ones")  # fmt: skip
    p.add_argument("--figures", metavar="FILE",
                   help="read this figure map instead of the shipped one")  # fmt: skip
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages on stderr")
    p.set_defaults(func=cmd_reproduce)


def cmd_reproduce(args: argparse.Namespace) -> int:
    from ..report import reproduce
    from ._common import TerminalProgress

    only = None
    if args.only is not None:
        only = [n.strip() for item in args.only for n in item.split(",") if n.strip()]
    progress = TerminalProgress(args.quiet)
    report = reproduce(args.out, quick=args.quick, only=only, progress=progress,
                       claims=args.claims, figures=args.figures)  # fmt: skip
    print(report.summary())
    print(f"wrote {report.index}")
    progress.done()
    return 0
