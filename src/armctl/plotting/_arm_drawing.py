"""The arm in a 3-D axes: links between joint axes, the joints, and the URDF's collision shapes.

* **Links**: one thick polyline from the base through every joint's axis point (and the origin
  of the body it moves, where that is elsewhere: a prismatic joint's slide) to the end effector
  (:func:`armctl.robots.joint_axis_points`).
* **Joints**: a short cylinder along the axis (revolute) or a box along it (prismatic), sized
  from the drawn arm's extent.
* **Collision shapes** of a robot loaded from a URDF (``robot.collision``: boxes, cylinders,
  spheres) as translucent low-polygon surfaces; meshes are not drawn (armctl reads no mesh files).

Each instant's joints make one ``Poly3DCollection`` and its shapes another, so a figure with a
few instants stays a handful of artists (the figures are in every run's default output).
"""

from dataclasses import dataclass

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from ..robots import numeric

#: joint cylinder length and radius, as fractions of the drawn arm's extent
JOINT_LENGTH = 0.07
JOINT_RADIUS = 0.022
#: polygon sides (even) of a joint cylinder and a collision cylinder; sphere rings and segments
JOINT_SIDES = 8
SHAPE_SIDES = 12
SPHERE_RINGS, SPHERE_SEGMENTS = 5, 10
#: opacity of collision surfaces, times the instant's own opacity
SHAPE_ALPHA = 0.22
SHAPE_COLOR = "0.55"
#: points closer than this (m) are one point of the polyline
SAME_POINT = 1e-9


def _pose_terms(robot, q):
    """Joint axis points and axes, body origins, tool frame and shape poses at q."""
    from ..robots import collision_poses, joint_axis_points

    points, axes = joint_axis_points(robot, q)
    return points, axes, robot.link_frames(q), robot.tool_frame(q), collision_poses(robot, q)


#: :func:`_pose_terms` in one compiled call (robots are pytrees: one compilation serves
#: every robot of a structure), over a stack of configurations: for a robot whose frames
#: have no recursive form in NumPy (:func:`_pose_terms_numpy`)
_kinematics_batch = eqx.filter_jit(lambda robot, qs: jax.vmap(lambda q: _pose_terms(robot, q))(qs))


def _pose_terms_numpy(robot, qs):
    """:func:`_pose_terms` at the configurations ``qs`` (k, n) by the recursive pass in
    NumPy (:mod:`armctl.robots.numeric`: nothing to compile, the same frames to round-off);
    None for a robot without one."""
    arrays = numeric.kinematic_arrays(robot)
    if arrays is None:
        return None
    ch = numeric.Pass(arrays, qs)
    frames = ch.frames()
    tool = numeric.tool_frame(arrays, qs, ch)
    shapes = tuple(robot.collision) if arrays.kind == "chain" else ()
    if shapes:
        base = np.broadcast_to(arrays.base, (len(qs), 1, 4, 4))
        bodies = np.concatenate([base, frames], axis=1)[:, [s.body for s in shapes]]
        local = np.asarray([s.origin for s in shapes], dtype=float)
        poses = np.einsum("mkij,kjl->mkil", bodies, local)
    else:
        poses = np.zeros((len(qs), 0, 4, 4))
    return ch.o, ch.z, frames, tool, poses


def _pose_terms_batch(robot, qs):
    """``(points, axes, frames, tool, shape poses)`` at the configurations ``qs`` (k, n),
    NumPy arrays with a leading axis of k."""
    qs = np.atleast_2d(np.asarray(qs, dtype=float))
    terms = _pose_terms_numpy(robot, qs)
    if terms is None:
        terms = _kinematics_batch(robot, jnp.asarray(qs))
    return tuple(np.asarray(a) for a in terms)


@dataclass(frozen=True)
class ArmGeometry:
    """The drawn arm at one configuration, world frame, m (numpy arrays).

    ``base`` (3,); ``points``/``axes`` (n, 3) joint axis points and unit axes; ``prismatic``
    per joint; ``frames`` (n, 4, 4) the link frames and ``tool`` (4, 4); ``path`` (k, 3) the
    link polyline; ``shapes`` the robot's collision shapes with their world poses (k, 4, 4).
    """

    base: np.ndarray
    points: np.ndarray
    axes: np.ndarray
    prismatic: tuple[bool, ...]
    frames: np.ndarray
    tool: np.ndarray
    path: np.ndarray
    shapes: tuple
    shape_poses: np.ndarray

    def extent_points(self) -> np.ndarray:
        """Every point the drawing reaches (polyline and shape corners), for axis limits."""
        corners = [self.path]
        for shape, pose in zip(self.shapes, self.shape_poses):
            for face in _shape_faces(shape, pose):
                corners.append(face)
        return np.vstack(corners)


