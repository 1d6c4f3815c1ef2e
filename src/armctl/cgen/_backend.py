"""The generated C as a backend of :func:`armctl.sim.simulate` (``backend=C_BACKEND``)."""

from typing import Any, final

from ..sim import AbstractRunBackend
from ._runs import fixed_step_states


@final
class CBackend(AbstractRunBackend):
    """A fixed-step RK4 run computed by the generated C of its closed loop (compiled once per
    structure and kept in the cache); the states equal the JAX run's to round-off."""

    def states(self, plant, controller, reference, q0, qd0, **settings: Any) -> dict[str, Any]:
        return fixed_step_states(plant, controller, reference, q0, qd0, **settings)


#: The generated-C backend: ``simulate(..., backend=armctl.codegen.C_BACKEND)``.
C_BACKEND = CBackend()
