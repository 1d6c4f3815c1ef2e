"""Task maps and artificial potential energies (APEs) for transpose-Jacobian control.

Thesis 001 chapter 3 and section 4.1.

A **task map** ``x = task(robot, q)`` is a smooth function from joint positions to
task coordinates: the end-effector position in the plane (:class:`PlanarPosition`),
in space (:class:`Position3D`), or the planar pose ``h = (x1, x2, theta)`` of 001
(4.2)-(4.3) (:class:`PlanarPose`).  Its Jacobian ``J = dx/dq`` comes from
forward-mode autodiff of the forward kinematics (:meth:`AbstractTaskMap.jacobian`),
so (4.4) is never written by hand.

An **artificial potential** ``U(x)`` is a smooth scalar with its minimum at the
target (001 Remark 3).  :class:`QuadraticPotential` is ``1/2 e^T K_p e`` (3.2),
:class:`LogCoshPotential` is ``sum_i (k_i / lambda_i) ln cosh(lambda_i e_i)`` (3.6),
``e = xbar - x``; its gradient is the saturating tanh law (3.7).  Potentials add
(``U1 + U2``).  Any subclass of :class:`AbstractPotential` works with
:class:`~armctl.control.TransposeJacobian`: the controller differentiates
``U(task(robot, q))`` with respect to q (001 (3.1)).
"""

import abc

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, ArrayLike, Float

from .._repr import params_repr
from .._types import as_float
from ..errors import GainError, InputError
from ..robots import AbstractRobot
from ._gains import check_positive, check_spd


def _wrap(a):
    """Angle(s) wrapped to (-pi, pi]."""
    return jnp.arctan2(jnp.sin(a), jnp.cos(a))


# ---------------------------------------------------------------------------
# task maps
# ---------------------------------------------------------------------------


class AbstractTaskMap(eqx.Module):
    """A smooth map q -> x from joint positions to task coordinates."""

    def __repr__(self) -> str:
        """The class and its parameters, small arrays by value (:mod:`armctl._repr`)."""
        return params_repr(self)

    @property
    @abc.abstractmethod
    def dim(self) -> int:
        """Number of task coordinates m."""

    @abc.abstractmethod
    def __call__(self, robot: AbstractRobot, q: Float[Array, " n"]) -> Float[Array, " m"]:
        """Task coordinates x(q)."""

    def jacobian(self, robot: AbstractRobot, q: Float[Array, " n"]) -> Float[Array, "m n"]:
        """J(q) = dx/dq by forward-mode autodiff."""
        return jax.jacfwd(lambda q_: self(robot, q_))(jnp.asarray(q, dtype=float))

    def value_and_jacobian(
        self, robot: AbstractRobot, q: Float[Array, " n"]
    ) -> tuple[Float[Array, " m"], Float[Array, "m n"]]:
        """x(q) and J(q) from one forward-mode pass."""

        def f(q_):
            x = self(robot, q_)
            return x, x

        J, x = jax.jacfwd(f, has_aux=True)(jnp.asarray(q, dtype=float))
        return x, J

    def velocity(self, robot: AbstractRobot, q, qd) -> Float[Array, " m"]:
        """Task velocity xdot = J(q) qdot (one Jacobian-vector product)."""
        q, qd = jnp.asarray(q, dtype=float), jnp.asarray(qd, dtype=float)
        return jax.jvp(lambda q_: self(robot, q_), (q,), (qd,))[1]


class Position3D(AbstractTaskMap):
    """End-effector position in the world frame, ``x in R^3`` (m)."""

    @property
    def dim(self) -> int:
        return 3

    def __call__(self, robot, q):
        return robot.tool_frame(q)[:3, 3]


class PlanarPosition(AbstractTaskMap):
    """End-effector position in a world coordinate plane, ``x in R^2`` (m).

    ``axes`` picks the two world coordinates (default x, y: the plane of the
    planar arms of 001 section 3.3-3.4, whose joint axes are along world z).
    """

    axes: tuple[int, int] = eqx.field(static=True, default=(0, 1))

    @property
    def dim(self) -> int:
        return 2

    def __call__(self, robot, q):
        p = robot.tool_frame(q)[:3, 3]
        return p[jnp.asarray(self.axes)]


class PlanarPose(AbstractTaskMap):
    """The planar pose ``h = (x1, x2, theta)`` of 001 (4.2)-(4.3) (m, m, rad).

    ``theta`` is the angle of the tool frame's x axis in the world x-y plane
    (``atan2(R_21, R_11)``; for the planar arm theta = q1 + q2 + q3).  It is
    returned on the branch ``(theta_center - pi, theta_center + pi]`` so that it is
    smooth in a neighbourhood of ``theta_center`` (set it to the target angle and
    the orientation error never wraps).  The velocity of theta is smooth everywhere.
    """

    theta_center: Float[Array, ""] = eqx.field(default=0.0, converter=as_float)

    @property
    def dim(self) -> int:
        return 3

    def __call__(self, robot, q):
        T = robot.tool_frame(q)
        theta = self.theta_center + _wrap(jnp.arctan2(T[1, 0], T[0, 0]) - self.theta_center)
        return jnp.stack([T[0, 3], T[1, 3], theta])


