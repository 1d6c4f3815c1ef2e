"""What :func:`armctl.run` returns: immutable results that print, plot and save themselves.

Every result holds the scenario, its ``metrics`` (exactly the record ``metrics.json``
holds: JSON types, NaN as ``None``; typed as :attr:`AbstractResult.record`) and the arrays of
its data file.  :class:`AbstractResult` has four final kinds: :class:`SimulationResult`,
:class:`ExperimentResult`, :class:`SweepResult` and :class:`DrawingResult`, each knowing its
summary, its figures (matplotlib ``Figure`` objects by file name, drawn by
:mod:`armctl.plotting`) and how to save itself (atomic).  A run that did not complete still
returns its result (nothing computed is lost): its :attr:`~AbstractResult.status` says how it
ended, and :meth:`~AbstractResult.check` raises the error that says why.
"""

import abc
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, final

import numpy as np

from ..._figure_process import save_figures
from ..._io import json_roundtrip, make_out, write_json, write_npz
from ...errors import InputError, RunFailed, SafetyStop, SimulationDiverged
from .._spec import Scenario
from .._types import family_of
from ._records import RECORDS, AbstractRecord
from ._status import RunStatus
from ._summary import (
    drawing_summary,
    experiment_summary,
    member_line,
    outcome_line,
    simulation_summary,
)

#: The files that make a folder another run's results (:meth:`Result.save` keeps off them).
RUN_FILES = ("metrics.json", "trajectory.npz", "drawing.npz")
#: Keys of a record that differ between two runs of the same scenario (wall-clock times).
VOLATILE_KEYS = ("wall_time_s", "timing", "compute", "period")


@dataclass(frozen=True, repr=False)
class AbstractResult(abc.ABC):
    """The result of one scenario run (see the module docstring)."""

    scenario: Scenario
    metrics: dict[str, Any]
    arrays: dict[str, np.ndarray] = field(repr=False)
    #: the folders this result has written into (:meth:`save` goes on writing there)
    _folders: set[str] = field(default_factory=set, init=False, repr=False, compare=False)

    #: the data file :meth:`save` writes beside ``metrics.json``
    data_file = "trajectory.npz"

    def __post_init__(self) -> None:
        object.__setattr__(self, "metrics", json_roundtrip(self.metrics))

    @property
    def kind(self) -> str:
        return self.scenario.kind

    @property
    def record(self) -> AbstractRecord:
        """The record ``metrics.json`` holds, typed for this kind."""
        return RECORDS[self.kind if not self.scenario.members else "sweep"](self.metrics)

    @property
    def status(self) -> RunStatus:
        """How the run ended."""
        return RunStatus.of(self.metrics.get("status"))

    @property
    def warnings(self) -> list[str]:
        return list(self.metrics.get("warnings", []))

    @abc.abstractmethod
    def summary(self) -> str:
        """What the command line prints: the figures that matter for this kind."""

    @abc.abstractmethod
    def figures(self) -> dict[str, Any]:
        """The result's matplotlib figures, by the file name :meth:`save` gives them."""

    @abc.abstractmethod
    def error(self) -> RunFailed | None:
        """The error that says why the run did not complete (its ``result`` is this
        result), or None for a completed run."""

    def check(self) -> "AbstractResult":
        """``self`` if the run completed; else raise :meth:`error` (never a
        ``KeyboardInterrupt``: an interrupted run raises
        :class:`~armctl.errors.RunInterrupted`)."""
        err = self.error()
        if err is not None:
            raise err
        return self

    def animate(
        self, path: str | Path, *, speed: float = 1.0, fps: int = 15, size: int = 480
    ) -> Path:
        """Write the run's animation to ``path`` (``.gif`` or ``.mp4``): ``speed`` simulated
        seconds per second, ``fps`` frames per second, ``size`` pixels a side; ``path``."""
        raise InputError(f"{self.scenario.name}: a {self.kind} result has no animation")

    def save(
        self,
        out: str | Path,
        *,
        data: bool = True,
        figures: bool = True,
        force: bool = False,
        parallel: bool = False,
    ) -> list[str]:
        """Write ``metrics.json``, the data file and (``figures``) the PNGs into ``out``
        (created if needed; every file atomically, under the folder's results lock); the
        names written.  A folder that holds another run's results is refused unless
        ``force``; the folder this result ran into or was saved into before is its own.
        With ``parallel``, part of the figures is saved by a helper process at the same
        time (started once, kept for the life of this process; the same files)."""
        from ..._arguments import bool_arg, path_arg
        from ..._io import existing_results, results_lock

        fn = "Result.save"
        path = path_arg(fn, "out", out)
        assert path is not None
        flags = (("data", data), ("figures", figures), ("force", force), ("parallel", parallel))
        for name, flag in flags:
            bool_arg(fn, name, flag)
        key = str(path.resolve())
        if not force and key not in self._folders:
            held = existing_results(path, RUN_FILES)
            if held:
                raise InputError(
                    f"Result.save: {path} already holds another run's results "
                    f"({', '.join(held)}); pass force=True to overwrite them"
                )
        written: list[str] = []
        with results_lock(path):
            folder = make_out(path)
            self._folders.add(key)
            if data:
                write_npz(folder / self.data_file, self.arrays)
                write_json(folder / "metrics.json", self.metrics)
                written += ["metrics.json", self.data_file]
            if figures:
                written += save_figures(self.figures(), folder, parallel=parallel)
        return written

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}({self.scenario.name!r}, kind={self.kind!r}, "
            f"status={self.status.value!r})"
        )


