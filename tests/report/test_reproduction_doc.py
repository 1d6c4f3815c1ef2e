"""The generated tables of ``docs/reproduction.md`` hold what the claims and fresh runs say.

Every block ``<!-- claims:TOPIC -->`` names a topic of the registry and lists its claims
(no run needed); the 000 §5.2 block matches a fresh run of ``pera3-circle-sim`` (the
shared cheap report); under ``--long`` every block matches a fresh run of every scenario.
Regenerate with ``python tests/report/make_reproduction_doc.py``.
"""

import importlib.util
from pathlib import Path

import pytest
from _report_helpers import DOC, TOPIC, differences, rows

from armctl.report import blocks, judge, load_claims, render_topic, reproduce

BLOCKS = blocks(DOC.read_text(encoding="utf-8"))
TOPICS = {t.name: t for t in load_claims()}
FIX = "run python tests/report/make_reproduction_doc.py"


def test_the_page_has_the_converted_tables():
    # the tables that compare a thesis number with a run's, one block per topic
    assert {
        "000-5.2-circle",
        "000-5.3.4-table5.1",
        "001-fig3.7-planar2",
        "001-fig3.2-3.8-planar3",
        "001-fig3.9-circle",
        "001-fig4.2-se2",
        "001-tableA.1-joint-gyro",
        "001-wam-4.3-4.6",
    } <= set(BLOCKS)


@pytest.mark.parametrize("name", sorted(BLOCKS))
def test_every_block_lists_its_topics_claims(name):
    assert name in TOPICS, f"docs/reproduction.md has a block for unknown topic {name}"
    topic = TOPICS[name]
    unjudged = render_topic(topic, [judge(c, None) for c in topic.claims])
    assert [r[:3] for r in rows(BLOCKS[name])] == [r[:3] for r in rows(unjudged)], FIX


@pytest.mark.parametrize("name", sorted(BLOCKS))
def test_no_block_shows_a_metric_its_run_lacks(name):
    # a claim whose metric path is not in its run's record renders as "error: ..."
    # (a scenario that became a sweep keeps its numbers under runs.N)
    errors = [r[:3] for r in rows(BLOCKS[name]) if r[-1].startswith("error")]
    assert errors == [], FIX


def test_the_circle_block_matches_a_fresh_run(circle_report):
    topic = TOPICS[TOPIC]
    fresh = render_topic(topic, circle_report.outcomes_of(topic))
    assert differences(BLOCKS[TOPIC], fresh) == [], FIX


def test_a_changed_number_is_caught():
    # not vacuous: the comparison sees a number off by more than its last digit (5 units)
    block = BLOCKS["001-tableA.1-joint-gyro"]
    row = rows(block)[0]
    number = row[3].split("°", 1)[0]
    changed = block.replace(f"| {number}°", f"| {float(number) + 0.05:.4g}°", 1)
    assert changed != block and len(differences(block, changed)) == 1
    assert differences(block, block) == []


@pytest.mark.long
def test_every_block_matches_fresh_runs(tmp_path):
    report = reproduce(tmp_path / "r")
    bad = {}
    for t in report.topics:
        if t.name in BLOCKS:
            diff = differences(BLOCKS[t.name], render_topic(t, report.outcomes_of(t)))
            if diff:
                bad[t.name] = diff
    assert bad == {}, FIX


def _generator():
    path = Path(__file__).with_name("make_reproduction_doc.py")
    spec = importlib.util.spec_from_file_location("make_reproduction_doc", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_counts_are_the_blocks_verdicts():
    # the counts block says how many claims of the page's blocks have each verdict
    from armctl.report import VERDICTS

    text = DOC.read_text(encoding="utf-8")
    found = dict.fromkeys(VERDICTS, 0)
    for block in BLOCKS.values():
        for row in rows(block):
            verdict = next(v for v in sorted(VERDICTS, key=len, reverse=True)
                           if row[-1].startswith(v))  # fmt: skip
            found[verdict] += 1
    table = _generator().counts_table(found)
    assert _generator().COUNTS.search(text).group(2) == table, FIX
