"""Desired velocity fields of 001 section 3.2.2 against their formulas (3.14)-(3.17)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.errors import InputError
from armctl.references import (
    AffineField,
    Circular,
    Rectilinear,
    circle_field,
    ellipse_field,
    rectilinear_field,
    rotation_to_x1,
)
from helpers import ACCUMULATED_ROUNDOFF, ALGEBRAIC, INTEGRATION, ROUNDOFF

#: closed-form expressions evaluated in float64: agreement to round-off.
EXACT = dict(rtol=ALGEBRAIC, atol=ACCUMULATED_ROUNDOFF)


def _pts(seed, n, m, scale=0.3, centre=0.0):
    return centre + scale * np.random.default_rng(seed).standard_normal((n, m))


def _eval(field, pts):
    return np.asarray(jax.jit(jax.vmap(field))(jnp.asarray(pts)))


def test_rectilinear_2d_is_eq_3_14():
    rho = 100.0
    P = _pts(1, 100, 2, 0.05)
    want = np.stack([-np.ones(100), -rho * P[:, 1]], 1) / np.sqrt(1 + rho**2 * P[:, 1:2] ** 2)
    np.testing.assert_allclose(_eval(Rectilinear(rho=rho), P), want, **EXACT)


def test_rectilinear_3d_is_eq_3_16():
    rho = 30.0
    P = _pts(2, 100, 3, 0.05)
    r2 = P[:, 1] ** 2 + P[:, 2] ** 2
    want = (
        np.stack([-np.ones(100), -rho * P[:, 1], -rho * P[:, 2]], 1)
        / np.sqrt(1 + rho**2 * r2)[:, None]
    )
    np.testing.assert_allclose(_eval(Rectilinear(rho=rho, ndim=3), P), want, **EXACT)


def test_rectilinear_field_is_eq_3_15():
    """vbar(x) = R^T(theta) Vbar(R(theta) (x - xbar) / |x0 - xbar|), theta = angle(x0 - xbar)."""
    x0, xbar, rho = np.array([0.21, -0.32]), np.array([0.39, 0.204]), 100.0
    d = x0 - xbar
    L, th = np.linalg.norm(d), np.arctan2(d[1], d[0])
    R = np.array([[np.cos(th), np.sin(th)], [-np.sin(th), np.cos(th)]])
    np.testing.assert_allclose(R @ d / L, [1.0, 0.0], atol=ROUNDOFF)  # x0 maps to (1, 0)
    np.testing.assert_allclose(rotation_to_x1(d), R, **EXACT)
    base = Rectilinear(rho=rho)
    P = _pts(3, 100, 2, 0.2, (x0 + xbar) / 2)
    want = _eval(base, (P - xbar) @ R.T / L) @ R
    field = rectilinear_field(x0, xbar, rho)
    np.testing.assert_allclose(_eval(field, P), want, **EXACT)
    # unit speed; on the line it points from x0 to xbar; off the line it turns back to it
    V = _eval(field, P)
    np.testing.assert_allclose(np.linalg.norm(V, axis=1), 1.0, **EXACT)
    u = -d / L
    np.testing.assert_allclose(_eval(field, [x0, xbar, 0.5 * (x0 + xbar)]), [u, u, u], **EXACT)
    n = np.array([-u[1], u[0]])  # the line's normal
    off = _eval(field, [0.5 * (x0 + xbar) + 0.02 * n, 0.5 * (x0 + xbar) - 0.02 * n])
    assert off[0] @ n < -0.9 and off[1] @ n > 0.9  # rho |offset| / L = 3.6: mostly across


def test_rectilinear_field_is_a_projection_in_any_dimension():
    """(3.15) = -(u + rho d_perp) / sqrt(1 + rho^2 |d_perp|^2), d = (x - xbar)/L, for 2-D and 3-D."""
    rng = np.random.default_rng(4)
    for m in (2, 3):
        for _ in range(3):
            x0, xbar, rho = rng.standard_normal(m), rng.standard_normal(m), 20.0
            L = np.linalg.norm(x0 - xbar)
            u = (x0 - xbar) / L
            P = _pts(5, 50, m, 0.5, xbar)
            D = (P - xbar) / L
            perp = D - (D @ u)[:, None] * u
            want = -(u + rho * perp) / np.sqrt(1 + rho**2 * np.sum(perp**2, 1))[:, None]
            np.testing.assert_allclose(
                _eval(rectilinear_field(x0, xbar, rho), P), want, rtol=ALGEBRAIC, atol=ALGEBRAIC
            )


@pytest.mark.parametrize("m", [2, 3, 4])
def test_rotation_to_x1_is_a_rotation(m):
    rng = np.random.default_rng(6)
    vecs = [rng.standard_normal(m) for _ in range(10)] + [
        -np.eye(m)[0],
        np.eye(m)[0],
        -3.0 * np.eye(m)[0],
    ]
    for v in vecs:
        R = np.asarray(rotation_to_x1(jnp.asarray(v)))
        np.testing.assert_allclose(R @ R.T, np.eye(m), atol=ALGEBRAIC)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=ALGEBRAIC)
        np.testing.assert_allclose(R @ (v / np.linalg.norm(v)), np.eye(m)[0], atol=ALGEBRAIC)


def test_circular_field_is_eq_3_17():
    r, a, b = 0.18, 100.0, 5.0
    field = Circular(radius=r, alpha=a, beta=b)
    P = _pts(7, 100, 2, 0.3)
    nrm = np.linalg.norm(P, axis=1)
    want = np.stack(
        [-b * P[:, 1] - a * P[:, 0] * (1 - r / nrm), b * P[:, 0] - a * P[:, 1] * (1 - r / nrm)], 1
    )
    np.testing.assert_allclose(_eval(field, P), want, **EXACT)
    assert np.all(np.asarray(field(jnp.zeros(2))) == 0.0)  # Vbar = 0 at the centre
    # on the circle: tangential, counter-clockwise for beta > 0, speed beta r
    ang = np.linspace(0, 2 * np.pi, 13)
    on = r * np.stack([np.cos(ang), np.sin(ang)], 1)
    V = _eval(field, on)
    np.testing.assert_allclose(np.sum(V * on, 1), 0.0, atol=ACCUMULATED_ROUNDOFF)
    np.testing.assert_allclose(on[:, 0] * V[:, 1] - on[:, 1] * V[:, 0], b * r**2, **EXACT)
    # inside it pushes out, outside it pulls in
    assert (
        np.asarray(field(jnp.array([0.1, 0.0])))[0]
        > 0
        > np.asarray(field(jnp.array([0.3, 0.0])))[0]
    )


def test_circle_field_is_translated():
    c = np.array([0.2965, -0.2995])
    P = _pts(8, 50, 2, 0.2, c)
    np.testing.assert_allclose(
        _eval(circle_field(c, 0.18, 100.0, 5.0), P),
        _eval(Circular(radius=0.18, alpha=100.0, beta=5.0), P - c),
        **EXACT,
    )


def test_ellipse_field_reduces_to_the_circle_and_is_tangent_to_its_ellipse():
    c = np.array([0.4, -0.1])
    P = _pts(9, 50, 2, 0.2, c)
    np.testing.assert_allclose(
        _eval(ellipse_field(c, (0.18, 0.18), 100.0, 5.0, angle=0.7), P),
        _eval(circle_field(c, 0.18, 100.0, 5.0), P),
        **EXACT,
    )
    a, b, phi = 0.2, 0.08, 0.5
    field = ellipse_field(c, (a, b), 100.0, 5.0, angle=phi)
    curve = np.asarray(field.curve(60))
    # the curve is the ellipse ((x'/a)^2 + (y'/b)^2 = 1 in its own axes)
    Rm = np.array([[np.cos(phi), np.sin(phi)], [-np.sin(phi), np.cos(phi)]])
    loc = (curve - c) @ Rm.T
    np.testing.assert_allclose((loc[:, 0] / a) ** 2 + (loc[:, 1] / b) ** 2, 1.0, **EXACT)
    # and the field is tangent to it there (normal of the ellipse: grad of the implicit form)
    grad = np.stack([2 * loc[:, 0] / a**2, 2 * loc[:, 1] / b**2], 1) @ Rm
    V = _eval(field, curve)
    np.testing.assert_allclose(np.sum(V * grad, 1), 0.0, atol=ALGEBRAIC)


def test_affine_field_maps_integral_curves():
    """Following the ellipse field from a point on the ellipse stays on it (RK4 flow)."""
    c, a, b = np.array([0.0, 0.0]), 0.3, 0.1
    field = ellipse_field(c, (a, b), 50.0, 2.0)

    @jax.jit
    def flow(x):
        h = 1e-3

        def step(x, _):
            k1 = field(x)
            k2 = field(x + h / 2 * k1)
            k3 = field(x + h / 2 * k2)
            k4 = field(x + h * k3)
            return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), x

        return jax.lax.scan(step, x, None, length=3500)[1]

    xs = np.asarray(flow(jnp.array([a, 0.0])))
    np.testing.assert_allclose((xs[:, 0] / a) ** 2 + (xs[:, 1] / b) ** 2, 1.0, atol=INTEGRATION)
    ang = np.unwrap(np.arctan2(xs[:, 1] / b, xs[:, 0] / a))
    assert ang[-1] > 2 * np.pi  # it went round (counter-clockwise, beta = 2 rad/s for 3.5 s)


def test_curves_of_the_fields():
    x0, xbar = np.array([0.21, -0.32]), np.array([0.39, 0.204])
    line = np.asarray(rectilinear_field(x0, xbar, 100.0).curve(11))
    np.testing.assert_allclose(line[0], x0, **EXACT)
    np.testing.assert_allclose(line[-1], xbar, **EXACT)
    np.testing.assert_allclose(np.diff(line, axis=0), (xbar - x0) / 10 * np.ones((10, 1)), **EXACT)
    circ = np.asarray(circle_field((1.0, 2.0), 0.5, 10.0, -1.0).curve(50))
    np.testing.assert_allclose(np.linalg.norm(circ - [1.0, 2.0], axis=1), 0.5, **EXACT)
    # beta < 0: clockwise
    assert (circ[1, 0] - 1.0) * (circ[1, 1] - 2.0) < 0 or circ[1, 1] < 2.0


def test_bad_fields_are_refused():
    with pytest.raises(InputError):
        rectilinear_field([0.0, 0.0], [0.0, 0.0], 100.0)
    with pytest.raises(InputError):
        rectilinear_field([0.0, 0.0], [1.0, 0.0, 0.0], 100.0)
    with pytest.raises(InputError):
        Rectilinear(rho=-1.0)
    with pytest.raises(InputError):
        AffineField(Circular(radius=1.0, alpha=1.0, beta=1.0), np.eye(3), np.zeros(3))
    with pytest.raises(InputError):
        ellipse_field((0.0, 0.0), (0.2, 0.0), 1.0, 1.0)


def test_quiver_helper_writes_a_png(tmp_path):
    from armctl.plotting import plot_field, save_paths_over_field

    field = rectilinear_field((0.21, -0.32), (0.39, 0.204), 100.0)
    path = (
        np.linspace([0.21, -0.32], [0.39, 0.204], 50)
        + 0.01 * np.sin(np.linspace(0, 3, 50))[:, None]
    )
    out = save_paths_over_field(
        tmp_path / "f.png", field, [path], labels=["run"], target=(0.39, 0.204)
    )
    assert out.exists() and out.stat().st_size > 1000
    ax = plot_field(circle_field((0.3, -0.3), 0.18, 100.0, 5.0), (0.0, 0.6), (-0.6, 0.0), n=9)
    assert len(ax.collections) >= 1  # the quiver
    # a 3-D (pose) field is drawn on its slice through the target
    pose = rectilinear_field((0.475, -0.095, 0.0), (0.0475, 0.3, 0.0), 100.0)
    assert save_paths_over_field(tmp_path / "p.png", pose, [np.zeros((3, 3))]).exists()
