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

The law's parameters (its gains) are its fields, declared once with
:func:`armctl.control.param` (:mod:`armctl._params`); a scenario table's keys are those
fields, plus the ``table_params`` that a law's own ``from_table`` builder reads.
"""

import abc
from collections.abc import Callable, Mapping
from typing import Any, ClassVar, Self

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from .._params import Param
from .._repr import params_repr
from ._measurement import AbstractMeasurement


class AbstractController(eqx.Module):
    """Interface every controller implements.

    Class variables (each with a default, so that a subclass declares only what it has):

    - ``measurement``: what the law reads, :class:`PositionMeasurement` or
      :class:`StateMeasurement` (required);
    - ``law``: one line naming the law and its theorem;
    - ``saturated_gain``: the field that the saturation bound of 000 eq (5.7) applies to
      (``"alpha"``), or None;
    - ``table_params``, ``built_fields``: a scenario table's keys that are not plain fields,
      and the fields that :meth:`from_table` fills itself (:mod:`armctl._params`);
    - ``report``: the family of metrics a run of it adds beyond joint tracking (``"path"``,
      ``"direction"``), or None.
    """

    measurement: ClassVar[type[AbstractMeasurement]]
    law: ClassVar[str] = ""
    saturated_gain: ClassVar[str | None] = None
    table_params: ClassVar[Mapping[str, Param]] = {}
    built_fields: ClassVar[tuple[str, ...]] = ()
    report: ClassVar[str | None] = None

    @classmethod
    def from_table(cls, robot: Any, table: Mapping[str, Any]) -> Self:
        """The law for the internal model ``robot`` from a checked scenario table (its
        values already arrays of their declared shapes)."""
        return cls(robot=robot, **table)  # type: ignore[call-arg]

    @property
    def internal_model(self) -> Any:
        """The law's internal model robot (its ``robot`` field or property, by the convention
        of every law), or None for a law without one."""
        try:
            return self.robot  # type: ignore[attr-defined]
        except AttributeError:
            return None

    @property
    def reset_times(self) -> tuple[float, ...]:
        """Times at which the law's own phases switch and x_c is reset (s)."""
        return ()

    @property
    def work_terms(self) -> Callable | None:
        """``work_terms(t, q, qd, reference, x_c) -> [tau_g, ...]``: the torques of the law
        that should do no work (gyroscopic terms), or None for a law without any."""
        return None

    def with_arm_reading(self, chain: Any, q_arm: Any) -> Self:
        """The law after reading the arm at start-up (the elbow-yaw angle of 000 eq 5.47);
        ``self`` for laws that read nothing."""
        return self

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
    times = set(reference.reset_times) if reference is not None else set()
    times |= set(controller.reset_times)
    return tuple(sorted(float(t) for t in times))
