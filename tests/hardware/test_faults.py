"""Faults injected through the hardware interface: each is detected,
logged with its time, and leads to the documented safe behaviour (``_safety.py``)."""

import numpy as np
import pytest

import armctl  # noqa: F401
from armctl.control import AbstractController, PositionMeasurement, SaturatedPBC
from armctl.errors import InputError, SafetyStop
from armctl.hardware import (
    AbstractBackend,
    SafetyLayer,
    SensorDropout,
    SimulatedPeraBackend,
    joint_map,
    run_loop,
)
from armctl.hardware._safety import SAFE_COUNTS
from armctl.references import CircleReference
from armctl.robots import get_robot
from armctl.sim import Plant

pytestmark = pytest.mark.slow

TS = 0.005


class Faulty(AbstractBackend):
    """Wraps a backend; from period ``at`` on, ``fault(k, reading)`` alters each read."""

    def __init__(self, inner, fault, at):
        self.inner, self.chain, self.encoders = inner, inner.chain, inner.encoders
        self.fault, self.at, self.k = fault, at, 0
        self.written: list[np.ndarray] = []

    @property
    def simulated(self):
        return True

    def start(self):
        self.k, self.written = 0, []
        return self.inner.start()

    def read(self):
        self.k += 1
        r = self.inner.read()
        return self.fault(self, r) if self.k >= self.at else r

    def write(self, counts):
        self.written.append(np.array(counts, dtype=float))
        self.inner.write(counts)

    def stop(self):
        self.inner.stop()


@pytest.fixture(scope="module")
def setup():
    robot = get_robot("pera3")
    ctrl = SaturatedPBC(
        robot, alpha=[11, 1.7, 6], beta=[40, 30, 30], Kc=[1, 2, 0.1], Rc=[0.4, 0.11, 0.5]
    )
    backend = SimulatedPeraBackend(Plant(robot, sensors="position"), [0.0, 0.0, 0.0])
    return robot, ctrl, backend


def _kinds(res):
    return [f.kind for f in res.faults if f.kind not in ("saturation", "deadline_miss")]


def _motor(backend, name):
    return backend.chain.motor_names.index(name)


def test_sensor_dropout_uses_the_last_reading_then_holds(setup):
    robot, ctrl, backend = setup

    def drop(b, r):
        raise SensorDropout("USB timeout")

    res = run_loop(Faulty(backend, drop, at=10), ctrl, CircleReference(), duration=0.2)
    drops = [f for f in res.faults if f.kind == "sensor_dropout"]
    assert drops[0].t == pytest.approx(10 * TS) and "USB timeout" in drops[0].detail
    assert res.mode == "hold"
    hold = [f for f in drops if "holding" in f.detail]
    assert len(hold) == 1 and hold[0].t == pytest.approx(12 * TS)  # 3 in a row
    # the held periods repeat the last good reading
    np.testing.assert_array_equal(res.q_arm[10], res.q_arm[9])
    assert np.all(np.isnan(res.u[12:])) and np.all(np.isfinite(res.counts))


def test_non_finite_counts_are_a_dropout(setup):
    robot, ctrl, backend = setup

    def nan(b, r):
        c = r.counts.copy()
        c[_motor(b, "S3")] = np.nan
        return b.reading(r.t, c)

    res = run_loop(Faulty(backend, nan, at=5), ctrl, CircleReference(), duration=0.1)
    assert _kinds(res)[0] == "sensor_dropout" and "S3" in res.faults[0].detail
    assert res.mode == "hold"


def test_encoder_jump_is_a_safe_stop(setup):
    robot, ctrl, backend = setup

    def jump(b, r):
        c = r.counts.copy()
        c[_motor(b, "S3")] += np.radians(15) / float(b.encoders.resolution[_motor(b, "S3")])
        return b.reading(r.t, c)

    res = run_loop(Faulty(backend, jump, at=20), ctrl, CircleReference(), duration=0.2)
    jumps = [f for f in res.faults if f.kind == "encoder_jump"]
    assert len(jumps) == 1 and jumps[0].t == pytest.approx(20 * TS)
    assert "Y_S" in jumps[0].detail and res.mode == "safe_stop"
    assert np.all(np.isnan(res.u[20:])) and np.all(np.isfinite(res.u[:20]))


def test_count_overflow_is_a_safe_stop(setup):
    robot, ctrl, backend = setup

    def wrap(b, r):
        c = r.counts.copy()
        c[_motor(b, "E1")] = 2.0**31
        return b.reading(r.t, c)

    res = run_loop(Faulty(backend, wrap, at=7), ctrl, CircleReference(), duration=0.1)
    assert _kinds(res) == ["count_overflow"] and res.faults[0].t == pytest.approx(7 * TS)
    assert res.mode == "safe_stop" and "E1" in res.faults[0].detail


