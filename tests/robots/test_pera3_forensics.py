"""Where the printed PERA-3 model of thesis 000 comes from (the evidence behind docs/models.md).

Run as a script to print the tables of docs/models.md::

    PYTHONPATH=tests .venv/bin/python tests/robots/test_pera3_forensics.py

Findings tested here:

(a) Table 3.3's tool row a = -0.48 points the lower arm up at q = 0; armctl's pera3 uses
    +0.48 (as Appendix C's ``A34 = [1 0 0 12/25; ...]`` does), and its V(q) is (3.3) exactly.
(b) (3.5) has cos(q3) for sin(q3) in its first bracket term: its gradient is not (3.6).
(c) The printed M (3.1)/(3.2) depends on q1 only; the M of any serial arm does not depend on
    q1 at all (turning the whole arm about the fixed first axis changes no kinetic energy).
    The printed matrix is reproduced, to the last digit of Appendix E's exact Psi, by (2.30)
    evaluated *literally*: Jacobian columns z_{j-1} x (o_i - o_{j-1}) and z_{j-1} of (2.28)
    (standard-DH indexing) on the modified-DH frames of Table 3.3, point masses at the frame
    origins (masses [0, m1, m2] on frames 1..3, so both sit at the elbow) and the scalar
    (2.29) moment taken as an isotropic tensor I_i * eye(3).  That procedure gives
    (m1 + m2) L1^2 in M22, not the m2 L1^2 printed in (3.1).
(d) The moments implied by Appendix E: I1 = m1 (0.32^2 + 0.09^2) / 12, I2 = m1 (0.09^2 +
    0.09^2) / 12, I3 = m2 (0.48^2 + 0.06^2) / 12, exactly.
"""

import jax
import jax.numpy as jnp
import numpy as np

from _dynamics_helpers import configurations, fast_jit, max_abs
from armctl import hamiltonian as ham
from armctl.robots import chain_frames, dh_transform, get_robot, gravity_torque

# Table 3.2 / section 3.2, and g of (2.31)
L1, L2, M1, M2, G = 0.32, 0.48, 2.9, 1.0, 9.81
#: the cuboid cross-sections implied by Appendix E (section (d))
I1 = M1 / 12 * (0.32**2 + 0.09**2)
I2 = M1 / 12 * (0.09**2 + 0.09**2)
I3 = M2 / 12 * (0.48**2 + 0.06**2)

#: exact arithmetic identities, relative
TOL_EXACT = 1e-13


def potential_33(q, m1=M1, m2=M2, g=G, l1=L1, l2=L2, bracket_sign=1.0):
    """(3.3) with the exact coefficients (m1/3 + m2) g L1 and m2 g L2 / 3."""
    q1, q2, q3 = q
    bracket = jnp.cos(q2) * jnp.sin(q1) * jnp.sin(q3) - jnp.cos(q1) * jnp.cos(q3)
    return -(m1 / 3 + m2) * g * l1 * jnp.cos(q1) + bracket_sign * m2 * g * l2 / 3 * bracket


def potential_35_as_printed(q):
    q1, q2, q3 = q
    return -6.17 * jnp.cos(q1) + 1.57 * (
        jnp.cos(q2) * jnp.sin(q1) * jnp.cos(q3) - jnp.cos(q1) * jnp.cos(q3)
    )


def potential_35_corrected(q):
    q1, q2, q3 = q
    return -6.17 * jnp.cos(q1) + 1.57 * (
        jnp.cos(q2) * jnp.sin(q1) * jnp.sin(q3) - jnp.cos(q1) * jnp.cos(q3)
    )


def gradient_36(q):
    q1, q2, q3 = q
    s1, c1, s2, c2, s3, c3 = (f(x) for x in (q1, q2, q3) for f in (jnp.sin, jnp.cos))
    return jnp.array(
        [
            6.17 * s1 + 1.57 * (c2 * c1 * s3 + s1 * c3),
            -1.57 * (s2 * s1 * s3),
            1.57 * (c2 * s1 * c3 + c1 * s3),
        ]
    )


