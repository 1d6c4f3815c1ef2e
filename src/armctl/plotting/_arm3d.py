"""3-D pose runs: the end-effector path with the arm drawn at a few instants, and the
orientation error over time (thesis 001 Figures 3.11-3.12, 4.3-4.6).

:func:`pose_figure` draws one or several runs of the same robot (a sweep): on the left the
paths in 3-D with the straight line from the start to the target, the arm of the first run at
a few instants with its tool axis (links between the joint axes, the joints along their axes,
a URDF robot's collision boxes, cylinders and spheres; meshes are not drawn); on the right the
orientation error (the angle of ``Rbar^T R`` for a full target rotation, the tilt of the body
axis for a single axis) and the distance from the straight line, over time.  Agg canvas, no
pyplot.
"""

from pathlib import Path

import numpy as np

from ._arm_drawing import arm_extent, arm_geometry, draw_arm, label_times
from ._figures import _color, _new, _save, set_title

#: the arm is drawn at these fractions of the run (0 = the start)
ARM_FRACTIONS = (0.0, 0.08, 0.2, 1.0)
#: length of the drawn tool axis, m
AXIS_LENGTH = 0.12


def _orientation_error(R, target_rotation, target_axis, axis: int):
    from ..analysis import axis_tilt_deg, rotation_angle_deg

    if target_rotation is not None:
        return np.asarray(rotation_angle_deg(R, np.asarray(target_rotation))), "angle of Rbar^T R"
    if target_axis is not None:
        return np.asarray(axis_tilt_deg(R, np.asarray(target_axis), axis)), "tilt of the axis"
    return None, ""


def pose_figure(
    robot,
    trajectories,
    target,
    labels=(),
    target_rotation=None,
    target_axis=None,
    axis: int = 2,
    path: Path | None = None,
    title: str = "",
    fractions=ARM_FRACTIONS,
):
    """The figure (or its file, when ``path`` is given) of 3-D runs toward ``target`` (m).

    ``target_rotation`` (3x3) or ``target_axis`` (3,) with ``axis`` (0 x, 1 y, 2 z) choose the
    orientation error plotted; with neither, only the path panels are drawn.
    """
    from ..analysis import Segment, contour_error

    trajs = list(trajectories)
    labels = list(labels) or [f"run {i + 1}" for i in range(len(trajs))]
    target = np.asarray(target, dtype=float)
    fig = _new(11.0, 4.8)
    grid = fig.add_gridspec(2, 2, width_ratios=(1.25, 1.0))
    ax = fig.add_subplot(grid[:, 0], projection="3d", computed_zorder=False)
    first = trajs[0]
    ee0 = np.asarray(first.ee)
    start = ee0[0]
    ax.plot(*np.stack([start, target]).T, color="red", ls="--", lw=1.4, label="straight line")
    for i, (tr, lab) in enumerate(zip(trajs, labels)):
        ax.plot(*np.asarray(tr.ee).T, color=_color(i), lw=1.3, label=lab)
    t, q, R = np.asarray(first.t), np.asarray(first.q), np.asarray(first.ee_rotation)
    idx = sorted({int(round(f * (len(t) - 1))) for f in fractions})
    pts_all = [ee0, target[None]]
    arms = [arm_geometry(robot, q[i]) for i in idx]
    size = arm_extent(arms)
    for k, (i, arm) in enumerate(zip(idx, arms)):
        pts_all.append(arm.extent_points())
        shade = 0.35 + 0.65 * k / max(len(idx) - 1, 1)
        draw_arm(ax, arm, size, "0.35", alpha=shade, base_shapes=k == len(idx) - 1)
        tip = arm.tool[:3, 3]
        a = R[i][:, axis] * AXIS_LENGTH
        ax.plot(*np.stack([tip, tip + a]).T, color="green", lw=2.0, zorder=6)
    label_times(ax, [arm.tool[:3, 3] for arm in arms], [float(t[i]) for i in idx], size)
    ax.scatter(*start, color="k", marker="x", s=30, label="start")
    ax.scatter(*target, color="k", marker="o", s=30, facecolors="none", label="target")
    allpts = np.vstack(pts_all)
    centre = 0.5 * (allpts.max(axis=0) + allpts.min(axis=0))
    half = 0.5 * float(np.max(allpts.max(axis=0) - allpts.min(axis=0))) + 0.02
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.set_zlabel("Z [m]")
    ax.view_init(elev=22, azim=-50)
    ax.legend(loc="upper left", fontsize=7)
    if title:
        set_title(ax, title, 9)
    top, bottom = fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[1, 1])
    for i, (tr, lab) in enumerate(zip(trajs, labels)):
        tt = np.asarray(tr.t)
        err, what = _orientation_error(
            np.asarray(tr.ee_rotation), target_rotation, target_axis, axis
        )
        if err is not None:
            top.plot(tt, err, color=_color(i), lw=1.2, label=lab)
        line = Segment(np.asarray(tr.ee)[0], target)
        dev = 100 * np.asarray(contour_error(np.asarray(tr.ee), line))
        bottom.plot(tt, dev, color=_color(i), lw=1.2, label=lab)
    if target_rotation is None and target_axis is None:
        for i, tr in enumerate(trajs):
            d = np.linalg.norm(np.asarray(tr.ee) - target, axis=-1)
            top.plot(np.asarray(tr.t), d, color=_color(i), lw=1.2)
        top.set_ylabel("distance to target [m]")
    else:
        top.set_ylabel(f"{what} [deg]")
    top.grid(alpha=0.3)
    bottom.set_ylabel("distance from the line [cm]")
    bottom.set_xlabel("time [s]")
    bottom.grid(alpha=0.3)
    if len(trajs) > 1:
        bottom.legend(fontsize=7, ncols=2)
    if path is None:
        return fig
    return _save(fig, Path(path))
