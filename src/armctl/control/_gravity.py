"""Gravity compensation, the PERA's first experiment (000 section 5.3.1, eq 5.10)."""

from typing import ClassVar

from ..robots import AbstractRobot, gravity_torque
from ._base import AbstractController
from ._measurement import PositionMeasurement


class GravityCompensation(AbstractController):
    """(5.10): ``u = dV/dq(q)`` at the measured q; the arm should stay where it is put."""

    robot: AbstractRobot
    measurement: ClassVar = PositionMeasurement
    law: ClassVar[str] = "gravity compensation (5.10)"

    def __call__(self, t, measurement, reference, x_c):
        return gravity_torque(self.robot, measurement.q), x_c
