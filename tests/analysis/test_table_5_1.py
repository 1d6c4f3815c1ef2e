"""Table 5.1's quantities (000 section 5.3.4, (5.18)) on crafted loop records."""

import numpy as np
import pytest

import armctl  # noqa: F401
from armctl.analysis import joint_motors, table_5_1
from armctl.errors import InputError
from armctl.hardware import LoopResult, pera_chain
from armctl.references import SetPoint
from armctl.robots import get_robot
from helpers import ROUNDOFF

REL = 1e-9


def _result(counts, q, rate=200.0):
    K = counts.shape[0]
    return LoopResult(
        t=np.arange(K) / rate,
        q=q,
        q_arm=np.zeros((K, 8)),
        u=np.zeros((K, 3)),
        counts=counts,
        x_c=np.zeros((K, 3)),
        period=np.full(K, np.nan),
        compute=np.zeros(K),
        missed=np.zeros(K, dtype=bool),
        faults=[],
        mode="run",
        rate=rate,
        realtime=False,
    )


def test_joint_motors_follow_the_drives():
    chain = pera_chain()
    names = chain.motor_names
    assert [names[i] for i in joint_motors(chain, "P_S")] == ["S1", "S2"]
    assert [names[i] for i in joint_motors(chain, "Y_S")] == ["S3"]
    assert [names[i] for i in joint_motors(chain, "P_E")] == ["E1", "E2"]


def test_energy_is_5_18_with_the_amplifier_and_nominal_voltage():
    chain = pera_chain()
    K = 4001  # t = 0 ... 20 s at 200 Hz
    counts = np.zeros((K, 8))
    c = 5000.0
    counts[:, chain.motor_names.index("S3")] = c
    counts[:, chain.motor_names.index("E1")] = np.where(np.arange(K) % 2, c, -c)
    q = np.zeros((K, 3))
    q[:, 1] = 0.01
    res = _result(counts, q)
    tab = table_5_1(res, get_robot("pera3"), SetPoint(q=[0.0, 0.0, 0.0]), chain)
    s3 = chain.motors[chain.motor_names.index("S3")]
    e1 = chain.motors[chain.motor_names.index("E1")]
    i_s3 = abs(float(chain.current_from_counts(counts[0])[2])) * 1e-3  # A
    # constant |I| over 5 <= t <= 20: (5.18) gives 15 s |I| exactly, times V_nom
    assert tab["energy"][1] == pytest.approx(15.0 * i_s3 * float(s3.nominal_voltage), rel=REL)
    # E1 alternates +-c, E2 idle: the joint's per-motor figure is the mean of the two
    i_e1 = np.abs(np.asarray(chain.current_from_counts(counts[:2]), dtype=float)[:, 3]) * 1e-3
    e = 0.005 * (np.resize(i_e1, 3001)[1:-1].sum() + 0.5 * (i_e1[0] + i_e1[0]))
    e_e2 = 15.0 * abs(float(chain.current_from_counts(np.zeros(8))[4])) * 1e-3
    v = float(e1.nominal_voltage)
    assert tab["energy_joint"][2] == pytest.approx(v * (e + e_e2), rel=REL)
    assert tab["energy"][2] == pytest.approx(v * (e + e_e2) / 2, rel=REL)
    assert tab["max_counts"] == [0.0, c, c]
    assert tab["max_error"] == pytest.approx([0.0, 0.01, 0.0], abs=ROUNDOFF)
    assert tab["samples"] == 3000 and tab["energy_samples"] == 3001


def test_window_without_samples_is_an_error():
    res = _result(np.zeros((10, 8)), np.zeros((10, 3)))
    with pytest.raises(InputError, match="no samples"):
        table_5_1(res, get_robot("pera3"), SetPoint(q=[0, 0, 0]), pera_chain())
