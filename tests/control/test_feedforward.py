"""The online feed-forward: gamma and u_d of thesis 000 eq (5.34), and the alpha bound (5.7).

gamma is checked three ways on the thesis's circle references:

* against a finite-difference evaluation of (5.34) that shares nothing with the
  library but M(q): Psi by numpy's Cholesky of inv(M), d/dt(Psi^-1(q_d) qd_d) by
  central differences in t, and J(q, p) = -p^T [Psi_i, Psi_j] (2.23) with the Lie
  brackets from central differences of Psi in q;
* against the inverse dynamics without gravity, M(q_d) qdd_d + C(q_d, qd_d) qd_d;
* J(q_d, p_d) vanishes for the printed PERA-3 model (4.4) and not for PERA-5.
"""

import math
from functools import cache

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import armctl  # noqa: F401  (float64)
from _dynamics_helpers import fast_jit  # compile-time-optimised jit, shared by the tests
from armctl.control import alpha_bound, desired_input, gamma, gamma_inverse_dynamics
from armctl.hamiltonian import gyroscopic_matrix
from armctl.references import CircleReference
from armctl.robots import coriolis_vector, get_robot, gravity_torque
from helpers import ALGEBRAIC, ASCENT_BOUND_TOL_NM, FD, ROUNDOFF, printed

CIRCLE_3 = CircleReference(radius=0.2, length=0.48)  # (5.1)/(5.2), T = 15 s
CIRCLE_5 = CircleReference(radius=0.14, length=0.28, n=5, wrist=True)  # (5.40)/(5.41)
CASES = {"pera3": CIRCLE_3, "pera3-thesis": CIRCLE_3, "pera5": CIRCLE_5}

#: Times on the 15 s circle where everything is compared (no symmetry point).
TIMES = np.array([0.37, 2.9, 5.3, 7.7, 10.1, 12.6])

#: Central differences with steps H_T (s) and H_Q (rad): truncation ~ h^2 |f'''| / 6
#: (below 1e-12 here) and round-off ~ eps |f| / h (about 1e-11 N m for J, whose
#: brackets differentiate Psi ~ 10).  Observed agreement: 1e-11 N m or better, on
#: gammas of 1e-3 to 4e-2 N m: helpers.FD.
H_T = 1e-4
H_Q = 1e-5


@cache
def online(name: str) -> dict[str, np.ndarray]:
    """armctl's gamma, u_d, M qdd + C qd, dV/dq and J(q_d, p_d) at TIMES (one jit per robot)."""
    robot, ref = get_robot(name), CASES[name]

    def at(t):
        s = ref.sample(t)
        M = robot.mass_matrix(s.q)
        return {
            "gamma": gamma(robot, s),
            "gamma_loop": gamma_inverse_dynamics(robot, s),
            "u_d": desired_input(robot, s),
            "inverse_dynamics": M @ s.qdd + coriolis_vector(robot, s.q, s.qd),
            "gravity": gravity_torque(robot, s.q),
            "J": gyroscopic_matrix(robot, s.q, M @ s.qd),
        }

    out = fast_jit(jax.vmap(at))(jnp.asarray(TIMES))
    return {k: np.asarray(v) for k, v in out.items()}


@cache
def finite_difference(name: str) -> dict[str, np.ndarray]:
    """(5.34), dV/dq and J by finite differences, from M(q) and V(q) alone."""
    robot, ref = get_robot(name), CASES[name]
    M_jit = fast_jit(lambda q: robot.mass_matrix(q))
    V_jit = fast_jit(lambda q: robot.potential_energy(q))
    sample = fast_jit(lambda t: ref.sample(t))

    def M(q):
        return np.asarray(M_jit(jnp.asarray(q)))

    def Psi(q):
        return np.linalg.cholesky(np.linalg.inv(M(q)))  # lower, Psi Psi^T = M^-1 (2.20)

    def circle(t):
        s = sample(jnp.asarray(t))
        return np.asarray(s.q), np.asarray(s.qd)

    def P(t):  # Psi^-1(q_d(t)) qd_d(t)
        q, qd = circle(t)
        return np.linalg.solve(Psi(q), qd)

    gam, grav, J_all = [], [], []
    for t in TIMES:
        q, qd = circle(t)
        n = q.size
        Ps = Psi(q)
        P_dot = (P(t + H_T) - P(t - H_T)) / (2 * H_T)
        # dPs[a, j, k] = d Psi_aj / d q_k; bracket [X, Y] = (dY/dq) X - (dX/dq) Y
        dPs = np.stack([(Psi(q + H_Q * e) - Psi(q - H_Q * e)) / (2 * H_Q) for e in np.eye(n)], -1)
        DY = np.einsum("ajk,ki->aij", dPs, Ps)  # DY[:, i, j] = (dPsi_j/dq) Psi_i
        brackets = DY - DY.transpose(0, 2, 1)
        p_d = M(q) @ qd
        J = -np.einsum("a,aij->ij", p_d, brackets)  # (2.23)
        P_d = np.linalg.solve(Ps, qd)
        gam.append(np.linalg.solve(Ps.T, P_dot - J @ P_d))  # (5.34)
        grav.append(
            [(float(V_jit(q + H_Q * e)) - float(V_jit(q - H_Q * e))) / (2 * H_Q) for e in np.eye(n)]
        )
        J_all.append(J)
    return {"gamma": np.array(gam), "gravity": np.array(grav), "J": np.array(J_all)}


