"""URDF import and export: the entry points (``xml.etree`` only).

**Import** (:func:`load_urdf`, :func:`robot_from_urdf`): by default a :class:`ChainRobot`, the file
as written (:mod:`armctl.robots._urdf_import`, checked by :mod:`armctl.robots._urdf_tree`); with
``representation="dh"`` a standard-DH :class:`DHRobot` (:mod:`armctl.robots._urdf_dh`).

**Export** (:func:`robot_to_urdf`, :func:`save_urdf`) writes a DHRobot (either convention) as
a URDF whose link ``link_i`` is DH frame i, like the shared WAM files: for standard DH a
revolute joint about z of frame i-1 into ``theta_i``, then a fixed joint
Rz(offset) Tz(d) Tx(a) Rx(alpha) into ``link_i``; for modified DH one revolute joint with
origin Rx(alpha) Tx(a) Tz(d) Rz(offset).  Numbers are written with ``repr`` (round-trip exact).
"""

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..errors import DescriptionError, one_line_errors
from ._chain import ChainRobot
from ._mass_check import check_mass_matrix
from ._robot import DHRobot
from ._urdf_dh import _dh_from_urdf, _dh_standard, _homog, _rot_x, _rot_z
from ._urdf_dh import matrix_rpy as matrix_rpy
from ._urdf_dh import rpy_matrix as rpy_matrix


@one_line_errors
def robot_from_urdf(
    text: str | bytes,
    source: str = "<urdf>",
    *,
    name: str | None = None,
    tip: str | None = None,
    gravity=(0.0, 0.0, -9.81),
    check: bool = True,
    locked: dict[str, float] | None = None,
    representation: str = "chain",
    inertia_check: str = "warn",
) -> ChainRobot | DHRobot:
    """The robot of URDF text: exactly as written (``representation="chain"``, the default).

    ``"chain"``: a :class:`ChainRobot` with the file's joint origins and axes, revolute and
    prismatic joints, a chosen ``tip`` link and ``locked`` joints (see
    :mod:`armctl.robots._urdf_import`).  ``"dh"``: a standard-DH :class:`DHRobot` built by the
    construction of this module's docstring (serial revolute arms only).  ``inertia_check``:
    ``"warn"``, ``"accept"`` or ``"strict"`` for tensors breaking the triangle inequality.
    """
    from ._loader import INERTIA_CHECKS

    if inertia_check not in INERTIA_CHECKS:
        raise DescriptionError(
            f"{source}: inertia_check must be one of {', '.join(INERTIA_CHECKS)}, not "
            f"'{inertia_check}'"
        )
    if representation == "chain":
        from ._urdf_import import chain_from_urdf

        robot = chain_from_urdf(
            text,
            source,
            name=name,
            tip=tip,
            locked=locked,
            gravity=gravity,
            inertia_check=inertia_check,
        )
        if check:
            check_mass_matrix(robot)
        return robot
    if representation != "dh":
        raise DescriptionError(
            f"{source}: representation must be 'chain' or 'dh', not '{representation}'"
        )
    if locked:
        raise DescriptionError(f"{source}: locked joints need representation='chain'")
    return _dh_from_urdf(
        text, source, name=name, tip=tip, gravity=gravity, check=check, mode=inertia_check
    )


