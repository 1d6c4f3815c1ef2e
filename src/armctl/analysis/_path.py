"""Path-following metrics: how far a run strays from its intended path (001 chapters 3-4, App. A).

Intended paths are small modules with a ``distance(points)`` method:
:class:`Segment` (a rectilinear path from a start to a target), :class:`Circle`,
and :class:`SampledCurve` (any curve given by points, e.g. an ellipse or a field's
``curve()``; open or closed).  Everything is written in ``jax.numpy`` and accepts
leading batch axes (``points`` of shape (..., k, m), time along axis -2), so the
metrics of a batched run come out per member.

* :func:`contour_error` -- per-sample shortest distance to the path, m
  (001 section 3.4: "maximum contour error is 1.2 cm");
* :func:`max_path_deviation` -- its maximum over the run (optionally up to a time);
* :func:`final_distance`, :func:`reach_time` -- distance to the target at the end,
  and the time after which the run stays within a tolerance of it;
* :func:`max_abs_torque` -- peak |u| over time and joints (001 section 4.1: 2.84 N m);
* :func:`planar_angle_error_deg`, :func:`rotation_angle_deg`,
  :func:`max_orientation_error_deg` -- orientation error of pose tasks (0.2 deg);
* :func:`direction_error_deg`, :func:`oscillation_band_deg` -- the angle between a
  velocity and its desired direction and its band after a time (Appendix A, Table A.1).
"""

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, ArrayLike, Float

from .._types import as_float, with_rank
from ..errors import InputError


def _point_segment_distance(points, a, b):
    """Distance of points (..., m) to segments a->b with a, b broadcastable (..., m)."""
    d = b - a
    dd = jnp.sum(d * d, axis=-1, keepdims=True)
    rank = max(jnp.ndim(points), jnp.ndim(a), jnp.ndim(b))  # every point, every segment
    points, a, d, dd = (with_rank(x, rank) for x in (points, a, d, dd))
    s = jnp.sum((points - a) * d, axis=-1, keepdims=True) / jnp.where(dd > 0, dd, 1.0)
    s = jnp.clip(s, 0.0, 1.0)
    return jnp.linalg.norm(points - (a + s * d), axis=-1)


class Segment(eqx.Module):
    """The straight path from ``start`` to ``end`` (any dimension)."""

    start: Float[Array, " m"] = eqx.field(converter=as_float)
    end: Float[Array, " m"] = eqx.field(converter=as_float)

    def distance(self, points: Float[Array, "... m"]) -> Float[Array, "..."]:
        """Shortest distance from each point to the segment."""
        m = self.start.shape[-1]
        return _point_segment_distance(as_float(points)[..., :m], self.start, self.end)


class Circle(eqx.Module):
    """The circle of ``radius`` about ``centre`` in the plane (first two coordinates)."""

    centre: Float[Array, "2"] = eqx.field(converter=as_float)
    radius: Float[Array, ""] = eqx.field(converter=as_float)

    def distance(self, points):
        p = as_float(points)[..., :2]
        centre = jnp.broadcast_to(self.centre, p.shape)
        return jnp.abs(jnp.linalg.norm(p - centre, axis=-1) - self.radius)


class SampledCurve(eqx.Module):
    """A curve through ``points`` (s, m), joined by straight pieces; ``closed`` joins the ends."""

    points: Float[Array, "s m"] = eqx.field(converter=as_float)
    closed: bool = eqx.field(static=True, default=False)

    def __check_init__(self):
        if self.points.ndim != 2 or self.points.shape[0] < 2:
            raise InputError(f"a sampled curve needs at least 2 points, got {self.points.shape}")

    def distance(self, points):
        c = self.points
        a, b = c[:-1], c[1:]
        if self.closed:
            a, b = jnp.concatenate([a, c[-1:]]), jnp.concatenate([b, c[:1]])
        p = as_float(points)[..., : c.shape[-1]]
        d = _point_segment_distance(p[..., None, :], a, b)  # (..., s-1)
        return jnp.min(d, axis=-1)


def contour_error(points: Float[Array, "... k m"], path) -> Float[Array, "... k"]:
    """Per-sample shortest distance from the path, m (the contour error)."""
    return path.distance(points)


def _until(t, values, until):
    if until is None:
        return values
    return jnp.where(as_float(t) <= until, values, -jnp.inf)


def max_path_deviation(points, path, t=None, until: float | None = None) -> Float[Array, "..."]:
    """Maximum contour error over the run (over ``t <= until`` when given), m."""
    e = contour_error(points, path)
    if until is not None:
        if t is None:
            raise InputError("max_path_deviation: 'until' needs the sample times t")
        e = _until(t, e, until)
    return jnp.max(e, axis=-1)


def distance_to_target(points, target) -> Float[Array, "... k"]:
    """|x(t) - target| per sample (target of m coordinates; extra columns ignored), m."""
    target = as_float(target)
    x = as_float(points)[..., : target.shape[-1]]
    return jnp.linalg.norm(x - jnp.broadcast_to(target, x.shape), axis=-1)


