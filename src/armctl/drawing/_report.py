"""From a drawing run to what a user looks at: the ink, the metrics, a JSON-able record."""

import jax
import jax.numpy as jnp
import numpy as np

from ..contact import Ink, deposit
from ._energy import energy_of
from ._loop import DrawingRun
from ._metrics import COVERAGE_TOL, LOOSE_TOL, drawing_metrics, time_to_draw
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
    the heuristic's and the force regulator's extremes, the time to draw the shape
    (:func:`armctl.drawing.time_to_draw`), the peak torques against the robot's limits, and
    the passivity records: the largest rise of the storage function over one sample before
    the canvas arrives (J), the largest |qdot^T tau_g| of the gyroscopic term at a sample
    (W), and ``energy``, the run's energy record per phase
    (:func:`armctl.drawing.energy_of`, :meth:`armctl.sim.EnergyRecord.record`)."""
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
    s = run.setup
    limits = np.asarray(s.plant.robot.torque_limits, dtype=float)
    peak = np.max(np.abs(run.u), axis=0)
    air = run.t < float(s.canvas.present_from) - float(s.canvas.arrival)
    dV = np.diff(run.storage[air]) if air.sum() > 1 else np.zeros(1)
    out.update(
        {
            "time_to_draw_s": time_to_draw(ink, curve, t0, LOOSE_TOL),
            "torque_peak_nm": [float(x) for x in peak],
            "torque_peak_ratio": [float(x) for x in peak / limits],
            "torque_peak_ratio_max": float(np.max(peak / limits)),
            "torque_peak_ratio_window_max": float(
                np.max(np.max(np.abs(run.u[m]), axis=0) / limits) if m.any() else 0.0
            ),
            "storage_rise_air_max_j": float(np.max(dV)),
            "storage_drop_air_j": float(run.storage[air][0] - run.storage[air][-1])
            if air.sum() > 1
            else 0.0,
            "gyro_power_max_w": float(np.max(np.abs(run.gyro_power))),
            "gyro_torque_max_nm": float(np.max(run.gyro_torque)),
            "curve_distance_max_m": float(np.max(run.curve_distance[m])) if m.any() else 0.0,
            "energy": energy_of(run).record(),
        }
    )
    return out
