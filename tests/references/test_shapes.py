"""Cartesian shapes on a canvas plane: the thesis's formulas (000 eq 5.3-5.5, 5.19, 5.22),
closure, the plane's frame, and the user curves (polygon, parametric)."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.errors import InputError, UnknownNameError
from armctl.references import (
    CanvasFrame,
    Circle,
    Heart,
    Lemniscate,
    ParametricShape,
    PolylineShape,
    thesis_shape,
)
from armctl.references._shapes import THESIS_PLANE_X
from helpers import ALGEBRAIC, printed, rounded

TIMES = np.linspace(0.0, 15.0, 37)


def test_thesis_plane_is_sqrt_l2_squared_minus_r_squared():
    assert THESIS_PLANE_X == pytest.approx(math.sqrt(0.48**2 - 0.2**2))  # (5.3): "x ~ 0.44"
    assert THESIS_PLANE_X == pytest.approx(0.4363, abs=printed(4))


def test_circle_is_5_3_to_5_5():
    c = Circle()
    w = 2 * math.pi / 15
    p = np.asarray(c.positions(TIMES))
    np.testing.assert_allclose(p[:, 0], THESIS_PLANE_X, atol=ALGEBRAIC)
    np.testing.assert_allclose(p[:, 1], 0.2 * np.sin(w * TIMES), atol=ALGEBRAIC)
    np.testing.assert_allclose(p[:, 2], -0.32 - 0.2 * np.cos(w * TIMES), atol=ALGEBRAIC)


def test_lemniscate_is_5_19_with_appendix_f_centre():
    s = Lemniscate()
    w = 2 * math.pi / 15
    sn, cs = np.sin(w * TIMES), np.cos(w * TIMES)
    p = np.asarray(s.positions(TIMES))
    np.testing.assert_allclose(p[:, 1], 0.16 * math.sqrt(2) * cs / (sn**2 + 1), atol=ALGEBRAIC)
    np.testing.assert_allclose(
        p[:, 2], -0.36 + 0.2 * math.sqrt(2) * sn * cs / (sn**2 + 1), atol=ALGEBRAIC
    )
    # (5.19)'s rounded form: 0.23 cos / (sin^2 + 1)
    assert float(p[0, 1]) == pytest.approx(0.23, abs=rounded(2))


def test_heart_is_5_22_shifted_to_its_tip_like_appendix_f():
    h = Heart()
    a = 1 / 80
    x = 2 * math.pi / 15 * (TIMES - 7.5)
    p = np.asarray(h.positions(TIMES))
    np.testing.assert_allclose(p[:, 1], 16 * a * np.sin(x) ** 3, atol=ALGEBRAIC)
    z = a * (13 * np.cos(x) - 5 * np.cos(2 * x) - 2 * np.cos(3 * x) - np.cos(4 * x)) - 0.4
    np.testing.assert_allclose(p[:, 2], z, atol=ALGEBRAIC)
    assert float(p[0, 2]) == pytest.approx(-0.4 - 17 / 80)  # the bottom tip, where (5.24) starts
    unshifted = Heart(shift=0.0)
    assert float(unshifted.position(0.0)[2]) == pytest.approx(-0.4 + 5 / 80)  # the cleft


@pytest.mark.parametrize(
    "shape", [Circle(), Lemniscate(), Heart()], ids=["circle", "lemniscate", "heart"]
)
def test_shapes_close_and_lie_on_their_plane(shape):
    a, b = shape.point(0.0), shape.point(shape.period)
    np.testing.assert_allclose(a, b, atol=ALGEBRAIC)
    uvw = np.asarray(shape.canvas.to_canvas(shape.positions(TIMES)))
    np.testing.assert_allclose(uvw[:, 2], 0.0, atol=ALGEBRAIC)
    np.testing.assert_allclose(
        uvw[:, :2], np.asarray(jax.vmap(shape.point)(jnp.asarray(TIMES))), atol=ALGEBRAIC
    )


def test_canvas_frame_is_right_handed_and_round_trips():
    f = CanvasFrame(origin=(0.4, 0.1, -0.2), normal=(1.0, 0.2, 0.1), u_axis=(0.0, 1.0, 0.0))
    R = np.stack([np.asarray(f.u_axis), np.asarray(f.v_axis), np.asarray(f.normal)])
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=ALGEBRAIC)
    assert np.linalg.det(R) == pytest.approx(1.0)
    uv = jnp.asarray([[0.05, -0.02], [0.0, 0.3]])
    back = f.to_canvas(f.to_world(uv, w=jnp.asarray([0.01, -0.003])))
    np.testing.assert_allclose(back, [[0.05, -0.02, 0.01], [0.0, 0.3, -0.003]], atol=ALGEBRAIC)
    moved = f.shifted(0.004)
    assert float(moved.to_canvas(f.origin)[2]) == pytest.approx(-0.004)


def test_canvas_frame_default_axes_are_the_thesis_y_z_view():
    f = CanvasFrame()
    np.testing.assert_allclose(f.u_axis, [0, 1, 0])
    np.testing.assert_allclose(f.v_axis, [0, 0, 1])
    np.testing.assert_allclose(f.normal, [1, 0, 0])


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"normal": (0, 0, 0)}, "zero vector"),
        ({"normal": (1, 0, 0), "u_axis": (2, 0, 0)}, "parallel to the normal"),
        ({"origin": (0, 1)}, "3 finite numbers"),
    ],
)
def test_canvas_frame_refuses_a_degenerate_plane(kwargs, needle):
    with pytest.raises(InputError, match=needle):
        CanvasFrame(**kwargs)


def test_polyline_runs_at_constant_speed_through_its_vertices():
    sq = PolylineShape([[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]], period=4.0)
    ts = np.arange(0, 4.0, 0.5)
    p = np.asarray(jax.vmap(sq.point)(jnp.asarray(ts)))
    np.testing.assert_allclose(p[::2], [[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1]], atol=ALGEBRAIC)
    np.testing.assert_allclose(
        p[1::2], [[0.05, 0], [0.1, 0.05], [0.05, 0.1], [0, 0.05]], atol=ALGEBRAIC
    )
    assert sq.length() == pytest.approx(0.4, rel=ALGEBRAIC)


@pytest.mark.parametrize(
    ("points", "needle"),
    [
        ([[0, 0], [1, 1]], "at least 3 points"),
        ([[0, 0], [0, 0], [1, 0]], "coincide"),
        ([[0, 0, 0]] * 3, "at least 3"),
    ],
)
def test_polyline_refuses_bad_points(points, needle):
    with pytest.raises(InputError, match=needle):
        PolylineShape(points)


def test_parametric_shape_evaluates_safe_expressions_and_must_close():
    s = ParametricShape(
        u_expr="0.1*cos(2*pi*t/10)", v_expr="-0.3 + 0.05*sin(2*pi*t/10)", period=10.0
    )
    np.testing.assert_allclose(s.point(2.5), [0.0, -0.25], atol=ALGEBRAIC)
    with pytest.raises(InputError, match="does not close"):
        ParametricShape(u_expr="0.01*t", v_expr="0", period=10.0)
    with pytest.raises(InputError, match="unknown name"):
        ParametricShape(u_expr="x", v_expr="0", period=10.0)
    with pytest.raises(InputError, match="period"):
        Circle(period=-1.0)


def test_thesis_shape_names():
    assert isinstance(thesis_shape("heart"), Heart)
    with pytest.raises(UnknownNameError, match="did you mean 'heart'"):
        thesis_shape("hearts")
