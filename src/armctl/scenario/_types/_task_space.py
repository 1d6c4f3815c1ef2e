"""Scenario types of thesis 001: transpose-Jacobian control, gyroscopic forces, no joint reference.

The metric families of the task-space laws (:data:`FAMILIES`): what a run of a law whose
``report`` class variable names one adds to its record, its figure and a sweep's comparison.
The laws themselves are :class:`armctl.control.TransposeJacobian` and
:class:`armctl.control.JointGyroscopicControl` (task-space laws take the reference
``none``: they hold their own targets).  A path is declared in the ``[controller]`` table,
without Python::

    [controller]
    type = "transpose_jacobian"
    task = "position"          # position (planar x, y) | position3d | pose (x1, x2, theta)
    potential = "logcosh"      # quadratic (3.2) | logcosh (3.6)
    target = [0.39, 0.204]     # xbar (task coordinates)
    Kp = [3, 3]                # task-space gain (diagonal as a list)
    lambda = 5                 # logcosh only
    Cd = [0.5, 0.5]            # joint damping (per joint)
    gyro_gain = 100            # k_p^g of (3.13); 0: no gyroscopic term
    field = "line"             # line | circle | ellipse | none
    start_q = [-1.5708, 1.5708]  # line: start at x(start_q) (or start = [x, y])
    rho = 100

    [reference]
    type = "none"

A pose in 3-D (001 §4.3-4.5): ``task = "position3d"`` with ``orientation = "full"`` (the
target rotation as ``target_rpy`` or ``target_rotation``, stiffness ``Ko``, (4.9)) or
``orientation = "axis"`` (one body axis ``body_axis`` toward ``target_axis``, gain ``gamma``,
(4.23)); ``orientation_gyro_gain`` adds the orientation gyroscopic force (4.14) with the
desired angular velocity (4.22) or (4.24), ``gyro_gain`` with ``field = "line"`` the position
one (4.19): together the law (4.13)/(4.16)::

    [controller]
    type = "transpose_jacobian"
    task = "position3d"
    orientation = "full"         # none | full | axis
    target = [-0.5, -0.5, 0.2]
    target_rpy = [0, 0, 0]       # or target_rotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    Kp = [10, 10, 10]
    Ko = [1, 1, 1]
    Cd = [2.5, 2.5, 0.5, 0.5, 0.1, 0.1, 0.1]
    gyro_gain = 30               # k_p^g
    orientation_gyro_gain = 10   # k_o^g
    field = "line"
    start_q = [-3.11, 2.28, -1.44, 2.18, -0.91, 1.27, 2.10]

An ellipse from a start to a target: ``field = "ellipse"``, ``centre``, ``semi_axes``,
``angle`` (the a-axis, rad), ``alpha``, ``beta``.  :func:`path_metrics` gives the
task-space numbers of a run (``max_path_deviation_m`` against the field's curve,
``final_distance_m``, ``reach_time_s``, ``max_abs_torque``, and for poses
``max_orientation_error_deg``); ``_task_figures.path_figure`` the paths over the field.
"""

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...analysis import (
    Circle,
    SampledCurve,
    Segment,
    final_distance,
    max_abs_torque,
    max_orientation_error_deg,
    max_path_deviation,
    reach_time,
)
from ...control import TransposeJacobian, task_field, task_orientation
from ._task_figures import BAND_AFTER, comparison_figure, direction_figure, path_figure

Table = dict[str, Any]

#: ``reach_time_s`` tolerance: the 2-DoF experiment's "within 1.5 cm" (001 section 3.3).
REACH_TOL = 0.015
# ---------------------------------------------------------------- results of a run