# ---------------------------------------------------------------------------
# potentials
# ---------------------------------------------------------------------------


class AbstractPotential(eqx.Module):
    """A smooth artificial potential U(x) with its minimum at ``target``."""

    def __repr__(self) -> str:
        """The class and its parameters, small arrays by value (:mod:`armctl._repr`)."""
        return params_repr(self)

    @abc.abstractmethod
    def __call__(self, x: Float[Array, " m"]) -> Float[Array, ""]:
        """U(x), J."""

    def gradient(self, x: Float[ArrayLike, " m"]) -> Float[Array, " m"]:
        """dU/dx by reverse-mode autodiff."""
        return jax.grad(self.__call__)(jnp.asarray(x, dtype=float))

    def __add__(self, other: "AbstractPotential") -> "SumPotential":
        if not isinstance(other, AbstractPotential):
            return NotImplemented
        left = self.terms if isinstance(self, SumPotential) else (self,)
        right = other.terms if isinstance(other, SumPotential) else (other,)
        return SumPotential(terms=(*left, *right))


def _as_gain_matrix(K, m: int, law: str, name: str) -> Array:
    K = jnp.asarray(K, dtype=float)
    if K.ndim == 0:
        K = K * jnp.eye(m)
    elif K.ndim == 1:
        K = jnp.diag(K)
    if K.shape != (m, m):
        raise GainError(f"{law}: {name} must be {m}x{m} for a {m}-D target, got {K.shape}")
    return K


class QuadraticPotential(AbstractPotential):
    """``U = 1/2 (xbar - x)^T K_p (xbar - x)`` (001 (3.2), and (4.5) for poses).

    ``Kp``: a scalar, the diagonal, or a symmetric positive definite matrix.
    """

    target: Float[Array, " m"] = eqx.field(converter=as_float)
    Kp: Float[Array, "m m"] = eqx.field(converter=as_float)

    def __init__(self, target, Kp):
        self.target = jnp.asarray(target, dtype=float)
        if self.target.ndim != 1:
            raise InputError(f"potential target must be a vector, got shape {self.target.shape}")
        self.Kp = _as_gain_matrix(Kp, self.target.shape[0], "quadratic potential", "Kp")

    def __check_init__(self):
        check_spd("Kp", "quadratic potential (001 eq 3.2)", self.Kp)

    def __call__(self, x):
        e = self.target - x
        return 0.5 * e @ self.Kp @ e


def log_cosh(z):
    """``ln cosh z`` without overflow (``logaddexp(z, -z) - ln 2``)."""
    return jnp.logaddexp(z, -z) - jnp.log(2.0)


class LogCoshPotential(AbstractPotential):
    """``U = sum_i (k_i / lambda_i) ln cosh(lambda_i (xbar_i - x_i))`` (001 (3.6)).

    Its restoring force ``-dU/dx = K_p tanh(lambda (xbar - x))`` is (3.7): bounded
    by k_i per axis far from the target, ``K_p lambda (xbar - x)`` near it.  The
    thesis writes ``k_i / lambda_i`` outside and a single lambda inside; (3.7) is
    the gradient only when they are the same, which this class enforces by using
    ``lam_i`` in both places (``lam`` may be a scalar).
    """

    target: Float[Array, " m"] = eqx.field(converter=as_float)
    k: Float[Array, " m"] = eqx.field(converter=as_float)
    lam: Float[Array, " m"] = eqx.field(converter=as_float)

    def __init__(self, target, k, lam):
        self.target = jnp.asarray(target, dtype=float)
        if self.target.ndim != 1:
            raise InputError(f"potential target must be a vector, got shape {self.target.shape}")
        m = self.target.shape[0]
        k = jnp.asarray(k, dtype=float)
        if k.ndim == 2:  # a diagonal K_p given as a matrix
            k = jnp.diag(k)
        self.k = jnp.broadcast_to(k, (m,))
        self.lam = jnp.broadcast_to(jnp.asarray(lam, dtype=float), (m,))

    def __check_init__(self):
        law = "log-cosh potential (001 eq 3.6)"
        check_positive("k", law, self.k)
        check_positive("lambda", law, self.lam)

    def __call__(self, x):
        e = self.target - x
        return jnp.sum(self.k / self.lam * log_cosh(self.lam * e))


class SumPotential(AbstractPotential):
    """The sum of potentials (e.g. a position and an orientation term)."""

    terms: tuple[AbstractPotential, ...]

    def __call__(self, x):
        return sum(term(x) for term in self.terms)
