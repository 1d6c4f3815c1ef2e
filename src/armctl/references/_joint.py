"""Joint-space references q_d(t) with derivatives by autodiff.

A reference is an immutable module with a ``position(t)`` method; ``sample(t)``
returns a :class:`JointSample` (q_d, qd_d, qdd_d) from nested forward-mode
derivatives, so every reference is as smooth as its formula and needs no
hand-written derivative.
"""

import abc
import math
from collections.abc import Mapping
from typing import Any, ClassVar, Self

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from .._params import REQUIRED, Param, param
from .._repr import params_repr
from .._types import as_float
from ..errors import InputError


class JointSample(eqx.Module):
    """Desired joint position (rad), velocity (rad/s) and acceleration (rad/s^2) at one t."""

    q: Float[Array, " n"]
    qd: Float[Array, " n"]
    qdd: Float[Array, " n"]


class AbstractJointReference(eqx.Module):
    """A desired joint trajectory t -> q_d(t).

    Its parameters are its fields (:mod:`armctl._params`); ``table_params`` and
    ``built_fields`` are as for :class:`armctl.control.AbstractController`.
    """

    table_params: ClassVar[Mapping[str, Param]] = {}
    built_fields: ClassVar[tuple[str, ...]] = ()

    @classmethod
    def from_table(cls, robot: Any, table: Mapping[str, Any]) -> Self:
        """The reference for ``robot`` from a checked scenario table."""
        return cls(**table)

    @property
    def repeat_period(self) -> float | None:
        """The time over which the reference repeats (s), or None.  The saturation bound
        is evaluated over one period (else over the whole run)."""
        return None

    def __repr__(self) -> str:
        """The class and its parameters, small arrays by value (:mod:`armctl._repr`)."""
        return params_repr(self)

    @abc.abstractmethod
    def position(self, t: Float[Array, ""]) -> Float[Array, " n"]:
        """q_d(t), rad."""

    @property
    def reset_times(self) -> tuple[float, ...]:
        """Times at which the controller state must be reset (phase switches)."""
        return ()

    def sample(self, t) -> JointSample:
        """q_d, qd_d, qdd_d at time t (derivatives by ``jax.jvp``)."""
        t = jnp.asarray(t, dtype=float)

        def vel(t):
            return jax.jvp(self.position, (t,), (jnp.ones_like(t),))

        (q, qd), (_, qdd) = jax.jvp(vel, (t,), (jnp.ones_like(t),))
        return JointSample(q=q, qd=qd, qdd=qdd)


class SetPoint(AbstractJointReference):
    """Set-point regulation: a constant q_d (000 section 5.3.2)."""

    q: Float[Array, " n"] = param(unit="rad", doc="constant q_d", converter=as_float)

    def position(self, t):
        return self.q + 0.0 * t


class Sinusoid(AbstractJointReference):
    """``q_d,i(t) = offset_i + amplitude_i sin(omega_i t + phase_i)`` (rad, rad/s, rad).

    The set-point initialisation of the experiments (5.12) is ``amplitude = [0, 0, 1.14]``,
    ``omega = 0.31``: the elbow rises to 1.14 rad in 5 s without a large initial error.
    """

    amplitude: Float[Array, " n"] = param(unit="rad", doc="amplitude", converter=as_float)
    omega: Float[Array, " n"] = param(unit="rad/s", doc="angular frequency", converter=as_float)
    offset: Float[Array, " n"] = param(unit="rad", doc="offset", converter=as_float, default=0.0)
    phase: Float[Array, " n"] = param(unit="rad", doc="phase", converter=as_float, default=0.0)
    table_params: ClassVar[Mapping[str, Param]] = {
        # one number stands for every joint
        "omega": Param(
            "number_or_vector", dims="n", unit="rad/s", doc="angular frequency", default=REQUIRED
        ),
        "offset": Param("number_or_vector", dims="n", unit="rad", doc="offset", default=0.0),
        "phase": Param("number_or_vector", dims="n", unit="rad", doc="phase", default=0.0),
    }

    @classmethod
    def from_table(cls, robot, table):
        n = robot.n
        per_joint = {
            k: jnp.broadcast_to(as_float(table[k]), (n,)) for k in ("omega", "offset", "phase")
        }
        return cls(amplitude=table["amplitude"], **per_joint)

    def position(self, t):
        return self.offset + self.amplitude * jnp.sin(self.omega * t + self.phase)


