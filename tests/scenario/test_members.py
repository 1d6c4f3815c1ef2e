"""Sweep members run one by one: a line per member with done/total and the time left."""

import pytest

from armctl.errors import SimulationDiverged
from armctl.progress import SilentProgress, TerminalProgress
from armctl.scenario._run._members import MemberStore, run_members

LABELS = ["a", "b", "c", "d"]
SCENARIOS = [{"controller": {"k": i}} for i in range(4)]


def _store(out, resume):
    return MemberStore(out, resume, LABELS, SCENARIOS)


class Clock:
    """A fake ``time.perf_counter``: seconds pass only when a test says so."""

    def __init__(self):
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def _runner(clock, seconds, fail=()):
    """``run(i)`` that takes ``seconds[i]`` of fake time (and raises for ``i in fail``)."""

    def run(i):
        clock.now += seconds[i]
        if i in fail:
            raise SimulationDiverged(f"diverged at t = {i} s")
        return {"status": "completed", "i": i}, {"x": [float(i)]}

    return run


def test_each_member_says_how_many_are_done_and_about_how_long_the_rest_takes():
    clock, said = Clock(), []
    run = _runner(clock, [1.0, 2.0, 3.0, 2.0])
    out = run_members(_store(None, False), run, said.append, clock)
    assert said == [
        "run 1 of 4 (a) finished in 1.0 s; about 3.0 s left",  # mean 1 s, 3 left
        "run 2 of 4 (b) finished in 2.0 s; about 3.0 s left",  # mean 1.5 s, 2 left
        "run 3 of 4 (c) finished in 3.0 s; about 2.0 s left",  # mean 2 s, 1 left
        "run 4 of 4 (d) finished in 2.0 s",
    ]
    assert [r["i"] for r in out["records"]] == [0, 1, 2, 3]


def test_a_failed_member_is_said_and_counts_in_the_mean():
    clock, said = Clock(), []
    run = _runner(clock, [1.0, 3.0, 2.0, 2.0], fail={1})
    out = run_members(_store(None, False), run, said.append, clock)
    assert said[1] == "run 2 of 4 (b) failed after 3.0 s: diverged at t = 1 s; about 4.0 s left"
    assert out["failed"] == {"b": "diverged at t = 1 s"}


def test_reused_members_are_counted_done_but_not_in_the_mean(tmp_path):
    clock = Clock()
    first = _store(tmp_path, False)
    for i in (0, 1):
        first.save(i, {"label": LABELS[i], "status": "completed"}, {"x": [0.0]})

    class SlowStore(MemberStore):
        def finished(self, i):
            clock.now += 10.0  # reading a saved member: not a member's run time
            return super().finished(i)

    said: list[str] = []
    run = _runner(clock, [0.0, 0.0, 4.0, 4.0])
    store = SlowStore(tmp_path, True, LABELS, SCENARIOS)
    out = run_members(store, run, said.append, clock)
    assert said == [
        "run 1 of 4 (a): finished earlier, reused (--resume)",
        "run 2 of 4 (b): finished earlier, reused (--resume)",
        "run 3 of 4 (c) finished in 4.0 s; about 4.0 s left",  # 4 s x 1 left, not 4/3 s
        "run 4 of 4 (d) finished in 4.0 s",
    ]
    assert [r.get("resumed", False) for r in out["records"]] == [True, True, False, False]


@pytest.mark.parametrize("progress", [SilentProgress(), TerminalProgress(quiet=True)])
def test_a_silent_progress_prints_nothing(progress, capsys):
    clock = Clock()
    run = _runner(clock, [1.0] * 4, fail={2})
    run_members(_store(None, False), run, progress.say, clock)
    assert capsys.readouterr() == ("", "")


def test_the_terminal_prints_plain_lines_when_stderr_is_not_a_terminal(capsys):
    clock = Clock()
    run = _runner(clock, [1.0] * 4)
    run_members(_store(None, False), run, TerminalProgress().say, clock)
    err = capsys.readouterr().err
    assert "\r" not in err
    assert err.splitlines()[0] == "armctl: run 1 of 4 (a) finished in 1.0 s; about 3.0 s left"
    assert len(err.splitlines()) == 4
