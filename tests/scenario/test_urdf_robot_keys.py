"""``[robot] tip`` and ``locked``: a URDF tree's chain chosen from a scenario file."""

import numpy as np
import pytest

from armctl.errors import ScenarioError
from armctl.scenario import load_scenario
from helpers import ROUNDOFF

#: a two-joint arm whose last link carries a hand (the tip) and one sliding finger
GRIPPER_URDF = """<?xml version="1.0"?>
<robot name="gripper_arm">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="fore"><inertial><origin xyz="0.15 0 0"/><mass value="0.5"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/></inertial></link>
  <link name="hand"/>
  <link name="finger"><inertial><origin xyz="0 0 0"/><mass value="0.2"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="40" velocity="2"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="20" velocity="2"/>
  </joint>
  <joint name="wrist" type="fixed"><parent link="fore"/><child link="hand"/>
    <origin xyz="0.3 0 0"/></joint>
  <joint name="finger_joint" type="prismatic"><parent link="fore"/><child link="finger"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="10" velocity="0.1"/></joint>
</robot>
"""

REST = (
    '[controller]\ntype = "saturated_pbc"\nalpha = [5, 5]\nbeta = [10, 10]\nKc = [1, 1]\n'
    'Rc = [0.5, 0.5]\n[reference]\ntype = "setpoint"\nq = [0.1, 0.1]\n'
    "[simulation]\nduration = 0.1\n"
)


def scenario(tmp_path, robot: str, overrides=()):
    (tmp_path / "arm.urdf").write_text(GRIPPER_URDF)
    path = tmp_path / "s.toml"
    path.write_text(f'description = "gripper arm"\n[robot]\n{robot}\n{REST}')
    return load_scenario(str(path), overrides)


def error_of(tmp_path, robot: str, overrides=()) -> str:
    with pytest.raises(ScenarioError) as info:
        scenario(tmp_path, robot, overrides)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def test_tip_and_locked_choose_the_chain_and_the_finger_position(tmp_path):
    closed = scenario(tmp_path, 'file = "arm.urdf"\ntip = "hand"').robot
    opened = scenario(
        tmp_path, 'file = "arm.urdf"\ntip = "hand"\nlocked = { finger_joint = "0.04" }'
    ).robot
    assert closed.n == opened.n == 2 and closed.tip_link == "hand"
    # the finger's 0.2 kg is lumped into the forearm, at its locked position (0.3, y, 0)
    m, c = 0.5 + 0.2, lambda y: (0.5 * np.array([0.15, 0, 0]) + 0.2 * np.array([0.3, y, 0])) / 0.7
    assert float(closed.mass[-1]) == pytest.approx(m) == float(opened.mass[-1])
    np.testing.assert_allclose(np.asarray(closed.com[-1]), c(0.0), atol=ROUNDOFF)
    np.testing.assert_allclose(np.asarray(opened.com[-1]), c(0.04), atol=ROUNDOFF)
    via_set = scenario(
        tmp_path, 'file = "arm.urdf"\ntip = "hand"', ["robot.locked.finger_joint=0.04"]
    ).robot
    np.testing.assert_allclose(np.asarray(via_set.com[-1]), c(0.04), atol=ROUNDOFF)


def test_a_locked_chain_joint_counts_as_fixed(tmp_path):
    one = [f"controller.{k}=[{v}]" for k, v in (("alpha", 5), ("beta", 10), ("Kc", 1), ("Rc", 1))]
    one.append("reference.q=[0.1]")
    scn = scenario(tmp_path, 'file = "arm.urdf"\ntip = "hand"\nlocked = { elbow = 0.5 }', one)
    assert scn.robot.joint_names == ("shoulder",)


def test_locked_mistakes_are_one_line(tmp_path):
    msg = error_of(tmp_path, 'file = "arm.urdf"\ntip = "hand"\nlocked = { fingr = 0.01 }')
    assert "s.toml:3: [robot] file" in msg and "locked joint 'fingr' is not a joint" in msg
    msg = error_of(tmp_path, 'file = "arm.urdf"\ntip = "hand"\nlocked = 0.01')
    assert "s.toml:5: [robot] locked: expected a table of names to numbers" in msg
    msg = error_of(tmp_path, 'file = "arm.urdf"\ntip = "hand"\nlocked = { finger_joint = "x" }')
    assert "[robot] locked.finger_joint: expected a number" in msg


def test_tip_and_locked_are_refused_for_robots_not_from_urdf(tmp_path):
    msg = error_of(tmp_path, 'name = "planar2"\nlocked = { j1 = 0.0 }')
    assert "[robot] locked: 'locked' applies to URDF files" in msg
    msg = error_of(tmp_path, 'name = "planar2"\ntip = "link2"')
    assert "[robot] tip: 'tip' applies to URDF files" in msg
