"""The time-signal figures: one panel per joint, a robust scale that marks an off-scale
spike with its value, zooms on the trajectory phase, and arm time labels that never overlap."""

from types import SimpleNamespace

import numpy as np
from matplotlib.text import Annotation

from armctl.plotting import plot_counts, plot_inputs
from armctl.plotting._arm_drawing import label_times
from armctl.plotting._signals import robust_limits


def _run(n=3, T=20.0, spike=None):
    t = np.arange(0.0, T + 1e-9, 0.005)
    u = np.stack([1.5 + 0.1 * np.sin(0.4 * t + i) for i in range(n)], axis=1)
    u[:, -1] += 0.2 * np.sign(np.sin(2 * np.pi * 100 * t + 0.3))  # a 100 Hz band on the last
    if spike is not None:
        u[0, -1] = spike
    return SimpleNamespace(t=t, u=u)


def _annotations(fig):
    return [c for ax in fig.axes for c in ax.get_children() if isinstance(c, Annotation)]


def test_inputs_have_one_row_per_joint_and_a_zoom_beside_it():
    fig = plot_inputs(_run(), torque_limits=[18.8, 3.3, 7.7], first_from=5.0)
    assert len(fig.axes) == 2 * 3
    whole, zoom = fig.axes[0], fig.axes[1]
    assert whole.get_xlim() == (0.0, 20.0)
    assert zoom.get_xlim() == (5.0, 6.0)  # the first second of the trajectory phase


def test_a_spike_is_off_the_robust_scale_and_named_by_its_value():
    fig = plot_inputs(_run(spike=205.0))
    elbow = fig.axes[4]  # row 3, whole run
    lo, hi = elbow.get_ylim()
    assert hi < 10.0  # the steady torque is readable ...
    texts = [a.get_text() for a in _annotations(fig)]
    assert len(texts) == 1 and "205 N m at t = 0 s" in texts[0]  # ... the spike is named


def test_without_a_spike_the_scale_is_the_full_range():
    (lo, hi), spiky = robust_limits(np.sin(np.linspace(0, 10, 1000)))
    assert not spiky and lo < -1.0 < 1.0 < hi
    assert not _annotations(plot_inputs(_run()))


def test_counts_have_one_row_per_motor_without_the_gripper_hold():
    r = _run(n=4)
    counts = np.round(r.u * 1000)
    counts[:, 3] = 1200.0  # the gripper's constant hold
    fig = plot_counts(r.t, counts, ["S1", "S2", "E1", "G"], first_from=5.0)
    assert len(fig.axes) == 2 * 3
    labels = [ax.get_ylabel() for ax in fig.axes[::2]]
    assert [lab.split("\n")[0] for lab in labels] == ["S1", "S2", "E1"]


class _Axes3D:
    def __init__(self):
        self.texts = []

    def text(self, x, y, z, s, **kw):
        self.texts.append(s)


def test_arm_time_labels_at_one_place_are_merged():
    ax = _Axes3D()
    tips = [np.zeros(3), np.array([0.001, 0, 0]), np.array([0.3, 0, 0]), np.array([0.3, 0, 0])]
    texts = label_times(ax, tips, [0.0, 0.1, 5.0, 10.0], size=0.5)
    assert texts == ["0, 0.1 s", "5, 10 s"] and len(ax.texts) == 2