def final_distance(points, target) -> Float[Array, "..."]:
    """|x(t_end) - target|, m."""
    return distance_to_target(points, target)[..., -1]


def reach_time(t, points, target, tol: float) -> Float[Array, "..."]:
    """The first time after which the distance to ``target`` stays within ``tol``; NaN if never.

    (A settling time: a run that passes through the tolerance and leaves it again
    has not reached.)
    """
    t = as_float(t)
    d = distance_to_target(points, target)
    outside = d > tol
    k = d.shape[-1]
    # index of the last sample outside the ball, -1 when none
    idx = jnp.arange(k)
    last_out = jnp.max(jnp.where(outside, idx, -1), axis=-1)
    reached = last_out < k - 1
    first_in = jnp.clip(last_out + 1, 0, k - 1)
    t_b = jnp.broadcast_to(t, d.shape)
    when = jnp.take_along_axis(t_b, first_in[..., None], axis=-1)[..., 0]
    return jnp.where(reached, when, jnp.nan)


def max_abs_torque(u: Float[Array, "... k n"], per_joint: bool = False):
    """Peak |u| over time (and joints unless ``per_joint``), N m."""
    a = jnp.abs(as_float(u))
    return jnp.max(a, axis=-2) if per_joint else jnp.max(a, axis=(-2, -1))


def wrap_angle(a):
    """Angles wrapped to (-pi, pi]."""
    a = as_float(a)
    return jnp.arctan2(jnp.sin(a), jnp.cos(a))


def planar_angle(R: Float[Array, "... 3 3"]) -> Float[Array, "..."]:
    """The in-plane (about world z) angle of rotation matrices, rad."""
    R = as_float(R)
    return jnp.arctan2(R[..., 1, 0], R[..., 0, 0])


def planar_angle_error_deg(theta, theta_target) -> Float[Array, "..."]:
    """Signed in-plane orientation error theta - theta_target, wrapped, degrees."""
    return jnp.degrees(wrap_angle(as_float(theta) - as_float(theta_target)))


def rotation_angle_deg(R: Float[Array, "... 3 3"], R_target: Float[Array, "3 3"]):
    """Angle of the relative rotation R_target^T R, degrees (robust at small angles)."""
    E = jnp.swapaxes(as_float(R_target), -1, -2) @ as_float(R)
    w = jnp.stack(
        [E[..., 2, 1] - E[..., 1, 2], E[..., 0, 2] - E[..., 2, 0], E[..., 1, 0] - E[..., 0, 1]], -1
    )
    s = 0.5 * jnp.linalg.norm(w, axis=-1)
    c = 0.5 * (jnp.trace(E, axis1=-2, axis2=-1) - 1.0)
    return jnp.degrees(jnp.arctan2(s, c))


def max_orientation_error_deg(R: Float[Array, "... k 3 3"], R_target) -> Float[Array, "..."]:
    """Max over the run of the rotation angle between R(t) and R_target, degrees.

    ``R_target`` is a rotation matrix, or a planar angle (rad) about world z.
    """
    R_target = as_float(R_target)
    if R_target.ndim == 0:
        c, s = jnp.cos(R_target), jnp.sin(R_target)
        R_target = jnp.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return jnp.max(rotation_angle_deg(R, R_target), axis=-1)


def direction_error_deg(v: Float[ArrayLike, "... k m"], vbar: Float[ArrayLike, " m"], signed=None):
    """Angle between velocities v and the desired direction vbar, degrees (001 App. A theta).

    In 2-D the angle is signed (positive when v is counter-clockwise of vbar), as the
    negative and positive bounds of Table A.1 need; in other dimensions it is
    ``acos(v . vbar / |v| |vbar|)`` in [0, 180].  ``signed`` overrides the choice.
    """
    v, vbar = as_float(v), as_float(vbar)
    m = v.shape[-1]
    signed = (m == 2) if signed is None else signed
    each = jnp.broadcast_to(vbar, v.shape)  # the one desired direction, for every v
    dot = jnp.sum(v * each, axis=-1)
    if signed:
        if m != 2:
            raise InputError("a signed direction error needs 2-D vectors")
        cross = each[..., 0] * v[..., 1] - each[..., 1] * v[..., 0]
        return jnp.degrees(jnp.arctan2(cross, dot))
    nv = jnp.linalg.norm(v, axis=-1) * jnp.linalg.norm(vbar, axis=-1)
    perp = jnp.sqrt(jnp.maximum(nv**2 - dot**2, 0.0))
    return jnp.degrees(jnp.arctan2(perp, dot))


def oscillation_band_deg(
    t, theta_deg, after: float
) -> tuple[Float[Array, "..."], Float[Array, "..."]]:
    """(min, max) of an angle signal over ``t >= after`` (the bands of 001 Table A.1)."""
    keep = as_float(t) >= after
    th = as_float(theta_deg)
    return (
        jnp.min(jnp.where(keep, th, jnp.inf), axis=-1),
        jnp.max(jnp.where(keep, th, -jnp.inf), axis=-1),
    )
