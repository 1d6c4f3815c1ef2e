"""What a ``transpose_jacobian`` table declares, read once for the law, its metrics and its
figures: the task coordinates, the velocity field (the path) and the orientation target.
"""

from typing import Any

import jax.numpy as jnp
import numpy as np

from ...control import BODY_AXES, PlanarPose, PlanarPosition, Position3D, rpy_matrix
from ...errors import GainError, InputError
from ...references import circle_field, ellipse_field, rectilinear_field
from ._registry import Table, matrix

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


def controller_field(model, c: Table):
    """The velocity field a ``transpose_jacobian`` table declares (also with gyro_gain = 0)."""
    if c["field"] == "none":
        return None
    task = _task(c)
    return _field(model, c, task, task.dim)


#: Appendix A: the direction-error band is read after this time (001 Table A.1), s.
BAND_AFTER = 20.0
