"""One closed-loop simulation of a scenario (kinds ``simulation`` and ``sampled``)."""

import time
from typing import Any

import numpy as np

from ...errors import SimulationDiverged
from ...progress import Progress, SilentProgress
from .._spec import Scenario
from .._types import family_of
from ._build import Setup, build, saturation_warnings


def header(scn: Scenario, setup: Setup) -> str:
    """One line: the scenario, the law, the robot and the run's settings."""
    sim = scn.data["simulation"]
    step = f"dt = {sim['dt']:g} s" if sim["mode"] == "continuous" else f"{sim['rate']:g} Hz"
    return (
        f"{scn.name}: {setup.controller.law} on {scn.robot.name}, "
        f"{sim['duration']:g} s {sim['mode']} ({sim['solver']}, {step})"
    )


def check_saturation(setup: Setup, progress: Progress) -> list[str]:
    """The saturation-bound warnings of a saturated law (000 eq 5.7), reported."""
    if setup.controller_type.saturated_gain is None:
        return []
    warns = progress.stage(
        "checking alpha against the saturation bound", lambda: saturation_warnings(setup)
    )
    for w in warns:
        progress.say(f"warning: {w}")
    return warns


def saturation_checks(labels: list[str], setups: list[Setup], progress: Progress) -> list[str]:
    """The saturation-bound warnings of a sweep's members (``[label] ...``), as one phase."""
    if not any(s.controller_type.saturated_gain is not None for s in setups):
        return []

    def work() -> list[str]:
        return [
            f"[{label}] {w}" if label else w
            for label, s in zip(labels, setups)
            for w in check_saturation(s, SilentProgress())
        ]

    return progress.stage("checking alpha against the saturation bound", work)


#: the keys of a task-space law's record that are peaks over the run (read on the dense grid)
REPORT_PEAKS = (
    "max_path_deviation_m",
    "max_abs_torque",
    "max_orientation_error_deg",
    "max_line_deviation_m",
    "max_orientation_potential",
    "rpy_at_max_potential_deg",
    "max_tilt_deg",
    "theta_min_deg",
    "theta_max_deg",
    "max_path_deviation_of_radius",
    "torque_peak_time_s",
)


#: the peak keys that are maxima (the others: a minimum, the pose or time at a peak)
MAX_KEYS = (
    "max_abs_error",
    "max_abs_u",
    "max_abs_u_applied",
    "max_abs_torque",
    "max_path_deviation_m",
    "max_line_deviation_m",
    "max_orientation_error_deg",
    "max_tilt_deg",
)


def _at_least(fine, grid):
    """``fine`` raised to ``grid`` where it is below (numbers, lists, dicts of lists; None
    stays None)."""
    if isinstance(fine, dict):
        return {k: _at_least(v, grid.get(k)) for k, v in fine.items()}
    if isinstance(fine, list):
        return [_at_least(a, b) for a, b in zip(fine, grid)]
    if fine is None or grid is None or not (fine == fine) or not (grid == grid):
        return fine
    return max(float(fine), float(grid))


def dense_of(setup: Setup | None, trajectory):
    """The run on the dense grid (:func:`armctl.sim.dense_trajectory`) where its saved
    samples are a continuous fixed-step run's steps; else None."""
    if setup is None or setup.peak_refine < 2:
        return None
    sim = setup.sim
    if sim.get("mode", "continuous") != "continuous" or sim.get("adaptive", False):
        return None
    if int(sim.get("save_every", 1)) != 1:
        return None
    from ...sim import dense_trajectory

    return dense_trajectory(
        setup.plant,
        setup.controller,
        setup.reference,
        trajectory,
        dt=float(sim["dt"]),
        refine=setup.peak_refine,
    )


