"""An arm's run as an animation: 3-D arms with their trail, planar arms over their field.

:func:`animate_arm` shows the arm at each frame time (joint angles interpolated linearly
between the run's samples), the end-effector trail up to that time and the desired path
(static, dashed).  A planar arm (every joint axis along world z, the arm in one z-plane,
no collision shapes) is drawn in its x-y plane over the desired velocity field its
controller uses (001 §3.2, Figures 3.4-3.9: unit arrows, the direction is what the
gyroscopic force (3.13) uses), when it uses one; any other arm (PERA, WAM, a URDF arm) in
3-D as :func:`armctl.plotting.plot_arm` draws it (links between the joint axes, the
joints along their axes, the URDF's collision shapes).
"""

from pathlib import Path

import jax.numpy as jnp
import numpy as np

from ._animation import (
    FPS,
    SIZE,
    SPEED,
    animation_figure,
    at_times,
    check_animation,
    frame_times,
    time_text,
    trail_until,
    write_frames,
)
from ._arm_drawing import _joint_faces, _shape_faces, arm_extent, arm_geometry, draw_arm
from ._figures import _ee_path

#: a joint axis within this of world z (cosine), and joint points within this of one
#: z-plane (m), make an arm planar
PLANAR_TOL = 1e-9
#: arrows of the field per side of the planar view
FIELD_ARROWS = 17
#: the arm's extent (joint sizes) is taken from this many frames
EXTENT_FRAMES = 24
ARM_COLOR = "#0072BD"


def is_planar(geometries) -> bool:
    """Whether every joint axis is along world z and the arm stays in one z-plane."""
    for g in geometries:
        if g.shapes or np.any(np.abs(np.abs(g.axes[:, 2]) - 1.0) > PLANAR_TOL):
            return False
    z = np.concatenate([g.path[:, 2] for g in geometries])
    return bool(np.ptp(z) <= PLANAR_TOL * max(1.0, float(np.max(np.abs(z)))) + PLANAR_TOL)


def animate_arm(
    robot,
    t,
    q,
    path,
    *,
    ee=None,
    desired=None,
    desired_q=None,
    field=None,
    target=None,
    view: str | None = None,
    title: str = "",
    speed: float = SPEED,
    fps: int = FPS,
    size: int = SIZE,
) -> Path:
    """Write the animation of ``robot`` following joint angles ``q`` (k, n; rad) at times
    ``t`` (k,; s) to ``path`` (``.gif`` or ``.mp4``); ``path``.

    ``ee`` (k, 3): the end-effector positions (m) of the trail (default: the tool point of
    each ``q``).  ``desired`` (m, 2 or 3): the desired path, dashed; or ``desired_q``
    (m, n): the joint path whose end-effector path is the desired one.  ``field``: the
    desired velocity field the controller uses (planar view; a field of more than two
    coordinates is drawn on its slice through the target, as
    :func:`armctl.plotting.plot_field`).  ``target`` (2 or 3,): marked 'o'.  ``view``:
    ``"3d"``, ``"planar"`` or ``None`` (planar when the arm is, see :func:`is_planar`).
    ``speed``: simulated seconds per second of animation; ``fps``; ``size``: pixels a side.
    """
    path = check_animation(path, speed, fps, size)
    if view not in (None, "3d", "planar"):
        raise ValueError(f"view must be '3d', 'planar' or None, not {view!r}")
    t, q = np.asarray(t, dtype=float), np.asarray(q, dtype=float)
    times = frame_times(float(t[0]), float(t[-1]), speed, fps)
    qf = at_times(t, q, times)
    geoms = [arm_geometry(robot, qi) for qi in qf]
    if ee is None:
        ee = np.asarray(_ee_path(robot, jnp.asarray(q)))
    ee = np.asarray(ee, dtype=float)
    if desired_q is not None:
        desired = np.asarray(_ee_path(robot, jnp.asarray(desired_q, dtype=float)))
    eef = np.stack([g.tool[:3, 3] for g in geoms])
    planar = is_planar(geoms) if view is None else view == "planar"
    fig = animation_figure(size)
    stamp, fmt = time_text(fig, speed)
    draw = _planar if planar else _spatial
    update, animated = draw(fig, geoms, t, ee, times, eef, desired, field, target, title)

    def frame(i: int) -> None:
        update(i)
        stamp.set_text(fmt(times[i]))

    return write_frames(fig, path, len(times), frame, [*animated, stamp], fps)


