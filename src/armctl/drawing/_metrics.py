"""How good a drawing is: coverage of the shape, Chamfer distance, contact force.

All in canvas coordinates (m), on the drawing window of the run:

* **coverage**: the fraction of the desired curve (sampled densely in time) that has ink
  within ``tol`` (default 3 mm, about a marker line's width: "this part of the shape is
  there"; how accurately is the Chamfer distance's job), and within ``loose_tol`` (10 mm:
  drawn, if displaced);
* **Chamfer distance**: ``(mean_ink min_curve |a - b| + mean_curve min_ink |a - b|) / 2``,
  with both one-sided parts (how far the ink is from the shape; how far the shape is from
  the ink); NaN when there is no ink;
* **force**: mean, standard deviation and maximum of the normal force over the samples in
  contact, the fraction of the window in contact, and the largest in-plane distance of
  the tip from where the shape says it should be at that time.
"""

import numpy as np

from ..contact import Ink

#: Default coverage tolerance, m: about a marker line's width.
COVERAGE_TOL = 3e-3
#: The loose one, m: the part of the shape is drawn, if displaced.
LOOSE_TOL = 1e-2


def _nearest(a: np.ndarray, b: np.ndarray, chunk: int = 2048) -> np.ndarray:
    """For each row of a (k, 2), the distance to the nearest row of b (m, 2)."""
    out = np.empty(len(a))
    for i in range(0, len(a), chunk):
        d = a[i : i + chunk, None, :] - b[None, :, :]
        out[i : i + chunk] = np.sqrt(np.min(np.sum(d * d, axis=-1), axis=1))
    return out


def coverage(curve: np.ndarray, ink: np.ndarray, tol: float = COVERAGE_TOL) -> float:
    """Fraction of the points of ``curve`` within ``tol`` of some ink point."""
    if len(ink) == 0:
        return 0.0
    return float(np.mean(_nearest(curve, ink) <= tol))


def chamfer(curve: np.ndarray, ink: np.ndarray) -> tuple[float, float, float]:
    """(symmetric, ink-to-curve, curve-to-ink) Chamfer distances, m (NaN without ink)."""
    if len(ink) == 0:
        return float("nan"), float("nan"), float("nan")
    a = float(np.mean(_nearest(ink, curve)))
    b = float(np.mean(_nearest(curve, ink)))
    return 0.5 * (a + b), a, b


def time_to_draw(
    ink: Ink, curve: np.ndarray, t0: float, tol: float = LOOSE_TOL, share: float = 0.95
) -> float:
    """Seconds from ``t0`` (the canvas in place) until ink within ``tol`` of the shape covers
    ``share`` of its points: each point of ``curve`` is drawn at the first inked sample
    within ``tol``; NaN if the share is never reached."""
    pts, t = ink.points, ink.t[ink.inked] if len(ink.t) else np.zeros(0)
    if len(pts) == 0:
        return float("nan")
    first = np.full(len(curve), np.inf)
    for i in range(0, len(curve), 256):
        d = curve[i : i + 256, None, :] - pts[None, :, :]
        near = np.sum(d * d, axis=-1) <= tol * tol
        when = np.where(near, t[None, :], np.inf)
        first[i : i + 256] = np.min(when, axis=1)
    done = np.sort(first)[min(len(first) - 1, int(np.ceil(share * len(first))) - 1)]
    return float(done - t0) if np.isfinite(done) else float("nan")


def drawing_metrics(
    ink: Ink,
    curve: np.ndarray,
    desired_uv: np.ndarray | None = None,
    tol: float = COVERAGE_TOL,
    loose_tol: float = LOOSE_TOL,
) -> dict:
    """The metrics of one drawing (``ink`` already cut to the drawing window).

    ``curve``: the desired shape, (m, 2) canvas coordinates; ``desired_uv`` (k, 2): where the
    tip should be at each sample of ``ink`` (for the tracking error), optional.
    """
    pts = ink.points
    sym, ink_to_curve, curve_to_ink = chamfer(curve, pts)
    touching = ink.force > 0
    f = ink.force[touching]
    out = {
        "coverage": coverage(curve, pts, tol),
        "coverage_tol_m": tol,
        "coverage_loose": coverage(curve, pts, loose_tol),
        "coverage_loose_tol_m": loose_tol,
        "chamfer_m": sym,
        "ink_to_shape_m": ink_to_curve,
        "shape_to_ink_m": curve_to_ink,
        "inked_fraction": float(np.mean(ink.inked)) if len(ink.inked) else 0.0,
        "contact_fraction": float(np.mean(touching)) if len(touching) else 0.0,
        "force_mean_n": float(np.mean(f)) if f.size else 0.0,
        "force_std_n": float(np.std(f)) if f.size else 0.0,
        "force_max_n": float(np.max(f)) if f.size else 0.0,
    }
    if desired_uv is not None and len(desired_uv):
        out["max_tracking_error_m"] = float(np.max(np.linalg.norm(ink.uv - desired_uv, axis=1)))
    return out
