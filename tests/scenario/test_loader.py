"""Scenario files: the schema, one clear error per mistake, overrides, the registry."""

import numpy as np
import pytest

from armctl.control import PBC, PDPBC, JointPD, SaturatedPBC
from armctl.errors import GainError, ScenarioError, UnknownNameError
from armctl.references import CircleReference, PhasedReference, SetPoint
from armctl.robots import robot_names
from armctl.scenario import (
    CONTROLLERS,
    REFERENCES,
    build,
    load_scenario,
    scenario_from_dict,
    scenario_names,
)
from armctl.scenario.parts import parse_override, scale_mass, scenario_path

BASE = scenario_path("pera3-circle-sim").read_text()
SHIPPED = ("pera3-circle-sim", "pera3-circle-nonsat-sim", "pera3-circle-pdpbc-sim",
           "pera3-circle-sampled", "pera5-circle-sim")  # fmt: skip


def write(tmp_path, text: str, name: str = "s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def error_of(tmp_path, text: str, overrides=()) -> str:
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(write(tmp_path, text)), overrides)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def test_shipped_scenarios_are_listed():
    assert set(SHIPPED) <= set(scenario_names())


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenarios_validate_and_build(name):
    if name.startswith("pera5") and "pera5" not in robot_names():
        pytest.skip("robot 'pera5' (src/armctl/robots/data/pera5.toml) is not there yet")
    scn = load_scenario(name)
    setup = build(scn)
    assert scn.description and "\n" not in scn.description
    assert setup.q0.shape == (scn.robot.n,)
    assert setup.sim["t1"] == 20.0


def test_resolved_table_has_defaults_and_floats():
    d = load_scenario("pera3-circle-sim").data
    assert d["controller"] == {
        "type": "saturated_pbc",
        "alpha": [11.0, 1.7, 6.0],
        "beta": [40.0, 30.0, 30.0],
        "Kc": [1.0, 2.0, 0.1],
        "Rc": [0.4, 0.11, 0.5],
        "elbow_yaw_compensation": False,
    }
    assert d["plant"] == {"viscous": 0.0, "coulomb": 0.0, "coulomb_velocity": 1e-3,
                          "saturate": False}  # fmt: skip
    assert d["simulation"]["mode"] == "continuous" and d["simulation"]["dt"] == 0.005
    assert d["initial"]["qd"] == [0.0, 0.0, 0.0]


def test_thesis_gains_reach_the_controller():
    setup = build(load_scenario("pera3-circle-sim"))
    c = setup.controller
    assert isinstance(c, SaturatedPBC) and c.robot.name == "pera3-thesis"
    np.testing.assert_array_equal(c.alpha, [11.0, 1.7, 6.0])
    np.testing.assert_array_equal(c.Kc, np.diag([1.0, 2.0, 0.1]))
    assert isinstance(setup.reference, CircleReference) and setup.reference.radius == 0.2
    assert setup.period == 15.0


def test_syntax_error_names_file_and_line(tmp_path):
    text = BASE.replace("beta = [40, 30, 30]", "beta = [40, 30, 30")
    line = BASE.splitlines().index("beta = [40, 30, 30]") + 1
    msg = error_of(tmp_path, text)
    assert "s.toml:" in msg and "TOML syntax error" in msg
    assert f":{line}:" in msg or f":{line + 1}:" in msg  # tomllib reports where it noticed


def test_unknown_key_suggests(tmp_path):
    msg = error_of(tmp_path, BASE.replace("Kc = [1, 2, 0.1]", "K_c = [1, 2, 0.1]"))
    assert "unknown key 'K_c'" in msg and "did you mean 'Kc'?" in msg
    line = BASE.splitlines().index("Kc = [1, 2, 0.1]           # diag{1, 2, 0.1}") + 1
    assert f"s.toml:{line}: [controller] K_c" in msg


def test_unknown_section_suggests(tmp_path):
    msg = error_of(tmp_path, BASE.replace("[simulation]", "[simulaton]"))
    assert "unknown section 'simulaton'" in msg and "did you mean 'simulation'?" in msg


