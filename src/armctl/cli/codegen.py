"""``armctl codegen SCENARIO --out DIR``: the scenario's period and plant as C99."""

import argparse

from ._common import add_set_argument, load_from_args


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "codegen",
        help="write a scenario's controller period and plant as dependency-free C99",
        description=(
            "Write one .c and one .h for a scenario: the real-time period (measurement, "
            "reference and controller state in; torque, or board counts for a PERA "
            "experiment, and the new state out), the law, the reference, the plant and its "
            "fixed-step runs.  The header documents the C ABI; gains are an argument."
        ),
    )
    p.add_argument("scenario", metavar="NAME_OR_PATH", help="scenario name or .toml file")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for PREFIX.c, PREFIX.h")
    p.add_argument("--prefix", metavar="NAME", help="C name prefix (default armctl_<scenario>)")
    p.add_argument("--member", type=int, metavar="I",
                   help="a sweep: the member whose gains the code holds (0, 1, ...)")  # fmt: skip
    add_set_argument(p)
    p.set_defaults(func=cmd_codegen)


def cmd_codegen(args: argparse.Namespace) -> int:
    from ..codegen import generate, refuse_diverging

    scn = load_from_args(args)
    refuse_diverging(scn, prefix=args.prefix, member=args.member)
    gen = generate(scn, args.out, prefix=args.prefix, member=args.member)
    if args.member is not None:
        print(f"the gains of member {args.member} ({scn.labels[args.member]}) of the sweep")
    elif scn.members:
        print("one code for every member of the sweep (they differ only in [initial])")
    print(f"wrote {gen.c}\nwrote {gen.h}")
    return 0