def arm_geometry(robot, q) -> ArmGeometry:
    """:class:`ArmGeometry` of ``robot`` at ``q`` (rad, m for prismatic joints)."""
    points, axes, frames, tool, poses = (a[0] for a in _pose_terms_batch(robot, q))
    base = np.asarray(robot.base_of, dtype=float)[:3, 3]
    # link i runs from joint i's axis point through body i's origin (a slide moves it along
    # the axis) to joint i+1's axis point; the last to the end effector
    chain = [base]
    for o, origin in zip(points, frames[:, :3, 3]):
        chain += [o, origin]
    chain.append(tool[:3, 3])
    path = np.vstack(chain)
    keep = np.ones(len(path), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(path, axis=0), axis=1) > SAME_POINT
    shapes = tuple(robot.collision)
    prismatic = tuple(robot.prismatic)
    return ArmGeometry(base, points, axes, prismatic, frames, tool, path[keep], shapes, poses)


@dataclass(frozen=True)
class ArmFrames:
    """The drawn arm at k configurations (a run's playback), world frame, m: the arrays of
    :class:`ArmGeometry` with a leading axis of k, and the links' polyline without merging
    coincident points, so that every configuration has the same points (``chain``, (k, 2n +
    2, 3): the base, each joint's axis point and body origin, the end effector)."""

    base: np.ndarray
    points: np.ndarray
    axes: np.ndarray
    prismatic: tuple[bool, ...]
    frames: np.ndarray
    tool: np.ndarray
    chain: np.ndarray
    shapes: tuple
    shape_poses: np.ndarray


def arm_frames(robot, qs) -> ArmFrames:
    """:class:`ArmFrames` of ``robot`` at the configurations ``qs`` (k, n), in one call
    (the same kinematics as :func:`arm_geometry`)."""
    points, axes, frames, tool, poses = _pose_terms_batch(robot, qs)
    base = np.asarray(robot.base_of, dtype=float)[:3, 3]
    k, n = points.shape[:2]
    chain = np.empty((k, 2 * n + 2, 3))
    chain[:, 0] = base
    chain[:, 1 : 2 * n + 1 : 2] = points
    chain[:, 2 : 2 * n + 2 : 2] = frames[:, :, :3, 3]
    chain[:, -1] = tool[:, :3, 3]
    shapes = tuple(robot.collision)
    prismatic = tuple(robot.prismatic)
    return ArmFrames(base, points, axes, prismatic, frames, tool, chain, shapes, poses)


def arm_extent(geometries) -> float:
    """The largest side of the box around the drawn arms, m (at least 1 cm)."""
    pts = np.vstack([g.extent_points() for g in geometries])
    return max(float(np.max(pts.max(axis=0) - pts.min(axis=0))), 0.01)


#: tool points closer than this fraction of the drawing's size share one time label
LABEL_MERGE = 0.06


def label_times(ax, tips, times, size: float) -> list[str]:
    """Label the tool points ``tips`` (3-vectors) with their ``times`` (s) on a 3-D axes;
    points closer than :data:`LABEL_MERGE` of ``size`` share one label ("5, 10, 15 s"), so
    no two labels overlap.  Returns the texts written."""
    groups: list[tuple[np.ndarray, list[float]]] = []
    for tip, t in zip(tips, times):
        tip = np.asarray(tip, dtype=float)
        for g in groups:
            if np.linalg.norm(g[0] - tip) < LABEL_MERGE * size:
                g[1].append(t)
                break
        else:
            groups.append((tip, [t]))
    texts = []
    for tip, ts in groups:
        text = " " + ", ".join(f"{t:.2g}" for t in ts) + " s"
        ax.text(*tip, text, fontsize=7, color="0.2")
        texts.append(text.strip())
    return texts


# ---------------------------------------------------------------------------
# low-polygon surfaces: lists of (4, 3) faces (quads) in the world frame
# ---------------------------------------------------------------------------


