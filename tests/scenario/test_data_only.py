"""Scenario files are data: numbers may be safe arithmetic expressions
(``armctl._safe_eval``), nothing else runs; every refusal is one InputError."""

import pytest

import armctl  # noqa: F401
from armctl._safe_eval import compile_expression, number
from armctl.errors import InputError, ScenarioError
from armctl.scenario import load_scenario

HOSTILE = [
    "__import__('os').system('touch PWNED')",
    "(1).__class__.__bases__",
    "open('/etc/passwd')",
    "[x for x in (1, 2)]",
    "lambda: 1",
    "f'{1}'",
    "'a' * 3",
    "exec('1')",
    "globals()",
    "pi.real",
    "(1, 2)[0]",
    "1 if 1 else 2",
    "1 < 2",
    "x",  # an unknown name
    "sqrt",  # a function is not a number
]

REFUSED_VALUES = ["1/0", "log(0)", "sqrt(-1)", "(-8)**(1/3)", "9**9**9", "1e308*10"]


@pytest.mark.parametrize("text", HOSTILE)
def test_hostile_expressions_are_refused_without_running(text, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(InputError):
        number(text, "x")
    assert not (tmp_path / "PWNED").exists()


@pytest.mark.parametrize("text", REFUSED_VALUES)
def test_arithmetic_errors_are_input_errors(text):
    with pytest.raises(InputError):
        number(text, "x")


def test_the_documented_subset_works():
    assert number("asin(0.2/0.48)", "x") == pytest.approx(0.43, abs=1e-3)
    assert number("-90*deg", "x") == pytest.approx(-1.5707963267948966)
    assert compile_expression("0.1*cos(t)", ("t",))(t=0.0) == pytest.approx(0.1)


def test_a_hostile_expression_in_a_scenario_file_is_a_scenario_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ScenarioError, match="not allowed|unknown|expected"):
        load_scenario("pera3-circle-sim", ['controller.alpha=["__import__(\\"os\\")", 1, 1]'])
    assert list(tmp_path.iterdir()) == []
