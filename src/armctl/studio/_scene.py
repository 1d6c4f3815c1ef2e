"""The arm in 3-D: the robot's own geometry, as the figures draw it, posed at each frame.

Links are the polyline through the joint axes and body origins (:func:`armctl.plotting.
arm_frames`), joints are short cylinders along their axes (boxes for prismatic joints), a
URDF's collision boxes, cylinders and spheres are drawn translucent where it has them
(armctl reads no mesh files, so meshes are not drawn).  The reference path of the tool (or
a task-space law's target) is drawn in red, the tool's trail in blue, a pinned run's trail
in grey.  :meth:`ArmScene.show` poses the arm at one playback frame.
"""

from typing import Any

import numpy as np

#: joint cylinder length and radius, as fractions of the arm's extent (as the figures)
JOINT_LENGTH, JOINT_RADIUS = 0.07, 0.022
LINK_THICKNESS = 0.018
ARM, JOINT, SHAPE = (70, 70, 80), (150, 160, 175), (140, 140, 140)
REFERENCE, TRAIL, PINNED = (214, 39, 40), (31, 119, 180), (150, 150, 150)


def _wxyz(R: np.ndarray) -> np.ndarray:
    from viser import transforms

    return np.asarray(transforms.SO3.from_matrix(R).wxyz)


def _z_to(axis: np.ndarray) -> np.ndarray:
    """The rotation taking z to ``axis`` (a unit vector), as a quaternion."""
    a = axis / (np.linalg.norm(axis) or 1.0)
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(helper, a)
    u /= np.linalg.norm(u)
    return _wxyz(np.stack([u, np.cross(a, u), a], axis=1))


def _segments(points: np.ndarray) -> np.ndarray:
    return np.stack([points[:-1], points[1:]], axis=1)


def extent(frames: dict[str, Any]) -> float:
    """The largest side of the box around the arm over the run, m (at least 5 cm)."""
    pts = frames["chain"].reshape(-1, 3)
    return max(float(np.max(pts.max(axis=0) - pts.min(axis=0))), 0.05)


class ArmScene:
    """The arm, its paths and the ground in one client's scene (``client.scene``)."""

    def __init__(self, scene, frames: dict[str, Any]) -> None:
        self.scene = scene
        self.frames = frames
        size = extent(frames)
        self.size = size
        scene.reset()
        scene.set_up_direction("+z")
        scene.add_grid("/ground", width=4 * size, height=4 * size, cell_size=size / 5,
                       section_size=size, position=(0.0, 0.0, float(frames["chain"][:, :, 2].min())))  # fmt: skip
        self.links = scene.add_line_segments(
            "/arm/links", _segments(frames["chain"][0]), ARM, thickness=LINK_THICKNESS * size
        )
        self.joints = []
        for i, prismatic in enumerate(frames["prismatic"]):
            L, r = JOINT_LENGTH * size, JOINT_RADIUS * size
            if prismatic:
                h = scene.add_box(f"/arm/joint{i}", dimensions=(2.2 * r, 2.2 * r, 1.4 * L),
                                  color=JOINT)  # fmt: skip
            else:
                h = scene.add_cylinder(f"/arm/joint{i}", radius=r, height=L, color=JOINT)
            self.joints.append(h)
        self.shapes = []
        for k, (_, kind, dims) in enumerate(frames["shapes"]):
            name = f"/arm/shape{k}"
            if kind == "box":
                h = scene.add_box(name, dimensions=tuple(dims), color=SHAPE, opacity=0.3)
            elif kind == "cylinder":
                h = scene.add_cylinder(name, radius=dims[0], height=dims[1], color=SHAPE,
                                       opacity=0.3)  # fmt: skip
            else:
                h = scene.add_icosphere(name, radius=dims[0], color=SHAPE, opacity=0.3)
            self.shapes.append(h)
        self.tool = scene.add_icosphere("/arm/tool", radius=0.02 * size, color=TRAIL)
        ref = frames.get("reference_path")
        if ref is not None and len(ref) > 1:
            scene.add_line_segments("/paths/reference", _segments(ref), REFERENCE,
                                    thickness=0.006 * size)  # fmt: skip
        self.trail = scene.add_line_segments(
            "/paths/trail", _segments(frames["tool"]), TRAIL, thickness=0.005 * size
        )
        self.pinned_trail = None
        self.show(0)

    def set_target(self, point) -> None:
        """Mark a task-space law's target point (m)."""
        if point is not None:
            self.scene.add_icosphere("/paths/target", radius=0.025 * self.size,
                                     color=REFERENCE, position=tuple(map(float, point)))  # fmt: skip

    def set_pinned(self, frames: dict[str, Any] | None) -> None:
        """Show (or remove) the pinned run's tool trail."""
        if self.pinned_trail is not None:
            self.pinned_trail.remove()
            self.pinned_trail = None
        if frames is not None:
            self.pinned_trail = self.scene.add_line_segments(
                "/paths/pinned", _segments(frames["tool"]), PINNED, thickness=0.004 * self.size
            )

    def show(self, k: int) -> None:
        """Pose the arm at playback frame ``k``."""
        f = self.frames
        k = int(np.clip(k, 0, len(f["t"]) - 1))
        self.links.points = _segments(f["chain"][k]).astype(np.float32)
        for i, h in enumerate(self.joints):
            h.position = tuple(map(float, f["points"][k, i]))
            h.wxyz = tuple(map(float, _z_to(f["axes"][k, i])))
        for _, h, pose in zip(f["shapes"], self.shapes, f["shape_poses"][k]):
            h.position = tuple(map(float, pose[:3, 3]))
            h.wxyz = tuple(map(float, _wxyz(pose[:3, :3])))
        self.tool.position = tuple(map(float, f["tool"][k]))
