"""A drawing run as an animation: the canvas, the desired curve, the ink so far and the pen.

The view is the canvas seen from the arm (u to the right, v up, mm), as the drawing
figures of 000 §5.3.7 (Figures 5.16, 5.25-5.29) and :mod:`armctl.drawing` show it.  At each
frame the pen is at its tip's interpolated position (filled while it presses harder than
the ink threshold, hollow while it is lifted), the ink is every inked sample up to the
frame's time (line width by normal force, as the still pictures draw it), and a status
line gives the normal force, or says that the board is not in place yet (the first lap,
000 §5.3.7).
"""

from pathlib import Path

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
    write_frames,
)

#: ink widths: thinnest (no force) and the extra width at ``max_force``, points
INK_WIDTH, INK_EXTRA = 0.6, 2.4
#: margin around the desired curve, mm
MARGIN_MM = 15.0


def ink_segments(uv, force, inked, max_force: float):
    """The ink as segments (s, 2, 2) in mm between consecutive inked samples, their widths
    (s,) and the index of each segment's later sample (s,), to cut the ink at a time."""
    uv = np.asarray(uv, dtype=float) * 1e3
    inked = np.asarray(inked, dtype=bool)
    both = np.flatnonzero(inked[:-1] & inked[1:])
    segs = np.stack([uv[both], uv[both + 1]], axis=1)
    f = np.clip(np.asarray(force, dtype=float)[both] / max_force, 0.0, 1.0)
    return segs, INK_WIDTH + INK_EXTRA * f, both + 1


def animate_drawing(
    ink,
    curve,
    path,
    *,
    canvas_from: float = 0.0,
    colour: str = "k",
    max_force: float = 3.0,
    title: str = "",
    speed: float = SPEED,
    fps: int = FPS,
    size: int = SIZE,
) -> Path:
    """Write the animation of a drawing to ``path`` (``.gif`` or ``.mp4``); ``path``.

    ``ink``: an :class:`armctl.contact.Ink` of the whole run (``t`` s, ``uv`` (k, 2) m on
    the canvas, ``force`` N, ``inked``); ``curve`` (m, 2): the desired curve on the canvas,
    m; ``canvas_from``: when the board is in place, s; ``max_force``: the force (N) of the
    widest ink.  ``speed``: simulated seconds per second of animation; ``fps``; ``size``:
    pixels a side.
    """
    path = check_animation(path, speed, fps, size)
    t = np.asarray(ink.t, dtype=float)
    uv, force = np.asarray(ink.uv, dtype=float), np.asarray(ink.force, dtype=float)
    inked = np.asarray(ink.inked, dtype=bool)
    times = frame_times(float(t[0]), float(t[-1]), speed, fps)
    pen = at_times(t, uv, times) * 1e3
    nearest = np.clip(np.searchsorted(t, times), 0, len(t) - 1)
    segs, widths, ends = ink_segments(uv, force, inked, max_force)
    c = np.vstack([curve, curve[:1]]) * 1e3
    # the canvas's part around the curve; a pen that leaves it is clipped at the border
    lo, hi = c.min(axis=0) - MARGIN_MM, c.max(axis=0) + MARGIN_MM

    fig = animation_figure(size)
    stamp, fmt = time_text(fig, speed)
    ax = fig.add_axes((0.13, 0.1, 0.83, 0.82))
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Rectangle

    board = Rectangle(tuple(lo), *(hi - lo), facecolor="#F4F1E8", edgecolor="0.6", zorder=0)
    ax.add_patch(board)
    ax.plot(c[:, 0], c[:, 1], ls="--", lw=0.8, color="0.55", zorder=1, label="desired curve")
    laid = LineCollection([], colors=colour, zorder=2)
    ax.add_collection(laid)
    (pen_mark,) = ax.plot([], [], "o", ms=7, mec="tab:red", mew=1.5, zorder=3, label="pen")
    force_txt = fig.text(0.98, 0.015, "", fontsize=9, ha="right", family="monospace")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("u [mm]", fontsize=8)
    ax.set_ylabel("v [mm]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(loc="upper right", fontsize=7)
    if title:
        ax.set_title(title, fontsize=8)

    def frame(i: int) -> None:
        k = int(np.searchsorted(ends, np.searchsorted(t, times[i], side="right") - 1, side="right"))
        laid.set_segments(segs[:k])
        laid.set_linewidth(widths[:k])
        down = bool(inked[nearest[i]])
        pen_mark.set_data([pen[i, 0]], [pen[i, 1]])
        pen_mark.set_markerfacecolor("tab:red" if down else "none")
        present = times[i] >= canvas_from
        force_txt.set_text(f"F_n = {force[nearest[i]]:5.2f} N" if present else "no canvas yet")
        stamp.set_text(fmt(times[i]))

    animated = [laid, pen_mark, force_txt, stamp]
    return write_frames(fig, path, len(times), frame, animated, fps)
