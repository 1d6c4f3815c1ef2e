"""Encoders (Table 3.7, section 3.7.2), start-up offsets, velocity estimate, wrist force sensors."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.errors import DescriptionError, InputError
from armctl.hardware import (
    HALL_LSB_DEG,
    TABLE_3_7_DEG_PER_COUNT,
    Encoders,
    WristForceSensors,
    backward_difference,
    default_offset_band,
    pera_chain,
    pera_encoders,
    startup_offset,
)
from helpers import ALGEBRAIC, ROUNDOFF

CHAIN = pera_chain()
ENC = pera_encoders(CHAIN)

#: 4000 uniform draws: the largest comes within 1 % of the band's edge (it misses it by more
#: than 1 % with probability 0.99^4000)
SAMPLED_MAX_RTOL = 0.01
#: 4000 to 5000 draws: a standard deviation's relative error is about 1/sqrt(2N) = 1.1 %,
#: so 5 % is over 4 standard errors
SAMPLED_STD_RTOL = 0.05
#: counts: the mean of 5000 draws of standard deviation 2 counts has a standard error of
#: 0.03 counts, 5 of them
SAMPLED_MEAN_TOL = 0.15
#: N m: half a count through a gain of 1000 counts per N m (the counts are rounded)
HALF_COUNT_NM = 0.5 / 1000
#: N m: half a count on each channel through the inverse of a cross-coupled gain
ROUNDED_COUNTS_TOL_NM = 1e-3
# Table 3.1 ranges (deg) for R_S P_S Y_S P_E Y_E P_W Y_W gripper
RANGES = np.deg2rad(
    [[0, 90], [-90, 90], [-90, 90], [-90, 55], [-105, 105], [-57, 57], [-45, 45], [0, 45]]
)


def random_q(rng, n):
    return jnp.asarray(rng.uniform(RANGES[:, 0], RANGES[:, 1], (n, 8)))


def test_resolutions_of_table_3_7():
    deg = {"S1": 6.45e-4, "S2": 6.45e-4, "S3": 9.45e-4, "E1": 4.54e-4, "E2": 4.38e-4,
           "W1": 2.43e-3, "W2": -2.72e-3, "G": 6.00e-4}  # fmt: skip
    assert deg == TABLE_3_7_DEG_PER_COUNT
    np.testing.assert_allclose(ENC.resolution, np.deg2rad([deg[m] for m in CHAIN.motor_names]))


def test_counts_of_a_known_pose():
    # P_S = 1 deg: S1 turns +1 deg, S2 -1 deg (3.8), 1 / 6.45e-4 = 1550.39 counts
    q = CHAIN.embed([math.radians(1.0)], ["P_S"])
    c = ENC.counts(q)
    i = CHAIN.motor_index
    assert (float(c[i("S1")]), float(c[i("S2")])) == (1550.0, -1550.0)
    # P_E = 1 deg: E1 and E2 both turn +1 deg (3.9), with their own resolutions
    c = ENC.counts(CHAIN.embed([math.radians(1.0)], ["P_E"]))
    assert (float(c[i("E1")]), float(c[i("E2")])) == (round(1 / 4.54e-4), round(1 / 4.38e-4))
    # W2 counts the other way (negative resolution)
    c = ENC.counts(CHAIN.embed([math.radians(1.0)], ["P_W"]))
    assert float(c[i("W1")]) > 0 > float(c[i("W2")])
    np.testing.assert_array_equal(c, jnp.round(c))  # integer-valued readings


def test_counts_rad_round_trip_on_the_count_grid():
    rng = np.random.default_rng(0)
    counts = jnp.asarray(rng.integers(-(10**6), 10**6, (50, 8)).astype(float))
    # gear angles on the grid map back to the same counts
    back = jax.vmap(ENC.counts)(jax.vmap(ENC.angles)(counts))
    np.testing.assert_array_equal(back, counts)


def test_quantisation_error_is_at_most_half_a_count():
    rng = np.random.default_rng(1)
    q = random_q(rng, 2000)
    err = jax.vmap(ENC.measure)(q) - q
    bound = ENC.quantisation_bound()
    assert bool(jnp.all(jnp.abs(err) <= bound[None, :] * (1 + ALGEBRAIC)))
    # direct drives: half a count of their motor; differential: (|r1| + |r2|) / 4
    r = {m: abs(math.radians(d)) for m, d in TABLE_3_7_DEG_PER_COUNT.items()}
    want = [(r["S1"] + r["S2"]) / 4, (r["S1"] + r["S2"]) / 4, r["S3"] / 2, (r["E1"] + r["E2"]) / 4,
            (r["E1"] + r["E2"]) / 4, (r["W1"] + r["W2"]) / 4, (r["W1"] + r["W2"]) / 4, r["G"] / 2]  # fmt: skip
    np.testing.assert_allclose(bound, want, rtol=ROUNDOFF)
    # the bound is nearly reached (uniform rounding error), so it is the right size
    assert bool(jnp.all(jnp.max(jnp.abs(err), axis=0) > 0.8 * bound))


def test_startup_offset_seeded_within_band():
    band = default_offset_band(CHAIN.joints)
    np.testing.assert_allclose(
        np.rad2deg(band),
        [360 / 4096] * 3 + [360 / 1024] * 2 + [360 / 4096] * 3,
    )
    assert HALL_LSB_DEG == {"AS5145": 360 / 4096, "AS5040": 360 / 1024}
    k1, k2 = jax.random.split(jax.random.key(7))
    a, b = startup_offset(k1, band), startup_offset(k1, band)
    np.testing.assert_array_equal(a, b)  # same key, same start-up
    c = startup_offset(k2, band)
    assert not bool(jnp.any(a == c))  # every start-up differs
    many = jax.vmap(lambda k: startup_offset(k, band))(jax.random.split(k1, 4000))
    assert bool(jnp.all(jnp.abs(many) <= band[None, :]))
    np.testing.assert_allclose(jnp.max(jnp.abs(many), axis=0), band, rtol=SAMPLED_MAX_RTOL)
    np.testing.assert_allclose(jnp.std(many, axis=0), band / math.sqrt(3), rtol=SAMPLED_STD_RTOL)


def test_offset_shifts_the_reading():
    rng = np.random.default_rng(2)
    q = random_q(rng, 1)[0]
    off = startup_offset(jax.random.key(3), 20 * default_offset_band(CHAIN.joints))
    got = ENC.measure(q, off)
    assert bool(jnp.all(jnp.abs(got - (q + off)) <= ENC.quantisation_bound() * (1 + 1e-12)))
    assert bool(jnp.all(jnp.abs(got - q) > ENC.quantisation_bound()))


def test_noise_is_seeded_and_needs_a_key():
    q = jnp.zeros(8)
    with pytest.raises(InputError, match="key"):
        ENC.counts(q, noise=1.0)
    key = jax.random.key(11)
    a = ENC.counts(q, noise=2.0, key=key)
    np.testing.assert_array_equal(a, ENC.counts(q, noise=2.0, key=key))
    c = jax.vmap(lambda k: ENC.counts(q, noise=2.0, key=k))(jax.random.split(key, 5000))
    np.testing.assert_allclose(jnp.mean(c, axis=0), 0.0, atol=SAMPLED_MEAN_TOL)
    # rounding adds 1/12 count^2 of variance
    np.testing.assert_allclose(jnp.std(c, axis=0), math.sqrt(4 + 1 / 12), rtol=SAMPLED_STD_RTOL)


def test_measure_under_jit_and_vmap():
    rng = np.random.default_rng(4)
    q = random_q(rng, 16)
    off = startup_offset(jax.random.key(0), default_offset_band(CHAIN.joints))
    keys = jax.random.split(jax.random.key(1), 16)
    f = jax.jit(jax.vmap(lambda q_, k: ENC.measure(q_, off, noise=0.5, key=k)))
    got = f(q, keys)
    assert got.shape == (16, 8)
    assert bool(jnp.all(jnp.abs(got - q - off[None, :]) < 10 * ENC.quantisation_bound()[None, :]))


def test_backward_difference_velocity():
    dt = 0.005  # 200 Hz
    qd = jnp.array([0.3, -1.2, 0.05])
    q0 = jnp.array([0.1, 0.2, 1.5])
    np.testing.assert_allclose(backward_difference(q0 + dt * qd, q0, dt), qd, rtol=ALGEBRAIC)
    # through the encoders: the velocity resolution is one count per period
    q = CHAIN.embed([0.2], ["P_S"])
    v = backward_difference(ENC.measure(q + dt * 0.01), ENC.measure(q), dt)
    r = float(ENC.resolution[0])
    assert abs(float(v[1]) - 0.01) <= 2 * r / dt
    assert jax.jit(backward_difference)(q0, q0, dt).shape == (3,)


def test_encoder_construction_errors():
    with pytest.raises(DescriptionError):
        Encoders(CHAIN, jnp.ones(3))
    with pytest.raises(DescriptionError):
        Encoders(CHAIN, jnp.zeros(8))
    with pytest.raises(InputError):
        ENC.counts(jnp.zeros(3))


# ----------------------------------------------------------------------------- force sensors


def test_wrist_force_sensor_linear_map():
    fs = WristForceSensors(bias=(500.0, 480.0))
    c = fs.counts(jnp.array([0.5, -0.2]))
    np.testing.assert_array_equal(c, [1000.0, 280.0])
    np.testing.assert_allclose(fs.torque(c), [0.5, -0.2], atol=HALF_COUNT_NM)
    # cross-coupled gain, drift and saturation
    fs = WristForceSensors(
        gain=((800.0, 100.0), (-50.0, 900.0)), drift=(4.7, 0.0), range=(0.0, 1000.0)
    )
    tau = jnp.array([0.3, 0.4])
    c = fs.counts(tau, t=10.0)
    np.testing.assert_array_equal(c, [round(800 * 0.3 + 100 * 0.4 + 47.0), round(-15 + 360)])
    np.testing.assert_allclose(fs.torque(c, t=10.0), tau, atol=ROUNDED_COUNTS_TOL_NM)
    np.testing.assert_array_equal(fs.counts(jnp.array([5.0, -5.0])), [1000.0, 0.0])


def test_wrist_force_sensor_noise_and_errors():
    fs = WristForceSensors(noise=3.0)
    with pytest.raises(InputError, match="key"):
        fs.counts(jnp.zeros(2))
    key = jax.random.key(5)
    np.testing.assert_array_equal(
        fs.counts(jnp.zeros(2), key=key), fs.counts(jnp.zeros(2), key=key)
    )
    c = jax.jit(jax.vmap(lambda k: fs.counts(jnp.zeros(2), key=k)))(jax.random.split(key, 4000))
    np.testing.assert_allclose(jnp.std(c, axis=0), math.sqrt(9 + 1 / 12), rtol=SAMPLED_STD_RTOL)
    with pytest.raises(DescriptionError):
        WristForceSensors(gain=(1.0, 2.0))
    with pytest.raises(DescriptionError):
        WristForceSensors(range=(10.0, 0.0))
    with pytest.raises(DescriptionError):
        WristForceSensors(noise=-1.0)
