"""PNG figures of a run, in the style of the thesis's result figures (000 Figures 5.3-5.5).

Figures are drawn on :class:`matplotlib.figure.Figure` objects with the Agg
canvas, never through ``pyplot``: no global backend state, no window, safe in
tests and on machines without a display.
"""

from pathlib import Path

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..sim import Trajectory
from ._arm_drawing import arm_extent, arm_geometry, draw_arm, label_times
from ._signals import signal_panels

#: The colour of joint i (matplotlib's default cycle, as the thesis's MATLAB plots use
#: one colour per joint with its reference dashed in the same colour).
COLORS = ("#0072BD", "#D95319", "#EDB120", "#7E2F8E", "#77AC30", "#4DBEEE", "#A2142F")
DPI = 130


def _color(i: int) -> str:
    return COLORS[i % len(COLORS)]


def _new(width: float = 7.5, height: float = 4.2) -> Figure:
    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def set_title(ax, title: str, fontsize: float = 10) -> None:
    """``title`` on ``ax``, wrapped to the axes' width (a long scenario name and law would
    be clipped at the figure's edge)."""
    import textwrap

    if not title:
        return
    width = ax.figure.get_figwidth() * ax.get_position().width
    chars = max(30, int(width * 120 / fontsize))
    ax.set_title(textwrap.fill(title, chars), fontsize=fontsize)


def _save(fig: Figure, path: Path | None):
    """``fig`` itself, or (with ``path``) the path it was saved to."""
    if path is None:
        return fig
    fig.savefig(path)
    return path


def _axes(ax, panels: int, width: float, height: float):
    """The axes to draw on: the given ``ax`` (one Axes, or a sequence of ``panels``), or
    new ones on a new figure; and their figure."""
    if ax is None:
        fig = _new(width, height)
        axes = fig.subplots(panels, 1) if panels > 1 else fig.add_subplot()
        return fig, axes
    if panels > 1 and (not hasattr(ax, "__len__") or len(ax) != panels):
        raise ValueError(f"ax: expected a sequence of {panels} Axes")
    first = ax[0] if panels > 1 else ax
    return first.figure, ax


def _joint_labels(n: int, names: tuple[str, ...] = (), symbol: str = "q") -> list[str]:
    """``$q_1$ (shoulder pitch)``, or ``$q_1$`` without joint names."""
    if len(names) == n:
        return [f"${symbol}_{{{i + 1}}}$ ({nm.replace('_', ' ')})" for i, nm in enumerate(names)]
    return [f"${symbol}_{{{i + 1}}}$" for i in range(n)]


def _window(t: np.ndarray, t_max: float | None, t_min: float | None = None) -> np.ndarray:
    m = np.ones_like(t, dtype=bool) if t_max is None else t <= t_max + 1e-12
    return m if t_min is None else m & (t >= t_min - 1e-12)


def plot_positions(
    traj: Trajectory,
    path: Path | None = None,
    t_max: float | None = None,
    title: str = "",
    joint_names: tuple[str, ...] = (),
    ax=None,
    t_min: float | None = None,
):
    """Joint positions (solid) and their references (dashed, same colour) against time,
    over ``[t_min, t_max]`` (default the whole run).

    000 Figure 5.3 (the whole run) and, with ``t_max=1``, Figure 5.4 (the first second).
    """
    t, q, qr = (np.asarray(a) for a in (traj.t, traj.q, traj.q_ref))
    m = _window(t, t_max, t_min)
    fig, ax = _axes(ax, 1, 7.5, 4.2)
    for i, label in enumerate(_joint_labels(q.shape[1], joint_names)):
        ax.plot(t[m], q[m, i], color=_color(i), lw=1.6, label=label)
        ax.plot(t[m], qr[m, i], color=_color(i), lw=1.2, ls="--")
    ax.plot([], [], color="0.3", ls="--", lw=1.2, label="desired $q_d$")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("joint position [rad]")
    ax.set_xlim(t[m][0], t[m][-1])
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8, ncols=2 if q.shape[1] > 3 else 1)
    set_title(ax, title)
    return _save(fig, path)