def mass_matrix_31(q, m22_mass=M2):
    """(3.1) as printed (``m22_mass = m2``), with the moments of (d)."""
    s, c = jnp.sin(q[0]), jnp.cos(q[0])
    z = 0 * s
    return jnp.array(
        [
            [I1 + I2 + I3 + (M1 + M2) * L1**2 * s**2, z, I3 * c],
            [z, I2 + I3 + m22_mass * L1**2 + z, z],
            [I3 * c, z, I3 + z],
        ]
    )


def literal_thesis_mass_matrix(q, dh, masses, moments, axes="z_{j-1}"):
    """(2.28)-(2.30) evaluated as printed, on modified-DH frames.

    Link i (1-based) is a point mass at the origin o_i of frame i with the scalar moment
    ``moments[i]`` as an isotropic tensor.  Column j <= i of its Jacobian is
    ``[z x (o_i - o); z]`` with z, o the axis and origin of frame j-1 (``axes="z_{j-1}"``, the
    literal (2.28), frame 0 = base) or of frame j (``axes="z_j"``, the true joint axis of a
    modified-DH chain).
    """
    n = len(masses)
    T = chain_frames(dh, q, "modified", jnp.eye(4))
    z_axes = jnp.concatenate([jnp.array([[0.0, 0.0, 1.0]]), T[:, :3, 2]])  # z_0 .. z_n
    origins = jnp.concatenate([jnp.zeros((1, 3)), T[:, :3, 3]])  # o_0 .. o_n
    shift = 0 if axes == "z_{j-1}" else 1
    M = jnp.zeros((n, n))
    for i in range(n):
        point = origins[i + 1]
        Jv, Jw = [], []
        for j in range(n):
            z, o = z_axes[j + shift], origins[j + shift]
            on = 1.0 if j <= i else 0.0
            Jv.append(on * jnp.cross(z, point - o))
            Jw.append(on * z)
        Jv, Jw = jnp.stack(Jv, axis=1), jnp.stack(Jw, axis=1)
        R = T[i, :3, :3]
        inertia = R @ (moments[i] * jnp.eye(3)) @ R.T  # = moments[i] * eye(3)
        M = M + masses[i] * Jv.T @ Jv + Jw.T @ inertia @ Jw
    return M


def pera3_dh():
    return get_robot("pera3").dh


def test_recovered_moments_are_appendix_e():
    """(d): the five exact coefficients of pera3-thesis from I1, I2, I3 and (m1 + m2) L1^2."""
    t = get_robot("pera3-thesis")
    expected = {
        "m11": I1 + I2 + I3,
        "m11s": (M1 + M2) * L1**2,
        "m13": I3,
        "m22": I2 + I3 + (M1 + M2) * L1**2,
        "m33": I3,
    }
    for key, value in expected.items():
        assert abs(float(getattr(t, key)) - value) <= TOL_EXACT * value, key
    # with the printed M22 = I2 + I3 + m2 L1^2, I2 would have to be 0.30 and I1 negative
    assert float(t.m22) - I3 - M2 * L1**2 > float(t.m11)


def test_literal_procedure_reproduces_appendix_e_not_31():
    t = get_robot("pera3-thesis")
    Q = configurations(t, n=200, seed=60)
    dh = pera3_dh()

    def both(q):
        literal = literal_thesis_mass_matrix(q, dh, (0.0, M1, M2), (I1, I2, I3))
        return literal, t.mass_matrix(q), mass_matrix_31(q)

    literal, thesis, printed_31 = fast_jit(jax.vmap(both))(Q)
    assert max_abs(literal - thesis) / max_abs(thesis) < TOL_EXACT
    # (3.1) as printed differs in M22 only, by m1 L1^2 = 0.297 kg m^2
    diff = np.array(thesis - printed_31)
    assert abs(diff[:, 1, 1] - M1 * L1**2).max() < 1e-14
    diff[:, 1, 1] = 0
    assert max_abs(diff) < 1e-15


