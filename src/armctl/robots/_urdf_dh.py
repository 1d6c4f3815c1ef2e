"""URDF to a standard-DH :class:`DHRobot` (``representation="dh"``; ``xml.etree`` only).

**Import** (:func:`~armctl.robots.load_urdf` with ``representation="dh"``) turns a URDF chain of revolute
(or continuous) joints into a :class:`DHRobot` in the **standard** DH convention:

* Any serial chain of revolute joints is DH-expressible: consecutive joint axes are two lines
  in space, and their common normal gives one DH row (Denavit and Hartenberg's construction).
  What changes is the *frames*: DH frame i need not be a URDF link frame.  Where a URDF link
  rigidly attached to body i already is a valid DH frame (its z along the next joint axis,
  its origin on that axis, its x axis the common normal meeting the previous z axis) it is
  used, so a URDF generated from DH rows (the WAM files in ``../shared/robots/wam``) comes back
  with the same rows and frames.  Otherwise the frame is built from the common normal
  (parallel axes: the normal through the previous origin; intersecting axes: x = z_i x z_{i+1}).
* The base transform (world -> frame 0) and the tool (frame n -> tip link) absorb the rest.
* Each body's inertial data are the sum of the ``<inertial>`` elements of every link rigidly
  attached to it (fixed joints fused), expressed in DH frame i.  Links fixed to the root move
  with nothing and are dropped (they do not enter M, V or C).
* Not expressible, refused with one message: prismatic, floating or planar joints; a joint
  axis that is not a unit vector; a tree that branches into more than one moving chain.
  A joint axis along -z of its frame is fine (the DH frame is turned by pi about x so that
  the joint still turns positively about DH z).
* Limits: ``<limit lower upper effort>`` become joint and torque limits; a continuous joint
  gets [-pi, pi] (the loader's default), a missing effort no limit (inf).
"""

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import jax.numpy as jnp
import numpy as np

from ..errors import DescriptionError
from ._loader import check_inertia
from ._mass_check import check_mass_matrix
from ._robot import DHRobot
from ._urdf_tree import Inertial as _Inertial
from ._urdf_tree import _inertial as _link_inertial
from ._urdf_tree import numbers as _floats
from ._urdf_tree import origin as _origin

_TOL = 1e-9


# ---------------------------------------------------------------------------
# small SE(3) helpers (NumPy)
# ---------------------------------------------------------------------------


def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _homog(R: np.ndarray, p) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def _inv(T: np.ndarray) -> np.ndarray:
    R, p = T[:3, :3], T[:3, 3]
    return _homog(R.T, -R.T @ p)


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(y) Ry(p) Rx(r)."""
    return _rot_z(y) @ _rot_y(p) @ _rot_x(r)


def matrix_rpy(R: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw with ``rpy_matrix(*matrix_rpy(R)) == R`` (pitch in [-pi/2, pi/2])."""
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if math.hypot(R[0, 0], R[1, 0]) < 1e-12:  # gimbal lock: put it all in roll
        roll = math.atan2(-R[1, 2], R[1, 1])
        return roll, pitch, 0.0
    return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])


def _dh_standard(alpha: float, a: float, d: float, theta: float) -> np.ndarray:
    return (
        _homog(_rot_z(theta), [0, 0, 0])
        @ _homog(np.eye(3), [a, 0, d])
        @ _homog(_rot_x(alpha), [0, 0, 0])
    )


# ---------------------------------------------------------------------------
# parsing
# ---------------------------------------------------------------------------


@dataclass
class _Joint:
    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    limits: tuple[float, float]
    effort: float


def _parse(root: ET.Element, source: str):
    if root.tag != "robot":
        raise DescriptionError(f"{source}: not a URDF (root element <{root.tag}>, not <robot>)")
    links = {}
    for link in root.findall("link"):
        links[link.get("name", "")] = link
    joints: list[_Joint] = []
    for el in root.findall("joint"):
        name = el.get("name", "?")
        where = f"{source}: joint '{name}'"
        kind = el.get("type", "")
        parent, child = el.find("parent"), el.find("child")
        if parent is None or child is None:
            raise DescriptionError(f"{where}: needs <parent> and <child>")
        axis_el = el.find("axis")
        axis_text = axis_el.get("xyz") if axis_el is not None else None
        axis: np.ndarray = np.array(_floats(axis_text, 3, f"{where}: axis", "1 0 0"))
        lim = el.find("limit")
        if kind == "revolute":
            if lim is None:
                raise DescriptionError(f"{where}: a revolute joint needs <limit lower upper>")
            limits = (float(lim.get("lower", "0")), float(lim.get("upper", "0")))
        else:
            limits = (-math.pi, math.pi)
        effort = float(lim.get("effort")) if lim is not None and lim.get("effort") else math.inf
        if effort <= 0:  # URDF writers use 0 for "not given"
            effort = math.inf
        joints.append(
            _Joint(
                name,
                kind,
                parent.get("link", ""),
                child.get("link", ""),
                _origin(el.find("origin"), where),
                axis,
                limits,
                effort,
            )
        )
    return links, joints