def _limits(points: np.ndarray, margin: float):
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) + margin
    return centre - half, centre + half


def _every(geoms, n: int = EXTENT_FRAMES):
    return geoms[:: max(1, len(geoms) // n)] + [geoms[-1]]


def _spatial(fig, geoms, t, ee, times, eef, desired, field, target, title):
    """3-D axes: the arm, the trail, the desired path; the per-frame update."""
    ax = fig.add_axes((0.0, 0.04, 1.0, 0.92), projection="3d", computed_zorder=False)
    size = arm_extent(_every(geoms))
    pts = [ee, *(g.extent_points() for g in _every(geoms))]
    if desired is not None:
        d = np.asarray(desired, dtype=float)
        ax.plot(*d[:, :3].T, color="red", ls="--", lw=1.2, label="desired path", zorder=1)
        pts.append(d[:, :3])
    if target is not None:
        ax.scatter(*np.asarray(target, dtype=float)[:3], color="k", marker="o",
                   s=30, facecolors="none", label="target", zorder=2)  # fmt: skip
    (trail,) = ax.plot([], [], [], color="0.1", lw=1.0, label="end-effector trail", zorder=2)
    artists = draw_arm(ax, geoms[0], size, ARM_COLOR)
    links, joints = artists[0], artists[1]
    shapes = artists[2] if len(artists) > 2 else None
    ax.scatter(*geoms[0].base, color="k", marker="s", s=20, zorder=2)
    lo, hi = _limits(np.vstack(pts), 0.02)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("X [m]", fontsize=7)
    ax.set_ylabel("Y [m]", fontsize=7)
    ax.set_zlabel("Z [m]", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.view_init(elev=20, azim=-35)
    ax.legend(loc="upper left", fontsize=7)
    if title:
        ax.set_title(title, fontsize=8)

    def update(i: int) -> None:
        g = geoms[i]
        links.set_data_3d(*g.path.T)
        joints.set_verts(_joint_faces(g, size))
        if shapes is not None:
            shapes.set_verts([f for s, T in zip(g.shapes, g.shape_poses) for f in _shape_faces(s, T)])  # fmt: skip
        trail.set_data_3d(*trail_until(t, ee, times, i, eef).T)

    return update, [trail, *artists]


def _planar(fig, geoms, t, ee, times, eef, desired, field, target, title):
    """The x-y plane: the field's arrows, the desired path, the trail, the arm."""
    from ._fields import field_grid

    ax = fig.add_axes((0.12, 0.1, 0.84, 0.82))
    pts = [ee[:, :2], *(g.path[:, :2] for g in _every(geoms))]
    if desired is not None:
        pts.append(np.asarray(desired, dtype=float)[:, :2])
    lo, hi = _limits(np.vstack(pts), 0.05)
    if field is not None:
        X, Y, U, V = field_grid(field, (lo[0], hi[0]), (lo[1], hi[1]), FIELD_ARROWS)
        s = np.hypot(U, V)
        s = np.where(s > 0, s, 1.0)
        ax.quiver(X, Y, U / s, V / s, color="0.6", angles="xy", pivot="mid", width=0.003)
    if desired is not None:
        d = np.asarray(desired, dtype=float)
        ax.plot(d[:, 0], d[:, 1], "k--", lw=1.0, label="desired path")
    if target is not None:
        tx = np.asarray(target, dtype=float)
        ax.plot(tx[0], tx[1], "o", mfc="none", mec="k", ms=8, label="target")
    (trail,) = ax.plot([], [], color="#D95319", lw=1.4, label="end-effector trail")
    (links,) = ax.plot([], [], "-o", color=ARM_COLOR, lw=3.0, ms=5, mfc="white", zorder=4)
    base = geoms[0].base
    ax.plot(base[0], base[1], "s", color="k", ms=7, zorder=5)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x1 [m]", fontsize=8)
    ax.set_ylabel("x2 [m]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.2)
    ax.legend(loc="upper right", fontsize=7)
    if title:
        ax.set_title(title, fontsize=8)

    def update(i: int) -> None:
        links.set_data(*geoms[i].path[:, :2].T)
        trail.set_data(*trail_until(t, ee[:, :2], times, i, eef[:, :2]).T)

    return update, [trail, links]
