"""From a drawing run to what a user looks at: the ink, the metrics, a JSON-able record."""

import jax
import jax.numpy as jnp
import numpy as np

from ..contact import Ink, deposit
from ._loop import DrawingRun
from ._metrics import COVERAGE_TOL, drawing_metrics
from ._setup import DrawingTask


def drawing_window(run: DrawingRun) -> tuple[float, float]:
    """The time span that is judged: from the canvas's arrival to the end of the run, s."""
    return float(run.setup.canvas.present_from), float(run.setup.duration)


def run_ink(run: DrawingRun) -> Ink:
    """The ink of the whole run (nothing before the canvas is there)."""
    s = run.setup
    return deposit(s.canvas, run.t, run.tip, run.normal_force, float(s.marker.ink_threshold))


def evaluate(
    run: DrawingRun, task: DrawingTask, tol: float = COVERAGE_TOL, n_curve: int = 2000
) -> dict:
    """The metrics of :func:`armctl.drawing.drawing_metrics` over the drawing window, plus
    the heuristic's and the force regulator's extremes."""
    t0, t1 = drawing_window(run)
    ink = run_ink(run).window(t0, t1)
    curve = np.asarray(task.shape.points(n_curve))
    m = (run.t >= t0) & (run.t < t1)
    desired = np.asarray(jax.vmap(task.shape.point)(jnp.asarray(run.t[m])))
    out = drawing_metrics(ink, curve, desired, tol)
    out.update(
        {
            "window_s": [t0, t1],
            "compensation_max_rad": float(np.max(run.c[m])) if m.any() else 0.0,
            "offset_range_m": [float(np.min(run.s[m])), float(np.max(run.s[m]))]
            if m.any()
            else [0.0, 0.0],
            "signal_max": float(np.max(run.signal[m])) if m.any() else 0.0,
        }
    )
    return out
