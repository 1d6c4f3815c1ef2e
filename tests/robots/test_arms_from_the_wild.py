"""Arms from the wild: prismatic DH rows, the two loaders' one meaning of a gear ratio, the
choices a loader makes said aloud, and the kinematics-only way from ``armctl model``."""

import json
import warnings

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.cli.main import main
from armctl.errors import DescriptionWarning
from armctl.robots import ChainRobot, robot_from_urdf
from armctl.robots._kinematics import dh_transform
from armctl.robots._loader import robot_from_dict

#: agreement of two derivations, relative to the largest entry
TOL = 1e-12


def _stanford(convention: str) -> dict:
    """A Stanford-like arm: two revolute joints, a prismatic boom, a revolute wrist."""
    rows = [
        {"dh": [0, 0, 0.4, 0], "limits": [-3, 3]},
        {"dh": [-1.5707963267948966, 0, 0.15, 0.3], "limits": [-2, 2]},
        {"dh": [1.5707963267948966, 0.05, 0.2, 0], "limits": [0.0, 0.8], "type": "prismatic"},
        {"dh": [0, 0, 0.1, 0.2], "limits": [-3, 3]},
    ]
    masses = (4.0, 3.0, 2.0, 0.5)
    coms = ([0, 0, -0.1], [0.02, 0, 0.05], [0, 0, -0.3], [0, 0.01, 0.05])
    joints = [
        {**row, "mass": m, "com": c, "inertia": [0.05, 0.04, 0.03, 0.001, 0, 0.002]}
        for row, m, c in zip(rows, masses, coms)
    ]
    return {"name": f"stanford-{convention}", "convention": convention, "joint": joints}


def _frames_by_dh(data: dict, q):
    """The body frames by the DH product itself: a revolute row turns theta, a prismatic
    row slides d (the definition, independent of the ChainRobot conversion)."""
    T, out = jnp.eye(4), []
    for row, qi in zip(data["joint"], q):
        alpha, a, d, off = (jnp.asarray(float(x)) for x in row["dh"])
        if row.get("type") == "prismatic":
            d, theta = d + qi, off
        else:
            theta = off + qi
        T = T @ dh_transform(alpha, a, d, theta, data["convention"])
        out.append(T)
    return jnp.stack(out)


