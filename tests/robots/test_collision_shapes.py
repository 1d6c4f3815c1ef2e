"""Joint axes in the world and a URDF's collision primitives (what the 3-D figures draw)."""

import jax.numpy as jnp
import numpy as np
import pytest

from armctl.errors import DescriptionError
from armctl.robots import (
    ChainRobot,
    CollisionShape,
    collision_poses,
    get_robot,
    joint_axis_points,
    robot_from_urdf,
)
from armctl.robots._chain import axis_rotation
from armctl.robots._urdf_tree import rpy_matrix

#: forward kinematics compared with itself through another path: agreement to round-off (m, 1)
TOL_FK = 1e-12

#: a revolute shoulder, a prismatic forearm, a fixed hand; box on the base, cylinder on the
#: upper arm, sphere on the hand (fused into the forearm), and a mesh that is not read
SHAPES_URDF = """<?xml version="1.0"?>
<robot name="shapes">
  <link name="base"><collision><geometry><box size="0.2 0.3 0.1"/></geometry></collision></link>
  <link name="upper">
    <inertial><origin xyz="0.2 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.4"/></geometry></collision>
    <collision><geometry><mesh filename="package://shapes/upper.stl"/></geometry></collision>
  </link>
  <link name="fore">
    <inertial><origin xyz="0.15 0 0"/><mass value="0.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="hand"><collision><origin xyz="0.05 0 0.01" rpy="0.3 0 0"/>
    <geometry><sphere radius="0.05"/></geometry></collision></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.4 0 0" rpy="0 0 0.2"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.2" effort="10" velocity="1"/></joint>
  <joint name="wrist" type="fixed"><parent link="fore"/><child link="hand"/>
    <origin xyz="0.3 0 0"/></joint>
</robot>
"""


def _homog(R, p):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def random_chain(n: int, seed: int) -> ChainRobot:
    """A chain of random joint origins, axes and types, on a random base."""
    rng = np.random.default_rng(seed)

    def pose():
        return _homog(rpy_matrix(*rng.uniform(-np.pi, np.pi, 3)), rng.uniform(-0.4, 0.4, 3))

    axes = rng.standard_normal((n, 3))
    types = tuple(str(t) for t in rng.choice(["revolute", "prismatic"], n))
    return ChainRobot(
        name="random",
        joint_types=types,
        origin=jnp.asarray(np.array([pose() for _ in range(n)])),
        axis=jnp.asarray(axes / np.linalg.norm(axes, axis=1, keepdims=True)),
        tool=jnp.asarray(pose()),
        base=jnp.asarray(pose()),
        mass=jnp.ones(n),
        com=jnp.zeros((n, 3)),
        inertia=jnp.broadcast_to(0.01 * jnp.eye(3), (n, 3, 3)),
        joint_limits=jnp.tile(jnp.array([-3.0, 3.0]), (n, 1)),
        torque_limits=jnp.full(n, 10.0),
        velocity_limits=jnp.full(n, jnp.inf),
        armature=jnp.zeros(n),
        viscous=jnp.zeros(n),
        coulomb=jnp.zeros(n),
        gravity=jnp.array([0.0, 0.0, -9.81]),
    )


ROBOTS = {
    "random chain": lambda: random_chain(6, 3),
    "modified DH (pera5)": lambda: get_robot("pera5"),
    "standard DH (wam7)": lambda: get_robot("wam7"),
    "printed model (pera3-thesis)": lambda: get_robot("pera3-thesis"),
}


@pytest.mark.parametrize("which", list(ROBOTS))
def test_joint_axes_are_the_axes_the_joints_move_about(which):
    """Turning joint i by d turns every later frame by Rot(axis_i, d) about axis_i's point
    (sliding moves it by d axis_i): the definition of the axis, checked on the link frames."""
    robot = ROBOTS[which]()
    if which == "random chain":
        assert set(robot.joint_types) == {"revolute", "prismatic"}
    q = jnp.asarray(np.random.default_rng(1).uniform(-1.0, 1.0, robot.n))
    points, axes = (np.asarray(a) for a in joint_axis_points(robot, q))
    assert points.shape == axes.shape == (robot.n, 3)
    np.testing.assert_allclose(np.linalg.norm(axes, axis=1), 1.0, atol=TOL_FK)
    frames = np.asarray(robot.link_frames(q))
    d = 0.37
    for i in range(robot.n):
        moved = np.asarray(robot.link_frames(q.at[i].add(d)))
        o, z = points[i], axes[i]
        if robot.prismatic[i]:
            want = frames[i:].copy()
            want[:, :3, 3] += d * z
        else:
            R = np.asarray(axis_rotation(jnp.asarray(z), d))
            want = frames[i:].copy()
            want[:, :3, :3] = R @ frames[i:, :3, :3]
            want[:, :3, 3] = (frames[i:, :3, 3] - o) @ R.T + o
        np.testing.assert_allclose(moved[i:], want, atol=TOL_FK, err_msg=f"joint {i + 1}")


