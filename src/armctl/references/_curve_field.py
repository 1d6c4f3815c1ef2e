"""A desired velocity field for a closed sampled curve, with the arc parameter as state.

001 section 3.2.2 builds the gyroscopic force (3.13) on a desired velocity field vbar(x)
and gives fields for a line (3.14)-(3.16) and a circle (3.17); a drawing needs one for any
closed curve (the lemniscate (5.19), the heart (5.22) of 000).  :class:`ClosedCurveField`
is that field for a curve given by samples c_0 .. c_{N-1} (a closed polygon, in order of
travel, in the canvas plane's coordinates (u, v), m):

    vbar(x) = speed [t(sigma) + tanh(convergence d / speed) (c(sigma) - x) / d]   (m/s)

with ``c(sigma)`` the nearest point of the polygon at distance d, ``sigma`` its arc length
(m) and ``t(sigma)`` the unit tangent of that segment: along the curve at ``speed``, and a
term converging onto it, at the rate ``convergence`` (1/s) near the curve as (3.17)'s
radial term does for the circle, and never faster than ``speed`` far from it (so |vbar|
stays within sqrt(2) speed everywhere).

**Why the arc parameter is state.**  The globally nearest point jumps between branches
where the curve comes near itself: at the lemniscate's crossing both branches are at
distance zero, and next to the heart's cusps (its top dip and its bottom tip) the two
sides are a few millimetres apart.  A field of the global nearest point would turn the
pen onto the wrong branch there.  So :meth:`ClosedCurveField.track` carries ``sigma``
(unwrapped: it grows by the curve's length every lap) and searches only the segments from
``behind`` samples back to ``window`` samples ahead of the last one; the arc point moves
continuously along the branch it is on, through the crossing and round the cusps.
``window`` must exceed what the pen travels in one update (0.5 mm at 0.1 m/s and 200 Hz;
the default spans about 4 % of the curve) and stay well below the arc length between
branches that come close (half the lemniscate).  :meth:`ClosedCurveField.start` makes
the one global search, for the first point.

**Corners.**  Outside a corner of the polygon there is a fan of points whose nearest
point is the vertex itself; there sigma does not change as the pen moves, so a drive
derived from sigma alone would leave the pen resting in the fan (at the heart's bottom
tip it does).  The tangent returned at a vertex is the next segment's, which sends the pen
on; the price is that inside such a fan the tangent is not the gradient of sigma, so a
drive along it is not the gradient of a potential of sigma there: it does work such a
potential does not count (the inverse-free law's tangent form is not passive away from the
curve for this reason; its passive form moves a point along the polygon with
:meth:`ClosedCurveField.at` instead, and stops it on the sharp corners, ``corners``).

The stateless ``field(x)`` (the :class:`AbstractVelocityField` interface, for plots) uses
the global nearest point.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float, Int

from .._types import as_float
from ..errors import InputError
from ._fields import AbstractVelocityField, _concrete_positive


class CurvePoint(eqx.Module):
    """The nearest point of the curve: ``sigma`` (unwrapped arc length, m), ``point`` (2,),
    unit ``tangent`` (2,) and ``distance`` (m)."""

    sigma: Float[Array, ""]
    point: Float[Array, "2"]
    tangent: Float[Array, "2"]
    distance: Float[Array, ""]


class ClosedCurveField(AbstractVelocityField):
    """The desired velocity along and onto a closed sampled curve (see the module docstring).

    **Fields:** ``points`` (N, 2) the polygon in order of travel, m (the closing segment
    from the last point to the first is implied); ``speed`` m/s; ``convergence`` 1/s;
    ``window``, ``behind``: the samples searched ahead of and behind the carried arc point
    (see the module docstring); ``corners`` the arc lengths (m, first lap, ascending) of
    the vertices where the polygon turns by more than ``corner_angle`` degrees (the
    heart's cusps; :meth:`corners_around`).  Build one from a shape with
    :meth:`from_shape`.
    """

    points: Float[Array, "N 2"]
    cumulative: Float[Array, " N"]
    total: Float[Array, ""]
    speed: Float[Array, ""] = eqx.field(converter=as_float)
    convergence: Float[Array, ""] = eqx.field(converter=as_float)
    window: int = eqx.field(static=True)
    corners: Float[Array, " c"]
    corner_index: Int[Array, " c"]
    behind: int = eqx.field(static=True)

    def __init__(
        self,
        points,
        speed=0.1,
        convergence=5.0,
        window: int | None = None,
        behind=2,
        corner_angle: float = 5.0,
    ):
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 4 or not np.all(np.isfinite(pts)):
            raise InputError("closed-curve field: points must be at least 4 finite (u, v) pairs")
        if np.linalg.norm(pts[0] - pts[-1]) < 1e-12:
            pts = pts[:-1]  # the closing segment is implied
        seg = np.linalg.norm(np.roll(pts, -1, axis=0) - pts, axis=1)
        if np.any(seg < 1e-12):
            raise InputError("closed-curve field: two consecutive points coincide")
        n = len(pts)
        window = max(4, n // 25) if window is None else int(window)
        if not (1 <= window < n // 2 and 0 <= int(behind) < window):
            raise InputError(
                f"closed-curve field: need 1 <= window < N/2 = {n // 2} and 0 <= behind < window"
            )
        self.points = jnp.asarray(pts)
        self.cumulative = jnp.asarray(np.concatenate([[0.0], np.cumsum(seg)[:-1]]))
        self.total = jnp.asarray(float(np.sum(seg)))
        self.speed = as_float(speed)
        self.convergence = as_float(convergence)
        self.window = window
        self.behind = int(behind)
        t = np.roll(pts, -1, axis=0) - pts
        t /= np.linalg.norm(t, axis=1)[:, None]
        turn = np.degrees(np.arccos(np.clip(np.sum(np.roll(t, 1, axis=0) * t, axis=1), -1, 1)))
        self.corners = jnp.asarray(np.asarray(self.cumulative)[turn > corner_angle])
        self.corner_index = jnp.asarray(np.flatnonzero(turn > corner_angle))

    def __check_init__(self):
        _concrete_positive("speed", self.speed)
        _concrete_positive("convergence", self.convergence)

    @classmethod
    def from_shape(cls, shape, samples: int = 2000, **kw) -> "ClosedCurveField":
        """The field of an :class:`~armctl.references.AbstractShape`'s curve (one lap,
        ``samples`` points in the shape's own timing), in its canvas coordinates."""
        pts = np.asarray(shape.points(samples + 1))[:-1]
        return cls(pts, **kw)

    @property
    def dim(self) -> int:
        return 2

    @property
    def length(self) -> Float[Array, ""]:
        """The curve's length, m."""
        return self.total

    def _segments(self, k: Array, x: Array) -> CurvePoint:
        """Project x on the segments starting at the unwrapped sample indices ``k``; nearest."""
        n = self.points.shape[0]
        i = jnp.mod(k, n)
        a = self.points[i]
        b = self.points[jnp.mod(i + 1, n)]
        d = b - a
        x = jnp.broadcast_to(x, a.shape)  # the one point, against every segment
        ll = jnp.sum(d * d, axis=-1)
        lam = jnp.clip(jnp.sum((x - a) * d, axis=-1) / ll, 0.0, 1.0)
        c = a + lam[:, None] * d
        dist2 = jnp.sum((x - c) ** 2, axis=-1)
        j = jnp.argmin(dist2)
        laps = jnp.floor_divide(k[j], n).astype(float)  # whole laps of the curve
        sigma = laps * self.total + self.cumulative[i[j]] + lam[j] * jnp.sqrt(ll[j])
        # at a vertex (the end of segment j) the tangent is the next segment's: a point in
        # the fan outside a corner, whose nearest point is the vertex itself, is sent on
        # along the curve rather than held at the corner (see the module docstring)
        nxt = self.points[jnp.mod(i[j] + 2, n)] - b[j]
        tangent = jnp.where(lam[j] >= 1.0, nxt / jnp.linalg.norm(nxt), d[j] / jnp.sqrt(ll[j]))
        return CurvePoint(sigma=sigma, point=c[j], tangent=tangent, distance=jnp.sqrt(dist2[j]))

    def _index(self, sigma) -> Array:
        """The unwrapped index of the segment that holds arc length ``sigma``."""
        laps = jnp.floor(sigma / self.total)
        rest = sigma - laps * self.total
        found = jnp.searchsorted(self.cumulative, rest, side="right").astype(int)
        i = jnp.clip(found - 1, 0, None)
        return laps.astype(int) * self.points.shape[0] + i

    def start(self, x: Float[Array, "2"]) -> CurvePoint:
        """The globally nearest point (one search over every segment), for the first sample."""
        return self._segments(jnp.arange(self.points.shape[0]), jnp.asarray(x, dtype=float))

    def track(self, x: Float[Array, "2"], sigma) -> CurvePoint:
        """The nearest point among the segments from ``behind`` back to ``window`` ahead of
        the one at arc length ``sigma``: the carried arc point moves on along its branch."""
        k0 = self._index(jnp.asarray(sigma, dtype=float))
        k = k0 + jnp.arange(-self.behind, self.window + 1)
        return self._segments(k, jnp.asarray(x, dtype=float))

    def at(self, sigma) -> CurvePoint:
        """The point of the polygon at unwrapped arc length ``sigma`` (m), with the unit
        tangent of its segment (``distance`` 0)."""
        sigma = jnp.asarray(sigma, dtype=float)
        k = self._index(sigma)
        n = self.points.shape[0]
        i = jnp.mod(k, n)
        a, b = self.points[i], self.points[jnp.mod(i + 1, n)]
        seg = jnp.linalg.norm(b - a)
        lam = (sigma - jnp.floor(sigma / self.total) * self.total - self.cumulative[i]) / seg
        return CurvePoint(sigma=sigma, point=a + lam * (b - a), tangent=(b - a) / seg,
                          distance=jnp.zeros(()))  # fmt: skip

    def corners_around(self, sigma):
        """``(before, i_before, after, i_after)``: the unwrapped arc lengths (m) of the last
        corner at or before ``sigma`` and of the first one after it, and their vertex
        indices (-inf and +inf, index 0, for a curve without corners)."""
        sigma = jnp.asarray(sigma, dtype=float)
        zero = jnp.zeros((), dtype=int)
        if self.corners.shape[0] == 0:
            return jnp.asarray(-jnp.inf), zero, jnp.asarray(jnp.inf), zero
        laps = jnp.floor(sigma / self.total)
        rest = sigma - laps * self.total
        c = self.corners
        n = c.shape[0]
        i = jnp.searchsorted(c, rest, side="right")  # corners c[:i] are at or before rest
        ib, ia = jnp.maximum(i - 1, 0), jnp.minimum(i, n - 1)
        before = jnp.where(i > 0, c[ib], c[n - 1] - self.total)
        after = jnp.where(i < n, c[ia], c[0] + self.total)
        vb = self.corner_index[jnp.where(i > 0, ib, n - 1)]
        va = self.corner_index[jnp.where(i < n, ia, 0)]
        return laps * self.total + before, vb, laps * self.total + after, va

    def segment_tangent(self, i) -> Float[Array, "2"]:
        """The unit tangent of segment ``i`` (from vertex i to vertex i + 1, mod N)."""
        n = self.points.shape[0]
        d = self.points[jnp.mod(i + 1, n)] - self.points[jnp.mod(i, n)]
        return d / jnp.linalg.norm(d)

    def velocity(self, x: Float[Array, "2"], nearest: CurvePoint) -> Float[Array, "2"]:
        """vbar at x for the tracked nearest point (m/s)."""
        d = nearest.distance
        g = jnp.tanh(self.convergence * d / self.speed) / jnp.where(d > 0, d, 1.0)
        g = jnp.where(d > 0, g, self.convergence / self.speed)
        return self.speed * (nearest.tangent + g * (nearest.point - x))

    def __call__(self, x):
        x = jnp.asarray(x, dtype=float)
        return self.velocity(x, self.start(x))

    def curve(self, num: int = 200):
        s = jnp.linspace(0.0, self.total, num, endpoint=False)
        pts = jax.vmap(lambda si: self._point_at(si))(s)
        return jnp.concatenate([pts, pts[:1]])

    def _point_at(self, sigma):
        k = self._index(sigma)
        n = self.points.shape[0]
        i = jnp.mod(k, n)
        a, b = self.points[i], self.points[jnp.mod(i + 1, n)]
        seg = jnp.linalg.norm(b - a)
        lam = (sigma - jnp.floor(sigma / self.total) * self.total - self.cumulative[i]) / seg
        return a + lam * (b - a)
