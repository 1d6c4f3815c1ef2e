"""A serial robot written as it is held: URDF of the chain form, and MJCF for MuJoCo.

Both write the :class:`ChainRobot` form (:func:`~armctl.robots._convert.as_chain`): a body per
joint at the joint's fixed transform, the joint's axis, limits, effort and velocity limits,
friction and armature, the body's inertial data, and the tool as a last fixed link (URDF) or a
site (MJCF) named ``tool``.  Numbers are written with ``repr`` (round-trip exact).

* **URDF**: root link ``world``, a fixed joint ``base`` to ``link_0``; an unbounded revolute joint
  is ``continuous``; ``<dynamics damping friction>`` and armctl's ``<actuator rotor_inertia>``
  (gear ratio 1: the armature itself) carry the actuator data.
* **MJCF**: nested ``<body>`` elements with ``<joint type="hinge"|"slide">``, ``armature``,
  ``damping``, ``frictionloss``, ``range``; ``<inertial>`` with ``diaginertia`` on principal axes
  (``quat``).  MuJoCo refuses moving bodies with mass or principal moments below 1e-15, so the
  file asks its compiler to raise them to :data:`MJCF_BOUND` (``boundmass``, ``boundinertia``;
  M changes by at most ``MJCF_BOUND (1 + r^2)`` per such body, r the distance to the joint axis),
  and MuJoCo refuses tensors that break the triangle inequality: such a robot is refused here.
"""

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..errors import DescriptionError
from ._convert import as_chain

MJCF_BOUND = 1e-14  # kg and kg m^2: MuJoCo's boundmass / boundinertia for empty moving bodies


def _num(x: float) -> str:
    return repr(float(x))


def _vec(v) -> str:
    return " ".join(_num(x) for x in v)


def _origin(parent: ET.Element, T: np.ndarray) -> None:
    from ._urdf_dh import matrix_rpy

    ET.SubElement(parent, "origin", xyz=_vec(T[:3, 3]), rpy=_vec(matrix_rpy(T[:3, :3])))


def chain_to_urdf(robot) -> str:
    """URDF text of the chain form of ``robot`` (see the module docstring)."""
    r = as_chain(robot)
    arr = {k: np.asarray(getattr(r, k), dtype=float) for k in _FIELDS}
    root = ET.Element("robot", name=r.name)
    root.append(ET.Comment(f" exported by armctl from '{r.name}' as a chain of fixed transforms "))
    ET.SubElement(root, "link", name="world")
    _fixed(root, "base", "world", "link_0", arr["base"])
    ET.SubElement(root, "link", name="link_0")
    for i, kind in enumerate(r.joint_types):
        lo, hi = arr["joint_limits"][i]
        unbounded = not (math.isfinite(lo) and math.isfinite(hi))
        urdf_kind = "continuous" if kind == "revolute" and unbounded else kind
        j = ET.SubElement(root, "joint", name=r.joint_names[i], type=urdf_kind)
        ET.SubElement(j, "parent", link=f"link_{i}")
        ET.SubElement(j, "child", link=f"link_{i + 1}")
        _origin(j, arr["origin"][i])
        ET.SubElement(j, "axis", xyz=_vec(arr["axis"][i]))
        lim = {}
        if not unbounded:
            lim = {"lower": _num(lo), "upper": _num(hi)}
        for key, field in (("effort", "torque_limits"), ("velocity", "velocity_limits")):
            v = arr[field][i]
            lim[key] = _num(v) if math.isfinite(v) else "0"
        ET.SubElement(j, "limit", **lim)
        ET.SubElement(
            j, "dynamics", damping=_num(arr["viscous"][i]), friction=_num(arr["coulomb"][i])
        )
        if arr["armature"][i] != 0:
            ET.SubElement(j, "actuator", gear_ratio="1", rotor_inertia=_num(arr["armature"][i]))
        link = ET.SubElement(root, "link", name=f"link_{i + 1}")
        I = arr["inertia"][i]
        if arr["mass"][i] > 0 or np.any(I != 0):
            el = ET.SubElement(link, "inertial")
            ET.SubElement(el, "origin", xyz=_vec(arr["com"][i]), rpy="0 0 0")
            ET.SubElement(el, "mass", value=_num(arr["mass"][i]))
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
    _fixed(root, "tool_fixed", f"link_{r.n}", "tool", arr["tool"])
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


