"""Closed Cartesian curves on a plane: the shapes a drawing arm traces.

A shape is an immutable module with a :class:`CanvasFrame` (the plane) and a period T.
``point(t)`` is the curve in the plane's own coordinates (u, v) in metres at time t
(one lap per period, constant in nothing but the formula's parameter); ``position(t)``
is the same point in world coordinates.  Everything is written with ``jax.numpy`` so
it traces, vmaps and differentiates.

The thesis's shapes (000 section 5.1 and 5.3.6), on the plane x = const, with the
canvas axes u = world y and v = world z (the y-z view of Figures 5.1, 5.17, 5.21):

* :class:`Circle` (5.3)-(5.5): ``u = r sin(w t)``, ``v = v0 - r cos(w t)``;
* :class:`Lemniscate` (5.19): ``u = a_u sqrt2 cos / (sin^2 + 1)``,
  ``v = v0 + a_v sqrt2 sin cos / (sin^2 + 1)`` (Bernoulli's lemniscate);
* :class:`Heart` (5.22): ``u = 16 a sin^3``, ``v = a (13 cos - 5 cos 2 - 2 cos 3 - cos 4) + v0``.

and any user curve: :class:`PolylineShape` (closed polygon through given points,
traversed at constant speed) and :class:`ParametricShape` (two safe expressions in t,
see :mod:`armctl._safe_eval`).

Where the thesis's printed numbers disagree with each other the defaults follow the
script that produced its joint trajectories (Appendix F): the tool point runs on the
plane x = sqrt(L2^2 - r^2) = 0.4363 m ("x ~ 0.44", (5.3)), the lemniscate is centred at
z = -0.36 (Appendix F's ``L1 = 0.36``; (5.19) prints "-L1" while Table 3.2's L1 is 0.32) and
the heart starts at its bottom tip (Appendix F evaluates (5.22) at ``t - 7.5``).
"""

import abc
import math
from collections.abc import Sequence

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .._repr import params_repr
from .._safe_eval import compile_expression
from ..errors import InputError

#: x of the thesis's drawing plane, sqrt(L2^2 - r^2) with L2 = 0.48, r = 0.2 (000 eq 5.3).
THESIS_PLANE_X = math.sqrt(0.48**2 - 0.2**2)


def _unit(v, name: str) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InputError(f"canvas frame: '{name}' must be 3 finite numbers, got {v!r}")
    norm = float(np.linalg.norm(a))
    if norm < 1e-12:
        raise InputError(f"canvas frame: '{name}' must not be the zero vector")
    return a / norm


