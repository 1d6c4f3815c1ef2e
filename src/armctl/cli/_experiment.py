"""``armctl run`` of an experiment scenario (``[simulation] mode = "experiment"``).

The run goes through :func:`armctl.hardware.run_loop` -- the code that would drive the
real arm -- against the simulated PERA.  Results: ``metrics.json`` (the summary metrics
of the measured run, Table 5.1's quantities, loop timing, the safety layer's faults),
``trajectory.npz`` (the measured run plus counts, arm angles and timing per period) and the
figures (positions, errors, torques, counts).  A sweep runs its members one after another.
"""

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import SafetyStop, SweepIncomplete


def run_one(scn, progress=None) -> dict[str, Any]:
    """Build and run one experiment scenario; returns the record pieces and arrays."""
    from ..analysis import summary, table_5_1
    from ..control._base import reset_times
    from ..scenario import build
    from ..scenario._experiment import run_experiment

    setup = build(scn)
    sim = scn.data["simulation"]
    t0 = time.perf_counter()
    res, backend = run_experiment(scn, setup)
    wall = time.perf_counter() - t0
    if res.interrupted and res.t.size < 2:
        raise KeyboardInterrupt  # nothing worth keeping
    traj = res.trajectory(scn.model, setup.reference, backend.chain)
    switches = reset_times(setup.controller, setup.reference)
    start = max(switches) if switches else 0.0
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
        record["table_5_1"] = table_5_1(
            res, scn.model, setup.reference, backend.chain, window=(start, sim["duration"])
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


def cmd_run_experiment(args: argparse.Namespace, scn, out: Path, progress) -> int:
    """``armctl run`` for an experiment scenario (or a sweep of them)."""
    from .. import __version__
    from .run import RESULT_FILES, _atomic_write, _make_out, _write_json

    _make_out(out)
    d = scn.data
    members = list(zip(scn.labels, scn.members)) if scn.members else [("", scn)]
    sim = d["simulation"]
    progress.say(
        f"{scn.name}: experiment through the {sim['rate']:g} Hz hardware loop against the "
        f"simulated PERA, {sim['duration']:g} s" + (f", {len(members)} runs" if scn.members else "")
    )
    from ._members import MemberStore, outcome_line, run_members

    held: dict[int, dict] = {}

    def one(i: int):
        label, member = members[i]
        res, _ = progress.wait(
            f"run {label}" if label else "compiling and running", lambda: run_one(member)
        )
        held[i] = res
        return res["record"], res["arrays"]

    if scn.members:
        outcome = run_members(
            [lab for lab, _ in members],
            [m.data for _, m in members],
            one,
            MemberStore(out, args.resume),
            progress.say,
        )
        runs = outcome["records"]
        arrays = {
            f"run{i}_{k}": v for i, arr in sorted(outcome["arrays"].items()) for k, v in arr.items()
        }
    else:
        rec, arrays = one(0)
        runs = [rec]
        outcome = {"failed": {}, "not_run": [], "interrupted": False}
    last = held[max(held)] if held else None
    record: dict[str, Any] = {
        "scenario_name": scn.name,
        "scenario_file": str(scn.path) if scn.path else None,
        "robot": scn.robot.name,
        "model": scn.model.name,
        "joints": scn.robot.n,
        "armctl_version": __version__,
        "scenario": d,
    }
    complete = not (outcome["failed"] or outcome["not_run"])
    if scn.members:
        record.update(
            status="completed" if complete else "incomplete",
            sweep=d["sweep"],
            runs=runs,
            not_run=outcome["not_run"],
        )
    else:
        record.update(runs[0])
    _atomic_write(out / "trajectory.npz", lambda f: np.savez(f, **arrays))
    _write_json(out / "metrics.json", record)
    written = list(RESULT_FILES)
    if not args.no_plots and not scn.members and last is not None:
        from ..plotting import plot_counts, write_figures

        title = f"{scn.name}: {last['result'].law}"
        written += [p.name for p in write_figures(last["traj"], scn.model, out, title=title)]
        res = last["result"]
        motors = last["chain"].motor_names
        written.append(plot_counts(res.t, res.counts, motors, out / "counts.png", title).name)
    _print_summary(scn, [r for r in runs if "timing" in r])
    print(f"wrote {out}/: {', '.join(written)}")
    if not complete:
        line = outcome_line(scn.name, len(members), outcome, out)
        if outcome["interrupted"]:
            print(f"armctl: interrupted: {line}", file=sys.stderr)
            return 130
        raise SweepIncomplete(line)
    if any(r.get("interrupted") for r in runs):
        print(f"armctl: interrupted: the finished periods are in {out}", file=sys.stderr)
        return 130
    stopped = [r for r in runs if r.get("mode", "run") != "run"]
    if stopped:
        faults = "; ".join(
            f"{f['kind']} at t = {f['t']:g} s"
            for r in stopped
            for f in r["faults"]
            if f["kind"] != "saturation"
        )
        raise SafetyStop(
            f"{scn.name}: the safety layer stopped the run ({faults}); results in {out}"
        )
    return 0


def _print_summary(scn, runs) -> None:
    for r in runs:
        head = f"{scn.name}" + (f" [{r['label']}]" if r.get("label") else "")
        tm = r["timing"]
        line = f"{head}: {r['status']}"
        if "drift_rad" in r:
            line += f"; max drift from the start {np.max(r['drift_rad']):.3g} rad"
        if "table_5_1" in r:
            tb = r["table_5_1"]
            w = tb["window"]
            line += (
                f"; over ({w[0]:g}, {w[1]:g}] s max |e| "
                + ", ".join(f"{x:.3g}" for x in tb["max_error"])
                + " rad, max counts "
                + ", ".join(f"{x:.0f}" for x in tb["max_counts"])
            )
        line += f"; mean compute {tm['compute_mean'] * 1e3:.2f} ms per period"
        print(line)