def _path_of(field, c: Table, start=None):
    """The declared path of a run: the field's curve, or (no field) the straight line
    from the start ``start`` to the target, the path the gyroscopic term would enforce."""
    if field is None:
        if start is None:
            return None
        m = 3 if c["task"] == "position3d" else 2
        return Segment(np.asarray(start, dtype=float)[:m], np.asarray(c["target"])[:m])
    if c["field"] == "line":
        curve = np.asarray(field.curve(2))
        m = 3 if c["task"] == "position3d" else 2  # the SE(2) line is in (x1, x2, theta)
        return Segment(curve[0][:m], curve[-1][:m])
    if c["field"] == "circle":
        return Circle(c["centre"], c["radius"])
    return SampledCurve(np.asarray(field.curve(2000)), closed=True)


def path_metrics(model, table: Table, traj, tol: float = REACH_TOL) -> dict[str, Any]:
    """Task-space metrics of a ``transpose_jacobian`` run (keys of its ``metrics.json``).

    ``max_path_deviation_m``: max distance of the end effector from the declared path
    (segment, circle, or the sampled ellipse) in the plane, or without a field from the
    straight line between the start and the target; ``path``: which one; ``final_distance_m``,
    ``reach_time_s`` (settling within ``tol``), ``max_abs_torque`` (N m), and for the
    pose task ``max_orientation_error_deg``.  ``max_abs_work_check`` is
    ``max |qdot^T tau_g|`` over the run (W).  ``start_torque_nm`` is the potential's
    torque at the start, ``-grad_q U(x(q0))`` (``J(q0)^T K (xbar - x0)`` for the quadratic
    potential), from the model, per joint, with ``start_torque_max_nm`` its largest
    magnitude, and ``torque_peak_time_s`` when |u| is largest (saved grid); for a circle
    ``max_path_deviation_of_radius`` is the deviation as a share of the radius.
    """
    target = np.asarray(table["target"], dtype=float)
    pos = target[:2] if table["task"] != "position3d" else target
    field = task_field(model, table)
    path = _path_of(field, table, np.asarray(traj.ee)[0])
    out: dict[str, Any] = {
        "max_path_deviation_m": float(max_path_deviation(traj.ee, path)),
        "path": table["field"] if field is not None else "straight line start-target",
        "final_distance_m": float(final_distance(traj.ee, pos)),
        "reach_time_s": float(reach_time(traj.t, traj.ee, pos, tol)),
        "reach_tolerance_m": tol,
        "max_abs_torque": float(max_abs_torque(traj.u)),
    }
    if table["task"] == "pose":
        out["max_orientation_error_deg"] = float(
            max_orientation_error_deg(traj.ee_rotation, target[2])
        )
    if table["task"] == "position3d":
        out.update(pose_metrics(table, traj))
    w = np.asarray(traj.work_checks)
    out["max_abs_work_check"] = float(np.max(np.abs(w))) if w.size else 0.0
    law = TransposeJacobian.from_table(model, table)
    start = np.asarray(law.potential_torque(np.asarray(traj.q)[0]))
    out["start_torque_nm"] = start.tolist()
    out["start_torque_max_nm"] = float(np.max(np.abs(start)))
    u = np.max(np.abs(np.asarray(traj.u)), axis=1)
    out["torque_peak_time_s"] = float(np.asarray(traj.t)[int(np.argmax(u))])
    if table["field"] == "circle":
        out["max_path_deviation_of_radius"] = out["max_path_deviation_m"] / float(table["radius"])
    return out


