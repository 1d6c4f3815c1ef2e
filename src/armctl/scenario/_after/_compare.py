"""Table 5.1 (000 section 5.3.4) for experiment scenarios, beside the thesis's numbers.

Each experiment scenario runs through the hardware loop (as :func:`armctl.run` does); the
comparison holds per joint the maximum input in counts, the energy per motor by (5.18),
and the maximum and mean position error over the window after the last phase switch
(5 < t <= 20 s for the circle experiments).
"""

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..._io import make_out, write_json, write_text
from ...errors import InputError
from ...progress import as_progress
from .._spec import load_scenario

ROWS = (
    ("max_counts", "max input [counts]", "{:.0f}"),
    ("energy", "energy per motor (5.18) [J]", "{:.2f}"),
    ("max_error", "max |q~| [rad]", "{:.3g}"),
    ("mean_error", "mean |q~| [rad]", "{:.3g}"),
)
#: What :meth:`Comparison.save` writes.
COMPARE_FILES = ("table5_1.json", "table5_1.md")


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


@dataclass(frozen=True)
class Comparison:
    """Table 5.1 of several experiment runs, and the thesis's (3-DoF runs only)."""

    names: tuple[str, ...]
    tables: tuple[dict[str, Any], ...]
    thesis: dict[str, dict] | None

    @property
    def heading(self) -> str:
        w = self.tables[0]["window"]
        return (
            f"Table 5.1 over {w[0]:g} < t <= {w[1]:g} s "
            "(armctl: simulated experiment; thesis: measured)"
        )

    def text(self) -> str:
        return self.heading + "\n" + table_text(list(self.names), list(self.tables), self.thesis)

    def save(self, out: str | Path) -> list[str]:
        out = make_out(Path(out))
        record = {
            "scenarios": list(self.names),
            "armctl": dict(zip(self.names, self.tables)),
            "thesis": self.thesis,
        }
        write_json(out / "table5_1.json", record)
        body = table_text(list(self.names), list(self.tables), self.thesis)
        write_text(out / "table5_1.md", self.heading + "\n\n" + body + "\n")
        return list(COMPARE_FILES)


def compare_experiments(
    scenarios: Iterable[str],
    overrides: Iterable[str] = (),
    progress: Any = None,
    *,
    allow_outside: bool = False,
) -> Comparison:
    """Run each experiment scenario through the hardware loop; their :class:`Comparison`."""
    from ...analysis import THESIS_TABLE_5_1
    from .._run._run_experiment import run_one

    prog = as_progress(progress)
    scns = [load_scenario(s, list(overrides), allow_outside=allow_outside) for s in scenarios]
    for s in scns:
        if s.kind != "experiment" or s.members:
            raise InputError(
                f"compare: '{s.name}' is not an experiment scenario "
                '([simulation] mode = "experiment", no [sweep])'
            )
        if s.data["reference"]["type"] == "none":
            raise InputError(f"compare: '{s.name}' tracks no reference; nothing to compare")
    joints = {s.model.n for s in scns}
    if len(joints) != 1:
        raise InputError("compare: the scenarios drive different numbers of joints")
    tables = []
    for s in scns:

        def work(s=s) -> dict[str, Any]:
            return run_one(s)

        one = prog.stage(f"{s.name}: running through the hardware loop", work)
        table = one["record"]["table_5_1"]
        if table is None:
            raise InputError(f"compare: {s.name}: {one['record']['table_5_1_missing']}")
        tables.append(table)
    thesis = THESIS_TABLE_5_1 if joints == {3} else None
    return Comparison(tuple(s.name for s in scns), tuple(tables), thesis)