@pytest.mark.parametrize("name", CASES)
def test_gamma_matches_finite_difference_of_5_34(name):
    got, fd = online(name)["gamma"], finite_difference(name)["gamma"]
    assert np.max(np.abs(fd)) > 1e-3  # a real signal, not two zeros
    np.testing.assert_allclose(got, fd, rtol=0, atol=FD)


@pytest.mark.parametrize("name", CASES)
def test_gyroscopic_matrix_matches_finite_difference(name):
    np.testing.assert_allclose(online(name)["J"], finite_difference(name)["J"], rtol=0, atol=FD)


@pytest.mark.parametrize("name", CASES)
def test_controller_loop_gamma_matches_finite_difference_of_5_34(name):
    """The form the controllers evaluate online (M qdd + C qd) is (5.34)."""
    got, fd = online(name)["gamma_loop"], finite_difference(name)["gamma"]
    np.testing.assert_allclose(got, fd, rtol=0, atol=FD)


@pytest.mark.parametrize("name", sorted(CASES))
def test_gamma_is_inverse_dynamics_without_gravity(name):
    out = online(name)
    np.testing.assert_allclose(out["gamma"], out["inverse_dynamics"], rtol=0, atol=ALGEBRAIC)


@pytest.mark.parametrize("name", CASES)
def test_desired_input_is_gravity_plus_gamma(name):
    out, fd = online(name), finite_difference(name)
    np.testing.assert_allclose(out["u_d"], out["gravity"] + out["gamma"], rtol=0, atol=ROUNDOFF)
    np.testing.assert_allclose(out["u_d"], fd["gravity"] + fd["gamma"], rtol=0, atol=FD)


def test_gyroscopic_matrix_vanishes_for_printed_pera3():
    # Psi of (4.4) depends on q1 alone and its first row is (Psi11, 0, 0): every bracket is 0.
    J = online("pera3-thesis")["J"]
    assert np.max(np.abs(J)) <= 1e-12


@pytest.mark.parametrize("name", ["pera5", "pera3"])
def test_gyroscopic_matrix_is_nonzero_for_a_full_inertia_matrix(name):
    # PERA-5 (5.34): M depends on q1, q2, q3.  The derived pera3 too: its M, unlike the
    # printed (3.1), depends on q3, so J(q_d, p_d) != 0 on the circle there as well.
    J = online(name)["J"]
    np.testing.assert_allclose(J, -np.swapaxes(J, 1, 2), rtol=0, atol=ALGEBRAIC)  # skew
    assert np.min(np.max(np.abs(J), axis=(1, 2))) > 1e-2


def test_alpha_bound_pera3_thesis_reproduces_5_7():
    """(5.7) alpha <= [11.03, 1.71, 6.15] from (3.14), (3.6) and (5.6).

    alpha_1 and alpha_3 reproduce the printed digits.  alpha_2 is 3.32 - 1.57 - 0.03188
    = 1.71812, which rounds to 1.72: the printed 1.71 is its truncation (or the 5-DoF
    value 3.32 - 1.57 - 0.044 = 1.706 of (5.43)).  The computed value is pinned.
    """
    t = jnp.linspace(0.0, 15.0, 3001)
    b = alpha_bound(get_robot("pera3-thesis"), CIRCLE_3, t)
    np.testing.assert_allclose(
        b["gravity"], [7.74, 1.57, 1.57], rtol=0, atol=ASCENT_BOUND_TOL_NM
    )  # (3.6)
    # (5.6): 0.0015 cos(0.42 t), -0.032 sin(0.42 t), 0.0015 cos(0.42 t)
    np.testing.assert_allclose(
        b["gamma"], [0.0014705, 0.0318807, 0.0014705], rtol=0, atol=printed(7)
    )
    assert [round(g, 4) for g in b["gamma"][[0, 2]]] == [0.0015, 0.0015]
    assert round(float(b["gamma"][1]), 3) == 0.032
    alpha = b["alpha"]
    np.testing.assert_allclose(alpha, [11.0285295, 1.7181193, 6.1485295], rtol=0, atol=printed(7))
    assert round(float(alpha[0]), 2) == 11.03
    assert round(float(alpha[2]), 2) == 6.15
    assert round(float(alpha[1]), 2) == 1.72  # printed: 1.71
    assert math.floor(float(alpha[1]) * 100) / 100 == 1.71


@pytest.mark.slow
def test_alpha_bound_derived_pera3():
    """The derived pera3 against (5.6)/(5.7) (docs/reproduction.md, PERA-3 table).

    Gravity: exact (m1/3 + m2) g L1 + m2 g L2 / 3 = 7.74336 (the printed 6.17 + 1.57 rounds
    each term).  gamma_2 is 14 times smaller than (5.6)'s 0.032: the derived M_22 is the
    upper arm's spin about its own axis at the hanging pose (0.0039 kg m^2), the printed
    one (m1 + m2) L1^2 + ... = 0.42 (the literal (2.28) Jacobian).
    """
    b = alpha_bound(get_robot("pera3"), CIRCLE_3, jnp.linspace(0.0, 15.0, 3001))
    np.testing.assert_allclose(
        b["gravity"], [7.74336, 1.5696, 1.5696], rtol=0, atol=ASCENT_BOUND_TOL_NM
    )
    np.testing.assert_allclose(
        b["gamma"], [0.0031870, 0.0022257, 0.0030867], rtol=0, atol=printed(7)
    )
    np.testing.assert_allclose(
        b["alpha"], [11.0234530, 1.7481743, 6.1473133], rtol=0, atol=printed(7)
    )
