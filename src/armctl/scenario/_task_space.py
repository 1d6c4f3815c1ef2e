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
``max_orientation_error_deg``); :func:`path_figure` the paths over the field.
"""

from typing import Any

import jax.numpy as jnp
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
    PlanarPose,
    PlanarPosition,
    Pose3D,
    PosePotential,
    Position3D,
    QuadraticPotential,
    TaskGyroscopic,
    TransposeJacobian,
    rpy_matrix,
)
from ..errors import GainError, InputError
from ..references import circle_field, ellipse_field, rectilinear_field
from ._registry import (
    ControllerType,
    ReferenceType,
    Table,
    matrix,
    register_controller,
    register_reference,
)
from ._schema import Key

TASKS = {"position": PlanarPosition, "position3d": Position3D, "pose": PlanarPose}
FIELDS = ("none", "line", "circle", "ellipse")
ORIENTATIONS = ("none", "full", "axis")
#: ``target_rotation`` must be orthonormal with det +1 to this accuracy (6 printed digits).
ROTATION_TOL = 1e-6
#: the keys of each orientation mode (given with another mode, they are refused)
_MODE_KEYS = {
    "full": ("target_rpy", "target_rotation", "Ko"),
    "axis": ("target_axis", "body_axis", "gamma"),
}
#: ``reach_time_s`` tolerance: the 2-DoF experiment's "within 1.5 cm" (001 section 3.3).
REACH_TOL = 0.015


def _task(c: Table):
    if c["task"] == "pose":
        return PlanarPose(theta_center=float(c["target"][2]) if len(c["target"]) == 3 else 0.0)
    return TASKS[c["task"]]()


def _need(c: Table, *names: str, why: str) -> None:
    missing = [n for n in names if c.get(n) is None]
    if missing:
        raise InputError(f"{why} needs {', '.join(repr(n) for n in missing)}")


def _field(model, c: Table, task, dim: int):
    kind = c["field"]
    if kind == "line":
        if c.get("start") is None and c.get("start_q") is None:
            raise InputError("field 'line' needs 'start' (task coordinates) or 'start_q' (joints)")
        start = (
            np.asarray(c["start"], dtype=float)
            if c.get("start") is not None
            else np.asarray(task(model, jnp.asarray(c["start_q"], dtype=float)))
        )
        if start.shape != (dim,):
            raise InputError(f"'start' must have {dim} entries for task '{c['task']}'")
        return rectilinear_field(start, np.asarray(c["target"], dtype=float), c["rho"])
    if dim != 2:
        raise InputError(f"field '{kind}' is planar; task '{c['task']}' has {dim} coordinates")
    if kind == "circle":
        _need(c, "centre", "radius", why="field 'circle'")
        return circle_field(c["centre"], c["radius"], c["alpha"], c["beta"])
    _need(c, "centre", "semi_axes", why="field 'ellipse'")
    if len(c["semi_axes"]) != 2:
        raise InputError("'semi_axes' must have 2 entries (a, b)")
    return ellipse_field(c["centre"], c["semi_axes"], c["alpha"], c["beta"], angle=c["angle"])


def _orientation_target(c: Table) -> dict[str, Any]:
    """The orientation part of a 3-D pose task: ``target_rotation``/``Ko`` or
    ``target_axis``/``gamma``/``axis``, checked (one-line errors)."""
    mode = c.get("orientation", "none")
    if mode != "none" and c["task"] != "position3d":
        raise InputError(f"orientation '{mode}' needs task = 'position3d' (the tool in 3-D)")
    for other, keys in _MODE_KEYS.items():
        for k in keys:
            if other != mode and c.get(k) is not None and k != "body_axis":
                raise InputError(f"'{k}' is a key of orientation '{other}', not '{mode}'")
    if mode == "none":
        if c.get("orientation_gyro_gain", 0.0) != 0.0:
            raise InputError("'orientation_gyro_gain' needs orientation 'full' or 'axis'")
        return {}
    if mode == "axis":
        _need(c, "target_axis", why="orientation 'axis'")
        a = np.asarray(c["target_axis"], dtype=float)
        if a.shape != (3,) or not np.linalg.norm(a) > 0:
            raise InputError(f"'target_axis' must be a non-zero 3-vector, got {c['target_axis']}")
        return {
            "target_axis": a / np.linalg.norm(a),
            "gamma": 1.0 if c.get("gamma") is None else c["gamma"],
            "axis": BODY_AXES[c["body_axis"]],
        }
    if (c.get("target_rpy") is None) == (c.get("target_rotation") is None):
        raise InputError("orientation 'full' needs one of 'target_rpy', 'target_rotation'")
    if c.get("target_rpy") is not None:
        if len(c["target_rpy"]) != 3:
            raise InputError("'target_rpy' must have 3 entries (roll, pitch, yaw), rad")
        Rbar = np.asarray(rpy_matrix(np.asarray(c["target_rpy"], dtype=float)))
    else:
        Rbar = np.asarray(c["target_rotation"], dtype=float)
        if Rbar.shape != (3, 3):
            raise InputError("'target_rotation' must be a 3x3 matrix (a list of 3 rows)")
        err = float(np.max(np.abs(Rbar.T @ Rbar - np.eye(3))))
        if err > ROTATION_TOL or np.linalg.det(Rbar) < 0:
            raise InputError(
                f"'target_rotation' is not a rotation matrix (max |R^T R - I| = {err:.2g}, "
                f"det = {np.linalg.det(Rbar):.4g})"
            )
    Ko = matrix(c["Ko"] if c.get("Ko") is not None else [1.0, 1.0, 1.0])
    if Ko.shape != (3, 3):
        raise InputError("'Ko' must have 3 entries (the diagonal) or be 3x3")
    Ko_np = np.asarray(Ko)
    if not np.allclose(Ko_np, Ko_np.T) or np.min(np.linalg.eigvalsh(Ko_np)) <= 0:
        raise GainError("'Ko' must be symmetric positive definite (001 eq 4.9)")
    return {"target_rotation": Rbar, "Ko": Ko}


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


def controller_field(model, c: Table):
    """The velocity field a ``transpose_jacobian`` table declares (also with gyro_gain = 0)."""
    if c["field"] == "none":
        return None
    task = _task(c)
    return _field(model, c, task, task.dim)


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
    ``max |qdot^T tau_g|`` over the run (W).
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
    return out


def pose_metrics(table: Table, traj) -> dict[str, Any]:
    """3-D metrics of a ``position3d`` run (001 §4.3-4.5).

    ``max_line_deviation_m`` from the straight segment x(t0) -> target and ``path_length_m``
    (Figure 4.5's 2.63 cm over 96.7 cm); for ``orientation = "full"``
    ``max_orientation_potential`` (U_o of (4.9) with the scenario's K_o: the thesis's "maximum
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


def uses_field(table: Table) -> bool:
    """Whether the law of a ``transpose_jacobian`` table uses its velocity field (a
    gyroscopic term with a non-zero gain)."""
    return table["field"] != "none" and table["gyro_gain"] != 0.0


def law_label(table: Table) -> str:
    """What a ``transpose_jacobian`` table's law is, for a legend: "k_p^g = 0 (no
    gyroscopic force)", "k_p^g = 100, rho = 100"."""
    if not uses_field(table):
        return "$k_p^g$ = 0 (no gyroscopic force)"
    text = f"$k_p^g$ = {table['gyro_gain']:g}"
    return text + (f", $\\rho$ = {table['rho']:g}" if table["field"] == "line" else "")


def _legend(tables, labels) -> list[str]:
    """Per run: its label where every run has the same law (a sweep of starts), else its
    law (a sweep of gains), with the label added where the laws alone do not tell the runs
    apart."""
    laws = [law_label(t) for t in tables]
    labels = list(labels) or [f"run {i + 1}" for i in range(len(tables))]
    if len(set(laws)) == 1:
        return labels
    if len(set(laws)) == len(laws):
        return laws
    return [f"{lab}: {law}" for lab, law in zip(labels, laws)]


def _same_field(a: Table, b: Table) -> bool:
    """Whether two tables declare the same velocity field (the keys it is built from)."""
    keys = ("field", "start", "start_q", "rho", "centre", "radius", "semi_axes", "angle",
            "alpha", "beta", "target")  # fmt: skip
    return all(np.array_equal(np.asarray(a.get(k)), np.asarray(b.get(k))) for k in keys)


def path_figure(model, tables, trajectories, labels=(), title: str = "", path=None, ax=None):
    """The end-effector path(s) over the field their law uses (none for a law without a
    gyroscopic term: then only the paths, the starts and the target).

    ``tables``: one ``[controller]`` table per trajectory (or one for all).  A pose task
    (SE(2), 001 Figure 4.2) draws the tool's frame along each path.
    """
    from ..plotting import plot_paths_over_field

    tables = [tables] * len(trajectories) if isinstance(tables, dict) else list(tables)
    table = tables[0]
    if table["task"] == "position3d":
        from ..plotting import pose_figure

        orient = _orientation_target(table)
        return pose_figure(
            model,
            trajectories,
            np.asarray(table["target"], dtype=float),
            labels=labels,
            target_rotation=orient.get("target_rotation"),
            target_axis=orient.get("target_axis"),
            axis=orient.get("axis", 2),
            path=path,
            title=title,
        )
    fields = [controller_field(model, t) if uses_field(t) else None for t in tables]
    used = [t for t, f in zip(tables, fields) if f is not None]
    shared = all(_same_field(t, used[0]) for t in used[1:]) if used else True
    field = fields[[f is not None for f in fields].index(True)] if used and shared else None
    curves = None if shared else [None if f is None else np.asarray(f.curve(300)) for f in fields]
    paths = [np.asarray(tr.ee) for tr in trajectories]
    rotations = (
        [np.asarray(tr.ee_rotation) for tr in trajectories] if table["task"] == "pose" else None
    )
    fig = plot_paths_over_field(
        field,
        paths,
        labels=_legend(tables, labels),
        target=np.asarray(table["target"])[:2],
        title=title,
        ax=ax,
        rotations=rotations,
        curves=curves,
    )
    if path is not None:
        fig.savefig(path)
        return path
    return fig


def _panel_title(table: Table) -> str:
    if not uses_field(table):
        return "transpose-Jacobian control (3.1) alone"
    return f"with the gyroscopic force (3.13): {law_label(table)}"


def comparison_figure(model, groups, title: str = ""):
    """Side by side, one panel per law: ``groups`` is a list of ``(panel title, tables,
    trajectories, labels)`` (001 Figure 3.2 against Figure 3.8: the same starts without and
    with the gyroscopic force).  The panels share their axes' limits."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ..plotting import fit_limits

    fig = Figure(figsize=(5.2 * len(groups), 5.6), dpi=130, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(groups), squeeze=False)[0]
    pts = [np.asarray(tr.ee)[:, :2] for _, _, trs, _ in groups for tr in trs]
    pts += [np.asarray(g[1][0]["target"], dtype=float)[None, :2] for g in groups]
    xlim, ylim = fit_limits(np.concatenate(pts), 0.05)
    heads = [_panel_title(g[1][0]) for g in groups]
    if len(set(heads)) < len(heads):  # the laws do not tell the panels apart
        heads = [g[0] for g in groups]
    for ax, head, (_, tables, trajs, labels) in zip(axes, heads, groups):
        path_figure(model, tables, trajs, labels, title=head, ax=ax)
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
    if title:
        import textwrap

        fig.suptitle(textwrap.fill(title, 110), fontsize=10)
    return fig


#: Appendix A: the direction-error band is read after this time (001 Table A.1), s.
BAND_AFTER = 20.0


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


def direction_figure(table: Table, trajectories, labels=(), title: str = ""):
    """001 Figure A.2: the direction error theta = angle(qdot, qbar_dot) against time, one
    panel per run (each on its own scale: the band shrinks as 1/k_g, Table A.1), the band
    after :data:`BAND_AFTER` s shaded with its bounds written (theta_osc,min/max)."""
    import textwrap

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ..analysis import direction_error_deg, oscillation_band_deg

    n = len(trajectories)
    fig = Figure(figsize=(8.0, 1.2 + 1.5 * n), dpi=130, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    labels = list(labels) or [f"run {i + 1}" for i in range(n)]
    qbar = np.asarray(table["qbar_dot"], dtype=float)
    for i, (ax, tr, lab) in enumerate(zip(axes, trajectories, labels)):
        t = np.asarray(tr.t)
        T = float(t[-1])
        after = BAND_AFTER if T > BAND_AFTER else T / 2
        theta = np.asarray(direction_error_deg(tr.qd, qbar))
        lo, hi = (float(v) for v in oscillation_band_deg(tr.t, theta, after))
        ax.plot(t, theta, lw=1.0, color=f"C{i}")
        ax.axvspan(after, T, color="0.92", zorder=0)
        for v in (lo, hi):
            ax.axhline(v, color="0.3", ls=":", lw=0.9)
        ax.text(
            0.99, 0.95, f"{lab}: band after {after:g} s {lo:.2f} .. {hi:.2f} deg",
            transform=ax.transAxes, ha="right", va="top", fontsize=7,
            bbox=dict(fc="white", ec="none", alpha=0.8),
        )  # fmt: skip
        # the scale of the band, not of the initial transient (theta(0) is 45 deg and more)
        late = theta[t >= min(1.0, after)]
        span = max(float(np.max(np.abs(late))) if late.size else 1.0, 1e-3)
        ax.set_ylim(-1.25 * span, 1.25 * span)
        ax.set_ylabel(r"$\theta$ [deg]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    axes[-1].set_xlim(0.0, float(np.asarray(trajectories[0].t)[-1]))
    head = r"angle $\theta$ between $\dot q$ and $\bar{\dot q}$ (001 Figure A.2)"
    fig.suptitle(textwrap.fill(f"{title}: {head}" if title else head, 100), fontsize=9)
    return fig
