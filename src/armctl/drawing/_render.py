"""Pictures of a drawing: the canvas (like Figures 5.16, 5.25, 5.27-5.29) and the heuristic's
signals (like Figure 5.26).  Matplotlib, Agg backend, small PNGs."""

from pathlib import Path

import numpy as np

from ..contact import Ink

_METHOD_COLOURS = {
    "plain": "tab:blue",
    "heuristic": "tab:red",
    "force": "tab:green",
    "inverse_free": "tab:purple",
}


def _figure(**kw):
    """A figure on the Agg canvas (no pyplot: no global state, no window)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(**kw)
    FigureCanvasAgg(fig)
    return fig


def _done(fig, path: Path | None):
    """The figure, or (with ``path``) the path it was saved to."""
    fig.tight_layout()
    if path is None:
        return fig
    fig.savefig(path)
    return path


def draw_canvas(
    ax, ink: Ink, curve: np.ndarray, *, colour: str = "k", title: str = "", max_force=None
):
    """Draw the desired curve (dashed) and the ink (width by force) on ``ax``, in mm.

    The view is the canvas seen from the arm: u to the right, v up.
    """
    from matplotlib.collections import LineCollection

    c = np.vstack([curve, curve[:1]]) * 1e3
    ax.plot(c[:, 0], c[:, 1], ls="--", lw=0.8, color="0.6", zorder=1)
    fmax = max_force if max_force is not None else max(float(np.max(ink.force, initial=0.0)), 1e-9)
    for stroke_idx in _stroke_indices(ink):
        pts = ink.uv[stroke_idx] * 1e3
        if len(pts) < 2:
            ax.plot(pts[:, 0], pts[:, 1], ".", color=colour, ms=1.0, mew=0)
            continue
        segs = np.stack([pts[:-1], pts[1:]], axis=1)
        f = ink.force[stroke_idx][:-1]
        widths = 0.6 + 2.4 * np.clip(f / fmax, 0.0, 1.0)
        ax.add_collection(LineCollection(segs, linewidths=widths, colors=colour, zorder=2))
    ax.set_aspect("equal")
    pad = 15.0
    ax.set_xlim(c[:, 0].min() - pad, c[:, 0].max() + pad)
    ax.set_ylim(c[:, 1].min() - pad, c[:, 1].max() + pad)
    ax.tick_params(labelsize=6)
    if title:
        ax.set_title(title, fontsize=7)


def _stroke_indices(ink: Ink) -> list[np.ndarray]:
    idx = np.flatnonzero(ink.inked)
    if idx.size == 0:
        return []
    return np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)


def _caption(m: dict) -> str:
    def num(key: str, scale: float, fmt: str, unit: str = "") -> str:
        # a record read back from JSON holds NaN as None: both read "n/a"
        x = m.get(key)
        if x is None or not np.isfinite(x):
            return "n/a"
        return f"{x * scale:{fmt}}{unit}"

    loose = "coverage_loose" if "coverage_loose" in m else "coverage"
    return (
        f"drawn {num('coverage', 100, '.0f', ' %')} ({num(loose, 100, '.0f', ' %')} in 1 cm), "
        f"Chamfer {num('chamfer_m', 1e3, '.1f', ' mm')}\n"
        f"F {num('force_mean_n', 1, '.2f')} ± {num('force_std_n', 1, '.2f')} N "
        f"(max {num('force_max_n', 1, '.1f')})"
    )


def drawing_figure(
    ink: Ink,
    curve: np.ndarray,
    metrics: dict,
    path: Path | None = None,
    title: str = "",
    method: str = "",
):
    """One canvas with its metrics (written to ``path`` as a PNG when given)."""
    fig = _figure(figsize=(3.6, 3.6), dpi=110)
    ax = fig.add_subplot()
    draw_canvas(ax, ink, curve, colour=_METHOD_COLOURS.get(method, "k"))
    ax.set_xlabel("u (mm)", fontsize=7)
    ax.set_ylabel("v (mm)", fontsize=7)
    ax.set_title((title + "\n" if title else "") + _caption(metrics), fontsize=7)
    return _done(fig, path)


def signals_figure(run, path: Path | None = None, title: str = ""):
    """Normal force, the heuristic's signal with its limits and c (Figure 5.26), the force
    regulator's offset s, against time; for the inverse-free method the storage function
    and the set depth with the distance from the curve instead."""
    from ._heuristics import limits_at

    s = run.setup
    t = run.t
    fig = _figure(figsize=(5.5, 4.6), dpi=100)
    axes = fig.subplots(3, 1, sharex=True)
    ax = axes[0]
    ax.plot(t, run.normal_force, lw=0.7, color="k")
    ax.set_ylabel("F_n (N)", fontsize=7)
    ax.axvline(float(s.canvas.present_from), color="0.7", lw=0.6, ls=":")
    if run.method == "inverse_free":  # no heuristic: the passivity record and the arc
        ax = axes[1]
        ax.plot(t, run.storage, lw=0.7, color="tab:purple", label="storage V (J)")
        ax.set_ylabel("V (J)", fontsize=7)
        ax.legend(fontsize=6, loc="upper right")
        ax = axes[2]
        ax.plot(t, run.s * 100, lw=0.8, color="tab:green", label="set depth s (cm)")
        ax.plot(t, run.curve_distance * 1e3, lw=0.6, color="k", label="off the curve (mm)")
        ax.set_ylabel("s, distance", fontsize=7)
        ax.set_xlabel("t (s)", fontsize=7)
        ax.legend(fontsize=6, loc="upper left")
        for a in axes:
            a.tick_params(labelsize=6)
            a.grid(alpha=0.3)
        if title:
            axes[0].set_title(title, fontsize=8)
        return _done(fig, path)
    ax = axes[1]
    after = t >= float(s.heuristic.calibrate[1])
    ax.plot(t[after], run.signal[after], lw=0.7, color="tab:blue",
            label="e_SMA (5.27)" if s.heuristic.kind == "force" else "q~'q~ (5.49)")  # fmt: skip
    l1, l2 = limits_at(np.asarray(s.heuristic.limits), t + float(s.heuristic.time_offset))
    ax.plot(t[after], np.asarray(l1)[after], lw=0.6, ls="--", color="tab:red", label="l1")
    ax.plot(t[after], np.asarray(l2)[after], lw=0.6, ls="--", color="tab:orange", label="l2")
    ax.set_ylabel("counts" if s.heuristic.kind == "force" else "rad^2", fontsize=7)
    ax.legend(fontsize=6, loc="upper left")
    ax = axes[2]
    ax.plot(t, run.c, lw=0.8, color="tab:red", label="c (rad)")
    ax.plot(t, run.s * 100, lw=0.8, color="tab:green", label="s (cm)")
    ax.set_ylabel("c, s", fontsize=7)
    ax.set_xlabel("t (s)", fontsize=7)
    ax.legend(fontsize=6, loc="upper left")
    for a in axes:
        a.tick_params(labelsize=6)
        a.grid(alpha=0.3)
    if title:
        axes[0].set_title(title, fontsize=8)
    return _done(fig, path)


def grid_figure(
    cells: dict, curve_of: dict, path: Path | None, rows: list, cols: list, title: str = ""
):
    """A grid of canvases: ``cells[(row, col)] = (ink, metrics, method)``; rows and cols are
    labels (e.g. canvas offsets and methods); ``curve_of[row]`` the desired curve."""
    fig = _figure(figsize=(2.2 * len(cols), 2.35 * len(rows)), dpi=80)
    axes = fig.subplots(len(rows), len(cols), squeeze=False)
    for i, r in enumerate(rows):
        for j, c in enumerate(cols):
            ax = axes[i][j]
            if (r, c) not in cells:
                ax.axis("off")
                continue
            ink, m, method = cells[(r, c)]
            draw_canvas(
                ax, ink, curve_of[r], colour=_METHOD_COLOURS.get(method, "k"), max_force=3.0
            )
            ax.set_title(f"{c}, {r}\n" + _caption(m), fontsize=6)
    if title:
        fig.suptitle(title, fontsize=8)
    return _done(fig, path)
