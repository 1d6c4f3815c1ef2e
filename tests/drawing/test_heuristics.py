"""The thesis's drawing-enhancement update rules on crafted inputs: (5.25)-(5.30) (force
heuristic) and (5.48)-(5.50) (error heuristic), the limits (5.30)-(5.32), and the
force regulator's update."""

import jax.numpy as jnp
import numpy as np
import pytest

from armctl.drawing import (
    THESIS_LIMITS,
    ForceControlParams,
    ForceState,
    HeuristicParams,
    HeuristicState,
    calibration_means,
    force_deviation,
    force_step,
    heuristic_step,
    limits_at,
    normal_displacement,
    sma_push,
    sma_value,
    update_compensation,
)
from armctl.errors import InputError
from armctl.robots import get_robot
from helpers import ROUNDOFF

STEP = 0.002  # (5.29)
#: a forward difference of step 1e-6 rad: its truncation h |f''| / 2 on links of 0.3 m
FORWARD_FD_TOL = 1e-5


def test_5_25_means_and_5_26_total_deviation():
    readings = np.array([[500.0, 480.0], [504.0, 470.0], [496.0, 490.0]])
    mu = calibration_means(readings.sum(axis=0), len(readings))
    np.testing.assert_allclose(mu, [500.0, 480.0])
    assert float(force_deviation(jnp.asarray([510.0, 470.0]), mu)) == 20.0  # |10| + |-10|
    assert float(force_deviation(mu, mu)) == 0.0
    np.testing.assert_array_equal(calibration_means(jnp.zeros(2), 0.0), [0.0, 0.0])


def test_5_27_simple_moving_average_over_the_last_m_samples():
    M = 4
    buf, filled = jnp.zeros(M), jnp.asarray(0)
    values = [4.0, 8.0, 12.0, 16.0, 20.0, 24.0]
    out = []
    for e in values:
        buf, filled = sma_push(buf, filled, e)
        out.append(float(sma_value(buf)))
    # the first M averages count the zeros before the first sample (a zeroed ring buffer)
    assert out == pytest.approx([1.0, 3.0, 6.0, 10.0, 14.0, 18.0])
    assert int(filled) == 6


@pytest.mark.parametrize(
    ("c", "signal", "expected"),
    [
        (0.0, 901.0, STEP),  # above l1: one step up
        (0.010, 901.0, 0.012),
        (0.010, 700.0, 0.010),  # between the limits: unchanged
        (0.010, 499.0, 0.008),  # below l2 with c > 0: one step down
        (0.0, 499.0, 0.0),  # below l2 at c = 0: stays (never negative)
        (3 * STEP - 2 * STEP, 100.0, 0.0),  # float sum of steps lands on 0, not -0.002
    ],
)
def test_5_29_compensation_update(c, signal, expected):
    got = float(update_compensation(jnp.asarray(c), jnp.asarray(signal), 900.0, 500.0, STEP))
    assert got == pytest.approx(expected, abs=ROUNDOFF)


def test_5_29_with_5_28_never_goes_negative_from_a_long_quiet_stretch():
    c = jnp.asarray(0.0)
    for signal in [1000.0] * 3 + [0.0] * 10:
        c = update_compensation(c, jnp.asarray(signal), 800.0, 500.0, STEP)
    assert float(c) == pytest.approx(0.0, abs=ROUNDOFF)


def test_limits_5_30_to_5_32_and_5_50():
    l1, l2 = limits_at(THESIS_LIMITS["heart"], 20.0)
    assert (float(l1), float(l2)) == pytest.approx((3.3 * 20 + 750, 3.3 * 20 + 450))
    l1, l2 = limits_at(THESIS_LIMITS["lemniscate"], 33.0)
    assert (float(l1), float(l2)) == (800.0, 500.0)
    l1, l2 = limits_at(THESIS_LIMITS["circle"], 20.0)
    assert (float(l1), float(l2)) == pytest.approx((4.7 * 20 + 906, 4.7 * 20 + 606))
    # as printed, (5.30) puts the upper limit below the lower one, both negative
    l1, l2 = limits_at(THESIS_LIMITS["circle-as-printed"], 20.0)
    assert float(l1) < float(l2) < 0
    l1, l2 = limits_at(THESIS_LIMITS["error"], 20.0)
    assert (float(l1), float(l2)) == (0.1, 0.05)
    for name in ("circle", "lemniscate", "heart"):
        a, b = limits_at(THESIS_LIMITS[name], 27.0)
        assert float(a) - float(b) == pytest.approx(300.0)  # every sensible pair is 300 apart


