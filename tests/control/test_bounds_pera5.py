"""PERA-5 saturation bounds against thesis 000 (5.33), (5.42), (5.43); see docs/reproduction.md.

Both models: the derived ``pera5`` and the thesis's printed Appendix G model
``pera5-thesis``.  The printed M(q), transcribed term by term in ``tests/_appendix_g.py``,
is shown to be the frame-origin recipe of the notes: point masses [0, m1, m2, m3, m3] at
the origins of frames 1..5 (the hand counted twice), the literal (2.28) Jacobian (column j
uses z_{j-1}, o_{j-1}) and isotropic moments I_i.  Its gamma bound is compared with (5.42).
"""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import armctl  # noqa: F401  (float64)
from _appendix_g import (
    I1,
    I2,
    I3,
    I4,
    I5,
    L1,
    L2,
    L3,
    M1,
    M2,
    M3,
    G,
    appendix_g_mass_matrix,
    frame_origin_recipe,
)
from armctl.control import alpha_bound, gamma
from armctl.hamiltonian import gyroscopic_matrix, psi
from armctl.references import CircleReference
from armctl.robots import get_robot, gravity_torque
from helpers import ALGEBRAIC, ASCENT_BOUND_TOL_NM, ROUNDOFF, printed, significant

CIRCLE_5 = CircleReference(radius=0.14, length=0.28, n=5, wrist=True)  # (5.40)/(5.41)
T_CIRCLE = jnp.linspace(0.0, 15.0, 3001)  # one period at the 200 Hz loop rate

TORQUE_LIMITS = [18.77, 3.32, 7.72]  # (3.14)
WRIST_LIMIT = 1.95  # (5.39): |u4 +- u5| <= 1.95
THESIS_5_33 = [7.74, 1.57, 1.57, 0.13, 0.13]
THESIS_5_42 = [0.0032, 0.044, 0.0052, 0.0030, 6.89e-5]
THESIS_5_43 = [11.03, 1.71, 6.14, 0.85, 0.85]


@pytest.fixture(scope="module")
def pera5():
    return get_robot("pera5")


def test_appendix_g_mass_matrix_is_the_frame_origin_recipe(pera5):
    rng = np.random.default_rng(3)
    moments = [I1, I2, I3, I4, I5]
    for q in rng.uniform(-math.pi, math.pi, size=(8, 5)):
        q = jnp.asarray(q)
        MG = np.asarray(appendix_g_mass_matrix(q))
        twice = np.asarray(frame_origin_recipe(pera5, q, [0, M1, M2, M3, M3], moments))
        once = np.asarray(frame_origin_recipe(pera5, q, [0, M1, M2, 0, M3], moments))
        np.testing.assert_allclose(MG, twice, rtol=0, atol=ROUNDOFF)
        assert np.max(np.abs(MG - once)) > 1e-3  # the hand mass is in M twice
        assert not np.allclose(MG, np.asarray(pera5.mass_matrix(q)), atol=1e-3)


def test_appendix_g_substituted_constants():
    # "Substitution of parameters yields" m11 = ... + 0.49, m22 = ... + 0.43, m13 = 0.038 cos q1
    # + ..., m33 = 0.031 sin^2 q3 + 6.9e-3, m44 = 0.033, m45 = m55 = 7.3e-4.
    assert round(I1 + I2 + I3 + I4 + I5 + L1**2 * (M1 + M2 + 2 * M3) + 2 * L2**2 * M3, 2) == 0.49
    assert round(I2 + I3 + I4 + I5 + L1**2 * (M1 + M2 + 2 * M3), 2) == 0.43
    assert round(I3 + I4 + I5 + 2 * L2**2 * M3, 3) == 0.038
    assert round(I3 + I4 + I5, 4) == 0.0069
    assert round(2 * M3 * L2**2 + I4 + I5, 3) == 0.033
    assert round(I5, 5) == 0.00073


def test_thesis_5_43_arithmetic():
    # (5.43) from the thesis's own (3.14), (5.33), (5.39), (5.42), alpha4 = alpha5:
    a = [u - v - g for u, v, g in zip(TORQUE_LIMITS, THESIS_5_33, THESIS_5_42)]
    np.testing.assert_allclose(a, [11.0268, 1.706, 6.1448], atol=ALGEBRAIC)
    assert [round(x, 2) for x in a] == THESIS_5_43[:3]
    wrist = (WRIST_LIMIT - THESIS_5_33[3] - THESIS_5_33[4] - THESIS_5_42[3] - THESIS_5_42[4]) / 2
    assert wrist == pytest.approx(0.84347, abs=printed(5))
    assert wrist < THESIS_5_43[3]  # the printed 0.85 is above its own bound ...
    assert (WRIST_LIMIT - 2 * 0.13) / 2 == pytest.approx(0.845)  # ... = gamma dropped, rounded up


