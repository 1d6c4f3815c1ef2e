"""``armctl animate`` and ``Result.animate``: a result in memory, a saved folder, a drawing.

Nothing is simulated here (a run costs far more than its animation): the results are a
shipped scenario with a made-up joint motion, saved by :meth:`Result.save` as ``armctl run``
saves them, and a drawing folder written in the layout of ``armctl draw``.  The runs
themselves are animated by the long test at the end (``pytest --long``).
"""

import contextlib
import io
import json
from types import SimpleNamespace

import jax.numpy as jnp
import numpy as np
import pytest
from PIL import Image

from armctl.cli.main import main
from armctl.errors import InputError
from armctl.plotting import frame_times
from armctl.plotting._figures import _ee_path
from armctl.scenario import SimulationResult, SweepResult, animate, build, load_scenario
from armctl.scenario._results._animation import trajectory_parts
from armctl.scenario._spec._drawing import build_shape
from armctl.sim import Trajectory


def made_up_result(name: str, duration: float = 1.0, k: int = 21, overrides=()):
    """``name`` with joint angles going linearly from its initial q by 0.3 rad (made up)."""
    scn = load_scenario(name, list(overrides))
    robot, n = scn.robot, scn.robot.n
    t = np.linspace(0.0, duration, k)
    q = np.asarray(scn.data["initial"]["q"], dtype=float) + 0.3 * np.outer(t / duration, np.ones(n))
    z = np.zeros((k, n))
    traj = Trajectory(t=t, q=q, qd=z, p=z, u=z, u_applied=z, x_c=np.zeros((k, 0)),
                      power=np.zeros(k), diverged_at=np.nan, P=z, q_ref=np.full((k, n), np.nan),
                      qd_ref=z, qdd_ref=z, ee=np.asarray(_ee_path(robot, jnp.asarray(q))),
                      ee_rotation=np.broadcast_to(np.eye(3), (k, 3, 3)), energy=np.zeros(k),
                      lyapunov=np.zeros(k), work_checks=np.zeros((k, 1)))  # fmt: skip
    record = {"scenario_name": scn.name, "scenario_file": str(scn.path), "kind": scn.kind,
              "law": "made-up motion", "scenario": scn.data}  # fmt: skip
    return SimulationResult(scenario=scn, metrics=record, arrays=traj.arrays(), trajectory=traj,
                            setup=build(scn))  # fmt: skip


def frames(path) -> list[np.ndarray]:
    with Image.open(path) as im:
        out = []
        for i in range(im.n_frames):
            im.seek(i)
            out.append(np.asarray(im.convert("RGB"), dtype=int))
    return out


def cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def test_cli_on_a_saved_run_draws_what_the_result_draws(tmp_path):
    r = made_up_result("planar3-gyro-circle")
    r.save(tmp_path / "run", figures=False)
    code, out, err = cli("animate", str(tmp_path / "run"), "--out", str(tmp_path / "a.gif"),
                         "--fps", "5", "--size", "96", "-q")  # fmt: skip
    assert code == 0, err
    assert out.startswith(f"wrote {tmp_path / 'a.gif'} (")
    from_disk = frames(tmp_path / "a.gif")
    assert len(from_disk) == len(frame_times(0.0, 1.0, 1.0, 5)) == 6
    assert from_disk[0].shape == (96, 96, 3)
    assert np.any(from_disk[0] != from_disk[-1])
    in_memory = frames(r.animate(tmp_path / "b.gif", fps=5, size=96))
    assert all(np.array_equal(a, b) for a, b in zip(from_disk, in_memory))


def test_what_each_law_shows():
    traj = SimpleNamespace(ee=np.array([[0.4, 0.1, 0.0], [0.5, 0.2, 0.0]]),
                           q_ref=np.full((2, 3), np.nan))  # fmt: skip
    scn = load_scenario("planar3-gyro-circle")
    c = scn.data["controller"]
    parts = trajectory_parts(scn.data, scn.model, traj)
    assert parts["field"] is not None  # gyro_gain > 0: the law uses its field
    radius = np.linalg.norm(parts["desired"] - np.asarray(c["centre"]), axis=1)
    assert np.allclose(radius, c["radius"])
    off = load_scenario("planar3-gyro-circle", ["controller.gyro_gain=0"])
    assert trajectory_parts(off.data, off.model, traj)["field"] is None
    wam = load_scenario("wam4-gyro-line")
    wparts = trajectory_parts(wam.data, wam.model, SimpleNamespace(ee=np.zeros((2, 3)), q_ref=None))
    assert wparts["desired"].shape[1] == 3 and wparts["field"] is None
    assert np.allclose(wparts["desired"][-1], wam.data["controller"]["target"])
    joint = load_scenario("pera3-circle-sim")
    q_ref = np.zeros((2, 3))
    assert set(trajectory_parts(joint.data, joint.model, SimpleNamespace(ee=np.zeros((2, 3)),
               q_ref=q_ref))) == {"desired_q"}  # fmt: skip


