"""The energy record of a sampled-data run (:mod:`armctl.sim._energy`): it closes on a
correct loop, and its workless check fails on a loop that holds its gyroscopic torque
longer than a sample, while the per-sample power check (``work_checks``) cannot see it."""

from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest

from armctl.control import AbstractController, StateMeasurement, TransposeJacobian
from armctl.report import load_claims
from armctl.scenario import build, load_scenario
from armctl.sim import energy_record, held_work, sampled_energy, simulate, workless_bound

RATE, T1 = 200.0, 1.0
#: The drawing topic's workless claim: its check is the one the report applies.
CLAIM = "001-3.11-drawing-gyroscopic-workless"


class HeldGyroscopic(AbstractController):
    """A broken loop: the transpose-Jacobian law whose gyroscopic torque is computed anew
    only every ``every`` samples and held in between (its state: the held torque and a
    sample count).  It reports the torque it applies."""

    base: TransposeJacobian
    every: int = eqx.field(static=True)
    period: float = eqx.field(static=True)
    measurement: ClassVar = StateMeasurement
    law: ClassVar[str] = "transpose Jacobian with a held gyroscopic torque"

    @property
    def state_size(self):
        return self.base.robot.n + 1

    def init(self):
        return jnp.zeros(self.state_size)

    def _held(self, t, q, qd, state):
        fresh = self.base.energy_terms(t, q, qd, None, None)["gyroscopic_0"][1]
        new = jnp.mod(state[-1], self.every) < 0.5
        return jnp.where(new, fresh, state[:-1]), new

    def __call__(self, t, measurement, reference, state):
        q, qd = measurement.q, measurement.qd
        tau, _ = self._held(t, q, qd, state)
        terms = self.base.energy_terms(t, q, qd, None, None)
        u = sum(v for k, (_, v) in terms.items() if k != "gyroscopic_0") + tau
        nxt = jnp.concatenate([tau, state[-1:] + 1.0])
        return u, (nxt - state) / self.period

    def energy_terms(self, t, q, qd, reference, state):
        out = dict(self.base.energy_terms(t, q, qd, None, None))
        out["gyroscopic_0"] = ("gyroscopic", self._held(t, q, qd, state)[0])
        return out

    def lyapunov(self, q, p, reference, state):
        return self.base.lyapunov(q, p, reference, None)

    def work_terms(self, t, q, qd, reference, state):
        return [self.base.energy_terms(t, q, qd, None, None)["gyroscopic_0"][1]]


def _run(controller):
    s = build(load_scenario("planar2-gyro-kg-sweep", ["controller.gyro_gain=100"]))
    kw = dict(t1=T1, mode="sampled", rate=RATE, substeps=4, solver="rk4")
    traj = simulate(s.plant, controller(s.controller), None, s.q0, s.qd0, **kw)
    rec = sampled_energy(traj, s.plant, controller(s.controller), rate=RATE, substeps=4,
                         phases=[("first", 0.0, 0.5), ("second", 0.5, T1)])  # fmt: skip
    return traj, rec


@pytest.fixture(scope="module")
def correct():
    return _run(lambda c: c)


@pytest.fixture(scope="module")
def broken():
    return _run(lambda c: HeldGyroscopic(base=c, every=5, period=1.0 / RATE))


def _workless_check():
    (claim,) = [c for t in load_claims() for c in t.claims if c.id == CLAIM]
    return claim.check


def test_the_record_closes_on_a_correct_loop(correct):
    _, rec = correct
    run = rec.run
    assert run.holds == int(RATE * T1) and [p.phase for p in rec.phases] == ["first", "second"]
    assert set(rec.roles.values()) == {"conservative", "damping", "compensation", "gyroscopic"}
    assert abs(run.residual) <= 1e-9  # the arm's balance: every joule accounted for
    assert run.dissipation == 0.0  # planar2's plant has no friction
    # the storage falls by what the damping took out, up to what the hold explains
    assert run.storage_change < -0.1 and abs(run.storage_residual) <= run.hold_band
    # what is left is the hold: the potentials' second-order share and the gyroscopic
    # term's held work
    rest = run.storage_residual - run.hold_error - run.work["gyroscopic_0"]
    assert abs(rest) <= 0.1 * run.hold_band
    # the phases add up to the run
    assert sum(p.storage_change for p in rec.phases) == pytest.approx(run.storage_change)


def test_the_held_gyroscopic_work_is_within_the_hold_on_a_correct_loop(correct):
    _, rec = correct
    W, B = rec.run.work["gyroscopic_0"], rec.run.workless_bound["gyroscopic_0"]
    assert W != 0.0 and abs(W) <= B  # the hold does work, the loop none beyond it
    assert _workless_check().holds(W, band=B)


def test_the_workless_check_fails_on_a_loop_that_holds_the_torque(broken):
    traj, rec = broken
    # the per-sample power of the formula is zero whatever the loop does
    assert np.max(np.abs(np.asarray(traj.work_checks))) < 1e-12
    # the held work of what the loop applied is not
    W, B = rec.run.work["gyroscopic_0"], rec.run.workless_bound["gyroscopic_0"]
    assert abs(W) > 2 * B
    assert not _workless_check().holds(W, band=B)
    assert abs(rec.run.residual) <= 1e-9  # the record still accounts for every joule


def test_held_work_and_bound_by_hand():
    q = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.2]])
    qd = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    tau = np.array([[[0.0, 2.0]], [[3.0, 0.0]]])  # each orthogonal to qd at its sample
    np.testing.assert_allclose(held_work(tau, q)[:, 0], [0.0, 0.0])
    np.testing.assert_allclose(workless_bound(tau, q, qd, 0.1)[:, 0], [0.0, 3 * 0.1])
    rec = energy_record([0.0, 0.1, 0.2], [0.0, 1.0, 1.5], held_work(tau, q),
                        {"g": "gyroscopic"}, dissipation=[0.0, 0.5])  # fmt: skip
    assert rec.run.residual == pytest.approx(1.5 + 0.5)
    with pytest.raises(ValueError, match="no role"):
        energy_record([0.0, 0.1], [0.0, 0.0], [[0.0]], {"g": "heat"}, dissipation=[0.0])
