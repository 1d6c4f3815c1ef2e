"""URDF text to a checked kinematic tree: links, joints, inertials, limits and actuator data.

Everything a URDF can get wrong is refused here with one :class:`DescriptionError` line that
names the element: XML that does not parse, a number that is not a finite number, a negative
mass, a joint whose parent or child link is not declared, a link that is the child of two joints
(a closed loop), links not connected to the one root (a cycle of joints), a joint axis of zero
length or further than :data:`AXIS_TOLERANCE` from unit length (closer ones are normalised, as
Pinocchio does), joint limits with lower > upper, and floating or planar joints.

Read per joint: ``<origin>``, ``<axis>``, ``<limit lower upper effort velocity>`` (a revolute
joint with ``lower = upper = 0``, what CAD exporters write for "not given", and a continuous joint
are unbounded; ``effort``/``velocity`` of 0 or missing: no limit), ``<dynamics damping
friction>`` (viscous N m s/rad and Coulomb N m friction), ``<mimic joint multiplier offset>``,
and armctl's extension ``<actuator gear_ratio="G" rotor_inertia="J_m"/>`` (a child of
``<joint>``, ignored by other URDF readers) whose reflected inertia ``J_m G^2`` is the joint's
armature (the sign of G, the motor's sense of turning, is ignored, as in a robot TOML file).
A revolute or prismatic joint without ``<limit>`` (which urdfdom refuses) is read as unbounded,
with a :class:`~armctl.errors.DescriptionWarning`.

Per link, ``<collision>`` elements with a ``<box size>``, ``<cylinder radius length>`` or
``<sphere radius>`` geometry are kept (for figures; sizes must be finite and non-negative);
``<mesh>`` and other geometries are skipped, since armctl reads no mesh files.
"""

import math
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from .._safe_eval import counted
from ..errors import DescriptionError, DescriptionWarning
from ._shapes import CollisionShape, as_tuples

AXIS_TOLERANCE = 1e-3  # | |axis| - 1 | up to which an axis is normalised (CAD rounding)
MAX_LINKS = 10_000  # a URDF with more links is refused before anything is built
MAX_MAGNITUDE = 1e12  # lengths (m), masses (kg) and inertias (kg m^2) beyond this are refused
JOINT_KINDS = ("revolute", "continuous", "prismatic", "fixed")


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: ``R = Rz(y) Ry(p) Rx(r)``."""
    cr, sr, cp, sp, cy, sy = (f(a) for a in (r, p, y) for f in (math.cos, math.sin))
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def homog(R: np.ndarray, p) -> np.ndarray:
    """The 4x4 transform of a rotation and a translation."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def numbers(
    text: str | None, count: int, where: str, default: str | None, bound: float = math.inf
) -> list[float]:
    """``count`` finite numbers from a space-separated attribute (``default`` if absent).

    ``bound``: the largest magnitude accepted (geometry and inertia: :data:`MAX_MAGNITUDE`, so
    that nothing overflows when bodies are combined).
    """
    if text is None:
        if default is None:
            raise DescriptionError(f"{where}: missing")
        text = default
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        raise DescriptionError(
            f"{where}: expected {counted(count, 'number')}, got '{text[:40]}'"
        ) from None
    if len(values) != count:
        raise DescriptionError(f"{where}: expected {counted(count, 'number')}, got '{text[:40]}'")
    if not all(math.isfinite(v) for v in values):
        raise DescriptionError(f"{where}: numbers must be finite, got '{text[:40]}'")
    if any(abs(v) > bound for v in values):
        raise DescriptionError(f"{where}: numbers beyond {bound:g} in magnitude, got '{text[:40]}'")
    return values


def _number(
    el: ET.Element | None, attr: str, where: str, default: float, bound: float = math.inf
) -> float:
    if el is None or el.get(attr) is None:
        return default
    return numbers(el.get(attr), 1, f"{where} {attr}", None, bound)[0]