_FIELDS = (
    "origin",
    "axis",
    "tool",
    "base",
    "mass",
    "com",
    "inertia",
    "joint_limits",
    "torque_limits",
    "velocity_limits",
    "armature",
    "viscous",
    "coulomb",
    "gravity",
)


def _fixed(root: ET.Element, name: str, parent: str, child: str, T: np.ndarray) -> None:
    j = ET.SubElement(root, "joint", name=name, type="fixed")
    ET.SubElement(j, "parent", link=parent)
    ET.SubElement(j, "child", link=child)
    _origin(j, T)


def quaternion(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method, w >= 0)."""
    t = np.trace(R)
    k = int(np.argmax([t, R[0, 0], R[1, 1], R[2, 2]]))
    if k == 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    else:
        i = k - 1
        j, m = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[m, m])
        q = [0.0] * 4
        q[0] = (R[m, j] - R[j, m]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + m] = (R[m, i] + R[i, m]) / s
    qa = np.array(q)
    return qa if qa[0] >= 0 else -qa


def _pose(el: ET.Element, T: np.ndarray) -> None:
    el.set("pos", _vec(T[:3, 3]))
    el.set("quat", _vec(quaternion(T[:3, :3])))


def chain_to_mjcf(robot) -> str:
    """MJCF text of the chain form of ``robot`` (see the module docstring)."""
    r = as_chain(robot)
    arr = {k: np.asarray(getattr(r, k), dtype=float) for k in _FIELDS}
    root = ET.Element("mujoco", model=r.name)
    root.append(ET.Comment(f" exported by armctl from '{r.name}' "))
    ET.SubElement(
        root,
        "compiler",
        angle="radian",
        inertiafromgeom="false",
        boundmass=_num(MJCF_BOUND),
        boundinertia=_num(MJCF_BOUND),
    )
    ET.SubElement(root, "option", gravity=_vec(arr["gravity"]))
    parent = ET.SubElement(ET.SubElement(root, "worldbody"), "body", name="link_0")
    _pose(parent, arr["base"])
    for i, kind in enumerate(r.joint_types):
        body = ET.SubElement(parent, "body", name=f"link_{i + 1}")
        _pose(body, arr["origin"][i])
        lo, hi = arr["joint_limits"][i]
        attrs = {
            "name": r.joint_names[i],
            "type": "slide" if kind == "prismatic" else "hinge",
            "axis": _vec(arr["axis"][i]),
            "armature": _num(arr["armature"][i]),
            "damping": _num(arr["viscous"][i]),
            "frictionloss": _num(arr["coulomb"][i]),
        }
        if math.isfinite(lo) and math.isfinite(hi):
            attrs.update(limited="true", range=f"{_num(lo)} {_num(hi)}")
        else:
            attrs["limited"] = "false"
        ET.SubElement(body, "joint", **attrs)
        I = 0.5 * (arr["inertia"][i] + arr["inertia"][i].T)
        moments, axes = np.linalg.eigh(I)
        a, b, c = moments
        if a + b < c * (1 - 1e-12) - 1e-15:
            raise DescriptionError(
                f"robot '{r.name}': body {i + 1}'s principal moments {a:.3g}, {b:.3g}, {c:.3g} "
                "kg m^2 break the triangle inequality, which MuJoCo refuses"
            )
        if np.linalg.det(axes) < 0:
            axes[:, 0] = -axes[:, 0]
        ET.SubElement(
            body,
            "inertial",
            pos=_vec(arr["com"][i]),
            quat=_vec(quaternion(axes)),
            mass=_num(arr["mass"][i]),
            diaginertia=_vec(np.maximum(moments, 0.0)),
        )
        parent = body
    site = ET.SubElement(parent, "site", name="tool")
    _pose(site, arr["tool"])
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def save_mjcf(robot, path: str | Path) -> None:
    """Write :func:`chain_to_mjcf` to a file."""
    Path(path).write_text(chain_to_mjcf(robot))
