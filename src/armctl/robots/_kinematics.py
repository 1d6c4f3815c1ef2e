"""Denavit-Hartenberg kinematics: joint transforms, frames, points and Jacobians.

Conventions (see ``docs/design.md``):

* ``modified`` (Craig 2009; thesis 000 eq 2.26): row i holds
  (alpha_{i-1}, a_{i-1}, d_i, theta_offset_i) and
  ``T_{i-1,i} = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)``; joint i turns
  about z of frame i.
* ``standard`` (Denavit-Hartenberg, as Barrett publishes the WAM): row i holds
  (alpha_i, a_i, d_i, theta_offset_i) and
  ``T_{i-1,i} = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``; joint i turns about
  z of frame i-1.

In both, ``theta_i = q_i + theta_offset_i`` and body i is rigidly attached to
frame i.  Lengths in metres, angles in radians.
"""

from typing import Literal

import jax.numpy as jnp
from jaxtyping import Array, Float

Convention = Literal["modified", "standard"]


def _rot_x(a):
    c, s = jnp.cos(a), jnp.sin(a)
    o, z = jnp.ones_like(a), jnp.zeros_like(a)
    return jnp.array([[o, z, z, z], [z, c, -s, z], [z, s, c, z], [z, z, z, o]])


def _rot_z(a):
    c, s = jnp.cos(a), jnp.sin(a)
    o, z = jnp.ones_like(a), jnp.zeros_like(a)
    return jnp.array([[c, -s, z, z], [s, c, z, z], [z, z, o, z], [z, z, z, o]])


def _trans(x, y, z):
    o, n = jnp.ones_like(x), jnp.zeros_like(x)
    return jnp.array([[o, n, n, x], [n, o, n, y], [n, n, o, z], [n, n, n, o]])


def dh_transform(
    alpha: Float[Array, ""],
    a: Float[Array, ""],
    d: Float[Array, ""],
    theta: Float[Array, ""],
    convention: Convention,
) -> Float[Array, "4 4"]:
    """The homogeneous transform of one DH row (2.26 for ``modified``)."""
    zero = jnp.zeros_like(a)
    if convention == "modified":
        ca, sa = jnp.cos(alpha), jnp.sin(alpha)
        ct, st = jnp.cos(theta), jnp.sin(theta)
        one = jnp.ones_like(a)
        return jnp.array(
            [
                [ct, -st, zero, a],
                [st * ca, ct * ca, -sa, -sa * d],
                [st * sa, ct * sa, ca, ca * d],
                [zero, zero, zero, one],
            ]
        )
    return _rot_z(theta) @ _trans(zero, zero, d) @ _trans(a, zero, zero) @ _rot_x(alpha)


def chain_frames(
    dh: Float[Array, "n 4"],
    q: Float[Array, " n"],
    convention: Convention,
    base: Float[Array, "4 4"],
) -> Float[Array, "n 4 4"]:
    """Base-to-frame transforms ``T_{0,i}`` for i = 1..n (2.27)."""
    T = base
    frames = []
    for i in range(dh.shape[0]):
        alpha, a, d, offset = dh[i, 0], dh[i, 1], dh[i, 2], dh[i, 3]
        T = T @ dh_transform(alpha, a, d, q[i] + offset, convention)
        frames.append(T)
    return jnp.stack(frames)


def joint_axes(
    frames: Float[Array, "n 4 4"], base: Float[Array, "4 4"], convention: Convention
) -> tuple[Float[Array, "n 3"], Float[Array, "n 3"]]:
    """Unit axis and a point on the axis of every revolute joint, in the base frame."""
    if convention == "modified":
        return frames[:, :3, 2], frames[:, :3, 3]
    prev = jnp.concatenate([base[None], frames[:-1]], axis=0)
    return prev[:, :3, 2], prev[:, :3, 3]