def origin(el: ET.Element | None, where: str) -> np.ndarray:
    """The transform of an ``<origin xyz rpy>`` element (identity when absent)."""
    if el is None:
        return np.eye(4)
    xyz = numbers(el.get("xyz"), 3, f"{where}: origin xyz", "0 0 0", MAX_MAGNITUDE)
    rpy = numbers(el.get("rpy"), 3, f"{where}: origin rpy", "0 0 0", MAX_MAGNITUDE)
    return homog(rpy_matrix(*rpy), xyz)


@dataclass
class Inertial:
    """Mass (kg), centre of mass (m) and inertia tensor about it (kg m^2), in a link's frame."""

    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    def moved(self, T: np.ndarray) -> "Inertial":
        """The same body in new coordinates, ``T`` = new frame <- this frame."""
        R = T[:3, :3]
        return Inertial(self.mass, R @ self.com + T[:3, 3], R @ self.inertia @ R.T)

    def __add__(self, other: "Inertial") -> "Inertial":
        """Two rigidly joined bodies: ``I = sum I_k + m_k ([r_k]^2 ...)`` about the joint CoM.

        Bodies without mass still carry their rotational inertia (a rotor or a URDF link that
        states only a tensor): with total mass 0 the tensors simply add.
        """
        m = self.mass + other.mass
        if m == 0.0:
            return Inertial(0.0, self.com.copy(), self.inertia + other.inertia)
        c = (self.mass * self.com + other.mass * other.com) / m
        total = np.zeros((3, 3))
        for part in (self, other):
            r = part.com - c
            total += part.inertia + part.mass * (r @ r * np.eye(3) - np.outer(r, r))
        return Inertial(m, c, total)


@dataclass
class Joint:
    """One ``<joint>``; ``kind`` is revolute, prismatic or fixed (continuous -> revolute)."""

    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    limits: tuple[float, float]
    effort: float
    velocity: float
    viscous: float
    coulomb: float
    armature: float
    mimic: tuple[str, float, float] | None  # (joint, multiplier, offset)


@dataclass
class Tree:
    """A checked URDF tree: links by name, joints by name, children per link, the root."""

    name: str
    links: dict[str, Inertial]
    joints: dict[str, Joint]
    children: dict[str, list[Joint]]
    parent_joint: dict[str, Joint]
    root: str
    #: per link, its collision primitives posed in the link frame (``body`` not yet known: 0)
    collisions: dict[str, list[CollisionShape]] = field(default_factory=dict)


def _inertial(link: ET.Element, where: str) -> Inertial:
    el = link.find("inertial")
    if el is None:
        return Inertial()
    T = origin(el.find("origin"), where)
    mass = _number(el.find("mass"), "value", f"{where}: mass", 0.0, MAX_MAGNITUDE)
    if mass < 0:
        raise DescriptionError(f"{where}: mass must be non-negative, got {mass} kg")
    ie = el.find("inertia")
    v = {
        k: _number(ie, k, f"{where}: inertia", 0.0, MAX_MAGNITUDE)
        for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    }
    I = np.array(
        [
            [v["ixx"], v["ixy"], v["ixz"]],
            [v["ixy"], v["iyy"], v["iyz"]],
            [v["ixz"], v["iyz"], v["izz"]],
        ]
    )
    R = T[:3, :3]
    return Inertial(mass, T[:3, 3].copy(), R @ I @ R.T)


#: the attributes read per primitive, in the order of :attr:`CollisionShape.size`
_PRIMITIVES = {"box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",)}


