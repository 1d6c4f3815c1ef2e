"""``armctl run`` (simulate a scenario, print its metrics, write results) and ``armctl list``."""

import argparse
import json
import os
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, SimulationDiverged, SweepIncomplete
from ._common import to_jsonable

#: What a results folder holds; a folder with any of these is not overwritten without --force.
RESULT_FILES = ("metrics.json", "trajectory.npz")
FIGURES = (
    "positions.png",
    "positions_first_second.png",
    "errors.png",
    "inputs.png",
    "arm3d.png",
    "counts.png",
)


def add_parsers(sub: argparse._SubParsersAction) -> None:
    from .sweep import add_sweep_arguments

    p = sub.add_parser(
        "run",
        help="run a scenario: simulate, print metrics, write metrics.json, trajectory.npz, plots",
        description="Run a scenario (a shipped name, see 'armctl list', or a .toml file).",
    )
    p.add_argument("scenario", metavar="NAME_OR_PATH", help="scenario name or .toml file")
    p.add_argument("--out", metavar="DIR", help="results folder (default: out/NAME)")
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override one entry, the value as TOML (e.g. --set simulation.duration=5); repeatable",
    )
    p.add_argument("--force", action="store_true", help="overwrite results already in DIR")
    p.add_argument(
        "--resume",
        action="store_true",
        help="a sweep: reuse the runs an earlier, interrupted run of it finished in DIR",
    )
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages on stderr")
    add_sweep_arguments(p)
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("list", help="list the shipped scenarios")
    p.add_argument(
        "--types", action="store_true", help="list the controller and reference types instead"
    )
    p.set_defaults(func=cmd_list)


def cmd_list(args: argparse.Namespace) -> int:
    from ..scenario import CONTROLLERS, REFERENCES, read_toml, scenario_names, scenario_path

    if args.types:
        for title, registry in (("controller", CONTROLLERS), ("reference", REFERENCES)):
            print(f"{title} types:")
            for name, entry in registry.items():
                keys = ", ".join(entry.keys)
                print(f"  {name:15s} {entry.doc}\n  {'':15s} keys: {keys}")
        return 0
    names = scenario_names()
    width = max((len(n) for n in names), default=0)
    for name in names:
        raw, _ = read_toml(scenario_path(name))
        print(f"{name:{width}s}  {raw.get('description', '')}")
    return 0


class _Progress:
    """One-line stage messages on stderr; on a terminal, elapsed seconds while waiting."""

    def __init__(self, quiet: bool):
        self.quiet = quiet
        self.tty = sys.stderr.isatty()

    def say(self, text: str) -> None:
        if not self.quiet:
            print(f"armctl: {text}", file=sys.stderr, flush=True)

    def wait(self, text: str, work):
        """Run ``work()`` under the message ``text``; return (result, seconds)."""
        self.say(f"{text} ...")
        stop = threading.Event()
        t0 = time.perf_counter()

        def tick():
            while not stop.wait(2.0):
                print(f"\r  {time.perf_counter() - t0:5.0f} s", end="", file=sys.stderr, flush=True)

        ticker = threading.Thread(target=tick, daemon=True)
        if self.tty and not self.quiet:
            ticker.start()
        try:
            return work(), time.perf_counter() - t0
        finally:
            stop.set()
            if ticker.is_alive():
                ticker.join()
                print("\r", end="", file=sys.stderr)


def _existing_results(out: Path) -> list[str]:
    if not out.exists():
        return []
    if not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    return sorted(p.name for p in out.iterdir() if p.name in (*RESULT_FILES, *FIGURES))


def _make_out(out: Path) -> None:
    """Create the results folder, or raise a one-line :class:`InputError`."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"--out {out}: cannot create the folder: {err.strerror}") from None
    if not os.access(out, os.W_OK):
        raise InputError(f"--out {out}: the folder is not writable")


def _atomic_write(path: Path, write) -> None:
    """Write through ``write(file)`` into a temporary file beside ``path``, then rename."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private; results are ordinary files
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _write_json(path: Path, obj: Any) -> None:
    text = json.dumps(to_jsonable(obj), indent=2) + "\n"
    _atomic_write(path, lambda f: f.write(text.encode()))


def _write_npz(path: Path, traj) -> None:
    arrays = traj.arrays()
    _atomic_write(path, lambda f: np.savez(f, **arrays))


