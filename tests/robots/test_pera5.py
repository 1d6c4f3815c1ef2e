"""The 5-DoF PERA (thesis 000 section 5.3.8): kinematics, limits and V(q) against Appendix G."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import armctl  # noqa: F401  (float64)
from _appendix_g import L1, L2, L3, M1, M2, M3, G, appendix_g_gravity
from armctl.references import CircleReference
from armctl.robots import (
    end_effector_position,
    end_effector_rotation,
    get_robot,
    gravity_torque,
    robot_names,
)
from helpers import ACCUMULATED_ROUNDOFF, ALGEBRAIC, ROUNDOFF

CIRCLE_5 = CircleReference(radius=0.14, length=0.28, n=5, wrist=True)  # (5.40)/(5.41)
#: N m / rad: central differences (step 1e-6) of gravity torques of up to 7 N m, whose
#: round-off eps |N| / h is about 1e-9
FD_HESSIAN_TOL = 1e-8


@pytest.fixture(scope="module")
def pera5():
    return get_robot("pera5")


def test_pera5_is_built_in(pera5):
    assert "pera5" in robot_names()
    assert pera5.n == 5
    assert pera5.joint_names == (
        "shoulder_pitch",
        "shoulder_yaw",
        "elbow_pitch",
        "wrist_pitch",
        "wrist_yaw",
    )


def test_zero_pose_hangs_down(pera5):
    # Table 5.2 with a_3 = +0.28, a_5 = +0.20: shoulder at 0, elbow -0.32, wrist -0.60, tip -0.80.
    origins = np.asarray(pera5.link_frames(jnp.zeros(5)))[:, :3, 3]
    np.testing.assert_allclose(origins[:, 2], [0, -0.32, -0.32, -0.60, -0.60], atol=ROUNDOFF)
    np.testing.assert_allclose(
        end_effector_position(pera5, jnp.zeros(5)), [0, 0, -0.80], atol=ROUNDOFF
    )


def test_marker_points_at_the_canvas_on_the_circle(pera5):
    # (5.40): the wrist cancels the elbow pitch and shoulder yaw so the hand (tool x axis)
    # stays along +x, its tip at x = sqrt(L2^2 - r^2) + L3 = 0.4425 on the circle's four
    # quadrant points.  In between (5.40) is not exactly a Cartesian circle: x rises to
    # 0.4433 and the radius dips to 0.1385.
    x_plane = math.sqrt(L2**2 - 0.14**2) + L3
    pos = jax.jit(jax.vmap(lambda t: end_effector_position(pera5, CIRCLE_5.position(t))))
    rot = jax.jit(jax.vmap(lambda t: end_effector_rotation(pera5, CIRCLE_5.position(t))))
    quadrants = jnp.array([0.0, 3.75, 7.5, 11.25])
    np.testing.assert_allclose(
        pos(quadrants),
        [[x_plane, 0, -0.46], [x_plane, 0.14, -0.32], [x_plane, 0, -0.18], [x_plane, -0.14, -0.32]],
        atol=ALGEBRAIC,
    )
    t = jnp.linspace(0.0, 15.0, 601)
    np.testing.assert_allclose(
        np.asarray(rot(t))[:, :, 0], np.tile([1.0, 0, 0], (601, 1)), atol=ALGEBRAIC
    )
    p = np.asarray(pos(t))
    assert x_plane - ALGEBRAIC <= p[:, 0].min() and p[:, 0].max() < x_plane + 1e-3
    radius = np.hypot(p[:, 1], p[:, 2] + L1)
    assert 0.138 < radius.min() and radius.max() <= 0.14 + 1e-12


def test_joint_limits_table_3_1_contain_the_circle(pera5):
    lo, hi = np.degrees(np.asarray(pera5.joint_limits)).T
    np.testing.assert_allclose(lo, [-90, -90, 0, -57, -45])  # q3 = P_E + 90 deg
    np.testing.assert_allclose(hi, [90, 90, 145, 57, 45])
    q = np.degrees(np.asarray(jax.vmap(CIRCLE_5.position)(jnp.linspace(0.0, 15.0, 601))))
    assert np.all(q.min(axis=0) >= lo) and np.all(q.max(axis=0) <= hi)
    # 5.3.8: "Due to limitations in the RoM of the wrist yaw, it is not feasible to take
    # the desired radius as r = 0.2 [m] again": asin(0.2 / 0.28) = 45.6 deg > 45 deg = Y_W,
    # while P_W (57 deg) would still allow it.
    assert 45 < math.degrees(math.asin(0.2 / L2)) < 57
    assert math.degrees(math.asin(0.14 / L2)) == pytest.approx(30.0)


def test_torque_limits_guarantee_the_wrist_differential_limit(pera5):
    u_max = np.asarray(pera5.torque_limits)
    np.testing.assert_allclose(u_max[:3], [18.77, 3.32, 7.72])  # (3.14)
    # (5.39): |u4 + u5| <= 1.95 and |u4 - u5| <= 1.95.  Per joint 1.95 / 2 is the largest
    # symmetric box inside that diamond: the box's corners lie on it.
    np.testing.assert_allclose(u_max[3:], [0.975, 0.975])
    corners = np.array([[s4 * u_max[3], s5 * u_max[4]] for s4 in (-1, 1) for s5 in (-1, 1)])
    assert np.max(np.abs(corners[:, 0] + corners[:, 1])) <= 1.95 + 1e-12
    assert np.max(np.abs(corners[:, 0] - corners[:, 1])) <= 1.95 + 1e-12


def test_inertia_of_the_hand_matches_appendix_g(pera5):
    # Appendix G m55 = I5 = 7.3e-4: the hand cuboid 0.20 x 0.06 about the wrist yaw axis.
    M = np.asarray(pera5.mass_matrix(jnp.zeros(5)))
    I5 = M3 / 12 * (0.20**2 + 0.06**2)
    assert round(I5, 5) == 7.3e-4
    # joint 5 alone turns the hand about z5 through the wrist, CoM at L3/3 off the axis
    assert M[4, 4] == pytest.approx(I5 + M3 * (L3 / 3) ** 2, rel=ALGEBRAIC)


def test_potential_matches_appendix_g(pera5):
    N = jax.jit(jax.vmap(lambda q: gravity_torque(pera5, q)))
    rng = np.random.default_rng(5)
    qs = rng.uniform(-math.pi, math.pi, size=(64, 5))
    got = np.asarray(N(jnp.asarray(qs)))
    want = np.array([appendix_g_gravity(q) for q in qs])
    np.testing.assert_allclose(got, want, rtol=0, atol=ACCUMULATED_ROUNDOFF)


def test_appendix_g_substituted_coefficients():
    # Appendix G after substitution: 6.2 sin(q1) ..., 1.3 ..., 0.13 ...
    assert round((M1 / 3 + M2 + M3) * G * L1, 1) == 6.2
    assert round((M2 / 3 + M3) * G * L2, 1) == 1.3
    assert round(M3 * G * L3 / 3, 2) == 0.13


def test_appendix_g_transcription_is_a_gradient():
    q = np.random.default_rng(1).uniform(-1, 1, 5)
    h = 1e-6
    H = np.stack(
        [
            (appendix_g_gravity(q + h * e) - appendix_g_gravity(q - h * e)) / (2 * h)
            for e in np.eye(5)
        ],
        axis=1,
    )
    np.testing.assert_allclose(H, H.T, rtol=0, atol=FD_HESSIAN_TOL)
