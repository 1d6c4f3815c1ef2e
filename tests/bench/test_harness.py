"""The bench harness (``armctl.bench``) on tiny fake workloads (no timing assertions).

The JSON schema (one object keyed W1..W7 plus "meta", every tool mapped to median/min/max),
the agreement check refusing to time a wrong peer, skipped peers, latency entries,
self-timed results and the W7-style nesting by size; the shipped suite builds its workloads.
The command line's side is tests/cli/test_bench.py.
"""

import json
from pathlib import Path

import numpy as np
import pytest
from _fake_suite import FAST, counting, fake_suite, is_stats, max_dev

from armctl.bench import (
    DISAGREES,
    FAILED,
    OK,
    SKIPPED,
    WORKLOAD_KEYS,
    Budget,
    Entry,
    Measured,
    Prepared,
    Skip,
    Workload,
    render_table,
    run_bench,
    run_workload,
)


def test_json_schema_of_a_fake_suite():
    result = run_bench(quick=True, suite=fake_suite())
    assert set(result) == {*WORKLOAD_KEYS, "meta"}
    for key in WORKLOAD_KEYS:
        assert set(result[key]) == {"armctl", "peer"}
        for name, rec in result[key].items():
            recs = rec.values() if key == "W7" else [rec]
            for r in recs:
                assert is_stats(r) and r["status"] == OK, (key, name, r)
                assert r["min_s"] <= r["median_s"] <= r["max_s"]
    assert set(result["W7"]["armctl"]) == {"n1", "n10"}
    assert result["W1"]["peer"]["max_deviation"] == 0.0
    assert result["W1"]["peer"]["ratio_to_armctl"] > 0
    meta = result["meta"]
    assert len(meta["load_avg_start"]) == 3 and "machine" in meta and meta["quick"] is True
    assert meta["targets"][0]["met"] is True
    json.dumps(result)  # serialisable as it is
    assert "W7" in render_table(result)


def test_a_wrong_peer_is_rejected_and_not_timed():
    calls: list[int] = []
    w = Workload(
        "W1",
        "fake",
        [
            Entry("armctl", lambda: lambda: np.zeros(4), kind="armctl"),
            Entry("wrong", counting(np.full(4, 1e-3), calls), check=max_dev, tolerance=1e-6),
        ],
    )
    rec = run_workload(w, FAST)["wrong"]
    assert rec["status"] == DISAGREES
    assert rec["median_s"] is None and rec["min_s"] is None and rec["max_s"] is None
    assert rec["max_deviation"] == pytest.approx(1e-3)
    assert "tolerance" in rec["reason"]
    assert len(calls) == 1  # the checking run only: no timed repeats
    nan = Entry("nan", lambda: lambda: np.full(4, np.nan), check=max_dev, tolerance=1.0)
    w.entries[1] = nan
    assert run_workload(w, FAST)["nan"]["status"] == DISAGREES


def test_skipped_failed_and_missing_armctl():
    def skip():
        raise Skip("not installed here")

    def missing():
        raise ImportError("No module named 'nothing'")

    def broken():
        raise RuntimeError("boom\nsecond line")

    w = Workload(
        "W1",
        "fake",
        [
            Entry("armctl", lambda: lambda: 1.0, kind="armctl"),
            Entry("skip", skip),
            Entry("missing", missing),
            Entry("broken", broken),
        ],
    )
    recs = run_workload(w, FAST)
    assert recs["skip"] == {
        "median_s": None,
        "min_s": None,
        "max_s": None,
        "status": SKIPPED,
        "reason": "not installed here",
    }
    assert recs["missing"]["status"] == SKIPPED and "nothing" in recs["missing"]["reason"]
    assert recs["broken"]["status"] == FAILED and recs["broken"]["reason"] == "RuntimeError: boom"
    w.entries[0] = Entry("armctl", broken, kind="armctl")
    after = run_workload(w, FAST)
    assert after["armctl"]["status"] == FAILED and after["skip"]["status"] == SKIPPED
    assert "nothing to compare" in after["skip"]["reason"]


