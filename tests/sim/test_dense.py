"""Peaks between the saved steps: the Hermite refinement of a run (armctl.sim._dense)."""

import numpy as np
import pytest

from armctl.sim._dense import refine_grid


def _signal(t, t_peak, width=0.1):
    """A bump exp(-((t - t_peak)/width)^2) and its derivative: one peak of 1 at ``t_peak``."""
    x = (t - t_peak) / width
    y = np.exp(-(x**2))
    return y[:, None], (-2 * x / width * y)[:, None]


def test_the_fine_grid_finds_a_peak_between_two_steps():
    t = np.arange(0.0, 1.0 + 1e-12, 0.05)
    y, f = _signal(t, t_peak=0.425)  # midway between the samples at 0.40 and 0.45
    T, Y = refine_grid(t, y, f, 5)
    Y = np.asarray(Y)
    assert len(T) == 5 * (len(t) - 1) + 1
    assert np.allclose(np.asarray(T)[::5], t) and np.allclose(Y[::5], y)  # the saved grid kept
    assert Y.max() >= y.max()
    assert y.max() < 0.95  # the grid misses the peak by 6 % ...
    assert Y.max() > 0.99  # ... the fine grid finds it to 1 %


def test_a_peak_on_the_grid_is_the_fine_peak():
    t = np.arange(0.0, 1.0 + 1e-12, 0.05)
    y, f = _signal(t, t_peak=0.45)
    Y = np.asarray(refine_grid(t, y, f, 5)[1])
    # cubic Hermite under-reads the bump's cap (its error term has the sign of y''''): the
    # peak stays the sampled one
    assert Y.max() == pytest.approx(y.max(), abs=1e-12)


def test_a_held_step_repeats_its_start_across_a_jump():
    t = np.array([0.0, 0.1, 0.2])
    y = np.array([[1.0], [0.0], [0.0]])  # a reset to 0 at 0.1 s
    f = np.zeros_like(y)
    T, Y = refine_grid(t, y, f, 4, hold=np.array([True, False]))
    assert np.allclose(np.asarray(Y)[:4, 0], 1.0) and np.allclose(np.asarray(T)[:4], 0.0)


@pytest.mark.long
def test_figure_4_2_peak_torque_on_the_dense_grid_is_the_1_ms_runs():
    """001 Figure 4.2 (x1 = 0.475 reading): the 5 ms run's dense peak against a 1 ms run."""
    from armctl.scenario import load_scenario
    from armctl.scenario._run._build import build
    from armctl.sim import dense_trajectory, simulate

    s = build(load_scenario("planar3-se2-line", ["controller.target=[0.475,0.3,0]"]))
    tr = simulate(s.plant, s.controller, s.reference, s.q0, s.qd0, **s.sim)
    dense = dense_trajectory(s.plant, s.controller, s.reference, tr, dt=s.sim["dt"])
    fine = simulate(s.plant, s.controller, s.reference, s.q0, s.qd0, **{**s.sim, "dt": 0.001})
    grid, peak = np.abs(np.asarray(tr.u)).max(), np.abs(np.asarray(dense.u)).max()
    truth = np.abs(np.asarray(fine.u)).max()
    assert peak == pytest.approx(truth, rel=2e-3)
    assert grid < 0.97 * truth  # the saved grid is the artefact
