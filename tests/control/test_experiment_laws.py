"""The experiment laws: gravity compensation (5.10), phased controllers, the elbow-yaw
correction (5.47)."""

import jax.numpy as jnp
import numpy as np
import pytest

import armctl  # noqa: F401
from armctl.control import (
    PBC,
    ElbowYawCompensation,
    GravityCompensation,
    PhasedController,
    PositionMeasurement,
    SaturatedPBC,
    StateMeasurement,
)
from armctl.control._base import reset_times
from armctl.control._pd import JointPD
from armctl.errors import InputError
from armctl.hardware import pera_chain
from armctl.references import CircleReference, PhasedReference, SetPoint, Sinusoid
from armctl.robots import get_robot
from armctl.robots._dynamics import gravity_torque
from helpers import ALGEBRAIC

EXACT = 1e-12


@pytest.fixture(scope="module")
def pera3():
    return get_robot("pera3")


def _sat(robot):
    return SaturatedPBC(
        robot, alpha=[11, 2, 6], beta=[400, 100, 120], Kc=[30, 20, 200], Rc=[1e-4, 1e-5, 0.45]
    )


def test_gravity_compensation_is_dv_dq(pera3):
    q = jnp.array([0.3, -0.2, 1.1])
    u, x = GravityCompensation(pera3)(0.0, PositionMeasurement(q=q), None, jnp.zeros(0))
    np.testing.assert_allclose(u, gravity_torque(pera3, q), atol=EXACT)
    assert x.shape == (0,)


def test_phased_controller_switches_at_its_start_times(pera3):
    sat = _sat(pera3)
    pbc = PBC(pera3, KI=[400, 300, 600], Kc=[30, 10, 60], Rc=[8e-4, 1e-5, 0.5])
    ph = PhasedController((sat, pbc), (0.0, 5.0))
    m = PositionMeasurement(q=jnp.array([0.1, 0.2, 1.0]))
    ref = SetPoint(q=[0.0, 0.0, 1.14]).sample(0.0)
    x = jnp.array([0.01, -0.02, 0.03])
    for t, law in ((0.0, sat), (4.999, sat), (5.0, pbc), (12.0, pbc)):
        u, xd = ph(t, m, ref, x)
        u0, xd0 = law(t, m, ref, x)
        np.testing.assert_allclose(u, u0, atol=EXACT)
        np.testing.assert_allclose(xd, xd0, atol=EXACT)
    assert ph.reset_times == (5.0,)
    # x_c is reset where either the controller or the reference switches
    refp = PhasedReference(phases=(SetPoint(q=[0, 0, 0]), CircleReference()), starts=(0.0, 3.0))
    assert reset_times(ph, refp) == (3.0, 5.0)


def test_phased_controller_refuses_mismatched_phases(pera3):
    sat = _sat(pera3)
    with pytest.raises(InputError, match="same measurement"):
        PhasedController((sat, JointPD(pera3, Kp=[1, 1, 1], Kd=[1, 1, 1])), (0.0, 1.0))
    with pytest.raises(InputError, match="same state size"):
        PhasedController((sat, GravityCompensation(pera3)), (0.0, 1.0))
    with pytest.raises(InputError, match="begin at 0"):
        PhasedController((sat, sat), (1.0, 2.0))
    assert JointPD.measurement is StateMeasurement


def test_sinusoid_is_5_12():
    ref = Sinusoid(amplitude=[0, 0, 1.14], omega=0.31)
    s = ref.sample(5.0)
    np.testing.assert_allclose(s.q, [0, 0, 1.14 * np.sin(1.55)], atol=EXACT)
    np.testing.assert_allclose(s.qd, [0, 0, 1.14 * 0.31 * np.cos(1.55)], atol=EXACT)
    np.testing.assert_allclose(s.qdd, [0, 0, -1.14 * 0.31**2 * np.sin(1.55)], atol=EXACT)


def test_elbow_yaw_correction_5_47():
    pera5 = get_robot("pera5")
    inner = SaturatedPBC(
        pera5,
        alpha=[11, 2, 6, 0.85, 0.85],
        beta=[400, 100, 120, 50, 50],
        Kc=[30, 20, 200, 0.1, 0.1],
        Rc=[1e-4, 1e-5, 0.055, 1e-4, 1e-4],
    )
    ref = CircleReference(radius=0.14, length=0.28, n=5, wrist=True).sample(2.0)
    m = PositionMeasurement(q=jnp.array([0.05, 0.1, 1.0, 0.4, -0.1]))
    x = jnp.zeros(5)
    # Y_E = 0: exactly the saturated law
    u0, _ = ElbowYawCompensation(inner, 0.0)(2.0, m, ref, x)
    np.testing.assert_allclose(u0, inner(2.0, m, ref, x)[0], atol=EXACT)
    # Y_E != 0: the wrist's model terms and targets are rotated by Y_E, the rest unchanged
    y = 0.3
    law = ElbowYawCompensation(inner, y)
    u, _ = law(2.0, m, ref, x)
    c, s = np.cos(y), np.sin(y)
    R = np.array([[c, s], [-s, c]])
    # by hand: the model terms are the inner law's u plus its saturation at the unrotated q_d
    z0 = np.asarray(m.q - ref.q)
    model = np.asarray(inner(2.0, m, ref, x)[0]) + np.asarray(inner.saturation(z0))
    qd = np.asarray(ref.q).copy()
    qd[3:5] = R @ qd[3:5]
    expect = model.copy()
    expect[3:5] = R @ model[3:5]
    expect -= np.asarray(inner.saturation(np.asarray(m.q) - qd))
    np.testing.assert_allclose(u, expect, atol=ALGEBRAIC)
    assert np.allclose(u[:3], u0[:3])
    # the measured Y_E at start-up (chain order) specialises the law
    chain = pera_chain()
    q_arm = np.zeros(len(chain.joints))
    q_arm[chain.joint_index("Y_E")] = 0.2
    assert float(law.with_arm_reading(chain, q_arm).elbow_yaw) == pytest.approx(0.2)
    with pytest.raises(InputError, match="wrist"):
        ElbowYawCompensation(_sat(get_robot("pera3")), 0.0)
