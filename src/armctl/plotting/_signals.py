"""Per-joint signal panels (torques, board counts): one row per joint, the whole run on the
left with a robust scale, a one-second zoom on the right (000 Figures 5.9, 5.13, 5.40).

A joint's 100-200 Hz ripple drawn over the others in one panel hides them; one panel per
joint keeps each readable.  A start-up spike (the unsaturated law's 205 N m at t = 0)
would flatten the steady signal, so the whole-run scale comes from percentiles: values far
outside it are off the scale, and the largest of them is marked at the edge with its value.
"""

import textwrap

import numpy as np

#: percentiles (of each joint's signal) the whole-run scale is read from
ROBUST_PERCENTILES = (0.5, 99.5)
#: the robust scale is used only where the full range is this many times the robust one
SPIKE_RATIO = 3.0


def robust_limits(y: np.ndarray) -> tuple[tuple[float, float], bool]:
    """Axis limits for a signal ``y`` (k,) and whether values lie beyond them.

    The full range with a 5 % margin, unless it is more than :data:`SPIKE_RATIO` times the
    range between the :data:`ROBUST_PERCENTILES` percentiles: then that range with a 15 %
    margin (the spike lies off the scale).
    """
    y = np.asarray(y, dtype=float)
    y = y[np.isfinite(y)]
    if y.size == 0:
        return (-1.0, 1.0), False
    lo, hi = float(y.min()), float(y.max())
    plo, phi = (float(v) for v in np.percentile(y, ROBUST_PERCENTILES))
    full, core = hi - lo, phi - plo
    scale = max(abs(lo), abs(hi), 1e-9)
    if core > 1e-6 * scale and full > SPIKE_RATIO * core:
        pad = 0.15 * core
        return (plo - pad, phi + pad), True
    pad = 0.05 * full if full > 0 else max(0.05 * scale, 1e-3)
    return (lo - pad, hi + pad), False


def mark_off_scale(ax, t: np.ndarray, y: np.ndarray, ylim, unit: str) -> str | None:
    """Mark the largest value of ``y`` beyond ``ylim`` with an arrow at the axis edge and
    its value; the annotation's text (None when nothing is off the scale)."""
    out = (y < ylim[0]) | (y > ylim[1])
    if not out.any():
        return None
    k = int(np.flatnonzero(out)[np.argmax(np.abs(y[out]))])
    v = float(y[k])
    edge = ylim[1] if v > ylim[1] else ylim[0]
    text = f"peak {v:.3g} {unit} at t = {t[k]:.3g} s (off scale)"
    inside = edge - 0.22 * (ylim[1] - ylim[0]) * np.sign(v)
    right = t[k] + 0.04 * (float(t[-1]) - float(t[0]))
    ax.annotate(
        text,
        xy=(t[k], edge),
        xytext=(right, inside),
        fontsize=7,
        color="#A2142F",
        ha="left",
        va="center",
        arrowprops=dict(arrowstyle="->", color="#A2142F", lw=1.0),
    )
    return text


def signal_panels(
    fig,
    t,
    y,
    labels,
    colors,
    *,
    unit: str,
    ylabel: str,
    limits=None,
    zoom_from: float = 0.0,
    zoom: float = 1.0,
    title: str = "",
    keep=None,
):
    """Draw ``y`` (k, n) against ``t`` on ``fig``: one row per kept column, the whole run
    (robust scale, :func:`robust_limits`) and ``[zoom_from, zoom_from + zoom]`` s beside it.

    ``limits`` (n,): a symmetric bound per column (torque limits, board limits), dotted
    where it lies near the plotted range.  ``keep``: the columns to draw (default all).
    Returns the axes, (rows, 2).
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    cols = list(range(y.shape[1])) if keep is None else list(keep)
    axes = fig.subplots(len(cols), 2, squeeze=False, width_ratios=(3, 1.25))
    near = (t >= zoom_from - 1e-9) & (t <= zoom_from + zoom + 1e-9)
    for row, i in enumerate(cols):
        whole, part = axes[row]
        for ax, m in ((whole, slice(None)), (part, near)):
            ax.plot(t[m], y[m, i], color=colors[i], lw=0.8 if ax is whole else 1.1)
            ax.grid(True, alpha=0.3)
            if np.any(m):
                ax.set_xlim(t[m][0], t[m][-1])
        ylim, spiky = robust_limits(y[:, i])
        if limits is not None:
            lim = abs(float(np.asarray(limits, dtype=float)[i]))
            reach = max(abs(ylim[0]), abs(ylim[1]))
            if lim <= 1.6 * reach:  # a bound near the signal: show it, on the scale
                for sign in (1, -1):
                    for ax in (whole, part):
                        ax.axhline(sign * lim, color="0.35", ls=":", lw=1.0)
                ylim = (min(ylim[0], -1.05 * lim), max(ylim[1], 1.05 * lim))
        whole.set_ylim(*ylim)
        if spiky:
            mark_off_scale(whole, t, y[:, i], ylim, unit)
        whole.set_ylabel(f"{labels[i]}\n[{unit}]", fontsize=8)
    axes[0, 0].set_title("whole run", fontsize=8)
    axes[0, 1].set_title(f"{zoom_from:g} to {zoom_from + zoom:g} s", fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    axes[-1, 1].set_xlabel("time [s]")
    fig.supylabel(ylabel, fontsize=9)
    if title:
        fig.suptitle(textwrap.fill(title, int(12 * fig.get_figwidth())), fontsize=10)
    return axes