def test_literal_procedure_with_the_true_axes_is_not_the_printed_model():
    """With the modified-DH joint axes z_j (what the frames mean) M loses the sin^2 q1 term."""
    t = get_robot("pera3-thesis")
    Q = configurations(t, n=50, seed=61)
    dh = pera3_dh()
    true_axes = jax.vmap(
        lambda q: literal_thesis_mass_matrix(q, dh, (0.0, M1, M2), (I1, I2, I3), axes="z_j")
    )(Q)
    Q_shift = Q.at[:, 0].add(0.7)
    true_shifted = jax.vmap(
        lambda q: literal_thesis_mass_matrix(q, dh, (0.0, M1, M2), (I1, I2, I3), axes="z_j")
    )(Q_shift)
    assert max_abs(true_axes - true_shifted) < 1e-14  # no q1 dependence
    assert max_abs(true_axes - jax.vmap(t.mass_matrix)(Q)) > 0.1


def test_derived_mass_matrix_does_not_depend_on_q1_but_printed_does():
    robot, printed = get_robot("pera3"), get_robot("pera3-thesis")
    Q = configurations(robot, n=200, seed=62)
    Q_shift = Q.at[:, 0].set(-Q[:, 0] + 0.3)
    Q_other = Q.at[:, 1:].set(jnp.flip(Q[:, 1:], axis=0))  # same q1, other q2, q3

    def masses(q, q_shift, q_other):
        return (
            robot.mass_matrix(q),
            robot.mass_matrix(q_shift),
            robot.mass_matrix(q_other),
            printed.mass_matrix(q),
            printed.mass_matrix(q_shift),
            printed.mass_matrix(q_other),
        )

    M, M_shift, M_other, P, P_shift, P_other = fast_jit(jax.vmap(masses))(Q, Q_shift, Q_other)
    assert max_abs(M - M_shift) < 1e-15 * max_abs(M) * 10
    assert max_abs(M - M_other) > 0.01  # the derived M depends on q2, q3 ...
    assert max_abs(P - P_other) == 0.0  # ... the printed one does not
    assert max_abs(P - P_shift) > 0.1  # it depends on q1 instead


def test_derived_potential_is_33_and_printed_tool_row_is_not():
    """(a): +0.48 reproduces (3.3) exactly; Table 3.3's -0.48 points the lower arm up."""
    robot = get_robot("pera3")
    Q = configurations(robot, n=1000, seed=63)
    V = jax.vmap(robot.potential_energy)(Q)
    V33 = jax.vmap(potential_33)(Q)
    assert max_abs(V - V33) < TOL_EXACT * max_abs(V33)
    assert abs(float(robot.tool_frame(jnp.zeros(3))[2, 3]) + 0.80) < 1e-15  # hanging down

    as_printed = robot.replace(
        tool=dh_transform(*(jnp.asarray(x) for x in (0.0, -0.48, 0.0, 0.0)), "modified"),
        com=robot.com.at[2, 0].set(-0.48 / 3),  # CoM at a third of the link, toward the tool
    )
    assert abs(float(as_printed.tool_frame(jnp.zeros(3))[2, 3]) - 0.16) < 1e-15  # points up
    V_printed_row = jax.vmap(as_printed.potential_energy)(Q)
    assert max_abs(V_printed_row - V33) > 1.0
    V_flipped = jax.vmap(lambda q: potential_33(q, bracket_sign=-1.0))(Q)
    assert max_abs(V_printed_row - V_flipped) < TOL_EXACT * max_abs(V33)


def test_35_is_a_typo_and_36_is_the_gradient_of_33():
    robot = get_robot("pera3")
    Q = configurations(robot, n=1000, seed=64)
    grad_corrected = jax.vmap(jax.grad(potential_35_corrected))(Q)
    grad_printed = jax.vmap(jax.grad(potential_35_as_printed))(Q)
    N36 = jax.vmap(gradient_36)(Q)
    assert max_abs(grad_corrected - N36) < 1e-13
    assert max_abs(grad_printed - N36) > 0.5
    # and the derived model's torque is (3.6) up to the rounding of 6.17 and 1.57
    N = fast_jit(jax.vmap(lambda q: gravity_torque(robot, q)))(Q)
    rounding = abs((M1 / 3 + M2) * G * L1 - 6.17) + 2 * abs(M2 * G * L2 / 3 - 1.57)
    assert max_abs(N - N36) <= rounding


