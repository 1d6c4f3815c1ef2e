"""The claims as Markdown tables: the generated blocks of ``docs/reproduction.md``.

A block is the text between ``<!-- claims:TOPIC -->`` and ``<!-- /claims -->`` (TOPIC: a
claims file's name without ``.toml``); :func:`render_topic` makes its table from a
report's outcomes and :func:`update_blocks` puts the tables in place, leaving the prose
around them as it is.
"""

import re

from ._claims import Topic
from ._judge import Outcome, value_text

#: A generated block: its topic and its text.
BLOCK = re.compile(r"<!-- claims:([\w.\-]+) -->\n(.*?)<!-- /claims -->", re.S)

HEADER = "| where | the thesis says | thesis | armctl | verdict |\n|---|---|---|---|---|\n"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def render_topic(topic: Topic, outcomes: "tuple[Outcome, ...] | list[Outcome]") -> str:
    """The Markdown table of ``topic``'s claims, one row per claim in file order."""
    by_id = {o.claim.id: o for o in outcomes}
    rows = []
    for c in topic.claims:
        o = by_id[c.id]
        verdict = o.verdict
        why = o.why()
        if why:
            verdict += f": {why}"
        armctl = f"{value_text(o.value, c.unit)} (`{c.scenario}` `{c.metric}`)"
        rows.append(
            f"| {_cell(c.where)} | {_cell(c.statement)} | {_cell(c.thesis_value or '—')} "
            f"| {_cell(armctl)} | {_cell(verdict)} |\n"
        )
    return HEADER + "".join(rows)


def blocks(text: str) -> dict[str, str]:
    """The generated blocks of a document: topic -> its text."""
    return {m.group(1): m.group(2) for m in BLOCK.finditer(text)}


def update_blocks(text: str, rendered: dict[str, str]) -> str:
    """``text`` with each block whose topic is in ``rendered`` replaced by that table;
    blocks of other topics stay as they are."""

    def put(m: re.Match) -> str:
        body = rendered.get(m.group(1), m.group(2))
        return f"<!-- claims:{m.group(1)} -->\n{body}<!-- /claims -->"

    return BLOCK.sub(put, text)
