"""A law written outside armctl, in a folder of its own, goes through every tool: the scenario
file, ``armctl run``, sweeps, the sampled-data and hardware loops, ``animate``, the generated
C and the kept programs.  Runs are a fraction of a second: the properties, not the numbers,
are the point."""

import json
import shutil
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import armctl
from armctl.cli.main import main
from armctl.control import parameters
from armctl.errors import ScenarioError
from armctl.references import JointSample
from armctl.scenario import build, load

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "own_controller"

#: generated C against JAX at one state (relative to the largest torque)
EQUAL_RTOL = 1e-12

#: A position-only law with a state of its own: PI with gravity compensation,
#: u = N(q) - Kp e - Ki x_c, x_c' = e (e = q - q_d).
POSITION_LAW = '''
from typing import ClassVar

from jaxtyping import Array, Float

from armctl.control import AbstractController, PositionMeasurement, param
from armctl.robots import AbstractRobot, gravity_torque


class PositionPI(AbstractController):
    """PI on the measured positions, gravity compensated."""

    robot: AbstractRobot
    Kp: Float[Array, " n"] = param(unit="N m/rad", positive=True, search=(1.0, 100.0))
    Ki: Float[Array, " n"] = param(unit="N m/(rad s)", positive=True, search=(0.1, 10.0))
    measurement: ClassVar = PositionMeasurement

    @property
    def state_size(self):
        return self.robot.n

    def __call__(self, t, measurement, reference, x_c):
        e = measurement.q - reference.q
        return gravity_torque(self.robot, measurement.q) - self.Kp * e - self.Ki * x_c, e
'''


def _folder(tmp_path: Path) -> Path:
    """The example's law and scenario copied to a folder outside armctl's tree."""
    folder = tmp_path / "mine"
    shutil.copytree(EXAMPLE, folder)
    (folder / "position_law.py").write_text(POSITION_LAW)
    return folder


SHORT = ["simulation.duration=0.2", 'simulation.solver="rk4"', "simulation.peak_refine=1"]


def test_a_law_from_a_file_beside_the_scenario_runs_and_its_storage_is_monitored(tmp_path):
    scn = load(_folder(tmp_path) / "slotine_li_circle.toml", SHORT)
    assert scn.controller_type.origin.endswith("my_laws.py") and scn.code
    # the table's keys are the class's declared parameters
    assert (
        set(scn.controller_type.params)
        == {"K", "Lambda"}
        == set(parameters(type(build(scn).controller)))
    )
    r = armctl.run(scn)
    m = r.metrics
    assert m["law"] == "Slotine-Li passivity-based tracking" and m["status"] == "completed"
    assert m["lyapunov_nonincreasing"] is True and m["lyapunov_final"] < m["lyapunov_initial"]
    # a diagonal written as a list is the n x n gain
    np.testing.assert_array_equal(build(scn).controller.K, np.diag([2.0, 0.5, 1.0]))


def test_the_command_line_names_the_file_it_imports_and_no_code_refuses_it(tmp_path, capsys):
    folder = _folder(tmp_path)
    sets = [a for s in SHORT for a in ("--set", s)]
    path = str(folder / "slotine_li_circle.toml")
    assert main(["run", path, "--out", str(tmp_path / "o"), "--no-plots", *sets]) == 0
    err = capsys.readouterr().err
    assert f"imports code from {folder / 'my_laws.py'}" in err
    assert json.loads((tmp_path / "o" / "metrics.json").read_text())["law"].startswith("Slotine")
    code = main(["run", path, "--out", str(tmp_path / "p"), "--no-code", "-q", *sets])
    assert code == 2 and "--no-code" in capsys.readouterr().err
    with pytest.raises(ScenarioError, match="ARMCTL_NO_CODE"):
        load(path, allow_code=False)


