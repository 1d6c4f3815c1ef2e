"""``armctl compare A B ...``: Table 5.1 (000 section 5.3.4) for experiment scenarios.

Runs each experiment scenario through the hardware loop (as ``armctl run`` does), then
prints and writes (``table5_1.json``, ``table5_1.md``) per joint: the maximum input in
counts, the total energy per motor by (5.18), the maximum and mean position error over
the window after the last phase switch (5 < t <= 20 for the circle experiments), next to
the thesis's measured values for the 3-DoF PERA.
"""

import argparse
from pathlib import Path
from typing import Any

from ..errors import InputError

ROWS = (
    ("max_counts", "max input [counts]", "{:.0f}"),
    ("energy", "energy per motor (5.18) [J]", "{:.2f}"),
    ("max_error", "max |q~| [rad]", "{:.3g}"),
    ("mean_error", "mean |q~| [rad]", "{:.3g}"),
)


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "compare",
        help="run experiment scenarios and compare them as in Table 5.1",
        description=__doc__.splitlines()[0] if __doc__ else None,
    )
    p.add_argument("scenarios", nargs="+", metavar="NAME_OR_PATH", help="experiment scenarios")
    p.add_argument("--out", metavar="DIR", help="folder for table5_1.json/.md")
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override one entry in every scenario (as for 'armctl run'); repeatable",
    )
    p.add_argument("--force", action="store_true", help="overwrite a table already in DIR")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages on stderr")
    p.set_defaults(func=cmd_compare)


def table_text(names: list[str], tables: list[dict], thesis: dict[str, dict] | None) -> str:
    """The comparison as a Markdown table (one row per property and joint)."""
    cols = list(names) + ([f"thesis {k}" for k in thesis] if thesis else [])
    lines = [
        "| property | joint | " + " | ".join(cols) + " |",
        "|---|---|" + "---|" * len(cols),
    ]
    n = len(tables[0]["max_error"])
    for key, label, fmt in ROWS:
        for i in range(n):
            vals = [fmt.format(t[key][i]) for t in tables]
            if thesis:
                vals += [fmt.format(v[key][i]) if i < len(v[key]) else "" for v in thesis.values()]
            lines.append(f"| {label} | q{i + 1} | " + " | ".join(vals) + " |")
    return "\n".join(lines)


def cmd_compare(args: argparse.Namespace) -> int:
    from ..analysis import THESIS_TABLE_5_1
    from ..scenario import load_scenario
    from ._experiment import run_one
    from .run import _make_out, _Progress, _write_json

    progress = _Progress(args.quiet)
    scns = [load_scenario(s, args.overrides) for s in args.scenarios]
    for s in scns:
        if s.data["simulation"]["mode"] != "experiment" or s.members:
            raise InputError(
                f"compare: '{s.name}' is not an experiment scenario "
                '([simulation] mode = "experiment", no [sweep])'
            )
        if s.data["reference"]["type"] == "none":
            raise InputError(f"compare: '{s.name}' tracks no reference; nothing to compare")
    joints = {s.model.n for s in scns}
    if len(joints) != 1:
        raise InputError("compare: the scenarios drive different numbers of joints")
    out = (
        Path(args.out)
        if args.out
        else Path("out") / ("compare-" + "-vs-".join(s.name for s in scns))
    )
    if (out / "table5_1.json").exists() and not args.force:
        raise InputError(f"--out {out} already holds table5_1.json; use --force to overwrite it")
    _make_out(out)
    tables: list[dict[str, Any]] = []
    for s in scns:
        one, secs = progress.wait(
            f"{s.name}: running through the hardware loop", lambda s=s: run_one(s)
        )
        tables.append(one["record"]["table_5_1"])
        progress.say(f"{s.name}: done in {secs:.1f} s")
    thesis = THESIS_TABLE_5_1 if joints == {3} else None
    text = table_text([s.name for s in scns], tables, thesis)
    w = tables[0]["window"]
    head = f"Table 5.1 over {w[0]:g} < t <= {w[1]:g} s (armctl: simulated experiment; thesis: measured)"
    _write_json(
        out / "table5_1.json",
        {
            "scenarios": [s.name for s in scns],
            "armctl": dict(zip([s.name for s in scns], tables)),
            "thesis": thesis,
        },
    )
    (out / "table5_1.md").write_text(head + "\n\n" + text + "\n", encoding="utf-8")
    print(head)
    print(text)
    print(f"wrote {out}/: table5_1.json, table5_1.md")
    return 0
