"""What a controller reads: the measurement types.

A controller declares the measurement it consumes as the class variable
``measurement``.  The simulator and the hardware interface build exactly that
type, so a controller that needs only positions never receives a velocity, and
a controller that needs velocities cannot be run where none is measured.
"""

import equinox as eqx
from jaxtyping import Array, Float


class AbstractMeasurement(eqx.Module):
    """Sensor readings in joint units at one sampling instant."""

    q: eqx.AbstractVar[Float[Array, " n"]]


class PositionMeasurement(AbstractMeasurement):
    """Joint positions only (rad): what the PERA's encoders give."""

    q: Float[Array, " n"]


class StateMeasurement(AbstractMeasurement):
    """Joint positions (rad) and velocities (rad/s)."""

    q: Float[Array, " n"]
    qd: Float[Array, " n"]


def needs_velocity(controller) -> bool:
    """Whether a controller consumes :class:`StateMeasurement`."""
    return controller.measurement is StateMeasurement
