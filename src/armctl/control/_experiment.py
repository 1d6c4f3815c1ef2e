"""The laws of the PERA experiments (000 section 5.3) that are not a theorem of their own.

* :class:`GravityCompensation`: (5.10) ``u = dV/dq(q)``, the first experiment (§5.3.1).
* :class:`PhasedController`: one law per phase of the run (§5.3.2 and §5.3.4: the saturated
  law for set-point initialisation until t = 5 s, then the tracking law), ``x_c`` reset at
  every switch (``reset_times``).
* :class:`ElbowYawCompensation`: the 5-DoF experiment's correction (5.47), which rotates
  the wrist's desired positions, gravity terms and feed-forward by the elbow-yaw angle Y_E.

All follow the calling convention of :mod:`armctl.control._base`.
"""

from typing import ClassVar

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from ..errors import InputError
from ..references import JointSample
from ..robots import AbstractRobot, gravity_torque
from ._base import AbstractController
from ._feedforward import gamma_inverse_dynamics
from ._measurement import PositionMeasurement
from ._pbc import SaturatedPBC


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


def _rotate_pair(v: Float[Array, " n"], i: int, j: int, angle) -> Float[Array, " n"]:
    """(5.47): ``(v_i, v_j) <- (v_i cos Y + v_j sin Y, -v_i sin Y + v_j cos Y)``."""
    c, s = jnp.cos(angle), jnp.sin(angle)
    vi, vj = v[i], v[j]
    return v.at[i].set(vi * c + vj * s).at[j].set(-vi * s + vj * c)


class ElbowYawCompensation(AbstractController):
    """The saturated law with the elbow-yaw correction (5.47) of the 5-DoF experiment.

    With ``Y`` the elbow-yaw angle (``elbow_yaw``, rad, not a joint of the model), the
    wrist's desired positions q_d4, q_d5, its gravity terms dV/dq4, dV/dq5 and its
    feed-forward gamma_4, gamma_5 are rotated by ``Y`` (``wrist`` = their indices);
    the feedback ``-alpha tanh(beta z)`` uses the rotated q_d.  ``elbow_yaw = 0`` is
    :class:`SaturatedPBC` exactly.  The thesis measured Y on the arm at every period; a
    backend whose Y_E does not move (the simulated PERA holds it rigid) may pass it once
    at start-up (:meth:`with_arm_reading`).
    """

    inner: SaturatedPBC
    elbow_yaw: Float[Array, ""] = eqx.field(converter=lambda x: jnp.asarray(x, dtype=float))
    wrist: tuple[int, int] = eqx.field(static=True, default=(3, 4))

    measurement: ClassVar = PositionMeasurement
    law: ClassVar[str] = "saturated PBC (Theorem 4.3) with the elbow-yaw correction (5.47)"

    def __check_init__(self):
        if max(self.wrist) >= self.inner.robot.n:
            raise InputError(
                f"elbow-yaw correction (5.47): the model has {self.inner.robot.n} joints, "
                f"no wrist joints {self.wrist[0] + 1} and {self.wrist[1] + 1}"
            )

    @property
    def robot(self):
        return self.inner.robot

    @property
    def alpha(self):
        return self.inner.alpha

    @property
    def state_size(self) -> int:
        return self.inner.state_size

    def with_arm_reading(self, chain, q_arm) -> "ElbowYawCompensation":
        """This law with ``elbow_yaw`` = the arm's measured Y_E (chain order ``q_arm``)."""
        y = jnp.asarray(q_arm, dtype=float)[chain.joint_index("Y_E")]
        return eqx.tree_at(lambda c: c.elbow_yaw, self, y)

    def __call__(self, t, measurement, reference: JointSample, x_c):
        i, j = self.wrist
        y = self.elbow_yaw
        q_d = _rotate_pair(reference.q, i, j, y)
        model = gravity_torque(self.robot, measurement.q) + gamma_inverse_dynamics(
            self.robot, reference
        )
        z = measurement.q - q_d + x_c
        s = self.inner.saturation(z)
        u = _rotate_pair(model, i, j, y) - s
        return u, -self.inner.Rc @ (s + self.inner.Kc @ x_c)
