"""The claims registry, the verdicts and the report's assembly, without running anything:
run folders are made by hand with the current run key, so :func:`reproduce` reuses them."""

import json
import re

import pytest

from armctl.errors import ClaimsError, UnknownNameError
from armctl.report import (
    NOT_IN_ONLY,
    NOT_IN_QUICK,
    VERDICTS,
    Check,
    SourceRecorder,
    judge,
    load_claims,
    load_figures,
    lookup,
    read_topic,
    render_topic,
    reproduce,
    reusable,
    run_key,
    select,
    update_blocks,
)

TOPIC = """\
title = "a made-up topic"
thesis = "000"
scenarios = ["pera3-circle-sim"]
figures = ["pera3-circle-sim/positions.png"]

[[claim]]
id = "t-settle"
where = "§5.2"
statement = "Convergence is achieved well within one second"
thesis_value = "well within 1 s"
scenario = "pera3-circle-sim"
metric = "settle_time"
unit = "s"
check = { op = "<", value = 1.0 }
explanation = ""

[[claim]]
id = "t-q3"
where = "§5.2"
statement = "q3 overshoots by 0.1 rad"
thesis_value = "0.1 rad"
scenario = "pera3-circle-sim"
metric = "overshoot.2"
unit = "rad"
check = { op = "approx", value = 0.1, rtol = 0.1, model = "a named difference" }
explanation = "a suspected cause, no computation"

[[claim]]
id = "t-u"
where = "§5.2"
statement = "u peaks on joint 1"
thesis_value = "q1"
scenario = "pera3-circle-sim"
metric = "max_abs_u"
unit = "N m"
check = { op = "argmax", value = 1 }
explanation = ""

[[claim]]
id = "t-typo"
where = "§5.2"
statement = "a metric the record does not have"
thesis_value = "1"
scenario = "pera3-circle-sim"
metric = "max_abs_uu.0"
check = { op = "<", value = 1 }
"""


def test_the_shipped_claims_and_figure_map_load():
    topics = load_claims()
    assert len(topics) >= 8 and sum(len(t.claims) for t in topics) >= 100
    for t in topics:  # every approx band says where it comes from
        for c in t.claims:
            assert c.check.op != "approx" or c.check.kind in ("digits", "reading", "model", "band")
    assert {t.thesis for t in topics} == {"000", "001"}
    load_figures()  # validated where it exists


@pytest.mark.parametrize(
    "check, x, holds",
    [
        (Check("approx", 0.012, rtol=0.1, model="m"), 0.0131, True),
        (Check("approx", 0.012, rtol=0.1, model="m"), 0.0133, False),
        (Check("approx", -20.02, atol=0.1, model="m"), -19.97, True),
        (Check("approx", 0.012, digits=2), 0.01249, True),  # "1.2 cm": +- 0.5 mm
        (Check("approx", 0.012, digits=2), 0.01251, False),
        (Check("approx", 2128.0, digits=4), 2128.4, True),
        (Check("approx", 2128.0, digits=4), 2128.6, False),
        (Check("<", 1.0), 0.325, True),
        (Check("<", 1.0), 1.0, False),
        (Check(">=", 2.0), 2.0, True),
        (Check("argmax", 2), [0.16, 0.02, 1.14], True),
        (Check("argmax", 0), [0.16, 0.02, 1.14], False),
        (Check("none"), 3.0, None),
        (Check(">=", 1), True, True),
        (Check(">=", 1), False, False),
    ],
)
def test_checks(check, x, holds):
    assert check.holds(x) is holds


def test_a_check_on_the_wrong_type_is_a_type_error():
    with pytest.raises(TypeError, match="needs a number"):
        Check("<", 1.0).holds(None)
    with pytest.raises(TypeError, match="list of numbers"):
        Check("argmax", 0).holds(3.0)


def test_lookup_walks_tables_and_lists_and_names_what_is_missing():
    record = {"runs": [{"a": 1}, {"a": {"[1, T]": [4, 5]}}]}
    assert lookup(record, "runs.1.a.[1, T].1") == 5
    with pytest.raises(KeyError, match="no 'b' in runs.0"):
        lookup(record, "runs.0.b")
    with pytest.raises(KeyError, match="not an index of runs"):
        lookup(record, "runs.7.a")


def test_verdicts(tmp_path):
    (tmp_path / "t.toml").write_text(TOPIC)
    topic = read_topic(tmp_path / "t.toml")
    record = {"status": "completed", "settle_time": 0.3, "overshoot": [None, None, 0.45],
              "max_abs_u": [7.9, 0.6, 7.4]}  # fmt: skip
    got = [judge(c, record).verdict for c in topic.claims]
    # prose without a computation is not a known cause
    assert got == ["agrees", "differs (unexplained)", "differs (unexplained)", "error"]
    assert "no computation backs a cause" in judge(topic.claims[1], record).why()
    assert judge(topic.claims[0], None, NOT_IN_QUICK).verdict == "not run"
    diverged = judge(topic.claims[0], {"status": "diverged"})
    assert diverged.verdict == "error" and "did not complete" in diverged.detail


def test_the_ids_are_unique_across_files(tmp_path):
    (tmp_path / "a.toml").write_text(TOPIC)
    (tmp_path / "b.toml").write_text(TOPIC)
    with pytest.raises(ClaimsError, match="b.toml: claim 't-settle': id used already in a.toml"):
        load_claims(tmp_path)


