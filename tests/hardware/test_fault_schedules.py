"""The hardware path under random fault schedules, property-tested with hypothesis.

A schedule is a handful of faults at random periods, the first included: sensor dropouts,
NaN/infinite or huge counts, encoder jumps, frozen encoders, a controller that returns NaN
and late periods that expire the watchdog.  Whatever the schedule, every count written to
the boards is finite and inside its board's limit (3.11)/(3.12), and every torque those
counts apply is inside (3.14)/(5.39); a start-up reading that fails the sensor checks
writes nothing at all.

The budget: ``EXAMPLES`` schedules of ``PERIODS`` periods each (15-40 s, compile included,
on a shared 2-core machine), derandomized; ``ARMCTL_FUZZ_SCALE=N`` runs N times as many
(``docs/reliability.md``).
"""

import math
import os

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import event as note_event
from hypothesis import strategies as st

import armctl  # noqa: F401
from armctl.control import AbstractController, PositionMeasurement, SaturatedPBC
from armctl.errors import SafetyStop
from armctl.hardware import (
    AbstractBackend,
    SafetyLayer,
    SensorDropout,
    SimulatedPeraBackend,
    joint_map,
    run_loop,
)
from armctl.references import CircleReference
from armctl.robots import get_robot
from armctl.sim import Plant
from helpers import ALGEBRAIC, rounded

pytestmark = pytest.mark.slow

RATE = 200.0
TS = 1.0 / RATE
#: periods per schedule: long enough for a frozen encoder (100 still periods) to be caught
PERIODS = 140
SCALE = int(os.environ.get("ARMCTL_FUZZ_SCALE", "1"))
#: the default budget, schedules
EXAMPLES = 30
#: (3.14) and (5.39) as printed (N m), to 2 decimals
PRINTED_LIMITS = {"P_S": 18.77, "Y_S": 3.32, "P_E": 7.72}
PRINTED_WRIST = 1.95
#: a written command's lateness that misses its deadline, periods
LATE = 1.5


class Clock:
    """A virtual clock for ``run_loop(realtime=True)``: sleeping advances it, nothing else."""

    def __init__(self):
        self.now = 0.0

    def __call__(self) -> float:
        return self.now

    def sleep(self, dt: float) -> None:
        self.now += max(dt, 0.0) + 1e-12


class Scheduled(AbstractBackend):
    """Wraps a backend and applies a fault schedule to its readings, its clock and writes."""

    def __init__(self, inner, events, clock):
        self.inner, self.chain, self.encoders = inner, inner.chain, inner.encoders
        self.events, self.clock = events, clock
        self.k, self.written, self.frozen = 0, [], {}

    @property
    def simulated(self):
        return True

    def start(self):
        self.k, self.written, self.frozen = 0, [], {}
        return self._alter(self.inner.start())

    def read(self):
        self.k += 1
        return self._alter(self.inner.read())

    def _alter(self, r):
        k, c = self.k, np.array(r.counts, dtype=float)
        for e in self.events:
            kind, at = e["kind"], e["at"]
            if kind == "dropout" and at <= k < at + e["n"]:
                raise SensorDropout(f"scheduled dropout at period {k}")
            if kind in ("nan", "huge") and at == k:
                c[e["motor"]] = e["value"]
            elif kind == "jump" and at <= k:
                c[e["motor"]] += e["value"]
            elif kind == "freeze" and at <= k:
                c[e["motor"]] = self.frozen.setdefault(e["motor"], c[e["motor"]])
        return self.reading(r.t, c)

    def write(self, counts):
        self.written.append(np.array(counts, dtype=float))
        if any(e["kind"] == "late" and e["at"] <= self.k < e["at"] + e["n"] for e in self.events):
            self.clock.now += LATE * TS
        self.inner.write(counts)

    def stop(self):
        self.inner.stop()


#: from this controller time on (s) the controller returns NaN; set per schedule
NAN_FROM = {"t": math.inf}


def _nan_now(t):
    return np.asarray(float(t) >= NAN_FROM["t"])


class ScheduledNaN(AbstractController):
    """The saturated PBC, NaN from ``NAN_FROM["t"]`` on (read at run time: compiled once)."""

    inner: SaturatedPBC
    measurement = PositionMeasurement

    @property
    def robot(self):
        return self.inner.robot

    @property
    def state_size(self):
        return self.inner.state_size

    def init(self):
        return self.inner.init()

    def __call__(self, t, m, ref, x):
        u, xd = self.inner(t, m, ref, x)
        flag = jax.pure_callback(_nan_now, jax.ShapeDtypeStruct((), jnp.bool_), t)
        return jnp.where(flag, jnp.nan, u), xd


@pytest.fixture(scope="module")
def rig():
    robot = get_robot("pera3")
    law = SaturatedPBC(
        robot, alpha=[11, 1.7, 6], beta=[40, 30, 30], Kc=[1, 2, 0.1], Rc=[0.4, 0.11, 0.5]
    )
    backend = SimulatedPeraBackend(Plant(robot, sensors="position"), [0.0, 0.0, 0.0], rate=RATE)
    chain = backend.chain
    safety = SafetyLayer(chain, joint_map(robot, chain), rate=RATE, robot=robot)
    lo, hi = (np.asarray(x) for x in chain.torque_limits())
    T_lo, T_hi = (np.asarray(x) for x in chain.motor_torque_limits())
    torque = jax.jit(lambda c: chain.torque_from_counts(c))
    return dict(
        robot=robot,
        ctrl=ScheduledNaN(law),
        ref=CircleReference(),
        backend=backend,
        safety=safety,
        chain=chain,
        limits=np.asarray(chain.count_limits),
        tau_lo=lo,
        tau_hi=hi,
        T_lo=T_lo,
        T_hi=T_hi,
        torque=torque,
    )