# ---------------------------------------------------------------------------
# import
# ---------------------------------------------------------------------------


def _is_dh_frame(prev: np.ndarray, cand: np.ndarray, next_axis) -> bool:
    """Is ``cand`` (world pose) a valid standard-DH successor of ``prev``?"""
    F = _inv(prev) @ cand
    x = F[:3, 0]
    if abs(x[2]) > _TOL:  # x_i must be normal to z_{i-1}
        return False
    # x_i's line must meet z_{i-1}: the origin minus its x-component lies on z_{i-1}
    p = F[:3, 3]
    foot = p - (p @ x) * x
    if np.hypot(foot[0], foot[1]) > _TOL:
        return False
    if next_axis is not None:
        point, direction = next_axis
        if np.linalg.norm(cand[:3, 2] - direction) > _TOL:
            return False
        r = cand[:3, 3] - point
        if np.linalg.norm(r - (r @ direction) * direction) > _TOL:
            return False
    return True


def _common_normal_frame(prev: np.ndarray, point: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """DH frame i (world pose) from frame i-1 and the axis of joint i+1."""
    z0, o0 = prev[:3, 2], prev[:3, 3]
    cross = np.cross(z0, direction)
    if np.linalg.norm(cross) < 1e-9:  # parallel: normal through the previous origin
        r = point - o0
        perp = r - (r @ z0) * z0
        if np.linalg.norm(perp) < 1e-9:  # coincident axes
            x = prev[:3, 0]
        else:
            x = perp / np.linalg.norm(perp)
        t = (o0 - point) @ direction
        origin = point + t * direction
    else:
        n = cross / np.linalg.norm(cross)
        # closest points o0 + s z0 and point + t direction
        w = o0 - point
        b = z0 @ direction
        denom = 1.0 - b * b
        s = (b * (direction @ w) - (z0 @ w)) / denom
        t = ((direction @ w) - b * (z0 @ w)) / denom
        c0, c1 = o0 + s * z0, point + t * direction
        gap = c1 - c0
        x = gap / np.linalg.norm(gap) if np.linalg.norm(gap) > 1e-9 else n
        origin = c1
    z = direction
    y = np.cross(z, x)
    return _homog(np.column_stack([x, y, z]), origin)


def _dh_row(prev: np.ndarray, frame: np.ndarray, where: str) -> list[float]:
    F = _inv(prev) @ frame
    theta = math.atan2(F[1, 0], F[0, 0])
    alpha = math.atan2(F[2, 1], F[2, 2])
    a = F[0, 3] * math.cos(theta) + F[1, 3] * math.sin(theta)
    d = F[2, 3]
    if np.max(np.abs(_dh_standard(alpha, a, d, theta) - F)) > 1e-8:
        raise DescriptionError(f"{where}: frame is not a standard-DH successor (internal error)")
    return [alpha, a, d, theta]


def _dh_from_urdf(
    text: str | bytes,
    source: str,
    *,
    name: str | None,
    tip: str | None,
    gravity,
    check: bool,
    mode: str = "warn",
) -> DHRobot:
    """A standard-DH :class:`DHRobot` from URDF text (see the module docstring).

    ``check``: refuse an M(q) that is not positive definite at sampled configurations
    (the loader's check; a few seconds for seven joints).

    ``tip``: the link whose origin is the end effector (default: the last link fixed to the
    last moving body, when that is unique, else the last moving body's own link).
    """
    from ._urdf_tree import parse_tree

    parse_tree(text, source)  # every check of the file (numbers, links, cycles) first
    root = ET.fromstring(text)
    links, joints = _parse(root, source)
    children: dict[str, list[_Joint]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)
    child_links = {j.child for j in joints}
    roots = [n for n in links if n not in child_links]
    if len(roots) != 1:
        raise DescriptionError(f"{source}: expected one root link, found {roots}")

    def moves_below(link: str) -> bool:
        return any(j.kind != "fixed" or moves_below(j.child) for j in children.get(link, []))

    # walk the chain: world poses at q = 0, the moving joints, each body's links
    world = {roots[0]: np.eye(4)}
    moving: list[tuple[_Joint, np.ndarray]] = []  # joint, world pose of its frame at q = 0
    body_of = {roots[0]: 0}  # body 0 is fixed to the root
    stack = [roots[0]]
    while stack:
        link = stack.pop()
        downstream = [
            j for j in children.get(link, []) if j.kind != "fixed" or moves_below(j.child)
        ]
        if len(downstream) > 1:
            raise DescriptionError(
                f"{source}: link '{link}' branches into {len(downstream)} moving chains "
                f"({', '.join(j.name for j in downstream)}); only serial arms are supported"
            )
        for j in children.get(link, []):
            T = world[link] @ j.origin
            world[j.child] = T
            if j.kind == "fixed":
                body_of[j.child] = body_of[link]
            elif j.kind in ("revolute", "continuous"):
                moving.append((j, T))
                body_of[j.child] = len(moving)
            else:
                raise DescriptionError(
                    f"{source}: joint '{j.name}' is {j.kind}; armctl describes arms of "
                    "revolute joints only"
                )
            stack.append(j.child)
    if not moving:
        raise DescriptionError(f"{source}: no revolute joint")
    # links of each body in chain order, those with an <inertial> first (preferred DH frames)
    body_links: list[list[str]] = [[] for _ in range(len(moving) + 1)]
    for link, body in body_of.items():
        body_links[body].append(link)
    for group in body_links:
        group.sort(key=lambda l: links[l].find("inertial") is None)

    axes = []
    for j, T in moving:
        norm = float(np.linalg.norm(j.axis))
        if abs(norm - 1.0) > 1e-6:
            raise DescriptionError(f"{source}: joint '{j.name}' axis {j.axis} is not a unit vector")
        axes.append((T[:3, 3].copy(), T[:3, :3] @ (j.axis / norm)))

    def axis_frame(T: np.ndarray, axis_local: np.ndarray) -> np.ndarray:
        """T turned so that its z is the joint axis (identity when the axis is +z)."""
        z = axis_local / np.linalg.norm(axis_local)
        if np.linalg.norm(z - [0, 0, 1]) < 1e-12:
            return T
        if np.linalg.norm(z + [0, 0, 1]) < 1e-12:
            return T @ _homog(_rot_x(math.pi), [0, 0, 0])
        x = np.cross([0.0, 1.0, 0.0], z) if abs(z[1]) < 0.9 else np.cross(z, [1.0, 0.0, 0.0])
        x = x / np.linalg.norm(x)
        return T @ _homog(np.column_stack([x, np.cross(z, x), z]), [0, 0, 0])

    n = len(moving)
    frame0 = axis_frame(moving[0][1], moving[0][0].axis)
    frames = [frame0]
    for i in range(n):
        prev = frames[-1]
        next_axis = axes[i + 1] if i + 1 < n else None
        chosen = None
        for link in body_links[i + 1]:  # prefer a URDF link that already is a DH frame
            if _is_dh_frame(prev, world[link], next_axis):
                chosen = world[link]
                break
        if chosen is None:
            if next_axis is None:
                chosen = prev  # last joint: frame n = frame n-1 turned by q_n (a zero row)
            else:
                chosen = _common_normal_frame(prev, *next_axis)
        frames.append(chosen)
    dh = [_dh_row(frames[i], frames[i + 1], f"{source}: joint {i + 1}") for i in range(n)]

    mass, com, inertia = [], [], []
    for i in range(n):
        total = _Inertial()
        for link in body_links[i + 1]:
            part = _link_inertial(links[link], f"{source}: link '{link}'")
            total = total + part.moved(_inv(frames[i + 1]) @ world[link])
        check_inertia(total.inertia, f"{source}: body {i + 1}", mode)
        mass.append(total.mass)
        com.append(total.com)
        inertia.append(0.5 * (total.inertia + total.inertia.T))

    last = body_links[-1]
    if tip is None:
        leaves = [l for l in last if not children.get(l)]
        tip = leaves[0] if len(leaves) == 1 else last[0]
    if tip not in world or tip not in last:
        raise DescriptionError(
            f"{source}: tip link '{tip}' is not fixed to the last moving body "
            f"(candidates: {', '.join(last)})"
        )
    tool = _inv(frames[-1]) @ world[tip]
    robot = DHRobot(
        name=name or root.get("name", Path(source).stem),
        convention="standard",
        dh=jnp.asarray(dh),
        tool=jnp.asarray(tool),
        base=jnp.asarray(frames[0]),
        mass=jnp.asarray(mass),
        com=jnp.asarray(np.array(com)),
        inertia=jnp.asarray(np.array(inertia)),
        cuboid=jnp.zeros((n, 3)),
        joint_limits=jnp.asarray([list(j.limits) for j, _ in moving]),
        torque_limits=jnp.asarray([j.effort for j, _ in moving]),
        gravity=jnp.asarray(gravity, dtype=float),
        inertia_model="rigid-body",
        joint_names=tuple(j.name for j, _ in moving),
        summary=f"imported from {Path(source).name}",
    )
    for j, _ in moving:
        if not j.limits[0] < j.limits[1]:
            raise DescriptionError(f"{source}: joint '{j.name}' limits must satisfy lower < upper")
    if check:
        check_mass_matrix(robot)
    return robot
