"""docs/performance.md's W8 tables from the saved ``armctl bench --only W8 --json`` records.

    .venv/bin/armctl bench --only W8 --json > benchmarks/records/w8-DATE-preview-a.json
    .venv/bin/python benchmarks/studio_table.py

Rewrites the part of docs/performance.md between the ``<!-- w8:begin -->`` and
``<!-- w8:end -->`` markers: one table per set of records (:data:`SETS`), a row per record,
a column per entry (median [min .. max] of its moves) and the load at the record's start.
``--no-write`` prints the tables instead.
"""

import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "docs" / "performance.md"
RECORDS = REPO / "benchmarks" / "records"
BEGIN, END = "<!-- w8:begin -->", "<!-- w8:end -->"
#: (the set's title, its records' file names without the ``.json``)
SETS = (
    (
        "Without the preview (every chart is the exact run)",
        [f"w8-2026-12-25-{x}" for x in "abcd"],
    ),
    (
        "With the preview (the first chart drawn is the preview)",
        [f"w8-2026-12-25-preview-{x}" for x in "abc"],
    ),
)
#: the column of each entry
COLUMNS = {
    "armctl": "`armctl`",
    "armctl: exact run drawn": "exact run drawn",
    "armctl: pixels": "`armctl: pixels`",
    "armctl: run shown, charts not yet drawn": "status line",
    "armctl: charts built anew": "charts built anew",
}


def _cell(rec: dict | None) -> str:
    if rec is None:
        return "–"
    if rec.get("status") != "ok":
        return f"*{rec.get('status')}*"
    return f"{rec['median_s']:.2f} s [{rec['min_s']:.2f} .. {rec['max_s']:.2f}]"


def render(sets=SETS) -> str:
    out = [BEGIN]
    for title, names in sets:
        records = {n: json.loads((RECORDS / f"{n}.json").read_text()) for n in names}
        entries = [e for e in COLUMNS if any(e in r["W8"] for r in records.values())]
        out += ["", f"*{title}*, medians [min .. max] (n per entry in the records):", ""]
        out.append("| record | load | " + " | ".join(COLUMNS[e] for e in entries) + " |")
        out.append("|---|---|" + "---|" * len(entries))
        for name, r in records.items():
            load = r["meta"]["load_avg_start"][0]
            cells = " | ".join(_cell(r["W8"].get(e)) for e in entries)
            out.append(f"| `{name}` | {load:.1f} | {cells} |")
    out += ["", END]
    return "\n".join(out)


def main(argv) -> int:
    text = render()
    if "--no-write" in argv:
        print(text)
        return 0
    doc = DOC.read_text(encoding="utf-8")
    if doc.count(BEGIN) != 1 or doc.count(END) != 1:
        print(f"{DOC}: no single {BEGIN} ... {END} pair", file=sys.stderr)
        return 2
    head, rest = doc.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    DOC.write_text(head + text + tail, encoding="utf-8")
    print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