def _fmt(x: float) -> str:
    return "nan" if not np.isfinite(x) else f"{x:.4g}"


def metrics_table(m: dict, n: int, label: str = "") -> str:
    """The metrics of :func:`armctl.analysis.summary` as a text table."""
    head = f"{'':24s}" + "".join(f"{f'q{i + 1}':>11s}" for i in range(n))
    rows = [label, head] if label else [head]

    def row(name: str, values) -> None:
        rows.append(f"{name:24s}" + "".join(f"{_fmt(v):>11s}" for v in values))

    for w, v in m["max_abs_error"].items():
        row(f"max |e| {w} [rad]", v)
    for w, v in m["mean_abs_error"].items():
        row(f"mean |e| {w} [rad]", v)
    row("overshoot [rad]", m["overshoot"])
    row("max |u| [N m]", m["max_abs_u"])
    row("int |u| dt [N m s]", m["integral_abs_u"])
    rows.append(f"settle time (|e| <= {m['settle_band']:g} rad): {_fmt(m['settle_time'])} s")
    verdict = "yes" if m["lyapunov_nonincreasing"] else "no"
    rows.append(
        f"Lyapunov function non-increasing: {verdict} "
        f"(largest step increase {_fmt(m['lyapunov_max_increase'])}, "
        f"V(0) = {_fmt(m['lyapunov_initial'])}, V(T) = {_fmt(m['lyapunov_final'])})"
    )
    return "\n".join(rows)


def cmd_run(args: argparse.Namespace) -> int:
    from .. import __version__
    from ..analysis import summary
    from ..scenario import build, load_scenario, read_toml, saturation_warnings, scenario_path
    from ..sim import simulate
    from .sweep import check_sweep_options

    raw, _ = read_toml(scenario_path(args.scenario))
    if "shape" in raw:  # a drawing scenario (docs/drawing.md): armctl draw runs it
        check_sweep_options(args, None)
        return _run_drawing(args)
    scn = load_scenario(args.scenario, args.overrides)
    check_sweep_options(args, scn)
    out = Path(args.out) if args.out else Path("out") / scn.name
    existing = _existing_results(out)
    if existing and not (args.force or (args.resume and scn.members)):
        raise InputError(
            f"--out {out} already holds results ({', '.join(existing)}); "
            "use --force to overwrite them"
        )
    if scn.data["simulation"]["mode"] == "experiment":
        from ._experiment import cmd_run_experiment

        return cmd_run_experiment(args, scn, out, _Progress(args.quiet))
    if scn.members:
        from ..cluster import Cluster

        with Cluster(getattr(args, "cluster", None)) as cluster:
            return _run_sweep(args, scn, out, cluster)
    setup = build(scn)
    _make_out(out)  # before simulating: a folder that cannot be made fails now, not after
    progress = _Progress(args.quiet)
    d = scn.data
    sim = d["simulation"]
    step = f"dt = {sim['dt']:g} s" if sim["mode"] == "continuous" else f"{sim['rate']:g} Hz"
    progress.say(
        f"{scn.name}: {setup.controller.law} on {scn.robot.name}, "
        f"{sim['duration']:g} s {sim['mode']} ({sim['solver']}, {step})"
    )
    if setup.controller_type.saturated:
        warns, secs = progress.wait(
            "checking alpha against the saturation bound", lambda: saturation_warnings(setup)
        )
        for w in warns:
            print(f"armctl: warning: {w}", file=sys.stderr, flush=True)
    diverged: SimulationDiverged | None = None

    def run():
        return simulate(
            setup.plant, setup.controller, setup.reference, setup.q0, setup.qd0, **setup.sim
        )

    try:
        traj, wall = progress.wait("compiling and running", run)
    except SimulationDiverged as err:
        if err.partial is None:
            raise
        diverged, traj, wall = err, err.partial, float("nan")
    progress.say(f"done in {wall:.1f} s" if diverged is None else "the run diverged")

    metrics = summary(traj)
    limits = np.asarray(setup.plant.robot.torque_limits, dtype=float)
    over = [i for i, u in enumerate(metrics["max_abs_u"]) if u > limits[i]]
    if over and not d["plant"]["saturate"]:
        joints = ", ".join(
            f"u{i + 1} {metrics['max_abs_u'][i]:.3g} > {limits[i]:.3g}" for i in over
        )
        progress.say(
            f"warning: the commanded torque exceeds the torque limits ({joints} N m); "
            "the plant applies it in full ([plant] saturate = false)"
        )
    record = {
        "scenario_name": scn.name,
        "scenario_file": str(scn.path) if scn.path else None,
        "status": "completed" if diverged is None else "diverged",
        "diverged_at": float(np.asarray(traj.diverged_at)),
        "robot": scn.robot.name,
        "law": setup.controller.law,
        "joints": scn.robot.n,
        **metrics,
        "wall_time_s": wall,
        "armctl_version": __version__,
        "scenario": d,
    }
    from ..scenario._task_space import task_space_report

    extra = task_space_report(scn.model, d["controller"], traj, None if args.no_plots else out)
    if extra:
        record.update(extra)
    _write_npz(out / "trajectory.npz", traj)
    _write_json(out / "metrics.json", record)
    written = list(RESULT_FILES)
    if extra and (out / "path.png").exists():
        written.append("path.png")
    if diverged is None:  # the numbers first: the figures take longer than the run
        print(metrics_table(metrics, scn.robot.n, f"{scn.name}: {d['description']}"), flush=True)
    if not args.no_plots and len(traj) >= 2:
        from ..plotting import write_figures

        title = f"{scn.name}: {setup.controller.law}"
        written += [p.name for p in write_figures(traj, setup.plant.robot, out, title=title)]
    if diverged is not None:
        raise SimulationDiverged(
            f"{scn.name}: {diverged}; partial results written to {out}", partial=traj
        )
    print(f"wrote {out}/: {', '.join(written)}")
    return 0


