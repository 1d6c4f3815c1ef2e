"""Bad robot data gets one DescriptionError line, fast: URDF and robot TOML files."""

import time

import pytest
from test_urdf_chain import PRISMATIC_URDF

from armctl.errors import DescriptionError
from armctl.robots import load_robot_file, load_urdf, robot_from_dict

#: every refusal here must come well within this (no hang, no runaway loop), s
FAST = 5.0

CHAIN = "".join(
    f'<link name="l{i}"/><joint name="j{i}" type="revolute"><parent link="l{i - 1}"/>'
    f'<child link="l{i}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>'
    for i in range(1, 201)
)

URDF_CASES = {
    "non-numeric lower": (('lower="-2"', 'lower="low"'), "expected 1 number,"),
    "non-numeric effort": (('effort="40"', 'effort="forty"'), "expected 1 number,"),
    "non-numeric ixx": (('ixx="0.004"', 'ixx="x"'), "expected 1 number,"),
    "NaN mass": (('<mass value="1.5"/>', '<mass value="nan"/>'), "must be finite"),
    "NaN origin": (('<origin xyz="0.4 0 0"/>', '<origin xyz="0.4 NaN 0"/>'), "must be finite"),
    "NaN axis": (('<axis xyz="0 0 1"/>', '<axis xyz="nan 0 1"/>'), "must be finite"),
    "zero axis": (('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>'), "not a unit vector"),
    "undeclared child": (('<child link="tip"/>', '<child link="nowhere"/>'), "is not declared"),
    "missing parent": (('<parent link="upper"/>', '<parent link="ghost"/>'), "is not declared"),
    "two parents (a loop)": (
        ('<parent link="fore"/><child link="tip"/>', '<parent link="fore"/><child link="upper"/>'),
        "closed loop",
    ),
    "cycle of fixed joints": (
        (
            "</robot>",
            '<link name="x"/><link name="y"/><joint name="f1" type="fixed"><parent link="x"/>'
            '<child link="y"/></joint><joint name="f2" type="fixed"><parent link="y"/>'
            '<child link="x"/></joint></robot>',
        ),
        "not connected to the root",
    ),
    "cycle of moving joints": (
        (
            "</robot>",
            '<link name="x"/><joint name="m1" type="revolute"><parent link="x"/>'
            '<child link="x"/><limit lower="-1" upper="1"/></joint></robot>',
        ),
        "not connected to the root",
    ),
    "floating joint": (('type="prismatic"', 'type="floating"'), "is not one of"),
    "mimic of an undeclared joint": (
        (
            '<limit effort="20" velocity="3"/>',
            '<limit effort="20" velocity="3"/><mimic joint="nope"/>',
        ),
        "not declared",
    ),
    "200 joints": (
        ("</robot>", CHAIN.replace('parent link="l0"', 'parent link="tip"') + "</robot>"),
        "more than 64",
    ),
    "negative damping": (('damping="20"', 'damping="-1"'), "damping must be non-negative"),
    "not a URDF": (("<robot", "<rbt"), "XML syntax error|not a URDF"),
}


@pytest.mark.parametrize("case", sorted(URDF_CASES))
def test_bad_urdf(tmp_path, case):
    (old, new), message = URDF_CASES[case]
    text = PRISMATIC_URDF.replace(old, new)
    if case == "not a URDF":
        text = text.replace("</robot>", "</rbt>")
    assert text != PRISMATIC_URDF
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    start = time.perf_counter()
    with pytest.raises(DescriptionError, match=message) as err:
        load_urdf(path, check=False)
    assert time.perf_counter() - start < FAST
    assert "\n" not in str(err.value)


def test_urdf_that_is_not_utf8(tmp_path):
    path = tmp_path / "latin1.urdf"
    path.write_bytes(PRISMATIC_URDF.replace('name="tip"', 'name="t\xe9te"').encode("latin-1"))
    with pytest.raises(DescriptionError, match="XML syntax error"):
        load_urdf(path, check=False)


GOOD = {"name": "one", "joint": [{"dh": [0, 0, 0, 0], "mass": 1.0, "cuboid": [0.1, 0.1, 0.1]}]}
SHEAR = [[1, 0.1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
SCALED = [[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 2, 0], [0, 0, 0, 1]]
MIRROR = [[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
PROJECTIVE = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0.5, 1]]


@pytest.mark.parametrize(
    ("key", "matrix"),
    [
        ("tool_matrix", SHEAR),
        ("tool_matrix", SCALED),
        ("base_matrix", MIRROR),
        ("base_matrix", PROJECTIVE),
    ],
)
def test_tool_and_base_must_be_rigid(key, matrix):
    with pytest.raises(DescriptionError, match="not a rigid transform"):
        robot_from_dict({**GOOD, key: matrix})


def test_robot_toml_not_utf8(tmp_path):
    path = tmp_path / "r.toml"
    path.write_bytes('name = "caf\xe9"\n'.encode("latin-1"))
    with pytest.raises(DescriptionError, match="not UTF-8"):
        load_robot_file(path)


def test_robot_toml_nested_too_deeply(tmp_path):
    path = tmp_path / "deep.toml"
    path.write_text("x = " + "[" * 100_000 + "]" * 100_000 + "\n")
    with pytest.raises(DescriptionError):
        load_robot_file(path)


def test_control_characters_in_names_and_values_stay_on_one_line():
    with pytest.raises(DescriptionError) as err:
        robot_from_dict({**GOOD, "joint": [{**GOOD["joint"][0], "mass": "1\n\x1b[31m2"}]})
    assert "\n" not in str(err.value) and "\x1b" not in str(err.value)
    text = PRISMATIC_URDF.replace('<parent link="upper"/>', '<parent link="gh&#10;ost&#27;"/>')
    with pytest.raises(DescriptionError) as err:
        load_urdf_text(text)
    assert "\n" not in str(err.value) and "\x1b" not in str(err.value)


def load_urdf_text(text):
    from armctl.robots import robot_from_urdf

    return robot_from_urdf(text, "x.urdf", check=False)
