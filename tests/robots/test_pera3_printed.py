"""``pera3-thesis`` against the numbers printed in thesis 000, and J(q, p) of both PERA models.

* M(q) rounds to (3.2): 0.05 + 0.40 sin^2 q1, 0.02 cos q1, 0.42, 0.02 (two decimals);
* the gravity torque is (3.6) as printed (the model uses 6.17 and 1.57 exactly);
* Psi(q) (armctl.hamiltonian.psi, Cholesky of M^-1) is Appendix E's exact closed form, and
  differs from the rounded (4.4) by the amount that (4.4)'s two significant digits explain;
* J(q, p) = 0 for the printed model (its M depends on q1 only), J != 0 for the derived
  ``pera3`` (its M depends on q2 and q3).
"""

import jax
import jax.numpy as jnp
import numpy as np

from _dynamics_helpers import configurations, fast_jit, max_abs, velocities
from armctl import hamiltonian as ham
from armctl.robots import appendix_e_psi, get_robot, gravity_torque
from armctl.robots._printed import APPENDIX_E_PSI

#: half a unit in the last printed digit of the (3.2) coefficients
HALF_UNIT_32 = 0.005
#: gravity torque vs (3.6): same coefficients, so only round-off remains (N m)
TOL_GRAVITY_36 = 1e-12
#: armctl's Psi vs Appendix E's closed form, relative to max |Psi|
TOL_PSI_APPENDIX_E = 1e-12
#: max |J(q, p)| / max |p| of the printed model (the derived pera3's ratio is 0.5 to 100)
TOL_J_ZERO = 1e-12


def printed_32(q):
    """(3.2) as printed."""
    s, c = jnp.sin(q[0]), jnp.cos(q[0])
    z = 0 * s
    return jnp.array([[0.05 + 0.40 * s**2, z, 0.02 * c], [z, 0.42 + z, z], [0.02 * c, z, 0.02 + z]])


def printed_36(q):
    """(3.6) as printed."""
    q1, q2, q3 = q
    s1, c1, s2, c2, s3, c3 = (
        jnp.sin(q1),
        jnp.cos(q1),
        jnp.sin(q2),
        jnp.cos(q2),
        jnp.sin(q3),
        jnp.cos(q3),
    )
    return jnp.array(
        [
            6.17 * s1 + 1.57 * (c2 * c1 * s3 + s1 * c3),
            -1.57 * (s2 * s1 * s3),
            1.57 * (c2 * s1 * c3 + c1 * s3),
        ]
    )


def printed_44(q):
    """(4.4) as printed (two significant digits)."""
    s, c = jnp.sin(q[0]), jnp.cos(q[0])
    z = 0 * s
    return jnp.array(
        [
            [6.0e10 / jnp.sqrt(1.5e21 * s**2 + 1.1e20), z, z],
            [z, 1.5 + z, z],
            [-6.0e10 * c / jnp.sqrt(1.6e21 - 1.5e21 * c**2), z, 7.2 + z],
        ]
    )


def thesis_samples(n=1000, seed=30):
    robot = get_robot("pera3-thesis")
    Q = configurations(robot, n=n, seed=seed)
    return robot, Q.at[0].set(0.0)  # q = 0 is where (4.4) deviates most


def test_pera3_thesis_mass_matrix_rounds_to_32():
    robot, Q = thesis_samples()
    coefficients = {k: float(getattr(robot, k)) for k in ("m11", "m11s", "m13", "m22", "m33")}
    printed = {"m11": 0.05, "m11s": 0.40, "m13": 0.02, "m22": 0.42, "m33": 0.02}
    assert {k: round(v, 2) for k, v in coefficients.items()} == printed
    M = np.asarray(jax.vmap(robot.mass_matrix)(Q))
    M32 = np.asarray(jax.vmap(printed_32)(Q))
    s2 = np.sin(np.asarray(Q[:, 0])) ** 2
    bound = np.zeros_like(M) + HALF_UNIT_32
    bound[:, 0, 0] = HALF_UNIT_32 * (1 + s2)
    bound[:, [0, 2], [2, 0]] = HALF_UNIT_32 * np.abs(np.cos(np.asarray(Q[:, :1])))
    zero = np.array([[0, 1, 0], [1, 0, 1], [0, 1, 0]], dtype=bool)
    assert np.all(np.abs(M - M32) <= bound)
    assert np.all(M[:, zero] == 0.0)


