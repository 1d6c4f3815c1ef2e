"""The laws of the PERA experiments (000 section 5.3) that are not a theorem of their own.

* :class:`GravityCompensation`: (5.10) ``u = dV/dq(q)``, the first experiment (§5.3.1).
* :class:`PhasedController`: one law per phase of the run (§5.3.2 and §5.3.4: the saturated
  law for set-point initialisation until t = 5 s, then the tracking law), ``x_c`` reset at
  every switch (``reset_times``).
* the 5-DoF experiment's correction (5.47) is :class:`armctl.control.ElbowYawCompensation`,
  beside the saturated law it corrects.

All follow the calling convention of :mod:`armctl.control._base`.
"""

from typing import ClassVar

import equinox as eqx
import jax
import jax.numpy as jnp

from ..errors import InputError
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


class PhasedController(AbstractController):
    """``controllers[k]`` acts from ``starts[k]`` (s) on; x_c is reset to 0 at each switch.

    All phases must read the same measurement and have the same state size (x_c carries
    over in shape, not in value).  ``lyapunov`` is the active phase's.
    """

    controllers: tuple[AbstractController, ...]
    starts: tuple[float, ...] = eqx.field(static=True)

    def __check_init__(self):
        if not self.controllers or len(self.controllers) != len(self.starts):
            raise InputError("phased controller: one start time per phase")
        if self.starts[0] != 0.0 or any(b <= a for a, b in zip(self.starts, self.starts[1:])):
            raise InputError("phased controller: start times must begin at 0 and increase")
        kinds = {c.measurement for c in self.controllers}
        if len(kinds) != 1:
            raise InputError("phased controller: every phase must read the same measurement")
        sizes = {c.state_size for c in self.controllers}
        if len(sizes) != 1:
            raise InputError(
                f"phased controller: every phase must have the same state size, got {sorted(sizes)}"
            )

    @property
    def measurement(self):  # type: ignore[override]
        return self.controllers[0].measurement

    @property
    def law(self) -> str:  # type: ignore[override]
        return " then ".join(c.law for c in self.controllers)

    @property
    def robot(self):
        return self.controllers[-1].robot  # type: ignore[attr-defined]

    @property
    def state_size(self) -> int:
        return self.controllers[0].state_size

    @property
    def reset_times(self) -> tuple[float, ...]:
        return tuple(self.starts[1:])

    def with_arm_reading(self, chain, q_arm) -> "PhasedController":
        """Each phase specialised on the start-up reading where it needs one (5.47)."""
        laws = tuple(
            c.with_arm_reading(chain, q_arm) if hasattr(c, "with_arm_reading") else c
            for c in self.controllers
        )
        return PhasedController(controllers=laws, starts=self.starts)

    def _index(self, t):
        if len(self.starts) == 1:
            return 0
        return jnp.sum(jnp.asarray(self.starts[1:]) <= t)

    def __call__(self, t, measurement, reference, x_c):
        branches = [(lambda args, c=c: c(t, args[0], args[1], args[2])) for c in self.controllers]
        return jax.lax.switch(self._index(t), branches, (measurement, reference, x_c))

    def lyapunov(self, q, p, reference, state):
        return jnp.asarray(jnp.nan)