def test_a_law_outside_the_folder_needs_allow_outside(tmp_path):
    folder = _folder(tmp_path)
    (tmp_path / "elsewhere").mkdir()
    scenario = (folder / "slotine_li_circle.toml").read_text()
    (tmp_path / "elsewhere" / "s.toml").write_text(
        scenario.replace('"my_laws.py:SlotineLi"', '"../mine/my_laws.py:SlotineLi"')
    )
    with pytest.raises(ScenarioError, match="not under the scenario's folder"):
        load(tmp_path / "elsewhere" / "s.toml")
    assert load(tmp_path / "elsewhere" / "s.toml", allow_outside=True).code


def test_a_sweep_of_a_users_gain_runs_every_member(tmp_path):
    folder = _folder(tmp_path)
    text = (folder / "slotine_li_circle.toml").read_text()
    text += '\n[sweep]\nset = "controller.K"\nvalues = [[2.0, 0.5, 1.0], [4.0, 1.0, 2.0]]\n'
    (folder / "sweep.toml").write_text(text)
    r = armctl.run(folder / "sweep.toml", overrides=SHORT)
    runs = r.metrics["runs"]
    assert [x["status"] for x in runs] == ["completed", "completed"]
    assert all(x["lyapunov_nonincreasing"] for x in runs)
    assert runs[0]["max_abs_error"] != runs[1]["max_abs_error"]


def test_a_position_only_law_with_state_runs_on_the_simulated_pera(tmp_path):
    """The hardware loop (encoder counts in, board counts out); the same law's sampled-data
    run is the energy-flows test's below."""
    folder = _folder(tmp_path)
    exp = folder / "exp.toml"
    exp.write_text(
        """description = "PERA-3, a position-only law of my own through the hardware loop"
[robot]
name = "pera3"
[controller]
type = "position_law.py:PositionPI"
Kp = [40, 20, 20]
Ki = [4, 2, 2]
[reference]
type = "phased"
[[reference.phases]]
start = 0
type = "setpoint"
q = [0.1, 0.1, 0.6]
[[reference.phases]]
start = 0.15
type = "setpoint"
q = [0.05, 0.05, 0.55]
[initial]
q = [0, 0, 0.5]
[simulation]
duration = 0.3
mode = "experiment"
rate = 200
solver = "rk4"
[hardware]
offset = "none"
"""
    )
    r = armctl.run(exp)
    assert r.status.ok and r.kind == "experiment"
    t, x_c = np.asarray(r.trajectory.t), np.asarray(r.trajectory.x_c)
    # x_c integrates the error (0.1 rad at the start) until the switch ...
    at = int(np.searchsorted(t, 0.15 - 1e-9))
    assert x_c.shape[1] == 3 and np.max(np.abs(x_c[at - 1])) > 5e-3
    # ... where it is reset to 0 (000 section 5.3.2), as a shipped law's is: one Euler step
    # of at most T_s |e| follows, not the integral so far
    assert np.all(np.abs(x_c[at]) <= 0.005 * 0.2)


#: A law without a storage function on a plant with friction: continuous and sampled.
NO_STORAGE = """description = "planar2, a PI law of my own (no storage function), with friction"
[robot]
name = "planar2"
[controller]
type = "position_law.py:PositionPI"
Kp = [40, 20]
Ki = [4, 2]
[plant]
viscous = 0.5
[reference]
type = "setpoint"
q = [0.1, 0.1]
[initial]
q = [0, 0]
[simulation]
duration = 0.3
solver = "rk4"
"""

#: The flows' residual against the law's work: a continuous run's work and friction are
#: the trapezoid rule on the run's 1 ms steps (second order: about 5e-5 of the work here); a
#: sampled run's are exact over each hold, and what is left is the RK4 steps' error (about
#: 7e-9 of the work here).
FLOWS_RTOL = {"continuous": 1e-3, "sampled": 1e-6}


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
def test_a_law_without_a_storage_function_gets_its_energy_flows_and_no_verdict(tmp_path, mode):
    folder = _folder(tmp_path)
    step = "dt = 0.001\npeak_refine = 1" if mode == "continuous" else "rate = 200"
    (folder / "pi.toml").write_text(NO_STORAGE + f'mode = "{mode}"\n{step}\n')
    r = armctl.run(folder / "pi.toml")
    flows = r.metrics["energy"]
    W, dH, D = flows["work_j"]["law"], flows["arm_energy_change_j"], flows["dissipation_j"]
    assert flows["storage_change_j"] is None and D > 0.01 * abs(W)  # friction takes its share
    # Delta H = W - D + residual, the residual small against the flows
    assert abs(flows["residual_j"] - (dH - W + D)) <= 1e-12 * abs(W)
    assert abs(flows["residual_j"]) <= FLOWS_RTOL[mode] * abs(W)
    text = r.summary()
    assert "no passivity verdict" in text and "non-increasing" not in text
    # a law with a storage function is monitored instead, with no flows
    assert "energy" not in armctl.run(folder / "slotine_li_circle.toml", overrides=SHORT).metrics


