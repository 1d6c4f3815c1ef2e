"""Inverse kinematics: reaches reachable points, respects joint limits, fails cleanly on an
unreachable shape, and reproduces the thesis's joint circles and start poses."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.references import (
    CanvasFrame,
    Circle,
    CircleReference,
    Heart,
    Lemniscate,
    UnreachableError,
    solve_ik,
)
from armctl.robots import end_effector_position, get_robot
from helpers import rounded

#: IK convergence tolerance used below, m (the solver's default is 1e-9)
IK_TOL = 1e-9
#: joint angles from two exact solutions of the same point agree to this, rad
JOINT_TOL = 1e-6
#: m: the residual held of a batch solved from a cold start (40 random reachable points)
COLD_START_TOL_M = 1e-8


@pytest.fixture(scope="module")
def pera3():
    return get_robot("pera3")


def fk(robot, qs) -> np.ndarray:
    """Tool points of many configurations (one compiled vmap)."""
    return np.asarray(jax.jit(jax.vmap(lambda q: robot.tool_frame(q)[:3, 3]))(jnp.asarray(qs)))


def joint_circle(ref, ts) -> np.ndarray:
    return np.asarray(jax.vmap(ref.position)(jnp.asarray(ts)))


def test_reaches_the_circle_and_matches_5_1_at_its_quarter_points(pera3):
    shape = Circle()
    ts = np.linspace(0.0, 15.0, 61)
    rep = solve_ik(pera3, np.asarray(shape.positions(ts)), q0=np.zeros(3))
    assert rep.max_residual < IK_TOL
    np.testing.assert_allclose(fk(pera3, rep.q), np.asarray(shape.positions(ts)), atol=IK_TOL)
    analytic = joint_circle(CircleReference(), ts)
    quarters = slice(None, None, 15)  # t = 0, T/4, T/2, 3T/4, T
    np.testing.assert_allclose(rep.q[quarters], analytic[quarters], atol=JOINT_TOL)


def test_the_joint_circle_5_1_is_not_quite_the_cartesian_circle_5_3(pera3):
    # A finding: sinusoidal joints (5.1) trace a curve whose radius dips to 0.1985 m and whose
    # x wanders by 0.7 mm between the quarter points, and which runs up to 5 mm ahead of
    # or behind the circle (5.3)-(5.5) at the same t.
    ts = np.linspace(0.0, 15.0, 301)
    p = fk(pera3, joint_circle(CircleReference(), ts))
    radius = np.linalg.norm(p[:, 1:] - [0.0, -0.32], axis=1)
    assert radius.min() == pytest.approx(0.19853, abs=1e-4) and radius.max() == pytest.approx(0.2)
    assert np.ptp(p[:, 0]) == pytest.approx(6.7e-4, abs=0.2e-4)
    lag = np.linalg.norm(p - np.asarray(Circle().positions(ts)), axis=1).max()
    assert lag == pytest.approx(5.1e-3, abs=0.2e-3)


def test_start_poses_of_the_lemniscate_and_heart_are_5_21_and_5_24(pera3):
    lem = solve_ik(pera3, np.asarray(Lemniscate().position(0.0)), q0=np.zeros(3))
    heart = solve_ik(pera3, np.asarray(Heart().position(0.0)), q0=np.zeros(3))
    np.testing.assert_allclose(lem.q[0], [0.05, 0.50, 1.45], atol=rounded(2))  # (5.21), 2 digits
    np.testing.assert_allclose(heart.q[0], [0.19, 0.0, 0.71], atol=rounded(2))  # (5.24)


def test_random_reachable_points_within_limits(pera3):
    rng = np.random.default_rng(3)
    lo, hi = np.asarray(pera3.joint_limits).T
    qs = lo + (hi - lo) * rng.uniform(0.05, 0.95, size=(40, 3))
    targets = fk(pera3, qs)
    rep = solve_ik(pera3, targets)  # cold start from the middle of the limits, then warm
    assert rep.max_residual < COLD_START_TOL_M
    assert np.all(rep.q >= lo - 1e-12) and np.all(rep.q <= hi + 1e-12)
    np.testing.assert_allclose(fk(pera3, rep.q), targets, atol=COLD_START_TOL_M)


def test_respects_joint_limits_for_a_point_only_reachable_outside_them(pera3):
    # q3 = -0.5 (elbow bent backwards) is outside [0, 145] deg; its mirror image q3 = +0.5 is
    # inside with another q1, so a solution inside the limits exists and is the one returned
    outside = end_effector_position(pera3, jnp.asarray([0.3, 0.2, -0.5]))
    rep = solve_ik(pera3, np.asarray(outside), q0=np.asarray([0.3, 0.2, 0.1]))
    lo, hi = np.asarray(pera3.joint_limits).T
    assert rep.max_residual < IK_TOL
    assert np.all(rep.q >= lo) and np.all(rep.q <= hi)


def test_unreachable_shape_fails_cleanly_naming_the_point_and_distance(pera3):
    # a circle of radius 0.5 m on the thesis's plane: the arm (0.8 m, shoulder at the origin)
    # cannot reach its far side
    big = Circle(radius=0.5, center=(0.0, -0.32))
    ts = np.linspace(0.0, 15.0, 31)
    with pytest.raises(UnreachableError) as info:
        solve_ik(pera3, np.asarray(big.positions(ts)))
    msg = str(info.value)
    assert "\n" not in msg
    assert (
        "point " in msg and "of 31" in msg and "out of reach of 'pera3'" in msg and "mm away" in msg
    )
    rep = solve_ik(pera3, np.asarray(big.positions(ts)), raise_on_failure=False)
    worst = rep.worst
    # the reported miss is the true distance from the closest pose found to the target
    reach = float(np.linalg.norm(np.asarray(big.position(ts[worst]))))
    assert rep.position_error[worst] == pytest.approx(reach - 0.8, abs=2e-3)


def test_bad_targets_are_input_errors(pera3):
    from armctl.errors import InputError

    with pytest.raises(InputError, match=r"\(k, 3\)"):
        solve_ik(pera3, np.zeros((4, 2)))
    with pytest.raises(InputError, match="NaN"):
        solve_ik(pera3, np.full(3, np.nan))
    with pytest.raises(InputError, match="q0 must have 3"):
        solve_ik(pera3, np.zeros(3), q0=np.zeros(2))


def test_warm_start_gives_a_continuous_joint_path(pera3):
    ts = np.linspace(0.0, 15.0, 601)
    rep = solve_ik(pera3, np.asarray(Heart().positions(ts)))
    steps = np.abs(np.diff(rep.q, axis=0)).max()
    assert steps < 0.05  # rad per 25 ms: no branch switches


def test_pera5_with_the_marker_axis_reproduces_the_wrist_circle_5_40():
    robot = get_robot("pera5")
    frame = CanvasFrame(origin=(math.sqrt(0.28**2 - 0.14**2) + 0.2, 0, 0))
    shape = Circle(radius=0.14, center=(0.0, -0.32), canvas=frame)
    ts = np.linspace(0.0, 15.0, 31)
    rep = solve_ik(robot, np.asarray(shape.positions(ts)), q0=np.zeros(5), axis=(1.0, 0.0, 0.0))
    assert rep.max_residual < IK_TOL
    # the marker stays normal to the canvas
    axes = np.asarray(jax.vmap(lambda q: robot.tool_frame(q)[:3, 0])(jnp.asarray(rep.q)))
    np.testing.assert_allclose(axes, np.tile([1.0, 0.0, 0.0], (len(ts), 1)), atol=IK_TOL)
    ref = CircleReference(radius=0.14, length=0.28, n=5, wrist=True)
    analytic = joint_circle(ref, ts)
    quarters = slice(None, None, 15)
    np.testing.assert_allclose(rep.q[quarters], analytic[quarters], atol=JOINT_TOL)
