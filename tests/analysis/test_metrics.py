"""Metrics on hand-made trajectories whose answers are known in closed form."""

import json
import math

import jax.numpy as jnp
import numpy as np
import pytest

from armctl.analysis import (
    excursion,
    integral_abs_input,
    lyapunov_max_increase,
    lyapunov_nonincreasing,
    max_abs_error,
    max_abs_input,
    mean_abs_error,
    overshoot,
    overshoot_time,
    settle_time,
    summary,
    window_label,
)
from armctl.errors import InputError
from armctl.sim import Trajectory
from helpers import ALGEBRAIC, ROUNDOFF

#: Sums of a few dozen float64 terms: exact answers agree to round-off.
EXACT = dict(rtol=ALGEBRAIC, atol=ALGEBRAIC)
APPROX_EXACT = dict(rel=ALGEBRAIC, abs=ALGEBRAIC)  # the same for pytest.approx


def make_traj(t, q, q_ref=None, u=None, lyapunov=None) -> Trajectory:
    """A Trajectory with the given arrays and zeros (NaN for V) everywhere else."""
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float).reshape(len(t), -1)
    k, n = q.shape
    z = np.zeros((k, n))
    return Trajectory(
        t=jnp.asarray(t),
        q=jnp.asarray(q),
        qd=jnp.asarray(z),
        p=jnp.asarray(z),
        P=jnp.asarray(z),
        u=jnp.asarray(z if u is None else np.asarray(u, dtype=float).reshape(k, n)),
        u_applied=jnp.asarray(z if u is None else np.asarray(u, dtype=float).reshape(k, n)),
        x_c=jnp.zeros((k, 0)),
        q_ref=jnp.asarray(z if q_ref is None else np.asarray(q_ref, dtype=float).reshape(k, n)),
        qd_ref=jnp.asarray(z),
        qdd_ref=jnp.asarray(z),
        ee=jnp.zeros((k, 3)),
        ee_rotation=jnp.zeros((k, 3, 3)),
        energy=jnp.zeros(k),
        lyapunov=jnp.asarray(np.full(k, np.nan) if lyapunov is None else lyapunov),
        power=jnp.zeros(k),
        work_checks=jnp.zeros((k, 0)),
        diverged_at=jnp.asarray(np.nan),
    )


T = np.arange(0.0, 10.0 + 1e-9, 0.5)  # 21 samples, 0 ... 10 s


@pytest.fixture
def ramp():
    """Joint 1: e = 1 - 0.1 t (linear to 0 at 10 s); joint 2: e = -0.2 (constant)."""
    q = np.stack([1.0 - 0.1 * T, np.full_like(T, 0.3)], axis=1)
    q_ref = np.stack([np.zeros_like(T), np.full_like(T, 0.5)], axis=1)
    return make_traj(T, q, q_ref)


def test_max_abs_error_windows(ramp):
    np.testing.assert_allclose(max_abs_error(ramp), [1.0, 0.2], **EXACT)
    np.testing.assert_allclose(max_abs_error(ramp, 1.0), [0.9, 0.2], **EXACT)
    np.testing.assert_allclose(max_abs_error(ramp, 2.0, 4.0), [0.8, 0.2], **EXACT)


def test_mean_abs_error_is_the_time_average(ramp):
    # trapezoid rule is exact for a linear error: mean of 1 - 0.1 t over [0, 10] is 0.5
    np.testing.assert_allclose(mean_abs_error(ramp), [0.5, 0.2], **EXACT)
    np.testing.assert_allclose(mean_abs_error(ramp, 2.0, 4.0), [0.7, 0.2], **EXACT)
    np.testing.assert_allclose(mean_abs_error(ramp, 5.0, 5.0), [0.5, 0.2], **EXACT)


def test_uneven_samples_are_weighted_by_time():
    t = [0.0, 1.0, 1.1, 10.0]
    q = [1.0, 1.0, 0.0, 0.0]  # |e| = 1 until 1 s, a 0.1 s ramp, 0 after
    np.testing.assert_allclose(mean_abs_error(make_traj(t, q)), [1.05 / 10.0], **EXACT)


def test_empty_window_is_nan_and_bad_window_refused(ramp):
    assert np.all(np.isnan(max_abs_error(ramp, 11.0)))
    assert np.all(np.isnan(mean_abs_error(ramp, 11.0)))
    with pytest.raises(InputError):
        max_abs_error(ramp, 5.0, 4.0)


def test_window_label():
    assert window_label(1.0, None) == "[1, T]"
    assert window_label(0.5, 2.0) == "[0.5, 2]"


def test_settle_time(ramp):
    # |1 - 0.1 t| <= 0.05 from t = 9.5 s on; joint 2 stays 0.2 away: never settles
    assert settle_time(ramp, band=0.05, joints=[0]) == pytest.approx(9.5, abs=ALGEBRAIC)
    assert math.isnan(settle_time(ramp, band=0.05))
    assert settle_time(ramp, band=0.25, joints=[1]) == 0.0  # inside from the start
    with pytest.raises(InputError):
        settle_time(ramp, band=0.0)