class CircleReference(AbstractJointReference):
    """The PERA circle in joint space (000 eq 5.1), or its 5-DoF form (5.40).

    With ``a = asin(r / L)`` and ``w = 2 pi / T``:
    ``q_d2 = a sin(w t)``, ``q_d3 = pi/2 - a cos(w t)``, other joints 0.
    ``length`` is the lever arm L: 0.48 m (lower arm + hand) for PERA-3 (5.2),
    0.28 m (lower arm) for PERA-5 (5.41).  With ``wrist=True`` (5.40) the wrist
    keeps the marker normal to the canvas: ``q_d4 = a cos(w t)``,
    ``q_d5 = -a sin(w t)``.
    """

    radius: float = param(default=0.2, unit="m", positive=True, doc="circle radius r")
    period: float = param(default=15.0, unit="s", positive=True, doc="period T")
    length: float = param(
        default=0.48,
        unit="m",
        positive=True,
        doc="lever arm L (0.48 PERA-3 (5.2), 0.28 PERA-5 (5.41))",
    )
    n: int = eqx.field(static=True, default=3)
    wrist: bool = param(
        static=True, default=False, doc="wrist keeps the marker normal to the canvas (5.40)"
    )
    built_fields: ClassVar[tuple[str, ...]] = ("n",)

    @classmethod
    def from_table(cls, robot, table):
        return cls(**table, n=robot.n)

    @property
    def repeat_period(self) -> float | None:
        return self.period

    def __check_init__(self):
        if not (self.radius > 0 and self.period > 0 and self.length > 0):
            raise InputError("circle reference: radius, period and length must be positive")
        if self.radius >= self.length:
            raise InputError(
                f"circle reference: radius {self.radius} m is not reachable with a "
                f"{self.length} m lever arm (radius must be smaller)"
            )
        if self.n < 3 or (self.wrist and self.n < 5):
            raise InputError("circle reference needs 3 joints (5 with the wrist)")

    def position(self, t):
        a = math.asin(self.radius / self.length)
        w = 2 * math.pi / self.period
        q = jnp.zeros(self.n) + 0.0 * t
        q = q.at[1].set(a * jnp.sin(w * t))
        q = q.at[2].set(math.pi / 2 - a * jnp.cos(w * t))
        if self.wrist:
            q = q.at[3].set(a * jnp.cos(w * t))
            q = q.at[4].set(-a * jnp.sin(w * t))
        return q


class PhasedReference(AbstractJointReference):
    """Piecewise reference: ``phases[k]`` is active from ``starts[k]`` on.

    Each phase sees its own local time ``t - starts[k]`` when ``local_time`` is
    set (default: global time).  The controller state is reset at every phase
    start after the first (000 section 5.3.2: x_c = 0 at the switch).
    """

    phases: tuple[AbstractJointReference, ...]
    starts: tuple[float, ...] = eqx.field(static=True)
    local_time: bool = param(static=True, default=False, doc="each phase sees t - start")
    table_params: ClassVar[Mapping[str, Param]] = {
        "phases": Param("phases", default=REQUIRED, doc="[[reference.phases]] tables"),
    }
    built_fields: ClassVar[tuple[str, ...]] = ("starts",)

    @classmethod
    def from_table(cls, robot, table):
        """The phases' references (``table["phases"]``: pairs of start time and reference)."""
        phases = table["phases"]
        return cls(
            phases=tuple(r for _, r in phases),
            starts=tuple(float(s) for s, _ in phases),
            local_time=table["local_time"],
        )

    def __check_init__(self):
        if len(self.phases) != len(self.starts) or not self.phases:
            raise InputError("phased reference: one start time per phase")
        if self.starts[0] != 0.0 or any(b <= a for a, b in zip(self.starts, self.starts[1:])):
            raise InputError("phased reference: start times must begin at 0 and increase")

    @property
    def reset_times(self):
        return tuple(self.starts[1:])

    def position(self, t):
        idx = jnp.sum(jnp.asarray(self.starts[1:]) <= t) if len(self.starts) > 1 else 0
        branches = [
            (lambda t, ph=ph, s=s: ph.position(t - s if self.local_time else t))
            for ph, s in zip(self.phases, self.starts)
        ]
        return jax.lax.switch(idx, branches, t)
