"""Every public argument of ``armctl.run``, ``armctl.load``, ``Result.save`` and
``armctl.tuning.tune`` of the wrong type or value is one ArmctlError line, raised before
anything runs (no bare TypeError from deep inside, no string iterated character by
character, no partial ``limits`` dict that fails with a KeyError)."""

import pytest

import armctl
import armctl.tuning
from armctl.errors import ArmctlError, InputError
from armctl.scenario import LIMITS, Result, SimulationResult, load
from armctl.scenario.parts import check_limits

NAME = "pera3-circle-sim"

#: (argument, a wrong value, what the line says); each is refused before any simulation
RUN_BAD = [
    ("scenario", 3, "expected a scenario name, a path or a Scenario"),
    ("scenario", "", "got an empty name"),
    ("overrides", "simulation.duration=0.1", "got one string"),
    ("overrides", {"simulation.duration": 1}, "got dict"),
    ("overrides", 5, "got int"),
    ("overrides", ["simulation.duration=0.1", 2], "an entry is int 2"),
    ("out", 5, "out must be a folder path"),
    ("out", b"o", "out must be a folder path"),
    ("out", "", "out must be a folder path"),
    ("progress", 5, "progress must be None, a callable"),
    ("cluster", 5, "cluster must be an address"),
    ("resume", "yes", "resume must be True or False"),
    ("batch", "2", "batch must be a whole number"),
    ("batch", 2.0, "batch must be a whole number"),
    ("batch", True, "batch must be a whole number"),
    ("batch", 0, "--batch applies to [sweep] scenarios"),
    ("force", 1, "force must be True or False"),
    ("limits", [1], "limits must be a dict"),
    ("limits", {"stepz": 1}, "unknown key 'stepz' (did you mean 'steps'?)"),
    ("limits", {"steps": -1}, "limits['steps'] must be a positive finite number"),
    ("limits", {"steps": float("nan")}, "must be a positive finite number"),
    ("limits", {"steps": "1e9"}, "limits['steps'] must be a number"),
    ("limits", {"steps": True}, "limits['steps'] must be a number"),
    ("limits", {"joints": 1}, "beyond the limit of 1"),  # a partial dict is the defaults +
    ("allow_outside", "no", "allow_outside must be True or False"),
    ("allow_code", 1, "allow_code must be True or False"),
    ("throw", "yes", "throw must be True or False"),
]
LOAD_BAD = [
    ("scenario", 3, "expected a scenario name"),
    ("overrides", "simulation.duration=0.1", "got one string"),
    ("allow_outside", "no", "allow_outside must be True or False"),
    ("limits", {"members": 0}, "must be a positive finite number"),
    ("allow_code", "no", "allow_code must be True or False"),
]
SAVE_BAD = [
    ("out", 5, "Result.save: out must be a folder path"),
    ("out", None, "Result.save: out must be a folder path"),
    ("data", "yes", "Result.save: data must be True or False"),
    ("figures", 0, "Result.save: figures must be True or False"),
    ("force", "yes", "Result.save: force must be True or False"),
    ("parallel", "yes", "Result.save: parallel must be True or False"),
]
TUNE_BAD = [
    ("budget", "4", "tune: budget must be a whole number"),
    ("budget", 0, "--budget must be at least 1"),
    ("objective", 3, "tune: objective must be one of tracking, energy, overshoot"),
    ("method", "grid", "tune: method must be one of sobol, random, es"),
    ("seed", 1.5, "tune: seed must be a whole number"),
    ("batch", None, "tune: batch must be a whole number"),
    ("window", "1", "tune: window must be a number"),
    ("max_error", float("inf"), "tune: max_error must be finite"),
    ("robust", "2", "tune: robust must be a whole number"),
    ("mass_range", None, "tune: mass_range must be a number"),
    ("viscous_max", [1], "tune: viscous_max must be a number"),
    ("viscous_scale", True, "tune: viscous_scale must be a number"),
    ("refine", 1.0, "tune: refine must be a whole number"),
    ("overrides", "a=b", "tune: overrides must be a list"),
    ("progress", 3, "tune: progress must be None, a callable"),
    ("cluster", "local", "tune: cluster must be an open armctl.cluster.Cluster"),
    ("out", 3, "tune: out must be a folder path"),
    ("accept_worse", 1, "tune: accept_worse must be True or False"),
    ("limits", {"budget": "x"}, "tune: limits['budget'] must be a number"),
    ("local", "0.5", "tune: local must be a number"),
    ("ranges", 5, "tune: ranges must be a dict"),
    ("ranges", {"Kp": 3}, "tune: ranges['Kp'] must be (lo, hi)"),
    ("hold", "alpha", "tune: hold must be a list of parameter names"),
]


def _one_line(info, needle):
    text = str(info.value)
    assert isinstance(info.value, ArmctlError) and "\n" not in text
    assert needle in text, text


@pytest.mark.parametrize(("arg", "value", "needle"), RUN_BAD, ids=lambda x: str(x)[:20])
def test_run_refuses_each_wrong_argument(arg, value, needle, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    kw = {"scenario": NAME, arg: value}
    with pytest.raises(ArmctlError) as info:
        armctl.run(kw.pop("scenario"), **kw)
    _one_line(info, needle)
    assert list(tmp_path.iterdir()) == []  # nothing written


@pytest.mark.parametrize(("arg", "value", "needle"), LOAD_BAD, ids=lambda x: str(x)[:20])
def test_load_refuses_each_wrong_argument(arg, value, needle):
    kw = {"scenario": NAME, arg: value}
    with pytest.raises(ArmctlError) as info:
        armctl.load(kw.pop("scenario"), **kw)
    _one_line(info, needle)


def _result() -> Result:
    import numpy as np

    return SimulationResult(scenario=load("planar2-joint-gyro"), metrics={"status": "completed"},
                  arrays={"t": np.zeros(2)})  # fmt: skip


@pytest.mark.parametrize(("arg", "value", "needle"), SAVE_BAD, ids=lambda x: str(x)[:20])
def test_save_refuses_each_wrong_argument(arg, value, needle, tmp_path):
    kw = {"out": tmp_path / "o", arg: value}
    with pytest.raises(ArmctlError) as info:
        _result().save(kw.pop("out"), **kw)
    _one_line(info, needle)
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(("arg", "value", "needle"), TUNE_BAD, ids=lambda x: str(x)[:20])
def test_tune_refuses_each_wrong_argument(arg, value, needle):
    kw = {"budget": 4, arg: value}
    with pytest.raises(ArmctlError) as info:
        armctl.tuning.tune(NAME, **kw)
    _one_line(info, needle)


def test_every_public_argument_is_covered():
    """The tables above name every argument of the four functions (a new argument needs a
    case)."""
    import inspect

    for fn, table in ((armctl.run, RUN_BAD), (armctl.load, LOAD_BAD), (Result.save, SAVE_BAD),
                      (armctl.tuning.tune, TUNE_BAD)):  # fmt: skip
        names = set(inspect.signature(fn).parameters) - {"self"}
        assert names == {arg for arg, _, _ in table} | ({"scenario"} & names), fn.__name__


def test_a_partial_limits_dict_keeps_the_other_defaults():
    got = check_limits({"steps": 1e9})
    assert got == {**LIMITS, "steps": 1e9}
    with pytest.raises(InputError):
        check_limits({"steps": 0})