def test_pera3_thesis_gravity_is_36_as_printed():
    robot, Q = thesis_samples()
    N = jax.vmap(lambda q: gravity_torque(robot, q))(Q)
    assert max_abs(N - jax.vmap(printed_36)(Q)) < TOL_GRAVITY_36


def test_pera3_thesis_psi_is_appendix_e():
    robot, Q = thesis_samples()
    P = fast_jit(jax.vmap(lambda q: ham.psi(robot, q)))(Q)
    P_e = jax.vmap(appendix_e_psi)(Q)
    assert max_abs(P - P_e) / max_abs(P_e) < TOL_PSI_APPENDIX_E


def test_pera3_thesis_psi_vs_rounded_44():
    """(4.4) rounds Appendix E's constants to two digits; the worst entry is Psi31 at q1 = 0.

    Psi31(0) = -a / sqrt(d - b): (4.4) prints d and b as 1.6e21 and 1.5e21, whose difference
    1.0e20 has lost a digit against the exact d - b = 1.103e20 (the same constant as c), so
    (4.4)'s Psi31(0) = -6.0 is 5.0 % larger in magnitude than the exact -5.715.  The other
    entries are within 2.5 % (Psi22: 1.5 for 1.538).  The band asserted below is the predicted
    worst case +- 1e-6, plus 2.5 % for the rest.
    """
    robot, Q = thesis_samples()
    P = np.asarray(jax.vmap(appendix_e_psi)(Q))
    P44 = np.asarray(jax.vmap(printed_44)(Q))
    nonzero = np.abs(P) > 1e-9  # Psi31 vanishes at q1 = +-pi/2
    rel = np.where(nonzero, np.abs(P44 - P) / np.where(nonzero, np.abs(P), 1.0), 0.0)
    k = APPENDIX_E_PSI
    predicted_31 = 6.0e10 / np.sqrt(1.0e20) / (k["a"] / np.sqrt(k["d"] - k["b"])) - 1
    assert 0.049 < predicted_31 < 0.050
    assert abs(rel[:, 2, 0].max() - predicted_31) < 1e-6
    assert rel.max() == rel[:, 2, 0].max()
    others = rel.copy()
    others[:, 2, 0] = 0
    assert 0.02 < others.max() < 0.025
    # and (4.4) does not satisfy (4.5) with (3.2) any better than 6 %: M22 = 1/1.5^2 = 0.444
    M44 = np.linalg.inv(P44 @ np.swapaxes(P44, 1, 2))
    M32 = np.asarray(jax.vmap(printed_32)(Q))
    assert 0.05 < max_abs(M44[:, 1, 1] - M32[:, 1, 1]) / 0.42 < 0.06


def gyroscopic_samples(name, n=1000):
    robot = get_robot(name)
    Q, QD = configurations(robot, n=n, seed=31), velocities(robot, n=n, seed=32)

    def J_of(q, qd):
        return ham.gyroscopic_matrix(robot, q, ham.momentum(robot, q, qd)), robot.mass_matrix(q)

    J, M = fast_jit(jax.vmap(J_of))(Q, QD)
    p = np.einsum("nij,nj->ni", np.asarray(M), np.asarray(QD))
    return np.asarray(J), p


def test_gyroscopic_matrix_is_zero_for_printed_model():
    J, p = gyroscopic_samples("pera3-thesis")
    rel = max_abs(J, (1, 2)) / max_abs(p, 1)
    assert rel.max() < TOL_J_ZERO


def test_gyroscopic_matrix_is_nonzero_for_derived_model():
    """The derived pera3 has M(q2, q3), so the brackets of Psi's columns do not vanish."""
    J, p = gyroscopic_samples("pera3")
    assert max_abs(J + np.swapaxes(J, 1, 2)) < 1e-12 * max_abs(J)
    # J is of the order of |p| Psi dPsi/dq: not a round-off effect
    rel = max_abs(J, (1, 2)) / max_abs(p, 1)
    assert np.median(rel) > 1.0
    assert rel.min() > 0.1
