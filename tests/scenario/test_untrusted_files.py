"""Scenario files from elsewhere: they name only files under their own folder, deep nesting
and control characters are one-line errors, and every phase starts before the run ends."""

import os

import pytest

import armctl  # noqa: F401
from armctl.errors import ScenarioError
from armctl.scenario import load_scenario, scenario_from_dict
from armctl.scenario.parts import scenario_path

TINY = """\
description = "tiny"
[robot]
{robot}
[controller]
type = "joint_pd"
Kp = [10, 10]
Kd = [1, 1]
[reference]
type = "setpoint"
q = [0.5, 0.5]
[simulation]
duration = 0.2
"""
ROBOT = scenario_path("planar2-joint-gyro").parent / "robots" / "planar2-free.toml"


def _error(path, **kw) -> str:
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(path), **kw)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def _scenario(folder, robot_line: str):
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / "s.toml"
    p.write_text(TINY.format(robot=robot_line))
    return p


@pytest.mark.parametrize(
    "name", ["/etc/passwd", "../outside.toml", "../../nope/x.toml", "sub/../../outside.toml"]
)
def test_a_file_outside_the_scenario_folder_is_refused_without_a_look(tmp_path, name):
    (tmp_path / "outside.toml").write_text('name = "secret"\nsecret_key = 1\n')
    msg = _error(_scenario(tmp_path / "a", f'file = "{name}"'))
    assert "not under the scenario's folder" in msg and "secret" not in msg


def test_the_error_does_not_say_whether_the_other_file_exists(tmp_path):
    (tmp_path / "there.toml").write_text(ROBOT.read_text())
    there = _error(_scenario(tmp_path / "a", 'file = "../there.toml"'))
    absent = _error(_scenario(tmp_path / "b", 'file = "../absent.toml"'))
    assert there.replace("there", "X").replace("/a/", "/_/") == absent.replace(
        "absent", "X"
    ).replace("/b/", "/_/")


def test_a_link_out_of_the_folder_is_outside(tmp_path):
    (tmp_path / "r.toml").write_text(ROBOT.read_text())
    folder = tmp_path / "a"
    folder.mkdir()
    os.symlink(tmp_path / "r.toml", folder / "r.toml")
    assert "not under" in _error(_scenario(folder, 'file = "r.toml"'))


def test_allow_outside_permits_other_files(tmp_path):
    (tmp_path / "r.toml").write_text(ROBOT.read_text())
    p = _scenario(tmp_path / "a", 'file = "../r.toml"')
    assert load_scenario(str(p), allow_outside=True).robot.n == 2
    inside = _scenario(tmp_path, 'file = "r.toml"')  # under its own folder: no option needed
    assert load_scenario(str(inside)).robot.n == 2


def test_a_dict_scenario_names_files_under_the_current_folder(tmp_path, monkeypatch):
    import tomllib

    (tmp_path / "r.toml").write_text(ROBOT.read_text())
    monkeypatch.chdir(tmp_path / ".")
    raw = tomllib.loads(TINY.format(robot='file = "r.toml"'))
    assert scenario_from_dict(raw).robot.n == 2
    raw["robot"]["file"] = str(ROBOT)
    with pytest.raises(ScenarioError, match="not under"):
        scenario_from_dict(raw)
    assert scenario_from_dict(raw, allow_outside=True).robot.n == 2


@pytest.mark.parametrize("depth", [200, 5000])
def test_deeply_nested_toml_is_one_line(tmp_path, depth):
    p = tmp_path / "s.toml"
    p.write_text(
        TINY.format(robot='name = "planar2"') + "[initial]\nq = " + "[" * depth + "]" * depth
    )
    assert "nested" in _error(p)


def test_deeply_nested_dicts_and_overrides_are_one_line():
    raw: dict = {"description": "x"}
    node = raw
    for _ in range(5000):
        node["a"] = {}
        node = node["a"]
    with pytest.raises(ScenarioError, match="nested deeper"):
        scenario_from_dict(raw)
    with pytest.raises(ScenarioError, match="nested too deeply"):
        load_scenario("pera3-circle-sim", ["initial.q=" + "[" * 5000 + "]" * 5000])


@pytest.mark.parametrize("text", ["\x1b[2J\x1b[31mred", "over\rwritten", "bell\x07", "nul\x00"])
def test_a_description_with_control_characters_is_refused(tmp_path, text):
    import json

    p = tmp_path / "s.toml"
    body = TINY.format(robot='name = "planar2"')
    p.write_text(body.replace('"tiny"', json.dumps(text), 1))
    msg = _error(p)
    assert "control characters" in msg and msg.isprintable()


def test_names_echoed_in_errors_are_escaped(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(TINY.format(robot='name = "planar2"') + '"\\u001b[31m" = 1\n')
    msg = _error(p)
    assert msg.isprintable() and "\\x1b" in msg


@pytest.mark.parametrize("start", [0.2, 5.0])
def test_a_phase_that_starts_after_the_run_ends_is_refused(start):
    with pytest.raises(ScenarioError, match=r"phases.2.start: the phase starts at"):
        load_scenario(
            "pera3-circle-exp", ["simulation.duration=0.2", f"reference.phases.2.start={start}"]
        )
    scn = load_scenario(
        "pera3-circle-exp", ["simulation.duration=0.2", "reference.phases.2.start=0.1"]
    )
    assert scn.data["reference"]["phases"][1]["start"] == 0.1


def test_values_python_cannot_print_or_look_up_are_one_line(tmp_path):
    """An integer past Python's 4300-digit text limit, a non-string key, a file name the
    system cannot look up: each was a raw ValueError, AttributeError or OSError."""
    import tomllib

    raw = tomllib.loads(TINY.format(robot='name = "planar2"'))
    for edit, match in (
        (lambda d: d["simulation"].update(duration=10**5000), "too large"),
        (lambda d: d["simulation"].update(solver=10**5000), "expected a string"),
        (lambda d: d["controller"].update({5: 1}), "a key must be a string"),
        (lambda d: d.update({3: {}}), "a key must be a string"),
        (lambda d: d.update(robot={"file": "a" * 5000}), "no robot file"),
    ):
        d = __import__("copy").deepcopy(raw)
        edit(d)
        with pytest.raises(ScenarioError, match=match):
            scenario_from_dict(d, allow_outside=True)
    p = tmp_path / "s.toml"
    p.write_text(TINY.format(robot='name = "planar2"').replace("0.2", "9" * 5000))
    assert "too large" in _error(p)
    with pytest.raises(ScenarioError, match="too large"):
        load_scenario("pera3-circle-sim", ["simulation.duration=" + "9" * 5000])
