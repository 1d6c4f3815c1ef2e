"""``[sweep]`` scenarios: one validated member per value, run batched where possible."""

import json

import pytest

from armctl.cli.main import main
from armctl.errors import ScenarioError
from armctl.scenario import load_scenario, scenario_from_dict
from armctl.scenario.parts import read_toml, scenario_path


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


def test_a_sweep_builds_each_distinct_robot_once(tmp_path, monkeypatch):
    """A sweep's members are validated in cheap steps: the robot of a file is read and
    checked once for all members that share its table (the 100,000-member sweep rebuilt it
    per member, minutes without a word), once more per distinct table."""
    import armctl.scenario._spec._robot_table as loader

    (tmp_path / "r.toml").write_text(
        'name = "tiny"\n[[joint]]\ndh = [0, 0, 0, 0]\nmass = 1.0\ncom = [0.1, 0, 0]\n'
        "inertia = [0.01, 0.01, 0.01, 0, 0, 0]\n[[joint]]\ndh = [0, 0.3, 0, 0]\nmass = 0.5\n"
        "com = [0.1, 0, 0]\ninertia = [0.01, 0.01, 0.01, 0, 0, 0]\n"
    )
    real, calls = loader.load_robot_file, []
    monkeypatch.setattr(loader, "load_robot_file", lambda p: calls.append(p) or real(p))
    raw = {
        "description": "d",
        "robot": {"file": "r.toml"},
        "controller": {"type": "joint_pd", "Kp": [1, 1], "Kd": [1, 1]},
        "reference": {"type": "setpoint", "q": [0.1, 0.1]},
        "simulation": {"duration": 0.1},
        "sweep": {"set": "controller.Kp", "values": [[k, k] for k in range(1, 41)]},
    }
    scn = scenario_from_dict(raw, name="s", path=tmp_path / "s.toml")
    assert len(scn.members) == 40 and len(calls) == 1
    raw["sweep"] = {"set": "robot.mass_scale", "values": [1.0, 1.0, 2.0]}
    calls.clear()
    scenario_from_dict(raw, name="s", path=tmp_path / "s.toml")
    assert len(calls) == 2  # the base's table (1.0, the default) and 2.0