N_MOTORS = 8
later = st.integers(1, PERIODS - 1)
at = st.integers(-20, PERIODS - 1).map(lambda k: max(k, 0))  # about 1 fault in 8 at start-up
motor = st.integers(0, N_MOTORS - 1)
huge = st.builds(
    lambda e, s: s * 10.0**e, st.floats(4.0, 308.0, allow_nan=False), st.sampled_from([-1, 1])
)
event = st.one_of(
    st.fixed_dictionaries({"kind": st.just("dropout"), "at": at, "n": st.integers(1, 5)}),
    st.fixed_dictionaries(
        {
            "kind": st.just("nan"),
            "at": at,
            "motor": motor,
            "value": st.sampled_from([np.nan, np.inf, -np.inf]),
        }
    ),
    st.fixed_dictionaries({"kind": st.just("huge"), "at": at, "motor": motor, "value": huge}),
    st.fixed_dictionaries(
        {
            "kind": st.just("jump"),
            "at": later,
            "motor": motor,
            "value": st.floats(-2e5, 2e5, allow_nan=False),
        }
    ),
    st.fixed_dictionaries({"kind": st.just("freeze"), "at": at, "motor": motor}),
    st.fixed_dictionaries({"kind": st.just("controller_nan"), "at": at}),
    st.fixed_dictionaries({"kind": st.just("late"), "at": at, "n": st.integers(1, 12)}),
)


def _check_written(rig, written: list[np.ndarray]) -> None:
    chain = rig["chain"]
    for k, c in enumerate(written):
        assert np.all(np.isfinite(c)), (k, c)
        assert np.all(np.abs(c) <= rig["limits"]), (k, c)
        tau = np.asarray(rig["torque"](jnp.asarray(c)))
        assert np.all(tau >= rig["tau_lo"] - ALGEBRAIC) and np.all(
            tau <= rig["tau_hi"] + ALGEBRAIC
        ), (k, tau)
        T = np.asarray(chain.motor_torque(tau))
        assert np.all(T >= rig["T_lo"] - ALGEBRAIC) and np.all(T <= rig["T_hi"] + ALGEBRAIC)
        for name, limit in PRINTED_LIMITS.items():
            assert abs(tau[chain.joint_index(name)]) <= limit + rounded(2), (k, name, tau)
        u4, u5 = tau[chain.joint_index("P_W")], tau[chain.joint_index("Y_W")]
        assert abs(u4 + u5) <= PRINTED_WRIST + rounded(2) and abs(u4 - u5) <= (
            PRINTED_WRIST + rounded(2)
        )


@given(events=st.lists(event, max_size=5))
@settings(
    max_examples=EXAMPLES * SCALE,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    derandomize=True,
    phases=[Phase.explicit, Phase.reuse, Phase.generate],
)
def test_no_schedule_of_faults_writes_an_unsafe_count(rig, events):
    """Every count written is finite and within its board's limits, every applied torque
    within (3.14)/(5.39), whatever faults happen when; a bad first reading writes nothing."""
    clock = Clock()
    spy = Scheduled(rig["backend"], events, clock)
    nan_at = [e["at"] for e in events if e["kind"] == "controller_nan"]
    NAN_FROM["t"] = min(nan_at) * TS if nan_at else math.inf
    try:
        res = run_loop(
            spy,
            rig["ctrl"],
            rig["ref"],
            duration=PERIODS * TS,
            rate=RATE,
            realtime=True,
            safety=rig["safety"],
            spin=0.0,
            clock=clock,
            sleep=clock.sleep,
        )
    except SafetyStop:
        note_event("refused at start-up")
        assert spy.written == []  # refused at start-up: nothing was commanded
        assert any(e["at"] == 0 and e["kind"] in ("dropout", "nan", "huge") for e in events)
        return
    finally:
        NAN_FROM["t"] = math.inf
    note_event(f"final mode {res.mode}")
    for kind in sorted({f.kind for f in res.faults}):
        note_event(f"fault {kind}")
    assert len(spy.written) == PERIODS
    np.testing.assert_array_equal(np.asarray(spy.written), res.counts)
    _check_written(rig, spy.written)
    for e in events:  # a non-finite count after the start is seen as a dropout that period
        if e["kind"] == "nan" and e["at"] > 0:
            assert any(
                f.kind == "sensor_dropout" and f.t == pytest.approx(e["at"] * TS)
                for f in res.faults
            )


def test_the_property_can_fail(rig):
    """The check itself catches an unsafe command: a NaN, a count past the limit."""
    ok = np.zeros(N_MOTORS)
    _check_written(rig, [ok])
    for bad in (np.nan, 16001.0):
        c = ok.copy()
        c[0] = bad
        with pytest.raises(AssertionError):
            _check_written(rig, [c])