def test_a_users_law_animates(tmp_path):
    r = armctl.run(_folder(tmp_path) / "slotine_li_circle.toml", overrides=SHORT)
    gif = r.animate(tmp_path / "a.gif", fps=5, size=120)
    assert gif.is_file() and gif.stat().st_size > 0


def test_the_generated_c_of_a_users_law_equals_jax(tmp_path):
    from armctl import codegen
    from armctl.control import StateMeasurement

    if codegen.compiler() is None:
        pytest.skip("no C compiler")
    scn = load(_folder(tmp_path) / "slotine_li_circle.toml", SHORT)
    lib = codegen.load(scn)
    law = build(scn).controller
    rng = np.random.default_rng(3)
    k = 50
    q, qd = rng.uniform(-1, 1, (k, 3)), rng.uniform(-1, 1, (k, 3))
    ref = [rng.uniform(-1, 1, (k, 3)) for _ in range(3)]

    def jax_law(q, qd, q_d, qd_d, qdd_d):
        sample = JointSample(q=q_d, qd=qd_d, qdd=qdd_d)
        return law(0.0, StateMeasurement(q=q, qd=qd), sample, jnp.zeros(0))[0]

    u_j = np.asarray(jax.vmap(jax_law)(q, qd, *ref))
    u_c = np.array(
        [lib.law(0.0, q[i], qd[i], *(r[i] for r in ref), np.zeros(0))[0] for i in range(k)]
    )
    assert np.max(np.abs(u_c - u_j)) <= EQUAL_RTOL * np.max(np.abs(u_j))
    # the gains layout names the law's own fields
    assert {g.name for g in lib.gen.gains} >= {"K", "Lambda"}


def test_a_users_law_is_kept_on_disk_by_the_content_of_its_file(tmp_path):
    from armctl._programs import program_digest

    folder = _folder(tmp_path)
    law = type(build(load(folder / "slotine_li_circle.toml", SHORT)).controller)
    key = program_digest("run", [], None, law)
    assert key is not None  # a user's law is kept, as a shipped one is
    (folder / "my_laws.py").write_text((folder / "my_laws.py").read_text() + "\n# changed\n")
    changed = type(build(load(folder / "slotine_li_circle.toml", SHORT)).controller)
    assert changed is not law and program_digest("run", [], None, changed) != key


def test_armctl_tune_improves_a_users_law_on_its_own_scenario(tmp_path, capsys):
    """The tuner reads the law's declared ranges; its result beats the scenario's own gains
    (the scenario's gains are a candidate too, so it can never be worse)."""
    folder = _folder(tmp_path)
    out = tmp_path / "t"
    sets = ["--set", "simulation.duration=0.5", "--set", 'simulation.solver="rk4"']
    code = main(["tune", str(folder / "slotine_li_circle.toml"), "--budget", "16", "--refine",
                 "1", "--window", "0.25", "--out", str(out), "-q", *sets])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    rec = json.loads((out / "tuning.json").read_text())
    assert set(rec["search_space"]) == {"K", "Lambda"}  # the law's declared gains
    assert rec["beats_baseline"] and rec["best"]["cost"] < rec["baseline"]["cost"]
    tuned = load(out / "tuned.toml", allow_outside=True)  # it names the law's file
    assert tuned.controller_type.cls is type(build(tuned).controller)