def test_wrong_type(tmp_path):
    msg = error_of(tmp_path, BASE.replace("duration = 20", 'duration = "long"'))
    assert "[simulation] duration: expected a number or an arithmetic expression" in msg
    msg = error_of(tmp_path, BASE.replace("alpha = [11.0, 1.7, 6.0]", "alpha = 11"))
    assert "[controller] alpha: expected a list of numbers, got number 11" in msg
    msg = error_of(tmp_path, BASE.replace('mode = "continuous"', "mode = 1"))
    assert "[simulation] mode: expected a string" in msg


def test_bad_choice_suggests(tmp_path):
    msg = error_of(tmp_path, BASE.replace('type = "saturated_pbc"', 'type = "saturated-pbc"'))
    assert "did you mean 'saturated_pbc'?" in msg
    msg = error_of(tmp_path, BASE.replace('solver = "dopri8"', 'solver = "dopri7"'))
    assert "[simulation] solver" in msg and "did you mean" in msg


def test_missing_field(tmp_path):
    msg = error_of(tmp_path, BASE.replace("duration = 20\n", ""))
    assert "[simulation]: missing required key 'duration'" in msg
    msg = error_of(tmp_path, BASE.replace("Rc = [0.4, 0.11, 0.5]", ""))
    assert "[controller]: missing required key 'Rc'" in msg
    msg = error_of(tmp_path, BASE.replace("description =", "# description ="))
    assert "missing required key 'description'" in msg


def test_missing_section(tmp_path):
    text = BASE.replace("[reference]", "[initial_]").replace('type = "circle"\n', "")
    msg = error_of(tmp_path, text)
    assert "initial_" in msg


def test_per_joint_length(tmp_path):
    msg = error_of(tmp_path, BASE.replace("beta = [40, 30, 30]", "beta = [40, 30]"))
    assert "[controller] beta: expected 3 numbers (one per joint" in msg and "got 2" in msg


def test_robot_errors(tmp_path):
    msg = error_of(tmp_path, BASE.replace('name = "pera3-thesis"', 'name = "pera33"'))
    assert "[robot] name" in msg and "unknown robot 'pera33'" in msg
    msg = error_of(tmp_path, BASE.replace('name = "pera3-thesis"', 'name = "x"\nfile = "y"'))
    assert "exactly one of 'name'" in msg
    msg = error_of(
        tmp_path, BASE.replace('name = "pera3-thesis"', 'model = "planar2"\nname = "pera3"')
    )
    assert "has 2 joints" in msg


def test_robot_file_is_relative_to_the_scenario(tmp_path):
    from armctl.robots._registry import _data_file

    write(tmp_path, _data_file("pera3").read_text(), "arm.toml")
    p = write(tmp_path, BASE.replace('name = "pera3-thesis"', 'file = "arm.toml"'))
    assert load_scenario(str(p)).robot.name == "pera3"


def test_bad_gains_raise_gain_error(tmp_path):
    p = write(tmp_path, BASE.replace("beta = [40, 30, 30]", "beta = [40, -30, 30]"))
    with pytest.raises(ScenarioError, match=r"beta\[1\]: must be positive"):
        load_scenario(str(p))
    p = write(tmp_path, BASE.replace("Kc = [1, 2, 0.1]", "Kc = [[1, 2, 0], [0, 2, 0], [0, 0, 1]]"))
    with pytest.raises(GainError, match="Kc must be symmetric"):
        build(load_scenario(str(p)))


def test_overrides():
    assert parse_override("controller.alpha=[11, 2, 6]") == (("controller", "alpha"), [11, 2, 6])
    assert parse_override("simulation.mode=sampled") == (("simulation", "mode"), "sampled")
    assert parse_override('simulation.mode="sampled"') == (("simulation", "mode"), "sampled")
    path, value = parse_override("reference.phases.2.q=[0,0,1]")
    assert path == ("reference", "phases", 1, "q") and value == [0, 0, 1]
    scn = load_scenario("pera3-circle-sim", ["simulation.duration=2", "robot.mass_scale=1.2"])
    assert scn.data["simulation"]["duration"] == 2.0 and scn.data["robot"]["mass_scale"] == 1.2
    with pytest.raises(ScenarioError, match=r"--set controller\.alfa: unknown key 'alfa'"):
        load_scenario("pera3-circle-sim", ["controller.alfa=[1, 2, 3]"])
    with pytest.raises(ScenarioError, match=r"--set simulation\.duration: must be positive"):
        load_scenario("pera3-circle-sim", ["simulation.duration=-1"])
    with pytest.raises(ScenarioError, match="cannot read"):
        parse_override("controller.alpha=[1, 2")
    with pytest.raises(ScenarioError, match="section.key=value"):
        parse_override("controller.alpha")