#: The deprecated name of :class:`AbstractResult`.
Result = AbstractResult


@final
@dataclass(frozen=True, repr=False)
class SimulationResult(AbstractResult):
    """One simulated run (kinds ``simulation`` and ``sampled``)."""

    trajectory: Any = None
    setup: Any = None
    #: why the run did not complete (the divergence's message), or None
    reason: str | None = None

    def summary(self) -> str:
        scn = self.scenario
        return simulation_summary(scn.name, scn.description, self.metrics, scn.robot.n,
                                  tuple(scn.robot.prismatic))  # fmt: skip

    def figures(self) -> dict[str, Any]:
        from ...plotting import plot_arm, plot_inputs, plot_positions, run_figures

        tr, scn = self.trajectory, self.scenario
        if tr is None or len(tr) < 2:
            return {}
        title = f"{scn.name}: {self.metrics['law']}"
        robot = self.setup.plant.robot
        ctype = family_of(scn.controller_type)
        if self.setup.reference is not None or ctype is None:
            return run_figures(tr, robot, title)
        name, fig = ctype.figure(scn.model, [scn.data["controller"]], [tr], ["end effector"], title)
        names = tuple(robot.joint_names)
        out = {name: fig}
        out["positions.png"] = plot_positions(tr, title=title, joint_names=names)
        out["inputs.png"] = plot_inputs(
            tr, torque_limits=robot.torque_limits, title=title, joint_names=names
        )
        if ctype is not None and "theta_min_deg" not in self.metrics:
            out["arm3d.png"] = plot_arm(tr, robot, title=title)
        return out

    def animate(
        self, path: str | Path, *, speed: float = 1.0, fps: int = 15, size: int = 480
    ) -> Path:
        """The arm over time with its trail and desired path (and, planar, the field the
        law uses), written to ``path`` (see :meth:`Result.animate`)."""
        from ._animation import animate_trajectory

        scn = self.scenario
        return animate_trajectory(scn.data, self.setup.plant.robot, scn.model, self.trajectory,
                                  path, title=f"{scn.name}: {self.metrics['law']}",
                                  speed=speed, fps=fps, size=size)  # fmt: skip

    def error(self) -> RunFailed | None:
        if self.status is RunStatus.COMPLETED:
            return None
        return SimulationDiverged(
            f"{self.scenario.name}: {self.reason}", partial=self.trajectory, result=self
        )


