"""Ink: where the marker pressed the canvas hard enough, in canvas coordinates.

A marker leaves ink where its normal force exceeds ``MarkerHolder.ink_threshold``.  The
drawing is the sequence of sampled tip positions projected on the (actual) canvas surface,
split into strokes where the marker lifts.  Plain NumPy: this is post-processing.
"""

from dataclasses import dataclass

import numpy as np

from ._canvas import Canvas


@dataclass(frozen=True)
class Ink:
    """What the marker drew.

    - ``uv`` (k, 2): every sampled tip position on the canvas, m (canvas coordinates of the
      plane the canvas is meant to be in; the offset moves it along the normal only);
    - ``force`` (k,): normal force, N; ``inked`` (k,): force above the threshold;
    - ``t`` (k,): sample times, s.
    """

    t: np.ndarray
    uv: np.ndarray
    force: np.ndarray
    inked: np.ndarray

    @property
    def points(self) -> np.ndarray:
        """The inked points (m, 2)."""
        return self.uv[self.inked]

    def strokes(self) -> list[np.ndarray]:
        """The inked points as continuous strokes (a new stroke where the marker lifted)."""
        idx = np.flatnonzero(self.inked)
        if idx.size == 0:
            return []
        breaks = np.flatnonzero(np.diff(idx) > 1) + 1
        return [self.uv[part] for part in np.split(idx, breaks)]

    def window(self, t0: float, t1: float) -> "Ink":
        """The samples with t0 <= t < t1."""
        m = (self.t >= t0) & (self.t < t1)
        return Ink(t=self.t[m], uv=self.uv[m], force=self.force[m], inked=self.inked[m])


def deposit(canvas: Canvas, t, tips, normal_force, threshold: float) -> Ink:
    """The :class:`Ink` of tip positions ``tips`` (k, 3, world) with normal forces (k,)."""
    tips = np.asarray(tips, dtype=float)
    frame = canvas.frame
    d = tips - np.asarray(frame.origin)
    uv = np.stack([d @ np.asarray(frame.u_axis), d @ np.asarray(frame.v_axis)], axis=-1)
    force = np.asarray(normal_force, dtype=float)
    return Ink(t=np.asarray(t, dtype=float), uv=uv, force=force, inked=force > float(threshold))
