"""Desired velocity fields ``vbar(x)`` for gyroscopic path following (001 section 3.2.2).

A velocity field is an immutable module ``x -> vbar(x)`` on the task space R^m.  The
gyroscopic force (001 (3.13)) turns the end-effector velocity toward it, so the field
encodes the desired *path*, not a timing.

Base fields (the desired path through a canonical place):

* :class:`Rectilinear` -- (3.14) in 2-D, (3.16) in 3-D (any ``dim``): unit-speed flow
  along the -x1 axis to the origin; away from the axis it turns toward the axis, more
  sharply for larger ``rho``.
* :class:`Circular` -- (3.17): the circle of radius r about the origin, attracting
  (``alpha > 0``) and circulating counter-clockwise for ``beta > 0``.

:class:`AffineField` moves a base field: with ``y = A (x - c)``,
``vbar(x) = s A^-1 Vbar(A (x - c))``.  For s = 1 the field's integral curves are the
images ``x = A^-1 y + c`` of the base curves (a circle becomes an ellipse).  The
thesis transform (3.15) ``R^T(theta) Vbar(R(theta)(x - xbar) / |x0 - xbar|)`` is the
case ``A = R / L``, ``c = xbar``, ``s = 1 / L`` (unit speed kept).

Constructors: :func:`rectilinear_field` (any start and target, 2-D or 3-D),
:func:`circle_field`, :func:`ellipse_field`.  ``field.curve(num)`` samples the path a
field encodes (for plots and for :mod:`armctl.analysis` deviation metrics).
"""

import abc

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from .._repr import params_repr
from .._types import as_float
from ..errors import InputError


def _concrete_positive(name: str, value) -> None:
    import jax

    if isinstance(value, jax.core.Tracer):
        return
    v = jnp.asarray(value)
    if not bool(jnp.all(jnp.isfinite(v))) or bool(jnp.any(v <= 0)):
        raise InputError(f"velocity field: {name} must be positive and finite, got {v}")


class AbstractVelocityField(eqx.Module):
    """A desired velocity field on R^m."""

    def __repr__(self) -> str:
        """The class and its parameters, small arrays by value (:mod:`armctl._repr`)."""
        return params_repr(self)

    @property
    @abc.abstractmethod
    def dim(self) -> int:
        """Task-space dimension m."""

    @abc.abstractmethod
    def __call__(self, x: Float[Array, " m"]) -> Float[Array, " m"]:
        """vbar(x)."""

    @abc.abstractmethod
    def curve(self, num: int = 200) -> Float[Array, "num m"]:
        """``num`` points along the path the field encodes, in order of travel."""

    def evaluate(self, points: Float[Array, "k m"]) -> Float[Array, "k m"]:
        """vbar at many points (vmapped)."""
        import jax

        return jax.vmap(self)(jnp.asarray(points, dtype=float))


class Rectilinear(AbstractVelocityField):
    """``Vbar(x) = -(e1 + rho x_perp) / sqrt(1 + rho^2 |x_perp|^2)``, ``x_perp = (0, x2, .., xm)``.

    For ``dim = 2`` this is 001 (3.14) ``(-1, -rho x2) / sqrt(1 + rho^2 x2^2)``; for
    ``dim = 3`` it is (3.16).  Unit norm everywhere; the encoded path is the segment
    from (1, 0, ...) to the origin.
    """

    rho: Float[Array, ""] = eqx.field(converter=as_float)
    ndim: int = eqx.field(static=True, default=2)

    def __check_init__(self):
        if self.ndim < 2:
            raise InputError("rectilinear field: dim must be at least 2")
        _concrete_positive("rho", self.rho)

    @property
    def dim(self) -> int:
        return self.ndim

    def __call__(self, x):
        x = jnp.asarray(x, dtype=float)
        perp = x.at[0].set(0.0)
        e1 = jnp.zeros_like(x).at[0].set(1.0)
        return -(e1 + self.rho * perp) / jnp.sqrt(1.0 + self.rho**2 * (perp @ perp))

    def curve(self, num: int = 200):
        s = jnp.linspace(1.0, 0.0, num)
        return jnp.zeros((num, self.ndim)).at[:, 0].set(s)


class Circular(AbstractVelocityField):
    """001 (3.17): ``Vbar = beta (-x2, x1) - alpha x (1 - r / |x|)``, ``Vbar(0) = 0``.

    The radial part ``-alpha (|x| - r) x/|x|`` attracts to the circle of radius r; the
    tangential part circulates counter-clockwise for ``beta > 0`` (speed beta r on
    the circle).  Not normalised.
    """

    radius: Float[Array, ""] = eqx.field(converter=as_float)
    alpha: Float[Array, ""] = eqx.field(converter=as_float)
    beta: Float[Array, ""] = eqx.field(converter=as_float)

    def __check_init__(self):
        _concrete_positive("radius", self.radius)

    @property
    def dim(self) -> int:
        return 2

    def __call__(self, x):
        x = jnp.asarray(x, dtype=float)
        r2 = x @ x
        safe = jnp.where(r2 > 0, r2, 1.0)
        norm = jnp.sqrt(safe)
        v = jnp.stack([-self.beta * x[1], self.beta * x[0]]) - self.alpha * x * (
            1.0 - self.radius / norm
        )
        return jnp.where(r2 > 0, v, jnp.zeros_like(x))

    def curve(self, num: int = 200):
        turn = jnp.sign(self.beta + jnp.asarray(self.beta == 0, dtype=float))  # beta = 0: +1
        a = jnp.linspace(0.0, 2.0 * jnp.pi, num) * turn
        return self.radius * jnp.stack([jnp.cos(a), jnp.sin(a)], axis=-1)