def saved_drawing(folder, runs: dict[str, tuple[str, float]], duration: float = 2.0) -> None:
    """A drawing folder: each run's tip follows the heart on the canvas, pressing from 1 s."""
    scn = load_scenario("pera3-draw-heart")
    shape = build_shape(scn.data, "pera3")
    t = np.linspace(0.0, duration, 201)
    frame = shape.canvas
    uv = np.asarray(shape.points(len(t)))
    arrays, records = {}, []
    for label, (method, offset) in runs.items():
        arrays[f"{label}/t"] = t
        arrays[f"{label}/tip"] = np.asarray(frame.to_world(uv))
        arrays[f"{label}/normal_force"] = np.where(t >= 1.0, 1.0, 0.0)
        records.append({"label": label, "method": method, "canvas_offset_m": offset,
                        "window_s": [1.0, duration]})  # fmt: skip
    folder.mkdir()
    np.savez(folder / "drawing.npz", **arrays)
    record = {"scenario_name": scn.name, "kind": "drawing", "scenario": scn.data, "runs": records}
    (folder / "metrics.json").write_text(json.dumps(record))


def test_a_saved_drawing_run_is_chosen_by_method_and_offset(tmp_path):
    saved_drawing(
        tmp_path / "d", {"plain_-4.0mm": ("plain", -0.004), "force_+0.0mm": ("force", 0.0)}
    )
    path = animate(tmp_path / "d", tmp_path / "d.gif", method="force", offset=0.0, fps=4, size=96)
    shots = frames(path)
    assert len(shots) == 9
    assert np.any(shots[0] != shots[-1])  # ink laid, the pen moved
    with pytest.raises(InputError, match="no drawing run heuristic; the runs are: plain at -4 mm"):
        animate(tmp_path / "d", tmp_path / "e.gif", method="heuristic")


def test_sweeps_animate_one_member_or_refuse(tmp_path):
    scn = load_scenario("planar2-gyro-kg-sweep")
    sweep = SweepResult(scenario=scn, metrics={"runs": []}, arrays={})
    n = len(scn.members)
    with pytest.raises(InputError, match=f"is a sweep of {n} runs: choose one with member=0"):
        sweep.animate(tmp_path / "s.gif")
    with pytest.raises(InputError, match="did not finish"):
        sweep.animate(tmp_path / "s.gif", member=0)
    (tmp_path / "out" / "members" / "000").mkdir(parents=True)
    (tmp_path / "out" / "metrics.json").write_text(json.dumps({"runs": []}))
    with pytest.raises(InputError, match="holds a sweep: animate one member's folder"):
        animate(tmp_path / "out", tmp_path / "s.gif")


@pytest.mark.long
@pytest.mark.parametrize(
    ("name", "sets"),
    [
        ("pera3-circle-sim", ["simulation.duration=2"]),
        ("planar3-gyro-circle", ["simulation.duration=2"]),
        ("wam4-gyro-line", ["simulation.duration=2"]),
        ("pera3-draw-heart", ["shape.period=2", "fit.samples=401"]),
    ],
)
def test_a_real_short_run_animates(tmp_path, name, sets):
    argv = ["animate", name, "--out", str(tmp_path / "x.gif"), "--size", "160", "-q"]
    argv += [a for s in sets for a in ("--set", s)]
    if name.startswith("pera3-draw"):
        argv += ["--method", "force", "--offset", "0"]
    if name == "wam4-gyro-line":  # a sweep: one member runs
        argv += ["--member", "1"]
    code, out, err = cli(*argv)
    assert code == 0, err
    shots = frames(tmp_path / "x.gif")
    assert len(shots) > 20 and np.any(shots[0] != shots[-1])