# ----------------------------------------------------------------------------------------
# tables for docs/models.md


def _fmt(M):
    return "[" + "; ".join(" ".join(f"{v: .4f}" for v in row) for row in np.asarray(M)) + "]"


def main():
    np.set_printoptions(precision=5, suppress=True)
    robot, printed = get_robot("pera3"), get_robot("pera3-thesis")
    rigid = robot.replace(inertia_model="rigid-body")
    dh = robot.dh
    print("pera3 cuboids (x, y, z) per body:", np.asarray(robot.cuboid).tolist())
    print("I1, I2, I3 =", I1, I2, I3)
    t = printed
    print(
        "pera3-thesis coefficients:",
        {k: float(getattr(t, k)) for k in ("m11", "m11s", "m13", "m22", "m33")},
    )
    s = 2 * np.arcsin(
        0.2 / 0.48
    )  # the circle (5.1): q_d = (0, asin(r/L2) sin wt, pi/2 - asin(r/L2) cos wt)
    qs = {
        "0": [0, 0, 0],
        "(pi/4, 0, 0)": [np.pi / 4, 0, 0],
        "(0, pi/4, pi/4)": [0, np.pi / 4, np.pi / 4],
        "(0.3, 0.5, 0.7)": [0.3, 0.5, 0.7],
        "circle t=0": [0, 0, np.pi / 2 - s / 2],
    }
    for label, q in qs.items():
        q = jnp.asarray(q, dtype=float)
        print(f"\nq = {label} = {np.round(np.asarray(q), 4).tolist()}")
        s1, c1 = np.sin(q[0]), np.cos(q[0])
        M32 = [[0.05 + 0.40 * s1**2, 0, 0.02 * c1], [0, 0.42, 0], [0.02 * c1, 0, 0.02]]
        print("  (3.2) printed      ", _fmt(M32))
        print("  pera3-thesis       ", _fmt(printed.mass_matrix(q)))
        lit = literal_thesis_mass_matrix(q, dh, (0.0, M1, M2), (I1, I2, I3))
        print("  literal (2.28-2.30)", _fmt(lit))
        print("  pera3 (thesis inertia)", _fmt(robot.mass_matrix(q)))
        print("  pera3 (rigid-body)    ", _fmt(rigid.mass_matrix(q)))
        print(
            "  V (3.3)",
            float(potential_33(q)),
            "pera3",
            float(robot.potential_energy(q)),
            "pera3-thesis",
            float(printed.potential_energy(q)),
        )
        print(
            "  N (3.6)", np.asarray(gradient_36(q)), "pera3", np.asarray(gravity_torque(robot, q))
        )
    q = jnp.array([0.3, 0.5, 0.7])
    qd = jnp.array([0.4, -1.0, 0.8])
    for r in (robot, printed):
        p = ham.momentum(r, q, qd)
        print(
            f"\nJ(q, p) of {r.name} at q = {q.tolist()}, qd = {qd.tolist()}:\n",
            np.asarray(ham.gyroscopic_matrix(r, q, p)),
        )
    lo, hi = np.asarray(robot.joint_limits).T
    Q = configurations(robot, n=1000, seed=0)
    M = np.asarray(jax.vmap(robot.mass_matrix)(Q))
    P = np.asarray(jax.vmap(printed.mass_matrix)(Q))
    print(
        "\nover 1000 random q in the joint limits: derived / printed M11 ranges",
        M[:, 0, 0].min(),
        M[:, 0, 0].max(),
        P[:, 0, 0].min(),
        P[:, 0, 0].max(),
    )
    print(" M22", M[:, 1, 1].min(), M[:, 1, 1].max(), P[:, 1, 1].min(), P[:, 1, 1].max())
    print(
        " M33",
        M[:, 2, 2].min(),
        M[:, 2, 2].max(),
        " M13",
        M[:, 0, 2].min(),
        M[:, 0, 2].max(),
        " M12",
        M[:, 0, 1].min(),
        M[:, 0, 1].max(),
        " M23",
        M[:, 1, 2].min(),
        M[:, 1, 2].max(),
    )


if __name__ == "__main__":
    main()
