"""The contact between the marker and the canvas, and what it does to the arm.

For a tool pose (R, p) and tool-point velocity v (world), with a = R axis the marker's
direction, n the canvas normal (into the board) and mu the friction coefficient:

1. The free tip p0 = p + e a would be ``d0 = depth(p0)`` behind the surface.
2. Friction per newton of normal force is ``f = -mu s``, s = v_t / sqrt(|v_t|^2 + eps^2)
   the regularised slip direction (v_t the tangential part of v).  The contact force on the
   tip is ``F = F_n (-n + f)``; its component pushing the marker into its holder is
   ``F_n c``, with ``c = a.n - f.a``.
3. The massless marker balances spring and contact along its axis:
   ``preload + k_s delta = F_n c`` while 0 < delta < travel; with ``F_n = k_c d`` and
   ``d = d0 - delta (a.n)`` this is linear, so
   ``delta = clip((k_c c d0 - preload) / (k_s + k_c c (a.n)), 0, travel)``.
   (Springs in series: at a.n = 1, no friction and no preload,
   ``F_n = k_s k_c / (k_s + k_c) d0``.)
4. ``F_n = max(0, k_c d + b_c d_dot)`` for d > 0, zero otherwise (no pull); the damping
   acts on the penetration rate of the series system, ``d_dot = (dd/dd0) (v.n)``.

The holder is rigid across the marker axis, so the tool point receives F at the tip; the
arm feels ``tau = J_v^T F + J_w^T ((tip - p) x F)`` (:func:`contact_torque`).

Units: m, N, s.
"""

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Bool, Float

from ..robots import AbstractRobot, jacobian
from ._canvas import Canvas, MarkerHolder


class Contact(eqx.Module):
    """The state of the marker against the canvas at one instant.

    - ``force`` (3,): contact force on the marker tip (and so on the arm), world, N;
    - ``normal_force``: F_n >= 0, N; ``friction`` (3,): the tangential part of ``force``;
    - ``axial_force``: the force along the marker axis into the holder, N (what a load cell
      in the holder reads: ``preload + k_s delta`` while the spring is within its travel);
    - ``penetration``: how far the tip is behind the canvas surface, m (< 0: apart);
    - ``free_penetration``: the same for the uncompressed tip, m;
    - ``compression``: the spring's delta, m; ``tip`` (3,): the tip position, world;
    - ``in_contact``: F_n > 0.
    """

    force: Float[Array, "3"]
    normal_force: Float[Array, ""]
    friction: Float[Array, "3"]
    axial_force: Float[Array, ""]
    penetration: Float[Array, ""]
    free_penetration: Float[Array, ""]
    compression: Float[Array, ""]
    tip: Float[Array, "3"]
    in_contact: Bool[Array, ""]


def marker_contact(
    canvas: Canvas,
    marker: MarkerHolder,
    R: Float[Array, "3 3"],
    p: Float[Array, "3"],
    v: Float[Array, "3"],
    t=None,
) -> Contact:
    """The contact for tool rotation ``R``, tool point ``p`` and its velocity ``v`` (world).

    ``t``: the time, for a canvas that arrives (:attr:`Canvas.present_from`); ``None``: the
    canvas is in place.
    """
    present = True if t is None else canvas.present(t)
    n = canvas.normal
    a = R @ marker.axis
    cos_an = a @ n
    p0 = p + marker.extension * a
    d0 = canvas.depth(p0, t)
    v_n = v @ n
    v_t = v - v_n * n
    slip = v_t / jnp.sqrt(v_t @ v_t + canvas.slip_velocity**2)
    f = -canvas.friction * slip  # friction per newton of normal force
    c = jnp.maximum(cos_an - f @ a, 0.0)  # axial push per newton of normal force
    kc, ks = canvas.stiffness, marker.stiffness
    cos_pos = jnp.maximum(cos_an, 0.0)
    den = ks + kc * c * cos_pos
    delta_free = (kc * c * d0 - marker.preload) / den
    delta = jnp.where(jnp.asarray(present), jnp.clip(delta_free, 0.0, marker.travel), 0.0)
    spring_active = (delta_free > 0.0) & (delta_free < marker.travel)
    d = d0 - delta * cos_pos
    ratio = jnp.where(spring_active, ks / den, 1.0)  # dd/dd0
    d_dot = ratio * v_n
    touching = (d > 0.0) & jnp.asarray(present)
    Fn = jnp.where(touching, jnp.maximum(kc * d + canvas.damping * d_dot, 0.0), 0.0)
    friction = Fn * f
    force = -Fn * n + friction
    return Contact(
        force=force,
        normal_force=Fn,
        friction=friction,
        axial_force=Fn * c,
        penetration=d,
        free_penetration=d0,
        compression=delta,
        tip=p0 - delta * a,
        in_contact=Fn > 0.0,
    )


def tool_contact(canvas, marker, robot: AbstractRobot, q, qd, t=None) -> Contact:
    """:func:`marker_contact` at joint state (q, qd) of ``robot`` (at time t)."""
    T = robot.tool_frame(q)
    Jv = jacobian(robot, q)[:3]
    return marker_contact(canvas, marker, T[:3, :3], T[:3, 3], Jv @ qd, t)


def contact_torque(robot: AbstractRobot, q, contact: Contact) -> Float[Array, " n"]:
    """Joint torques of the contact force applied at the tip: ``J_v^T F + J_w^T (r x F)``."""
    J = jacobian(robot, q)
    r = contact.tip - robot.tool_frame(q)[:3, 3]
    return J[:3].T @ contact.force + J[3:].T @ jnp.cross(r, contact.force)


def contact_dynamics(plant, canvas, marker, q, p, u, t=None):
    """(qd, pdot) of a :class:`~armctl.sim.Plant` with the marker against the canvas at time t.

    The contact torque is added after the plant's actuator saturation (it is not an input).
    """
    qd, pdot = plant.dynamics(q, p, u)
    contact = tool_contact(canvas, marker, plant.robot, q, qd, t)
    return qd, pdot + contact_torque(plant.robot, q, contact)
