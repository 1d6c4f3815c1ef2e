"""What an animation of a run shows (a result animates itself with these; so does a saved
results folder, :mod:`armctl.scenario._after._animate`).

A closed-loop run (simulation, sampled, experiment, a sweep's member) is the arm over
time (:func:`armctl.plotting.animate_arm`) with its desired path: the end-effector path
of the joint reference q_d(t) (000 §5.2, the red line of Figure 5.5), or for the
transpose-Jacobian law (001 eq 3.1) the curve of its declared field, or without one the
straight line from the start to the target (the path its gyroscopic force (3.13) would
enforce), and the field itself when the law uses it (``gyro_gain`` not 0).  A drawing run
is its canvas, ink and pen (:func:`armctl.plotting.animate_drawing`).
"""

from pathlib import Path
from typing import Any

import numpy as np

from ...errors import InputError

#: points of a declared curve drawn as the desired path
CURVE_POINTS = 400
#: the ink's colour per drawing method, as in the still pictures of :mod:`armctl.drawing`
METHOD_COLOURS = {"plain": "tab:blue", "heuristic": "tab:red", "force": "tab:green"}


def trajectory_parts(data: dict[str, Any], model, traj) -> dict[str, Any]:
    """The keywords of :func:`armctl.plotting.animate_arm` that a run's scenario table
    ``data`` declares: ``desired`` (or ``desired_q``), ``field``, ``target``."""
    from ...control import task_field

    c = data["controller"]
    ee = np.asarray(traj.ee)
    if c["type"] == "transpose_jacobian":
        m = 3 if c["task"] == "position3d" else 2
        target = np.asarray(c["target"], dtype=float)[:m]
        field = task_field(model, c)
        if field is None:
            desired = np.stack([ee[0, :m], target])
        else:
            desired = np.asarray(field.curve(CURVE_POINTS))[:, :m]
        used = field if field is not None and float(c["gyro_gain"]) != 0.0 else None
        return {"desired": desired, "field": used if m == 2 else None, "target": target}
    q_ref = np.asarray(traj.q_ref)
    if q_ref.size and np.all(np.isfinite(q_ref)):
        return {"desired_q": q_ref}
    return {}


def animate_trajectory(
    data: dict[str, Any], robot, model, traj, path, *, title: str = "", **knobs
) -> Path:
    """The animation of one closed-loop run ``traj`` of ``robot`` (its scenario table
    ``data``, its controller's model ``model``) written to ``path``."""
    from ...plotting import animate_arm

    if traj is None or len(traj) < 2:
        raise InputError(f"{title or 'the run'}: fewer than two samples, nothing to animate")
    return animate_arm(
        robot,
        np.asarray(traj.t),
        np.asarray(traj.q),
        path,
        ee=np.asarray(traj.ee),
        title=title,
        **trajectory_parts(data, model, traj),
        **knobs,
    )


def pick_run(records: list[dict], method: str | None, offset_mm: float | None) -> int:
    """The index of the drawing run with ``method`` and canvas offset ``offset_mm`` (mm;
    either may be None: the first run's); one error naming the runs there are."""
    for i, r in enumerate(records):
        if method is not None and r["method"] != method:
            continue
        if offset_mm is not None and abs(r["canvas_offset_m"] * 1e3 - offset_mm) > 1e-6:
            continue
        return i
    there = ", ".join(f"{r['method']} at {r['canvas_offset_m'] * 1e3:+g} mm" for r in records)
    asked = " at ".join(
        x for x in (method, None if offset_mm is None else f"{offset_mm:+g} mm") if x
    )
    raise InputError(f"no drawing run {asked}; the runs are: {there}")


def animate_drawing_run(
    t, tip, normal_force, frame, curve, path, *, threshold: float, canvas_from: float,
    method: str, title: str = "", **knobs
) -> Path:  # fmt: skip
    """The animation of one drawing run: tip positions ``tip`` (k, 3, world, m) and normal
    forces (N) at ``t``, the ink laid in the canvas plane ``frame`` (a
    :class:`~armctl.references.CanvasFrame`, 000 §5.3.5) where the force is above
    ``threshold`` N; the desired ``curve`` (m, 2; m); the board there from ``canvas_from`` s."""
    from ...contact import Canvas, deposit
    from ...plotting import animate_drawing

    ink = deposit(Canvas(frame=frame), t, tip, normal_force, threshold)
    colour = METHOD_COLOURS.get(method, "k")
    return animate_drawing(
        ink, curve, path, canvas_from=canvas_from, colour=colour, title=title, **knobs
    )
