"""Scenario types of thesis 001: transpose-Jacobian control, gyroscopic forces, no joint reference.

Registers the controller types ``transpose_jacobian`` and ``joint_gyroscopic`` and the
reference type ``none`` (task-space laws hold their own targets).  A path is declared
in the ``[controller]`` table, without Python::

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

from typing import Any

import numpy as np

from ..analysis import (
    Circle,
    SampledCurve,
    Segment,
    final_distance,
    max_abs_torque,
    max_orientation_error_deg,
    max_path_deviation,
    reach_time,
)
from ..control import (
    BODY_AXES,
    JointGyroscopicControl,
    LogCoshPotential,
    OrientationGyroscopic,
    Pose3D,
    PosePotential,
    Position3D,
    QuadraticPotential,
    TaskGyroscopic,
    TransposeJacobian,
)
from ..errors import InputError
from ._registry import (
    ControllerType,
    ReferenceType,
    Table,
    matrix,
    register_controller,
    register_reference,
)
from ._schema import Key
from ._task_figures import comparison_figure, direction_figure, path_figure
from ._task_tables import (
    BAND_AFTER,
    FIELDS,
    ORIENTATIONS,
    TASKS,
    _field,
    _need,
    _orientation_target,
    _task,
    controller_field,
)

#: ``reach_time_s`` tolerance: the 2-DoF experiment's "within 1.5 cm" (001 section 3.3).
REACH_TOL = 0.015


def _build_tj(model, c: Table) -> TransposeJacobian:
    orient = _orientation_target(c)
    task = _task(c)
    dim = task.dim
    target = np.asarray(c["target"], dtype=float)
    if target.shape != (dim,):
        raise InputError(f"'target' must have {dim} entries for task '{c['task']}'")
    Kp = matrix(c["Kp"])
    if c["potential"] == "logcosh":
        _need(c, "lambda", why="potential 'logcosh'")
        if Kp.ndim == 2 and not np.allclose(Kp, np.diag(np.diag(Kp))):
            raise InputError("potential 'logcosh' takes a diagonal Kp (a list)")
        pot = LogCoshPotential(target, np.diag(Kp), c["lambda"])
    else:
        pot = QuadraticPotential(target, Kp)
    gyro: tuple = ()
    if c["field"] != "none" and c["gyro_gain"] != 0.0:
        field = _field(model, c, task, dim)
        # a pose task shares no coordinates with the 3-D field: the term has its own task map
        gyro = (
            TaskGyroscopic(model, field, c["gyro_gain"], task=Position3D() if orient else None),
        )
    elif c["field"] == "none" and c["gyro_gain"] != 0.0:
        raise InputError("'gyro_gain' needs a 'field' (line, circle or ellipse)")
    if orient:
        pot = PosePotential(pot, **orient)
        task = Pose3D()
        if c.get("orientation_gyro_gain", 0.0) != 0.0:
            omega = {
                k: v for k, v in orient.items() if k in ("target_rotation", "target_axis", "axis")
            }
            gyro = (*gyro, OrientationGyroscopic(model, c["orientation_gyro_gain"], **omega))
    return TransposeJacobian(
        model,
        pot,
        matrix(c["Cd"]),
        task=task,
        gyroscopic=gyro,
        gravity_compensation=c["gravity_compensation"],
    )


_TJ_KEYS = {
    "task": Key(
        "str",
        default="position",
        choices=tuple(TASKS),
        doc="task coordinates: position (planar x, y), position3d, pose (x1, x2, theta; 001 4.3)",
    ),
    "potential": Key(
        "str",
        default="quadratic",
        choices=("quadratic", "logcosh"),
        doc="artificial potential: quadratic (001 eq 3.2) or logcosh (3.6)",
    ),
    "target": Key("vector", required=True, doc="task-space target xbar (m; rad for theta)"),
    "Kp": Key("matrix", required=True, doc="task-space stiffness K_p (diagonal as a list)"),
    "lambda": Key("number", positive=True, doc="log-cosh steepness lambda, 1/m (logcosh only)"),
    "Cd": Key("matrix", required=True, per_joint=True, doc="joint damping C_d, N m s/rad"),
    "gravity_compensation": Key("bool", default=True, doc="add N(q) (001 eq 3.1)"),
    "gyro_gain": Key("number", default=0.0, doc="gyroscopic gain k_p^g of (3.13); 0: none"),
    "field": Key("str", default="none", choices=FIELDS, doc="desired velocity field (path)"),
    "start": Key("vector", doc="line field: start x(t0) in task coordinates"),
    "start_q": Key("vector", per_joint=True, doc="line field: start x(start_q) (joints, rad)"),
    "rho": Key("number", default=100.0, positive=True, doc="line field sharpness rho (3.14)"),
    "centre": Key("vector", doc="circle/ellipse centre, m"),
    "radius": Key("number", positive=True, doc="circle radius r, m (3.17)"),
    "semi_axes": Key("vector", positive=True, doc="ellipse semi-axes (a, b), m"),
    "angle": Key("number", default=0.0, doc="ellipse: angle of the a-axis, rad"),
    "alpha": Key("number", default=100.0, doc="circle/ellipse attraction alpha (3.17)"),
    "beta": Key("number", default=5.0, doc="circle/ellipse circulation beta, > 0 CCW (3.17)"),
    "orientation": Key(
        "str",
        default="none",
        choices=ORIENTATIONS,
        doc="position3d: also the tool's orientation, full (001 eq 4.9) or one axis (4.23)",
    ),
    "target_rpy": Key("vector", doc="full: Rbar as roll, pitch, yaw, rad (Rz(y) Ry(p) Rx(r))"),
    "target_rotation": Key("matrix", doc="full: Rbar as a 3x3 rotation matrix (list of rows)"),
    "Ko": Key("matrix", doc="full: orientation stiffness K_o of (4.9), default [1, 1, 1]"),
    "target_axis": Key("vector", doc="axis: abar, the world direction of the body axis"),
    "body_axis": Key(
        "str", default="z", choices=tuple(BODY_AXES), doc="axis: the tool axis, x n, y s, z a"
    ),
    "gamma": Key("number", positive=True, doc="axis: gamma of gamma/2 (1 - abar^T a) (4.23), 1"),
    "orientation_gyro_gain": Key(
        "number", default=0.0, doc="k_o^g of F_o = k w x (wbar x w) (4.14); 0: none"
    ),
}

_JG_KEYS = {
    "qbar_dot": Key("vector", required=True, per_joint=True, doc="desired joint velocity, rad/s"),
    "kg": Key("number", required=True, positive=True, doc="gyroscopic gain k_g (001 eq A.1)"),
    "coriolis_compensation": Key(
        "bool", default=False, doc="add C(q, qd) qbar_dot (cancels the last term of A.2)"
    ),
}


def _build_jg(model, c: Table) -> JointGyroscopicControl:
    return JointGyroscopicControl(
        model,
        np.asarray(c["qbar_dot"], dtype=float),
        c["kg"],
        coriolis_compensation=c["coriolis_compensation"],
    )


def _register() -> None:
    from ._registry import CONTROLLERS, REFERENCES

    if "transpose_jacobian" not in CONTROLLERS:
        register_controller(
            "transpose_jacobian",
            ControllerType(
                build=_build_tj,
                keys=_TJ_KEYS,
                doc="transpose-Jacobian control (001 eq 3.1) + gyroscopic force (3.13)/(4.5)",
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
        )
    if "joint_gyroscopic" not in CONTROLLERS:
        register_controller(
            "joint_gyroscopic",
            ControllerType(
                build=_build_jg,
                keys=_JG_KEYS,
                doc="joint-space gyroscopic control (001 eq A.1), needs velocities",
                report=lambda model, table, traj: direction_metrics(table, traj),
                figure=lambda model, tables, trajs, labels, title: (
                    "direction.png",
                    direction_figure(tables[0], trajs, labels, title),
                ),
            ),
        )
    if "none" not in REFERENCES:
        register_reference(
            "none",
            ReferenceType(
                build=lambda n, r: None,
                keys={},
                doc="no joint reference (task-space laws hold their own targets)",
            ),
        )


_register()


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
    field = controller_field(model, table)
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
    start = np.asarray(_build_tj(model, table).potential_torque(np.asarray(traj.q)[0]))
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
    for ``orientation = "full"`` ``max_orientation_potential`` (U_o of (4.9) with the scenario's K_o: the thesis's "maximum
    orientation APE"), ``rpy_at_max_potential_deg`` (roll-pitch-yaw of Rbar^T R there, URDF
    convention), ``max_orientation_error_deg`` and ``final_orientation_error_deg`` (angle of
    Rbar^T R); for ``"axis"`` ``max_tilt_deg`` and ``final_tilt_deg`` of the body axis.
    """
    from .. import analysis as ao
    from ..analysis import rotation_angle_deg

    ee, R = np.asarray(traj.ee), np.asarray(traj.ee_rotation)
    target = np.asarray(table["target"], dtype=float)
    out: dict[str, Any] = {
        "max_line_deviation_m": float(ao.max_line_deviation(ee, target)),
        "path_length_m": float(ao.path_length(ee)),
        "segment_length_m": float(np.linalg.norm(target[:3] - ee[0])),
    }
    orient = _orientation_target(table)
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
    from ..analysis import direction_error_deg, oscillation_band_deg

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
