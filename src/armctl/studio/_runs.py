"""What the studio's worker computes: a run of the edited scenario, its preview in the
generated C, a batch over a gain's range, the saturation bound and the generated C; each
answer a plain dict (it crosses a process boundary).

A single run is :func:`armctl.run` of the scenario as ``armctl run`` loads it (with
``throw=False``: a run that did not complete is data, its status and its message), so the
record the page shows is the record ``armctl run`` writes.
"""

import copy
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ArmctlError

#: at most this many samples of a signal go to the page (a 20 s run at 5 ms has 4001)
PLOT_POINTS = 800
#: playback frames per simulated second, and at most this many frames in all
FRAME_RATE = 30.0
MAX_FRAMES = 900
#: samples of one period of the reference on which the saturation bound is read (as
#: ``armctl run``'s warning reads it: ``armctl.scenario.saturation_warnings``)
SATURATION_SAMPLES = 301


def _run(scn, say=None):
    """``armctl.run(scn)``, a run that did not complete returned as its result."""
    from ..progress import CallbackProgress
    from ..scenario import run

    return run(scn, progress=None if say is None else CallbackProgress(say), throw=False)


def _scenario(doc_name: str, doc_path: str, raw: dict[str, Any]):
    from ..scenario import scenario_from_dict

    return scenario_from_dict(copy.deepcopy(raw), name=doc_name, path=Path(doc_path))


def _stride(k: int, points: int) -> np.ndarray:
    return np.unique(np.linspace(0, k - 1, min(k, points)).round().astype(int))


def energy_balance(plant, traj) -> dict[str, np.ndarray]:
    """The arm's power balance over the run, J: ``supplied`` the work of the applied torque
    (the integral of q̇ᵀu), ``stored`` the change of the arm's energy H(t) - H(0),
    ``dissipated`` the friction's work (the integral of q̇ᵀf(q̇)) and ``residual`` =
    supplied - stored - dissipated (the integration's error, trapezoids on the saved grid)."""
    import jax

    t = np.asarray(traj.t, dtype=float)
    qd = np.asarray(traj.qd, dtype=float)
    power = np.asarray(traj.power, dtype=float)
    friction = np.asarray(jax.vmap(plant.friction)(traj.qd), dtype=float)
    loss = np.sum(qd * friction, axis=-1)

    def integral(y):
        out = np.zeros_like(t)
        out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))
        return out

    H = np.asarray(traj.energy, dtype=float)
    supplied, dissipated = integral(power), integral(loss)
    stored = H - H[0]
    return {
        "supplied": supplied,
        "stored": stored,
        "dissipated": dissipated,
        "residual": supplied - stored - dissipated,
    }


def _signals(setup, traj) -> dict[str, Any]:
    """The plotted signals of a trajectory, thinned to :data:`PLOT_POINTS` samples."""
    k = len(traj)
    idx = _stride(k, PLOT_POINTS)
    q = np.asarray(traj.q, dtype=float)
    q_ref = np.asarray(traj.q_ref, dtype=float)
    out: dict[str, Any] = {
        "t": np.asarray(traj.t, dtype=float)[idx],
        "error": (q - q_ref)[idx],
        "u": np.asarray(traj.u, dtype=float)[idx],
        "u_applied": np.asarray(traj.u_applied, dtype=float)[idx],
        "lyapunov": np.asarray(traj.lyapunov, dtype=float)[idx],
        "ee": np.asarray(traj.ee, dtype=float)[idx],
    }
    try:
        balance = energy_balance(setup.plant, traj)
        out.update({k: v[idx] for k, v in balance.items()})
    except Exception:  # a loop's measured run has no momenta: no balance  # noqa: BLE001
        pass
    return out


def _frames(robot, traj, reference_q) -> dict[str, Any]:
    """The arm at the playback frames, and the tool's path along the joint reference."""
    from ..plotting import arm_frames

    t = np.asarray(traj.t, dtype=float)
    k = len(t)
    n = int(min(MAX_FRAMES, max(2, (t[-1] - t[0]) * FRAME_RATE + 1))) if k > 1 else 1
    idx = _stride(k, n)
    f = arm_frames(robot, np.asarray(traj.q, dtype=float)[idx])
    out = {
        "t": t[idx],
        "chain": f.chain,
        "points": f.points,
        "axes": f.axes,
        "prismatic": f.prismatic,
        "tool": f.tool[:, :3, 3],
        "shapes": [(s.body, s.kind, tuple(s.size)) for s in f.shapes],
        "shape_poses": f.shape_poses,
        "reference_path": None,
    }
    if reference_q is not None and np.all(np.isfinite(reference_q)):
        ridx = _stride(len(reference_q), 400)
        out["reference_path"] = arm_frames(robot, reference_q[ridx]).tool[:, :3, 3]
    return out


def single_run(doc_name: str, doc_path: str, raw: dict[str, Any], progress=None) -> dict:
    """A run of the edited scenario: ``{"metrics", "status", "error", "signals", "frames"}``,
    or ``{"refused": message}`` for input that does not validate."""
    try:
        scn = _scenario(doc_name, doc_path, raw)
        result = _run(scn, progress)
    except ArmctlError as err:
        return {"refused": str(err)}
    traj = getattr(result, "trajectory", None)
    setup = getattr(result, "setup", None)
    error = result.error()
    out: dict[str, Any] = {
        "metrics": result.metrics,
        "status": result.status.value,
        "ok": result.status.ok,
        "error": None if error is None else str(error),
        "signals": None,
        "frames": None,
    }
    if traj is not None and len(traj) > 0:
        robot = setup.plant.robot if setup is not None else scn.robot
        out["signals"] = _signals(setup, traj) if setup is not None else None
        ref = np.asarray(traj.q_ref, dtype=float)
        out["frames"] = _frames(robot, traj, ref)
        out["limits"] = np.asarray(robot.torque_limits, dtype=float)
    return out


