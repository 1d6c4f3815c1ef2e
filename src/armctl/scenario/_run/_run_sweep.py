"""A ``[sweep]`` scenario of simulations: every member run, one record per member.

The members run as one vmapped batch when they differ only in array values
(:func:`~._sweep.batchable`), else one after another, each saved as it finishes
(:mod:`._members`: nothing finished is lost, ``resume`` reuses finished members).  The
batches or members run here or on a cluster (:mod:`armctl.cluster`), with the same
results.
"""

import time
from pathlib import Path
from typing import Any

import numpy as np

from ...cluster import LOCAL, ClusterError
from ...errors import SimulationDiverged
from ...progress import Progress
from .._spec import Scenario
from ._build import build
from ._members import MemberStore, run_members
from ._run_simulation import diverged_message, diverged_record, run_record, saturation_checks
from ._sweep import (
    batch_chunks,
    batch_shared,
    batchable,
    member_result,
    run_batch,
    run_member,
    trajectory_from_arrays,
    unship,
)


def _keep_batches(err: ClusterError, scn: Scenario, out: Path | None) -> ClusterError:
    """After a cluster failure in a batched sweep: save the members of the batches that
    finished (``OUT/members``, as a member-by-member sweep does); the error to raise."""
    from ..._io import make_out

    store = MemberStore(out, False, scn.labels, [m.data for m in scn.members])
    done = [p for part in err.done for p in part]
    if done and out is not None:
        make_out(out)
    for i, payload in enumerate(done):
        tr = unship(payload)
        record = {"label": scn.labels[i], **run_record(scn.members[i], tr)}
        store.save(i, record, tr.arrays())
    kept = f", kept in {out}/members" if done and out is not None else ""
    return ClusterError(f"{err}; {len(done)} of {len(scn.members)} runs finished{kept}")


def run_sweep(
    scn: Scenario,
    progress: Progress,
    *,
    out: Path | None = None,
    resume: bool = False,
    cluster=None,
    batch: int | None = None,
):
    """Every member of a simulated ``[sweep]`` scenario; a :class:`~armctl.scenario.SweepResult`."""
    from ... import __version__
    from .._results._result import SweepResult

    cluster = LOCAL if cluster is None else cluster
    setups = [build(m) for m in scn.members]
    d = scn.data
    keys = d["sweep"]["set"]
    keys = ", ".join(keys) if isinstance(keys, list) else keys
    progress.say(f"{scn.name}: sweep of {keys} over {len(setups)} runs")
    warns = saturation_checks(scn.labels, setups, progress)
    for w in warns:
        progress.say(f"warning: {w}")
    t0 = time.time()
    where = f" on the cluster {cluster.address}" if cluster.remote else ""
    outcome: dict[str, Any]
    if batchable(setups):
        chunks = batch_chunks(setups, batch)
        try:
            parts = progress.stage(
                f"compiling and running the batch (vmap){where}",
                lambda: cluster.map(run_batch, chunks, shared=batch_shared(setups)),
            )
        except ClusterError as err:
            raise _keep_batches(err, scn, out) from None
        trajs = [unship(p) for part in parts for p in part]
        runs, stopped = [], {}
        for i, (lab, member, setup) in enumerate(zip(scn.labels, scn.members, setups)):
            at = float(np.asarray(trajs[i].diverged_at))
            if np.isnan(at):
                runs.append({"label": lab, **run_record(member, trajs[i], setup=setup)})
                continue
            # as a single run: the finite part is kept, the member's status says diverged
            kept = max(int(np.searchsorted(np.asarray(trajs[i].t), at)), 1)
            trajs[i] = trajs[i].slice(kept)
            stopped[lab] = diverged_message(at, kept)
            runs.append({"label": lab, **diverged_record(member, trajs[i], at, stopped[lab])})
        member_arrays = {i: tr.arrays() for i, tr in enumerate(trajs)}
        outcome = {"failed": {}, "not_run": [], "interrupted": False, "stopped": stopped}
        outcome.update(records=runs, batched=True)
        batched = True
    else:
        store = MemberStore(out, resume, scn.labels, [m.data for m in scn.members])
        todo = [i for i in range(len(store)) if store.finished(i) is None]
        work = [(s.plant, s.controller, s.reference, s.q0, s.qd0, s.sim) for s in setups]
        pending = dict(zip(todo, cluster.submit(run_member, [work[i] for i in todo])))

        def one(i: int):
            try:
                tr = member_result(pending[i].result())
            except SimulationDiverged as err:
                if err.partial is None:
                    raise
                at = float(np.asarray(err.partial.diverged_at))
                rec = diverged_record(scn.members[i], err.partial, at, str(err))
                return rec, err.partial.arrays()
            return run_record(scn.members[i], tr, setup=setups[i]), tr.arrays()

        outcome = progress.stage(
            f"{len(setups)} runs one by one{where}",
            lambda: run_members(store, one, progress.say),
        )
        runs, member_arrays = outcome["records"], outcome["arrays"]
        trajs = [trajectory_from_arrays(member_arrays[i]) for i in sorted(member_arrays)]
        batched = False
    complete = not (outcome["failed"] or outcome["not_run"] or outcome["stopped"])
    record = {
        "scenario_name": scn.name,
        "scenario_file": str(scn.path) if scn.path else None,
        "kind": scn.kind,
        "status": "completed" if complete else "incomplete",
        "robot": scn.robot.name,
        "joints": scn.robot.n,
        "sweep": d["sweep"],
        "batched": batched,
        "runs": runs,
        "not_run": outcome["not_run"],
        "warnings": warns,
        "wall_time_s": time.time() - t0,
        "armctl_version": __version__,
        "scenario": d,
    }
    arrays = {}
    for i in sorted(member_arrays):
        arrays.update({f"run{i}_{k}": v for k, v in member_arrays[i].items()})
    return SweepResult(
        scenario=scn,
        metrics=record,
        arrays=arrays,
        trajectories=tuple(trajs),
        done=tuple(sorted(member_arrays)),
        outcome=outcome,
        out=out,
    )