def plot_errors(
    traj: Trajectory,
    path: Path | None = None,
    zoom_from: float = 1.0,
    title: str = "",
    joint_names=(),
    ax=None,
):
    """Position errors q - q_d: the whole run (top) and from ``zoom_from`` s on (bottom).

    The bottom panel has its own scale, so the steady-state tracking error is
    visible beside the large initial one (000 Figures 5.8, 5.12, 5.39).
    """
    t, e = np.asarray(traj.t), np.asarray(traj.error)
    fig, (top, bottom) = _axes(ax, 2, 7.5, 5.6)
    labels = _joint_labels(e.shape[1], joint_names)
    late = t >= zoom_from
    for i, label in enumerate(labels):
        top.plot(t, e[:, i], color=_color(i), lw=1.4, label=label)
        if late.any():
            bottom.plot(t[late], e[late, i], color=_color(i), lw=1.2)
    top.set_ylabel(r"$\tilde q = q - q_d$ [rad]")
    top.set_xlim(t[0], t[-1])
    top.legend(loc="best", fontsize=8, ncols=2 if e.shape[1] > 3 else 1)
    set_title(top, title)
    bottom.set_ylabel(r"$\tilde q$ [rad], $t \geq$" + f" {zoom_from:g} s")
    if late.any():
        bottom.set_xlim(t[late][0], t[-1])
    bottom.set_xlabel("time [s]")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.axhline(0.0, color="0.5", lw=0.6)
    return _save(fig, path)


def plot_inputs(
    traj: Trajectory,
    path: Path | None = None,
    torque_limits=None,
    title: str = "",
    joint_names=(),
    first: float = 1.0,
    first_from: float | None = None,
):
    """Commanded joint torques, one row per joint, torque limits dotted (000 Figures 5.9,
    5.40).

    Left: the whole run on a robust scale (a start-up spike beyond it is marked with its
    value, :func:`~armctl.plotting._signals.robust_limits`); right: ``first`` seconds from
    ``first_from`` (default the start of the run; an experiment's trajectory phase), where a
    start-up transient too short to see on the whole run lives.
    """
    t, u = np.asarray(traj.t), np.asarray(traj.u)
    n = u.shape[1]
    fig = _new(10.0, 1.2 + 1.55 * n)
    start = float(t[0]) if first_from is None else float(first_from)
    signal_panels(
        fig, t, u, _joint_labels(n, joint_names, "u"), [_color(i) for i in range(n)],
        unit="N m", ylabel="input torque $u$", limits=torque_limits, zoom_from=start,
        zoom=first, title=title,
    )  # fmt: skip
    return _save(fig, path)


def arm_points(robot, q) -> np.ndarray:
    """The arm as a polyline: the base, every joint frame's origin, the end effector (k, 3)."""
    arm = arm_geometry(robot, q)
    frames, tool = arm.frames, arm.tool
    base = np.asarray(robot.base_of)
    pts = np.vstack([base[:3, 3], frames[:, :3, 3], tool[:3, 3]])
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9
    return pts[keep]


@eqx.filter_jit
def _ee_path_compiled(robot, qs):
    from ..robots import end_effector_position

    return jax.vmap(lambda q: end_effector_position(robot, q))(qs)


def _ee_path(robot, qs) -> np.ndarray:
    """End-effector positions along qs (k, n) -> (k, 3): the recursive pass in NumPy, or
    (a robot without one) one compiled vmapped call."""
    from ..robots import numeric

    arrays = numeric.kinematic_arrays(robot)
    if arrays is None:
        return np.asarray(_ee_path_compiled(robot, jnp.asarray(qs, dtype=float)))
    return numeric.tool_frame(arrays, np.asarray(qs, dtype=float))[..., :3, 3]


def plot_arm(
    traj: Trajectory,
    robot,
    path: Path | None = None,
    instants=None,
    title: str = "",
):
    """3-D view: the arm at a few instants, the end-effector trail, the desired path.

    The arm: links between the joint axes, each joint along its axis, and a URDF robot's
    collision boxes, cylinders and spheres (meshes are not drawn).

    000 Figure 5.5 (and 5.2 for the desired path, the red line).  The desired
    path is the end effector of the reference ``q_d(t)``; the trail is the
    simulated one.  ``instants`` default to 0 s, 0.1 s (the start-up transient)
    and T/3, 2T/3, T.
    """
    t, q, ee = np.asarray(traj.t), np.asarray(traj.q), np.asarray(traj.ee)
    qr = np.asarray(traj.q_ref)
    if instants is None:
        T = float(t[-1])
        instants = [0.0, min(0.1, T), T / 3, 2 * T / 3, T]
    idx = sorted({int(np.argmin(np.abs(t - s))) for s in instants})
    fig = _new(6.4, 6.0)
    ax = fig.add_subplot(projection="3d", computed_zorder=False)  # draw in the order added
    ax.plot(*ee.T, color="0.1", lw=1.0, label="end-effector trail")
    if np.all(np.isfinite(qr)):
        ref_ee = _ee_path(robot, qr)
        ax.plot(*ref_ee.T, color="red", ls="--", lw=1.6, label="desired path")
    shades = np.linspace(0.3, 1.0, len(idx))
    arms = [arm_geometry(robot, q[i]) for i in idx]
    size = arm_extent(arms)
    for k, (a, arm) in enumerate(zip(shades, arms)):
        last = k == len(idx) - 1
        label = "arm at the marked times" if last else None
        draw_arm(ax, arm, size, _color(0), alpha=float(a), label=label, base_shapes=last)
    label_times(ax, [arm.tool[:3, 3] for arm in arms], [float(t[i]) for i in idx], size)
    ax.scatter(*arms[0].base, color="k", marker="s", s=25)
    allpts = np.vstack([ee, *(arm.extent_points() for arm in arms)])
    centre = 0.5 * (allpts.max(axis=0) + allpts.min(axis=0))
    half = 0.5 * float(np.max(allpts.max(axis=0) - allpts.min(axis=0))) + 0.02
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("X [m]")
    ax.set_ylabel("Y [m]")
    ax.set_zlabel("Z [m]")
    ax.view_init(elev=20, azim=-35)
    ax.legend(loc="upper left", fontsize=8)
    set_title(ax, title)
    return _save(fig, path)