def _run_drawing(args: argparse.Namespace) -> int:
    """``armctl run`` of a drawing scenario: ``armctl draw --scenario`` with the same folder."""
    from .draw import cmd_draw

    if args.overrides:
        raise InputError(
            "--set does not apply to a drawing scenario; use 'armctl draw --scenario' and its "
            "options (--method, --canvas-offset), or edit the file"
        )
    if args.resume:
        raise InputError("--resume applies to sweeps, not to a drawing scenario")
    draw_args = argparse.Namespace(
        shape=None,
        scenario=args.scenario,
        robot=None,
        method=None,
        canvas_offset=None,
        out=args.out,
        fit=None,
        periods=None,
        period=None,
        limits=None,
        force=args.force,
        no_plots=args.no_plots,
        quiet=args.quiet,
    )
    return cmd_draw(draw_args)


def _batchable(setups) -> bool:
    """Whether the members differ only in array values (one vmapped compiled run)."""
    import equinox as eqx
    import jax
    import jax.numpy as jnp

    first = setups[0]

    def static(c):
        return eqx.filter(c, eqx.is_array, inverse=True)

    for s in setups[1:]:
        if s.sim != first.sim or not eqx.tree_equal(s.plant, first.plant):
            return False
        if not eqx.tree_equal(s.reference, first.reference) or not np.array_equal(s.qd0, first.qd0):
            return False
        try:
            if not eqx.tree_equal(static(s.controller), static(first.controller)):
                return False

            shapes = [
                jax.tree_util.tree_map(jnp.shape, eqx.filter(c.controller, eqx.is_array))
                for c in (s, first)
            ]
            if not eqx.tree_equal(*shapes):
                return False
        except Exception:
            return False
    return True


def _sweep_record(member, tr) -> dict:
    """One sweep member's metrics (the summary plus the task-space report)."""
    from ..analysis import summary
    from ..scenario._task_space import task_space_report

    rec = {"status": "completed", **summary(tr)}
    extra = task_space_report(member.model, member.data["controller"], tr, None)
    if extra:
        rec.update(extra)
    return rec


def _trajectory(arrays: dict):
    """A :class:`~armctl.sim.Trajectory` back from its saved arrays."""
    import jax.numpy as jnp

    from ..sim import Trajectory

    return Trajectory(**{k: jnp.asarray(v) for k, v in arrays.items()})


