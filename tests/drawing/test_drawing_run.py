"""The sampled-data drawing run on a short horizon: the canvas acts only when there,
plain tracking draws at the nominal canvas and misses a far one, force control draws both,
the heuristic's compensation stays non-negative.  One compiled batch for all cases."""

import numpy as np
import pytest

from armctl.drawing import build_setup, drawing_task, run_batch
from armctl.drawing._report import evaluate, run_ink
from helpers import ALGEBRAIC

#: A lap of 3 s (the thesis's is 15 s) keeps the run short: 1200 samples at 200 Hz.
PERIOD = 3.0


@pytest.fixture(scope="module")
def runs():
    task = drawing_task("pera3", "circle", period=PERIOD)
    cases = [
        ("plain", 0.0),
        ("plain", 0.005),
        ("force", 0.005),
        ("heuristic", -0.006),
        ("force", -0.006),
    ]
    setups = [build_setup(task, m, off) for m, off in cases]
    out = run_batch(setups)
    return task, {case: (run, evaluate(run, task)) for case, run in zip(cases, out)}


def test_no_force_before_the_canvas_is_there(runs):
    _, res = runs
    run, _ = res[("plain", 0.0)]
    s = run.setup
    before = run.t < float(s.canvas.present_from) - float(s.canvas.arrival)
    assert np.all(run.normal_force[before] == 0.0)
    assert np.all(run.normal_force >= 0.0)


def test_plain_tracking_draws_on_the_nominal_canvas(runs):
    _, res = runs
    run, m = res[("plain", 0.0)]
    assert m["coverage"] > 0.95
    assert m["chamfer_m"] < 2e-3
    # the marker is pressed in by about its 4 mm extension: k_s e = 1.2 N
    assert m["force_mean_n"] == pytest.approx(1.2, abs=0.3)
    assert np.all(run.c == 0.0) and np.all(run.s == 0.0)


def test_a_canvas_5mm_too_far_defeats_plain_tracking_but_not_force_control(runs):
    _, res = runs
    assert res[("plain", 0.005)][1]["coverage"] == 0.0
    m = res[("force", 0.005)][1]
    assert m["coverage"] > 0.9
    assert m["force_mean_n"] == pytest.approx(1.0, abs=0.25)
    run = res[("force", 0.005)][0]
    assert run.s.max() > 0.004  # it went out to find the canvas


def test_the_heuristic_pulls_back_from_a_close_canvas_and_never_below_zero(runs):
    _, res = runs
    run, m = res[("heuristic", -0.006)]
    assert run.c.max() > 0.0
    assert run.c.min() >= 0.0
    np.testing.assert_allclose(run.q_cmd[:, 0], run.q_ref[:, 0] - run.c, atol=ALGEBRAIC)  # (5.28)


def test_force_control_backs_off_a_close_canvas(runs):
    _, res = runs
    run, m = res[("force", -0.006)]
    assert run.s.min() < -0.004
    assert m["force_mean_n"] < res[("heuristic", -0.006)][1]["force_mean_n"]
    ink = run_ink(run)
    assert ink.points.shape[1] == 2
