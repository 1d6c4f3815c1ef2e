"""The one registry: the shipped types and a user's are entries of one kind, made from their
classes by the same functions, found by one lookup; nothing registers another way."""

import ast
import warnings
from importlib import metadata
from pathlib import Path

import pytest

import armctl
from armctl.control import PDPBC, parameters
from armctl.errors import ScenarioError
from armctl.scenario import (
    CONTROLLERS,
    REFERENCES,
    ControllerType,
    Key,
    TypeEntry,
    build,
    load,
    register_controller,
    scenario_from_dict,
)
from armctl.scenario._types import _builtin, _plugins
from armctl.scenario._types._entry import controller_type
from armctl.scenario.parts import lookup

SRC = Path(armctl.__file__).resolve().parent
#: The modules that may make or register entries: the entry kind, the built-in table, the
#: registry (with its deprecated shim) and the plug-in loader.
REGISTRY = {
    "scenario/_types/_entry.py",
    "scenario/_types/_builtin.py",
    "scenario/_types/_registry.py",
    "scenario/_types/_plugins.py",
}


def test_every_shipped_type_is_an_entry_made_from_its_class():
    for table in (_builtin.BUILTIN_CONTROLLERS, _builtin.BUILTIN_REFERENCES):
        for name, entry in table.items():
            assert type(entry) is TypeEntry and entry.name == name and entry.origin == "armctl"
            if entry.cls is not None:  # the "none" reference builds nothing
                assert entry.params == parameters(entry.cls)
                assert entry.doc and entry.doc in (entry.cls.__doc__ or "")
    assert set(_builtin.BUILTIN_CONTROLLERS) <= set(CONTROLLERS)
    assert set(_builtin.BUILTIN_REFERENCES) <= set(REFERENCES)


def _calls_and_stores(path: Path) -> list[str]:
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Call):
            name = ast.unparse(node.func).split(".")[-1]
            if name in ("register_controller", "register_reference", "TypeEntry",
                        "controller_type", "reference_type"):  # fmt: skip
                found.append(f"{name}:{node.lineno}")
        if isinstance(node, ast.Subscript) and isinstance(node.ctx, ast.Store):
            target = ast.unparse(node.value)
            if target.split(".")[-1] in ("CONTROLLERS", "REFERENCES"):
                found.append(f"{target}[...] =:{node.lineno}")
    return found


def test_nothing_registers_a_type_outside_the_registry():
    """One registration style: the literal table; no module adds entries another way."""
    bad = {
        str(p.relative_to(SRC)): _calls_and_stores(p)
        for p in SRC.rglob("*.py")
        if str(p.relative_to(SRC)) not in REGISTRY
    }
    assert {k: v for k, v in bad.items() if v} == {}
    # not vacuous: the table itself is made of these calls
    assert len(_calls_and_stores(SRC / "scenario/_types/_builtin.py")) == 13  # 9 laws, 4 refs


def test_a_users_class_and_a_shipped_one_give_the_same_kind_of_entry(tmp_path):
    (tmp_path / "law.py").write_text(
        "from armctl.control import PDPBC\n\n\nclass MyPDPBC(PDPBC):\n    law = 'mine'\n"
    )
    mine = lookup("controller", "law.py:MyPDPBC", "here", _plugins.CodePolicy(base=tmp_path))
    shipped = lookup("controller", "pd_pbc", "here")
    assert type(mine) is type(shipped) is TypeEntry
    assert mine.params == shipped.params == parameters(PDPBC)
    assert mine.origin == str(tmp_path / "law.py") and shipped.origin == "armctl"
    # found once per file content: the same class on a second lookup
    again = lookup("controller", "law.py:MyPDPBC", "here", _plugins.CodePolicy(base=tmp_path))
    assert again.cls is mine.cls


def test_a_name_an_installed_package_registers_is_found_and_no_code_refuses_it(monkeypatch):
    ep = metadata.EntryPoint(
        name="their_pd", value="armctl.control:PDPBC", group="armctl.controllers"
    )

    def entry_points(group):
        return [ep] if group == "armctl.controllers" else []

    monkeypatch.setattr(_plugins.metadata, "entry_points", entry_points)
    entry = lookup("controller", "their_pd", "here")
    assert entry.cls is PDPBC and entry.origin == "armctl.control:PDPBC"
    with pytest.raises(ScenarioError, match="--no-code"):
        lookup("controller", "their_pd", "here", _plugins.CodePolicy(allow_code=False))
    with pytest.raises(ScenarioError, match="their_pd"):  # offered among the choices
        lookup("controller", "their_pdd", "here")


RAW = {
    "description": "planar2 joint PD",
    "robot": {"name": "planar2"},
    "controller": {"type": "old_pd", "Kp": [1.0, 1.0]},
    "reference": {"type": "setpoint", "q": [0.1, 0.1]},
    "simulation": {"duration": 0.1},
}


def test_the_deprecated_register_controller_makes_an_entry_of_the_one_registry(monkeypatch):
    from armctl.control import JointPD

    monkeypatch.setattr("armctl.scenario._types._registry.CONTROLLERS", dict(CONTROLLERS))
    old = ControllerType(
        build=lambda model, c: JointPD(robot=model, Kp=c["Kp"], Kd=[0.1, 0.1]),
        keys={"Kp": Key("vector", required=True, per_joint=True)},
        doc="an old-style entry",
    )
    with pytest.warns(DeprecationWarning, match="register_controller"):
        register_controller("old_pd", old)
    from armctl.scenario._types import _registry

    entry = _registry.CONTROLLERS["old_pd"]
    assert type(entry) is TypeEntry and entry.legacy is old and "Kp" in entry.params
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        law = build(scenario_from_dict(RAW)).controller
    assert isinstance(law, JointPD)
    with pytest.raises(ValueError, match="already registered"):
        register_controller("old_pd", old)


def test_a_scenario_remembers_the_entries_it_found(tmp_path):
    scn = load("pera3-circle-exp")
    assert scn.controller_type is CONTROLLERS["saturated_pbc"]
    assert scn.reference_type is REFERENCES["phased"]
    assert ("reference", "circle") in scn.types and ("reference", "sinusoid") in scn.types
    assert scn.code == ()
    assert controller_type(PDPBC, "x").keys["Kp"].per_joint
