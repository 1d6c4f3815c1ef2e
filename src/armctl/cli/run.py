"""``armctl run`` (run a scenario, print its summary, write its results) and ``armctl list``."""

import argparse

from ._common import add_run_arguments, load_from_args, run_and_report


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "run",
        help="run a scenario: print its summary, write metrics.json, the data and the figures",
        description=(
            "Run a scenario (a shipped name, see 'armctl list', or a .toml file) of any kind: "
            "a simulation, a sampled-data run, an experiment through the hardware loop, a "
            "sweep or a drawing."
        ),
    )
    add_run_arguments(p)
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("list", help="list the shipped scenarios and their kinds")
    p.add_argument(
        "--types", action="store_true", help="list the controller and reference types instead"
    )
    p.set_defaults(func=cmd_list)


def cmd_run(args: argparse.Namespace) -> int:
    return run_and_report(args, load_from_args(args))


def cmd_list(args: argparse.Namespace) -> int:
    if args.types:
        from ..scenario import CONTROLLERS, REFERENCES

        for title, registry in (("controller", CONTROLLERS), ("reference", REFERENCES)):
            print(f"{title} types:")
            for name, entry in registry.items():
                keys = ", ".join(entry.keys)
                print(f"  {name:15s} {entry.doc}\n  {'':15s} keys: {keys}")
        return 0
    from .._catalogue import shipped_scenarios

    rows = shipped_scenarios()
    width = max((len(r.name) for r in rows), default=0)
    kind_width = max((len(r.kind) for r in rows), default=0)
    for r in rows:
        print(f"{r.name:{width}s}  {r.kind:{kind_width}s}  {r.description}")
    return 0
