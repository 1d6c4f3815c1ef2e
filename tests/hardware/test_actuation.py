"""The actuation chain against thesis 000 section 3.6 and 5.3.8 (eqs 3.7-3.14, 5.36-5.39)."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.errors import DescriptionError, InputError, UnknownNameError
from armctl.hardware import (
    GRIPPER_HOLD_COUNTS,
    TABLE_3_5_KD,
    LinearAmplifier,
    QuadraticAmplifier,
    current_from_torque,
    effective_kd,
    pera_chain,
)
from helpers import ALGEBRAIC, ROUNDOFF, printed, rounded

SYM = pera_chain()
LIT = pera_chain("literal")

#: relative: the slopes 1e-6 mA either side of the C1 join differ from the tangent's by at
#: most |c''| 1e-6 mA
C1_JOIN_RTOL = 1e-6
#: counts through torque and back: round-off of counts of order 1e4 in the square root of
#: the inverse polynomial (observed 7e-12), far below one count
COUNTS_ROUND_TRIP_TOL = 1e-7
ARM3 = ("P_S", "Y_S", "P_E")  # thesis q1, q2, q3


def motor(chain, name):
    return chain.motors[chain.motor_index(name)]


# --------------------------------------------------------------------- data and (3.10)


def test_table_3_6_and_wrist_data():
    # (k_m mN m/A, G_r, eta, nominal V), Table 3.6 L0794-L0797 and L1763 for the wrist
    table = {
        "S1": (53.8, 550, 0.70, 48),
        "S2": (53.8, 550, 0.70, 48),
        "S3": (25.9, 371.25, 0.70, 24),
        "E1": (23.4, 348, 0.75, 24),
        "E2": (23.4, 348, 0.75, 24),
        "G": (16.0, 17, 0.83, 24),
        "W1": (21.2, 290, 0.70, np.nan),
        "W2": (21.2, 290, 0.70, np.nan),
    }
    for name, (km, gr, eta, v) in table.items():
        m = motor(SYM, name)
        np.testing.assert_allclose(
            [m.torque_constant, m.gear_ratio, m.efficiency, m.nominal_voltage], [km, gr, eta, v]
        )
    assert motor(SYM, "W1").amplifier.gain == 70.5  # (5.36)
    assert SYM.motor_names == ("S1", "S2", "S3", "E1", "E2", "W1", "W2", "G")
    # Table 3.4 boards
    assert {m.name: m.board for m in SYM.motors} == {
        "S1": 1, "S2": 1, "E1": 2, "E2": 2, "S3": 3, "G": 3, "W1": 4, "W2": 4
    }  # fmt: skip


def test_eq_3_10_by_hand():
    # 1 N m on q1 through S1: 1e6 / (550 * 0.70 * 53.8 * 2) = 24.1394... mA
    assert current_from_torque(1.0, 550, 0.70, 53.8, 2) == pytest.approx(
        24.13942934, abs=printed(8)
    )
    tau = SYM.embed([1.0, 1.0, 1.0], ARM3)
    I = SYM.motor_current(tau)
    for name, joint in (("S1", "P_S"), ("S2", "P_S"), ("S3", "Y_S"), ("E1", "P_E"), ("E2", "P_E")):
        m = motor(SYM, name)
        want = current_from_torque(
            1.0, m.gear_ratio, m.efficiency, m.torque_constant, TABLE_3_5_KD[name]
        )
        assert I[SYM.motor_index(name)] == pytest.approx(float(want), rel=ROUNDOFF), (name, joint)


# --------------------------------------------------------------------- differential drives


def test_kd_of_table_3_5_follows_from_eq_3_7():
    """Table 3.5 is not typed in: k_d = 1 / A[motor, joint] from the mixing (3.7)."""
    pairs = {"S1": "P_S", "S2": "P_S", "S3": "Y_S", "E1": "P_E", "E2": "P_E"}
    for m, j in pairs.items():
        assert effective_kd(SYM, j, m) == TABLE_3_5_KD[m]
    # the wrist's k_d = 2 (L1763), with the sign of (5.37)/(5.38)
    assert effective_kd(SYM, "P_W", "W1") == 2.0
    assert effective_kd(SYM, "Y_W", "W1") == 2.0
    assert effective_kd(SYM, "P_W", "W2") == 2.0
    assert effective_kd(SYM, "Y_W", "W2") == -2.0
    with pytest.raises(InputError):
        effective_kd(SYM, "P_E", "S1")


def test_pure_joint_torques_split_as_3_8_and_3_9():
    i = SYM.motor_index
    # q1 = P_S (second output of the shoulder drive): equal and opposite motor currents (3.8)
    I = SYM.motor_current(SYM.embed([2.5], ["P_S"]))
    assert I[i("S1")] == pytest.approx(-float(I[i("S2")])) and I[i("S1")] > 0
    assert np.count_nonzero(np.asarray(I)) == 2
    # q3 = P_E (first output of the elbow drive): equal motor currents (3.9)
    I = SYM.motor_current(SYM.embed([-1.5], ["P_E"]))
    assert I[i("E1")] == pytest.approx(float(I[i("E2")])) and I[i("E1")] < 0
    # R_S alone: equal; Y_E alone: opposite (the other outputs of the same drives)
    I = SYM.motor_current(SYM.embed([1.0], ["R_S"]))
    assert I[i("S1")] == pytest.approx(float(I[i("S2")]))
    I = SYM.motor_current(SYM.embed([1.0], ["Y_E"]))
    assert I[i("E1")] == pytest.approx(-float(I[i("E2")]))
    # each motor gives half the joint torque
    T = SYM.motor_torque(SYM.embed([2.5, 1.0, -1.5], ARM3))
    np.testing.assert_allclose(T[jnp.array([i("S1"), i("S2"), i("S3"), i("E1"), i("E2")])],
                               [1.25, -1.25, 1.0, -0.75, -0.75])  # fmt: skip


def test_motor_torques_reproduce_eq_3_7_forward():
    rng = np.random.default_rng(0)
    tau = rng.normal(size=8)
    T = SYM.motor_torque(tau)
    i, j = SYM.motor_index, SYM.joint_index
    for (m1, m2), (o1, o2) in ((("S1", "S2"), ("R_S", "P_S")), (("E1", "E2"), ("P_E", "Y_E")),
                               (("W1", "W2"), ("P_W", "Y_W"))):  # fmt: skip
        assert T[i(m1)] + T[i(m2)] == pytest.approx(float(tau[j(o1)]))  # T_out1 = T_m1 + T_m2
        assert T[i(m1)] - T[i(m2)] == pytest.approx(float(tau[j(o2)]))  # T_out2 = T_m1 - T_m2
    np.testing.assert_allclose(SYM.joint_torque(T), tau, atol=ROUNDOFF)


def test_wrist_mixing_5_37_5_38():
    u4, u5 = 0.3, -0.7
    I = SYM.motor_current(SYM.embed([u4, u5], ["P_W", "Y_W"]))
    W = motor(SYM, "W1")
    den = float(W.gear_ratio * W.efficiency * W.torque_constant * 2)
    assert I[SYM.motor_index("W1")] == pytest.approx(1e6 * (u4 + u5) / den, rel=ROUNDOFF)
    assert I[SYM.motor_index("W2")] == pytest.approx(1e6 * (u4 - u5) / den, rel=ROUNDOFF)
    c = SYM.counts(SYM.embed([u4, u5], ["P_W", "Y_W"]))
    assert c[SYM.motor_index("W1")] == pytest.approx(70.5 * 1e6 * (u4 + u5) / den)  # (5.36)


def test_drive_maps_conserve_power():
    A, B = SYM.torque_map, SYM.angle_map
    np.testing.assert_allclose(A.T @ B, np.eye(8), atol=ROUNDOFF)
    # angles (3.7): phi_out1 = (phi_m1 + phi_m2) / 2, phi_out2 = (phi_m1 - phi_m2) / 2
    q = np.zeros(8)
    q[SYM.joint_index("P_S")] = 0.4
    phi = B @ q
    assert phi[SYM.motor_index("S1")] == pytest.approx(-float(phi[SYM.motor_index("S2")]))  # (3.8)
    q = np.zeros(8)
    q[SYM.joint_index("P_E")] = 0.4
    phi = B @ q
    assert phi[SYM.motor_index("E1")] == pytest.approx(float(phi[SYM.motor_index("E2")]))  # (3.9)


# --------------------------------------------------------------------- torque limits


def test_torque_limits_reproduce_3_14_and_5_39():
    lo, hi = SYM.torque_limits()
    got = {j: float(hi[SYM.joint_index(j)]) for j in SYM.joints}
    assert round(got["P_S"], 2) == 18.77  # (3.14) u1
    assert round(got["Y_S"], 2) == 3.32  # (3.14) u2
    assert round(got["P_E"], 2) == 7.72  # (3.14) u3
    assert round(got["P_W"], 2) == 1.95  # (5.39): |u4 + u5| <= 1.95 with u5 = 0
    assert round(got["Y_W"], 2) == 1.95
    np.testing.assert_array_equal(lo, -hi)  # the sign-symmetric map makes them symmetric
    # the printed digits, and more
    np.testing.assert_allclose(
        [got["P_S"], got["Y_S"], got["P_E"], got["P_W"]],
        [18.7651, 3.3167, 7.7164, 1.9534],
        atol=rounded(4),
    )


def test_limits_come_from_plus_16000_counts():
    lo_I, hi_I = SYM.current_limits()
    i = SYM.motor_index
    np.testing.assert_allclose(
        [hi_I[i("S1")], hi_I[i("S3")], hi_I[i("E1")], hi_I[i("W1")]],
        [452.978, 492.763, 631.725, 16000 / 70.5],
        atol=rounded(3),
    )
    for m in SYM.motors:
        assert float(m.amplifier.counts(hi_I[SYM.motor_index(m.name)])) == pytest.approx(
            float(m.amplifier.limit), rel=ALGEBRAIC
        )
    # (5.39): a wrist torque pair is feasible iff |u4 +- u5| <= 2 T_max(W)
    T_hi = float(SYM.motor_torque_limits()[1][i("W1")])
    assert 2 * T_hi == pytest.approx(1.95340709, abs=printed(8))
    ok = SYM.embed([0.97, 0.97], ["P_W", "Y_W"])
    bad = SYM.embed([0.98, 0.98], ["P_W", "Y_W"])
    assert bool(SYM.within_limits(ok)) and not bool(SYM.within_limits(bad))


def test_literal_polynomials_give_asymmetric_limits():
    i = SYM.motor_index
    lo_T, hi_T = LIT.motor_torque_limits()
    # per motor at -16000 counts, times |k_d| as (3.14) does
    kd = {"S1": 2, "S3": 1, "E1": 2}
    got = {m: round(float(lo_T[i(m)]) * kd[m], 2) for m in kd}
    assert got == {"S1": -9.69, "S3": -1.52, "E1": -7.43}
    # the +16000 side is (3.14) in both modes
    np.testing.assert_allclose(hi_T, SYM.motor_torque_limits()[1], rtol=ROUNDOFF)
    # joint limits: P_S loads S2 negatively for positive torque, so both sides are 9.69
    lo, hi = LIT.torque_limits()
    j = SYM.joint_index
    assert [round(float(lo[j("P_S")]), 2), round(float(hi[j("P_S")]), 2)] == [-9.69, 9.69]
    assert [round(float(lo[j("Y_S")]), 2), round(float(hi[j("Y_S")]), 2)] == [-1.52, 3.32]
    assert [round(float(lo[j("P_E")]), 2), round(float(hi[j("P_E")]), 2)] == [-7.43, 7.72]
    assert [round(float(lo[j("P_W")]), 2), round(float(hi[j("P_W")]), 2)] == [-1.95, 1.95]


def test_polynomials_are_monotone_inside_the_count_limits():
    peaks = {"S1": 16748.375, "S3": 16476.891, "E1": 22300.021, "G": 28739.223}
    for name, peak in peaks.items():
        amp = motor(SYM, name).amplifier
        assert float(amp.peak_counts()) == pytest.approx(peak, abs=printed(3))
        assert peak > float(amp.limit)
        I = jnp.linspace(*amp.current_range(), 2001)
        assert bool(jnp.all(jnp.diff(amp.counts(I)) > 0))
    with pytest.raises(DescriptionError, match="peaks"):
        QuadraticAmplifier(-0.05, 57.532, 198.72, 17000.0)
    with pytest.raises(InputError):
        QuadraticAmplifier(-0.05, 57.532, 198.72, 16000.0, negative="mirror")
    with pytest.raises(DescriptionError):
        LinearAmplifier(-1.0, 16000.0)


# --------------------------------------------------------------------- negative currents


def test_symmetric_map_is_odd_and_matches_3_13_on_the_fitted_side():
    for m in SYM.motors:
        amp = m.amplifier
        I = jnp.linspace(0.0, float(amp.current_range()[1]), 501)[1:]
        np.testing.assert_allclose(amp.counts(-I), -amp.counts(I), rtol=ROUNDOFF)
        assert float(amp.counts(0.0)) == 0.0
        if isinstance(amp, QuadraticAmplifier):
            I_t = float(amp.tangent_point()[0])
            fit = I[I >= I_t]
            np.testing.assert_allclose(amp.counts(fit), amp.polynomial(fit), rtol=ROUNDOFF)
    # the literal map is the printed polynomial everywhere
    amp = motor(LIT, "E1").amplifier
    assert float(amp.counts(0.0)) == pytest.approx(3080.7)
    assert float(amp.counts(-100.0)) == pytest.approx(-0.0088 * 1e4 - 2601 + 3080.7)


def test_s3_tangent_below_the_zero_crossing():
    amp = motor(SYM, "S3").amplifier
    # the fit is negative for I < 9.56 mA: it would command a positive current with negative counts
    assert float(amp.polynomial(9.0)) < 0 < float(amp.polynomial(10.0))
    I_t, c_t, slope = (float(x) for x in amp.tangent_point())
    assert I_t == pytest.approx(105.931, abs=printed(3)) and c_t == pytest.approx(
        5002.97, abs=printed(2)
    )
    # tangent: same value and slope at I_t (C1 join), passes through the origin
    assert float(amp.polynomial(I_t)) == pytest.approx(c_t, rel=ROUNDOFF)
    assert float(jax.grad(amp.polynomial)(I_t)) == pytest.approx(slope, rel=ROUNDOFF)
    g = jax.vmap(jax.grad(amp.counts))(jnp.array([I_t - 1e-6, I_t + 1e-6]))
    np.testing.assert_allclose(g, slope, rtol=C1_JOIN_RTOL)
    assert float(amp.counts(5.0)) == pytest.approx(5.0 * slope)
    # limits are untouched: 16000 counts is far above the tangent point
    assert float(amp.current(16000.0)) == pytest.approx(492.763, abs=rounded(3))


def test_dead_band_of_positive_intercepts():
    amp = motor(SYM, "E1").amplifier
    np.testing.assert_array_equal(amp.current(jnp.array([-3000.0, -1.0, 0.0, 1.0, 3080.0])), 0.0)
    assert float(amp.counts(1e-9)) == pytest.approx(3080.7)  # steps over the dead band
    assert float(amp.current(3080.7 + 26.01)) == pytest.approx(1.0, abs=1e-3)


# --------------------------------------------------------------------- round trips


@pytest.mark.parametrize("chain", [SYM, LIT], ids=["symmetric", "literal"])
def test_torque_counts_torque_round_trip(chain):
    lo, hi = chain.torque_limits()
    rng = np.random.default_rng(1)
    # torques inside the limits, one joint of each differential drive at a time (as 3.14),
    # plus small torques (the dead bands, the S3 tangent) and zero
    taus = []
    for j in range(8):
        for u in np.r_[rng.uniform(1e-6, 1 - 1e-6, 40), 1e-6, 1e-2, 0.5, 1 - 1e-6]:
            t = np.zeros(8)
            t[j] = lo[j] + u * (hi[j] - lo[j])
            taus.append(t)
        for s in (1e-9, 1e-6, 1e-3, 0.05, 0.2):  # fractions of the limit
            t = np.zeros(8)
            t[j] = s * min(hi[j], -lo[j])
            taus.append(t)
            taus.append(-t)
    taus = jnp.asarray(np.array(taus))
    assert bool(jnp.all(chain.within_limits(taus)))
    trip = jax.jit(jax.vmap(lambda t: chain.torque_from_counts(chain.counts(t))))
    np.testing.assert_allclose(trip(taus), taus, rtol=0, atol=ALGEBRAIC)
    # with several joints loaded at once, inside the limits
    u = rng.uniform(-0.45, 0.45, (200, 8))
    mixed = jnp.asarray(np.where(u > 0, u * np.asarray(hi), -u * np.asarray(lo)))
    assert bool(jnp.all(chain.within_limits(mixed)))
    np.testing.assert_allclose(trip(mixed), mixed, rtol=0, atol=ALGEBRAIC)


def test_counts_torque_counts_round_trip():
    rng = np.random.default_rng(2)
    lim = np.asarray(SYM.count_limits)
    c = rng.uniform(-1, 1, (500, 8)) * lim
    # outside the dead bands (|c| >= a0) a command is recovered exactly
    a0 = np.array([max(float(getattr(m.amplifier, "a0", 0.0)), 0.0) for m in SYM.motors])
    c = np.where(np.abs(c) < a0, np.sign(c) * (a0 + 1.0), c)
    back = jax.vmap(lambda x: SYM.counts(SYM.torque_from_counts(x)))(jnp.asarray(c))
    np.testing.assert_allclose(back, c, rtol=0, atol=COUNTS_ROUND_TRIP_TOL)


def test_saturation_3_11_3_12():
    one_per_drive = SYM.embed([1e3, 1e3, 1e3, 1e3], ["P_S", "Y_S", "P_E", "P_W"])
    big = SYM.counts(one_per_drive.at[-1].set(1e3), saturate=False)
    sat = SYM.saturate(big)
    assert float(jnp.max(jnp.abs(big))) > 16000
    limits = {m.name: 16000.0 for m in SYM.motors} | {"G": 28000.0}
    np.testing.assert_array_equal(jnp.abs(sat), [limits[n] for n in SYM.motor_names])
    # saturated command -> the limit torque on a lone joint
    tau = SYM.embed([100.0], ["P_S"])
    got = SYM.torque_from_counts(SYM.counts(tau))
    assert float(got[SYM.joint_index("P_S")]) == pytest.approx(float(SYM.torque_limits()[1][1]))
    assert float(got[SYM.joint_index("R_S")]) == pytest.approx(0.0, abs=ALGEBRAIC)


def test_gripper_hold_command_4_43():
    assert GRIPPER_HOLD_COUNTS == 18000.0
    g = motor(SYM, "G").amplifier
    assert float(g.current(GRIPPER_HOLD_COUNTS)) == pytest.approx(72.4565, abs=printed(4))
    assert GRIPPER_HOLD_COUNTS <= float(g.limit) == 28000.0


# --------------------------------------------------------------------- JAX and errors


def test_jit_grad_vmap():
    tau = SYM.embed([3.0, 1.0, -2.0, 0.01, 0.5], ARM3 + ("gripper", "Y_W"))
    J = jax.jacfwd(lambda t: SYM.torque_from_counts(SYM.counts(t)))(tau)
    np.testing.assert_allclose(J, np.eye(8), atol=ALGEBRAIC)
    # a chain is a pytree: vmap over the S1/S2 torque constant

    def limits_for(km):
        chain = eqx.tree_at(
            lambda c: [
                c.drives[0].motors[0].torque_constant,
                c.drives[0].motors[1].torque_constant,
            ],
            SYM,
            [km, km],
        )
        return chain.torque_limits()[1]

    hi = jax.jit(jax.vmap(limits_for))(jnp.array([50.0, 53.8]))
    assert float(hi[1, 1]) == pytest.approx(18.7651, abs=printed(4))
    assert float(hi[0, 1]) == pytest.approx(float(hi[1, 1]) * 50 / 53.8, rel=ALGEBRAIC)


def test_embed_select_and_errors():
    full = SYM.embed([1.0, 2.0, 3.0], ("shoulder_pitch", "shoulder_yaw", "elbow_pitch"))
    np.testing.assert_array_equal(SYM.select(full, ARM3), [1.0, 2.0, 3.0])
    assert float(full[SYM.joint_index("R_S")]) == 0.0
    with pytest.raises(UnknownNameError, match="did you mean"):
        SYM.joint_index("P_SS")
    with pytest.raises(InputError):
        SYM.motor_current(jnp.zeros(3))
    with pytest.raises(InputError):
        SYM.embed([1.0], ARM3)
    with pytest.raises(InputError):
        pera_chain("odd")
