"""``armctl robots`` and ``armctl model``: output and one-line errors."""

import json

import numpy as np
import pytest

from armctl.cli.main import main
from armctl.robots import get_robot, gravity_torque
from helpers import ALGEBRAIC

JSON_KEYS = {"M", "V", "dVdq", "Psi", "J", "Cqdot", "ee_position", "ee_rotation", "jacobian"}

GOOD_ROBOT = """
name = "tiny"
convention = "modified"
tool = [0, 0.3, 0, 0]
[[joint]]
dh = [0, 0, 0, 0]
mass = 1.0
com = [0.1, 0, 0]
inertia = [0.01, 0.01, 0.01, 0, 0, 0]
[[joint]]
dh = [0, 0.3, 0, 0]
mass = 0.5
com = [0.1, 0, 0]
inertia = [0.01, 0.01, 0.01, 0, 0, 0]
"""


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_robots_lists_every_builtin(capsys):
    code, out, _ = run(capsys, "robots")
    assert code == 0
    for name in ("pera3", "pera3-thesis", "pera5", "planar2", "planar3"):
        assert name in out


def test_model_json_has_the_documented_keys_and_values(capsys):
    code, out, _ = run(
        capsys, "model", "pera3", "--q", "0.1,0.2,0.3", "--qdot", "0.1,0,0", "--json"
    )
    assert code == 0
    data = json.loads(out)
    assert JSON_KEYS <= set(data)
    robot = get_robot("pera3")
    np.testing.assert_allclose(
        data["dVdq"], np.asarray(gravity_torque(robot, np.array([0.1, 0.2, 0.3]))), atol=ALGEBRAIC
    )
    assert np.asarray(data["M"]).shape == (3, 3)
    assert np.asarray(data["jacobian"]).shape == (6, 3)


def test_model_text_output(capsys):
    code, out, _ = run(capsys, "model", "planar2", "--q", "pi/4,-pi/4")
    assert code == 0
    assert "M = " in out and "Psi = " in out


def _write(tmp_path, text):
    path = tmp_path / "robot.toml"
    path.write_text(text)
    return str(path)


BAD = {
    "unknown robot": (
        ["model", "pera9", "--q", "0,0,0"],
        "unknown robot 'pera9' (did you mean 'pera",
    ),
    "wrong length": (["model", "pera3", "--q", "0,0"], "expected 3 values"),
    "non-numeric": (["model", "pera3", "--q", "0,x,0"], "unknown name 'x'"),
    "empty entry": (["model", "pera3", "--q", "0,,0"], "empty entry"),
    "missing --q": (["model", "pera3"], "--q"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_command_lines(capsys, case):
    argv, message = BAD[case]
    code, _, err = run(capsys, *argv)
    assert code != 0
    assert message in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


BAD_FILES = {
    "negative mass": (GOOD_ROBOT.replace("mass = 0.5", "mass = -0.5"), "mass must be non-negative"),
    "inertia not PSD": (
        GOOD_ROBOT.replace(
            "inertia = [0.01, 0.01, 0.01, 0, 0, 0]\n[[joint]]",
            "inertia = [0.01, 0.01, -0.01, 0, 0, 0]\n[[joint]]",
        ),
        "not positive semi-definite",
    ),
    "triangle inequality (strict)": (
        GOOD_ROBOT.replace('name = "tiny"', 'name = "tiny"\ninertia_check = "strict"').replace(
            "inertia = [0.01, 0.01, 0.01, 0, 0, 0]\n[[joint]]",
            "inertia = [0.001, 0.001, 0.01, 0, 0, 0]\n[[joint]]",
        ),
        "triangle inequality",
    ),
    "DH row of wrong length": (
        GOOD_ROBOT.replace("dh = [0, 0.3, 0, 0]", "dh = [0, 0.3, 0]"),
        "expected 4 numbers",
    ),
    "unknown key": (
        GOOD_ROBOT.replace("mass = 1.0", "mas = 1.0\nmass = 1.0"),
        "unknown key 'mas' (did you mean 'mass'?)",
    ),
    "TOML syntax": (GOOD_ROBOT.replace('name = "tiny"', "name = tiny"), "TOML syntax error"),
    "a joint that moves nothing": (
        GOOD_ROBOT.replace("mass = 0.5", "mass = 0.0").replace(
            "inertia = [0.01, 0.01, 0.01, 0, 0, 0]\n", "inertia = [0, 0, 0, 0, 0, 0]\n"
        ),
        "not positive definite",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_robot_files(capsys, tmp_path, case):
    text, message = BAD_FILES[case]
    code, _, err = run(capsys, "model", _write(tmp_path, text), "--q", "0,0")
    assert code != 0
    assert message in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_good_robot_file_loads(capsys, tmp_path):
    code, out, _ = run(capsys, "model", _write(tmp_path, GOOD_ROBOT), "--q", "0,0", "--json")
    assert code == 0
    assert json.loads(out)["robot"] == "tiny"
