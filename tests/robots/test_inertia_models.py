"""The two inertia formulations of DHRobot: ``thesis`` (000 eq 2.29-2.30) and ``rigid-body``.

``thesis`` keeps only each body's principal moment about its frame's z axis,
Izz = m (x^2 + y^2) / 12 of its cuboid; ``rigid-body`` uses the full tensor.  For a point mass
(zero cuboid) both must give the same M(q); for a body with extent they differ exactly by
the moments about the other two axes.

The test arm (yaw-pitch, modified DH): joint 1 turns about the vertical z, joint 2 about a
horizontal axis (alpha = pi/2), body 2 has mass m at distance l along x of frame 2.  The
world z axis in frame-2 coordinates is (sin q2, cos q2, 0), so, with body 2's cuboid giving
principal moments (Ixx, Iyy, Izz) about its CoM along frame-2 axes,

    thesis:      M = diag(m l^2 cos^2 q2,                               m l^2 + Izz)
    rigid-body:  M = diag(m l^2 cos^2 q2 + Ixx sin^2 q2 + Iyy cos^2 q2,  m l^2 + Izz)
"""

import jax
import jax.numpy as jnp
import numpy as np

from _dynamics_helpers import configurations, fast_jit, max_abs
from armctl.robots import robot_from_dict

#: M against the closed forms above, relative to max |M|.
TOL_CLOSED_FORM = 1e-13
#: thesis vs rigid-body for point masses, relative to max |M|.
TOL_SAME = 1e-13

MASS, LENGTH = 1.5, 0.4
BOX = [0.4, 0.05, 0.08]  # x (along the link), y, z, m


def yaw_pitch_arm(cuboid, inertia_model):
    return robot_from_dict(
        {
            "name": "yaw-pitch",
            "inertia_model": inertia_model,
            "joint": [
                {"dh": [0, 0, 0, 0], "mass": 0.0},
                {
                    "dh": ["pi/2", 0, 0, 0],
                    "limits": [-1.2, 1.2],
                    "mass": MASS,
                    "com": [LENGTH, 0, 0],
                    "cuboid": cuboid,
                },
            ],
        }
    )


def closed_form(q, cuboid, inertia_model):
    x, y, z = cuboid
    Ixx, Iyy, Izz = (MASS / 12 * v for v in (y * y + z * z, x * x + z * z, x * x + y * y))
    s2, c2 = jnp.sin(q[1]), jnp.cos(q[1])
    m11 = MASS * LENGTH**2 * c2**2
    if inertia_model == "rigid-body":
        m11 = m11 + Ixx * s2**2 + Iyy * c2**2
    return jnp.array([[m11, 0 * c2], [0 * c2, MASS * LENGTH**2 + Izz + 0 * c2]])


def mass_matrices(robot, Q):
    return np.asarray(fast_jit(jax.vmap(robot.mass_matrix))(Q))


def test_point_mass_formulations_agree_and_match_closed_form():
    zero = [0.0, 0.0, 0.0]
    thesis, rigid = yaw_pitch_arm(zero, "thesis"), yaw_pitch_arm(zero, "rigid-body")
    Q = configurations(thesis, n=200, seed=20)
    M_thesis, M_rigid = mass_matrices(thesis, Q), mass_matrices(rigid, Q)
    M_ref = np.asarray(jax.vmap(lambda q: closed_form(q, zero, "thesis"))(Q))
    scale = max_abs(M_ref)
    assert max_abs(M_thesis - M_rigid) / scale < TOL_SAME
    assert max_abs(M_thesis - M_ref) / scale < TOL_CLOSED_FORM


def test_extended_body_formulations_differ_by_the_other_moments():
    thesis, rigid = yaw_pitch_arm(BOX, "thesis"), yaw_pitch_arm(BOX, "rigid-body")
    Q = configurations(thesis, n=200, seed=21)
    M_thesis, M_rigid = mass_matrices(thesis, Q), mass_matrices(rigid, Q)
    for model, M in (("thesis", M_thesis), ("rigid-body", M_rigid)):
        M_ref = np.asarray(jax.vmap(lambda q, model=model: closed_form(q, BOX, model))(Q))
        assert max_abs(M - M_ref) / max_abs(M_ref) < TOL_CLOSED_FORM, model
    # they differ, by Ixx sin^2 q2 + Iyy cos^2 q2 >= min(Ixx, Iyy) in M11 only
    Ixx = MASS / 12 * (BOX[1] ** 2 + BOX[2] ** 2)
    diff = M_rigid - M_thesis
    assert np.min(diff[:, 0, 0]) > 0.99 * Ixx
    assert max_abs(diff[:, 1, :]) < 1e-15 and max_abs(diff[:, :, 1]) < 1e-15


def test_planar_arm_with_extent_is_the_same_in_both():
    """With every joint axis along the bodies' z axes only Izz is excited."""
    joints = [
        {"dh": [0, a, 0, 0], "mass": 2.0, "com": [0.1, 0, 0], "cuboid": [0.2, 0.05, 0.03]}
        for a in (0.0, 0.3)
    ]
    thesis = robot_from_dict({"inertia_model": "thesis", "joint": joints})
    rigid = robot_from_dict({"inertia_model": "rigid-body", "joint": joints})
    Q = configurations(thesis, n=100, seed=22)
    M_thesis, M_rigid = mass_matrices(thesis, Q), mass_matrices(rigid, Q)
    assert max_abs(M_thesis - M_rigid) / max_abs(M_rigid) < TOL_SAME
