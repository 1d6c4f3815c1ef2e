"""``[sweep]`` scenarios: one validated member per value, run batched where possible."""

import json

import pytest

from armctl.cli.main import main
from armctl.errors import ScenarioError
from armctl.scenario import load_scenario
from armctl.scenario._spec._loader import read_toml, scenario_from_dict, scenario_path


def test_sweep_members_carry_their_values():
    scn = load_scenario("planar2-gyro-kg-sweep")
    assert [m.data["controller"]["gyro_gain"] for m in scn.members] == [0, 20, 60, 100]
    assert scn.labels == ("k=0", "k=20", "k=60", "k=100")
    assert scn.data["sweep"]["set"] == "controller.gyro_gain"


def _raw(name="planar2-gyro-rho-sweep"):
    return read_toml(scenario_path(name))[0]


@pytest.mark.parametrize(
    ("sweep", "message"),
    [
        ({"set": "controller.rho", "value": [1]}, "unknown key 'value' (did you mean 'values'?)"),
        ({"set": "controler.rho", "values": [1]}, "did you mean 'controller'"),
        ({"set": "rho", "values": [1]}, "'section.key'"),
        ({"set": "controller.rho", "values": []}, "non-empty list"),
        ({"set": "controller.rho", "values": [1, 2], "labels": ["a"]}, "one string per value"),
        ({"set": "controller.rho", "values": ["fast"]}, "[sweep] member"),
    ],
)
def test_bad_sweeps(sweep, message):
    raw = _raw()
    raw["sweep"] = sweep
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(raw, name="x")
    assert message in str(info.value)


def test_sweep_runs_batched_and_writes_one_record_per_run(tmp_path, capsys):
    out = tmp_path / "rho"
    code = main(
        ["run", "planar2-gyro-rho-sweep", "--out", str(out), "-q", "--set", "simulation.duration=1"]
    )
    assert code == 0
    rec = json.loads((out / "metrics.json").read_text())
    assert rec["batched"] is True
    assert [r["label"] for r in rec["runs"]] == ["rho=3", "rho=10", "rho=30", "rho=60", "rho=100"]
    for r in rec["runs"]:
        for key in ("max_path_deviation_m", "final_distance_m", "reach_time_s", "max_abs_torque"):
            assert key in r
    assert (out / "path.png").exists()