def _mass_matrix_by_dh(data: dict, q):
    """M(q) = sum_b m_b Jv_b^T Jv_b + Jw_b^T I_b Jw_b, Jv by autodiff of the CoM and Jw from
    dR/dq of the DH product (R^T dR = [w]x)."""
    coms = jnp.asarray([j["com"] for j in data["joint"]], dtype=float)
    inertias = []
    for j in data["joint"]:
        ixx, iyy, izz, ixy, ixz, iyz = j["inertia"]
        inertias.append([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    inertias = jnp.asarray(inertias)

    def com(q):
        T = _frames_by_dh(data, q)
        return jnp.einsum("bij,bj->bi", T[:, :3, :3], coms) + T[:, :3, 3]

    def rot(q):
        return _frames_by_dh(data, q)[:, :3, :3]

    Jv = jax.jacfwd(com)(q)  # (b, 3, n)
    dR = jax.jacfwd(rot)(q)  # (b, 3, 3, n)
    R = rot(q)
    W = jnp.einsum("bki,bkjn->bijn", R, dR)  # body-frame [w]x per joint column
    Jw = jnp.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)  # (b, 3, n)
    mass = jnp.asarray([j["mass"] for j in data["joint"]])
    M = jnp.einsum("b,bin,bim->nm", mass, Jv, Jv)
    return M + jnp.einsum("bin,bij,bjm->nm", Jw, inertias, Jw)


@pytest.mark.parametrize("convention", ["modified", "standard"])
def test_a_prismatic_dh_row_is_a_slide_along_its_z(convention):
    data = _stanford(convention)
    robot = robot_from_dict(data)
    assert isinstance(robot, ChainRobot)
    assert robot.prismatic == (False, False, True, False)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = jnp.asarray(rng.uniform([-2, -1.5, 0.1, -2], [2, 1.5, 0.7, 2]))
        want = _frames_by_dh(data, q)[-1]
        got = robot.tool_frame(q)
        assert float(jnp.max(jnp.abs(got - want))) < TOL
        M_want = _mass_matrix_by_dh(data, q)
        M_got = robot.mass_matrix(q)
        assert float(jnp.max(jnp.abs(M_got - M_want))) < TOL * float(jnp.max(jnp.abs(M_want)))


def test_the_prismatic_joints_errors_are_in_metres(capsys):
    from armctl.scenario._results._summary import joint_table

    m = {"max_abs_error": {"[0, T]": [0.1, 0.2]}, "mean_abs_error": {"[0, T]": [0.1, 0.1]},
         "overshoot": [0, 0], "max_abs_u": [1, 2], "integral_abs_u": [1, 1],
         "settle_time": None, "settle_band": 0.01, "lyapunov_initial": None,
         "lyapunov_final": None, "lyapunov_nonincreasing": None}  # fmt: skip
    text = joint_table(m, 2, "", (True, False))
    assert "q1 [m]" in text and "q2 [rad]" in text and "[rad]" not in text.split("q2")[0]
    assert "m and N for the prismatic q1" in text
    assert "max |e| [0, T] [rad]" in joint_table(m, 2, "")  # all revolute: as before


GEARED = """<?xml version="1.0"?>
<robot name="geared"><link name="base"/>
<link name="a"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
<joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" effort="10" velocity="2"/>
<actuator gear_ratio="G" rotor_inertia="2e-5"/></joint></robot>
"""


@pytest.mark.parametrize("gear", ["-100", "100"])
def test_both_loaders_ignore_the_sign_of_a_gear_ratio(gear):
    """The reflected inertia J_m G^2 does not depend on the motor's sense of turning: the URDF
    loader refused a negative ratio, the TOML loader ignored its sign; both ignore it now."""
    urdf = robot_from_urdf(GEARED.replace('"G"', f'"{gear}"'), "geared.urdf")
    toml = robot_from_dict({"name": "g", "joint": [{"dh": [0, 0, 0, 0], "mass": 1.0,
                            "com": [0.2, 0, 0], "inertia": [0.01] * 3 + [0] * 3,
                            "gear_ratio": float(gear), "rotor_inertia": 2e-5}]})  # fmt: skip
    assert float(urdf.armature[0]) == pytest.approx(2e-5 * 100**2, rel=1e-15)
    assert float(toml.armature[0]) == pytest.approx(2e-5 * 100**2, rel=1e-15)


def _arm(extra_links: str = "", extra_joints: str = "", j2_limit: bool = True) -> str:
    limit = '<limit lower="-3" upper="3" effort="10" velocity="2"/>' if j2_limit else ""
    link = ('<link name="{0}"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia '
            'ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>')  # fmt: skip
    return f"""<?xml version="1.0"?><robot name="arm"><link name="base"/>
{link.format("a")}{link.format("b")}{extra_links}
<joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
<joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.5 0 0"/>
<axis xyz="0 0 1"/>{limit}</joint>{extra_joints}</robot>"""


FINGER = (
    '<link name="finger"><inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" '
    'iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link><link name="camera"/>',
    '<joint name="finger_joint" type="prismatic"><parent link="b"/><child link="finger"/>'
    '<origin xyz="0.5 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="1" '
    'velocity="1"/></joint><joint name="camera_mount" type="fixed"><parent link="b"/>'
    '<child link="camera"/></joint>',
)


def _warnings(fn) -> list[str]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fn()
    return [str(w.message) for w in caught if issubclass(w.category, DescriptionWarning)]


def test_the_loader_says_which_tip_it_chose():
    said = _warnings(lambda: robot_from_urdf(_arm(*FINGER), "arm.urdf"))
    assert len(said) == 1, said
    assert (
        "no tip given: the chain ends at link 'finger', its 3 moving joints j1 .. finger_joint"
        in said[0]
    )
    assert _warnings(lambda: robot_from_urdf(_arm(*FINGER), "arm.urdf", tip="b")) == []
    assert _warnings(lambda: robot_from_urdf(_arm(), "arm.urdf")) == []  # a plain chain


def test_a_revolute_joint_without_limit_is_said():
    said = _warnings(lambda: robot_from_urdf(_arm(j2_limit=False), "arm.urdf"))
    assert len(said) == 1 and "joint 'j2': a revolute joint without <limit>" in said[0]


def test_a_locked_position_outside_its_limits_is_said():
    said = _warnings(lambda: robot_from_urdf(_arm(*FINGER), "arm.urdf", tip="b",
                                             locked={"finger_joint": 0.5}))  # fmt: skip
    assert (
        len(said) == 1 and "locked joint 'finger_joint' at 0.5 m is outside its limits" in said[0]
    )


def test_armctl_model_takes_a_tip_a_lock_and_kinematics_only(tmp_path, capsys):
    path = tmp_path / "arm.urdf"
    path.write_text(_arm(*FINGER))
    assert main(["model", str(path), "--q", "0.1,0.2", "--tip", "b", "--kinematics", "--json",
                 "--locked", "finger_joint=0.02"]) == 0  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"robot", "q", "qdot", "ee_position", "ee_rotation", "jacobian"}
    assert np.asarray(out["jacobian"]).shape == (6, 2)  # the chain ends at b: two joints
    bare = tmp_path / "bare.urdf"  # links without <inertial>: kinematics only
    bare.write_text(_arm().replace('<inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia '
                                   'ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>'
                                   "</inertial>", ""))  # fmt: skip
    assert main(["model", str(bare), "--q", "0,0"]) == 2
    assert "--kinematics" in capsys.readouterr().err
    assert main(["model", str(bare), "--q", "0,0", "--kinematics", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(out["ee_position"], [0.5, 0.0, 0.0], atol=1e-15)
