"""Orientation and 3-D path metrics (armctl.analysis._orientation) on crafted rotations and paths:
known roll-pitch-yaw, known tilts, known potentials, known lengths and deviations."""

import jax.numpy as jnp
import numpy as np
import pytest

from armctl.analysis import (
    axis_tilt_deg,
    max_line_deviation,
    max_orientation_potential,
    max_tilt_deg,
    orientation_potential,
    path_length,
    relative_rpy_deg,
    rpy_at_max_potential_deg,
)
from armctl.control._orientation import matrix_rpy, pose_matrix, rpy_matrix

#: float64 round-off on 3x3 products and trigonometry
TOL = 1e-12
#: angles that come back through arctan2 (degrees)
TOL_DEG = 1e-10


def Rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def Ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def Rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rodrigues(axis, angle):
    r = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def test_rpy_is_urdf_fixed_axes_xyz_and_round_trips():
    rng = np.random.default_rng(7)
    for _ in range(20):
        r, p, y = rng.uniform(-np.pi, np.pi), rng.uniform(-1.5, 1.5), rng.uniform(-np.pi, np.pi)
        R = np.asarray(rpy_matrix(jnp.array([r, p, y])))
        np.testing.assert_allclose(R, Rz(y) @ Ry(p) @ Rx(r), atol=TOL)
        np.testing.assert_allclose(np.asarray(matrix_rpy(R)), [r, p, y], atol=TOL)
    T = np.asarray(pose_matrix([1.0, 2.0, 3.0], [0.0, 0.0, np.pi / 2]))
    np.testing.assert_allclose(T[:3, 3], [1, 2, 3], atol=TOL)
    np.testing.assert_allclose(T[:3, :3], Rz(np.pi / 2), atol=TOL)


def test_relative_rpy_of_known_rotations():
    """R = Rbar Rz(y) Ry(p) Rx(r): the relative rotation Rbar^T R has exactly (r, p, y)."""
    Rbar = rodrigues([1.0, -2.0, 0.5], 0.9)
    known = np.array([[12.0, 17.5, 2.5], [4.0, -1.5, 7.0], [-40.0, 20.0, 170.0]])
    R = np.stack(
        [Rbar @ Rz(np.radians(y)) @ Ry(np.radians(p)) @ Rx(np.radians(r)) for r, p, y in known]
    )
    np.testing.assert_allclose(np.asarray(relative_rpy_deg(R, Rbar)), known, atol=TOL_DEG)
    # with Rbar = I the relative rotation is R itself
    np.testing.assert_allclose(
        np.asarray(relative_rpy_deg(Rx(np.radians(30.0)), np.eye(3))), [30.0, 0, 0], atol=TOL_DEG
    )


def test_potential_is_gamma_one_minus_cos_and_takes_a_diagonal_gain():
    rng = np.random.default_rng(3)
    Rbar = rodrigues(rng.normal(size=3), 1.1)
    for _ in range(10):
        axis, phi = rng.normal(size=3), rng.uniform(0, np.pi)
        R = Rbar @ rodrigues(axis, phi)
        assert abs(float(orientation_potential(R, Rbar, 2.5)) - 2.5 * (1 - np.cos(phi))) < TOL
    # K_o = diag(k): U = 1/2 sum_i k_i (1 - E_ii), E = Rbar^T R
    R = Rbar @ Rx(0.4) @ Ry(-0.3)
    E = Rbar.T @ R
    k = np.array([1.0, 2.0, 3.0])
    expect = 0.5 * np.sum(k * (1 - np.diag(E)))
    assert abs(float(orientation_potential(R, Rbar, k)) - expect) < TOL
    assert abs(float(orientation_potential(R, Rbar, np.diag(k))) - expect) < TOL


def test_max_potential_and_its_rpy_along_a_crafted_run():
    """A roll that rises to 20 deg at sample 30 and falls back: max U_o = 1 - cos 20 deg there,
    and the rpy at the maximum is (20, 0, 0)."""
    t = np.linspace(0, 1, 61)
    roll = np.radians(20.0) * np.sin(np.pi * t)  # peak at t = 0.5, sample 30
    R = np.stack([Rx(a) for a in roll])
    Rbar = np.eye(3)
    assert abs(float(max_orientation_potential(R, Rbar)) - (1 - np.cos(np.radians(20.0)))) < TOL
    np.testing.assert_allclose(
        np.asarray(rpy_at_max_potential_deg(R, Rbar)), [20, 0, 0], atol=TOL_DEG
    )
    # batched: a second run with a yaw of 5 deg peak
    R2 = np.stack([Rz(a / 4) for a in roll])
    both = np.asarray(rpy_at_max_potential_deg(np.stack([R, R2]), Rbar))
    np.testing.assert_allclose(both, [[20, 0, 0], [0, 0, 5]], atol=TOL_DEG)


def test_tilt_of_known_rotations():
    up = np.array([0.0, 0.0, 1.0])
    for deg in (0.0, 2.5, 25.0, 90.0, 135.0):
        assert abs(float(axis_tilt_deg(Rx(np.radians(deg)), up)) - deg) < TOL_DEG
        # a turn about the axis itself does not tilt it
        assert abs(float(axis_tilt_deg(Rx(np.radians(deg)) @ Rz(1.0), up)) - deg) < TOL_DEG
    # another body axis, and a target that is not unit length
    assert abs(float(axis_tilt_deg(Rz(np.radians(30.0)), [2.0, 0, 0], axis=0)) - 30.0) < TOL_DEG
    R = np.stack([Ry(np.radians(d)) for d in (1.0, 7.0, 3.0)])
    assert abs(float(max_tilt_deg(R, up)) - 7.0) < TOL_DEG


def test_path_length_and_deviation_from_the_line():
    pts = np.array([[0.0, 0, 0], [3, 4, 0], [3, 4, 12]])
    assert abs(float(path_length(pts)) - 17.0) < TOL
    # a half circle of radius r from A to B strays r from the segment AB
    r = 0.3
    s = np.linspace(0, np.pi, 2001)
    arc = np.stack([r * np.cos(s), np.zeros_like(s), r * np.sin(s)], axis=-1)
    assert abs(float(max_line_deviation(arc, arc[-1])) - r) < 1e-9
    assert abs(float(path_length(arc)) - np.pi * r) < 1e-6
    # a path that overshoots the target: distance to the segment, not to the infinite line
    pts = np.array([[0.0, 0, 0], [1.0, 0, 0], [1.5, 0, 0]])
    assert abs(float(max_line_deviation(pts, [1.0, 0, 0])) - 0.5) < TOL


@pytest.mark.parametrize("pitch", [np.pi / 2, -np.pi / 2])
def test_rpy_at_gimbal_lock_keeps_the_rotation(pitch):
    """At pitch = +-pi/2 only roll -+ yaw is defined; the returned angles still give R back."""
    R = Rz(0.3) @ Ry(pitch) @ Rx(0.5)
    rpy = np.asarray(matrix_rpy(R))
    assert rpy[2] == 0.0
    np.testing.assert_allclose(np.asarray(rpy_matrix(rpy)), R, atol=TOL)