def test_settle_time_is_the_last_entry_into_the_band():
    t = np.arange(6.0)
    e = [1.0, 0.0, 0.5, 0.0, 0.005, 0.0]  # in at 1 s, out at 2 s, in for good from 3 s
    assert settle_time(make_traj(t, e), band=0.01) == 3.0
    assert math.isnan(settle_time(make_traj(t, [0, 0, 0, 0, 0, 1.0]), band=0.01))


def test_overshoot_definition():
    t = np.arange(8.0)
    e = np.array([-1.0, -0.5, 0.0, 0.3, 0.1, -0.05, 0.02, 0.0])  # reaches the ref at t = 2
    start_on_ref = np.array([0.0, 0.1, -0.1, 0.0, 0.0, 0.0, 0.0, 0.0])
    never = np.array([2.0, 1.5, 1.0, 0.8, 0.5, 0.4, 0.3, 0.2])  # approaches, never crosses
    traj = make_traj(t, np.stack([e, start_on_ref, never], axis=1))
    out = overshoot(traj)
    assert out[0] == pytest.approx(0.3, abs=ROUNDOFF)
    assert math.isnan(out[1])
    assert out[2] == 0.0
    rel = overshoot(traj, relative=True)
    assert rel[0] == pytest.approx(0.3, abs=ROUNDOFF)  # |e(0)| = 1
    # same response from the other side: the sign of the initial error does not matter
    assert overshoot(make_traj(t, -2 * e))[0] == pytest.approx(0.6, abs=ROUNDOFF)
    # the peak 0.3 is at t = 3; no time for a joint on its reference or one that never crosses
    at = overshoot_time(traj)
    assert at[0] == 3.0 and math.isnan(at[1]) and math.isnan(at[2])
    assert overshoot_time(make_traj(t, -2 * e))[0] == 3.0
    late = e.copy()
    late[6] = 0.4  # a later excursion beyond the first peak is the overshoot, and its time
    assert overshoot_time(make_traj(t, late))[0] == 6.0
    touch = np.array([-1.0, 0.0, -0.5, -0.2])  # reaches the reference, never passes it
    assert overshoot(make_traj(t[:4], touch))[0] == 0.0
    assert math.isnan(overshoot_time(make_traj(t[:4], touch))[0])


def test_excursion_definition():
    t = np.arange(8.0)
    e = np.array([-1.0, -0.5, 0.0, 0.3, 0.1, -0.45, 0.02, 0.0])  # reaches the ref at t = 2
    pushed = np.array([0.0, 0.1, -0.2, 0.05, 0.0, 0.0, 0.0, 0.0])  # starts on it, pushed off
    never = np.array([2.0, 1.5, 1.0, 0.8, 0.5, 0.4, 0.3, 0.2])
    traj = make_traj(t, np.stack([e, pushed, never], axis=1))
    size, when = excursion(traj)
    # after reaching: |e| peaks at 0.45 on the starting side (the overshoot is 0.3)
    np.testing.assert_allclose(size, [0.45, 0.2, 0.0], rtol=0, atol=ROUNDOFF)
    assert overshoot(traj)[0] == pytest.approx(0.3, abs=ROUNDOFF)
    assert when[0] == 5.0 and when[1] == 2.0 and math.isnan(when[2])


def test_inputs():
    u = np.stack([T - 5.0, np.full_like(T, -2.0)], axis=1)
    traj = make_traj(T, np.zeros((len(T), 2)), u=u)
    np.testing.assert_allclose(max_abs_input(traj), [5.0, 2.0], **EXACT)
    # int_0^10 |t - 5| dt = 25 (a sample at the kink: trapezoid exact); int |-2| dt = 20
    np.testing.assert_allclose(integral_abs_input(traj), [25.0, 20.0], **EXACT)
    np.testing.assert_allclose(integral_abs_input(traj, applied=True), [25.0, 20.0], **EXACT)


def test_lyapunov():
    q = np.zeros(len(T))
    V = np.exp(-T)
    traj = make_traj(T, q, lyapunov=V)
    assert lyapunov_nonincreasing(traj)
    assert lyapunov_max_increase(traj) == pytest.approx(
        np.exp(-10.0) - np.exp(-9.5), **APPROX_EXACT
    )
    bumped = V.copy()
    bumped[7] = bumped[6] + 1e-6  # one step up by 1 micro-joule
    traj = make_traj(T, q, lyapunov=bumped)
    assert not lyapunov_nonincreasing(traj)
    assert lyapunov_nonincreasing(traj, tol=1e-5)
    inc = lyapunov_max_increase(traj)
    assert inc == pytest.approx(bumped[7] - bumped[6], **APPROX_EXACT)
    none = make_traj(T, q)  # a law without a storage function: NaN, never "non-increasing"
    assert math.isnan(lyapunov_max_increase(none))
    assert not lyapunov_nonincreasing(none)


def test_summary_is_json_ready(ramp):
    m = summary(ramp)
    assert set(m["max_abs_error"]) == {"[0, T]", "[1, T]", "[5, T]"}
    np.testing.assert_allclose(m["max_abs_error"]["[1, T]"], [0.9, 0.2], **EXACT)
    assert m["T"] == 10.0 and m["samples"] == len(T)
    assert math.isnan(m["settle_time"])
    assert m["lyapunov_nonincreasing"] is False
    json.dumps(m, allow_nan=True)  # lists, floats, bools only
