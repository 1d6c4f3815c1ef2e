"""``armctl compare A B ...``: Table 5.1 (000 section 5.3.4) for experiment scenarios."""

import argparse

from ._common import add_set_argument, terminal_progress


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "compare",
        help="run experiment scenarios and compare them as in Table 5.1",
        description=(
            "Run each experiment scenario through the hardware loop, then print and write "
            "(table5_1.json, table5_1.md) per joint the maximum input in counts, the energy "
            "per motor (5.18) and the maximum and mean position error over the window after "
            "the last phase switch, beside the thesis's measured values for the 3-DoF PERA."
        ),
    )
    p.add_argument("scenarios", nargs="+", metavar="NAME_OR_PATH", help="experiment scenarios")
    p.add_argument("--out", metavar="DIR", help="folder for table5_1.json/.md")
    add_set_argument(p, "one entry in every scenario (as for 'armctl run')")
    p.add_argument("--force", action="store_true", help="overwrite a table already in DIR")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages on stderr")
    p.set_defaults(func=cmd_compare)


def cmd_compare(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .._catalogue import scenario_names
    from .._io import check_out
    from ..scenario import compare_experiments
    from ..scenario.parts import COMPARE_FILES

    stems = [Path(s).stem if s not in scenario_names() else s for s in args.scenarios]
    out = Path(args.out) if args.out else Path("out") / ("compare-" + "-vs-".join(stems))
    check_out(out, COMPARE_FILES[:1], args.force)
    progress = terminal_progress(args.quiet)
    comparison = compare_experiments(
        args.scenarios, args.overrides, progress, allow_outside=args.allow_outside
    )
    print(comparison.text())
    written = comparison.save(out)
    print(f"wrote {out}/: {', '.join(written)}")
    return 0