def _first_line(err: Exception) -> str:
    return str(err).splitlines()[0] if str(err) else type(err).__name__


def preview_run(doc_name: str, doc_path: str, raw: dict[str, Any], compile: bool = True) -> dict:
    """The edited scenario in its generated C (:mod:`armctl.studio._preview`), drawn while
    the exact run is computed: ``{"signals", "frames", "limits", "label"}`` as
    :func:`single_run` gives them and no metrics, or ``{"unavailable": why}`` where there
    is no preview (a run that diverges has none: the exact run reports it), with
    ``"later": True`` where only the structure's compilation is missing and ``compile``
    is false."""
    from ..cgen import CodegenError, CompileError
    from ..errors import SimulationDiverged
    from ..scenario import build
    from ..sim import simulate
    from ._preview import NoPreview, NotCompiled, PreviewBackend, library, refine_for

    try:
        scn = _scenario(doc_name, doc_path, raw)
        if scn.kind not in ("simulation", "sampled"):
            raise NoPreview(f"a {scn.kind} scenario has no preview")
        setup = build(scn)
        sim = dict(setup.sim)
        k = refine_for(sim)
        mode = sim.get("mode", "continuous")
        lib = library(setup.plant, setup.controller, setup.reference, mode, compile=compile)
        sim.update(solver="rk4", adaptive=False)
        traj = simulate(setup.plant, setup.controller, setup.reference, setup.q0, setup.qd0,
                        backend=PreviewBackend(lib, k), **sim)  # fmt: skip
    except NotCompiled as err:
        return {"unavailable": str(err), "later": True}
    except (NoPreview, CodegenError, CompileError) as err:  # none for this structure
        return {"unavailable": _first_line(err), "never": True}
    except SimulationDiverged:
        return {"unavailable": "the preview diverged"}
    except ArmctlError as err:
        return {"unavailable": _first_line(err)}
    step = "the scenario's step" if k == 1 else f"a {k}th of the scenario's step"
    return {
        "label": f"preview: the generated C, RK4 at {step}",
        "signals": _signals(setup, traj),
        "frames": _frames(setup.plant.robot, traj, np.asarray(traj.q_ref, dtype=float)),
        "limits": np.asarray(setup.plant.robot.torque_limits, dtype=float),
    }


def batch_run(
    doc_name: str, doc_path: str, raw: dict[str, Any], key: str, values: list, labels: list
) -> dict:
    """The scenario swept over ``values`` of ``controller.<key>`` as one ``[sweep]`` (a
    vmapped batch where the members share a program): each member's signals."""
    table = copy.deepcopy(raw)
    table["sweep"] = {"set": f"controller.{key}", "values": values, "labels": labels}
    try:
        scn = _scenario(doc_name, doc_path, table)
        result = _run(scn)
    except ArmctlError as err:
        return {"refused": str(err)}
    members = []
    for label, traj in zip(labels, result.trajectories):
        if traj is None or len(traj) == 0:
            members.append({"label": label, "signals": None})
            continue
        idx = _stride(len(traj), PLOT_POINTS)
        q, q_ref = np.asarray(traj.q), np.asarray(traj.q_ref)
        members.append(
            {
                "label": label,
                "signals": {
                    "t": np.asarray(traj.t, dtype=float)[idx],
                    "error": (q - q_ref)[idx],
                    "u": np.asarray(traj.u, dtype=float)[idx],
                    "lyapunov": np.asarray(traj.lyapunov, dtype=float)[idx],
                },
            }
        )
    return {"members": members, "status": result.status.value}


def saturation_bound(doc_name: str, doc_path: str, raw: dict[str, Any]) -> dict:
    """``{"bound": [...]}``: the saturation bound of 000 eq (5.7) per joint on the law's
    saturated gain (:func:`armctl.control.saturation_bound`, on the samples ``armctl run``
    checks it on), ``{"bound": None}`` for a law without one."""
    import jax.numpy as jnp

    from ..control import saturation_bound as bound_of
    from ..scenario import build

    try:
        scn = _scenario(doc_name, doc_path, raw)
        if scn.controller_type.saturated_gain is None:
            return {"bound": None}
        setup = build(scn)
    except ArmctlError as err:
        return {"refused": str(err)}
    # a law that wraps the saturated one (the elbow-yaw correction) bounds its inner law
    law: Any = setup.controller
    if type(law).saturated_gain is None:
        law = getattr(law, "inner", law)
    t = jnp.linspace(0.0, setup.period or setup.sim["t1"], SATURATION_SAMPLES)
    bound = bound_of(law, setup.reference, t)
    return {"bound": None if bound is None else bound.tolist()}


def export_c(doc_name: str, doc_path: str, raw: dict[str, Any], out_dir: str) -> dict:
    """The generated C of the edited scenario (:func:`armctl.codegen.generate`) in
    ``out_dir``: ``{"files": [...]}``."""
    from ..codegen import generate

    try:
        scn = _scenario(doc_name, doc_path, raw)
        gen = generate(scn, out_dir)
    except ArmctlError as err:
        return {"refused": str(err)}
    return {"files": [str(gen.c), str(gen.h)]}


#: the worker's jobs by name
JOBS = {
    "run": single_run,
    "preview": preview_run,
    "batch": batch_run,
    "bound": saturation_bound,
    "codegen": export_c,
}
