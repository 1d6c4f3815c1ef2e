"""``armctl.run``: a scenario from its file (or name) to an immutable result.

One entry point for every kind of scenario (:data:`armctl.scenario.KINDS`)::

    import armctl
    r = armctl.run("planar3-se2-line")
    print(r.summary())
    r.figures()["path.png"]

``run`` loads and validates the scenario (a shipped name, a path, or a loaded
:class:`~armctl.scenario.Scenario`), runs it by its kind (:data:`RUNNERS`) and returns a
:class:`~armctl.scenario.Result`.  With ``out`` the data files are written there as soon
as they exist (a sweep's members as each finishes, so an interruption loses nothing);
``result.save(out)`` writes the figures as well.
"""

from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from ..._arguments import bool_arg, int_arg, overrides_arg, path_arg
from ..._io import check_creatable, check_out, results_lock
from ...errors import InputError
from ...progress import Progress, as_progress
from .._results._result import AbstractResult
from .._spec import Scenario, load_scenario
from .._spec._limits import check_limits, check_resources

#: What a results folder holds; a folder with any of these is not overwritten without force.
RESULT_FILES = (
    "metrics.json",
    "trajectory.npz",
    "drawing.npz",
    "positions.png",
    "positions_first_second.png",
    "errors.png",
    "inputs.png",
    "arm3d.png",
    "counts.png",
    "path.png",
    "direction.png",
    "drawings.png",
)


def _run_simulation(scn: Scenario, progress: Progress, **kw) -> AbstractResult:
    from ._run_simulation import run_simulation

    return run_simulation(scn, progress)


def _run_experiment(scn: Scenario, progress: Progress, **kw) -> AbstractResult:
    from ._run_experiment import run_experiment_scenario

    return run_experiment_scenario(scn, progress, out=kw["out"], resume=kw["resume"])


def _run_drawing(scn: Scenario, progress: Progress, **kw) -> AbstractResult:
    from ._run_drawing import run_drawing_scenario

    return run_drawing_scenario(scn, progress)


#: kind -> runner(scenario, progress, out=, resume=, cluster=, batch=) for a single run;
#: simulated sweeps of any kind go through :func:`armctl.scenario._run._run_sweep.run_sweep`.
RUNNERS: dict[str, Callable[..., AbstractResult]] = {
    "simulation": _run_simulation,
    "sampled": _run_simulation,
    "experiment": _run_experiment,
    "drawing": _run_drawing,
}


def _check_options(scn: Scenario, cluster, batch, resume: bool) -> None:
    name = scn.name
    if (cluster is not None or batch is not None) and not scn.members:
        opt = "cluster" if cluster is not None else "batch"
        raise InputError(f"--{opt} applies to [sweep] scenarios; {name} is not a sweep")
    if (cluster is not None or batch is not None) and scn.kind == "experiment":
        opt = "cluster" if cluster is not None else "batch"
        raise InputError(
            f"--{opt}: an experiment-mode sweep runs through the real-time loop, member by "
            "member on this machine"
        )
    if batch is not None and batch < 1:
        raise InputError(f"--batch must be at least 1, got {batch}")
    if resume and not scn.members:
        raise InputError(f"--resume applies to [sweep] scenarios; {name} is not a sweep")


def load(
    scenario: "str | Path | Scenario",
    overrides: Iterable[str] | None = None,
    *,
    allow_outside: bool = False,
    allow_code: bool | None = None,
    limits: dict[str, float] | None = None,
) -> Scenario:
    """A :class:`Scenario` from a shipped name, a path or a loaded scenario, validated.

    - ``overrides``: ``"section.key=value"`` strings, as ``armctl run --set``.
    - ``allow_outside``: the file may name files outside its own folder (``[robot] file``,
      a ``type``'s ``.py``).
    - ``allow_code``: a ``type`` that names code (``"my_laws.py:MyLaw"``) imports it; False
      refuses that (``--no-code``); None: refused where ``ARMCTL_NO_CODE=1``.
    - ``limits``: as for :func:`run`, of which the loader checks ``members``.
    """
    fn = "load"
    sets = overrides_arg(fn, overrides)
    bool_arg(fn, "allow_outside", allow_outside)
    if allow_code is not None:
        bool_arg(fn, "allow_code", allow_code)
    lim = check_limits(limits, fn)
    if isinstance(scenario, Scenario):
        if sets:
            if scenario.path is None:
                raise InputError("overrides need a scenario file; change the Scenario's data")
            return load_scenario(scenario.path, sets, allow_outside=allow_outside,
                                 allow_code=allow_code, limits=lim)  # fmt: skip
        return scenario
    if not isinstance(scenario, str | Path) or isinstance(scenario, str) and not scenario:
        got = "an empty name" if scenario == "" else type(scenario).__name__
        raise InputError(f"run: expected a scenario name, a path or a Scenario, got {got}")
    return load_scenario(scenario, sets, allow_outside=allow_outside, allow_code=allow_code,
                         limits=lim)  # fmt: skip


