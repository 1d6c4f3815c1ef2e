"""The PERA's original joint controller (000 section 3.8, Table 3.8)."""

from typing import ClassVar

from jaxtyping import Array, Float

from .._params import param
from .._types import as_float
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
    # signs are free: the original PERA gains are positive, but a negative gain is a choice
    Kp: Float[Array, " n"] = param(
        unit="N m/rad", search=(0.1, 100.0), doc="position gain per joint", converter=as_float
    )
    Kd: Float[Array, " n"] = param(
        unit="N m s/rad", search=(0.01, 10.0), doc="velocity gain per joint", converter=as_float
    )
    gravity_compensation: bool = param(
        static=True, default=False, doc="add dV/dq(q) (the original PERA code has none)"
    )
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