def _perpendicular(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing ``axis`` to a right-handed orthonormal frame."""
    a = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(a, u)


def _cylinder(centre, axis, radius: float, length: float, sides: int) -> list[np.ndarray]:
    """Side quads and the two caps of a cylinder centred on ``centre`` along ``axis``."""
    u, v = _perpendicular(axis)
    a = axis / np.linalg.norm(axis)
    angles = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    ring = radius * (np.cos(angles)[:, None] * u + np.sin(angles)[:, None] * v)
    bottom, top = centre - 0.5 * length * a + ring, centre + 0.5 * length * a + ring
    nxt = np.roll(np.arange(sides), -1)
    faces = [np.stack([bottom[i], bottom[j], top[j], top[i]]) for i, j in enumerate(nxt)]
    # each cap as a fan of quads: mplot3d pads polygons of unequal length with uninitialised
    # values (overflow warnings in its projection), so every face here has four corners
    for cap in (bottom, top[::-1]):
        faces += [cap[[0, i, i + 1, i + 2]] for i in range(1, sides - 2, 2)]
    return faces


def _box(centre, R: np.ndarray, size) -> list[np.ndarray]:
    """The six faces of a box of edge lengths ``size`` with axes R's columns."""
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
    corners = centre + (0.5 * signs * np.asarray(size)) @ R.T
    # corner index = 4 x + 2 y + z with x, y, z in {0, 1}
    faces = ((0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3))
    return [corners[list(f)] for f in faces]


def _sphere(centre, radius: float) -> list[np.ndarray]:
    """Quads of a coarse latitude-longitude sphere."""
    lat = np.linspace(0.0, np.pi, SPHERE_RINGS + 1)
    lon = np.linspace(0.0, 2 * np.pi, SPHERE_SEGMENTS + 1)
    P = radius * np.stack(
        [
            np.sin(lat)[:, None] * np.cos(lon)[None],
            np.sin(lat)[:, None] * np.sin(lon)[None],
            np.cos(lat)[:, None] * np.ones_like(lon)[None],
        ],
        axis=-1,
    )
    P = P + centre
    return [
        np.stack([P[i, j], P[i, j + 1], P[i + 1, j + 1], P[i + 1, j]])
        for i in range(SPHERE_RINGS)
        for j in range(SPHERE_SEGMENTS)
    ]


def _shape_faces(shape, pose: np.ndarray) -> list[np.ndarray]:
    R, c = pose[:3, :3], pose[:3, 3]
    if shape.kind == "box":
        return _box(c, R, shape.size)
    if shape.kind == "cylinder":
        radius, length = shape.size
        return _cylinder(c, R[:, 2], radius, length, SHAPE_SIDES)
    return _sphere(c, shape.size[0])


def _joint_faces(geometry: ArmGeometry, size: float) -> list[np.ndarray]:
    length, radius = JOINT_LENGTH * size, JOINT_RADIUS * size
    faces: list[np.ndarray] = []
    for o, z, slides in zip(geometry.points, geometry.axes, geometry.prismatic):
        if slides:
            u, v = _perpendicular(z)
            R = np.stack([u, v, z / np.linalg.norm(z)], axis=1)
            faces += _box(o, R, (2.2 * radius, 2.2 * radius, 1.4 * length))
        else:
            faces += _cylinder(o, z, radius, length, JOINT_SIDES)
    return faces


# ---------------------------------------------------------------------------
# drawing
# ---------------------------------------------------------------------------


def draw_arm(
    ax,
    geometry: ArmGeometry,
    size: float,
    color,
    alpha: float = 1.0,
    label=None,
    base_shapes: bool = True,
):
    """Draw one instant of the arm on a 3-D ``ax``; ``size``: the figure's arm extent (m),
    which scales the joints.  ``base_shapes``: also the shapes of body 0, which do not move
    (a figure of several instants draws them once).  Returns the artists added."""
    (line,) = ax.plot(
        *geometry.path.T, "-o", color=color, alpha=alpha, lw=3.2, ms=3, label=label, zorder=3
    )
    artists = [line]
    joints = Poly3DCollection(
        _joint_faces(geometry, size),
        facecolors=color,
        edgecolors="0.15",
        linewidths=0.3,
        alpha=alpha,
        zorder=4,
    )
    ax.add_collection3d(joints, autolim=False)
    artists.append(joints)
    faces = [
        f
        for s, T in zip(geometry.shapes, geometry.shape_poses)
        if base_shapes or s.body != 0
        for f in _shape_faces(s, T)
    ]
    if faces:
        shapes = Poly3DCollection(
            faces,
            facecolors=SHAPE_COLOR,
            edgecolors="0.35",
            linewidths=0.2,
            alpha=SHAPE_ALPHA * alpha,
            zorder=5,
        )
        ax.add_collection3d(shapes, autolim=False)
        artists.append(shapes)
    return artists
