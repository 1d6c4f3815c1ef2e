"""What an animation of a run shows, from a result in memory or a saved results folder.

A closed-loop run (simulation, sampled, experiment, a sweep's member) is the arm over
time (:func:`armctl.plotting.animate_arm`) with its desired path: the end-effector path
of the joint reference q_d(t) (000 §5.2, the red line of Figure 5.5), or for the
transpose-Jacobian law (001 eq 3.1) the curve of its declared field, or without one the
straight line from the start to the target (the path its gyroscopic force (3.13) would
enforce), and the field itself when the law uses it (``gyro_gain`` not 0).  A drawing run
is its canvas, ink and pen (:func:`armctl.plotting.animate_drawing`).

A saved folder (``armctl run --out``) holds what is needed: ``metrics.json`` echoes the
resolved scenario (the robot, the controller's table), ``trajectory.npz`` or
``drawing.npz`` the samples; nothing is simulated again.
"""

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import InputError
from .._schema import Source

#: points of a declared curve drawn as the desired path
CURVE_POINTS = 400
#: the ink's colour per drawing method, as in the still pictures of :mod:`armctl.drawing`
METHOD_COLOURS = {"plain": "tab:blue", "heuristic": "tab:red", "force": "tab:green"}


def trajectory_parts(data: dict[str, Any], model, traj) -> dict[str, Any]:
    """The keywords of :func:`armctl.plotting.animate_arm` that a run's scenario table
    ``data`` declares: ``desired`` (or ``desired_q``), ``field``, ``target``."""
    from .._types._task_space import controller_field

    c = data["controller"]
    ee = np.asarray(traj.ee)
    if c["type"] == "transpose_jacobian":
        m = 3 if c["task"] == "position3d" else 2
        target = np.asarray(c["target"], dtype=float)[:m]
        field = controller_field(model, c)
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


# ---------------------------------------------------------------- a saved results folder


def _read_json(file: Path) -> dict:
    try:
        record = json.loads(file.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise InputError(f"{file}: not a readable metrics.json ({err})") from None
    if not isinstance(record, dict):
        raise InputError(f"{file}: not a run's metrics.json (not a table)")
    return record


def _read_npz(file: Path) -> dict[str, np.ndarray]:
    import zipfile

    if not file.is_file():
        raise InputError(f"{file.parent}: no {file.name} beside metrics.json (saved without data?)")
    try:
        with np.load(file) as z:
            return {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as err:
        raise InputError(f"{file}: not a readable data file ({err})") from None


def read_saved(folder: Path) -> tuple[dict, dict, str]:
    """(record, scenario table, name) of the run saved in ``folder``; one error for a folder
    that is not one run's (a sweep's folder: its members are)."""
    folder = Path(folder)
    record = _read_json(folder / "metrics.json")
    if (folder / "members").is_dir() and "member_scenario" not in record:
        raise InputError(
            f"{folder} holds a sweep: animate one member's folder, e.g. {folder / 'members' / '000'}"
        )
    data = record.get("member_scenario", record.get("scenario"))
    if not isinstance(data, dict) or "robot" not in data:
        raise InputError(f"{folder / 'metrics.json'}: no scenario table in it (not a run's record)")
    name = str(record.get("scenario_name") or record.get("label") or folder.name)
    return record, data, name


def animate_saved(
    folder: Path, path, *, method: str | None = None, offset_mm: float | None = None, **knobs
) -> Path:
    """The animation of the run saved in ``folder`` (``armctl run --out``; a sweep's member
    folder ``members/NNN``) written to ``path``."""
    folder = Path(folder)
    record, data, name = read_saved(folder)
    if "shape" in data:
        return _saved_drawing(folder, record, data, name, path, method, offset_mm, knobs)
    if method is not None or offset_mm is not None:
        raise InputError("--method and --offset choose a drawing's run; this run is not a drawing")
    robot, model = _robots(data, record, name)
    arrays = _read_npz(folder / "trajectory.npz")
    from ...sim import TRAJECTORY_ARRAYS
    from .._run._sweep import trajectory_from_arrays

    traj = trajectory_from_arrays({k: v for k, v in arrays.items() if k in TRAJECTORY_ARRAYS})
    experiment = data["simulation"]["mode"] == "experiment"
    law = record.get("law", data["controller"]["type"])
    return animate_trajectory(
        data, model if experiment else robot, model, traj, path, title=f"{name}: {law}", **knobs
    )


def _robots(data: dict, record: dict, name: str):
    """The plant's and the model's robots of a saved scenario table (already resolved)."""
    from .._spec._loader import check_robot

    file = record.get("scenario_file")
    base = Path(file).parent if file else None
    return check_robot(copy.deepcopy(data), base, Source(file=str(file or name)), True)


def _saved_drawing(folder, record, data, name, path, method, offset_mm, knobs) -> Path:
    from .._spec._drawing import build_shape

    runs = record.get("runs") or []
    i = pick_run(runs, method, offset_mm)
    rec = runs[i]
    arrays = _read_npz(folder / "drawing.npz")
    label = rec["label"]
    try:
        t, tip, fn = (arrays[f"{label}/{k}"] for k in ("t", "tip", "normal_force"))
    except KeyError:
        raise InputError(f"{folder / 'drawing.npz'}: no samples of the run '{label}'") from None
    shape = build_shape(data, data["robot"]["name"])
    curve = np.asarray(shape.points(2000))
    off = rec["canvas_offset_m"] * 1e3
    return animate_drawing_run(
        t, tip, fn, shape.canvas, curve, path,
        threshold=float(data["marker"]["ink_threshold"]),
        canvas_from=float(rec["window_s"][0]),
        method=rec["method"],
        title=f"{name}: {rec['method']}, canvas {off:+.1f} mm",
        **knobs,
    )  # fmt: skip
