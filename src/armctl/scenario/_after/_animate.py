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

import numpy as np

from ...errors import InputError
from .._results._animation import animate_drawing_run, animate_trajectory, pick_run
from .._schema import Source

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


def saved_kind(record: dict, data: dict) -> str:
    """The kind of a saved run: its record's, or (an older record) its table's."""
    from ..._catalogue import raw_kind

    kind = record.get("kind")
    return kind if isinstance(kind, str) else raw_kind(data)


def animate_saved(
    folder: Path, path, *, method: str | None = None, offset_mm: float | None = None, **knobs
) -> Path:
    """The animation of the run saved in ``folder`` (``armctl run --out``; a sweep's member
    folder ``members/NNN``) written to ``path``."""
    folder = Path(folder)
    record, data, name = read_saved(folder)
    if saved_kind(record, data) == "drawing":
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
    from .._spec import check_robot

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
