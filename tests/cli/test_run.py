"""``armctl run`` / ``armctl list`` through ``armctl.cli.main.main``, and the thesis's claims
for pera3-circle-sim measured on one end-to-end run."""

import contextlib
import io
import json

import numpy as np
import pytest

from armctl.cli.main import main
from armctl.robots import get_robot
from armctl.scenario.parts import scenario_path

BASE = scenario_path("pera3-circle-sim").read_text()

#: A cheap scenario for the CLI's own behaviour: 2-link arm, joint PD, 0.2 s, fixed RK4.
TINY = """
description = "tiny: planar2 joint PD to a set point"
[robot]
name = "planar2"
[controller]
type = "joint_pd"
Kp = [{kp}, {kp}]
Kd = [1, 1]
[reference]
type = "setpoint"
q = [0.5, 0.5]
[simulation]
duration = {duration}
dt = 0.01
solver = "rk4"
"""


def run_main(args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(args)
    return code, out.getvalue(), err.getvalue()


def assert_one_line_error(code, err, *needles):
    assert code != 0
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("armctl: error: ")
    for n in needles:
        assert n in lines[0], lines[0]


# -- validation errors: one line, non-zero, no traceback ----------------------------------


@pytest.mark.parametrize(
    ("old", "new", "needles"),
    [
        ("beta = [40, 30, 30]", "beta = [40, 30, 30", ("s.toml:", "TOML syntax error")),
        ("Kc = [1, 2, 0.1]", "K_c = [1, 2, 0.1]", ("unknown key 'K_c'", "did you mean 'Kc'?")),
        ("duration = 20", "duration = [20]", ("[simulation] duration: expected a number",)),
        ("duration = 20\n", "\n", ("missing required key 'duration'",)),
        ("Rc = [0.4, 0.11, 0.5]", "Rc = [0.4, 0, 0.5]", ("Rc must be positive definite",)),
    ],
    ids=["syntax", "unknown-key", "wrong-type", "missing", "gain"],
)
def test_scenario_errors(tmp_path, old, new, needles):
    p = tmp_path / "s.toml"
    p.write_text(BASE.replace(old, new))
    code, out, err = run_main(["run", str(p), "--out", str(tmp_path / "o")])
    assert_one_line_error(code, err, *needles)
    assert not (tmp_path / "o").exists()


def test_gain_error_line(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(BASE.replace("Kc = [1, 2, 0.1]", "Kc = [[1, 2, 0], [0, 2, 0], [0, 0, 1]]"))
    code, _, err = run_main(["run", str(p), "--out", str(tmp_path / "o")])
    assert_one_line_error(code, err, "s.toml: [controller]", "Kc must be symmetric")


def test_bad_override_and_unknown_scenario(tmp_path):
    code, _, err = run_main(["run", "pera3-circle-sim", "--set", "controler.alpha=[1,2,3]"])
    assert_one_line_error(code, err, "unknown section 'controler'", "did you mean 'controller'")
    code, _, err = run_main(["run", "pera3-circle-sm"])
    assert_one_line_error(code, err, "unknown scenario", "did you mean 'pera3-circle-sim'")


def test_list():
    code, out, _ = run_main(["list"])
    assert code == 0
    line = next(x for x in out.splitlines() if x.startswith("pera3-circle-sim "))
    assert "Theorem 4.3" in line
    code, out, _ = run_main(["list", "--types"])
    assert code == 0 and "saturated_pbc" in out and "phased" in out


# -- results folder: --force, divergence ---------------------------------------------------


def test_force_and_existing_results(tmp_path):
    scn = tmp_path / "tiny.toml"
    scn.write_text(TINY.format(kp=10, duration=0.2))
    out = tmp_path / "res"
    code, stdout, err = run_main(["run", str(scn), "--out", str(out), "--no-plots", "-q"])
    assert code == 0, err
    assert err == ""  # --quiet: no progress
    assert "settle time" in stdout
    first = json.loads((out / "metrics.json").read_text())
    code, _, err = run_main(["run", str(scn), "--out", str(out), "--no-plots"])
    assert_one_line_error(code, err, "already holds results", "--force")
    code, _, err = run_main(
        [
            "run",
            str(scn),
            "--out",
            str(out),
            "--no-plots",
            "--force",
            "-q",
            "--set",
            "controller.Kd=[2, 2]",
        ]  # fmt: skip
    )
    assert code == 0, err
    second = json.loads((out / "metrics.json").read_text())
    assert first["scenario"]["controller"]["Kd"] == [1.0, 1.0]
    assert second["scenario"]["controller"]["Kd"] == [2.0, 2.0]
    assert not [p.name for p in out.iterdir() if p.name.endswith(".tmp")]


def test_diverging_run_keeps_the_partial_trajectory(tmp_path):
    scn = tmp_path / "unstable.toml"
    # positive feedback; the same duration as above, so the compiled run is reused
    scn.write_text(TINY.format(kp=-400, duration=0.2))
    out = tmp_path / "res"
    code, _, err = run_main(["run", str(scn), "--out", str(out), "--no-plots", "-q"])
    assert_one_line_error(code, err, "diverged", "partial results written to")
    data = np.load(out / "trajectory.npz")
    assert 1 < len(data["t"]) < 21 and np.all(np.isfinite(data["q"]))
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "diverged" and 0 < m["diverged_at"] < 0.2


# -- one end-to-end run of the thesis scenario ---------------------------------------------


@pytest.fixture(scope="module")
def thesis_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("pera3-circle-sim")
    code, stdout, err = run_main(["run", "pera3-circle-sim", "--out", str(out)])
    assert code == 0, err
    return out, stdout, err, json.loads((out / "metrics.json").read_text())


def test_end_to_end_outputs(thesis_run):
    out, stdout, err, m = thesis_run
    for name in ("metrics.json", "trajectory.npz", "positions.png", "positions_first_second.png",
                 "errors.png", "inputs.png", "arm3d.png"):  # fmt: skip
        assert (out / name).stat().st_size > 0, name
    assert "compiling and running" in err and "done in" in err and "warning" not in err
    assert "settle time" in stdout and "Lyapunov" in stdout
    for key in ("max_abs_error", "mean_abs_error"):
        assert set(m[key]) >= {"[1, T]", "[5, T]"} and len(m[key]["[1, T]"]) == 3
    assert m["scenario"]["controller"]["alpha"] == [11.0, 1.7, 6.0]
    assert m["status"] == "completed" and m["samples"] == 4001
    data = np.load(out / "trajectory.npz")
    assert data["q"].shape == (4001, 3) and data["t"][-1] == pytest.approx(20.0)


# Measured by armctl on pera3-circle-sim (pera3-thesis model, gains (5.9), dopri8, 5 ms).
# The tolerances are tight on purpose: a change of model, law or integrator that moves
# these figures should be noticed and the documented numbers updated.
SETTLE_TIME = 0.325  # s, all joints within 0.01 rad for good
SETTLE_TOL = 0.005  # s: one saved sample
Q3_OVERSHOOT = 0.4499  # rad, the elbow passes its reference by this much (~39 % of 1.141)
Q3_OVERSHOOT_TOL = 1e-3  # rad
Q3_SETTLE_TIME = 0.24  # s, the elbow alone back within 0.01 rad after its overshoot
Q1_PEAK = 0.1607  # rad, the shoulder-pitch excursion caused by the elbow's motion (L1342)
Q1_PEAK_TOL = 1e-3  # rad
MAX_ERROR_AFTER_1S = (0.003017, 0.006696, 0.0005172)  # rad, [1, T]
MAX_ERROR_AFTER_5S = (0.0006012, 0.002811, 0.0004318)  # rad, [5, T]
ERROR_RTOL = 0.01  # relative


def test_thesis_convergence_well_within_one_second(thesis_run):
    """000 L1350: "Convergence is achieved well within one second"."""
    m = thesis_run[3]
    assert m["settle_time"] == pytest.approx(SETTLE_TIME, abs=SETTLE_TOL)
    assert m["settle_time"] < 0.5  # the sentence holds: about a third of a second


def test_thesis_elbow_overshoot(thesis_run):
    """000 L1350: "the overshoot of the elbow pitch joint (q3) is small and rapidly rejected".

    armctl measures a 0.45 rad overshoot (39 % of the initial 1.14 rad error) that is
    rejected by 0.24 s: rapid, but not small.
    """
    m = thesis_run[3]
    assert m["overshoot"][2] == pytest.approx(Q3_OVERSHOOT, abs=Q3_OVERSHOOT_TOL)
    assert m["overshoot_relative"][2] == pytest.approx(Q3_OVERSHOOT / 1.141021, abs=1e-3)
    assert m["settle_time_per_joint"][2] == pytest.approx(Q3_SETTLE_TIME, abs=SETTLE_TOL)


def test_thesis_shoulder_response_and_tracking(thesis_run):
    m = thesis_run[3]
    assert m["max_abs_error"]["[0, T]"][0] == pytest.approx(Q1_PEAK, abs=Q1_PEAK_TOL)
    np.testing.assert_allclose(m["max_abs_error"]["[1, T]"], MAX_ERROR_AFTER_1S, rtol=ERROR_RTOL)
    np.testing.assert_allclose(m["max_abs_error"]["[5, T]"], MAX_ERROR_AFTER_5S, rtol=ERROR_RTOL)


def test_thesis_lyapunov_nonincreasing(thesis_run):
    """Theorem 4.3: the storage function (4.35) does not increase along the run."""
    m = thesis_run[3]
    assert m["lyapunov_nonincreasing"] is True
    assert m["lyapunov_max_increase"] < 0
    assert m["lyapunov_final"] < 1e-6 * m["lyapunov_initial"]


def test_thesis_alpha_keeps_torques_within_limits(thesis_run):
    """(5.7)/(5.8): alpha below the bound keeps |u| within the torque limits (3.14)."""
    m = thesis_run[3]
    limits = np.asarray(get_robot("pera3-thesis").torque_limits)
    assert np.all(np.asarray(m["max_abs_u"]) <= limits)


def test_existing_thesis_results_are_not_overwritten(thesis_run):
    out = thesis_run[0]
    code, _, err = run_main(["run", "pera3-circle-sim", "--out", str(out)])
    assert_one_line_error(code, err, "already holds results")
