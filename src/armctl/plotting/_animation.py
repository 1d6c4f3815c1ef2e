"""Animations of runs: frame times, interpolation to them, and the GIF/MP4 writers.

A run is sampled at its own times ``t`` (s); an animation shows it at ``fps`` frames per
wall-clock second and ``speed`` simulated seconds per wall-clock second, so frame ``i`` is
the state at ``t0 + i * speed / fps`` (linear interpolation between samples).  Frames are
square, ``size`` pixels a side, drawn on matplotlib's Agg canvas (no pyplot, no window):
the figure is built once and each frame only updates its artists' data.  A ``.gif`` is
written by matplotlib's ``PillowWriter``; an ``.mp4`` (H.264) by ``FFMpegWriter`` with the
ffmpeg binary of the ``imageio-ffmpeg`` package (no system ffmpeg needed).  The file is
written beside its final name and renamed when complete.
"""

import contextlib
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import cast

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..errors import InputError

#: defaults: real time, 15 frames per second, 480 px: a 20 s run is 301 frames (a few MB)
SPEED = 1.0
FPS = 15
SIZE = 480
#: the file formats, by suffix
ANIMATION_FORMATS = (".gif", ".mp4")
#: the figure's side in inches at every ``size`` (the layout does not change with it;
#: ``size`` sets the resolution)
INCHES = 4.8
#: bounds on the knobs; more frames than this is a mistake (a speed far too low)
MAX_FRAMES = 10_000
MIN_SIZE, MAX_SIZE = 64, 2048
MAX_FPS = 60