class CanvasFrame(eqx.Module):
    """A plane in the world: ``origin``, unit ``normal`` and in-plane axes ``u_axis``, ``v_axis``.

    ``normal`` points *into* the canvas, the way a marker presses (for the thesis's upright
    whiteboard in front of the PERA, +x).  ``u_axis`` is the first in-plane axis; it is made
    orthogonal to the normal, and ``v_axis = normal x u_axis`` completes a right-handed frame
    (u, v, normal).  Canvas coordinates of a world point p are ``(u, v, w)`` with
    ``w = (p - origin) . normal`` its signed distance: ``w > 0`` is behind the surface.
    """

    def __repr__(self) -> str:
        """The class and its parameters, small arrays by value (:mod:`armctl._repr`)."""
        return params_repr(self)

    origin: Float[Array, "3"]
    normal: Float[Array, "3"]
    u_axis: Float[Array, "3"]
    v_axis: Float[Array, "3"]

    def __init__(self, origin=(THESIS_PLANE_X, 0.0, 0.0), normal=(1.0, 0.0, 0.0), u_axis=None):
        o = np.asarray(origin, dtype=float)
        if o.shape != (3,) or not np.all(np.isfinite(o)):
            raise InputError(f"canvas frame: 'origin' must be 3 finite numbers, got {origin!r}")
        n = _unit(normal, "normal")
        if u_axis is None:  # world y projected on the plane, or world x if y is the normal
            guess = np.array([0.0, 1.0, 0.0]) if abs(n[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
        else:
            guess = _unit(u_axis, "u_axis")
        u = guess - (guess @ n) * n
        if np.linalg.norm(u) < 1e-9:
            raise InputError("canvas frame: 'u_axis' must not be parallel to the normal")
        u = u / np.linalg.norm(u)
        self.origin = jnp.asarray(o)
        self.normal = jnp.asarray(n)
        self.u_axis = jnp.asarray(u)
        self.v_axis = jnp.asarray(np.cross(n, u))

    def to_world(self, uv: Float[Array, "... 2"], w=0.0) -> Float[Array, "... 3"]:
        """World point of canvas coordinates (u, v) at signed distance ``w`` along the normal."""
        uv, w = jnp.asarray(uv), jnp.asarray(w)
        batch = jnp.broadcast_shapes(uv.shape[:-1], w.shape)
        uv, w = jnp.broadcast_to(uv, (*batch, 2)), jnp.broadcast_to(w, batch)[..., None]

        def each(axis):  # one copy of a frame vector per point
            return jnp.broadcast_to(axis, (*batch, 3))

        return (
            each(self.origin)
            + uv[..., :1] * each(self.u_axis)
            + uv[..., 1:2] * each(self.v_axis)
            + w * each(self.normal)
        )

    def to_canvas(self, p: Float[Array, "... 3"]) -> Float[Array, "... 3"]:
        """Canvas coordinates (u, v, w) of world points ``p``."""
        p = jnp.asarray(p)
        d = p - jnp.broadcast_to(self.origin, p.shape)
        return jnp.stack([d @ self.u_axis, d @ self.v_axis, d @ self.normal], axis=-1)

    def shifted(self, offset: float) -> "CanvasFrame":
        """The same plane moved by ``offset`` metres along its normal (away from the arm if > 0)."""
        return eqx.tree_at(lambda f: f.origin, self, self.origin + offset * self.normal)


class AbstractShape(eqx.Module):
    """A closed curve on a canvas plane, traced once per ``period``.

    Subclasses implement :meth:`point`; everything else follows.
    """

    def __repr__(self) -> str:
        """The class and its parameters, small arrays by value (:mod:`armctl._repr`)."""
        return params_repr(self)

    canvas: eqx.AbstractVar[CanvasFrame]
    period: eqx.AbstractVar[float]

    @abc.abstractmethod
    def point(self, t: Float[Array, ""]) -> Float[Array, "2"]:
        """The curve at time t in canvas coordinates (u, v), m."""

    def position(self, t: Float[Array, ""]) -> Float[Array, "3"]:
        """The curve at time t in world coordinates, m."""
        return self.canvas.to_world(self.point(jnp.asarray(t, dtype=float)))

    def points(self, n: int = 1000) -> Float[Array, "n 2"]:
        """``n`` points over one period, canvas coordinates (the last one is not t = T)."""
        ts = jnp.arange(n, dtype=float) * (self.period / n)
        return jax.vmap(self.point)(ts)

    def positions(self, ts) -> Float[Array, "k 3"]:
        """World positions at the times ``ts``."""
        return jax.vmap(self.position)(jnp.asarray(ts, dtype=float))

    def length(self, n: int = 4000) -> float:
        """Arc length of one lap, m (closed polygon through ``n`` samples)."""
        p = np.asarray(self.points(n))
        return float(np.sum(np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1)))


def _check_period(period: float, what: str) -> None:
    if not (isinstance(period, int | float) and period > 0 and math.isfinite(period)):
        raise InputError(f"{what}: period must be a positive number of seconds, got {period!r}")


def _omega(period: float) -> float:
    return 2 * math.pi / period


class Circle(AbstractShape):
    """The circle (000 eq 5.3-5.5): ``u = u0 + r sin(w t)``, ``v = v0 - r cos(w t)``.

    Defaults: r = 0.2 m, T = 15 s, centre (0, -0.32) (the elbow height, ``-L1``; (5.5)
    prints 0.36, see the module docstring), on the thesis plane.
    """

    radius: float = 0.2
    period: float = 15.0
    center: tuple[float, float] = (0.0, -0.32)
    canvas: CanvasFrame = eqx.field(default_factory=CanvasFrame)

    def __check_init__(self):
        _check_period(self.period, "circle")
        if not self.radius > 0:
            raise InputError(f"circle: radius must be positive, got {self.radius!r}")

    def point(self, t):
        w = _omega(self.period)
        return jnp.stack(
            [
                self.center[0] + self.radius * jnp.sin(w * t),
                self.center[1] - self.radius * jnp.cos(w * t),
            ]
        )


class Lemniscate(AbstractShape):
    """Bernoulli's lemniscate (000 eq 5.19), the infinity sign.

    ``u = u0 + a_u sqrt2 cos(w t) / (sin^2(w t) + 1)``,
    ``v = v0 + a_v sqrt2 sin(w t) cos(w t) / (sin^2(w t) + 1)``;
    defaults a_u = 0.16 m (Appendix F's ``0.8 a``, a = 0.2), a_v = 0.2 m, centre (0, -0.36).
    """

    half_width: float = 0.16
    half_height: float = 0.2
    period: float = 15.0
    center: tuple[float, float] = (0.0, -0.36)
    canvas: CanvasFrame = eqx.field(default_factory=CanvasFrame)

    def __check_init__(self):
        _check_period(self.period, "lemniscate")
        if not (self.half_width > 0 and self.half_height > 0):
            raise InputError("lemniscate: half_width and half_height must be positive")

    def point(self, t):
        w = _omega(self.period)
        s, c = jnp.sin(w * t), jnp.cos(w * t)
        den = s * s + 1.0
        r2 = math.sqrt(2.0)
        return jnp.stack(
            [
                self.center[0] + self.half_width * r2 * c / den,
                self.center[1] + self.half_height * r2 * s * c / den,
            ]
        )


class Heart(AbstractShape):
    """The heart curve (000 eq 5.22) with scale ``a`` (1/80 m per unit).

    ``u = u0 + 16 a sin^3(w t')``,
    ``v = v0 + a (13 cos(w t') - 5 cos(2 w t') - 2 cos(3 w t') - cos(4 w t'))``, with
    ``t' = t - shift``.  Defaults: a = 1/80 m, v0 = -0.4 m, ``shift = T/2`` as Appendix F's
    script (``t(i) - 7.5``), so the curve starts at its bottom tip (where (5.24) puts q0).
    """

    scale: float = 1 / 80
    period: float = 15.0
    center: tuple[float, float] = (0.0, -0.4)
    shift: float | None = None
    canvas: CanvasFrame = eqx.field(default_factory=CanvasFrame)

    def __check_init__(self):
        _check_period(self.period, "heart")
        if not self.scale > 0:
            raise InputError(f"heart: scale must be positive, got {self.scale!r}")

    def point(self, t):
        w = _omega(self.period)
        shift = self.period / 2 if self.shift is None else self.shift
        x = w * (t - shift)
        a = self.scale
        return jnp.stack(
            [
                self.center[0] + a * 16 * jnp.sin(x) ** 3,
                self.center[1]
                + a * (13 * jnp.cos(x) - 5 * jnp.cos(2 * x) - 2 * jnp.cos(3 * x) - jnp.cos(4 * x)),
            ]
        )


class PolylineShape(AbstractShape):
    """A closed polygon through ``vertices`` (canvas coordinates, m), at constant speed.

    The last vertex connects back to the first.  The position is piecewise linear in t
    (corners are corners: a fit of it rounds them, see :mod:`armctl.references._fit`).
    """

    vertices: Float[Array, "m 2"] = eqx.field(default=None)
    period: float = 15.0
    canvas: CanvasFrame = eqx.field(default_factory=CanvasFrame)

    def __init__(self, vertices, period: float = 15.0, canvas: CanvasFrame | None = None):
        v = np.asarray(vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
            raise InputError(
                f"polyline shape: need at least 3 points [u, v], got shape {tuple(v.shape)}"
            )
        if not np.all(np.isfinite(v)):
            raise InputError("polyline shape: points must be finite numbers")
        seg = np.linalg.norm(np.roll(v, -1, axis=0) - v, axis=1)
        if np.any(seg < 1e-9):
            i = int(np.flatnonzero(seg < 1e-9)[0])
            raise InputError(f"polyline shape: points {i + 1} and {(i + 1) % len(v) + 1} coincide")
        _check_period(period, "polyline shape")
        self.vertices = jnp.asarray(v)
        self.period = float(period)
        self.canvas = CanvasFrame() if canvas is None else canvas

    def point(self, t):
        v = self.vertices
        nxt = jnp.roll(v, -1, axis=0)
        seg = jnp.linalg.norm(nxt - v, axis=1)
        cum = jnp.concatenate([jnp.zeros(1), jnp.cumsum(seg)])
        s = jnp.mod(t / self.period, 1.0) * cum[-1]
        i = jnp.clip(jnp.searchsorted(cum, s, side="right") - 1, 0, v.shape[0] - 1)
        frac = (s - cum[i]) / seg[i]
        return v[i] + frac * (nxt[i] - v[i])


class ParametricShape(AbstractShape):
    """A closed curve given by two expressions in ``t`` (s): ``u(t)``, ``v(t)`` in metres.

    The expressions use the safe grammar of :mod:`armctl._safe_eval` (numbers, ``pi``,
    ``sin``, ``cos``, ``sqrt``, ..., the variable ``t``), e.g. ``u = "0.1*cos(2*pi*t/10)"``.
    The curve must close: ``(u, v)(T) = (u, v)(0)`` to within 0.1 mm.
    """

    u_expr: str = eqx.field(static=True, default="")
    v_expr: str = eqx.field(static=True, default="")
    period: float = 15.0
    canvas: CanvasFrame = eqx.field(default_factory=CanvasFrame)

    def __check_init__(self):
        _check_period(self.period, "parametric shape")
        if not (self.u_expr.strip() and self.v_expr.strip()):
            raise InputError("parametric shape: give both expressions u(t) and v(t)")
        for name, text in (("u", self.u_expr), ("v", self.v_expr)):
            f = compile_expression(text, ("t",))
            try:
                a, b = float(f(math, t=0.0)), float(f(math, t=float(self.period)))
            except InputError as err:
                raise InputError(f"parametric shape {name}: {err}") from None
            if not (math.isfinite(a) and math.isfinite(b)):
                raise InputError(f"parametric shape {name}(t) = '{text}' is not finite at t = 0")
            if abs(a - b) > 1e-4:
                raise InputError(
                    f"parametric shape: {name}(t) = '{text}' does not close: {name}(0) = {a:.6g} m, "
                    f"{name}(T = {self.period:g}) = {b:.6g} m (a drawn shape repeats every period)"
                )

    def point(self, t):
        fu = compile_expression(self.u_expr, ("t",))
        fv = compile_expression(self.v_expr, ("t",))
        t = jnp.asarray(t, dtype=float)
        return jnp.stack([jnp.asarray(fu(jnp, t=t), dtype=float) + 0.0 * t, fv(jnp, t=t) + 0.0 * t])


def thesis_shape(name: str, canvas: CanvasFrame | None = None, period: float = 15.0):
    """The thesis's circle, lemniscate or heart (defaults above) on ``canvas``."""
    from ..errors import unknown

    kinds: dict[str, type] = {"circle": Circle, "lemniscate": Lemniscate, "heart": Heart}
    if name not in kinds:
        raise unknown("shape", name, kinds)
    canvas = CanvasFrame() if canvas is None else canvas
    return kinds[name](period=period, canvas=canvas)


def shape_names() -> Sequence[str]:
    """The named shapes :func:`thesis_shape` knows."""
    return ("circle", "lemniscate", "heart")
