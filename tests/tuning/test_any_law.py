"""``armctl tune`` on laws other than the saturated PBC: the PD-PBC of a small scenario
file (one law, so its runs compile once for all three), ``--range`` and ``--hold``, a run
in which nothing is feasible, and a law that declares no range (short runs: a 2-link arm,
0.3 s of RK4)."""

import json
import tomllib

import numpy as np
import pytest

from armctl.cli.main import main
from armctl.errors import InputError
from armctl.scenario import build, load_scenario
from armctl.tuning import TuneOptions, plan

TINY = """\
description = "planar2 {law} tracking a sinusoid"
[robot]
name = "planar2"
[controller]
{controller}
[reference]
type = "sinusoid"
amplitude = [0.3, 0.2]
omega = 3.0
[simulation]
duration = 0.3
dt = 0.01
solver = "rk4"
"""
PDPBC = 'type = "pd_pbc"\nKp = [20, 10]\nKd = [2, 1]'
QUICK = ["--window", "0.1", "--budget", "8", "--batch", "4", "--no-plots", "-q"]


def _file(tmp_path, law: str, controller: str):
    p = tmp_path / f"{law}.toml"
    p.write_text(TINY.format(law=law, controller=controller))
    return p


def test_a_pd_pbc_is_tuned_within_its_declared_ranges(tmp_path):
    out = tmp_path / "t"
    scn = _file(tmp_path, "pd_pbc", PDPBC)
    assert main(["tune", str(scn), *QUICK, "--accept-worse", "--out", str(out)]) == 0
    rec = json.loads((out / "tuning.json").read_text())
    assert rec["law"] == "PDPBC" and rec["saturated_gain"] is None
    assert rec["saturation_bound"] is None
    space = rec["search_space"]
    assert list(space) == ["Kp", "Kd"] and space["Kp"]["scale"] == "log"
    samples = np.load(out / "samples.npz")
    assert samples["Kp"].shape == (8, 2) and samples["Kd"].shape == (8, 2)
    for name in ("Kp", "Kd"):
        lo, hi = np.asarray(space[name]["lo"]), np.asarray(space[name]["hi"])
        assert np.all(samples[name] >= lo * (1 - 1e-12)) and np.all(
            samples[name] <= hi * (1 + 1e-12)
        )
    # never worse than the scenario's own gains: a worse best is reported as such
    assert rec["best"]["cost"] < rec["baseline"]["cost"] or rec["status"] == "baseline_better"
    # the winner as a scenario file: the same law, its matrix gains written as diagonals
    tuned = tomllib.loads((out / "tuned.toml").read_text())
    assert tuned["controller"]["type"] == "pd_pbc"
    assert tuned["controller"]["Kp"] == rec["tuned_gains"]["Kp"]
    setup = build(load_scenario(str(out / "tuned.toml")))
    np.testing.assert_allclose(np.diag(np.asarray(setup.controller.Kd)), tuned["controller"]["Kd"])


def test_range_and_hold_choose_what_the_search_moves(tmp_path):
    out = tmp_path / "t"
    scn = _file(tmp_path, "pd_pbc", PDPBC)
    argv = ["tune", str(scn), *QUICK, "--range", "Kp=1:50", "--hold", "Kd", "--accept-worse"]
    assert main([*argv, "--out", str(out)]) == 0
    rec = json.loads((out / "tuning.json").read_text())
    assert list(rec["search_space"]) == ["Kp"]
    assert rec["search_space"]["Kp"]["lo"] == [1.0, 1.0]
    assert rec["search_space"]["Kp"]["hi"] == [50.0, 50.0]
    tuned = tomllib.loads((out / "tuned.toml").read_text())["controller"]
    assert tuned["Kd"] == [2, 1]  # held: as the scenario wrote it
    assert all(1.0 <= k <= 50.0 for k in tuned["Kp"])


def test_nothing_feasible_is_an_error_that_keeps_the_report(tmp_path, capsys):
    """Gains so stiff that every run commands more than planar2's torque limits."""
    out = tmp_path / "t"
    stiff = PDPBC.replace("Kp = [20, 10]", "Kp = [5000, 5000]")
    scn = _file(tmp_path, "pd_pbc", stiff)
    argv = ["tune", str(scn), *QUICK, "--range", "Kp=1000:10000", "--hold", "Kd"]
    assert main([*argv, "--out", str(out)]) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("armctl: error: tune: none of the 8 candidates")
    assert str(out) in err[0]
    rec = json.loads((out / "tuning.json").read_text())
    assert rec["status"] == "infeasible" and rec["feasible"] == 0
    assert not (out / "tuned.toml").exists()


#: A user's law with no declarations: its gains' shapes from the annotations only.
UNDECLARED = """
from typing import ClassVar

from jaxtyping import Array, Float

from armctl.control import AbstractController, StateMeasurement
from armctl.robots import AbstractRobot


class Undeclared(AbstractController):
    robot: AbstractRobot
    Kp: Float[Array, " n"]
    Kd: Float[Array, " n"]
    measurement: ClassVar = StateMeasurement

    def __call__(self, t, measurement, reference, state):
        e, ed = measurement.q - reference.q, measurement.qd - reference.qd
        return -self.Kp * e - self.Kd * ed, state
"""


@pytest.fixture
def undeclared(tmp_path):
    (tmp_path / "undeclared_law.py").write_text(UNDECLARED)
    return _file(
        tmp_path, "undeclared", 'type = "undeclared_law.py:Undeclared"\nKp = [20, 10]\nKd = [2, 1]'
    )


def test_a_law_without_declared_ranges_is_asked_for_them(undeclared, capsys, tmp_path):
    with pytest.raises(InputError, match=r"no search range for Kp, Kd; give one with --range Kp="):
        plan(str(undeclared), TuneOptions(budget=4))
    code = main(["tune", str(undeclared), "--budget", "4", "-q", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code != 0 and len(err) == 1 and "--range Kp=LO:HI" in err[0]
    p = plan(str(undeclared), TuneOptions(budget=4, ranges={"Kp": (1.0, 100.0)}, hold=("Kd",)))
    assert p.problem.space.names == ("Kp",) and not p.problem.space.axes[0].positive
    np.testing.assert_array_equal(p.baseline["Kp"], [20.0, 10.0])
