"""Path metrics on hand-made paths whose answers are known in closed form."""

import jax.numpy as jnp
import numpy as np
import pytest

from armctl.analysis import (
    Circle,
    SampledCurve,
    Segment,
    contour_error,
    direction_error_deg,
    final_distance,
    max_abs_torque,
    max_orientation_error_deg,
    max_path_deviation,
    oscillation_band_deg,
    planar_angle,
    planar_angle_error_deg,
    reach_time,
    rotation_angle_deg,
)
from armctl.errors import InputError
from helpers import ALGEBRAIC

#: closed-form answers in float64: agreement to round-off.
EXACT = dict(rtol=ALGEBRAIC, atol=ALGEBRAIC)
#: m: the chord error r (1 - cos(pi/s)) of a 2000-gon of radius 0.18 m, 2e-7 m
CHORD_TOL_M = 3e-7


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_segment_distance():
    seg = Segment([0.0, 0.0], [1.0, 0.0])
    pts = np.array([[0.5, 0.2], [-0.3, 0.4], [1.3, -0.4], [0.7, 0.0]])
    np.testing.assert_allclose(contour_error(pts, seg), [0.2, 0.5, 0.5, 0.0], **EXACT)
    assert float(max_path_deviation(pts, seg)) == pytest.approx(0.5)
    # 3-D points against a planar segment use the first coordinates only
    np.testing.assert_allclose(seg.distance(np.array([[0.5, 0.2, 9.0]])), [0.2], **EXACT)
    # 3-D segment
    seg3 = Segment([0.0, 0.0, 0.0], [0.0, 0.0, 2.0])
    np.testing.assert_allclose(seg3.distance(np.array([[3.0, 4.0, 1.0]])), [5.0], **EXACT)


def test_circle_and_sampled_curve_distance():
    circ = Circle([0.3, -0.3], 0.18)
    ang = np.linspace(0, 2 * np.pi, 40)
    radii = 0.18 + 0.012 * np.sin(3 * ang)  # a path wobbling by up to 1.2 cm
    pts = np.stack([0.3 + radii * np.cos(ang), -0.3 + radii * np.sin(ang)], 1)
    np.testing.assert_allclose(contour_error(pts, circ), np.abs(radii - 0.18), **EXACT)
    # a finely sampled closed polygon of the same circle gives the same answer (chord error
    # r (1 - cos(pi/s)) = 2e-7 m for s = 2000)
    s = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    poly = SampledCurve(np.stack([0.3 + 0.18 * np.cos(s), -0.3 + 0.18 * np.sin(s)], 1), closed=True)
    np.testing.assert_allclose(contour_error(pts, poly), contour_error(pts, circ), atol=CHORD_TOL_M)
    assert float(max_path_deviation(pts, circ)) == pytest.approx(0.012, abs=2e-4)
    with pytest.raises(InputError):
        SampledCurve(np.zeros((1, 2)))