def test_frozen_encoder_holds_when_the_torque_moves(setup):
    robot, ctrl, backend = setup
    state = {}

    def freeze(b, r):
        c = r.counts.copy()
        i = _motor(b, "S3")
        state.setdefault("c", c[i])
        c[i] = state["c"]  # Y_S stops answering while the circle asks it to move
        return b.reading(r.t, c)

    res = run_loop(Faulty(backend, freeze, at=200), ctrl, CircleReference(), duration=2.5)
    frozen = [f for f in res.faults if f.kind == "frozen_encoder"]
    assert len(frozen) == 1 and "Y_S" in frozen[0].detail and res.mode == "hold"
    # it needs 100 still periods and a torque change of 10 % of the limit: not before 0.5 s
    assert frozen[0].t >= 200 * TS + 100 * TS - 1e-9


def test_a_still_arm_is_not_a_frozen_encoder(setup):
    """At rest with a constant torque the counts do not change: no fault."""
    robot, ctrl, backend = setup
    from armctl.control import GravityCompensation

    res = run_loop(backend, GravityCompensation(robot), None, duration=1.0)
    assert _kinds(res) == [] and res.mode == "run"


class NaNAfter(AbstractController):
    """A controller that returns NaN from t = 0.05 s on."""

    inner: SaturatedPBC
    measurement = PositionMeasurement

    @property
    def robot(self):
        return self.inner.robot

    @property
    def state_size(self):
        return self.inner.state_size

    def __call__(self, t, m, ref, x):
        u, xd = self.inner(t, m, ref, x)
        import jax.numpy as jnp

        return jnp.where(t >= 0.05, jnp.nan, u), xd


def test_controller_nan_is_never_written(setup):
    robot, ctrl, backend = setup
    spy = Faulty(backend, lambda b, r: r, at=10**9)
    res = run_loop(spy, NaNAfter(ctrl), CircleReference(), duration=0.1)
    nan = [f for f in res.faults if f.kind == "controller_nan"]
    assert len(nan) == 1 and nan[0].t == pytest.approx(10 * TS) and res.mode == "hold"
    assert all(np.all(np.isfinite(c)) for c in spy.written)
    assert np.all(np.isnan(res.u[10:])) and np.all(np.isfinite(res.u[:10]))


class BadStart(Faulty):
    """A backend whose start-up reading is altered by ``fault(backend, reading)``."""

    def start(self):
        self.k, self.written = 0, []
        return self.fault(self, self.inner.start())


@pytest.mark.parametrize("value", [np.nan, np.inf, 2.0**31, -1e300])
def test_a_bad_first_reading_is_never_used(setup, value):
    """The start-up reading is period 0 and the hold target: a NaN, infinite or overflowed
    count there refuses to start, and nothing is written."""
    robot, ctrl, backend = setup

    def bad(b, r):
        c = r.counts.copy()
        c[_motor(b, "E1")] = value
        return b.reading(r.t, c)

    spy = BadStart(backend, bad, at=0)
    with pytest.raises(SafetyStop, match="first reading.*E1.*not started"):
        run_loop(spy, ctrl, CircleReference(), duration=0.05)
    assert spy.written == []


def test_a_dropout_at_start_is_a_safety_stop(setup):
    robot, ctrl, backend = setup

    def drop(b, r):
        raise SensorDropout("USB timeout")

    spy = BadStart(backend, drop, at=0)
    with pytest.raises(SafetyStop, match="no first reading.*USB timeout"):
        run_loop(spy, ctrl, CircleReference(), duration=0.05)
    assert spy.written == []


def test_saturate_never_passes_a_non_finite_count(setup):
    """A NaN or infinite count becomes SAFE_COUNTS, the fault is logged once and holds."""
    robot, ctrl, backend = setup
    chain = backend.chain
    safety = SafetyLayer(chain, joint_map(robot, chain), robot=robot)
    safety.start(backend.start())
    counts = np.full(len(chain.motors), 100.0)
    counts[_motor(backend, "S1")] = np.nan
    counts[_motor(backend, "G")] = -np.inf
    for k in range(3):
        out = safety.saturate(k * TS, counts)
        assert np.all(np.isfinite(out)) and np.all(np.abs(out) <= np.asarray(chain.count_limits))
        assert (
            out[_motor(backend, "S1")] == SAFE_COUNTS and out[_motor(backend, "G")] == SAFE_COUNTS
        )
    nan = [f for f in safety.faults if f.kind == "command_nan"]
    assert len(nan) == 1 and "S1" in nan[0].detail and "G" in nan[0].detail
    assert safety.mode == "hold"


def test_a_rigid_joint_the_encoders_cannot_count_is_refused(setup):
    """Y_E = 1e308 rad (pera3 has no Y_E: it is rigid) gave NaN counts in every period."""
    robot, ctrl, backend = setup
    q_arm = np.zeros(len(backend.chain.joints))
    for value, match in ((1e308, "end stops"), (np.nan, "finite")):
        q_arm[backend.chain.joint_index("Y_E")] = value
        with pytest.raises(InputError, match=match):
            SimulatedPeraBackend(Plant(robot, sensors="position"), [0.0] * 3, q_arm=q_arm)
