"""Two laws from the literature, written against armctl's public API only.

``SlotineLi`` is the passivity-based tracking law of Slotine and Li (1987): with the
reference velocity ``qd_r = qd_d - Lambda q~`` and the sliding variable ``s = qd - qd_r``,

    u = M(q) qdd_r + C(q, qd) qd_r + N(q) - K s,

and the storage function ``V = 1/2 s^T M(q) s + q~^T Lambda K q~`` decreases along the closed
loop, ``dV/dt = -q~dot^T K q~dot - q~^T Lambda K Lambda q~`` (M - 2C skew, K and Lambda
diagonal and positive).  It is not a law of either thesis.

``ComputedTorque`` is the inverse-dynamics law ``u = M(q) (qdd_d - Kd e_dot - Kp e) + C qd + N``:
it has no storage function of its own, so a run records its energy flows and makes no
passivity verdict.
"""

from typing import ClassVar

import jax.numpy as jnp
from jaxtyping import Array, Float

from armctl.control import AbstractController, StateMeasurement, as_gain_matrix, param
from armctl.robots import AbstractRobot, coriolis_matrix, gravity_torque


class SlotineLi(AbstractController):
    """Slotine-Li passivity-based tracking (Slotine and Li 1987), needs velocities."""

    robot: AbstractRobot
    K: Float[Array, "n n"] = param(
        unit="N m s/rad", positive=True, search=(0.1, 100.0),
        converter=as_gain_matrix, doc="damping on the sliding variable s",
    )  # fmt: skip
    Lambda: Float[Array, "n n"] = param(
        unit="1/s", positive=True, search=(0.5, 50.0),
        converter=as_gain_matrix, doc="bandwidth of the sliding surface s = 0",
    )  # fmt: skip
    measurement: ClassVar = StateMeasurement
    law: ClassVar[str] = "Slotine-Li passivity-based tracking"

    def __call__(self, t, measurement, reference, state):
        q, qd = measurement.q, measurement.qd
        e = q - reference.q
        qd_r = reference.qd - self.Lambda @ e
        qdd_r = reference.qdd - self.Lambda @ (qd - reference.qd)
        s = qd - qd_r
        M = self.robot.mass_matrix(q)
        u = M @ qdd_r + coriolis_matrix(self.robot, q, qd) @ qd_r
        return u + gravity_torque(self.robot, q) - self.K @ s, state

    def lyapunov(self, q, p, reference, state):
        """V = 1/2 s^T M s + q~^T Lambda K q~."""
        M = self.robot.mass_matrix(q)
        e = q - reference.q
        s = jnp.linalg.solve(M, p) - reference.qd + self.Lambda @ e
        return 0.5 * s @ M @ s + e @ self.Lambda @ self.K @ e


class ComputedTorque(AbstractController):
    """Computed-torque (inverse dynamics) tracking; no storage function."""

    robot: AbstractRobot
    Kp: Float[Array, " n"] = param(unit="1/s^2", positive=True, search=(1.0, 1e3))
    Kd: Float[Array, " n"] = param(unit="1/s", positive=True, search=(1.0, 100.0))
    measurement: ClassVar = StateMeasurement
    law: ClassVar[str] = "computed torque"

    def __call__(self, t, measurement, reference, state):
        q, qd = measurement.q, measurement.qd
        v = reference.qdd - self.Kd * (qd - reference.qd) - self.Kp * (q - reference.q)
        u = self.robot.mass_matrix(q) @ v + coriolis_matrix(self.robot, q, qd) @ qd
        return u + gravity_torque(self.robot, q), state
