"""One period of the real-time loop, as pure functions of arrays.

:class:`RunningPeriod` is the controller's side (the loop's hot path, one compiled call):
the measurement the controller declares, its torques and state update
(:func:`armctl.sim.control_step`), the hold law (Table 3.8) on the joints it does not
drive, the gripper's constant command (4.43) and torques -> counts by the chain.
:class:`PlantPeriod` is the simulated arm's side: the counts the boards hold for one
period turned into joint torques by the inverse chain, and the plant moved by
:func:`armctl.sim.hold_step`.  The real-time loop (:func:`armctl.hardware.run_loop`), the
simulated backend and the batched stand-in of the loop used for tuning all call these.
"""

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from ..sim import control_step, hold_step, plant_dynamics


class RunningPeriod(eqx.Module):
    """The controller, reference and chain of a running loop, and the hold law's gains.

    Called as ``period(t, q_arm, q_arm_prev, x_c, q_hold, Ts)`` it returns
    ``concatenate([u, x_c + Ts x_c_dot, counts])`` (one transfer to the host): ``u`` on
    the model's joints (N m), the next controller state, the unsaturated board counts.
    ``q_arm`` and ``q_arm_prev`` are this and the previous period's arm angles (the
    velocity is their backward difference), ``q_hold`` the hold law's targets.
    """

    controller: eqx.Module
    reference: eqx.Module | None
    chain: eqx.Module
    offset: Float[Array, " n"]
    Kp: Float[Array, " a"]
    Kd: Float[Array, " a"]
    index: tuple[int, ...] = eqx.field(static=True)
    gripper: int | None = eqx.field(static=True, default=None)
    gripper_motor: int | None = eqx.field(static=True, default=None)
    gripper_counts: float = eqx.field(static=True, default=0.0)

    def __call__(self, t, q_arm, q_arm_prev, x_c, q_hold, Ts):
        from ..control import PositionMeasurement, StateMeasurement

        controller = self.controller
        ix = jnp.asarray(self.index)
        qd_arm = (q_arm - q_arm_prev) / Ts
        q = q_arm[ix] + self.offset
        if controller.measurement is StateMeasurement:
            meas = StateMeasurement(q=q, qd=qd_arm[ix])
        else:
            meas = PositionMeasurement(q=q)
        ref = None if self.reference is None else self.reference.sample(t)
        u, x_next = control_step(controller, t, meas, ref, x_c, Ts)
        tau = (-self.Kp * (q_arm - q_hold) - self.Kd * qd_arm).at[ix].set(u)
        if self.gripper is not None:
            tau = tau.at[self.gripper].set(0.0)
        counts = self.chain.counts(tau, saturate=False)
        if self.gripper_motor is not None:
            counts = counts.at[self.gripper_motor].set(self.gripper_counts)
        return jnp.concatenate([u, x_next, counts])


class PlantPeriod(eqx.Module):
    """The simulated arm behind the boards for one period: ``period(t, q, p, counts) ->
    (q, p)`` after the counts are held for ``Ts`` (zero-order hold, ``substeps`` fixed
    steps of ``solver``)."""

    plant: eqx.Module
    chain: eqx.Module
    Ts: Float[Array, ""]
    index: tuple[int, ...] = eqx.field(static=True)
    solver: str = eqx.field(static=True, default="rk4")
    substeps: int = eqx.field(static=True, default=4)

    def __call__(self, t, q, p, counts):
        u = self.chain.torque_from_counts(counts)[jnp.asarray(self.index)]
        return hold_step(
            plant_dynamics(self.plant), self.solver, t, self.Ts, self.substeps, q, p, u
        )