def _collisions(link: ET.Element, name: str, where: str) -> list[CollisionShape]:
    shapes = []
    for el in link.findall("collision"):
        geometry = el.find("geometry")
        found = [g for g in (geometry if geometry is not None else ()) if g.tag in _PRIMITIVES]
        if not found:  # a mesh (or nothing): not drawn
            continue
        g = found[0]
        size: list[float] = []
        for attr in _PRIMITIVES[g.tag]:
            count = 3 if attr == "size" else 1
            size += numbers(
                g.get(attr), count, f"{where}: collision {g.tag} {attr}", None, MAX_MAGNITUDE
            )
        if any(v < 0 for v in size):
            raise DescriptionError(
                f"{where}: collision {g.tag} sizes must be non-negative, got {size}"
            )
        T = origin(el.find("origin"), f"{where}: collision")
        shapes.append(CollisionShape(0, name, g.tag, tuple(size), as_tuples(T)))
    return shapes


def _axis(el: ET.Element, where: str) -> np.ndarray:
    axis_el = el.find("axis")
    axis = np.array(
        numbers(axis_el.get("xyz") if axis_el is not None else None, 3, f"{where}: axis", "1 0 0")
    )
    norm = float(np.linalg.norm(axis))
    if abs(norm - 1.0) > AXIS_TOLERANCE:
        raise DescriptionError(
            f"{where}: axis {axis.tolist()} is not a unit vector (length {norm:.6g}; armctl "
            f"normalises lengths within {AXIS_TOLERANCE:g} of 1)"
        )
    return axis / norm


def _joint(el: ET.Element, source: str, links: dict) -> Joint:
    name = el.get("name")
    if not name:
        raise DescriptionError(f"{source}: a <joint> without a name")
    where = f"{source}: joint '{name}'"
    kind = el.get("type", "")
    if kind not in JOINT_KINDS:
        raise DescriptionError(
            f"{where}: type '{kind}' is not one of {', '.join(JOINT_KINDS)} (armctl describes "
            "fixed-base arms)"
        )
    ends = {}
    for end in ("parent", "child"):
        e = el.find(end)
        link = e.get("link") if e is not None else None
        if not link:
            raise DescriptionError(f"{where}: needs <{end} link=...>")
        if link not in links:
            raise DescriptionError(f"{where}: {end} link '{link}' is not declared")
        ends[end] = link
    lim = el.find("limit")
    if lim is None and kind in ("revolute", "prismatic"):
        warnings.warn(
            f"{where}: a {kind} joint without <limit> (urdfdom refuses it): taken as unbounded, "
            "with no effort or velocity limit",
            DescriptionWarning,
            stacklevel=4,
        )
    lo = _number(lim, "lower", f"{where}: limit", 0.0)
    hi = _number(lim, "upper", f"{where}: limit", 0.0)
    if kind == "continuous" or (kind == "revolute" and lo == hi == 0.0):
        lo, hi = -math.inf, math.inf
    elif kind == "prismatic" and lo == hi == 0.0:
        lo, hi = -math.inf, math.inf
    if kind != "fixed" and not lo < hi:
        raise DescriptionError(f"{where}: limits must satisfy lower < upper, got [{lo}, {hi}]")
    effort = _number(lim, "effort", f"{where}: limit", 0.0)
    velocity = _number(lim, "velocity", f"{where}: limit", 0.0)
    dyn = el.find("dynamics")
    act = el.find("actuator")
    values = {
        "effort": effort,
        "velocity": velocity,
        "damping": _number(dyn, "damping", f"{where}: dynamics", 0.0),
        "friction": _number(dyn, "friction", f"{where}: dynamics", 0.0),
        "gear_ratio": _number(act, "gear_ratio", f"{where}: actuator", 1.0),
        "rotor_inertia": _number(act, "rotor_inertia", f"{where}: actuator", 0.0),
    }
    for key, value in values.items():
        if value < 0 and key != "gear_ratio":  # a gear ratio's sign is ignored (J_m G^2)
            raise DescriptionError(f"{where}: {key} must be non-negative, got {value}")
    armature = values["rotor_inertia"] * values["gear_ratio"] * values["gear_ratio"]
    if not math.isfinite(armature):
        raise DescriptionError(f"{where}: actuator rotor_inertia * gear_ratio^2 is not finite")
    mimic = None
    mel = el.find("mimic")
    if mel is not None:
        target = mel.get("joint")
        if not target:
            raise DescriptionError(f"{where}: <mimic> needs joint=...")
        mimic = (
            target,
            _number(mel, "multiplier", f"{where}: mimic", 1.0),
            _number(mel, "offset", f"{where}: mimic", 0.0),
        )
    return Joint(
        name=name,
        kind="revolute" if kind == "continuous" else kind,
        parent=ends["parent"],
        child=ends["child"],
        origin=origin(el.find("origin"), where),
        axis=_axis(el, where) if kind != "fixed" else np.array([1.0, 0.0, 0.0]),
        limits=(lo, hi),
        effort=effort if effort > 0 else math.inf,  # URDF writers use 0 for "not given"
        velocity=velocity if velocity > 0 else math.inf,
        viscous=values["damping"],
        coulomb=values["friction"],
        armature=armature,
        mimic=mimic,
    )


