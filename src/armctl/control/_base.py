"""The controller calling convention (see ``docs/design.md``).

A controller is an immutable module.  With ``x_c`` its internal state
(shape ``(state_size,)``, possibly empty)::

    x_c0 = controller.init()
    u, x_c_dot = controller(t, measurement, reference_sample, x_c)

``t`` is time (s), ``measurement`` an instance of ``controller.measurement``,
``reference_sample`` whatever the reference gives at t (a
:class:`~armctl.references.JointSample` for joint-space laws, ``None`` for
task-space laws that hold their own targets), ``u`` the joint torques (N m).
In continuous-time simulation x_c is integrated with the plant; in sampled-data
runs and on hardware it is advanced by ``x_c + Ts * x_c_dot``.

``lyapunov(q, p, reference_sample, x_c)`` evaluates the storage function of the
theorem the law implements from the *true* plant state (for analysis only).
"""

import abc
from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from .._repr import params_repr
from ._measurement import AbstractMeasurement


class AbstractController(eqx.Module):
    """Interface every controller implements."""

    measurement: ClassVar[type[AbstractMeasurement]]
    law: ClassVar[str] = ""

    def __repr__(self) -> str:
        """The class and its parameters, small arrays by value (:mod:`armctl._repr`)."""
        return params_repr(self)

    @property
    def state_size(self) -> int:
        """Length of the internal state x_c."""
        return 0

    def init(self) -> Float[Array, " m"]:
        """Initial controller state (zeros; x_c(0) = 0 as in the thesis)."""
        return jnp.zeros(self.state_size)

    @abc.abstractmethod
    def __call__(
        self, t, measurement: AbstractMeasurement, reference, state: Float[Array, " m"]
    ) -> tuple[Float[Array, " n"], Float[Array, " m"]]:
        """Joint torques u and the controller state derivative."""

    def lyapunov(self, q, p, reference, state) -> Float[Array, ""]:
        """The theorem's storage function at the true state; NaN where none applies."""
        return jnp.asarray(jnp.nan)


def reset_times(controller, reference) -> tuple[float, ...]:
    """When x_c is reset to 0: the phase switches of the reference and of the controller."""
    times = set(getattr(reference, "reset_times", ()) if reference is not None else ())
    times |= set(getattr(controller, "reset_times", ()))
    return tuple(sorted(float(t) for t in times))
