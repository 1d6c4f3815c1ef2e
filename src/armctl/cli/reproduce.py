"""``armctl reproduce``: every thesis claim beside armctl's number, as one HTML page."""

import argparse

HELP = ("run the scenarios of the theses' claims, judge each claim on its run and write "
        "DIR/index.html (self-contained) and DIR/report.json; finished runs in DIR/runs/ "
        "are reused")  # fmt: skip


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reproduce", help=HELP, description=HELP[0].upper() + HELP[1:] + ".")
    p.add_argument("--out", metavar="DIR", default="out/reproduce", help="the report's folder")
    p.add_argument("--quick", action="store_true", help="leave out the long runs (experiments, "
                   "drawings, the 7-DoF WAM): their claims are listed as not run")  # fmt: skip
    p.add_argument("--only", nargs="+", action="extend", metavar="NAME",
                   help="only these topics (claims file names) or scenarios")  # fmt: skip
    p.add_argument("--claims", metavar="DIR", help="the claims files of DIR, not the shipped")
    p.add_argument("--figures", metavar="FILE", help="this figure map, not the shipped one")
    p.add_argument("--jobs", type=int, metavar="N", help="run the scenarios in N processes "
                   "(default: the CPUs available, at most 4; 1: one after another)")  # fmt: skip
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages on stderr")
    p.set_defaults(func=cmd_reproduce)


def cmd_reproduce(args: argparse.Namespace) -> int:
    from ..errors import InputError
    from ..report import reproduce
    from ._common import terminal_progress

    progress = terminal_progress(args.quiet)
    if args.jobs is not None and args.jobs < 1:
        raise InputError(f"--jobs: at least 1 process, got {args.jobs}")
    report = reproduce(args.out, quick=args.quick, only=args.only, progress=progress,
                       claims=args.claims, figures=args.figures, jobs=args.jobs)  # fmt: skip
    print(f"{report.summary()}\nwrote {report.index}")
    progress.done()
    return 0