class AffineField(AbstractVelocityField):
    """``vbar(x) = scale A^-1 Vbar(A (x - centre))`` for a base field Vbar.

    ``matrix`` A must be invertible.  Integral curves of the base field map to
    integral curves of this one by ``x = A^-1 y + centre`` (with ``scale`` rescaling
    the speed only).
    """

    base: AbstractVelocityField
    matrix: Float[Array, "m m"]
    centre: Float[Array, " m"]
    scale: Float[Array, ""]
    inverse: Float[Array, "m m"]

    def __init__(self, base: AbstractVelocityField, matrix, centre, scale=1.0):
        self.base = base
        self.matrix = jnp.asarray(matrix, dtype=float)
        self.centre = jnp.asarray(centre, dtype=float)
        self.scale = jnp.asarray(scale, dtype=float)
        m = base.dim
        if self.matrix.shape != (m, m) or self.centre.shape != (m,):
            raise InputError(
                f"affine field: a {m}-D base field needs a {m}x{m} matrix and a {m}-vector "
                f"centre, got {self.matrix.shape} and {self.centre.shape}"
            )
        self.inverse = jnp.linalg.inv(self.matrix)

    @property
    def dim(self) -> int:
        return self.base.dim

    def __call__(self, x):
        y = self.matrix @ (jnp.asarray(x, dtype=float) - self.centre)
        return self.scale * (self.inverse @ self.base(y))

    def curve(self, num: int = 200):
        return self.base.curve(num) @ self.inverse.T + self.centre[None, :]


def rotation_to_x1(u: Float[Array, " m"]) -> Float[Array, "m m"]:
    """A rotation R (det +1) with ``R u/|u| = e1`` (2-D: the rotation by -angle(u)).

    In 2-D this is the R(theta) of 001 (3.15).  In 3-D it is the rotation about
    ``u x e1`` (Rodrigues); the rectilinear field is axisymmetric about x1, so the
    remaining roll freedom does not matter.  Higher dimensions use a Householder
    reflection composed with a sign flip of the last axis.
    """
    u = jnp.asarray(u, dtype=float)
    u = u / jnp.linalg.norm(u)
    m = u.shape[0]
    if m == 2:
        c, s = u[0], u[1]
        return jnp.array([[c, s], [-s, c]])
    e1 = jnp.zeros(m).at[0].set(1.0)
    if m == 3:
        w = jnp.cross(u, e1)
        c = u @ e1
        K = jnp.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
        near = c < -1.0 + 1e-12
        R = jnp.eye(3) + K + K @ K / (1.0 + jnp.where(near, 1.0, c))
        flip = jnp.diag(jnp.array([-1.0, -1.0, 1.0]))  # rotation by pi about z: -e1 -> e1
        return jnp.where(near, flip, R)
    v = u - e1
    vv = v @ v
    H = jnp.eye(m) - 2.0 * jnp.outer(v, v) / jnp.where(vv > 0, vv, 1.0)
    H = jnp.where(vv > 0, H, jnp.eye(m))
    D = jnp.eye(m).at[-1, -1].set(jnp.where(vv > 0, -1.0, 1.0))
    return D @ H


def rectilinear_field(start, target, rho) -> AffineField:
    """The straight path from ``start`` to ``target`` (001 (3.14)-(3.16) with (3.15)).

    ``vbar(x) = R^T Vbar(R (x - target) / L)``, ``L = |start - target|``, R the
    rotation taking ``start - target`` to +x1.  Unit speed; the field's effective
    width is ``L / rho`` metres.
    """
    start, target = jnp.asarray(start, dtype=float), jnp.asarray(target, dtype=float)
    if start.shape != target.shape or start.ndim != 1:
        raise InputError(
            f"rectilinear field: start and target must be vectors of one size, "
            f"got {start.shape} and {target.shape}"
        )
    d = start - target
    L = jnp.linalg.norm(d)
    import jax

    if not isinstance(L, jax.core.Tracer) and not float(L) > 0:
        raise InputError("rectilinear field: start and target coincide")
    R = rotation_to_x1(d)
    return AffineField(
        base=Rectilinear(rho=rho, ndim=start.shape[0]), matrix=R / L, centre=target, scale=1.0 / L
    )


def circle_field(centre, radius, alpha, beta) -> AffineField:
    """(3.17) about ``centre``: the circle of ``radius`` (m), attraction alpha, circulation beta."""
    centre = jnp.asarray(centre, dtype=float)
    if centre.shape != (2,):
        raise InputError(f"circle field: centre must have 2 entries, got {centre.shape}")
    return AffineField(
        base=Circular(radius=radius, alpha=alpha, beta=beta), matrix=jnp.eye(2), centre=centre
    )


def ellipse_field(centre, semi_axes, alpha, beta, angle=0.0) -> AffineField:
    """(3.17) stretched to the ellipse with ``semi_axes`` (a, b), its a-axis at ``angle`` rad.

    ``y = diag(1/a, 1/b) R(-angle) (x - centre)`` maps the ellipse onto the unit circle;
    for a = b = r the field equals :func:`circle_field` exactly.
    """
    centre = jnp.asarray(centre, dtype=float)
    a, b = (jnp.asarray(v, dtype=float) for v in semi_axes)
    for name, v in (("semi-axis a", a), ("semi-axis b", b)):
        _concrete_positive(name, v)
    c, s = jnp.cos(angle), jnp.sin(angle)
    A = jnp.diag(jnp.stack([1.0 / a, 1.0 / b])) @ jnp.array([[c, s], [-s, c]])
    return AffineField(
        base=Circular(radius=1.0, alpha=alpha, beta=beta), matrix=A, centre=centre, scale=1.0
    )