def test_dh_joint_axes_are_the_dh_frames_z():
    """Modified DH: joint i turns about z of frame i; standard DH: about z of frame i-1."""
    for name, shift in (("pera5", 0), ("wam7", 1)):
        robot = get_robot(name)
        q = jnp.linspace(-0.8, 0.9, robot.n)
        frames = np.asarray(robot.link_frames(q))
        if shift:
            frames = np.concatenate([np.asarray(robot.base)[None], frames[:-1]])
        points, axes = joint_axis_points(robot, q)
        np.testing.assert_allclose(points, frames[:, :3, 3], atol=TOL_FK, err_msg=name)
        np.testing.assert_allclose(axes, frames[:, :3, 2], atol=TOL_FK, err_msg=name)


def test_chain_joint_points_are_the_joint_frame_origins():
    """Joint i's point is base origin_1 X_1 ... origin_i: the parent body's frame times the
    joint's origin as written (for a revolute joint also the origin of the body it turns)."""
    robot = random_chain(5, 8)
    q = jnp.asarray(np.random.default_rng(2).uniform(-1.0, 1.0, robot.n))
    parents = np.concatenate([np.asarray(robot.base)[None], np.asarray(robot.link_frames(q))[:-1]])
    joint_frames = parents @ np.asarray(robot.origin)
    points, axes = joint_axis_points(robot, q)
    np.testing.assert_allclose(points, joint_frames[:, :3, 3], atol=TOL_FK)
    want = np.einsum("nij,nj->ni", joint_frames[:, :3, :3], np.asarray(robot.axis))
    np.testing.assert_allclose(axes, want, atol=TOL_FK)


def test_collision_shapes_are_read_with_their_bodies_and_origins():
    robot = robot_from_urdf(SHAPES_URDF)
    kinds = [(s.link, s.kind, s.body) for s in robot.collision]
    assert kinds == [("base", "box", 0), ("upper", "cylinder", 1), ("hand", "sphere", 2)]  # no mesh
    box, cylinder, sphere = robot.collision
    assert box.size == (0.2, 0.3, 0.1) and box.origin == tuple(map(tuple, np.eye(4)))
    assert cylinder.size == (0.04, 0.4) and sphere.size == (0.05,)
    np.testing.assert_allclose(
        cylinder.pose, _homog(rpy_matrix(0, np.pi / 2, 0), [0.2, 0, 0]), atol=TOL_FK
    )
    # the hand is fused into the forearm 0.3 m out: the sphere keeps its pose in the hand
    np.testing.assert_allclose(
        sphere.pose, _homog(rpy_matrix(0.3, 0, 0), [0.35, 0, 0.01]), atol=TOL_FK
    )


def test_collision_poses_follow_the_bodies():
    robot = robot_from_urdf(SHAPES_URDF)
    q = jnp.array([0.7, 0.12])
    frames = np.concatenate([np.asarray(robot.base)[None], np.asarray(robot.link_frames(q))])
    poses = np.asarray(collision_poses(robot, q))
    for shape, pose in zip(robot.collision, poses):
        np.testing.assert_allclose(pose, frames[shape.body] @ shape.pose, atol=TOL_FK)
    # the box on the base does not move; the sphere rides the slide
    np.testing.assert_allclose(poses[0], np.eye(4), atol=TOL_FK)
    slid = np.asarray(collision_poses(robot, q.at[1].add(0.05)))
    _, axes = joint_axis_points(robot, q)
    np.testing.assert_allclose(slid[2, :3, 3] - poses[2, :3, 3], 0.05 * axes[1], atol=TOL_FK)


def test_robots_without_collision_data_have_no_shapes():
    for robot in (get_robot("pera3"), random_chain(3, 0)):
        assert collision_poses(robot, jnp.zeros(robot.n)).shape == (0, 4, 4)
    assert get_robot("pera3").n == 3 and random_chain(3, 0).collision == ()


def test_shapes_are_static_and_hashable():
    """Equal files give equal robots with equal hashes of their static data; a robot without
    the shapes is another structure (its own jit cache entry), not an equal one."""
    import jax

    a, b = robot_from_urdf(SHAPES_URDF), robot_from_urdf(SHAPES_URDF)
    assert a.collision == b.collision and hash(a.collision) == hash(b.collision)
    assert jax.tree.structure(a) == jax.tree.structure(b)
    assert jax.tree.structure(a) != jax.tree.structure(a.replace(collision=()))
    assert len(jax.tree.leaves(a)) == len(jax.tree.leaves(a.replace(collision=())))


@pytest.mark.parametrize(
    "geometry, message",
    [
        ('<box size="0.1 0.2"/>', "expected 3 numbers"),
        ('<cylinder radius="0.1"/>', "length: missing"),
        ('<sphere radius="-0.1"/>', "non-negative"),
        ('<sphere radius="nan"/>', "finite"),
    ],
)
def test_bad_collision_numbers_are_refused_with_one_line(geometry, message):
    text = SHAPES_URDF.replace('<sphere radius="0.05"/>', geometry)
    with pytest.raises(DescriptionError, match=message):
        robot_from_urdf(text)


def test_a_shape_names_its_sizes():
    with pytest.raises(ValueError, match="radius"):
        CollisionShape(0, "l", "sphere", (0.1, 0.2), tuple(map(tuple, np.eye(4))))
