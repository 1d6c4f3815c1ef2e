"""The report's runs side by side: each scenario that must run goes to one of ``jobs``
worker processes.

A scenario's run is independent of the others' (its folder, its stamp, its figures), so
``jobs`` processes (spawned: a forked JAX process is not safe) run the scenarios the report
cannot reuse, the costliest first (:func:`cost`: the integration steps of the run and its
members, so the long runs start while the short ones fill in beside them).  Each worker
imports armctl and compiles its own programs; the compilation caches on disk are shared
(their files are written atomically).  Runs the report can reuse are read here, in this
process.  A worker's progress lines go to stderr as ``armctl: NAME: ...`` (none when the
report is quiet).
"""

import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from ..errors import ArmctlError
from ..progress import Progress
from ._runs import RunRecord, ensure_run


def default_jobs() -> int:
    """The processes a report runs its scenarios in: the CPUs this process may use, at
    most 4 (each holds its own compiled programs in memory)."""
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        n = os.cpu_count() or 1
    return max(1, min(4, n))


def cost(scenario: str) -> float:
    """A rough cost of running ``scenario``: its integration steps (duration over the step,
    times the members of a sweep, times the runs of a drawing), for the order of the runs."""
    from ..scenario import load_scenario

    try:
        scn = load_scenario(scenario)
    except ArmctlError:  # a scenario that does not load fails in its run, not here
        return 0.0
    d = scn.data
    sim = d.get("simulation", {})
    if scn.kind == "drawing":
        runs = len(d["drawing"]["methods"]) * len(d["drawing"].get("offsets", [0.0]))
        laps = d["drawing"]["periods"] * d["shape"]["period"]
        return laps * float(sim.get("rate", 200.0)) * (1.0 + 0.1 * runs)
    duration = float(sim.get("duration", 1.0))
    step = 1.0 / float(sim.get("rate", 200.0)) if sim.get("mode") != "continuous" else 0.0
    step = step or float(sim.get("dt", 0.005))
    members = max(1, len(scn.members))
    return members * duration / step


class _Echo(Progress):
    """A worker's progress: each line on stderr, named by its scenario."""

    def __init__(self, name: str):
        super().__init__()
        self.name = name

    def say(self, text: str) -> None:
        named = text if text.startswith(f"{self.name}:") else f"{self.name}: {text}"
        print(f"armctl: {named}", file=sys.stderr, flush=True)


def _run_one(task: tuple) -> RunRecord:
    name, folder, animation, method, echo = task
    progress = _Echo(name) if echo else Progress()
    return ensure_run(name, Path(folder), progress, animation=animation, method=method)


def run_scenarios(
    tasks: list[tuple[str, Path, Path | None, str | None]],
    jobs: int,
    progress: Progress,
    echo: bool,
) -> dict[str, RunRecord]:
    """``ensure_run`` of every ``(scenario, folder, animation, method)``: in ``jobs``
    worker processes, the costliest first; by scenario."""
    order = sorted(tasks, key=lambda t: -cost(t[0]))
    if jobs <= 1 or len(order) <= 1:
        out = {}
        for i, (name, folder, gif, method) in enumerate(tasks, 1):
            progress.say(f"reproduce: {name} ({i} of {len(tasks)})")
            out[name] = ensure_run(name, folder, progress, animation=gif, method=method)
        return out
    progress.say(f"reproduce: {len(order)} scenarios in {jobs} processes")
    records: dict[str, Any] = {}
    with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn")) as pool:
        futures = {
            pool.submit(_run_one, (name, folder, gif, method, echo)): name
            for name, folder, gif, method in order
        }
        for done, future in enumerate(as_completed(futures), 1):
            name = futures[future]
            records[name] = future.result()
            progress.say(f"reproduce: {name} finished ({done} of {len(order)})")
    return records