def load_urdf(path: str | Path, **options) -> ChainRobot | DHRobot:
    """Read a URDF file (see :func:`robot_from_urdf` for ``options``).

    The bytes go to the XML parser, which decodes them as the XML declaration says (UTF-8 by
    default); a file in another encoding is refused with one line.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise DescriptionError(f"cannot read URDF file '{path}': {err.strerror}") from None
    return robot_from_urdf(data, str(path), **options)


# ---------------------------------------------------------------------------
# export
# ---------------------------------------------------------------------------


def _num(x: float) -> str:
    return repr(float(x))


def _set_origin(parent: ET.Element, T: np.ndarray) -> None:
    r, p, y = matrix_rpy(T[:3, :3])
    ET.SubElement(
        parent,
        "origin",
        xyz=" ".join(_num(v) for v in T[:3, 3]),
        rpy=" ".join(_num(v) for v in (r, p, y)),
    )


def _fixed(root: ET.Element, name: str, parent: str, child: str, T: np.ndarray) -> None:
    j = ET.SubElement(root, "joint", name=name, type="fixed")
    ET.SubElement(j, "parent", link=parent)
    ET.SubElement(j, "child", link=child)
    _set_origin(j, T)


def _actuator_fields(robot: DHRobot, i: int) -> dict[str, float]:
    out = {}
    for key in ("armature", "viscous", "coulomb", "velocity_limits"):
        value = getattr(robot, key)
        if value is not None:
            out[key] = float(np.asarray(value)[i])
    return out


def robot_to_urdf(robot: DHRobot | ChainRobot) -> str:
    """URDF text of a robot: for a DHRobot, link ``link_i`` is DH frame i (module docstring).

    A :class:`ChainRobot` is written as it is held (:func:`armctl.robots._export.chain_to_urdf`).
    The ``thesis`` inertia model is written as its tensors (:meth:`DHRobot.body_inertia`);
    velocity limits, ``<dynamics damping friction>`` and the armature (armctl's ``<actuator>``
    element) where the robot states them.  Gravity is not part of URDF and is not written.
    """
    if isinstance(robot, ChainRobot):
        from ._export import chain_to_urdf

        return chain_to_urdf(robot)
    dh = np.asarray(robot.dh, dtype=float)
    mass = np.asarray(robot.mass, dtype=float)
    com = np.asarray(robot.com, dtype=float)
    inertia = np.asarray(robot.body_inertia(), dtype=float)
    limits = np.asarray(robot.joint_limits, dtype=float)
    effort = np.asarray(robot.torque_limits, dtype=float)
    names = robot.joint_names or tuple(f"q{i + 1}" for i in range(robot.n))
    root = ET.Element("robot", name=robot.name)
    root.append(ET.Comment(f" exported by armctl from '{robot.name}' ({robot.convention} DH) "))
    ET.SubElement(root, "link", name="world")
    ET.SubElement(root, "link", name="link_0")
    _fixed(root, "base", "world", "link_0", np.asarray(robot.base, dtype=float))
    for i in range(robot.n):
        alpha, a, d, offset = dh[i]
        parent = f"link_{i}"
        joint = ET.SubElement(root, "joint", name=names[i], type="revolute")
        ET.SubElement(joint, "parent", link=parent)
        if robot.convention == "standard":
            ET.SubElement(joint, "child", link=f"theta_{i + 1}")
            _set_origin(joint, np.eye(4))
        else:
            ET.SubElement(joint, "child", link=f"link_{i + 1}")
            T = (
                _homog(_rot_x(alpha), [0, 0, 0])
                @ _homog(np.eye(3), [a, 0, d])
                @ _homog(_rot_z(offset), [0, 0, 0])
            )
            _set_origin(joint, T)
        ET.SubElement(joint, "axis", xyz="0 0 1")
        lim = {"lower": _num(limits[i, 0]), "upper": _num(limits[i, 1])}
        lim["effort"] = _num(effort[i]) if math.isfinite(effort[i]) else "0"
        act = _actuator_fields(robot, i)
        vel = act.get("velocity_limits", math.inf)
        lim["velocity"] = _num(vel) if math.isfinite(vel) else "0"
        ET.SubElement(joint, "limit", **lim)
        if "viscous" in act or "coulomb" in act:
            ET.SubElement(
                joint,
                "dynamics",
                damping=_num(act.get("viscous", 0.0)),
                friction=_num(act.get("coulomb", 0.0)),
            )
        if act.get("armature", 0.0) != 0.0:
            ET.SubElement(joint, "actuator", gear_ratio="1", rotor_inertia=_num(act["armature"]))
        if robot.convention == "standard":
            ET.SubElement(root, "link", name=f"theta_{i + 1}")
            _fixed(
                root,
                f"dh_{i + 1}",
                f"theta_{i + 1}",
                f"link_{i + 1}",
                _dh_standard(alpha, a, d, offset),
            )
        link = ET.SubElement(root, "link", name=f"link_{i + 1}")
        if mass[i] > 0 or np.any(inertia[i] != 0):
            el = ET.SubElement(link, "inertial")
            ET.SubElement(el, "origin", xyz=" ".join(_num(v) for v in com[i]), rpy="0 0 0")
            ET.SubElement(el, "mass", value=_num(mass[i]))
            I = inertia[i]
            ET.SubElement(
                el,
                "inertia",
                ixx=_num(I[0, 0]),
                ixy=_num(I[0, 1]),
                ixz=_num(I[0, 2]),
                iyy=_num(I[1, 1]),
                iyz=_num(I[1, 2]),
                izz=_num(I[2, 2]),
            )
    ET.SubElement(root, "link", name="tool")
    _fixed(root, "tool_fixed", f"link_{robot.n}", "tool", np.asarray(robot.tool, dtype=float))
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def save_urdf(robot: DHRobot | ChainRobot, path: str | Path) -> None:
    """Write :func:`robot_to_urdf` to a file."""
    Path(path).write_text(robot_to_urdf(robot))
