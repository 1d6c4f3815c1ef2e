"""Orientation and 3-D path metrics of a run (thesis 001 §4.3-4.5, Figures 4.3-4.6).

Every function is written in ``jax.numpy`` and takes leading batch axes (time along the axis
before the last one or two), like :mod:`armctl.analysis._path`.  Rotations are the tool's
``R(t)`` in the world frame (``Trajectory.ee_rotation``, shape (..., k, 3, 3)).

* :func:`orientation_potential` -- ``U_o = 1/2 Tr(K_o (I - Rbar^T R))`` per sample (001 (4.9)),
  the thesis's "orientation APE"; :func:`max_orientation_potential` its maximum over a run.
* :func:`relative_rpy_deg` -- the relative rotation ``E = Rbar^T R`` (R = Rbar E: the tool's
  rotation seen from the target frame) as roll-pitch-yaw in degrees, URDF's convention
  ``E = Rz(yaw) Ry(pitch) Rx(roll)`` (fixed axes x, y, z; see
  :func:`armctl.control._orientation.matrix_rpy`).  The thesis states no convention; with
  Rbar = I, E = R.  :func:`rpy_at_max_potential_deg` gives it at the sample of largest U_o, as
  the thesis quotes it ("0.073 ... corresponds to ... 15.8, 15.0, 1.7 deg").
* :func:`axis_tilt_deg` -- the angle between a body axis (default z, ``a``) and its target ``abar``
  per sample, degrees; :func:`max_tilt_deg` its maximum (Figures 4.4, 4.6).
* :func:`path_length` -- the length of the end-effector path, m (96.7 cm in Figure 4.5);
  :func:`max_line_deviation` -- the largest distance from the straight segment start -> end
  (default: the first sample -> ``end``), m (2.63 cm in Figure 4.5).
"""

import jax.numpy as jnp
from jaxtyping import Array, Float

from .._types import as_float
from ..control import matrix_rpy
from ._path import Segment, max_path_deviation


def _gain(Ko) -> Array:
    K = as_float(Ko)
    if K.ndim == 0:
        return K * jnp.eye(3)
    return jnp.diag(K) if K.ndim == 1 else K


def orientation_potential(R: Float[Array, "... 3 3"], Rbar, Ko=1.0) -> Float[Array, "..."]:
    """``U_o = 1/2 Tr(K_o (I - Rbar^T R))`` per rotation (001 (4.9)); ``gamma (1 - cos phi)``
    for ``K_o = gamma I``."""
    E = jnp.swapaxes(as_float(Rbar), -1, -2) @ as_float(R)
    return 0.5 * jnp.trace(
        _gain(Ko) @ (jnp.broadcast_to(jnp.eye(3), E.shape) - E), axis1=-2, axis2=-1
    )


def max_orientation_potential(R: Float[Array, "... k 3 3"], Rbar, Ko=1.0) -> Float[Array, "..."]:
    """The largest U_o over the run (the thesis's "maximum orientation APE")."""
    return jnp.max(orientation_potential(R, Rbar, Ko), axis=-1)


def relative_rpy_deg(R: Float[Array, "... 3 3"], Rbar) -> Float[Array, "... 3"]:
    """Roll, pitch, yaw (degrees) of ``E = Rbar^T R``, ``E = Rz(yaw) Ry(pitch) Rx(roll)``."""
    E = jnp.swapaxes(as_float(Rbar), -1, -2) @ as_float(R)
    return jnp.degrees(matrix_rpy(E))


def rpy_at_max_potential_deg(R: Float[Array, "... k 3 3"], Rbar, Ko=1.0) -> Float[Array, "... 3"]:
    """:func:`relative_rpy_deg` at the sample where U_o is largest."""
    U = orientation_potential(R, Rbar, Ko)
    i = jnp.argmax(U, axis=-1)
    rpy = relative_rpy_deg(R, Rbar)  # (..., k, 3)
    return jnp.take_along_axis(rpy, i[..., None, None], axis=-2)[..., 0, :]


def axis_tilt_deg(R: Float[Array, "... 3 3"], abar, axis: int = 2) -> Float[Array, "..."]:
    """Angle between the body axis ``R[:, axis]`` and ``abar`` (normalised), degrees."""
    a = as_float(R)[..., :, axis]
    abar = jnp.broadcast_to(as_float(abar) / jnp.linalg.norm(as_float(abar)), a.shape)
    c = jnp.sum(a * abar, axis=-1)
    s = jnp.linalg.norm(jnp.cross(a, abar), axis=-1)
    return jnp.degrees(jnp.arctan2(s, c))


def max_tilt_deg(R: Float[Array, "... k 3 3"], abar, axis: int = 2) -> Float[Array, "..."]:
    """The largest tilt of a body axis from its target over the run, degrees."""
    return jnp.max(axis_tilt_deg(R, abar, axis), axis=-1)


def path_length(points: Float[Array, "... k m"]) -> Float[Array, "..."]:
    """Length of the polyline through the samples, m."""
    return jnp.sum(jnp.linalg.norm(jnp.diff(as_float(points), axis=-2), axis=-1), axis=-1)


def max_line_deviation(points: Float[Array, "k m"], end, start=None) -> Float[Array, ""]:
    """Largest distance from the segment ``start -> end`` (``start``: the first sample), m."""
    points = as_float(points)
    start = points[0] if start is None else as_float(start)
    return max_path_deviation(points, Segment(start, as_float(end)))
