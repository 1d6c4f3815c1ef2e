"""The simulated plant: a robot model plus the imperfections of a real arm.

State (q, p) in canonical coordinates (000 eq 2.15) with input torque u and

    qd = M^-1 p,  pdot = -dH/dq - D qd - F_c tanh(qd / v_c) + u_applied,

``D = diag(viscous)`` (N m s/rad) and Coulomb friction ``F_c = coulomb`` (N m)
smoothed over ``coulomb_velocity`` (rad/s) so the right-hand side stays
differentiable.  With ``saturate=True`` the applied torque is clipped to the
robot's torque limits (an actuator that cannot give more).  ``sensors`` says what
the plant measures: ``"state"`` (positions and velocities) or ``"position"`` (encoders
only, like the PERA); a controller that needs velocities is refused on the latter.  The plant's
``robot`` may differ from the controller's model (e.g. 20 % heavier links).
"""

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from .. import _linalg
from .._types import as_float
from ..control import PositionMeasurement, StateMeasurement
from ..robots import AbstractRobot, gravity_torque, kinetic_energy_gradient


class Plant(eqx.Module):
    """A robot with optional viscous damping, Coulomb friction and torque saturation."""

    robot: AbstractRobot
    viscous: Float[Array, " n"] = eqx.field(default=0.0, converter=as_float)
    coulomb: Float[Array, " n"] = eqx.field(default=0.0, converter=as_float)
    coulomb_velocity: float = eqx.field(static=True, default=1e-3)
    saturate: bool = eqx.field(static=True, default=False)
    sensors: str = eqx.field(static=True, default="state")

    def __check_init__(self):
        from ..errors import InputError

        if self.sensors not in ("state", "position"):
            raise InputError(f"plant: sensors must be 'state' or 'position', not '{self.sensors}'")

        for name in ("viscous", "coulomb"):
            v = getattr(self, name)
            if v.ndim > 1 or (v.ndim == 1 and v.shape[0] != self.robot.n):
                raise InputError(f"plant: '{name}' must be a number or one value per joint")
            if not isinstance(v, jax.core.Tracer) and bool(jnp.any(v < 0)):
                raise InputError(f"plant: '{name}' friction must be non-negative")

    @property
    def n(self) -> int:
        return self.robot.n

    def applied_torque(self, u: Float[Array, " n"]) -> Float[Array, " n"]:
        """The torque the actuators actually give for a command u."""
        if self.saturate:
            lim = self.robot.torque_limits
            return jnp.clip(u, -lim, lim)
        return u

    def friction(self, qd: Float[Array, " n"]) -> Float[Array, " n"]:
        """Viscous plus smoothed Coulomb friction torque (opposes motion), N m."""
        return self.viscous * qd + self.coulomb * jnp.tanh(qd / self.coulomb_velocity)

    def dynamics(self, q, p, u) -> tuple[Float[Array, " n"], Float[Array, " n"]]:
        """(qd, pdot) for a commanded torque u."""
        # one M(q) (unrolled Cholesky); -dH/dq at fixed p = dT/dq at fixed qd - N(q), both
        # by the recursive pass for DH robots (autodiff of M and V otherwise)
        M = self.robot.mass_matrix(q)
        qd = _linalg.solve_spd(M, p)
        dT = kinetic_energy_gradient(self.robot, q, qd)
        pdot = dT - gravity_torque(self.robot, q) - self.friction(qd) + self.applied_torque(u)
        return qd, pdot

    def velocity(self, q, p) -> Float[Array, " n"]:
        return _linalg.solve_spd(self.robot.mass_matrix(q), p)

    def measure(self, kind: type, q, p):
        """The measurement of type ``kind`` from the true state (ideal sensors)."""
        if kind is StateMeasurement:
            return StateMeasurement(q=q, qd=self.velocity(q, p))
        return PositionMeasurement(q=q)
