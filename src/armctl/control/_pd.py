"""The PERA's original joint controller (000 section 3.8, Table 3.8)."""

from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from ..robots import AbstractRobot, gravity_torque
from ._base import AbstractController
from ._gains import check_size
from ._measurement import StateMeasurement

#: Table 3.8 P and D gains per PERA joint (I = 0 for all joints).
TABLE_3_8 = {
    "R_S": (4.0, 0.5),
    "P_S": (4.0, 0.5),
    "Y_S": (40.0, 0.5),
    "P_E": (10.0, 1.0),
    "Y_E": (10.0, 1.0),
    "P_W": (10.0, 0.8),
    "Y_W": (10.0, 0.8),
}


class JointPD(AbstractController):
    """Independent joint PD: ``u = -K_p (q - q_d) - K_d (qd - qd_d)`` (+ optional gravity).

    On the PERA the velocity comes from differencing the encoder positions; on
    a plant that measures only positions the hardware layer supplies that
    estimate.  The original PERA code has no gravity compensation
    (``gravity_compensation=False``).
    """

    robot: AbstractRobot
    Kp: Float[Array, " n"] = eqx.field(converter=lambda x: jnp.asarray(x, dtype=float))
    Kd: Float[Array, " n"] = eqx.field(converter=lambda x: jnp.asarray(x, dtype=float))
    gravity_compensation: bool = eqx.field(static=True, default=False)
    measurement: ClassVar = StateMeasurement
    law: ClassVar[str] = "joint PD (original PERA controller, Table 3.8)"

    def __check_init__(self):
        check_size("Kp", self.law, self.Kp, self.robot.n)
        check_size("Kd", self.law, self.Kd, self.robot.n)

    def __call__(self, t, measurement, reference, state):
        u = -self.Kp * (measurement.q - reference.q) - self.Kd * (measurement.qd - reference.qd)
        if self.gravity_compensation:
            u = u + gravity_torque(self.robot, measurement.q)
        return u, state