def run(
    scenario: "str | Path | Scenario",
    *,
    overrides: Iterable[str] | None = None,
    out: str | Path | None = None,
    progress: Any = None,
    cluster: Any = None,
    resume: bool = False,
    batch: int | None = None,
    force: bool = False,
    limits: dict[str, float] | None = None,
    allow_outside: bool = False,
    allow_code: bool | None = None,
    throw: bool = True,
) -> AbstractResult:
    """Run a scenario and return its :class:`~armctl.scenario.AbstractResult`.

    **Arguments:**

    - ``scenario``: a shipped scenario's name (``armctl list``), a path to a ``.toml``
      file, or a :class:`~armctl.scenario.Scenario`.
    - ``overrides``: ``"section.key=value"`` strings, as ``armctl run --set``.
    - ``out``: a results folder; the data files (``metrics.json``, ``trajectory.npz``,
      a sweep's members) are written there as soon as they exist.  A folder that already
      holds results is refused unless ``force`` (or ``resume`` for a sweep).
    - ``progress``: ``None`` (silent), a callable ``say(text)`` or a
      :class:`~armctl.progress.Progress`.
    - ``cluster``: a sweep's members on a Ray cluster: an address (``"local"``,
      ``"ray://HOST:PORT"``) or an open :class:`armctl.cluster.Cluster`.  ``batch``: a
      batched sweep's members per vmapped batch.
    - ``resume``: a sweep reuses the members an interrupted run finished in ``out``.
    - ``limits``: the resource limits (:data:`armctl.scenario.LIMITS`); a run estimated
      beyond one is refused before anything is compiled.
    - ``allow_outside``, ``allow_code``: as for :func:`load`.
    - ``throw``: a run that did not complete (diverged, stopped by the safety layer, a
      sweep with a member lost or diverged, interrupted) raises its named error
      (:class:`~armctl.errors.RunFailed`), with the result attached as ``err.result``, after
      everything computed was returned to it and, with ``out``, written.  ``False``
      returns that result; its ``status`` says how it ended.

    Invalid input raises an :class:`~armctl.errors.ArmctlError` before anything runs.
    """
    fn = "run"
    out_path = path_arg(fn, "out", out, optional=True)
    for name, flag in (("resume", resume), ("force", force), ("throw", throw)):
        bool_arg(fn, name, flag)
    int_arg(fn, "batch", batch, optional=True)  # at least 1: checked with the scenario
    _check_cluster(cluster)
    lim = check_limits(limits, fn)
    prog = as_progress(progress, fn)
    scn = prog.timed("the scenario", lambda: load(
        scenario, overrides_arg(fn, overrides), allow_outside=allow_outside,
        allow_code=allow_code, limits=lim))  # fmt: skip
    _check_options(scn, cluster, batch, resume)
    check_resources(scn, lim)
    if out_path is not None:
        check_out(out_path, RESULT_FILES, force or (resume and bool(scn.members)))
        check_creatable(out_path)  # before the run: a folder that cannot be made fails now
    if out_path is None:
        result = _dispatch(scn, prog, None, resume, cluster, batch)
    else:
        with results_lock(out_path):  # one run at a time writes into a folder
            result = _dispatch(scn, prog, out_path, resume, cluster, batch)
            # the folder was checked above (force, resume): this run's own results go there
            prog.stage(
                "writing the results", lambda: result.save(out_path, figures=False, force=True)
            )
    if throw:
        result.check()
    return result


def _check_cluster(cluster: Any) -> None:
    if cluster is None or isinstance(cluster, str):
        return
    from ...cluster import Cluster

    if not isinstance(cluster, Cluster):
        raise InputError(
            "run: cluster must be an address ('local', 'ray://HOST:PORT') or an open "
            f"armctl.cluster.Cluster, got {type(cluster).__name__}"
        )


def _dispatch(scn: Scenario, prog: Progress, out, resume: bool, cluster, batch) -> AbstractResult:
    if scn.members and scn.kind in ("simulation", "sampled"):
        from ...cluster import Cluster
        from ._run_sweep import run_sweep

        if cluster is None or isinstance(cluster, str):
            with Cluster(cluster) as opened:
                return run_sweep(scn, prog, out=out, resume=resume, cluster=opened, batch=batch)
        return run_sweep(scn, prog, out=out, resume=resume, cluster=cluster, batch=batch)
    return RUNNERS[scn.kind](scn, prog, out=out, resume=resume, cluster=cluster, batch=batch)
