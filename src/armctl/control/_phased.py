"""One law per phase of a run: :class:`PhasedController`.

* :class:`PhasedController`: one law per phase of the run (§5.3.2 and §5.3.4: the saturated
  law for set-point initialisation until t = 5 s, then the tracking law), ``x_c`` reset at
  every switch (``reset_times``).
* the 5-DoF experiment's correction (5.47) is :class:`armctl.control.ElbowYawCompensation`,
  beside the saturated law it corrects.

All follow the calling convention of :mod:`armctl.control._base`.
"""

from collections.abc import Mapping
from typing import ClassVar

import equinox as eqx
import jax
import jax.numpy as jnp

from .._params import REQUIRED, Param
from ..errors import InputError
from ._base import AbstractController


class PhasedController(AbstractController):
    """``controllers[k]`` acts from ``starts[k]`` (s) on; x_c is reset to 0 at each switch.

    All phases must read the same measurement and have the same state size (x_c carries
    over in shape, not in value).  ``lyapunov`` is the active phase's.
    """

    controllers: tuple[AbstractController, ...]
    starts: tuple[float, ...] = eqx.field(static=True)
    table_params: ClassVar[Mapping[str, Param]] = {
        "phases": Param("phases", default=REQUIRED, doc="[[controller.phases]] tables"),
    }
    built_fields: ClassVar[tuple[str, ...]] = ("controllers", "starts")

    @classmethod
    def from_table(cls, robot, table):
        """The phases' laws, each from its ``start`` on (``table["phases"]``: pairs of the
        start time and the built law)."""
        phases = table["phases"]
        return cls(
            controllers=tuple(c for _, c in phases), starts=tuple(float(s) for s, _ in phases)
        )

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
        return self.controllers[-1].internal_model

    @property
    def internal_model(self):
        return self.controllers[-1].internal_model

    @property
    def state_size(self) -> int:
        return self.controllers[0].state_size

    @property
    def reset_times(self) -> tuple[float, ...]:
        return tuple(self.starts[1:])

    def with_arm_reading(self, chain, q_arm) -> "PhasedController":
        """Each phase specialised on the start-up reading where it needs one (5.47)."""
        laws = tuple(c.with_arm_reading(chain, q_arm) for c in self.controllers)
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