def test_only_selects_topics_and_scenarios_and_suggests_on_a_typo():
    topics = load_claims()
    kept, scenarios = select(topics, ["001-fig4.2-se2", "wam7-tj-pose"])
    assert [t.name for t in kept] == ["001-fig4.2-se2", "001-wam-4.3-4.6"]
    # a topic's scenarios include those its causes' computations read
    assert scenarios == {"planar3-se2-line", "planar3-se2-tj-vs-gyro-x475", "wam7-tj-pose"}
    assert select(topics, "wam7-tj-pose,planar3-se2-line")[1] == {
        "planar3-se2-line",
        "wam7-tj-pose",
    }  # one string
    with pytest.raises(UnknownNameError, match="did you mean '001-fig4.2-se2'"):
        select(topics, ["001-fig4.2-se3"])


def _fake_run(out, scenario: str, record: dict) -> None:
    """A finished run of ``scenario`` as reproduce leaves it, with the current key."""
    folder = out / "runs" / scenario
    folder.mkdir(parents=True)
    (folder / "metrics.json").write_text(json.dumps(record))
    with SourceRecorder() as rec:
        pass
    stamp = {"key": run_key(scenario), "sources": rec.sources}
    (folder / "reproduce.json").write_text(json.dumps(stamp))


def test_reproduce_reuses_a_finished_run_and_reports_a_bad_metric_path(tmp_path):
    claims = tmp_path / "claims"
    claims.mkdir()
    (claims / "t.toml").write_text(TOPIC)
    out = tmp_path / "r"
    record = {"status": "completed", "settle_time": 0.3, "overshoot": [None, None, 0.45],
              "max_abs_u": [7.9, 0.6, 7.4]}  # fmt: skip
    _fake_run(out, "pera3-circle-sim", record)
    report = reproduce(out, only=["pera3-circle-sim"], claims=claims)
    assert [r.reused for r in report.runs] == [True]
    assert report.counts["agrees"] == 1 and report.counts["error"] == 1
    page = report.index.read_text()
    assert "no &#x27;max_abs_uu&#x27; in the record" in page  # the error, in the page
    assert not re.search(r"(src|href)=\"(https?:)?//", page)  # nothing off the machine
    assert json.loads((out / "report.json").read_text())["counts"] == report.counts
    # the same folder with another scenario content (a stale key) is run again, not read
    (out / "runs" / "pera3-circle-sim" / "reproduce.json").write_text('{"key": "old"}')
    assert reusable(out / "runs" / "pera3-circle-sim", "pera3-circle-sim") is None


def test_quick_lists_the_experiments_as_not_run(tmp_path):
    report = reproduce(tmp_path / "r", quick=True, only=["000-5.3.4-table5.1"])
    assert report.runs == ()
    assert report.not_run == {"pera3-circle-exp": NOT_IN_QUICK,
                              "pera3-circle-exp-nonsat": NOT_IN_QUICK}  # fmt: skip
    assert report.counts["not run"] == len(report.outcomes) == 30
    assert "not run in --quick" in report.index.read_text()
    _, scenarios = select(load_claims(), ["pera3-circle-exp"])
    assert scenarios == {"pera3-circle-exp"} and NOT_IN_ONLY == "not in --only"
    assert list(VERDICTS[:6]) == ["agrees to the printed digits", "agrees within a modelling band",
                                  "agrees", "differs (known cause)", "differs (unexplained)",
                                  "not run"]  # fmt: skip


def test_the_markdown_blocks_are_replaced_and_the_prose_kept(tmp_path):
    (tmp_path / "t.toml").write_text(TOPIC)
    topic = read_topic(tmp_path / "t.toml")
    table = render_topic(topic, [judge(c, {"settle_time": 0.325}) for c in topic.claims])
    text = "prose before\n<!-- claims:t -->\nold\n<!-- /claims -->\nprose after\n"
    new = update_blocks(text, {"t": table})
    assert new.startswith("prose before\n<!-- claims:t -->\n| where |")
    assert new.endswith("<!-- /claims -->\nprose after\n")
    assert "| 0.325 s (`pera3-circle-sim` `settle_time`) | agrees |" in new
    assert update_blocks(text, {}) == text


def test_a_run_is_reused_until_a_source_it_recorded_changes(tmp_path):
    import hashlib
    from pathlib import Path

    import armctl

    data = Path(armctl.__file__).parent / "robots" / "data" / "puma560.toml"
    with SourceRecorder() as rec:
        data.read_text()  # a data file the run opens is recorded (the audit hook)
    assert "armctl/robots/data/puma560.toml" in rec.sources
    assert "armctl/report/_claims.py" not in rec.sources and "armctl/_io.py" in rec.sources
    assert not any(k.startswith(("armctl/report/", "armctl/cli/")) for k in rec.sources)
    out = tmp_path / "r"
    _fake_run(out, "pera3-circle-sim", {"status": "completed", "settle_time": 0.3})
    folder = out / "runs" / "pera3-circle-sim"
    assert reusable(folder, "pera3-circle-sim") is not None
    # a user's file among the sources: reused while its bytes are the recorded ones
    user = tmp_path / "user_law.py"
    user.write_text("K = 1\n")
    stamp = json.loads((folder / "reproduce.json").read_text())
    stamp["sources"][str(user)] = hashlib.sha256(b"K = 1\n").hexdigest()
    (folder / "reproduce.json").write_text(json.dumps(stamp))
    assert reusable(folder, "pera3-circle-sim") is not None
    user.write_text("K = 2\n")
    assert reusable(folder, "pera3-circle-sim") is None
    # a stamp without recorded sources (an older report's) is not trusted
    del stamp["sources"]
    (folder / "reproduce.json").write_text(json.dumps(stamp))
    assert reusable(folder, "pera3-circle-sim") is None