def pose_metrics(table: Table, traj) -> dict[str, Any]:
    """3-D metrics of a ``position3d`` run (001 §4.3-4.5).

    ``max_line_deviation_m`` from the straight segment x(t0) -> target, ``path_length_m``
    (Figure 4.5's 2.63 cm over 96.7 cm) and ``segment_length_m``, that segment's length;
    for ``orientation = "full"``
    ``max_orientation_potential`` (U_o of (4.9) with the scenario's K_o: the thesis's "maximum
    orientation APE"), ``rpy_at_max_potential_deg`` (roll-pitch-yaw of Rbar^T R there, URDF
    convention), ``max_orientation_error_deg`` and ``final_orientation_error_deg`` (angle of
    Rbar^T R); for ``"axis"`` ``max_tilt_deg`` and ``final_tilt_deg`` of the body axis.
    """
    from ... import analysis as ao
    from ...analysis import rotation_angle_deg

    ee, R = np.asarray(traj.ee), np.asarray(traj.ee_rotation)
    target = np.asarray(table["target"], dtype=float)
    out: dict[str, Any] = {
        "max_line_deviation_m": float(ao.max_line_deviation(ee, target)),
        "path_length_m": float(ao.path_length(ee)),
        "segment_length_m": float(np.linalg.norm(target[:3] - ee[0])),
    }
    orient = task_orientation(table)
    if "target_rotation" in orient:
        Rbar, Ko = orient["target_rotation"], orient["Ko"]
        angle = np.asarray(rotation_angle_deg(R, Rbar))
        out.update(
            max_orientation_potential=float(ao.max_orientation_potential(R, Rbar, Ko)),
            rpy_at_max_potential_deg=np.asarray(ao.rpy_at_max_potential_deg(R, Rbar, Ko)).tolist(),
            max_orientation_error_deg=float(np.max(angle)),
            final_orientation_error_deg=float(angle[-1]),
        )
    elif "target_axis" in orient:
        tilt = np.asarray(ao.axis_tilt_deg(R, orient["target_axis"], orient["axis"]))
        out.update(max_tilt_deg=float(np.max(tilt)), final_tilt_deg=float(tilt[-1]))
    return out


def direction_metrics(table: Table, traj, after: float = BAND_AFTER) -> dict[str, Any]:
    """``joint_gyroscopic`` runs: the band of theta = angle(qdot, qbar_dot) after ``after`` s
    (after half the run for a run no longer than ``after``: the band of its second half)."""
    from ...analysis import direction_error_deg, oscillation_band_deg

    T = float(np.asarray(traj.t)[-1])
    if T <= after:
        after = T / 2
    theta = direction_error_deg(traj.qd, np.asarray(table["qbar_dot"], dtype=float))
    lo, hi = oscillation_band_deg(traj.t, theta, after)
    w = np.asarray(traj.work_checks)
    return {
        "theta_band_after_s": after,
        "theta_min_deg": float(lo),
        "theta_max_deg": float(hi),
        "max_abs_work_check": float(np.max(np.abs(w))) if w.size else 0.0,
    }


@dataclass(frozen=True)
class Family:
    """What a law's ``report`` family adds to a run.

    - ``report(model, table, trajectory) -> dict``: the metrics of a run that matter for the
      law beyond joint tracking; they go into the run's record and its summary.
    - ``figure(model, tables, trajectories, labels, title) -> (file name, Figure)``: the law's
      own figure of one run or of a sweep's runs; ``tables``: each run's ``[controller]``.
    - ``comparison(model, groups, title) -> (file name, Figure)``: a sweep with ``panels``,
      one panel per group ``(panel title, tables, trajectories, labels)`` side by side.
    """

    report: Callable[..., dict[str, Any]]
    figure: Callable[..., tuple[str, Any]]
    comparison: Callable[..., tuple[str, Any]] | None = None


#: The families a law's ``report`` class variable may name.
FAMILIES: dict[str, Family] = {
    "path": Family(
        report=lambda model, table, traj: path_metrics(model, table, traj),
        figure=lambda model, tables, trajs, labels, title: (
            "path.png",
            path_figure(model, tables, trajs, labels=labels, title=title),
        ),
        comparison=lambda model, groups, title: (
            "comparison.png",
            comparison_figure(model, groups, title),
        ),
    ),
    "direction": Family(
        report=lambda model, table, traj: direction_metrics(table, traj),
        figure=lambda model, tables, trajs, labels, title: (
            "direction.png",
            direction_figure(tables[0], trajs, labels, title),
        ),
    ),
}
