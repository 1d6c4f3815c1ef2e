"""Drawing metrics on crafted drawings: coverage within a tolerance, Chamfer distance, force."""

import math

import numpy as np
import pytest

from armctl.contact import Ink
from armctl.drawing import chamfer, coverage, drawing_metrics


def circle(n, r=0.1, phase=0.0):
    a = phase + np.linspace(0, 2 * math.pi, n, endpoint=False)
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


def test_full_and_half_coverage():
    curve = circle(2000)
    assert coverage(curve, circle(500)) == 1.0
    half = circle(500)[:250]  # the upper half
    assert coverage(curve, half) == pytest.approx(0.5, abs=0.01)
    assert coverage(curve, np.zeros((0, 2))) == 0.0


def test_coverage_tolerance_and_chamfer_of_an_offset_curve():
    curve = circle(2000)
    bigger = circle(800, r=0.102)  # 2 mm outside everywhere
    assert coverage(curve, bigger, tol=3e-3) == 1.0
    assert coverage(curve, bigger, tol=1e-3) == 0.0
    m = drawing_metrics(
        Ink(t=np.zeros(800), uv=circle(800, r=0.105), force=np.ones(800), inked=np.ones(800, bool)),
        curve,
    )
    assert m["coverage"] == 0.0 and m["coverage_loose"] == 1.0  # drawn, 5 mm off
    sym, a, b = chamfer(curve, bigger)
    assert a == pytest.approx(2e-3, rel=1e-2) and b == pytest.approx(2e-3, rel=1e-2)
    assert sym == pytest.approx(2e-3, rel=1e-2)


def test_chamfer_sees_a_missing_half_one_sided():
    curve = circle(2000)
    sym, ink_to_curve, curve_to_ink = chamfer(curve, circle(500)[:250])
    assert ink_to_curve < 1e-4  # what is drawn is on the shape
    assert curve_to_ink > 0.03  # but half the shape is far from any ink
    assert all(math.isnan(x) for x in chamfer(curve, np.zeros((0, 2))))


def test_drawing_metrics_force_statistics():
    uv = circle(8)
    force = np.array([0.0, 0.0, 1.0, 2.0, 3.0, 0.1, 0.0, 2.0])
    ink = Ink(t=np.arange(8) * 0.1, uv=uv, force=force, inked=force > 0.2)
    m = drawing_metrics(ink, circle(2000), desired_uv=uv)
    f = force[force > 0]
    assert m["force_mean_n"] == pytest.approx(f.mean())
    assert m["force_std_n"] == pytest.approx(f.std())
    assert m["force_max_n"] == 3.0
    assert m["contact_fraction"] == pytest.approx(5 / 8)
    assert m["inked_fraction"] == pytest.approx(4 / 8)
    assert m["max_tracking_error_m"] == 0.0


def test_time_to_draw_is_when_the_shape_is_covered():
    """Ink laid along the circle at constant speed from t = 2 s to 12 s covers 95 % of it
    (within 1 cm) about 0.95 of the way round; ink over half of it never does."""
    from armctl.drawing import time_to_draw

    curve = circle(2000)
    n = 1000
    t = np.linspace(2.0, 12.0, n)
    ink = Ink(t=t, uv=circle(n), force=np.ones(n), inked=np.ones(n, dtype=bool))
    # a point is drawn when ink within 1 cm arrives: 1 cm of arc (0.1 m radius) early, and
    # the last 1 cm of the circle is drawn by the first ink
    lead = 0.01 / (2 * math.pi * 0.1) * 10.0
    assert time_to_draw(ink, curve, 2.0) == pytest.approx(0.95 * 10.0 - 2 * lead, abs=0.05)
    half = Ink(t=t[: n // 2], uv=circle(n)[: n // 2], force=np.ones(n // 2),
               inked=np.ones(n // 2, dtype=bool))  # fmt: skip
    assert math.isnan(time_to_draw(half, curve, 2.0))
