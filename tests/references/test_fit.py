"""Joint references fitted to IK samples: the Fourier series is periodic and smooth, the
20th-order polynomial (Appendix F) has a measured error and a seam, and IK + polyfit
reproduce the printed Appendix F coefficients (with the lemniscate's sampling)."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.references import (
    APPENDIX_F,
    FourierReference,
    Heart,
    Lemniscate,
    PolynomialReference,
    fit_fourier,
    fit_polynomial,
    fit_shape,
    polyfit_like_matlab,
    solve_ik,
)
from armctl.references._fit import evaluate_monomial
from armctl.robots import get_robot
from helpers import ALGEBRAIC, FD

#: the Fourier fit's Cartesian tolerance asked of fit_shape, m
FOURIER_TOL = 1e-5
#: rad/s^2: a second difference of step 1e-4 s, whose round-off eps |q| / h^2 is 2e-8
SECOND_DIFFERENCE_TOL = 1e-4


@pytest.fixture(scope="module")
def pera3():
    return get_robot("pera3")


@pytest.fixture(scope="module")
def lemniscate_fits(pera3):
    shape = Lemniscate()
    return (
        fit_shape(pera3, shape, "fourier", q0=np.zeros(3)),
        fit_shape(pera3, shape, "polynomial", q0=np.zeros(3)),
    )


def test_fourier_is_periodic_to_the_second_derivative(lemniscate_fits):
    ref = lemniscate_fits[0].reference
    assert isinstance(ref, FourierReference)
    a, b = ref.sample(0.0), ref.sample(15.0)
    for x, y in ((a.q, b.q), (a.qd, b.qd), (a.qdd, b.qdd)):
        np.testing.assert_allclose(x, y, atol=ALGEBRAIC)


def test_fourier_derivatives_are_the_analytic_ones(lemniscate_fits):
    ref = lemniscate_fits[0].reference
    t, h = 3.7, 1e-4
    s = ref.sample(t)
    fd_qd = (ref.position(t + h) - ref.position(t - h)) / (2 * h)
    fd_qdd = (ref.position(t + h) - 2 * ref.position(t) + ref.position(t - h)) / h**2
    np.testing.assert_allclose(s.qd, fd_qd, atol=FD)
    np.testing.assert_allclose(s.qdd, fd_qdd, atol=SECOND_DIFFERENCE_TOL)


def test_fourier_draws_the_shape_to_ten_micrometres(lemniscate_fits):
    f = lemniscate_fits[0]
    assert f.cartesian_max < FOURIER_TOL
    assert 5 <= f.extra["harmonics"] <= 25


def test_polynomial_fit_error_and_seam(lemniscate_fits):
    f = lemniscate_fits[1]
    assert isinstance(f.reference, PolynomialReference) and f.reference.degree == 20
    # measured: 1.8 mm max, 0.5 mm rms between the samples (docs/drawing.md)
    assert 1e-3 < f.cartesian_max < 3e-3
    assert 2e-4 < f.cartesian_rms < 1e-3
    jump_q, jump_qd = f.extra["seam_jump_q"], f.extra["seam_jump_qd"]
    assert jump_q.max() > 1e-3 and jump_qd.max() > 1e-2  # not periodic: q and qd jump


def test_chebyshev_and_monomial_forms_agree(pera3):
    ts = np.linspace(0.0, 15.0, 301)
    q = np.stack([np.sin(0.4 * ts), np.cos(0.3 * ts) + 0.1 * ts], axis=1)
    ref = fit_polynomial(ts, q, 12, extend="hold")
    mono = ref.monomial_coefficients()
    for j in range(2):
        np.testing.assert_allclose(
            evaluate_monomial(mono[j], ts),
            np.asarray(jax.vmap(ref.position)(jnp.asarray(ts)))[:, j],
            atol=ALGEBRAIC,
        )
    # holding past the end stops there; wrapping repeats
    np.testing.assert_allclose(ref.position(20.0), ref.position(15.0), atol=ALGEBRAIC)
    wrap = fit_polynomial(ts, q, 12)
    np.testing.assert_allclose(wrap.position(16.0), wrap.position(1.0), atol=ALGEBRAIC)


def test_fourier_fit_of_a_trigonometric_polynomial_is_exact():
    T = 10.0
    ts = np.arange(200) * T / 200
    w = 2 * math.pi / T
    q = np.stack([0.3 + 0.2 * np.cos(w * ts) - 0.1 * np.sin(3 * w * ts)], axis=1)
    ref = fit_fourier(ts, q, 4, T)
    np.testing.assert_allclose(ref.cos[0], [0.3, 0.2, 0, 0, 0], atol=ALGEBRAIC)
    np.testing.assert_allclose(ref.sin[0], [0, 0, -0.1, 0], atol=ALGEBRAIC)


def _coefficients(robot, shape, step):
    ts = np.arange(0.0, 15.0 + 1e-9, step)
    ik = solve_ik(robot, np.asarray(shape.positions(ts)), q0=np.zeros(3))
    return fit_polynomial(ts, ik.q, 20).monomial_coefficients(), ts, ik


def _relative(mine, printed):
    printed = np.asarray(printed)
    return np.abs(mine - printed) / np.abs(printed)


def test_ik_reproduces_appendix_f_lemniscate(pera3):
    mono, ts, ik = _coefficients(pera3, Lemniscate(), 0.005)  # the script's t = 0:0.005:15
    rel = _relative(mono, APPENDIX_F["lemniscate"])
    # two printed digits: most coefficients agree to the rounding (5 %), all within 12 %
    assert np.median(rel) < 0.02
    assert np.mean(rel < 0.05) > 0.8
    assert rel.max() < 0.12
    # MATLAB's raw-t QR solve gives coefficients within 2 % of the exact ones here
    ml = polyfit_like_matlab(ts, ik.q[:, 0])
    assert np.median(np.abs(ml - mono[0]) / np.abs(mono[0])) < 0.02


def test_appendix_f_heart_was_sampled_like_the_lemniscate(pera3):
    # The script in Appendix F samples the heart at t = 0:0.1:15, but the printed coefficients
    # come from 3001 samples (0.005 s) like the lemniscate's: 1 % median difference against 10 %.
    fine, _, _ = _coefficients(pera3, Heart(), 0.005)
    coarse, _, _ = _coefficients(pera3, Heart(), 0.1)
    printed = np.asarray(APPENDIX_F["heart"])
    mask = np.abs(printed) > 1e-18  # q2's t^20 coefficient (1.7e-19) is zero by symmetry
    fine_rel = _relative(fine, printed)[mask]
    coarse_rel = _relative(coarse, printed)[mask]
    assert np.median(fine_rel) < 0.02
    assert np.median(coarse_rel) > 0.05


def test_printed_polynomials_cannot_be_evaluated_beyond_the_first_second():
    # two significant digits on coefficients of t^20 = 3e23 at t = 15: the printed
    # polynomials are exact only near t = 0 (their constant terms are q_d(0))
    for name, q0 in (("lemniscate", [0.046, 0.5, 1.4]), ("heart", [0.19, 2.2e-4, 0.71])):
        coef = APPENDIX_F[name]
        np.testing.assert_allclose([evaluate_monomial(c, 0.0) for c in coef], q0)
        assert max(abs(evaluate_monomial(c, 15.0)) for c in coef) > 1e6
