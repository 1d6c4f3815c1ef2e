"""An experiment scenario (``[simulation] mode = "experiment"``) through the hardware loop.

The run goes through :func:`armctl.hardware.run_loop` -- the code that would drive the
real arm -- against the simulated PERA.  The record holds the summary metrics of the
measured run, Table 5.1's quantities, the loop's timing and the safety layer's faults; the
arrays add the counts, arm angles and timing per period.  A sweep runs its members one
after another, each saved as it finishes.
"""

import time
from pathlib import Path
from typing import Any

import numpy as np

from ...progress import Progress
from .._spec import Scenario
from ._build import build
from ._hardware import run_experiment
from ._members import MemberStore, run_members


def table_window(setup, duration: float) -> tuple[float, float]:
    """Table 5.1's window: from the last phase switch (x_c reset) to the end, s."""
    from ...control import reset_times

    switches = reset_times(setup.controller, setup.reference)
    return (max(switches) if switches else 0.0), duration


def run_one(scn: Scenario, progress: Progress | None = None) -> dict[str, Any]:
    """Build and run one experiment scenario: its record, arrays, measured trajectory,
    :class:`~armctl.hardware.LoopResult` and actuation chain."""
    from ...analysis import OSCILLATION_SETTLE, input_oscillation, summary, table_5_1

    setup = build(scn)
    sim = scn.data["simulation"]
    t0 = time.perf_counter()
    duration = float(sim["duration"])
    on_time = None if progress is None else (lambda t: progress.advance(t, duration, "s"))
    res, backend = run_experiment(scn, setup, on_time)
    wall = time.perf_counter() - t0
    if res.interrupted and res.t.size < 2:
        raise KeyboardInterrupt  # nothing worth keeping
    traj = res.trajectory(scn.model, setup.reference, backend.chain)
    record: dict[str, Any] = {
        "law": res.law,
        "mode": res.mode,
        "status": (
            f"interrupted at t = {res.t[-1]:g} s"
            if res.interrupted
            else "completed"
            if res.mode == "run"
            else f"stopped by the safety layer ({res.mode})"
        ),
        "interrupted": res.interrupted,
        **summary(traj),
        "timing": res.timing(),
        "faults": [
            {"t": f.t, "kind": f.kind, "detail": f.detail}
            for f in res.faults
            if f.kind != "deadline_miss"
        ],
        "deadline_misses": int(res.missed.sum()),
        "encoder_offset_rad": np.asarray(backend.offset).tolist(),
        "wall_time_s": wall,
    }
    q_true = np.asarray(backend.q)  # the simulated arm's true final angles (not measurable)
    record["true_final_q"] = q_true.tolist()
    if setup.reference is not None:
        q_d = np.asarray(setup.reference.sample(res.t[-1] + 1.0 / sim["rate"]).q)
        record["true_final_error_rad"] = (q_true - q_d).tolist()
    if setup.reference is None:  # e.g. gravity compensation (5.10): the arm should stay put
        record["drift_rad"] = np.max(np.abs(res.q - res.q[0]), axis=0).tolist()
    else:
        window = table_window(setup, float(sim["duration"]))
        if res.t.size and window[0] < res.t[-1]:
            record["table_5_1"] = table_5_1(
                res, scn.model, setup.reference, backend.chain, window=window
            )
            settled = (window[0] + OSCILLATION_SETTLE, window[1])
            record["input_oscillation"] = input_oscillation(res.t, res.u, settled)
        else:  # the run ended before the window opens: keep the run, say why the row is missing
            record["table_5_1"] = None
            record["table_5_1_missing"] = (
                f"the run ends at {float(res.t[-1]) if res.t.size else 0.0:g} s, before "
                f"Table 5.1's window ({window[0]:g}, {window[1]:g}] s opens"
            )
    arrays = {
        **traj.arrays(),
        "counts": res.counts,
        "q_arm": res.q_arm,
        "period": res.period,
        "compute": res.compute,
        "missed": res.missed,
    }
    return {"record": record, "arrays": arrays, "traj": traj, "result": res, "chain": backend.chain}


def run_experiment_scenario(
    scn: Scenario, progress: Progress, *, out: Path | None = None, resume: bool = False
):
    """An experiment scenario (or a sweep of them); an
    :class:`~armctl.scenario.ExperimentResult` or a :class:`~armctl.scenario.SweepResult`."""
    from ... import __version__
    from .._results._result import ExperimentResult, SweepResult

    d = scn.data
    members = list(zip(scn.labels, scn.members)) if scn.members else [("", scn)]
    sim = d["simulation"]
    progress.say(
        f"{scn.name}: experiment through the {sim['rate']:g} Hz hardware loop against the "
        f"simulated PERA, {sim['duration']:g} s" + (f", {len(members)} runs" if scn.members else "")
    )
    from ._run_simulation import saturation_checks

    # the saturation bound (5.7), as a simulation checks it (laws with an alpha)
    labels = [label for label, _ in members]
    warns = saturation_checks(labels, [build(m) for _, m in members], progress)
    for w in warns:
        progress.say(f"warning: {w}")
    held: dict[int, dict] = {}

    def one(i: int):
        res = run_one(members[i][1], progress)
        held[i] = res
        return res["record"], res["arrays"]

    base: dict[str, Any] = {
        "scenario_name": scn.name,
        "scenario_file": str(scn.path) if scn.path else None,
        "kind": scn.kind,
        "robot": scn.robot.name,
        "model": scn.model.name,
        "joints": scn.robot.n,
        "warnings": warns,
        "armctl_version": __version__,
        "scenario": d,
    }
    if not scn.members:
        progress.stage("compiling and running", lambda: one(0))
        last = held[0]
        return ExperimentResult(
            scenario=scn,
            metrics={**base, **last["record"]},
            arrays=last["arrays"],
            trajectory=last["traj"],
            loop=last["result"],
            chain=last["chain"],
        )
    store = MemberStore(out, resume, labels, [m.data for _, m in members])
    outcome = progress.stage(
        f"{len(members)} runs one by one", lambda: run_members(store, one, progress.say)
    )
    complete = not (outcome["failed"] or outcome["not_run"] or outcome["stopped"])
    record = {
        **base,
        "status": "completed" if complete else "incomplete",
        "sweep": d["sweep"],
        "runs": outcome["records"],
        "not_run": outcome["not_run"],
    }
    from ._sweep import trajectory_from_arrays

    done = tuple(sorted(outcome["arrays"]))
    trajs = tuple(
        held[i]["traj"] if i in held else trajectory_from_arrays(_traj_part(outcome["arrays"][i]))
        for i in done
    )
    arrays = {f"run{i}_{k}": v for i in done for k, v in outcome["arrays"][i].items()}
    return SweepResult(
        scenario=scn,
        metrics=record,
        arrays=arrays,
        trajectories=trajs,
        done=done,
        outcome=outcome,
        out=out,
    )


def _traj_part(arrays: dict) -> dict:
    """The Trajectory arrays of an experiment member's saved arrays (without the loop's)."""
    from ...sim import TRAJECTORY_ARRAYS

    return {k: v for k, v in arrays.items() if k in TRAJECTORY_ARRAYS}