def test_unknown_scenario_suggests():
    with pytest.raises(UnknownNameError, match="did you mean 'pera3-circle-sim'"):
        scenario_path("pera3-circle-simm")


def test_expressions_are_numbers(tmp_path):
    p = write(tmp_path, BASE.replace("q = [0, 0, 0]", 'q = [0, 0, "pi/2 - asin(0.2/0.48)"]'))
    q = load_scenario(str(p)).data["initial"]["q"]
    assert q[2] == pytest.approx(np.pi / 2 - np.arcsin(0.2 / 0.48), rel=1e-15)


def test_other_controllers_and_references():
    assert isinstance(build(load_scenario("pera3-circle-nonsat-sim")).controller, PBC)
    assert isinstance(build(load_scenario("pera3-circle-pdpbc-sim")).controller, PDPBC)
    raw = {
        "description": "joint PD to a set point, then a circle",
        "robot": {"name": "pera3"},
        "controller": {"type": "joint_pd", "Kp": [4, 4, 10], "Kd": [0.5, 0.5, 1]},
        "reference": {
            "type": "phased",
            "local_time": True,
            "phases": [
                {"type": "setpoint", "start": 0, "q": [0, 0, 1.14]},
                {"type": "circle", "start": 5},
            ],
        },
        "simulation": {"duration": 10},
    }
    setup = build(scenario_from_dict(raw))
    assert isinstance(setup.controller, JointPD)
    ref = setup.reference
    assert isinstance(ref, PhasedReference) and ref.starts == (0.0, 5.0)
    assert isinstance(ref.phases[0], SetPoint) and isinstance(ref.phases[1], CircleReference)
    bad = {**raw, "reference": {**raw["reference"], "phases": [{"type": "setpoint", "start": 0}]}}
    with pytest.raises(ScenarioError, match=r"\[reference\.phases #1\]: missing required key 'q'"):
        scenario_from_dict(bad)
    bad["reference"]["phases"] = [{"type": "setpoint", "start": 1, "q": [0, 0, 0]}]
    with pytest.raises(ScenarioError, match="must begin at 0"):
        scenario_from_dict(bad)


def test_mass_scale_scales_the_plant_only():
    import jax.numpy as jnp

    scn = load_scenario("pera3-circle-sim", ["robot.mass_scale=1.2"])
    setup = build(scn)
    q = jnp.array([0.3, 0.2, 1.0])
    np.testing.assert_allclose(
        setup.plant.robot.mass_matrix(q), 1.2 * scn.robot.mass_matrix(q), rtol=1e-14
    )
    assert setup.controller.robot is scn.model
    from armctl.robots import get_robot

    r = get_robot("pera3")
    np.testing.assert_allclose(scale_mass(r, 2.0).mass_matrix(q), 2 * r.mass_matrix(q), rtol=1e-13)


def test_registry_is_open():
    assert {"saturated_pbc", "pbc", "pd_pbc", "joint_pd"} <= set(CONTROLLERS)
    assert {"circle", "setpoint", "phased"} <= set(REFERENCES)
    from armctl.scenario import register_controller

    with pytest.raises(ValueError, match="already registered"):
        register_controller("pbc", CONTROLLERS["pbc"])


def test_docs_list_every_key():
    """docs/scenarios.md documents every section, key and type the loader accepts."""
    from pathlib import Path

    from armctl.scenario import SECTIONS

    doc = (Path(__file__).parents[2] / "docs" / "scenarios.md").read_text()
    closed_loop = SECTIONS["experiment"]
    names = {f"`{k}`" for sec in closed_loop.values() for k in (sec.keys or {})}
    names |= {f"`[{s}]`" for s in closed_loop}
    for registry in (CONTROLLERS, REFERENCES):
        names |= {f"`{k}`" for k in registry} | {
            f"`{k}`" for e in registry.values() for k in e.keys
        }
    missing = sorted(n for n in names if n not in doc)
    assert not missing, f"not in docs/scenarios.md: {missing}"
