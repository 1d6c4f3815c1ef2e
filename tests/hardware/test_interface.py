"""Fast checks of the hardware boundary and the safety layer's logic (no compilation)."""

import math

import numpy as np
import pytest

import armctl  # noqa: F401
from armctl.errors import InputError
from armctl.hardware import (
    AbstractBackend,
    Reading,
    SafetyLayer,
    end_stops,
    joint_map,
    pera_chain,
    pera_encoders,
)
from armctl.robots import get_robot


class Fixed(AbstractBackend):
    def __init__(self):
        self.chain = pera_chain()
        self.encoders = pera_encoders(self.chain)

    def start(self):
        return self.read()

    def read(self):
        return self.reading(0.0, np.zeros(8))

    def write(self, counts):
        pass

    def stop(self):
        pass


def test_joint_map_offsets_are_computed_from_table_3_1():
    chain = pera_chain()
    m = joint_map(get_robot("pera3"), chain)
    assert m.names == ("P_S", "Y_S", "P_E")
    np.testing.assert_allclose(m.offset, [0.0, 0.0, math.pi / 2])
    q_arm = np.zeros(8)
    q_model = np.array([0.1, -0.2, 1.0])
    np.testing.assert_allclose(m.to_model(m.to_arm(q_model, q_arm)), q_model)


def test_joint_map_pera5_wrist():
    m = joint_map(get_robot("pera5"), pera_chain())
    assert m.names == ("P_S", "Y_S", "P_E", "P_W", "Y_W")


def test_reading_inverts_the_encoders():
    b = Fixed()
    q = np.radians([10, 20, -30, 40, 50, 5, -7, 3])
    counts = np.asarray(b.encoders.counts(q))
    r = b.reading(1.0, counts)
    assert isinstance(r, Reading) and r.t == 1.0
    assert np.all(np.abs(r.q - q) <= np.asarray(b.encoders.quantisation_bound()) + 1e-12)


def test_end_stops_are_table_3_1():
    s = np.degrees(end_stops(pera_chain()))
    np.testing.assert_allclose(s[3], [-90, 55])
    np.testing.assert_allclose(s[-1], [0, 45])


def _layer(**kw):
    chain = pera_chain()
    return SafetyLayer(chain, joint_map(get_robot("pera3"), chain), **kw), chain


def test_saturation_clips_and_logs_onset_once():
    s, chain = _layer()
    c = np.zeros(8)
    c[2] = 20000.0
    out = s.saturate(0.5, c)
    assert out[2] == 16000.0
    s.saturate(0.505, c)
    assert [(f.t, f.kind) for f in s.faults] == [(0.5, "saturation")]
    assert "S3" in s.faults[0].detail
    s.saturate(0.51, np.zeros(8))
    s.saturate(0.515, -c)
    assert [f.t for f in s.faults] == [0.5, 0.515]
    assert s.saturate(0.52, -c)[2] == -16000.0


def test_end_stop_latches_safe_stop():
    s, chain = _layer()
    q = np.radians([10, 0, 0, 0, 0, 0, 0, 10])
    assert s.check(0.1, Reading(0.1, np.zeros(8), q))
    q[3] = math.radians(60)
    assert not s.check(0.2, Reading(0.2, np.zeros(8), q))
    assert s.mode == "safe_stop"
    assert [(f.t, f.kind) for f in s.faults] == [(0.2, "end_stop")]
    assert "P_E" in s.faults[0].detail
    assert s.q_hold[3] == pytest.approx(math.radians(55))
    # within the tolerance is not a hit
    s2, _ = _layer()
    q[3] = math.radians(55.4)
    assert s2.check(0.0, Reading(0.0, np.zeros(8), q))


def test_watchdog_holds_after_too_many_misses():
    s, _ = _layer(watchdog_misses=2, watchdog_window=5)
    for k, miss in enumerate([True, False, False, False, False, True, True]):
        s.deadline(k * 0.005, miss)
    assert s.running
    s.deadline(0.035, True)
    assert s.mode == "hold"
    kinds = [f.kind for f in s.faults]
    assert kinds.count("deadline_miss") == 4 and kinds[-1] == "watchdog"
    assert s.faults[-1].t == 0.035


def test_mismatched_joint_range_is_refused():
    robot = get_robot("pera3")
    import equinox as eqx

    bad = eqx.tree_at(lambda r: r.joint_limits, robot, robot.joint_limits.at[2, 1].set(1.0))
    with pytest.raises(InputError, match="spans"):
        joint_map(bad, pera_chain())
