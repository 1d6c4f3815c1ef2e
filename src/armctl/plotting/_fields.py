"""Desired velocity fields as quiver plots, with end-effector paths over them (001 Figs 3.4-3.9).

Drawn on :class:`matplotlib.figure.Figure` with the Agg canvas (no pyplot).  A field
of more than two dimensions (the 3-D line (3.16), the SE(2) pose field of (4.5)) is
shown on the slice through ``slice_at`` (default: the field's target, i.e. the end
of its encoded curve) in its first two coordinates.
"""

from collections.abc import Sequence
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

COLORS = ("#0072BD", "#D95319", "#EDB120", "#7E2F8E", "#77AC30", "#4DBEEE", "#A2142F")


def field_grid(field, xlim, ylim, n: int = 21, slice_at=None):
    """Grid points in the first two coordinates and the field's (u, v) there: ``n``
    points along the longer side of [xlim] x [ylim], the same spacing along the shorter
    one (a square grid, so arrows on an equal-aspect plot do not crowd in one direction)."""
    span = max(xlim[1] - xlim[0], ylim[1] - ylim[0])
    step = span / max(n - 1, 1)
    nx = max(2, int(round((xlim[1] - xlim[0]) / step)) + 1)
    ny = max(2, int(round((ylim[1] - ylim[0]) / step)) + 1)
    xs, ys = np.linspace(*xlim, nx), np.linspace(*ylim, ny)
    X, Y = np.meshgrid(xs, ys)
    pts = np.stack([X.ravel(), Y.ravel()], axis=-1)
    m = field.dim
    if m > 2:
        rest = np.asarray(field.curve(2)[-1] if slice_at is None else slice_at, dtype=float)
        rest = np.broadcast_to(rest[2:] if rest.shape[-1] == m else rest, (pts.shape[0], m - 2))
        full = np.concatenate([pts, rest], axis=-1)
    else:
        full = pts
    V = np.asarray(jax.vmap(field)(jnp.asarray(full)))[:, :2]
    return X, Y, V[:, 0].reshape(X.shape), V[:, 1].reshape(X.shape)