def test_wrist_gravity_is_a_moment_about_two_orthogonal_axes(pera5):
    # dV/dq4 and dV/dq5 are components of the hand's gravity moment about the wrist along
    # z4 and z5 (orthogonal): hypot(dV/dq4, dV/dq5) <= m3 g L3 / 3, so
    # |dV/dq4 +- dV/dq5| <= sqrt(2) m3 g L3 / 3 = 0.185 < 0.13 + 0.13 of (5.33).
    lo, hi = np.asarray(pera5.joint_limits).T
    qs = np.random.default_rng(7).uniform(lo, hi, size=(20000, 5))
    N = np.asarray(jax.jit(jax.vmap(lambda q: gravity_torque(pera5, q)))(jnp.asarray(qs)))
    cap = M3 * G * L3 / 3
    assert np.max(np.hypot(N[:, 3], N[:, 4])) <= cap * (1 + ALGEBRAIC)
    worst = max(np.max(np.abs(N[:, 3] + N[:, 4])), np.max(np.abs(N[:, 3] - N[:, 4])))
    assert 0.98 * math.sqrt(2) * cap < worst <= math.sqrt(2) * cap * (1 + ALGEBRAIC)


@pytest.mark.slow
def test_pera5_alpha_bound_vs_5_33_5_42_5_43(pera5):
    b = alpha_bound(pera5, CIRCLE_5, T_CIRCLE)
    # gravity: exact sums of the link coefficients, all reached inside Table 3.1's box
    c1 = (M1 / 3 + M2 + M3) * G * L1
    c2 = (M2 / 3 + M3) * G * L2
    c3 = M3 * G * L3 / 3
    np.testing.assert_allclose(
        b["gravity"], [c1 + c2 + c3, c2 + c3, c2 + c3, c3, c3], atol=ASCENT_BOUND_TOL_NM
    )
    np.testing.assert_allclose(
        b["gravity"], [7.5864, 1.41264, 1.41264, 0.1308, 0.1308], atol=ASCENT_BOUND_TOL_NM
    )
    np.testing.assert_allclose(
        b["gamma"], [0.0025871, 0.0028273, 0.0024083, 0.0002970, 0.0003868], rtol=0, atol=printed(7)
    )
    np.testing.assert_allclose(
        b["alpha"],
        [11.1810129, 1.9045327, 6.3049517, 0.8439030, 0.8438132],
        rtol=0,
        atol=printed(7),
    )
    # The per-joint wrist limit 0.975 gives the thesis's alpha4 = alpha5 formula exactly:
    thesis_form = (WRIST_LIMIT - b["gravity"][3:].sum() - b["gamma"][3:].sum()) / 2
    assert b["alpha"][3:].mean() == pytest.approx(thesis_form, abs=ALGEBRAIC)
    # ... which the printed alpha4 = alpha5 = 0.85 (5.43)/(5.44) exceeds.  (5.39) itself,
    # with |dV/dq4 +- dV/dq5| <= sqrt(2) m3 g L3 / 3 (test above), allows 0.882:
    exact = (WRIST_LIMIT - math.sqrt(2) * c3 - b["gamma"][3:].sum()) / 2
    assert exact == pytest.approx(0.88217, abs=printed(5))
    assert b["alpha"][3] < THESIS_5_43[3] < exact


def gamma_variants(robot, s):
    """gamma by (5.34) as written, and by the variants tried to reproduce (5.42)."""
    Ps = psi(robot, s.q)
    P, P_dot = jax.jvp(
        lambda q, qd: jnp.linalg.solve(psi(robot, q), qd), (s.q, s.qd), (s.qd, s.qdd)
    )
    M = robot.mass_matrix(s.q)
    J_p = gyroscopic_matrix(robot, s.q, M @ s.qd)  # (2.23) with p = M qd, as (5.34) writes
    J_P = gyroscopic_matrix(robot, s.q, P)  # with the canonical P instead

    def back(v):
        return jnp.linalg.solve(Ps.T, v)

    return {
        "5.34": gamma(robot, s),
        "without J (4.9)": back(P_dot),
        "J sign flipped": back(P_dot + J_p @ P),
        "J(q, P)": back(P_dot - J_P @ P),
        "M qdd only": M @ s.qdd,
    }


