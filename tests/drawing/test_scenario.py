"""Drawing scenario files: the shipped ones validate and build; a mistake is one clear error."""

import pytest

from armctl.drawing import METHODS
from armctl.errors import ScenarioError
from armctl.scenario import load_scenario as load_drawing_scenario
from armctl.scenario import scenario_from_dict as drawing_scenario_from_dict
from armctl.scenario._spec._drawing import scenario_runs
from armctl.scenario.parts import read_toml, scenario_path

SHIPPED = ("pera3-draw-circle", "pera3-draw-lemniscate", "pera3-draw-heart", "pera5-draw-circle")


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_drawing_scenarios_validate(name):
    scn = load_drawing_scenario(name)
    assert "\n" not in scn.description
    d = scn.data
    assert d["drawing"]["methods"] == list(METHODS)
    assert d["drawing"]["offsets"] == [-0.004, 0.0, 0.004]
    assert d["simulation"]["rate"] == 200.0


def test_a_shipped_scenario_builds_twelve_runs():
    task, runs = scenario_runs(load_drawing_scenario("pera3-draw-heart"))
    assert task.shape_name == "heart" and len(runs) == 12
    method, offset, setup = runs[0]
    assert (method, offset) == ("plain", -0.004)
    assert float(setup.canvas.friction) == 0.3 and float(setup.marker.travel) == 0.005
    assert tuple(float(x) for x in setup.heuristic.limits) == (3.3, 750.0, 3.3, 450.0)  # (5.32)


def base() -> dict:
    raw, _ = read_toml(scenario_path("pera3-draw-circle"))
    return raw


def error_of(raw) -> str:
    with pytest.raises(ScenarioError) as info:
        drawing_scenario_from_dict(raw, name="s.toml")
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def test_misspelt_key_and_section():
    raw = base()
    raw["marker"]["stifness"] = 1.0
    assert "unknown key 'stifness'" in error_of(raw) and "did you mean 'stiffness'" in error_of(raw)
    raw = base()
    raw["canvass"] = raw.pop("canvas")
    assert "unknown section 'canvass'" in error_of(raw)


@pytest.mark.parametrize(
    ("section", "key", "value", "needle"),
    [
        ("robot", "name", "wam4", "not one of pera3, pera5"),
        ("shape", "type", "star", "not one of circle"),
        ("drawing", "methods", ["plain", "forse"], "did you mean 'force'"),
        ("drawing", "periods", 1, "at least 2"),
        ("heuristic", "limits", [1, 2, 3], "4 numbers"),
        ("heuristic", "limits", "thesys", "not one of"),
        ("controller", "alpha", [11, 2], "expected 3 numbers"),
        ("canvas", "tilt", [0.1], "2 angles"),
        ("shape", "center", [0.0], "expected 2 numbers"),
        ("simulation", "solver", "rk5", "not one of"),
    ],
)
def test_bad_values_are_one_line_errors(section, key, value, needle):
    raw = base()
    raw.setdefault(section, {})[key] = value
    assert needle in error_of(raw)


def test_missing_required_parts():
    raw = base()
    del raw["shape"]
    assert "missing required section [shape]" in error_of(raw)
    raw = base()
    del raw["shape"]["type"]
    assert "missing required key 'type'" in error_of(raw)


def test_user_shapes_from_points_and_expressions():
    raw = base()
    raw["shape"] = {
        "type": "points",
        "points": [[-0.1, -0.25], [0.1, -0.25], [0.1, -0.4], [-0.1, -0.4]],
        "period": 12,
    }
    raw["drawing"] = {"methods": ["force"], "offsets": [0.0]}
    task, runs = scenario_runs(drawing_scenario_from_dict(raw, name="square.toml"))
    assert task.shape_name == "polylineshape" and len(runs) == 1 and task.fit.cartesian_max < 5e-3
    raw["shape"] = {"type": "parametric", "u": "0.1*t", "v": "-0.3", "period": 10}
    with pytest.raises(ScenarioError, match="does not close"):
        scenario_runs(drawing_scenario_from_dict(raw, name="line.toml"))