def parse_tree(data: str | bytes, source: str = "<urdf>") -> Tree:
    """The checked tree of URDF text or bytes (bytes: the XML declaration names the encoding)."""
    try:
        root = ET.fromstring(data)
    except ET.ParseError as err:
        raise DescriptionError(f"{source}: XML syntax error: {err}") from None
    except (ValueError, LookupError) as err:  # an unknown or wrong encoding
        raise DescriptionError(f"{source}: cannot decode the XML: {err}") from None
    if root.tag != "robot":
        raise DescriptionError(f"{source}: not a URDF (root element <{root.tag}>, not <robot>)")
    link_elements = root.findall("link")
    if len(link_elements) > MAX_LINKS:
        raise DescriptionError(f"{source}: {len(link_elements)} links, more than {MAX_LINKS}")
    links: dict[str, Inertial] = {}
    collisions: dict[str, list[CollisionShape]] = {}
    for el in link_elements:
        name = el.get("name")
        if not name:
            raise DescriptionError(f"{source}: a <link> without a name")
        if name in links:
            raise DescriptionError(f"{source}: link '{name}' is declared twice")
        links[name] = _inertial(el, f"{source}: link '{name}'")
        collisions[name] = _collisions(el, name, f"{source}: link '{name}'")
    if not links:
        raise DescriptionError(f"{source}: no <link>")
    joints: dict[str, Joint] = {}
    parent_joint: dict[str, Joint] = {}
    children: dict[str, list[Joint]] = {name: [] for name in links}
    for el in root.findall("joint"):
        j = _joint(el, source, links)
        if j.name in joints:
            raise DescriptionError(f"{source}: joint '{j.name}' is declared twice")
        if j.child in parent_joint:
            raise DescriptionError(
                f"{source}: link '{j.child}' is the child of joints '{parent_joint[j.child].name}' "
                f"and '{j.name}' (a closed loop); a URDF is a tree"
            )
        joints[j.name] = j
        parent_joint[j.child] = j
        children[j.parent].append(j)
    for j in joints.values():
        if j.mimic is not None and j.mimic[0] not in joints:
            raise DescriptionError(
                f"{source}: joint '{j.name}' mimics joint '{j.mimic[0]}', which is not declared"
            )
    roots = [name for name in links if name not in parent_joint]
    if len(roots) != 1:
        raise DescriptionError(
            f"{source}: expected one root link (a link no joint moves), found "
            f"{len(roots)}: {', '.join(roots[:5]) or 'none: the joints form a cycle'}"
        )
    seen, stack = {roots[0]}, [roots[0]]
    while stack:
        for j in children[stack.pop()]:
            seen.add(j.child)
            stack.append(j.child)
    if len(seen) != len(links):
        lost = sorted(set(links) - seen)
        raise DescriptionError(
            f"{source}: links {', '.join(lost[:5])} are not connected to the root "
            f"'{roots[0]}' (their joints form a cycle)"
        )
    return Tree(root.get("name", ""), links, joints, children, parent_joint, roots[0], collisions)
