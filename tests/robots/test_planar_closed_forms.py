"""planar2 and planar3 against closed forms written out by hand (thesis 001).

planar2: the textbook two-link arm with 001 Table 3.1's numbers,

    M = [[a1 + 2 a2 c2, a3 + a2 c2], [a3 + a2 c2, a3]],
    C = h [[-qd2, -(qd1 + qd2)], [qd1, 0]],  h = a2 sin q2,

with a1 = I1 + I2 + m1 r1^2 + m2 (l1^2 + r2^2), a2 = m2 l1 r2, a3 = I2 + m2 r2^2.

planar3: the closed form of 001 Appendix B (3-DoF arm of section 3.4: links 1-2 of Table 3.1,
link 3 a copy of link 2).  Appendix B is printed as garbled MATLAB; the expressions below are
my own derivation from the kinetic energy of three links with CoMs at r_i along link i and
moments I_i about the CoMs (relative joint angles), simplified by hand; every legible
Appendix B entry (M22, M23, M33, C11, C13, C21..C23, C31..C33) agrees with them after
cos(a)cos(b) + sin(a)sin(b) = cos(a - b).  C is the Christoffel C (the one whose Mdot - 2C
is skew-symmetric, 001 section 2.1.2).

Both arms are horizontal, so the gravity torque is zero.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from _dynamics_helpers import configurations, fast_jit, max_abs, velocities
from armctl.robots import coriolis_matrix, get_robot, gravity_torque
from helpers import ACCUMULATED_ROUNDOFF

#: M and C against the closed forms, relative to max |M| and max |C| over the samples.
TOL_CLOSED_FORM = 1e-12
#: gravity torque of a horizontal arm, N m (it is exactly zero in exact arithmetic).
TOL_ZERO_GRAVITY = 1e-12

# 001 Table 3.1
L1, L2 = 0.32, 0.21
M1, M2 = 9.244, 3.529
R1, R2 = 0.16, 0.046
I1, I2 = 0.2097, 0.0206
# 001 section 3.4: link 3 = link 2
L3, M3, R3, I3 = L2, M2, R2, I2


def planar2_closed_form(q, qd):
    a1 = I1 + I2 + M1 * R1**2 + M2 * (L1**2 + R2**2)
    a2 = M2 * L1 * R2
    a3 = I2 + M2 * R2**2
    c2 = jnp.cos(q[1])
    M = jnp.array([[a1 + 2 * a2 * c2, a3 + a2 * c2], [a3 + a2 * c2, a3 + 0 * c2]])
    h = a2 * jnp.sin(q[1])
    C = h * jnp.array([[-qd[1], -(qd[0] + qd[1])], [qd[0], 0 * qd[0]]])
    return M, C


def planar3_closed_form(q, qd):
    """001 Appendix B, re-derived: c2 = cos q2, c3 = cos q3, c23 = cos(q2 + q3), etc."""
    _, q2, q3 = q[0], q[1], q[2]
    d1, d2, d3 = qd[0], qd[1], qd[2]
    c2, c3, c23 = jnp.cos(q2), jnp.cos(q3), jnp.cos(q2 + q3)
    s2, s3, s23 = jnp.sin(q2), jnp.sin(q3), jnp.sin(q2 + q3)
    b12 = L1 * (M2 * R2 + M3 * L2)  # link 1 - links 2, 3 coupling
    b13 = M3 * R3 * L1  # link 1 - link 3
    b23 = M3 * R3 * L2  # link 2 - link 3
    k3 = I3 + M3 * R3**2
    k2 = I2 + M2 * R2**2 + M3 * L2**2 + k3
    k1 = I1 + M1 * R1**2 + M2 * L1**2 + M3 * L1**2 + k2

    m11 = k1 + 2 * b12 * c2 + 2 * b13 * c23 + 2 * b23 * c3
    m12 = k2 + b12 * c2 + b13 * c23 + 2 * b23 * c3
    m13 = k3 + b13 * c23 + b23 * c3
    m22 = k2 + 2 * b23 * c3
    m23 = k3 + b23 * c3
    m33 = k3 + 0 * c3
    M = jnp.array([[m11, m12, m13], [m12, m22, m23], [m13, m23, m33]])

    C = jnp.array(
        [
            [
                -b12 * s2 * d2 - b13 * s23 * (d2 + d3) - b23 * s3 * d3,
                -b12 * s2 * (d1 + d2) - b13 * s23 * (d1 + d2 + d3) - b23 * s3 * d3,
                -(b13 * s23 + b23 * s3) * (d1 + d2 + d3),
            ],
            [
                b12 * s2 * d1 + b13 * s23 * d1 - b23 * s3 * d3,
                -b23 * s3 * d3,
                -b23 * s3 * (d1 + d2 + d3),
            ],
            [
                b13 * s23 * d1 + b23 * s3 * (d1 + d2),
                b23 * s3 * (d1 + d2),
                0 * d1,
            ],
        ]
    )
    return M, C


CLOSED_FORMS = {"planar2": planar2_closed_form, "planar3": planar3_closed_form}


@pytest.mark.parametrize("name", sorted(CLOSED_FORMS))
def test_planar_mass_and_coriolis_match_closed_form(name):
    robot = get_robot(name)
    Q, QD = configurations(robot, seed=10), velocities(robot, seed=11, scale=2.0)

    def per_state(q, qd):
        M_ref, C_ref = CLOSED_FORMS[name](q, qd)
        return robot.mass_matrix(q), coriolis_matrix(robot, q, qd), M_ref, C_ref

    M, C, M_ref, C_ref = fast_jit(jax.vmap(per_state))(Q, QD)
    err_M = max_abs(M - M_ref) / max_abs(M_ref)
    err_C = max_abs(C - C_ref) / max_abs(C_ref)
    assert err_M < TOL_CLOSED_FORM, f"{name}: M off the closed form by {err_M:.2e} (relative)"
    assert err_C < TOL_CLOSED_FORM, f"{name}: C off the closed form by {err_C:.2e} (relative)"


def test_planar3_closed_form_is_the_christoffel_form():
    """Sanity of the hand-written closed form itself: Mdot - 2C skew, C qd unchanged by q1."""
    Q = configurations(get_robot("planar3"), n=50, seed=12)
    QD = velocities(get_robot("planar3"), n=50, seed=13)

    def skew_defect(q, qd):
        Mdot = jax.jvp(lambda q: planar3_closed_form(q, qd)[0], (q,), (qd,))[1]
        S = Mdot - 2 * planar3_closed_form(q, qd)[1]
        return S + S.T

    assert max_abs(jax.vmap(skew_defect)(Q, QD)) < 1e-14


def test_planar2_numbers():
    """a1, a2, a3 of Table 3.1 (values quoted in docs/models.md)."""
    M0, _ = planar2_closed_form(jnp.zeros(2), jnp.zeros(2))
    np.testing.assert_allclose(
        np.asarray(get_robot("planar2").mass_matrix(jnp.zeros(2))), M0, rtol=ACCUMULATED_ROUNDOFF
    )
    assert abs(float(M0[1, 1]) - 0.0280674) < 5e-8  # a3
    assert abs(float(M0[0, 0]) - (0.835783 + 2 * 0.0519469)) < 5e-7  # a1 + 2 a2


@pytest.mark.parametrize("name", ["planar2", "planar3"])
def test_planar_gravity_torque_is_zero(name):
    robot = get_robot(name)
    N = fast_jit(jax.vmap(lambda q: gravity_torque(robot, q)))(configurations(robot, seed=14))
    assert max_abs(N) < TOL_ZERO_GRAVITY
    # ... while the same arm stood up vertically (gravity in its plane) has a torque
    upright = robot.replace(gravity=jnp.array([0.0, -9.81, 0.0]))
    assert max_abs(gravity_torque(upright, jnp.zeros(robot.n))) > 1.0