def test_latency_entries_self_timed_results_and_prepared_outputs():
    calls: list[int] = []
    latency = Entry("armctl", counting(0.0, calls), kind="armctl", calls=50)
    rec = run_workload(Workload("W3", "fake", [latency]), FAST)["armctl"]
    assert rec["n"] == 50 and "p99_s" in rec and len(calls) == 51  # warm-up + 50

    timed = Entry("armctl", lambda: lambda: Measured(seconds=2.5, peak_rss_mb=7.0), kind="armctl")
    rec = run_workload(Workload("W4", "fake", [timed]), FAST)["armctl"]
    assert rec["median_s"] == rec["min_s"] == rec["max_s"] == 2.5 and rec["peak_rss_mb"] == 7.0

    # a result's own fields (a profile) go into the record: the last timed call's
    turn = iter(range(100))
    profiled = Entry("armctl", lambda: lambda: Measured(seconds=1.0, extra={"profile": next(turn)}),
                     kind="armctl", repeats=3)  # fmt: skip
    rec = run_workload(Workload("W9", "fake", [profiled]), FAST)["armctl"]
    assert rec["n"] == 3 and rec["profile"] == 3  # the warm-up was 0, the timed calls 1, 2, 3

    per = Entry("armctl", lambda: lambda: None, kind="armctl", per=1000, repeats=4)
    rec = run_workload(Workload("W2", "fake", [per]), FAST)["armctl"]
    assert rec["n"] == 4 and rec["per_run_s"] == pytest.approx(rec["median_s"] / 1000)

    # the checked value may come from an untimed output() rather than the warm-up call
    prepared = Entry(
        "peer",
        lambda: Prepared(lambda: "not compared", lambda: np.ones(3)),
        check=lambda out, outs: float(np.max(np.abs(out - outs["armctl"]))),
        tolerance=0.0,
    )
    base = Entry("armctl", lambda: Prepared(lambda: None, lambda: np.ones(3)), kind="armctl")
    recs = run_workload(Workload("W6", "fake", [base, prepared]), FAST)
    assert recs["peer"]["status"] == OK and recs["peer"]["max_deviation"] == 0.0


def test_a_slow_peer_without_compilation_is_timed_once():
    calls: list[int] = []
    slow = Budget(seconds=0.0, min_repeats=3, max_repeats=5, min_repeats_slow=1)
    e = Entry("peer", counting(1.0, calls), first_call_counts=True)
    rec = run_workload(Workload("W1", "fake", [e]), slow)["peer"]
    assert rec["status"] == OK and rec["n"] == 1 and len(calls) == 1
    once = Entry("armctl", counting(1.0, calls), kind="armctl", first_call_counts=True, repeats=1)
    rec = run_workload(Workload("W7", "fake", [once]), FAST)["armctl"]
    assert rec["n"] == 1 and len(calls) == 2


def test_the_deadline_skips_workloads_not_started():
    past = Budget(seconds=0.01, deadline=0.0)
    w = Workload(
        "W1",
        "f",
        [Entry("armctl", lambda: lambda: 1, kind="armctl"), Entry("peer", lambda: lambda: 1)],
    )
    recs = run_workload(w, past)
    assert {r["status"] for r in recs.values()} == {SKIPPED}
    assert "time budget" in recs["peer"]["reason"]


def test_a_workload_started_before_the_deadline_runs_all_its_sizes(monkeypatch):
    import armctl.bench._harness as harness

    clock = iter([0.0, 10.0, 10.0, 10.0])  # the first size starts in time, the rest after
    monkeypatch.setattr(harness.time, "monotonic", lambda: next(clock, 10.0))
    budget = Budget(seconds=0.01, deadline=5.0, min_repeats=1, max_repeats=1)

    def sized(key: str, size: str) -> Workload:
        return Workload(key, "f", [Entry("armctl", lambda: lambda: 1, kind="armctl",
                                         repeats=1)], size=size)  # fmt: skip

    results, _ = harness.run_suite([sized("W10", "n2"), sized("W10", "n3"), sized("W9", "x")],
                                   budget)  # fmt: skip
    assert {r["status"] for r in results["W10"]["armctl"].values()} == {"ok"}
    assert results["W9"]["armctl"]["x"]["status"] == SKIPPED


def test_the_suite_ships_inside_the_package():
    import armctl.bench.workloads as package
    from armctl.bench import find_suite

    suite = find_suite()
    assert suite.__name__ == "armctl.bench.workloads.suite"
    assert Path(suite.__file__).parent == Path(package.__file__).parent


def test_the_real_suite_builds_its_workloads_without_running_them():
    from armctl.bench import find_suite

    suite = find_suite()
    for quick in (True, False):
        ws = suite.workloads(quick, WORKLOAD_KEYS)
        assert {w.key for w in ws} == set(WORKLOAD_KEYS)
        for w in ws:
            assert [e.name for e in w.entries if e.kind == "armctl"] == ["armctl"]
            assert all(e.check is not None for e in w.entries if e.kind == "peer")
        assert suite.budget(quick).max_repeats >= suite.budget(quick).min_repeats
    assert all(t["met"] is None for t in suite.targets({}))


def test_what_the_entries_share_is_closed_after_them_even_when_one_fails():
    closed: list[int] = []

    def broken():
        raise RuntimeError("this peer broke")

    w = Workload(
        "W1",
        "two entries sharing one resource",
        [Entry("armctl", lambda: lambda: 1.0, kind="armctl", repeats=2), Entry("peer", broken)],
        close=lambda: closed.append(len(closed)),
    )
    records = run_workload(w, FAST)
    assert records["armctl"]["status"] == OK and records["peer"]["status"] == FAILED
    assert closed == [0]  # once, after both entries
