"""wam4 / wam7 against the reference values of ../shared/robots/wam/params.md (Barrett's table)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.robots import get_robot, gravity_torque
from helpers import printed, rounded

#: m, and entries of a rotation: 001 prints q(t0) to 2 decimals; 0.005 rad on each of 7
#: joints moves the wrist centre by up to 6 mm and turns its frame by up to 0.01 rad
Q0_PRINTED_TOL_M = 6e-3
Q0_PRINTED_TOL_ROTATION = 1e-2

MOUNT = np.array([0.0, 0.0, 0.346])  # params.md's values put DH frame 0 0.346 m above the mount

#: (q, flange position above the mount or None, g(q), diag M(q) or None), params.md
REFERENCE = {
    "wam7": [
        ([0, 0, 0, 0, 0, 0, 0], [0, 0, 1.2569], [0, -0.147, 0, 1.212, 0, 0, 0], None),
        (
            [0, -1.9, 0, 3.14, 0, 0, 0],
            [-0.2083, 0, 0.3706],
            [0, 17.724, 0.057, -4.389, -0.059, -0.132, 0],
            None,
        ),
        (
            [0.3, -0.8, 0.5, 1.2, -0.4, 0.6, 0.2],
            None,
            [0, 15.0537, -1.9123, -1.1429, -0.0538, -0.0954, 0],
            [0.67763, 1.66435, 0.14126, 0.12416, 0.00101, 0.00077, 0.00008],
        ),
    ],
    "wam4": [
        ([0, 0, 0, 0], [0, 0, 1.256], [0, -0.143, 0, 0.356], None),
        ([0, -1.96, 0, 3.15], [-0.2085, 0, 0.3545], [0, 10.42, 0, -1.231], None),
        (
            [0.3, -0.8, 0.5, 1.2],
            None,
            [0, 8.4509, -0.6292, -0.32],
            [0.42376, 0.749, 0.04926, 0.04119],
        ),
    ],
}


@pytest.mark.parametrize("key", ["wam7", "wam4"])
def test_reference_values(key):
    robot = get_robot(key)
    f = jax.jit(lambda q: (robot.tool_frame(q), gravity_torque(robot, q), robot.mass_matrix(q)))
    for q, flange, g, diag in REFERENCE[key]:
        T, g_ours, M = (np.asarray(x) for x in f(jnp.asarray(q, dtype=float)))
        if flange is not None:
            assert np.allclose(T[:3, 3] + MOUNT, flange, atol=printed(4))
        digits = [
            0.5 * 10.0 ** -len(f"{v:.10g}".split(".")[-1]) if "." in f"{v:g}" else 0.5 for v in g
        ]
        assert np.all(np.abs(g_ours - g) <= np.maximum(digits, 1e-3)), (q, g_ours)
        if diag is not None:
            assert np.allclose(np.diag(M), diag, atol=rounded(5))


def test_description_choices():
    wam7, wam4 = get_robot("wam7"), get_robot("wam4")
    assert wam7.convention == wam4.convention == "standard"
    assert np.allclose(np.asarray(wam7.joint_limits)[:, 1], [2.6, 2.0, 2.8, 3.1, 1.24, 1.6, 3.0])
    assert np.allclose(
        np.asarray(wam7.joint_limits)[:, 0], [-2.6, -2.0, -2.8, -0.9, -4.76, -1.6, -3]
    )
    # torque limit = libbarrett PID limit + max gravity load, rounded up (docs/wam.md)
    assert np.asarray(wam7.torque_limits).tolist() == [25, 49, 22, 21, 5.2, 5.2, 5]
    assert np.asarray(wam4.torque_limits).tolist() == [25, 34, 18, 17]
    assert np.allclose(np.asarray(wam4.tool)[:3, 3], [0, 0, 0.36])
    neg = get_robot("wam7-negprod")
    I, I_neg = np.asarray(wam7.inertia), np.asarray(neg.inertia)
    off = ~np.eye(3, dtype=bool)
    assert np.allclose(I_neg[:, off], -I[:, off]) and np.allclose(
        np.diagonal(I_neg, axis1=1, axis2=2), np.diagonal(I, axis1=1, axis2=2)
    )


def test_thesis_001_initial_pose_is_the_wrist_centre_with_identity_rotation():
    """001 §4.3: q(t0) gives x(t0) = (-0.30, 0.30, -0.30), R = I: frame 7's rotation at the wrist
    centre (origin of frames 5-6, 0.0609 m behind the flange), in DH frame 0."""
    robot = get_robot("wam7")
    q0 = jnp.array([-3.11, 2.28, -1.44, 2.18, -0.91, 1.27, 2.10])
    frames = np.asarray(jax.jit(lambda q: robot.link_frames(q))(q0))
    assert np.allclose(frames[5, :3, 3], [-0.30, 0.30, -0.30], atol=Q0_PRINTED_TOL_M)
    assert np.allclose(frames[6, :3, :3], np.eye(3), atol=Q0_PRINTED_TOL_ROTATION)