#: max_t |gamma_i| of each variant with Appendix G's M on the circle (5.41).
APPENDIX_G_VARIANTS = {
    "5.34": [0.00363654, 0.04289856, 0.00417841, 0.00604954, 6.88527e-5],
    "without J (4.9)": [0.00363637, 0.04298095, 0.00363637, 0.00604954, 6.88527e-5],
    "J sign flipped": [0.00363637, 0.04469451, 0.00539821, 0.00604954, 6.88527e-5],
    "J(q, P)": [0.00449965, 0.04734809, 0.01431724, 0.00604954, 6.88527e-5],
    "M qdd only": [0.00325982, 0.04247086, 0.00325982, 0.00487652, 6.67592e-5],
}


@pytest.mark.slow
def test_appendix_g_model_gamma_vs_5_42():
    robot = get_robot("pera5-thesis")  # Appendix G's M (and V, which equals pera5's)
    runs = jax.jit(jax.vmap(lambda t: gamma_variants(robot, CIRCLE_5.sample(t))))(T_CIRCLE)
    got = {k: np.max(np.abs(np.asarray(v)), axis=0) for k, v in runs.items()}
    for name, want in APPENDIX_G_VARIANTS.items():
        np.testing.assert_allclose(got[name], want, rtol=significant(6), atol=0, err_msg=name)
    g = got["5.34"]
    assert float(f"{g[4]:.3g}") == THESIS_5_42[4]  # 6.89e-5: reproduced
    assert abs(g[1] - THESIS_5_42[1]) < 0.03 * THESIS_5_42[1]  # 0.0429 vs 0.044
    # No variant gives all five printed values:
    for v in got.values():
        assert np.any(np.abs(np.round(v, 4)[:4] - THESIS_5_42[:4]) > 1e-4)
    # gamma_4 of (5.42) is m44 * a w^2, the wrist pitch's own inertia alone (see the docs)
    a, w = math.asin(0.5), 2 * math.pi / 15
    assert round((2 * M3 * L2**2 + I4 + I5) * a * w**2, 4) == THESIS_5_42[3]
    # the printed model's bound by the thesis's own formula (5.43): limits less gravity (the
    # exact sums, its V being pera5's) less this gamma; alpha_bound computes the same (long
    # test below)
    c1, c2, c3 = (M1 / 3 + M2 + M3) * G * L1, (M2 / 3 + M3) * G * L2, M3 * G * L3 / 3
    limits = np.asarray(robot.torque_limits)
    alpha = limits - np.array([c1 + c2 + c3, c2 + c3, c2 + c3, c3, c3]) - g
    np.testing.assert_allclose(alpha, PERA5_THESIS_ALPHA, rtol=0, atol=printed(7))


#: alpha_bound of pera5-thesis: (3.14) / 0.975 per wrist joint, less the gravity bound (the
#: same V as pera5: the exact coefficient sums) and gamma ("5.34" above)
PERA5_THESIS_ALPHA = [11.1799635, 1.8644614, 6.3031816, 0.8381505, 0.8441311]


@pytest.mark.long
def test_pera5_thesis_alpha_bound_vs_5_33_5_42_5_43():
    """The saturation bounds of (5.33), (5.42), (5.43) on the printed model (16 s)."""
    b = alpha_bound(get_robot("pera5-thesis"), CIRCLE_5, T_CIRCLE)
    c1, c2, c3 = (M1 / 3 + M2 + M3) * G * L1, (M2 / 3 + M3) * G * L2, M3 * G * L3 / 3
    np.testing.assert_allclose(
        b["gravity"], [c1 + c2 + c3, c2 + c3, c2 + c3, c3, c3], atol=ASCENT_BOUND_TOL_NM
    )
    np.testing.assert_allclose(b["gamma"], APPENDIX_G_VARIANTS["5.34"], rtol=significant(6), atol=0)
    np.testing.assert_allclose(b["alpha"], PERA5_THESIS_ALPHA, rtol=0, atol=printed(7))
    # against (5.43): q1 and q3 above the printed bounds (gravity 7.74 / 1.57 reused from
    # PERA-3), q2 too, though alpha_2 = 2.0 (5.44) still exceeds it; the wrist pitch's
    # larger gamma_4 puts its bound below the printed 0.85
    assert np.all(b["alpha"][:3] > THESIS_5_43[:3])
    assert b["alpha"][1] < 2.0
    assert b["alpha"][3] < THESIS_5_43[3] and b["alpha"][4] < THESIS_5_43[4]