@final
@dataclass(frozen=True, repr=False)
class ExperimentResult(AbstractResult):
    """One experiment run through the real-time loop (kind ``experiment``)."""

    trajectory: Any = None
    loop: Any = None
    chain: Any = None

    def summary(self) -> str:
        scn = self.scenario
        setpoint = scn.data["reference"]["type"] == "setpoint"
        return experiment_summary(scn.name, scn.description, self.metrics, setpoint)

    def figures(self) -> dict[str, Any]:
        from ...plotting import plot_counts, run_figures

        scn, res = self.scenario, self.loop
        if self.trajectory is None or len(self.trajectory) < 2:
            return {}
        title = f"{scn.name}: {res.law}"
        # the trajectory phase starts at Table 5.1's window (the last x_c reset)
        table = self.metrics.get("table_5_1") or {}
        start = float(table.get("window", [0.0])[0])
        figs = run_figures(self.trajectory, scn.model, title, phase_start=start)
        figs["counts.png"] = plot_counts(
            res.t, res.counts, self.chain.motor_names, title=title, first_from=start
        )
        return figs

    def animate(
        self, path: str | Path, *, speed: float = 1.0, fps: int = 15, size: int = 480
    ) -> Path:
        """The measured arm over time (see :meth:`Result.animate`)."""
        from ._animation import animate_trajectory

        scn = self.scenario
        return animate_trajectory(scn.data, scn.model, scn.model, self.trajectory, path,
                                  title=f"{scn.name}: {self.metrics['law']}",
                                  speed=speed, fps=fps, size=size)  # fmt: skip

    def error(self) -> RunFailed | None:
        from ...errors import RunInterrupted

        if self.metrics.get("interrupted"):
            return RunInterrupted(f"{self.scenario.name}: {self.metrics['status']}", result=self)
        if self.metrics.get("mode", "run") != "run":
            faults = "; ".join(
                f"{f['kind']} at t = {f['t']:g} s"
                for f in self.metrics.get("faults", [])
                if f["kind"] != "saturation"
            )
            return SafetyStop(
                f"{self.scenario.name}: the safety layer stopped the run ({faults})", result=self
            )
        return None


@final
@dataclass(frozen=True, repr=False)
class SweepResult(AbstractResult):
    """A ``[sweep]`` scenario: one record per member in ``metrics["runs"]``."""

    trajectories: tuple = ()
    done: tuple[int, ...] = ()
    outcome: dict = field(default_factory=dict, repr=False)
    out: Path | None = None

    @property
    def runs(self) -> list[dict[str, Any]]:
        """One record per member that has one (finished, resumed or failed)."""
        return list(self.metrics["runs"])

    @property
    def labels(self) -> tuple[str, ...]:
        return self.scenario.labels

    def summary(self) -> str:
        scn = self.scenario
        lines = [f"{scn.name}: {scn.description}"]
        lines += [member_line(scn.name, r) for r in self.runs]
        lines += [f"{scn.name} [{lab}]: not run" for lab in self.metrics.get("not_run", [])]
        return "\n".join(lines)

    def figures(self) -> dict[str, Any]:
        from ...plotting import plot_overlay

        scn = self.scenario
        if not self.trajectories:
            return {}
        labels = [scn.labels[i] for i in self.done]
        if scn.kind == "experiment":
            return {"positions.png": plot_overlay(self.trajectories, labels, scn.name)}
        ctype = family_of(scn.controller_type)
        member = scn.members[0]
        if ctype is None:
            return {"positions.png": plot_overlay(self.trajectories, labels, scn.name)}
        tables = [scn.members[i].data["controller"] for i in self.done]
        title = f"{scn.name}: {scn.description}"
        name, fig = ctype.figure(member.model, tables, list(self.trajectories), labels, title)
        figs = {name: fig}
        panels = scn.data["sweep"].get("panels")
        if panels is not None and ctype.comparison is not None:
            name, fig = ctype.comparison(member.model, self._groups(panels, tables), title)
            figs[name] = fig
        return figs

    def _groups(self, panels: str, tables: list) -> list[tuple]:
        """The finished runs grouped by their value of the ``panels`` key, in the order
        the values first appear: ``(panel title, tables, trajectories, labels)``."""
        scn = self.scenario
        section, key = panels.split(".")
        groups: dict[str, tuple] = {}
        for table, i, tr in zip(tables, self.done, self.trajectories):
            value = scn.members[i].data[section][key]
            head = f"{key} = {value}"
            g = groups.setdefault(head, (head, [], [], []))
            g[1].append(table)
            g[2].append(tr)
            g[3].append(scn.labels[i])
        return list(groups.values())

    def animate(
        self,
        path: str | Path,
        *,
        member: int | None = None,
        speed: float = 1.0,
        fps: int = 15,
        size: int = 480,
    ) -> Path:
        """Member ``member``'s run (an index into the sweep's members) animated as a single
        run is (see :meth:`Result.animate`); a sweep without a chosen member is refused."""
        from ._animation import animate_trajectory

        scn = self.scenario
        n = len(scn.members)
        if member is None or isinstance(member, bool) or not isinstance(member, int):
            raise InputError(f"{scn.name} is a sweep of {n} runs: choose one with member=0..{n - 1}")  # fmt: skip
        if not 0 <= member < n:
            raise InputError(f"{scn.name}: member {member} out of range 0..{n - 1}")
        if member not in self.done:
            raise InputError(f"{scn.name}: member {member} ({scn.labels[member]}) did not finish")
        one = scn.members[member]
        robot = one.model if scn.kind == "experiment" else one.robot
        traj = self.trajectories[self.done.index(member)]
        return animate_trajectory(one.data, robot, one.model, traj, path, title=one.name,
                                  speed=speed, fps=fps, size=size)  # fmt: skip

    def error(self) -> RunFailed | None:
        from ...errors import RunInterrupted, SweepIncomplete

        if self.status is RunStatus.COMPLETED:
            return None
        line = outcome_line(self.scenario.name, len(self.scenario.members), self.outcome, self.out)
        if self.outcome.get("interrupted"):
            return RunInterrupted(line, result=self)
        return SweepIncomplete(line, result=self)