def _run_sweep(args: argparse.Namespace, scn, out: Path, cluster) -> int:
    """A ``[sweep]`` scenario: every member run (batched with ``vmap`` when they differ
    only in array values), one metrics record per run, the paths in one figure.  The
    batches or members run here or on ``cluster`` (``cli/sweep.py``: the same results)."""
    from .. import __version__
    from ..cluster import ClusterError
    from ..scenario import build
    from ..scenario._task_space import path_figure
    from .sweep import (
        SIM_KEYS,
        batch_chunks,
        keep_batches,
        member_result,
        run_batch,
        run_member,
        unship,
    )

    progress = _Progress(args.quiet)
    setups = [build(m) for m in scn.members]
    _make_out(out)
    d = scn.data
    progress.say(f"{scn.name}: sweep of {d['sweep']['set']} over {len(setups)} runs")
    first = setups[0]
    t0 = time.time()
    where = f" on the cluster {cluster.address}" if cluster.remote else ""
    if _batchable(setups):
        kw = {k: v for k, v in first.sim.items() if k in SIM_KEYS}
        chunks = batch_chunks(setups, getattr(args, "batch", None))
        try:
            parts, _ = progress.wait(
                f"compiling and running the batch (vmap){where}",
                lambda: cluster.map(run_batch, chunks, shared=(first.plant, first.reference, kw)),
            )
        except ClusterError as err:
            raise keep_batches(err, scn, out) from None
        trajs = [unship(p) for part in parts for p in part]
        batched = True
    else:
        from ._members import MemberStore, run_members

        store = MemberStore(out, args.resume)
        todo = [i for i, m in enumerate(scn.members) if store.finished(i, m.data) is None]
        work = [(s.plant, s.controller, s.reference, s.q0, s.qd0, s.sim) for s in setups]
        pending = dict(zip(todo, cluster.submit(run_member, [work[i] for i in todo])))

        def one(i: int):
            tr, _ = progress.wait(
                f"run {scn.labels[i]}{where}", lambda: member_result(pending[i].result())
            )
            return _sweep_record(scn.members[i], tr), tr.arrays()

        outcome = run_members(scn.labels, [m.data for m in scn.members], one, store, progress.say)
        batched = False
    wall = time.time() - t0
    if batched:
        runs = [
            {"label": lab, **_sweep_record(member, tr)}
            for lab, member, tr in zip(scn.labels, scn.members, trajs)
        ]
        member_arrays = {i: tr.arrays() for i, tr in enumerate(trajs)}
        outcome = {"failed": {}, "not_run": [], "interrupted": False}
    else:
        runs, member_arrays = outcome["records"], outcome["arrays"]
        trajs = [_trajectory(member_arrays[i]) for i in sorted(member_arrays)]
    complete = not (outcome["failed"] or outcome["not_run"])
    record = {
        "scenario_name": scn.name,
        "scenario_file": str(scn.path) if scn.path else None,
        "status": "completed" if complete else "incomplete",
        "robot": scn.robot.name,
        "joints": scn.robot.n,
        "sweep": d["sweep"],
        "batched": batched,
        "runs": runs,
        "not_run": outcome["not_run"],
        "wall_time_s": wall,
        "armctl_version": __version__,
        "scenario": d,
    }
    arrays = {}
    for i in sorted(member_arrays):
        arrays.update({f"run{i}_{k}": v for k, v in member_arrays[i].items()})
    _atomic_write(out / "trajectory.npz", lambda f: np.savez(f, **arrays))
    _write_json(out / "metrics.json", record)
    written = list(RESULT_FILES)
    if not args.no_plots and trajs and d["controller"].get("type") == "transpose_jacobian":
        done = [scn.labels[i] for i in sorted(member_arrays)]
        path_figure(
            scn.members[0].model,
            scn.members[0].data["controller"],
            trajs,
            labels=done,
            path=out / "path.png",
        )
        written.append("path.png")
    for rec in runs:
        lab = rec["label"]
        if rec.get("status", "completed") != "completed":
            print(f"{scn.name} [{lab}]: {rec.get('status')}: {rec.get('error', '')}")
            continue
        keys = [k for k in ("max_path_deviation_m", "final_distance_m", "reach_time_s") if k in rec]
        tail = (
            ", ".join(f"{k} = {_fmt(rec[k])}" for k in keys)
            or f"settle_time = {_fmt(rec['settle_time'])}"
        )
        print(f"{scn.name} [{lab}]: {tail}")
    print(f"wrote {out}/: {', '.join(written)}")
    if not complete:
        from ._members import outcome_line

        line = outcome_line(scn.name, len(scn.members), outcome, out)
        if outcome["interrupted"]:
            print(f"armctl: interrupted: {line}", file=sys.stderr)
            return 130
        raise SweepIncomplete(line)
    return 0