def plot_field(
    field,
    xlim,
    ylim,
    *,
    n: int = 21,
    ax=None,
    normalise: bool = True,
    slice_at=None,
    show_curve: bool = True,
    title: str = "",
):
    """Quiver plot of ``field`` on [xlim] x [ylim]; returns the axes.

    ``normalise`` draws unit arrows (the direction is what the gyroscopic force uses;
    the circular field's magnitude varies a lot).  ``show_curve`` draws the path the
    field encodes (``field.curve()``) dashed.
    """
    if ax is None:
        fig = Figure(figsize=(5.5, 5.0), dpi=130, layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
    X, Y, U, V = field_grid(field, xlim, ylim, n, slice_at)
    if normalise:
        s = np.hypot(U, V)
        s = np.where(s > 0, s, 1.0)
        U, V = U / s, V / s
    # arrows 0.6 of the grid spacing long, in data units: readable at any grid size
    spacing = float(X[0, 1] - X[0, 0]) if X.shape[1] > 1 else 1.0
    ax.quiver(
        X, Y, U, V, color="0.6", angles="xy", scale_units="xy", scale=1.0 / (0.6 * spacing),
        pivot="mid", width=0.004, headwidth=3.5, headlength=4, headaxislength=3.5,
    )  # fmt: skip
    if show_curve:
        c = np.asarray(field.curve(300))
        ax.plot(c[:, 0], c[:, 1], "k--", lw=1.0, label="desired path (the field's curve)")
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.set_xlabel("x1 (m)")
    ax.set_ylabel("x2 (m)")
    if title:
        ax.set_title(title)
    return ax


#: the plotted region is at most this many times longer than it is high (or high than long)
MAX_ASPECT = 1.6


def fit_limits(points: np.ndarray, margin: float, max_aspect: float = MAX_ASPECT):
    """Axis limits around ``points`` (k, 2) with ``margin`` (m) on every side, the shorter
    side widened about its centre so the region is at most ``max_aspect`` to 1."""
    lo, hi = points.min(0) - margin, points.max(0) + margin
    span = hi - lo
    need = span.max() / max_aspect
    centre = 0.5 * (lo + hi)
    half = 0.5 * np.maximum(span, need)
    return (centre[0] - half[0], centre[0] + half[0]), (centre[1] - half[1], centre[1] + half[1])


def draw_frames(
    ax, path: np.ndarray, rotations: np.ndarray, count: int = 12, size=None, label=None
):
    """Small frames along a planar path: the tool's x axis (red) and y axis (green) at
    ``count`` points evenly spaced in arc length (001 Figure 4.2's orientation).

    ``path`` (k, >=2) positions, ``rotations`` (k, 3, 3) the end effector's rotation; the
    axes drawn are the first two rows of its first two columns.  ``size``: arrow length, m
    (default 4 % of the path's extent).  Returns the number of frames drawn.
    """
    p = np.asarray(path)[:, :2]
    R = np.asarray(rotations)
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        idx = np.array([0])
    else:
        idx = np.unique(np.searchsorted(s, np.linspace(0.0, s[-1], count)).clip(0, len(p) - 1))
    if size is None:
        size = 0.04 * max(float(np.ptp(p[:, 0])), float(np.ptp(p[:, 1])), 1e-3)
    kw = dict(angles="xy", scale_units="xy", scale=1.0, width=0.004, zorder=4)
    ex, ey = R[idx, :2, 0] * size, R[idx, :2, 1] * size
    ax.quiver(p[idx, 0], p[idx, 1], ex[:, 0], ex[:, 1], color="#C00000", label=label, **kw)
    ax.quiver(p[idx, 0], p[idx, 1], ey[:, 0], ey[:, 1], color="#008000", **kw)
    return len(idx)


def plot_paths_over_field(
    field,
    paths: Sequence[np.ndarray],
    *,
    labels: Sequence[str] = (),
    target=None,
    margin: float = 0.05,
    n: int = 21,
    title: str = "",
    xlim=None,
    ylim=None,
    ax=None,
    rotations: Sequence[np.ndarray] | None = None,
    curves: Sequence[np.ndarray | None] | None = None,
) -> Figure:
    """End-effector paths (each (k, >=2)) over the quiver plot of ``field``.

    Starts are marked 'x' and the target 'o', as in the thesis's figures.  ``field``
    ``None`` draws the paths alone (a law that uses no field).  The axes fit the paths
    (and the field's curve); ``ax`` draws into given axes.  ``rotations`` (one (k, 3, 3)
    array per path) adds the tool's frame along each path (:func:`draw_frames`).
    ``curves`` (one (k, >=2) array or None per path): each path's own desired path, dashed
    in its colour (runs whose fields differ, e.g. lines from different starts; then pass
    ``field=None``).
    """
    paths = [np.asarray(p)[:, :2] for p in paths]
    own = [None if c is None else np.asarray(c)[:, :2] for c in (curves or [])]
    pts = [*paths, *(c for c in own if c is not None)]
    pts += [] if field is None else [np.asarray(field.curve(100))[:, :2]]
    if target is not None:
        pts.append(np.asarray(target, dtype=float)[None, :2])
    fx, fy = fit_limits(np.concatenate(pts), margin)
    xlim = fx if xlim is None else xlim
    ylim = fy if ylim is None else ylim
    alone = ax is None
    if alone:  # the figure's shape follows the data's, the legend beside the axes
        w, h = xlim[1] - xlim[0], ylim[1] - ylim[0]
        width = 5.5 if w >= h else max(3.5, 5.5 * w / h)
        height = 5.5 * h / w if w >= h else 5.5
        fig = Figure(figsize=(max(width, 5.0) + 0.8, height + 1.9), dpi=130, layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
    fig = ax.figure
    if field is not None:
        plot_field(field, xlim, ylim, n=n, ax=ax)
    else:
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_aspect("equal")
        ax.set_xlabel("x1 (m)")
        ax.set_ylabel("x2 (m)")
        ax.grid(alpha=0.3)
    for i, p in enumerate(paths):
        color = COLORS[i % len(COLORS)]
        label = labels[i] if i < len(labels) else None
        ax.plot(p[:, 0], p[:, 1], color=color, lw=1.6, label=label)
        ax.plot(p[0, 0], p[0, 1], "x", color=color, ms=8)
        c = own[i] if i < len(own) else None
        if c is not None:
            first = all(o is None for o in own[:i])
            ax.plot(c[:, 0], c[:, 1], "--", color=color, lw=1.0,
                    label="desired path (each run's line)" if first else None)  # fmt: skip
        if rotations is not None:
            draw_frames(ax, p, rotations[i], label="tool x, y axes" if i == 0 else None)
    if target is not None:
        t = np.asarray(target)
        ax.plot(t[0], t[1], "o", mfc="none", mec="k", ms=9, label="target")
    if title:
        import textwrap

        if alone:  # above the axes and the legend: the figure's width
            fig.suptitle(textwrap.fill(title, int(13 * fig.get_figwidth())), fontsize=9)
        else:
            chars = int(13 * fig.get_figwidth() / len(fig.axes))
            ax.set_title(textwrap.fill(title, max(chars, 30)), fontsize=9)
    if alone:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), ncols=2, fontsize=7)
    else:
        ax.legend(loc="best", fontsize=7)
    return fig


def save_paths_over_field(path: Path, field, paths, **kwargs) -> Path:
    """:func:`plot_paths_over_field` written to a PNG file."""
    fig = plot_paths_over_field(field, paths, **kwargs)
    fig.savefig(path)
    return Path(path)