@final
@dataclass(frozen=True, repr=False)
class DrawingResult(AbstractResult):
    """A drawing scenario: one record per (canvas offset, method) in ``metrics["runs"]``."""

    task: Any = None
    runs: tuple = ()

    data_file = "drawing.npz"

    def summary(self) -> str:
        return drawing_summary(self.metrics)

    def error(self) -> RunFailed | None:
        if self.status is RunStatus.COMPLETED:
            return None
        return RunFailed(f"{self.scenario.name}: {self.status.message}", result=self)

    def figures(self) -> dict[str, Any]:
        from ...drawing import drawing_window, grid_figure, run_ink, signals_figure

        task = self.task
        curve = np.asarray(task.shape.points(2000))
        cells, rows, cols = {}, [], []
        for (method, off, run), rec in zip(self.runs, self.metrics["runs"]):
            row = f"canvas {off * 1e3:+.1f} mm"
            rows += [row] if row not in rows else []
            cols += [method] if method not in cols else []
            t0, t1 = drawing_window(run)
            cells[(row, method)] = (run_ink(run).window(t0, t1), rec, method)
        title = (
            f"{task.robot_name} draws the {task.shape_name}: canvas offset (rows) x method "
            "(columns)"
        )
        figs = {
            "drawings.png": grid_figure(cells, {r: curve for r in rows}, None, rows, cols, title)
        }
        if len(self.runs) <= 3:
            for (method, off, run), rec in zip(self.runs, self.metrics["runs"]):
                head = f"{task.robot_name} {task.shape_name}, {method}, canvas {off * 1e3:+.1f} mm"
                figs[f"signals-{rec['label']}.png"] = signals_figure(run, None, head)
        return figs

    def animate(
        self,
        path: str | Path,
        *,
        method: str | None = None,
        offset: float | None = None,
        speed: float = 1.0,
        fps: int = 15,
        size: int = 480,
    ) -> Path:
        """One run's canvas, ink and pen over time (default: the first method and offset;
        ``offset`` in mm), written to ``path`` (see :meth:`Result.animate`)."""
        from ._animation import animate_drawing_run, pick_run

        i = pick_run(self.metrics["runs"], method, offset)
        chosen, off, run = self.runs[i]
        s = run.setup
        return animate_drawing_run(
            run.t, run.tip, run.normal_force, s.canvas.frame,
            np.asarray(self.task.shape.points(2000)), path,
            threshold=float(s.marker.ink_threshold), canvas_from=float(s.canvas.present_from),
            method=chosen, title=f"{self.scenario.name}: {chosen}, canvas {off * 1e3:+.1f} mm",
            speed=speed, fps=fps, size=size,
        )  # fmt: skip
