"""``armctl tune`` end to end on a tiny budget and short horizon."""

import json
import tomllib

import numpy as np
import pytest

from armctl.cli.main import main
from armctl.scenario import build, load_scenario

#: The scenario file keeps 6 significant digits of each gain.
ROUNDING_RTOL = 1e-3

SHORT = [
    "--set",
    "simulation.duration=0.5",
    "--set",
    'simulation.solver="heun"',
    "--window",
    "0.25",
    "--budget",
    "5",
    "--batch",
    "4",
    "--no-plots",
    "-q",
]


@pytest.fixture(scope="module")
def nominal(tmp_path_factory):
    """One tiny nominal tuning run, shared by the tests below (compiles once); with
    ``--accept-worse`` it writes its best candidate whether or not it beats (5.9)."""
    out = tmp_path_factory.mktemp("tune") / "t"
    assert main(["tune", "pera3-circle-sim", *SHORT, "--accept-worse", "--out", str(out)]) == 0
    return out


def test_a_winner_worse_than_the_baseline_is_not_written_as_tuned(nominal, tmp_path, capsys):
    out = tmp_path / "worse"  # the global sample alone: five points far from (5.9)
    assert main(["tune", "pera3-circle-sim", *SHORT, "--local", "0", "--out", str(out)]) == 0
    rec = json.loads((out / "tuning.json").read_text())
    assert rec["baseline"]["cost"] < rec["best"]["cost"]  # the case this test is about
    assert rec["status"] == "baseline_better" and rec["beats_baseline"] is False
    assert not (out / "tuned.toml").exists()
    err = capsys.readouterr().err
    assert "no candidate beats the scenario's own gains" in err and "--accept-worse" in err


def test_tune_writes_a_report_and_a_runnable_scenario(nominal, capsys):
    out = nominal
    rec = json.loads((out / "tuning.json").read_text())
    samples = np.load(out / "samples.npz")
    assert rec["evaluations"] == 5 and samples["cost"].shape == (5,)
    cost = samples["cost"]
    best = rec["best"]
    # the reported best is the minimum over every evaluated candidate
    assert best["cost"] == pytest.approx(np.min(cost[np.isfinite(cost)]))
    assert best["cost"] == pytest.approx(best["tracking"])  # objective tracking
    # hard constraints: alpha within the bound, torque within the limits
    assert rec["law"] == "SaturatedPBC" and rec["saturated_gain"] == "alpha"
    assert list(rec["search_space"]) == ["alpha", "beta", "Kc", "Rc"]
    bound = np.asarray(rec["saturation_bound"])
    assert np.all(np.asarray(samples["alpha"]) <= bound * (1 + 1e-12))
    assert np.all(np.asarray(best["max_abs_u"]) <= np.asarray(rec["torque_limits"]))
    np.testing.assert_array_equal(rec["history_best_so_far"], np.minimum.accumulate(cost))
    # the scenario's own gains are evaluated in the same setting
    assert rec["baseline"]["gains"]["alpha"] == [11.0, 1.7, 6.0]
    # the winner as a scenario file: loads, builds, carries the tuned gains
    tuned = tomllib.loads((out / "tuned.toml").read_text())
    assert tuned["controller"]["alpha"] == rec["tuned_gains"]["alpha"]
    np.testing.assert_allclose(tuned["controller"]["beta"], best["gains"]["beta"], rtol=1e-5)
    setup = build(load_scenario(str(out / "tuned.toml")))
    np.testing.assert_allclose(np.asarray(setup.controller.alpha), tuned["controller"]["alpha"])
    # the winner's re-run (gains as written) is consistent with the search's number:
    # its error over the whole run is at least the error over the window
    whole = max(rec["winner_run"]["max_abs_error"]["[0, T]"])
    assert whole >= best["tracking"] * (1 - ROUNDING_RTOL)
    assert max(rec["winner_run"]["max_abs_u"]) <= max(rec["torque_limits"])
    assert rec["plants"] == [{"mass_scale": 1.0, "extra_viscous": 0.0}]
    # an existing report is not overwritten without --force
    assert main(["tune", "pera3-circle-sim", *SHORT, "--out", str(out)]) != 0
    assert "--force" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, words",
    [
        (
            ["tune", "pera3-circle-pdpbc-sim", "--budget", "4", "--range", "Kq=1:2"],
            "PDPBC has no tunable parameter 'Kq'; choose from Kp, Kd",
        ),
        (["tune", "pera3-circle-sim", "--budget", "4", "--range", "alpha=0.5:2"], "fraction"),
        (["tune", "pera3-circle-sim", "--budget", "0"], "--budget"),
        (["tune", "pera3-circle-sim", "--budget", "4", "--objective", "speed"], "invalid choice"),
        (
            ["tune", "pera3-circle-exp", "--budget", "4", "--set", "hardware.noise=1"],
            "encoder noise",
        ),
    ],
)
def test_tune_errors_are_one_line(argv, words, capsys, tmp_path):
    assert main([*argv, "--out", str(tmp_path / "x")]) != 0
    err = capsys.readouterr().err
    assert err.startswith("armctl: error:") and err.count("\n") == 1 and words in err


def test_robust_tuning_scores_the_worst_plant(nominal, tmp_path, capsys):
    """Two plants (nominal, 20 % lighter with extra damping): the worst-case cost is at
    least the nominal one for the very same candidates (same seed)."""
    a, b = nominal, tmp_path / "b"
    assert main(["tune", "pera3-circle-sim", *SHORT, "--robust", "2", "--out", str(b)]) == 0
    nominal, robust = np.load(a / "samples.npz"), np.load(b / "samples.npz")
    np.testing.assert_allclose(nominal["alpha"], robust["alpha"])  # same candidates
    assert np.all(robust["tracking"] >= nominal["tracking"] * (1 - ROUNDING_RTOL))
    rec = json.loads((b / "tuning.json").read_text())
    assert rec["plants"][1] == {"mass_scale": pytest.approx(0.8), "extra_viscous": 0.5}