def test_force_heuristic_calibrates_then_compensates():
    p = HeuristicParams(
        kind="force",
        limits=(0.0, 50.0, 0.0, 20.0),
        window=2,
        calibrate=(0.0, 1.0),
        start=1.0,
        time_offset=0.0,
    )
    s = HeuristicState.zeros(2)
    q_err = jnp.zeros(3)
    for t in (0.0, 0.5):  # calibration: readings average to (100, 200)
        s, sig, _ = heuristic_step(
            p, s, t, jnp.asarray([100.0 + 10 * (t - 0.25) * 4, 200.0]), q_err
        )
        assert float(sig) == 0.0 and float(s.c) == 0.0
    np.testing.assert_allclose(calibration_means(s.sums, s.count), [100.0, 200.0])
    s, sig, e = heuristic_step(p, s, 1.0, jnp.asarray([160.0, 260.0]), q_err)  # e = 120
    assert float(e) == 120.0 and float(sig) == 60.0 and float(s.c) == pytest.approx(STEP)
    s, sig, e = heuristic_step(p, s, 1.005, jnp.asarray([100.0, 200.0]), q_err)  # e = 0
    assert float(sig) == 60.0 and float(s.c) == pytest.approx(2 * STEP)  # SMA still above l1
    s, sig, e = heuristic_step(p, s, 1.010, jnp.asarray([100.0, 200.0]), q_err)
    assert float(sig) == 0.0 and float(s.c) == pytest.approx(STEP)  # below l2: back down


def test_error_heuristic_5_48_to_5_50_uses_the_squared_joint_error():
    p = HeuristicParams(
        kind="error", limits=THESIS_LIMITS["error"], calibrate=(0.0, 0.0), start=0.0
    )
    s = HeuristicState.zeros(p.window)
    readings = jnp.asarray([1e4, -1e4])  # ignored by the error heuristic
    s, sig, _ = heuristic_step(p, s, 1.0, readings, jnp.asarray([0.3, 0.1, 0.0, 0.0, 0.0]))
    assert float(sig) == pytest.approx(0.1)  # 0.09 + 0.01, not above l1 = 0.1
    assert float(s.c) == 0.0
    s, sig, _ = heuristic_step(p, s, 1.005, readings, jnp.asarray([0.3, 0.2, 0.0, 0.0, 0.0]))
    assert float(s.c) == pytest.approx(STEP)  # 0.13 > 0.1
    s, sig, _ = heuristic_step(p, s, 1.010, readings, jnp.asarray([0.1, 0.0, 0.0, 0.0, 0.0]))
    assert float(s.c) == pytest.approx(0.0, abs=ROUNDOFF)  # 0.01 < 0.05


def test_heuristic_waits_for_its_start():
    p = HeuristicParams(kind="error", limits=(0.0, 0.0, 0.0, -1.0), calibrate=(0.0, 0.0), start=2.0)
    s = HeuristicState.zeros(p.window)
    s, _, _ = heuristic_step(p, s, 1.0, jnp.zeros(2), jnp.ones(3))
    assert float(s.c) == 0.0
    s, _, _ = heuristic_step(p, s, 2.0, jnp.zeros(2), jnp.ones(3))
    assert float(s.c) == pytest.approx(STEP)


def test_heuristic_settings_are_validated():
    with pytest.raises(InputError, match="kind"):
        HeuristicParams(kind="pressure")
    with pytest.raises(InputError, match="limits"):
        HeuristicParams(limits=(1.0, 2.0))


def test_force_regulator_integrates_saturates_and_waits():
    p = ForceControlParams(
        target=1.0, gain=0.02, max_rate=0.01, max_offset=0.003, filter_tau=0.0, start=1.0
    )
    s = ForceState.zeros()
    s = force_step(p, s, 0.5, 0.0, 0.005)
    assert float(s.s) == 0.0  # before start
    s = force_step(p, s, 1.0, 0.5, 0.005)  # error 0.5 N -> 0.01 m/s (at the cap)
    assert float(s.s) == pytest.approx(0.005 * 0.01)
    s = force_step(p, s, 1.005, 0.8, 0.005)  # error 0.2 N -> 0.004 m/s
    assert float(s.rate) == pytest.approx(0.004)
    for k in range(200):  # no contact: approaches, then stops at max_offset
        s = force_step(p, s, 1.01 + 0.005 * k, 0.0, 0.005)
    assert float(s.s) == pytest.approx(0.003)
    for k in range(400):  # pressed hard: backs off, at most max_rate
        s = force_step(p, s, 2.1 + 0.005 * k, 30.0, 0.005)
        assert abs(float(s.rate)) <= 0.01 + 1e-12
    assert float(s.s) == pytest.approx(-0.003)


def test_force_filter_is_first_order():
    p = ForceControlParams(filter_tau=0.02, start=100.0)
    s = ForceState.zeros()
    for _ in range(4):  # 20 ms of a 1 N step: about 1 - exp(-1)
        s = force_step(p, s, 0.0, 1.0, 0.005)
    assert 0.55 < float(s.force) < 0.7


@pytest.mark.parametrize("name", ["pera3", "pera5"])
def test_normal_displacement_moves_the_marker_along_the_normal_only(name):
    robot = get_robot(name)
    q = jnp.asarray([0.02, 0.3, 1.4, 0.2, -0.3][: robot.n])
    n = jnp.asarray([1.0, 0.0, 0.0])
    axis = jnp.asarray([1.0, 0.0, 0.0])
    dq = normal_displacement(robot, q, n, axis)
    eps = 1e-6
    T0, T1 = robot.tool_frame(q), robot.tool_frame(q + eps * dq)
    np.testing.assert_allclose((T1[:3, 3] - T0[:3, 3]) / eps, n, atol=FORWARD_FD_TOL)
    if robot.n > 3:  # the marker's direction does not turn
        np.testing.assert_allclose(
            (T1[:3, :3] @ axis - T0[:3, :3] @ axis) / eps, 0.0, atol=FORWARD_FD_TOL
        )