def check_animation(path, speed: float, fps: int, size: int) -> Path:
    """``path`` as a :class:`Path` if it names a new or replaceable ``.gif``/``.mp4`` file and
    the knobs are valid; one :class:`~armctl.errors.InputError` otherwise."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"--out {path} is a folder; give a file name ending in .gif or .mp4")
    if path.suffix.lower() not in ANIMATION_FORMATS:
        shown = path.suffix or "no extension"
        raise InputError(f"--out {path}: unknown animation format ({shown}); use .gif or .mp4")
    if not path.parent.is_dir() and path.parent.exists():
        raise InputError(f"--out {path}: {path.parent} is not a folder")
    if not (isinstance(speed, int | float) and math.isfinite(speed) and speed > 0):
        raise InputError(f"--speed must be a positive number of simulated s per s, got {speed}")
    if isinstance(fps, bool) or not isinstance(fps, int) or not 1 <= fps <= MAX_FPS:
        raise InputError(f"--fps must be a whole number from 1 to {MAX_FPS}, got {fps}")
    if isinstance(size, bool) or not isinstance(size, int) or not MIN_SIZE <= size <= MAX_SIZE:
        raise InputError(f"--size must be a whole number of pixels from {MIN_SIZE} to {MAX_SIZE}, got {size}")  # fmt: skip
    return path


def frame_times(t0: float, t1: float, speed: float = SPEED, fps: int = FPS) -> np.ndarray:
    """The simulated times of the frames, s: ``t0 + i speed / fps`` up to ``t1`` (and ``t1``
    itself as the last frame, so the run's end is shown)."""
    step = speed / fps
    n = int(math.floor((t1 - t0) / step + 1e-9)) + 1
    if n > MAX_FRAMES:
        raise InputError(
            f"the animation would have {n} frames (more than {MAX_FRAMES}): "
            "raise --speed or lower --fps"
        )
    times = t0 + step * np.arange(n)
    if t1 - times[-1] > 1e-9 * max(1.0, abs(t1)):
        times = np.append(times, t1)
    return times


def at_times(t, values, times) -> np.ndarray:
    """``values`` (k, ...) sampled at ``t`` (k,), linearly interpolated to ``times`` (f,)."""
    t, v = np.asarray(t, dtype=float), np.asarray(values, dtype=float)
    flat = v.reshape(len(t), -1)
    out = np.stack([np.interp(times, t, flat[:, j]) for j in range(flat.shape[1])], axis=-1)
    return out.reshape((len(times), *v.shape[1:]))


def trail_until(t, points, times, i: int, frame_points) -> np.ndarray:
    """The points (k, d) of the samples up to frame ``i``'s time, ending at its
    interpolated point ``frame_points[i]``: the trail drawn so far."""
    k = int(np.searchsorted(t, times[i], side="right"))
    return np.vstack([points[:k], frame_points[i][None]])


def animation_figure(size: int) -> Figure:
    """A square figure of ``size`` pixels (even: video codecs need even sides) on Agg."""
    side = size - size % 2
    fig = Figure(figsize=(INCHES, INCHES), dpi=side / INCHES)
    FigureCanvasAgg(fig)
    return fig


def time_text(fig: Figure, speed: float):
    """The frame's time stamp artist (bottom left); its text is set per frame."""
    note = "" if speed == 1 else f"  ({speed:g}x)"
    txt = fig.text(0.02, 0.015, "", fontsize=9, family="monospace", color="0.1")
    return txt, (lambda t: f"t = {t:6.2f} s{note}")


#: colours of a GIF's one palette (GIF allows 256)
GIF_COLORS = 255


def gif_durations(n: int, fps: int) -> list[int]:
    """Each frame's duration, ms: GIF counts in hundredths of a second, so 15 fps
    (66.7 ms) alternates 70, 70 and 60 ms, and frame i still starts at i / fps (to 5 ms)."""
    ends = [10 * round(100 * (i + 1) / fps) for i in range(n)]
    return [b - a for a, b in zip([0, *ends], ends)]


def _frame_writers():
    """Writers that take each frame from the Agg canvas as it stands (blitted), instead of
    redrawing the whole figure as matplotlib's ``grab_frame`` does: ``(gif, mp4)``."""
    from matplotlib.animation import FFMpegWriter, PillowWriter
    from PIL import Image

    class GifWriter(PillowWriter):
        """``PillowWriter`` writing every frame with one palette and no dithering.

        Pillow's default gives each frame its own dithered palette: the dither noise
        differs from frame to frame, nothing repeats and the file is about seven times
        larger.  One palette (from the first, middle and last frames side by side: the
        static parts and what the run adds, its trail or ink) keeps unchanged pixels
        identical between frames.
        """

        def grab_frame(self, **savefig_kwargs):
            rgba = np.asarray(self.fig.canvas.buffer_rgba())
            self._frames.append(Image.fromarray(np.ascontiguousarray(rgba[..., :3])))

        def finish(self):
            frames = self._frames
            picks = [frames[0], frames[len(frames) // 2], frames[-1]]
            w, h = picks[0].size
            sheet = Image.new("RGB", (w * len(picks), h))
            for k, f in enumerate(picks):
                sheet.paste(f, (k * w, 0))
            palette = sheet.quantize(colors=GIF_COLORS, dither=Image.Dither.NONE)
            out = [f.quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
            out[0].save(self.outfile, save_all=True, append_images=out[1:],
                        duration=gif_durations(len(out), self.fps), loop=0)  # fmt: skip

    class Mp4Writer(FFMpegWriter):
        """``FFMpegWriter`` (H.264, yuv420p) fed the canvas's RGBA buffer."""

        def grab_frame(self, **savefig_kwargs):
            self._proc.stdin.write(bytes(self.fig.canvas.buffer_rgba()))

    return GifWriter, Mp4Writer


@contextlib.contextmanager
def _ffmpeg_path():
    """matplotlib's ffmpeg path set to imageio-ffmpeg's binary for the block only."""
    import matplotlib

    try:
        import imageio_ffmpeg
    except ImportError:  # pragma: no cover - a runtime dependency
        raise InputError("writing .mp4 needs the package imageio-ffmpeg") from None
    with matplotlib.rc_context({"animation.ffmpeg_path": imageio_ffmpeg.get_ffmpeg_exe()}):
        yield


def write_frames(fig: Figure, path, n_frames: int, update: Callable[[int], None],
                 animated, fps: int) -> Path:  # fmt: skip
    """Write ``n_frames`` frames of ``fig`` to ``path`` (``.gif`` or ``.mp4``, by its
    suffix); ``path``.

    Blitting: the figure without the ``animated`` artists is drawn once; for frame ``i``,
    ``update(i)`` sets those artists' data, the background is restored and only they are
    drawn on it (axes, ticks, grid, a field's arrows are not drawn again).
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.partial{path.suffix}")  # ffmpeg reads the suffix
    gif = path.suffix.lower() == ".gif"
    canvas = cast(FigureCanvasAgg, fig.canvas)  # animation_figure's canvas
    for a in animated:
        a.set_animated(True)
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    GifWriter, Mp4Writer = _frame_writers()
    try:
        with contextlib.nullcontext() if gif else _ffmpeg_path():
            writer = (
                GifWriter(fps=fps)
                if gif
                else Mp4Writer(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
            )
            with writer.saving(fig, str(tmp), dpi=fig.dpi):
                for i in range(n_frames):
                    update(i)
                    canvas.restore_region(background)
                    for a in animated:
                        if isinstance(a, Poly3DCollection):  # its projection is made in
                            a.do_3d_projection()  # Axes3D.draw, which blitting skips
                        fig.draw_artist(a)
                    writer.grab_frame()
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
