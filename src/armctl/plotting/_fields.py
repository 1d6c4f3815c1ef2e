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
    """Grid points (n*n, 2) in the first two coordinates and the field's (u, v) there."""
    xs, ys = np.linspace(*xlim, n), np.linspace(*ylim, n)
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
    ax.quiver(X, Y, U, V, color="0.55", angles="xy", pivot="mid", width=0.003)
    if show_curve:
        c = np.asarray(field.curve(300))
        ax.plot(c[:, 0], c[:, 1], "k--", lw=1.0, label="desired path")
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.set_xlabel("x1 (m)")
    ax.set_ylabel("x2 (m)")
    if title:
        ax.set_title(title)
    return ax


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
) -> Figure:
    """End-effector paths (each (k, >=2)) over the quiver plot of ``field``.

    Starts are marked 'x' and the target 'o', as in the thesis's figures.
    """
    paths = [np.asarray(p)[:, :2] for p in paths]
    allp = np.concatenate([*paths, np.asarray(field.curve(100))[:, :2]])
    lo, hi = allp.min(0) - margin, allp.max(0) + margin
    xlim = (lo[0], hi[0]) if xlim is None else xlim
    ylim = (lo[1], hi[1]) if ylim is None else ylim
    fig = Figure(figsize=(6.0, 5.5), dpi=130, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    plot_field(field, xlim, ylim, n=n, ax=ax, title=title)
    for i, p in enumerate(paths):
        color = COLORS[i % len(COLORS)]
        label = labels[i] if i < len(labels) else None
        ax.plot(p[:, 0], p[:, 1], color=color, lw=1.6, label=label)
        ax.plot(p[0, 0], p[0, 1], "x", color=color, ms=8)
    if target is not None:
        t = np.asarray(target)
        ax.plot(t[0], t[1], "o", mfc="none", mec="k", ms=9)
    ax.legend(loc="best", fontsize=8)
    return fig


def save_paths_over_field(path: Path, field, paths, **kwargs) -> Path:
    """:func:`plot_paths_over_field` written to a PNG file."""
    fig = plot_paths_over_field(field, paths, **kwargs)
    fig.savefig(path)
    return Path(path)
