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
from jaxtyping import Array, ArrayLike, Float

from .._precision import configure_jax as _configure_jax
from .numeric import dh_entries

# the first module of every JAX robot class: float64 and the compilation cache before arrays
_configure_jax()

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


def _dh_entries(alpha, a, d, theta, convention: Convention):
    """The rotation (3x3 nested lists) and translation (3 list) of one DH row, in closed form
    (:func:`armctl.robots.numeric.dh_entries` in JAX)."""
    return dh_entries(alpha, a, d, theta, convention, jnp)


def _assemble(R, p):
    """The (..., 4, 4) transform of a nested-list rotation and translation."""
    zero = jnp.zeros_like(p[0])
    rows = [[*R[i], p[i]] for i in range(3)] + [[zero, zero, zero, zero + 1.0]]
    return jnp.stack([jnp.stack(r, axis=-1) for r in rows], axis=-2)


def dh_transform(
    alpha: Float[ArrayLike, ""],
    a: Float[ArrayLike, ""],
    d: Float[ArrayLike, ""],
    theta: Float[ArrayLike, ""],
    convention: Convention,
) -> Float[Array, "4 4"]:
    """The homogeneous transform of one DH row (2.26 for ``modified``), in closed form."""
    R, p = _dh_entries(alpha, a, d, theta, convention)
    return _assemble(R, p)


def _compose_arrays(R1, p1, R2, p2):
    """(R1, p1) * (R2, p2) for (3, 3) and (3,) arrays as broadcast multiply-sums.

    A reduction is a fusion root for XLA, so every frame is computed once and then read,
    rather than inlined (recomputed) into each of its users.
    """
    R = jnp.sum(R1[:, :, None] * R2[None, :, :], axis=1)
    p = jnp.sum(R1 * p2[None, :], axis=1) + p1
    return R, p


def chain_arrays(dh, q, convention: Convention, base):
    """Base-to-frame rotations (n+1, 3, 3) and origins (n+1, 3); entry 0 is the base (2.27)."""
    R, p = base[:3, :3], base[:3, 3]
    Rs, ps = [R], [p]
    for i in range(dh.shape[0]):
        Ri, pi = _dh_entries(dh[i, 0], dh[i, 1], dh[i, 2], q[i] + dh[i, 3], convention)
        Ri = jnp.stack([jnp.stack(r) for r in Ri])
        R, p = _compose_arrays(R, p, Ri, jnp.stack(pi))
        Rs.append(R)
        ps.append(p)
    return jnp.stack(Rs), jnp.stack(ps)


def chain_frames(
    dh: Float[Array, "n 4"],
    q: Float[Array, " n"],
    convention: Convention,
    base: Float[Array, "4 4"],
) -> Float[Array, "n 4 4"]:
    """Base-to-frame transforms ``T_{0,i}`` for i = 1..n (2.27)."""
    R, p = chain_arrays(dh, q, convention, base)
    n = dh.shape[0]
    top = jnp.concatenate([R[1:], p[1:, :, None]], axis=2)
    bottom = jnp.broadcast_to(jnp.array([0.0, 0.0, 0.0, 1.0], dtype=top.dtype), (n, 1, 4))
    return jnp.concatenate([top, bottom], axis=1)


def _dh_transform_matmul(alpha, a, d, theta, convention: Convention):
    """Reference form of :func:`dh_transform`: the product of the elementary transforms."""
    zero = jnp.zeros_like(a)
    if convention == "modified":
        return _rot_x(alpha) @ _trans(a, zero, zero) @ _rot_z(theta) @ _trans(zero, zero, d)
    return _rot_z(theta) @ _trans(zero, zero, d) @ _trans(a, zero, zero) @ _rot_x(alpha)


def joint_axes(
    frames: Float[Array, "n 4 4"], base: Float[Array, "4 4"], convention: Convention
) -> tuple[Float[Array, "n 3"], Float[Array, "n 3"]]:
    """Unit axis and a point on the axis of every revolute joint, in the base frame."""
    if convention == "modified":
        return frames[:, :3, 2], frames[:, :3, 3]
    prev = jnp.concatenate([base[None], frames[:-1]], axis=0)
    return prev[:, :3, 2], prev[:, :3, 3]
