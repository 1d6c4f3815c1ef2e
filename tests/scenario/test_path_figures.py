"""The task-space figures: only what the law uses, every start, side-by-side comparisons,
the SE(2) frames, Figure A.2 per gain; sweeps of several keys at once (no simulation: the
runs are synthetic end-effector paths)."""

from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.quiver import Quiver

from armctl.errors import ScenarioError
from armctl.scenario import load_scenario
from armctl.scenario._types._task_figures import comparison_figure, direction_figure, path_figure


def _path(start, target=(0.30, 0.30), k=60):
    s = np.linspace(0.0, 1.0, k)[:, None]
    xy = (1 - s) * np.asarray(start) + s * np.asarray(target)
    xy[:, 1] += 0.05 * np.sin(np.pi * s[:, 0])  # a bow, as a real run makes
    theta = 0.3 * s[:, 0]
    c, sn = np.cos(theta), np.sin(theta)
    R = np.zeros((k, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -sn, sn, c, 1.0
    return SimpleNamespace(ee=np.column_stack([xy, np.zeros(k)]), ee_rotation=R)


STARTS = [(-0.52, 0.35), (0.60, -0.20), (0.10, -0.55), (-0.10, 0.60)]


def _quivers(ax):
    return [c for c in ax.collections if isinstance(c, Quiver)]


def test_the_transpose_jacobian_figure_draws_no_field_it_does_not_use():
    scn = load_scenario("planar3-tj-initials")
    tables = [m.data["controller"] for m in scn.members]
    fig = path_figure(scn.model, tables, [_path(s) for s in STARTS], list(scn.labels))
    ax = fig.axes[0]
    assert not _quivers(ax)
    assert not any("desired path" in str(line.get_label()) for line in ax.get_lines())
    assert len([ln for ln in ax.get_lines() if ln.get_label() in scn.labels]) == 4


def test_figure_3_8_draws_every_start_with_its_own_line():
    scn = load_scenario("planar3-gyro-initials")
    assert len(scn.members) == 4
    for m in scn.members:  # each start is also where its line starts
        assert m.data["initial"]["q"] == m.data["controller"]["start_q"]
    tables = [m.data["controller"] for m in scn.members]
    fig = path_figure(scn.model, tables, [_path(s) for s in STARTS], list(scn.labels))
    dashed = [ln for ln in fig.axes[0].get_lines() if ln.get_linestyle() == "--"]
    assert len(dashed) == 4


def test_the_comparison_has_two_panels_of_four_runs():
    scn = load_scenario("planar3-tj-vs-gyro-initials")
    assert scn.data["sweep"]["panels"] == "controller.gyro_gain"
    tables = [m.data["controller"] for m in scn.members]
    trajs = [_path(s) for s in STARTS] * 2
    groups = [
        ("k = 0", tables[:4], trajs[:4], list(scn.labels[:4])),
        ("k = 100", tables[4:], trajs[4:], list(scn.labels[4:])),
    ]
    fig = comparison_figure(scn.model, groups, "Figures 3.2 and 3.8")
    assert len(fig.axes) == 2
    for ax, labels in zip(fig.axes, (scn.labels[:4], scn.labels[4:])):
        runs = [ln for ln in ax.get_lines() if ln.get_label() in labels]
        assert len(runs) == 4
    assert "alone" in fig.axes[0].get_title() and "gyroscopic" in fig.axes[1].get_title()
    assert fig.axes[0].get_xlim() == fig.axes[1].get_xlim()


def test_the_se2_figure_draws_the_tool_frames_along_the_path():
    scn = load_scenario("planar3-se2-line")
    start = (0.475, -0.0953)
    fig = path_figure(scn.model, [scn.data["controller"]], [_path(start, (0.0475, 0.3))])
    frames = [q for q in _quivers(fig.axes[0]) if q.N < 50]  # the field's grid is larger
    assert len(frames) == 2 and all(q.N >= 10 for q in frames)  # x and y axes, 12 places


def test_figure_a_2_has_one_panel_per_gain_on_its_own_scale():
    table = {"qbar_dot": [0.2, 0.2]}
    t = np.linspace(0.0, 30.0, 601)
    runs = []
    for amp in (10.0, 0.5):  # the band shrinks with k_g
        a = np.pi / 4 + np.deg2rad(amp) * np.sin(t)  # about qbar_dot's direction
        runs.append(SimpleNamespace(t=t, qd=0.2 * np.column_stack([np.cos(a), np.sin(a)])))
    fig = direction_figure(table, runs, ["kg=0.5", "kg=20"])
    assert len(fig.axes) == 2
    spans = [ax.get_ylim()[1] for ax in fig.axes]
    assert spans[1] < 0.2 * spans[0]


def test_a_sweep_of_several_keys_sets_each_and_refuses_a_foreign_panels_key(tmp_path):
    src = load_scenario("planar3-gyro-initials").path.read_text(encoding="utf-8")
    scn = load_scenario("planar3-gyro-initials", ["simulation.duration=1"])
    assert [m.data["initial"]["q"][0] for m in scn.members] == [2.2406, -0.6655, -2.203, 1.1506]
    bad = tmp_path / "bad.toml"
    bad.write_text(
        src.replace('set = ["initial.q"', 'panels = "controller.rho"\nset = ["initial.q"')
    )
    with pytest.raises(ScenarioError, match="'panels' must be one of the keys"):
        load_scenario(bad)
    short = tmp_path / "short.toml"
    short.write_text(src.replace("[[2.2406, 1.2442, -1.2847], [2.2406", "[[2.2406"))
    with pytest.raises(ScenarioError, match="each value must be a list of 2 entries"):
        load_scenario(short)