def test_open_sampled_curve_is_a_polyline():
    curve = SampledCurve([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    pts = np.array([[0.5, -0.1], [1.2, 0.5], [0.0, 1.0]])
    np.testing.assert_allclose(curve.distance(pts), [0.1, 0.2, np.hypot(0, 1.0) * 1.0], **EXACT)
    closed = SampledCurve([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], closed=True)
    np.testing.assert_allclose(closed.distance(np.array([[0.0, 1.0]])), [np.sqrt(0.5)], **EXACT)


def test_metrics_take_batches():
    seg = Segment([0.0, 0.0], [1.0, 0.0])
    x = np.linspace(0, 1, 11)
    runs = np.stack([np.stack([x, a * np.sin(np.pi * x)], 1) for a in (0.0, 0.1, 0.3)])
    np.testing.assert_allclose(max_path_deviation(runs, seg), [0.0, 0.1, 0.3], **EXACT)
    np.testing.assert_allclose(final_distance(runs, [1.0, 0.0]), [0.0, 0.0, 0.0], atol=ALGEBRAIC)
    t = np.linspace(0, 1, 11)
    # until t = 0.2: the deviation up to then
    np.testing.assert_allclose(
        max_path_deviation(runs, seg, t, until=0.2),
        0.3 * np.sin(np.pi * 0.2) * np.array([0, 1 / 3, 1]),
        **EXACT,
    )
    with pytest.raises(InputError):
        max_path_deviation(runs, seg, until=0.2)


def test_reach_time_is_a_settling_time():
    t = np.arange(10.0)
    d = np.array([1.0, 0.5, 0.05, 0.2, 0.05, 0.04, 0.03, 0.02, 0.01, 0.0])
    pts = np.stack([d, np.zeros(10)], 1)
    assert float(reach_time(t, pts, [0.0, 0.0], 0.1)) == 4.0  # entered at 2, left at 3, back at 4
    assert float(reach_time(t, pts, [0.0, 0.0], 2.0)) == 0.0
    assert np.isnan(float(reach_time(t, pts + [0.5, 0.0], [0.0, 0.0], 0.1)))
    batch = np.stack([pts, pts + [0.5, 0.0]])
    out = np.asarray(reach_time(t, batch, [0.0, 0.0], 0.1))
    assert out[0] == 4.0 and np.isnan(out[1])


def test_max_abs_torque():
    u = np.array([[1.0, -2.0], [-2.84, 0.5], [0.1, 0.2]])
    assert float(max_abs_torque(u)) == 2.84
    np.testing.assert_allclose(max_abs_torque(u, per_joint=True), [2.84, 2.0])


def test_orientation_errors():
    R = np.stack([_rz(a) for a in (0.0, 0.1, -np.radians(0.2), 3.0)])
    np.testing.assert_allclose(planar_angle(R), [0.0, 0.1, -np.radians(0.2), 3.0], **EXACT)
    np.testing.assert_allclose(
        rotation_angle_deg(R, np.eye(3)), np.degrees([0.0, 0.1, np.radians(0.2), 3.0]), **EXACT
    )
    assert float(max_orientation_error_deg(R[:3], 0.0)) == pytest.approx(np.degrees(0.1))
    assert float(max_orientation_error_deg(R[:3], _rz(0.1))) == pytest.approx(np.degrees(0.1) + 0.2)
    # small angles: robust (arccos of the trace would lose them)
    tiny = _rz(1e-9)
    assert float(rotation_angle_deg(tiny, np.eye(3))) == pytest.approx(np.degrees(1e-9), rel=1e-6)
    # a 3-D rotation about a tilted axis
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    Rt = np.eye(3) + np.sin(0.7) * K + (1 - np.cos(0.7)) * K @ K
    assert float(rotation_angle_deg(Rt, np.eye(3))) == pytest.approx(np.degrees(0.7))
    np.testing.assert_allclose(
        planar_angle_error_deg([np.pi - 0.01], [-np.pi + 0.01]), [-np.degrees(0.02)], **EXACT
    )


def test_direction_error_and_band():
    vbar = np.array([1.0, 1.0])
    ang = np.radians([0.0, 10.0, -20.0, 45.0])
    v = np.stack([np.cos(np.pi / 4 + ang), np.sin(np.pi / 4 + ang)], 1) * 3.0
    np.testing.assert_allclose(direction_error_deg(v, vbar), [0.0, 10.0, -20.0, 45.0], **EXACT)
    np.testing.assert_allclose(
        direction_error_deg(v, vbar, signed=False), [0.0, 10.0, 20.0, 45.0], **EXACT
    )
    v3 = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    np.testing.assert_allclose(
        direction_error_deg(v3, np.array([1.0, 0.0, 0.0])), [0.0, 90.0, 180.0], **EXACT
    )
    with pytest.raises(InputError):
        direction_error_deg(v3, np.array([1.0, 0.0, 0.0]), signed=True)
    t = np.linspace(0, 30, 301)
    theta = 45 * np.exp(-t) + 4.0 * np.sin(3 * t) + 0.5
    lo, hi = oscillation_band_deg(t, theta, after=20.0)
    keep = t >= 20.0
    assert float(lo) == theta[keep].min() and float(hi) == theta[keep].max()
    assert -3.5 <= float(lo) < -3.45 and 4.45 < float(hi) <= 4.5


def test_metrics_accept_jax_arrays():
    seg = Segment(jnp.array([0.0, 0.0]), jnp.array([1.0, 0.0]))
    assert float(max_path_deviation(jnp.array([[0.5, 0.25]]), seg)) == 0.25
