"""The 3-D arm of the figures: links through the joint axes, joints, collision shapes."""

from types import SimpleNamespace

import jax.numpy as jnp
import numpy as np
import pytest
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from armctl.plotting import arm_points, plot_arm, pose_figure
from armctl.plotting._arm_drawing import (
    JOINT_LENGTH,
    JOINT_RADIUS,
    JOINT_SIDES,
    SHAPE_SIDES,
    SPHERE_RINGS,
    SPHERE_SEGMENTS,
    _joint_faces,
    _pose_terms,
    _pose_terms_numpy,
    _shape_faces,
    arm_geometry,
)
from armctl.plotting._figures import _ee_path
from armctl.robots import (
    collision_poses,
    end_effector_position,
    get_robot,
    joint_axis_points,
    robot_from_urdf,
    robot_names,
)

#: drawn vertices against the forward kinematics they are built from: round-off, m
TOL_FK = 1e-12

#: a shoulder and a slide; a box on the base, a cylinder on the upper arm, a sphere on the
#: forearm and a mesh (not drawn)
ARM_URDF = """<?xml version="1.0"?>
<robot name="drawn">
  <link name="base"><collision><geometry><box size="0.2 0.3 0.1"/></geometry></collision></link>
  <link name="upper">
    <inertial><origin xyz="0.2 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.4"/></geometry></collision>
    <collision><geometry><mesh filename="package://drawn/upper.stl"/></geometry></collision>
  </link>
  <link name="fore">
    <inertial><origin xyz="0.15 0 0"/><mass value="0.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.4 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.2" effort="10" velocity="1"/></joint>
</robot>
"""
#: faces of the low-polygon box, cylinder (sides and quad-fan caps) and sphere
BOX_FACES = 6
CYLINDER_FACES = SHAPE_SIDES + 2 * (SHAPE_SIDES // 2 - 1)
SPHERE_FACES = SPHERE_RINGS * SPHERE_SEGMENTS
JOINT_FACES = JOINT_SIDES + 2 * (JOINT_SIDES // 2 - 1)


@pytest.fixture(scope="module")
def urdf_arm():
    return robot_from_urdf(ARM_URDF)


def _run(robot, q1, k=120):
    """A stand-in trajectory: a straight joint move over 2 s (what the figures read)."""
    t = np.linspace(0.0, 2.0, k)
    q = t[:, None] / 2.0 * np.asarray(q1)[None]
    ee = np.array([np.asarray(end_effector_position(robot, jnp.asarray(x))) for x in q])
    rot = np.repeat(np.eye(3)[None], k, axis=0)
    return SimpleNamespace(t=t, q=q, q_ref=q, ee=ee, ee_rotation=rot)


def _polygons(fig) -> list[int]:
    """Polygons per Poly3DCollection of the figure's 3-D axes, after an Agg draw."""
    fig.canvas.draw()
    ax = next(a for a in fig.axes if a.name == "3d")
    return [len(c.get_paths()) for c in ax.collections if isinstance(c, Poly3DCollection)]


def test_links_run_through_the_joint_axis_points(urdf_arm):
    q = jnp.array([0.6, 0.15])
    arm = arm_geometry(urdf_arm, q)
    points, axes = (np.asarray(a) for a in joint_axis_points(urdf_arm, q))
    frames = np.asarray(urdf_arm.link_frames(q))
    # base, shoulder axis point, slide axis point, the slid forearm's origin (the tip link:
    # the end effector is that same point, drawn once)
    want = np.vstack([np.zeros(3), points, frames[1, :3, 3]])
    np.testing.assert_allclose(arm.path, want, atol=TOL_FK)
    np.testing.assert_allclose(arm.path[-1], end_effector_position(urdf_arm, q), atol=TOL_FK)
    np.testing.assert_allclose(arm.path[3] - arm.path[2], 0.15 * axes[1], atol=TOL_FK)


def test_joints_are_drawn_along_their_axes(urdf_arm):
    q = jnp.array([0.6, 0.15])
    arm = arm_geometry(urdf_arm, q)
    size = 0.8  # the figure's arm extent, m
    faces = np.array(_joint_faces(arm, size))
    assert len(faces) == JOINT_FACES + 6
    r = faces[:JOINT_FACES].reshape(-1, 3) - arm.points[0]  # the revolute joint: a cylinder
    along = r @ arm.axes[0]
    radial = np.linalg.norm(r - along[:, None] * arm.axes[0], axis=1)
    np.testing.assert_allclose(np.abs(along), JOINT_LENGTH * size / 2, atol=TOL_FK)
    np.testing.assert_allclose(radial, JOINT_RADIUS * size, atol=TOL_FK)
    box = faces[-6:].reshape(-1, 3) - arm.points[1]  # the prismatic joint: a box on its axis
    np.testing.assert_allclose(box.mean(axis=0), 0.0, atol=TOL_FK)
    assert np.ptp(box @ arm.axes[1]) > np.ptp(box @ np.cross(arm.axes[1], arm.axes[0]))


def test_shapes_are_drawn_where_the_bodies_hold_them(urdf_arm):
    q = jnp.array([-0.4, 0.1])
    poses = np.asarray(collision_poses(urdf_arm, q))
    np.testing.assert_allclose(arm_geometry(urdf_arm, q).shape_poses, poses, atol=TOL_FK)
    box, cylinder, sphere = urdf_arm.collision
    # box: corners at +-size/2 in its frame
    corners = np.array(_shape_faces(box, poses[0])).reshape(-1, 3) - poses[0][:3, 3]
    local = corners @ poses[0][:3, :3]
    np.testing.assert_allclose(np.abs(local), np.broadcast_to(np.array(box.size) / 2, local.shape))
    # cylinder: on its radius, ends at +-length/2 along its local z
    v = np.array(_shape_faces(cylinder, poses[1])).reshape(-1, 3) - poses[1][:3, 3]
    z = poses[1][:3, 2]
    along = v @ z
    np.testing.assert_allclose(np.abs(along), cylinder.size[1] / 2, atol=TOL_FK)
    radial = np.linalg.norm(v - along[:, None] * z, axis=1)
    assert np.all(radial <= cylinder.size[0] + TOL_FK) and radial.max() > 0.99 * cylinder.size[0]
    # sphere: every vertex on its radius around its centre
    s = np.array(_shape_faces(sphere, poses[2])).reshape(-1, 3) - poses[2][:3, 3]
    np.testing.assert_allclose(np.linalg.norm(s, axis=1), sphere.size[0], atol=TOL_FK)
    counts = [len(_shape_faces(s_, T)) for s_, T in zip(urdf_arm.collision, poses)]
    assert counts == [BOX_FACES, CYLINDER_FACES, SPHERE_FACES]
    assert all(np.shape(f) == (4, 3) for s_, T in zip(urdf_arm.collision, poses)
               for f in _shape_faces(s_, T))  # fmt: skip


def test_a_urdf_arm_figure_draws_its_shapes(urdf_arm):
    """plot_arm draws 5 instants: per instant one collection of joints and one of the moving
    shapes (cylinder and sphere); the base's box once.  Without the shapes only the joints."""
    run = _run(urdf_arm, [1.0, 0.2])
    with_shapes = _polygons(plot_arm(run, urdf_arm, title="shapes"))
    plain = _polygons(plot_arm(run, urdf_arm.replace(collision=())))
    instants = 5
    assert len(plain) == instants and len(with_shapes) == 2 * instants
    moving = CYLINDER_FACES + SPHERE_FACES
    assert sum(with_shapes) - sum(plain) == instants * moving + BOX_FACES


def test_pose_figure_draws_the_shapes_too(urdf_arm):
    run = _run(urdf_arm, [0.8, 0.1])
    fig = pose_figure(urdf_arm, [run], run.ee[-1])
    counts = _polygons(fig)
    assert len(counts) == 2 * 4  # four instants (ARM_FRACTIONS), joints and shapes each
    assert sum(counts) > 4 * (CYLINDER_FACES + SPHERE_FACES)


def test_a_robot_without_shapes_draws_as_before():
    """A DH robot: the link line is the stick through the frame origins (modified DH: the
    frame origins are the joint axis points) and no shape is drawn, only the joints."""
    robot = get_robot("pera3")
    q1 = np.array([0.5, 0.8, -0.6])
    fig = plot_arm(_run(robot, q1), robot)
    counts = _polygons(fig)
    assert counts == [3 * JOINT_FACES] * 5
    ax = next(a for a in fig.axes if a.name == "3d")
    arm_lines = [ln for ln in ax.get_lines() if ln.get_linewidth() > 3.0]
    assert len(arm_lines) == 5
    drawn = np.array(arm_lines[-1].get_data_3d()).T
    np.testing.assert_allclose(drawn, arm_points(robot, q1), atol=TOL_FK)


@pytest.mark.parametrize("name", [*robot_names(), "urdf-arm"])
def test_the_drawn_frames_in_numpy_are_the_robots_own(name, urdf_arm):
    """The figures' kinematics, evaluated in NumPy (nothing compiled), against the robot's
    JAX kinematics (joint axis points, link and tool frames, the shapes' poses) at random
    configurations; every shipped robot has the NumPy path (a printed model its DH frames)."""
    robot = urdf_arm if name == "urdf-arm" else get_robot(name)
    qs = np.random.default_rng(3).uniform(-1.0, 1.0, (4, robot.n)) * 0.2
    mine = _pose_terms_numpy(robot, qs)
    assert mine is not None
    for got, k in zip(mine, range(5)):
        want = np.stack([np.asarray(_pose_terms(robot, jnp.asarray(q))[k]) for q in qs])
        np.testing.assert_allclose(got, want, atol=TOL_FK, rtol=0)
    assert mine[4].shape[1] == (len(robot.collision) if name == "urdf-arm" else 0)
    np.testing.assert_allclose(
        _ee_path(robot, qs),
        np.stack([np.asarray(end_effector_position(robot, jnp.asarray(q))) for q in qs]),
        atol=TOL_FK, rtol=0,
    )  # fmt: skip
