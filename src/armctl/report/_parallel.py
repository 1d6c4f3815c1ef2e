"""The report's runs side by side: each scenario that must run goes to one of ``jobs``
worker processes.

A scenario's run is independent of the others' (its folder, its stamp, its figures), so
``jobs`` processes (spawned: a forked JAX process is not safe) run the scenarios the report
cannot reuse.  Scenarios of one :func:`family` (the same robot, law, task and integrator:
most likely the same compiled programs) go to one worker, one after another, so a program
is compiled once; the families go out the costliest first (:func:`cost`: the integration
steps of the runs and their members, so the long runs start while the short ones fill in
beside them).  Each worker imports armctl and compiles its own programs; the compilation
caches on disk are shared (their files are written atomically).  Runs the report can reuse are read here, in this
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
from ..progress import AbstractProgress, SilentProgress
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
    """A rough cost of running ``scenario``, for the order of the runs: its integration
    steps (duration over the step, times the members of a sweep or the runs of a drawing)
    times its joints; the hardware loop of an experiment, a Python loop per period, counts
    ten times."""
    from ..scenario import load_scenario

    try:
        scn = load_scenario(scenario)
    except ArmctlError:  # a scenario that does not load fails in its run, not here
        return 0.0
    d, n = scn.data, scn.robot.n
    sim = d.get("simulation", {})
    if scn.kind == "drawing":
        runs = len(d["drawing"]["methods"]) * len(d["drawing"].get("offsets", [0.0]))
        laps = d["drawing"]["periods"] * d["shape"]["period"]
        return laps * float(sim.get("rate", 200.0)) * runs * n
    duration = float(sim.get("duration", 1.0))
    if sim.get("mode", "continuous") == "continuous":
        steps = duration / float(sim.get("dt", 0.005))
    else:
        steps = duration * float(sim.get("rate", 200.0))
    factor = 10.0 if scn.kind == "experiment" else 1.0
    return max(1, len(scn.members)) * steps * n * factor


def family(scenario: str) -> tuple:
    """What the compiled programs of ``scenario``'s run most likely depend on: its kind,
    robot, law (type, task, potential) and integrator (mode, solver, step, rate)."""
    from ..scenario import load_scenario

    try:
        scn = load_scenario(scenario)
    except ArmctlError:
        return (scenario,)
    d = scn.data
    if scn.kind == "drawing":
        return ("drawing", d["robot"]["name"], scenario)
    c, sim = d.get("controller", {}), d.get("simulation", {})
    law = tuple(str(c.get(k)) for k in ("type", "task", "potential", "orientation"))
    steps = tuple(str(sim.get(k)) for k in ("mode", "solver", "dt", "rate"))
    return (scn.kind, d["robot"].get("name", scenario), *law, *steps)


class _Echo(AbstractProgress):
    """A worker's progress: each line on stderr, named by its scenario."""

    def __init__(self, name: str):
        super().__init__()
        self.name = name

    def say(self, text: str) -> None:
        named = text if text.startswith(f"{self.name}:") else f"{self.name}: {text}"
        print(f"armctl: {named}", file=sys.stderr, flush=True)


def _run_family(tasks: list[tuple], echo: bool) -> list[RunRecord]:
    """The runs of one family, one after another in this worker (its compiled programs
    serve the next)."""
    out = []
    for name, folder, animation, method in tasks:
        progress = _Echo(name) if echo else SilentProgress()
        out.append(ensure_run(name, Path(folder), progress, animation=animation, method=method))
    return out


def run_scenarios(
    tasks: list[tuple[str, Path, Path | None, str | None]],
    jobs: int,
    progress: AbstractProgress,
    echo: bool,
) -> dict[str, RunRecord]:
    """``ensure_run`` of every ``(scenario, folder, animation, method)``: in ``jobs``
    worker processes, a family to a worker, the costliest first; by scenario."""
    if jobs <= 1 or len(tasks) <= 1:
        out = {}
        for i, (name, folder, gif, method) in enumerate(tasks, 1):
            progress.say(f"reproduce: {name} ({i} of {len(tasks)})")
            out[name] = ensure_run(name, folder, progress, animation=gif, method=method)
        return out
    families: dict[tuple, list[tuple]] = {}
    for t in sorted(tasks, key=lambda t: -cost(t[0])):
        families.setdefault(family(t[0]), []).append(t)
    order = sorted(families.values(), key=lambda f: -sum(cost(t[0]) for t in f))
    progress.say(f"reproduce: {len(tasks)} scenarios in {jobs} processes")
    records: dict[str, Any] = {}
    done = 0
    with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn")) as pool:
        futures = {pool.submit(_run_family, f, echo): f for f in order}
        for future in as_completed(futures):
            for rec in future.result():
                done += 1
                records[rec.scenario] = rec
                progress.say(f"reproduce: {rec.scenario} finished ({done} of {len(tasks)})")
    return records
