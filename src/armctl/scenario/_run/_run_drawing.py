"""A drawing scenario: the arm draws a shape on a canvas, once per method and offset.

Every (canvas offset, method) pair of the scenario's ``[drawing]`` table is one run of
:func:`armctl.drawing.run_drawing`; runs of one structure share one vmapped compilation
(:func:`armctl.drawing.run_batch`).  The record holds the fit and, per run, the drawing
metrics (drawn share, coverage within 1 cm, Chamfer distance, contact force).
"""

from typing import Any

import numpy as np

from ...errors import SimulationDiverged
from ...progress import Progress
from .._spec import Scenario
from .._spec._drawing import scenario_runs


def run_label(method: str, offset: float, several_offsets: bool) -> str:
    """``"force"``, or ``"force_+4.0mm"`` when the scenario compares canvas offsets."""
    return f"{method}_{offset * 1e3:+.1f}mm" if several_offsets else method


def run_drawing_scenario(scn: Scenario, progress: Progress):
    """Run every method and offset of a drawing scenario; a
    :class:`~armctl.scenario.DrawingResult`."""
    from ... import __version__
    from ...drawing import evaluate, run_batch, run_drawing
    from .._results._result import DrawingResult

    where = scn.path.name if scn.path else scn.name
    d = scn.data
    from ...drawing import INVERSE_FREE_METHODS

    if all(m in INVERSE_FREE_METHODS for m in d["drawing"]["methods"]):
        progress.say(f"{scn.name}: the shape's curve field (no inverse kinematics)")
        stage = "curve field"
    else:
        progress.say(f"{scn.name}: inverse kinematics and the joint reference fit")
        stage = "inverse kinematics and fit"
    task, runs = progress.stage(stage, lambda: scenario_runs(scn))
    several = len({off for _, off, _ in runs}) > 1
    first = runs[0][2]
    progress.say(
        f"{len(runs)} run(s) of {first.duration:g} s at {first.rate:g} Hz "
        "(compiling the first takes a while)"
    )
    setups = [s for _, _, s in runs]
    try:
        done = progress.stage(
            "compiling and running",
            lambda: run_batch(setups) if len(setups) > 1 else [run_drawing(setups[0])],
        )
    except SimulationDiverged as err:
        raise SimulationDiverged(f"{where}: {err}") from None
    records: list[dict[str, Any]] = []
    arrays: dict[str, np.ndarray] = {}
    for (method, off, _), run in zip(runs, done):
        label = run_label(method, off, several)
        records.append(
            {"label": label, "method": method, "canvas_offset_m": off, **evaluate(run, task)}
        )
        arrays.update({f"{label}/{k}": v for k, v in run.arrays.items()})
    fit = task.fit
    record = {
        "scenario_name": scn.name,
        "scenario_file": str(scn.path) if scn.path else None,
        "kind": scn.kind,
        "status": "completed",
        "name": scn.name,
        "robot": task.robot_name,
        "shape": task.shape_name,
        "fit": task.notes.get("fit"),
        "fit_cartesian_max_m": None if fit is None else fit.cartesian_max,
        "fit_cartesian_rms_m": None if fit is None else fit.cartesian_rms,
        "ik_max_residual_m": None if fit is None else fit.ik.max_residual,
        "runs": records,
        "armctl_version": __version__,
        "scenario": d,
    }
    return DrawingResult(
        scenario=scn,
        metrics=record,
        arrays=arrays,
        task=task,
        runs=tuple((m, float(off), run) for (m, off, _), run in zip(runs, done)),
    )