def peak_record(scn: Scenario, dense) -> dict[str, Any]:
    """The peak metrics of a run (torques, errors, path deviations) on its dense grid."""
    from ...analysis import (
        DEFAULT_WINDOWS,
        excursion,
        max_abs_error,
        max_abs_input,
        overshoot,
        overshoot_time,
        window_label,
    )

    away, away_at = excursion(dense)
    out: dict[str, Any] = {
        "max_abs_error": {
            window_label(a, b): max_abs_error(dense, a, b).tolist() for a, b in DEFAULT_WINDOWS
        },
        "overshoot": overshoot(dense).tolist(),
        "overshoot_relative": overshoot(dense, relative=True).tolist(),
        "overshoot_time": overshoot_time(dense).tolist(),
        "excursion": away.tolist(),
        "excursion_time": away_at.tolist(),
        "max_abs_u": max_abs_input(dense).tolist(),
        "max_abs_u_applied": max_abs_input(dense, applied=True).tolist(),
    }
    family = family_of(scn.controller_type)
    if family is not None:
        fine = family.report(scn.model, scn.data["controller"], dense)
        out.update({k: fine[k] for k in REPORT_PEAKS if k in fine})
    return out


def run_record(
    scn: Scenario, trajectory, status: str = "completed", setup: Setup | None = None
) -> dict[str, Any]:
    """The metrics of one simulated run: the joint-tracking summary, the law's own
    metrics (its law's ``report`` family), and what the run was.

    A law without a storage function gets its run's ``energy`` flows instead of a
    passivity verdict (:func:`energy_flows_of`).

    With the run's ``setup`` (a continuous fixed-step run), the peaks (max |u|, max |e|,
    overshoot, path deviation, orientation error, ...) are read on the dense grid of
    :func:`armctl.sim.dense_trajectory` (``peak_step_s`` says its spacing; the saved grid's
    max |u| stays as ``max_abs_u_saved``); means and integrals stay on the saved grid.
    """
    from ...analysis import summary

    d = scn.data
    record: dict[str, Any] = {"status": status, **summary(trajectory)}
    family = family_of(scn.controller_type)
    if family is not None:
        record.update(family.report(scn.model, d["controller"], trajectory))
    dense = dense_of(setup, trajectory) if status == "completed" else None
    step = np.diff(np.asarray(trajectory.t, dtype=float)[:2])
    if dense is not None:
        record["max_abs_u_saved"] = record["max_abs_u"]
        fine = peak_record(scn, dense)
        # the saved samples are on the dense grid too; the torque there is evaluated again,
        # so a maximum is kept at least the saved grid's (no round-off below it)
        for key in MAX_KEYS:
            if key in fine and key in record:
                fine[key] = _at_least(fine[key], record[key])
        record.update(fine)
        step = np.diff(np.asarray(dense.t, dtype=float)[:2])
    record["peak_step_s"] = float(step[0]) if step.size else float("nan")
    flows = energy_flows_of(setup, trajectory, dense) if status == "completed" else None
    if flows is not None:
        record["energy"] = flows
    return record


def energy_flows_of(setup: Setup | None, trajectory, dense=None) -> dict[str, Any] | None:
    """The energy flows (:func:`armctl.sim.energy_flows`) of a run whose law has no storage
    function, on the dense grid where there is one; None for a law with one (its storage
    is monitored instead) or without the run's setup."""
    V = np.asarray(trajectory.lyapunov, dtype=float)
    if setup is None or V.size < 2 or np.all(np.isfinite(V)):
        return None
    from ...sim import energy_flows

    sim = setup.sim
    if sim.get("mode") == "sampled":
        if int(sim.get("save_every", 1)) != 1:
            return None  # the holds are not all saved: their work cannot be told
        hold = (str(sim["solver"]), int(sim["substeps"]))
        return energy_flows(trajectory, setup.plant, hold=hold).record()["run"]
    run = dense if dense is not None else trajectory
    return energy_flows(run, setup.plant).record()["run"]


#: the keys of a diverged sweep member's record that keep their values (all others: None)
DIVERGED_KEEP = ("label", "status", "error", "diverged_at", "samples_kept")


