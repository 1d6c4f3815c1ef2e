"""What the wrist force sensors feel: the torques on the two wrist axes (000 section 3.7.1).

:class:`~armctl.hardware.WristForceSensors` turns the torques through the wrist's compliant
elements (P_W, Y_W) into counts.  This module computes those torques during a drawing run.

* ``kind = "hand"`` (PERA-3, whose wrist is not a joint of the model): the hand is rigid on
  the lower arm, so the wrist elements carry every load on the hand about the wrist axes:
  the contact force at the marker tip, the hand's weight and its inertia (d'Alembert),
  ``tau_i = a_i . [(tip - w) x F + (c_h - w) x m_h (g - a_h)]``.  Geometry in the tool frame
  (Table 3.2 / 5.2: the hand is the last 0.20 m, 0.2 kg, centre of mass a third of the way
  out): wrist point (-0.2, 0, 0), pitch axis z, yaw axis y (Table 5.2 rows 4-5 at q4 = q5 = 0).
  A marker along the hand's axis presses *through* the wrist axes: the sensors see the
  contact through friction and the marker's tilt to the canvas only.
* ``kind = "joints"`` (PERA-5): the wrist is actuated; the elements carry what its drives
  give, the applied torques of joints ``joints`` (4 and 5) - which move with the wrist's own
  motion, the reason the thesis gave up the force heuristic on 5 DoF (section 5.3.8).
"""

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from .._types import as_float
from ..errors import InputError


class WristModel(eqx.Module):
    """Where the wrist is and what loads its sensors (see the module docstring)."""

    kind: str = eqx.field(static=True, default="hand")
    point: Float[Array, "3"] = eqx.field(default=(-0.2, 0.0, 0.0), converter=as_float)
    axes: Float[Array, "2 3"] = eqx.field(
        default=((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)), converter=as_float
    )
    hand_mass: Float[Array, ""] = eqx.field(default=0.2, converter=as_float)
    hand_com: Float[Array, "3"] = eqx.field(default=(-0.2 + 0.2 / 3, 0.0, 0.0), converter=as_float)
    joints: tuple[int, int] = eqx.field(static=True, default=(3, 4))

    def __check_init__(self):
        if self.kind not in ("hand", "joints"):
            raise InputError(f"wrist model: kind must be 'hand' or 'joints', not {self.kind!r}")

    def hand_com_world(self, T) -> Float[Array, "3"]:
        return T[:3, :3] @ self.hand_com + T[:3, 3]

    def torques(self, T, tip, force, gravity, hand_acc, u_applied) -> Float[Array, "2"]:
        """(P_W, Y_W) element torques, N m, for tool pose T (4x4) and the loads."""
        if self.kind == "joints":
            return jnp.stack([u_applied[self.joints[0]], u_applied[self.joints[1]]])
        R, p = T[:3, :3], T[:3, 3]
        w = R @ self.point + p
        c = self.hand_com_world(T)
        moment = jnp.cross(tip - w, force) + jnp.cross(c - w, self.hand_mass * (gravity - hand_acc))
        return (R @ self.axes.T).T @ moment