def plot_counts(
    t, counts, motor_names, path: Path | None = None, title: str = "", limits=None,
    first_from: float | None = None, first: float = 1.0,
):  # fmt: skip
    """Board commands per motor in counts, one row per motor (000 Figures 5.9, 5.13), the
    board limits (default +-16000) dotted where near the signal; the gripper's constant
    hold is left out.  Right: ``first`` seconds from ``first_from`` (default the start)."""
    t, c = np.asarray(t), np.asarray(counts, dtype=float)
    keep = [i for i, name in enumerate(motor_names) if np.any(c[:, i] != c[0, i]) or name != "G"]
    fig = _new(10.0, 1.2 + 1.45 * len(keep))
    bound = 16000.0 if limits is None else float(np.max(np.abs(np.asarray(limits, dtype=float))))
    start = float(t[0]) if first_from is None else float(first_from)
    signal_panels(
        fig, t, c, list(motor_names), [_color(i) for i in range(c.shape[1])], unit="counts",
        ylabel="board command", limits=np.full(c.shape[1], bound), zoom_from=start,
        zoom=first, title=title, keep=keep,
    )  # fmt: skip
    return _save(fig, path)


def run_figures(
    traj: Trajectory, robot, title: str = "", phase_start: float = 0.0
) -> dict[str, Figure]:
    """The figures of a joint-space run, by file name: positions (whole run and first
    second), errors, inputs and the 3-D arm (000 Figures 5.3-5.5, 5.8, 5.9).

    ``phase_start`` (s): where the trajectory starts (an experiment's circle after its
    set-point phase, 000 section 5.3.2); the "first second" zooms are of the second after it.
    """
    names = tuple(robot.joint_names)
    T = float(np.asarray(traj.t)[-1])
    t0 = min(float(phase_start), T)
    first = f"first second from {t0:g} s" if t0 > 0 else "first second"
    return {
        "positions.png": plot_positions(traj, title=title, joint_names=names),
        "positions_first_second.png": plot_positions(
            traj,
            t_min=t0,
            t_max=min(t0 + 1.0, T),
            title=f"{title} ({first})" if title else first,
            joint_names=names,
        ),
        "errors.png": plot_errors(
            traj, zoom_from=min(t0 + 1.0, 0.5 * (t0 + T)), title=title, joint_names=names
        ),
        "inputs.png": plot_inputs(
            traj,
            torque_limits=robot.torque_limits,
            title=title,
            joint_names=names,
            first_from=t0,
        ),  # fmt: skip
        "arm3d.png": plot_arm(traj, robot, title=title),
    }


def save_figures(figures: dict[str, Figure], folder: Path) -> list[Path]:
    """Each figure into ``folder`` under its name; their paths."""
    folder = Path(folder)
    return [_save(fig, folder / name) for name, fig in figures.items()]


def write_figures(traj: Trajectory, robot, folder: Path, title: str = "") -> list[Path]:
    """All figures of a run into ``folder``; their paths."""
    return save_figures(run_figures(traj, robot, title), folder)


def plot_overlay(trajectories, labels, title: str):
    """Joint positions of several runs in one figure (one panel per joint): a sweep's runs."""
    n = int(np.asarray(trajectories[0].q).shape[-1])
    fig = Figure(figsize=(7.5, 1.6 + 1.5 * n), dpi=130, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    for tr, lab in zip(trajectories, labels):
        t, q = np.asarray(tr.t), np.asarray(tr.q)
        for i, ax in enumerate(axes):
            ax.plot(t, q[:, i], lw=1.1, label=lab if i == 0 else None)
    for i, ax in enumerate(axes):
        ax.set_ylabel(f"$q_{{{i + 1}}}$ [rad]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncols=min(len(labels), 3))
    axes[0].set_title(f"{title}: joint positions of every run", fontsize=10)
    axes[-1].set_xlabel("time [s]")
    return fig
