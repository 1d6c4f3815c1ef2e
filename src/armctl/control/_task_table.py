"""What a ``transpose_jacobian`` scenario table declares, read once for the law, its metrics
and its figures: the task coordinates, the velocity field (the path) and the orientation
target.  The keys themselves are :data:`TABLE_PARAMS`, the builder's declaration
(:meth:`armctl.control.TransposeJacobian.from_table`).
"""

from typing import Any

import jax.numpy as jnp
import numpy as np

from .._params import REQUIRED, Param
from .._types import as_gain_matrix as matrix
from ..errors import GainError, InputError
from ..references import circle_field, ellipse_field, rectilinear_field
from ._orientation import BODY_AXES, rpy_matrix
from ._potentials import PlanarPose, PlanarPosition, Position3D

Table = dict[str, Any]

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


def task_of(c: Table):
    if c["task"] == "pose":
        return PlanarPose(theta_center=float(c["target"][2]) if len(c["target"]) == 3 else 0.0)
    return TASKS[c["task"]]()


def need(c: Table, *names: str, why: str) -> None:
    missing = [n for n in names if c.get(n) is None]
    if missing:
        raise InputError(f"{why} needs {', '.join(repr(n) for n in missing)}")


def field_of(model, c: Table, task, dim: int):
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
        need(c, "centre", "radius", why="field 'circle'")
        return circle_field(c["centre"], c["radius"], c["alpha"], c["beta"])
    need(c, "centre", "semi_axes", why="field 'ellipse'")
    if len(c["semi_axes"]) != 2:
        raise InputError("'semi_axes' must have 2 entries (a, b)")
    return ellipse_field(c["centre"], c["semi_axes"], c["alpha"], c["beta"], angle=c["angle"])


def task_orientation(c: Table) -> dict[str, Any]:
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
        need(c, "target_axis", why="orientation 'axis'")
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


def task_field(model, c: Table):
    """The velocity field a ``transpose_jacobian`` table declares (also with gyro_gain = 0),
    or None for ``field = "none"``: the path its metrics and figures measure against."""
    if c["field"] == "none":
        return None
    task = task_of(c)
    return field_of(model, c, task, task.dim)


def _setting(kind: str, **kwargs: Any) -> Param:
    """A number of the table that is not a gain: the target, the path's geometry."""
    return Param(kind, gain=False, **kwargs)


#: The keys of a ``transpose_jacobian`` table (001 sections 3.1-3.3, 4.1-4.5).
TABLE_PARAMS: dict[str, Param] = {
    "task": Param(
        "str",
        default="position",
        choices=tuple(TASKS),
        doc="task coordinates: position (planar x, y), position3d, pose (x1, x2, theta; 001 4.3)",
    ),
    "potential": Param(
        "str",
        default="quadratic",
        choices=("quadratic", "logcosh"),
        doc="artificial potential: quadratic (001 eq 3.2) or logcosh (3.6)",
    ),
    "target": _setting(
        "vector", dims="m", default=REQUIRED, doc="task-space target xbar (m; rad for theta)"
    ),
    "Kp": Param(
        "matrix",
        dims="m m",
        default=REQUIRED,
        positive=True,
        search=(0.1, 100.0),
        doc="task-space stiffness K_p (diagonal as a list)",
    ),
    "lambda": Param("number", positive=True, doc="log-cosh steepness lambda, 1/m (logcosh only)"),
    "Cd": Param(
        "matrix",
        dims="n n",
        default=REQUIRED,
        unit="N m s/rad",
        positive=True,
        search=(0.01, 10.0),
        doc="joint damping C_d",
    ),
    "gravity_compensation": Param("bool", default=True, doc="add N(q) (001 eq 3.1)"),
    "gyro_gain": Param(
        "number", default=0.0, search=(0.0, 500.0), doc="gyroscopic gain k_p^g of (3.13); 0: none"
    ),
    "field": Param("str", default="none", choices=FIELDS, doc="desired velocity field (path)"),
    "start": _setting("vector", dims="m", doc="line field: start x(t0) in task coordinates"),
    "start_q": _setting("vector", dims="n", doc="line field: start x(start_q) (joints, rad)"),
    "rho": _setting("number", default=100.0, positive=True, doc="line field sharpness rho (3.14)"),
    "centre": _setting("vector", dims="m", doc="circle/ellipse centre, m"),
    "radius": _setting("number", positive=True, doc="circle radius r, m (3.17)"),
    "semi_axes": _setting("vector", dims="m", positive=True, doc="ellipse semi-axes (a, b), m"),
    "angle": _setting("number", default=0.0, doc="ellipse: angle of the a-axis, rad"),
    "alpha": _setting("number", default=100.0, doc="circle/ellipse attraction alpha (3.17)"),
    "beta": _setting("number", default=5.0, doc="circle/ellipse circulation beta, > 0 CCW (3.17)"),
    "orientation": Param(
        "str",
        default="none",
        choices=ORIENTATIONS,
        doc="position3d: also the tool's orientation, full (001 eq 4.9) or one axis (4.23)",
    ),
    "target_rpy": _setting(
        "vector", dims="3", doc="full: Rbar as roll, pitch, yaw, rad (Rz(y) Ry(p) Rx(r))"
    ),
    "target_rotation": _setting(
        "matrix", dims="3 3", doc="full: Rbar as a 3x3 rotation matrix (list of rows)"
    ),
    "Ko": Param(
        "matrix", dims="3 3", doc="full: orientation stiffness K_o of (4.9), default [1, 1, 1]"
    ),
    "target_axis": _setting(
        "vector", dims="3", doc="axis: abar, the world direction of the body axis"
    ),
    "body_axis": Param(
        "str", default="z", choices=tuple(BODY_AXES), doc="axis: the tool axis, x n, y s, z a"
    ),
    "gamma": Param("number", positive=True, doc="axis: gamma of gamma/2 (1 - abar^T a) (4.23), 1"),
    "orientation_gyro_gain": Param(
        "number", default=0.0, doc="k_o^g of F_o = k w x (wbar x w) (4.14); 0: none"
    ),
}
