"""Regenerate the claims tables of ``docs/reproduction.md`` and the README's screenshot.

    python tests/report/make_reproduction_doc.py [--cache DIR]

Runs every scenario of the claims registry through :func:`armctl.report.reproduce` into
``DIR`` (default ``out/reproduce``, the folder ``armctl reproduce`` writes: finished runs
of the same scenario and armctl source are reused), renders each topic that has a block
``<!-- claims:TOPIC -->`` ... ``<!-- /claims -->`` in the page and the report's counts per
verdict (``<!-- report-counts: ... -->``), writes the page, and saves
a screenshot of the report's page in headless Chromium as ``docs/img/report.png`` (left as
it is, with a note, where no browser is installed).  The prose around the blocks is not
touched; ``tests/report/test_reproduction_doc.py`` checks the blocks against fresh runs.
"""

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "reproduction.md"
SHOT = ROOT / "docs" / "img" / "report.png"
sys.path.insert(0, str(Path(__file__).resolve().parent))


COUNTS = re.compile(r"(<!-- report-counts: [^\n]*-->\n)(.*?)(<!-- /report-counts -->)", re.S)


def counts_table(counts: dict[str, int]) -> str:
    """The report's claims per verdict, as a Markdown table (every verdict, zeros too)."""
    head = "| " + " | ".join(counts) + " | claims |\n|" + "---|" * (len(counts) + 1) + "\n"
    return (
        head + "| " + " | ".join(str(n) for n in counts.values()) + f" | {sum(counts.values())} |\n"
    )


def put_counts(text: str, table: str) -> str:
    """``text`` with the counts block holding ``table``."""
    if not COUNTS.search(text):
        raise SystemExit(f"{DOC}: no <!-- report-counts: ... --> block")
    return COUNTS.sub(lambda m: m.group(1) + table + m.group(3), text)


def main(argv: list[str] | None = None) -> int:
    from armctl.report import blocks, render_topic, reproduce, update_blocks

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cache", type=Path, default=ROOT / "out" / "reproduce")
    args = p.parse_args(argv)
    text = DOC.read_text(encoding="utf-8")
    present = blocks(text)
    report = reproduce(args.cache, progress=lambda line: print(line, file=sys.stderr))
    rendered = {
        t.name: render_topic(t, report.outcomes_of(t)) for t in report.topics if t.name in present
    }
    text = update_blocks(text, rendered)
    DOC.write_text(put_counts(text, counts_table(report.counts)), encoding="utf-8")
    print(f"{DOC.relative_to(ROOT)}: {len(rendered)} blocks from {report.out}")
    absent = [t.name for t in report.topics if t.name not in present]
    if absent:
        print(f"topics with no block in the page: {', '.join(absent)}")
    print(report.summary())
    from _browser import missing, screenshot

    why = missing()
    if why:
        print(f"{SHOT.relative_to(ROOT)} not updated: {why}")
    else:
        SHOT.parent.mkdir(parents=True, exist_ok=True)
        screenshot(report.index, SHOT, height=1000)
        print(f"wrote {SHOT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