def _void(x):
    """``x`` with every number and flag replaced by None (lists and dicts kept)."""
    if isinstance(x, dict):
        return {k: _void(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_void(v) for v in x]
    return None


def diverged_message(t: float, kept: int, margin: float = 1.0) -> str:
    """The line of :class:`~armctl.errors.SimulationDiverged`, as :func:`armctl.sim.simulate`
    words it."""
    kept_text = (
        "1 sample up to then is kept" if kept == 1 else f"{kept} samples up to then are kept"
    )
    return (
        f"the run diverged at t = {t:.4g} s (NaN/Inf or a joint more than {margin} rad, or m, "
        f"beyond its limits); {kept_text}"
    )


def diverged_record(scn: Scenario, partial, diverged_at: float, message: str) -> dict[str, Any]:
    """The record of a sweep member that diverged: ``status: "diverged"``, when and why,
    and every metric None: the finite part's numbers are not the run's, and a member that
    diverged must not rank among the others (its arrays, the finite part, are kept)."""
    record = _void(run_record(scn, partial, "diverged"))
    record.update(status="diverged", error=message, diverged_at=float(diverged_at),
                  samples_kept=len(partial))  # fmt: skip
    return record


def torque_warnings(scn: Scenario, setup: Setup, record: dict[str, Any]) -> list[str]:
    """A warning when the commanded torque exceeds the limits of an unsaturated plant."""
    limits = np.asarray(setup.plant.robot.torque_limits, dtype=float)
    over = [i for i, u in enumerate(record["max_abs_u"]) if u > limits[i]]
    if not over or scn.data["plant"]["saturate"]:
        return []
    joints = ", ".join(f"u{i + 1} {record['max_abs_u'][i]:.3g} > {limits[i]:.3g}" for i in over)
    return [
        f"the commanded torque exceeds the torque limits ({joints} N m); "
        "the plant applies it in full ([plant] saturate = false)"
    ]


def _size(sim: dict[str, Any]) -> str:
    """`` (2,000,000 rk4 steps; progress on a terminal)`` for a long run, else ``""``."""
    from ...sim import PROGRESS_STEPS

    if sim.get("mode", "continuous") == "continuous":
        steps = sim["t1"] / sim["dt"]
    else:
        steps = sim["t1"] * sim["rate"] * sim["substeps"]
    if steps < PROGRESS_STEPS:
        return ""
    more = "" if sim.get("adaptive") else "; the time reached shows on a terminal"
    return f" ({steps:,.0f} {sim['solver']} steps{more})"


def run_simulation(scn: Scenario, progress: Progress):
    """Build and simulate one scenario; a :class:`~armctl.scenario.SimulationResult`.

    A run that diverges keeps its finite part: the result's status is ``"diverged"`` and
    :meth:`~armctl.scenario.Result.check` raises :class:`~armctl.errors.SimulationDiverged`.
    """
    from ... import __version__
    from ...sim import simulate
    from .._results._result import SimulationResult

    setup = progress.timed("the model", lambda: build(scn))
    progress.say(header(scn, setup))
    warns = check_saturation(setup, progress)
    diverged: SimulationDiverged | None = None

    total = float(setup.sim["t1"])

    def work():
        return simulate(setup.plant, setup.controller, setup.reference, setup.q0, setup.qd0,
                        progress=lambda t: progress.advance(t, total, "s"), **setup.sim)  # fmt: skip

    t0 = time.perf_counter()
    try:
        traj = progress.stage(f"compiling and running{_size(setup.sim)}", work)
        wall = time.perf_counter() - t0
    except SimulationDiverged as err:
        if err.partial is None:
            raise
        diverged, traj, wall = err, err.partial, float("nan")
    status = "completed" if diverged is None else "diverged"
    metrics = progress.timed("the metrics", lambda: run_record(scn, traj, status, setup))
    over = torque_warnings(scn, setup, metrics) if diverged is None else []
    for w in over:
        progress.say(f"warning: {w}")
    warns = warns + over
    record = {
        "scenario_name": scn.name,
        "scenario_file": str(scn.path) if scn.path else None,
        "kind": scn.kind,
        "status": status,
        "diverged_at": float(np.asarray(traj.diverged_at)),
        "robot": scn.robot.name,
        "law": setup.controller.law,
        "joints": scn.robot.n,
        **{k: v for k, v in metrics.items() if k != "status"},
        "warnings": warns,
        "wall_time_s": wall,
        "armctl_version": __version__,
        "scenario": scn.data,
    }
    return SimulationResult(
        scenario=scn,
        metrics=record,
        arrays=traj.arrays(),
        trajectory=traj,
        setup=setup,
        reason=None if diverged is None else str(diverged),
    )
