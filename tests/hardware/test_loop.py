"""Safety paths of the hardware loop with faults injected through the backend interface.

Slow: the first run compiles the plant step and the controller (tens of seconds on 2 cores).
"""

import time

import numpy as np
import pytest

import armctl  # noqa: F401
from armctl.control import SaturatedPBC
from armctl.hardware import (
    AbstractBackend,
    SafetyLayer,
    SimulatedPeraBackend,
    joint_map,
    run_loop,
)
from armctl.references import CircleReference
from armctl.robots import get_robot
from armctl.sim import Plant
from helpers import ALGEBRAIC

#: rad and N m: the loop on fine encoders against the sampled simulation of its plant: the
#: encoders' quantisation and round-off separate them (observed 1e-12 rad and 4e-10 N m)
LOOP_Q_TOL_RAD = 1e-7
LOOP_U_TOL_NM = 1e-5

pytestmark = pytest.mark.slow


class Injector(AbstractBackend):
    """Wraps a backend: shifts readings after ``shift_at`` periods, delays reads."""

    def __init__(self, inner, shift=None, shift_at=0, delay=0.0, delay_at=0):
        self.inner, self.chain, self.encoders = inner, inner.chain, inner.encoders
        self.shift, self.shift_at, self.delay, self.delay_at = shift, shift_at, delay, delay_at
        self.k = 0

    @property
    def simulated(self):
        return True

    def start(self):
        self.k = 0
        return self.inner.start()

    def read(self):
        self.k += 1
        if self.delay and self.k >= self.delay_at:
            time.sleep(self.delay)
        r = self.inner.read()
        if self.shift is not None and self.k >= self.shift_at:
            return self.reading(r.t, r.counts + self.shift)
        return r

    def write(self, counts):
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


def test_nominal_run_has_no_faults_and_gripper_holds(setup):
    robot, ctrl, backend = setup
    res = run_loop(backend, ctrl, CircleReference(), duration=0.5)
    assert res.mode == "run" and res.faults == []
    assert np.all(res.counts[:, backend.chain.motor_names.index("G")] == 18000.0)
    assert np.all(np.isfinite(res.u))


def test_end_stop_triggers_safe_stop_logged_with_time(setup):
    robot, ctrl, backend = setup
    shift = np.zeros(len(backend.chain.motors))
    shift[backend.chain.motor_names.index("S3")] = np.radians(100) / float(
        backend.encoders.resolution[2]
    )
    inj = Injector(backend, shift=shift, shift_at=20)
    # a 100-degree step is also an encoder jump (test_faults.py); switch that check off here
    safety = SafetyLayer(backend.chain, joint_map(robot, backend.chain), robot=robot, max_speed=1e9)
    res = run_loop(inj, ctrl, CircleReference(), duration=0.3, safety=safety)
    stops = [f for f in res.faults if f.kind == "end_stop"]
    assert len(stops) == 1 and stops[0].t == pytest.approx(20 * 0.005)
    assert "Y_S" in stops[0].detail
    assert res.mode == "safe_stop"
    assert np.all(np.isnan(res.u[20:])) and np.all(np.isfinite(res.u[:20]))


def test_missed_deadlines_trigger_watchdog_hold(setup):
    robot, ctrl, backend = setup
    # 20 Hz so that the undelayed periods meet their deadline on a slow machine
    slow = SimulatedPeraBackend(backend.plant, [0.0, 0.0, 0.0], rate=20.0)
    inj = Injector(slow, delay=0.06, delay_at=5)
    res = run_loop(inj, ctrl, CircleReference(), duration=1.0, rate=20.0, realtime=True)
    misses = [f for f in res.faults if f.kind == "deadline_miss"]
    dog = [f for f in res.faults if f.kind == "watchdog"]
    assert len(dog) == 1 and res.mode == "hold"
    assert len([m for m in misses if m.t <= dog[0].t]) == 6  # more than 5 of the last 20
    assert dog[0].t == pytest.approx(10 * 0.05)


def test_saturation_clips_to_board_limits_and_logs(setup):
    robot, ctrl, backend = setup
    big = SaturatedPBC(
        robot, alpha=[500, 500, 500], beta=[40, 30, 30], Kc=[1, 2, 0.1], Rc=[0.4, 0.11, 0.5]
    )
    res = run_loop(backend, big, CircleReference(), duration=0.1)
    lim = np.asarray(backend.chain.count_limits)
    assert np.all(np.abs(res.counts) <= lim + 1e-9)
    sat = [f for f in res.faults if f.kind == "saturation"]
    assert sat and sat[0].t == 0.0 and "16000" in sat[0].detail


def test_fine_encoders_reproduce_the_sampled_simulation(setup):
    """Counts out, counts in: with near-ideal encoders the loop is simulate(mode='sampled')."""
    from armctl.hardware import Encoders
    from armctl.sim import simulate

    robot, ctrl, backend = setup
    fine = Encoders(backend.chain, np.full(8, 1e-12))
    b = SimulatedPeraBackend(backend.plant, [0.0, 0.0, 0.0], encoders=fine)
    # 1e-12 rad per count overflows a 32-bit counter (a count_overflow fault): no limit here
    safety = SafetyLayer(b.chain, joint_map(robot, b.chain), robot=robot, count_range=np.inf)
    res = run_loop(b, ctrl, CircleReference(), duration=0.5, safety=safety)
    tr = simulate(
        backend.plant,
        ctrl,
        CircleReference(),
        [0.0, 0.0, 0.0],
        t1=0.5,
        mode="sampled",
        solver="rk4",
    )
    np.testing.assert_allclose(res.q, np.asarray(tr.q)[:100], atol=LOOP_Q_TOL_RAD)
    np.testing.assert_allclose(res.u, np.asarray(tr.u)[:100], atol=LOOP_U_TOL_NM)


def test_the_loop_reports_its_time_every_tenth_of_a_second_and_at_the_end(setup):
    robot, ctrl, backend = setup
    seen = []
    res = run_loop(backend, ctrl, CircleReference(), duration=0.52, on_time=seen.append)
    assert res.t.size == 104  # 0.52 s at 200 Hz
    np.testing.assert_allclose(seen, [0.1, 0.2, 0.3, 0.4, 0.5, 0.52], rtol=0, atol=ALGEBRAIC)
