"""armctl.scenario.drawing_scenario: the drawing scenario of ``armctl draw``'s options."""

import pytest

from armctl.errors import ArmctlError, InputError
from armctl.scenario import drawing_scenario, parse_length


@pytest.mark.parametrize(
    ("text", "metres"), [("3mm", 0.003), ("-0.4cm", -0.004), ("0.002", 0.002), ("1e-3 m", 0.001)]
)
def test_lengths(text, metres):
    assert parse_length(text) == pytest.approx(metres)


@pytest.mark.parametrize(
    ("text", "message"),
    [("mm", "cannot read"), ("6cm", "not a misplacement"), ("inf", "cannot read")],
)
def test_bad_lengths(text, message):
    with pytest.raises(InputError, match=message):
        parse_length(text)


def test_options_give_the_scenario_the_command_line_would():
    scn = drawing_scenario("heart", method="inverse_free", offset="-3mm", periods=3, period=12)
    assert scn.kind == "drawing" and scn.name == "draw-pera3-heart"
    assert scn.data["drawing"] == {"methods": ["inverse_free"], "periods": 3, "offsets": [-0.003]}
    assert scn.data["shape"]["period"] == 12.0


def test_all_methods_and_a_scenario_file_with_overrides():
    scn = drawing_scenario(scenario="pera3-draw-circle", method="all", offset=0.001)
    assert scn.data["drawing"]["methods"] == ["plain", "heuristic", "force", "inverse_free"]
    assert scn.data["drawing"]["offsets"] == [0.001]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({}, "give a SHAPE"),
        ({"shape": "square"}, "unknown shape 'square'"),
        ({"shape": "heart", "periods": 1}, "at least 2"),
        ({"shape": "heart", "period": 0.5}, "between 1 and 600"),
        ({"shape": "heart", "method": "ik"}, "unknown drawing method"),
        ({"shape": "heart", "scenario": "pera3-draw-heart"}, "not both"),
        ({"scenario": "pera3-draw-heart", "robot": "pera5"}, "--robot does not combine"),
        ({"scenario": "pera3-circle-sim"}, "not a drawing scenario"),
    ],
)
def test_each_bad_option_is_one_error(kwargs, message):
    with pytest.raises(ArmctlError, match=message):
        drawing_scenario(**kwargs)
