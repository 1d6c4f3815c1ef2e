"""Scenario files are data: numbers may be safe arithmetic expressions
(``armctl._safe_eval``), nothing else runs; every refusal is one InputError."""

import pytest

import armctl  # noqa: F401
from armctl._safe_eval import MAX_DEPTH, MAX_LENGTH, compile_expression, number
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

#: the longest error line expected for an expression, characters
MAX_MESSAGE = 200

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


#: wrong numbers of arguments: each was a TypeError before
WRONG_ARITY = ["atan2(1)", "sqrt(1, 2)", "sin()", "atan2(1, 2, 3)", "abs()", "log(1, 2)"]
#: too long or too deep: RecursionError or MemoryError before (a 100,000-term sum)
TOO_BIG = [
    "1" + "+1" * 100_000,
    "-" * 100_000 + "1",
    "-" * 900 + "1",
    "(" * 300 + "1" + ")" * 300,
    "sin(" * 120 + "1" + ")" * 120,
]


@pytest.mark.parametrize("text", WRONG_ARITY)
def test_a_wrong_number_of_arguments_is_one_line(text):
    with pytest.raises(InputError, match=r"takes \d arguments?, got \d") as info:
        number(text, "x")
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("text", TOO_BIG, ids=lambda t: f"{t[:8]}...{len(t)}")
def test_long_or_deep_expressions_are_refused_in_one_short_line(text):
    with pytest.raises(InputError) as info:
        number(text, "x")
    msg = str(info.value)
    assert "\n" not in msg and len(msg) < MAX_MESSAGE
    assert f"{MAX_LENGTH}" in msg or f"{MAX_DEPTH}" in msg or "nested" in msg


def test_abs_works_on_floats_and_limits_admit_real_expressions():
    """``abs`` is in the grammar (math has no ``abs``); a long but shallow curve is fine."""
    assert number("abs(-2)", "x") == 2.0
    series = "+".join(f"0.01*sin({k}*t)" for k in range(1, 50))  # 49 terms, 735 characters
    assert len(series) < MAX_LENGTH
    assert compile_expression(series, ("t",))(t=0.0) == 0.0


def test_an_echoed_expression_is_short_and_escaped():
    with pytest.raises(InputError) as info:
        number("1 +\x1b[31m 2\r", "x")
    assert "\x1b" not in str(info.value) and "\r" not in str(info.value)
