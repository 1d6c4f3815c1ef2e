"""Progress reports: the countdown's estimate, durations as text, the final line."""

import io
import sys
import time

import pytest

import armctl.progress as progress_module
from armctl.progress import Countdown, TerminalProgress, bar_text, seconds_text


@pytest.mark.parametrize(
    ("seconds", "text"),
    [(0.04, "0.0 s"), (1.25, "1.2 s"), (42.4, "42 s"), (185.0, "3 min 5 s"), (7300, "2 h 1 min")],
)
def test_durations_read_as_a_person_reads_them(seconds, text):
    assert seconds_text(seconds) == text


def test_the_countdown_estimates_from_the_timed_items_only():
    now = [0.0]
    count = Countdown(10, clock=lambda: now[0])
    assert count.left() is None and count.left_text() == ""
    now[0] = 30.0  # e.g. a compilation before the work: not counted after start()
    count.start()
    now[0] = 32.0
    assert count.add(4) == 2.0  # 4 items in 2 s: 0.5 s each
    assert count.left() == pytest.approx(3.0) and count.left_text() == "; about 3.0 s left"
    count.add(2, timed=False)  # reused: done, but no time of their own
    assert count.done == 6 and count.timed == 4 and count.left() == pytest.approx(2.0)
    now[0] = 34.0
    count.add(4)
    assert count.left_text() == ""  # nothing left


def test_the_last_line_splits_the_wall_time_into_its_phases(capsys):
    progress = TerminalProgress()
    assert [name for name, _ in progress.phases] == ["start-up"]  # the time until it was made
    progress.t0 = time.perf_counter() - 5.0  # the command started 5 s ago
    progress.phases[:] = [("start-up", 2.0), ("writing", 0.0), ("figures", 1.0)]
    progress.done()
    line = capsys.readouterr().err.strip()
    # a phase under 0.05 s is left out; "other" is the time outside the phases
    assert line == "armctl: done in 5.0 s (start-up 2.0 s, figures 1.0 s, other 2.0 s)"


@pytest.mark.parametrize(
    ("done", "total", "text"),
    [
        (0.0, 20.0, "[....................] 0.0 of 20 s"),
        (5.0, 20.0, "[#####...............] 5.0 of 20 s"),
        (20.0, 20.0, "[####################] 20.0 of 20 s"),
        (25.0, 20.0, "[####################] 25.0 of 20 s"),  # past the end: a full bar
    ],
)
def test_a_bar_shows_how_far_a_phase_has_come(done, total, text):
    assert bar_text(done, total) == text


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_on_a_terminal_the_ticker_shows_the_bar_and_plain_stderr_never_does(monkeypatch):
    monkeypatch.setattr(progress_module, "TICK_S", 0.01)
    for stream, shown in ((_Terminal(), True), (io.StringIO(), False)):
        monkeypatch.setattr(sys, "stderr", stream)
        progress = TerminalProgress()

        def work(progress=progress):
            progress.advance(5.0, 20.0)
            time.sleep(0.2)  # some ticks of 0.01 s
            return 1

        assert progress.stage("running", work) == 1
        text = stream.getvalue()
        assert ("[#####...............] 5.0 of 20 s" in text) is shown, text
        assert ("\r" in text) is shown


def test_a_long_fixed_step_run_reports_the_time_it_reached_with_the_same_numbers(monkeypatch):
    """A run of at least PROGRESS_STEPS steps reports its progress from inside the compiled
    loop (the terminal's bar; a 2-million-step run no longer sits silent); the numbers are
    those of the run without reports.  The threshold is lowered to keep the run short."""
    import jax.numpy as jnp
    import numpy as np

    import armctl.sim._simulate as sim_mod
    from armctl.control import JointPD
    from armctl.references import SetPoint
    from armctl.robots import get_robot
    from armctl.sim import Plant, simulate

    robot = get_robot("planar2")
    plant = Plant(robot)
    ref = SetPoint(jnp.asarray([0.5, 0.5]))
    ctrl = JointPD(robot, Kp=[10.0, 10.0], Kd=[1.0, 1.0])
    kw = dict(t1=0.05, dt=0.01, solver="rk4")
    plain = simulate(plant, ctrl, ref, jnp.zeros(2), **kw)
    monkeypatch.setattr(sim_mod, "PROGRESS_STEPS", 2)
    seen: list[float] = []
    reported = simulate(plant, ctrl, ref, jnp.zeros(2), progress=seen.append, **kw)
    assert len(seen) == 5 and sorted(seen) == pytest.approx(np.arange(1, 6) * 0.01)
    for key in ("q", "p", "u"):
        assert np.array_equal(np.asarray(getattr(plain, key)), np.asarray(getattr(reported, key)))


def test_the_stage_of_a_long_run_says_its_size():
    from armctl.scenario._run._run_simulation import _size

    assert _size({"t1": 20.0, "dt": 1e-5, "solver": "rk4"}) == (
        " (2,000,000 rk4 steps; the time reached shows on a terminal)"
    )
    assert _size({"t1": 20.0, "dt": 0.005, "solver": "rk4"}) == ""


def test_a_timed_step_counts_in_the_last_line_without_a_line_of_its_own(capsys):
    prog = TerminalProgress(started=time.perf_counter())
    assert prog.timed("the model", lambda: 7) == 7
    assert [name for name, _ in prog.phases] == ["start-up", "the model"]
    assert capsys.readouterr().err == ""  # announced by no line


def test_a_runs_short_steps_are_phases_of_its_own_so_other_is_what_is_left():
    """The scenario's loading, the model's building and the metrics are named in the last
    line, not left in "other"."""
    from armctl import run
    from armctl.progress import SilentProgress

    prog = SilentProgress()
    run("pera3-circle-sim", progress=prog, overrides=["simulation.duration=2"])
    names = [name for name, _ in prog.phases]
    for phase in ("the scenario", "the model", "the metrics"):
        assert phase in names, names
