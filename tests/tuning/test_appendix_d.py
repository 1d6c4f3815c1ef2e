"""Thesis 000 Appendix D vectorised: the grid, the Jacobian, the search."""

import numpy as np
import pytest
import scipy.optimize

import armctl  # noqa: F401
from armctl.robots._printed import APPENDIX_E_PSI
from armctl.tuning import appendix_d as ad
from helpers import FD

#: Autodiff vs closed form: both are exact, so only eigen-solver round-off separates them.
EIG_RTOL = 1e-9
#: -R_i K_i is the slow pole to first order in K/(alpha beta) (here < 1 %).
RK_RTOL = 0.01


def hand_jacobian(Rc, Kc, alpha, beta) -> np.ndarray:
    """The Jacobian of lines 39-41 at the origin, written out by hand (tanh'(0) = 1,
    dT/dq1 multiplies p = 0): [[0, T0, 0], [-T0' D, 0, -T0' D], [-R D, 0, -R (D + K)]]."""
    k = APPENDIX_E_PSI
    T0 = np.array(
        [
            [k["a"] / np.sqrt(k["c"]), 0, 0],
            [0, k["p22"], 0],
            [-k["a"] / np.sqrt(k["d"] - k["b"]), 0, k["p33"]],
        ]
    )
    D = np.diag(np.asarray(alpha) * np.asarray(beta))
    R, K = np.diag(Rc), np.diag(Kc)
    Z = np.zeros((3, 3))
    return np.block([[Z, T0, Z], [-T0.T @ D, Z, -T0.T @ D], [-R @ D, Z, -R @ (D + K)]])


def sorted_eigs(lam):
    lam = np.asarray(lam)
    return lam[np.lexsort((lam.imag, lam.real))]


def test_trial_gains_match_a_hand_built_jacobian():
    g = ad.TRIAL_GAINS
    ours = sorted_eigs(ad.eigenvalues(**g))
    ref = sorted_eigs(np.linalg.eigvals(hand_jacobian(g["Rc"], g["Kc"], g["alpha"], g["beta"])))
    assert ours.shape == (9,)
    np.testing.assert_allclose(ours, ref, rtol=EIG_RTOL, atol=EIG_RTOL)


def test_trial_jacobian_matches_finite_differences_of_the_script():
    """Finite differences (scipy) of the nonlinear f of lines 39-41, independent of jax.jacfwd."""
    g = {k: np.asarray(v) for k, v in ad.TRIAL_GAINS.items()}

    def f_numpy(y):
        q, p, x = y[:3], y[3:6], y[6:]
        k = APPENDIX_E_PSI
        s1, c1 = np.sin(q[0]), np.cos(q[0])
        T = np.array(
            [
                [k["a"] / np.sqrt(k["b"] * s1**2 + k["c"]), 0, 0],
                [0, k["p22"], 0],
                [-k["a"] * c1 / np.sqrt(k["d"] - k["b"] * c1**2), 0, k["p33"]],
            ]
        )
        s = g["alpha"] * np.tanh(g["beta"] * (q + x))
        return np.concatenate([T @ p, -T.T @ s, -np.diag(g["Rc"]) @ (s + g["Kc"] * x)])

    y0 = np.zeros(9)
    fd = np.column_stack(
        [scipy.optimize.approx_fprime(y0, lambda y, i=i: f_numpy(y)[i], 1e-7) for i in range(9)]
    ).T
    import jax

    gains = [np.asarray(v, dtype=float) for v in ad.TRIAL_GAINS.values()]
    A = np.asarray(jax.jit(ad.jacobian)(*gains))
    np.testing.assert_allclose(A, fd, atol=FD * np.abs(A).max())


def test_trial_gains_are_stable_and_the_real_poles_are_rc_kc():
    """With alpha beta >> K the three real poles are about -R_i K_i (here -1e-3, -2e-4,
    -5.5): fails if R and K were swapped or mis-indexed per joint."""
    lam = ad.eigenvalues(**ad.TRIAL_GAINS)
    assert np.all(lam.real < 0)
    real = np.sort(lam[np.abs(lam.imag) < 1e-9].real)
    g = ad.TRIAL_GAINS
    rk = np.sort(-np.asarray(g["Rc"]) * np.asarray(g["Kc"]))
    np.testing.assert_allclose(real, rk, rtol=RK_RTOL)


def test_grid_has_the_scripts_ranges():
    i, j, k = ad.grid_axes()
    assert (len(i), len(j), len(k)) == (21 + 37 + 12, 14 + 20 + 19 + 17, 51)
    assert (i[0], i[-1], j[0], j[-1], k[0], k[-1]) == pytest.approx(
        (0.001, 0.7, 0.01, 100, 50, 150)
    )
    pts = ad.grid_points()
    assert pts.shape == (70 * 70 * 51, 3)
    # loop order: k innermost, i outermost
    assert pts[1, 2] - pts[0, 2] == pytest.approx(2.0) and pts[1, 0] == pts[0, 0]


def test_search_ranks_like_the_script_on_a_small_grid():
    axes = (np.array([0.001, 0.04]), np.array([0.05, 100.0]), np.array([50.0, 120.0]))
    pts = ad.grid_points(axes)
    res = ad.search(points=pts)
    # an explicit loop replaying lines 94-117 (strict '<', running best three from 0)
    best = [(0.0, None)] * 3
    for n, pt in enumerate(pts):
        lam = ad.eigenvalues([pt[0]] * 3, [pt[1]] * 3, ad.TRIAL_GAINS["alpha"], [pt[2]] * 3)
        mx = ad.round_significant(lam.real.max(), 2)
        mn = ad.round_significant(lam.real.min(), 2)
        assert mx == ad.round_significant(res.max_real[n], 2)
        if not (mx <= 0 and mn > -20):
            continue
        if mx < best[0][0]:
            best = [(mx, n), best[0], best[1]]
        elif mx < best[1][0]:
            best = [best[0], (mx, n), best[1]]
        elif mx < best[2][0]:
            best = [best[0], best[1], (mx, n)]
    expect = [n for _, n in best if n is not None]
    got = [int(np.flatnonzero((pts == [b["Rc"], b["Kc"], b["beta"]]).all(1))[0]) for b in res.best]
    assert got == expect and len(got) >= 1


def test_round_significant():
    np.testing.assert_allclose(
        ad.round_significant(np.array([-4.0668, -0.0012345, 0.0, 123.0]), 2),
        [-4.1, -0.0012, 0.0, 120.0],
    )
