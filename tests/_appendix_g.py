"""Thesis 000 Appendix G (the printed 5-DoF PERA model) transcribed for the tests, and the
frame-origin recipe of (2.28)-(2.30) that reproduces its M(q).

These are independent of ``armctl.robots.PrintedPera5`` (written term by term as printed,
not factored), so the tests can compare the two.
"""

import jax.numpy as jnp
import numpy as np

M1, M2, M3 = 2.9, 0.8, 0.2  # Table 3.2: upper arm, lower arm, hand (kg)
L1, L2, L3 = 0.32, 0.28, 0.20  # m
G = 9.81
# Cuboid moments (2.29), cross-sections as in pera3.toml / pera5.toml (not printed).
I1 = M1 / 12 * (0.32**2 + 0.09**2)
I2 = M1 / 12 * (0.09**2 + 0.09**2)
I3 = M2 / 12 * (0.28**2 + 0.06**2)
I4 = I5 = M3 / 12 * (0.20**2 + 0.06**2)


def appendix_g_gravity(q: np.ndarray) -> np.ndarray:
    """dV/dq of the 5-DoF PERA as printed symbolically in Appendix G (v1 ... v5).

    Transcribed with the OCR repairs of the notes: v2's hand term and v3's lower-arm
    term print 1/2 where the substituted values (0.13 = m3 g L3 / 3, 1.3 =
    (m2 / 3 + m3) g L2) need 1/3; the garbled tails of v3, v4 and v5 are rebuilt from
    their legible brackets X, Y.  (The result is a gradient: its Jacobian is symmetric.)
    """
    s1, s2, s3, s4, s5 = np.sin(q)
    c1, c2, c3, c4, c5 = np.cos(q)
    A = s3 * s1 - c3 * c1 * c2
    B = -c3 * s1 - s3 * c1 * c2
    X = -c3 * c1 + s3 * c2 * s1
    Y = s3 * c1 + c3 * c2 * s1
    v1 = (
        G * M2 * (L1 * s1 - L2 / 3 * B)
        - G * M3 * (L3 / 3 * (c5 * (s4 * A + c4 * B) + c1 * s2 * s5) - L1 * s1 + L2 * B)
        + L1 * G * M1 / 3 * s1
    )
    v2 = (
        -G
        * M3
        * (
            L3 / 3 * (c5 * (s3 * c4 * s1 * s2 + c3 * s1 * s2 * s4) + c2 * s1 * s5)
            + L2 * s3 * s1 * s2
        )
        - L2 * G * M2 / 3 * s3 * s1 * s2
    )
    v3 = G * M3 * (L2 * Y - L3 / 3 * c5 * (s4 * X - c4 * Y)) + L2 * G * M2 / 3 * Y
    v4 = -L3 * G * M3 / 3 * c5 * (s4 * X - c4 * Y)
    v5 = -L3 * G * M3 / 3 * (s5 * (c4 * X + s4 * Y) + c5 * s1 * s2)
    return np.array([v1, v2, v3, v4, v5])


def appendix_g_mass_matrix(q):
    """M(q) of Appendix G (symbolic m_ij, i <= j; m34 = m35 = m43 = m53 = 0)."""
    s1, s2, s3 = jnp.sin(q[0]), jnp.sin(q[1]), jnp.sin(q[2])
    c1, c2, c3 = jnp.cos(q[0]), jnp.cos(q[1]), jnp.cos(q[2])
    m11 = (
        I1 + I2 + I3 + I4 + I5
        + L1**2 * M1 + L1**2 * M2 + 2 * L1**2 * M3 + 2 * L2**2 * M3
        - L1**2 * M1 * c1**2 - L1**2 * M2 * c1**2 - 2 * L1**2 * M3 * c1**2
        - 2 * L2**2 * M3 * c2**2 + 4 * L1 * L2 * M3 * c3
        + 2 * L2**2 * M3 * c1**2 * c2**2 - 2 * L2**2 * M3 * c1**2 * c3**2
        + 2 * L2**2 * M3 * c2**2 * c3**2 - 2 * L2**2 * M3 * c1**2 * c2**2 * c3**2
        - 4 * L1 * L2 * M3 * c1**2 * c3
        + 4 * L2**2 * M3 * c1 * c2 * c3 * s1 * s3 + 4 * L1 * L2 * M3 * c1 * c2 * s1 * s3
    )  # fmt: skip
    m12 = (
        -2 * L2 * M3 * s2 * (L1 * c1 * s3 - L2 * c2 * s1 + L2 * c1 * c3 * s3 + L2 * c2 * c3**2 * s1)
    )
    m13 = (
        (I3 + I4 + I5) * c1 + 2 * L2**2 * M3 * c1 - 2 * L2**2 * M3 * c1 * c3**2
        + 2 * L1 * L2 * M3 * c2 * s1 * s3 + 2 * L2**2 * M3 * c2 * c3 * s1 * s3
    )  # fmt: skip
    k = 2 * M3 * L2**2 + 2 * L1 * M3 * c3 * L2 + I4 + I5
    m22 = (
        I2 + I3 + I4 + I5 + L1**2 * M1 + L1**2 * M2 + 2 * L1**2 * M3
        + 2 * L2**2 * M3 * c2**2 + 2 * L2**2 * M3 * c3**2 + 4 * L1 * L2 * M3 * c3
        - 2 * L2**2 * M3 * c2**2 * c3**2
    )  # fmt: skip
    m23 = -2 * L2 * M3 * s2 * s3 * (L1 + L2 * c3)
    m33 = I3 + I4 + I5 + 2 * L2**2 * M3 * s3**2
    m44 = 2 * M3 * L2**2 + I4 + I5
    z = jnp.zeros_like(s1)
    i5 = I5 + z
    return jnp.array(
        [
            [m11, m12, m13, s1 * s2 * k, I5 * s1 * s2],
            [m12, m22, m23, c2 * k, I5 * c2],
            [m13, m23, m33, z, z],
            [s1 * s2 * k, c2 * k, z, m44 + z, i5],
            [I5 * s1 * s2, I5 * c2, z, i5, i5],
        ]
    )


def frame_origin_recipe(robot, q, masses, moments):
    """(2.30) with the literal (2.28) columns [z_{j-1} x (o_i - o_{j-1}); z_{j-1}], j <= i,
    point masses at the frame origins o_i and isotropic inertia I_i * eye(3)."""
    T = robot.link_frames(q)
    n = q.shape[0]
    z = [jnp.array([0.0, 0.0, 1.0])] + [T[i, :3, 2] for i in range(n)]
    o = [jnp.zeros(3)] + [T[i, :3, 3] for i in range(n)]
    M = jnp.zeros((n, n))
    for i in range(1, n + 1):
        cols = range(1, n + 1)
        Jv = jnp.stack([jnp.cross(z[j - 1], o[i] - o[j - 1]) * float(j <= i) for j in cols], 1)
        Jw = jnp.stack([z[j - 1] * float(j <= i) for j in cols], 1)
        M = M + masses[i - 1] * Jv.T @ Jv + moments[i - 1] * Jw.T @ Jw
    return M
