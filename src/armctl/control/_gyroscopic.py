"""Gyroscopic forces: torques that steer the motion without doing work (001 chapter 3, App. A).

A torque is gyroscopic when ``qdot^T tau = 0`` at every state (001 Definition 2.2).
Every term here has the form ``W(q, qdot) qdot`` with W skew-symmetric:

* :func:`gyroscopic_force` -- the task-space force ``F = k (vbar xdot^T - xdot vbar^T) xdot``
  ``= k [vbar |xdot|^2 - xdot (xdot^T vbar)]``; in 3-D this is ``k xdot x (vbar x xdot)``
  (001 (3.13)).  The skew-matrix form holds in any dimension (the planar position
  task, the SE(2) pose h = (x1, x2, theta) of (4.5)).  It pulls xdot toward vbar.
  The thesis's second form of (3.13) and (3.18)/(4.5) print the matrix in the
  opposite order ``(xdot vbar^T - vbar xdot^T)``, which pushes xdot *away* from vbar;
  the cross-product form and Appendix A's (A.1) agree on the sign used here.
* :class:`TaskGyroscopic` -- that force mapped to the joints by ``J(q)^T`` (Lemma 3.2),
  with ``vbar = field(x(q))`` a desired velocity field
  (:mod:`armctl.references` ``*Field``).
* :class:`JointGyroscopic` -- the joint-space term ``k_g (qbar qdot^T - qdot qbar^T) qdot``
  of (A.1), qbar a constant desired joint velocity.

:class:`WithGyroscopic` adds any number of such terms to any base controller
((3.8), (3.12), (3.18), (4.5)).  :class:`JointGyroscopicControl` is the Appendix A
law (A.1).  Both report each gyroscopic torque through ``work_terms`` so the
simulator records ``qdot^T tau_g`` per sample in ``Trajectory.work_checks``.
"""

import abc
from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from .._params import param
from .._repr import params_repr
from .._types import as_float
from ..errors import InputError
from ..references import AbstractVelocityField
from ..robots import AbstractRobot, coriolis_matrix, gravity_torque, tool_kinematics
from ._base import AbstractController
from ._measurement import PositionMeasurement, StateMeasurement
from ._potentials import AbstractTaskMap, PlanarPosition, Position3D


def _vec(x) -> Array:
    return jnp.asarray(x, dtype=float)


def gyroscopic_force(k, vbar: Float[Array, " m"], xdot: Float[Array, " m"]) -> Float[Array, " m"]:
    """``k (vbar xdot^T - xdot vbar^T) xdot = k [vbar |xdot|^2 - xdot (xdot . vbar)]``.

    Orthogonal to xdot for any k, vbar, xdot; equal to ``k xdot x (vbar x xdot)`` in 3-D.
    """
    return k * (vbar * (xdot @ xdot) - xdot * (xdot @ vbar))


class AbstractGyroscopicTerm(eqx.Module):
    """A joint torque ``tau_g(t, q, qdot)`` with ``qdot^T tau_g = 0``."""

    def __repr__(self) -> str:
        """The class and its parameters, small arrays by value (:mod:`armctl._repr`)."""
        return params_repr(self)

    @abc.abstractmethod
    def torque(self, t, q: Float[Array, " n"], qd: Float[Array, " n"]) -> Float[Array, " n"]:
        """The gyroscopic joint torque, N m."""


class TaskGyroscopic(AbstractGyroscopicTerm):
    """``tau_g = J(q)^T k (vbar xdot^T - xdot vbar^T) xdot``, ``vbar = field(x(q))`` (001 (3.13)).

    ``field`` is any callable ``x -> vbar`` of the task dimension, typically a
    velocity field of :mod:`armctl.references`; ``k`` is the gain k_p^g (k^g for
    poses, (4.5)).  ``task`` gives x(q); left ``None`` it is the task map of the
    :class:`~armctl.control.TransposeJacobian` the term is attached to (which then
    shares its x, J with the term), and the planar end-effector position
    (:class:`PlanarPosition`) anywhere else.
    """

    robot: AbstractRobot
    field: AbstractVelocityField
    k: Float[Array, ""] = eqx.field(converter=_vec)
    task: AbstractTaskMap | None = None

    def resolved_task(self, default: AbstractTaskMap | None = None) -> AbstractTaskMap:
        if self.task is not None:
            return self.task
        return PlanarPosition() if default is None else default

    def task_force(self, x, xdot) -> Float[Array, " m"]:
        """The task-space force F at task position x and velocity xdot."""
        return gyroscopic_force(self.k, self.field(x), xdot)

    def torque_from_task(self, x, xdot, J) -> Float[Array, " n"]:
        """J^T F(x, xdot), reusing a task position, velocity and Jacobian already computed."""
        return J.T @ self.task_force(x, xdot)

    def torque(self, t, q, qd):
        task = self.resolved_task()
        if type(task) is Position3D:
            # the tool position and its geometric Jacobian from one kinematics pass
            x, _, J6 = tool_kinematics(self.robot, jnp.asarray(q, dtype=float))
            J = J6[:3]
        else:
            x, J = task.value_and_jacobian(self.robot, q)
        return self.torque_from_task(x, J @ qd, J)


class JointGyroscopic(AbstractGyroscopicTerm):
    """``tau_g = k_g (qbar qdot^T - qdot qbar^T) qdot`` with a constant qbar (001 (A.1))."""

    qbar_dot: Float[Array, " n"] = eqx.field(converter=_vec)
    kg: Float[Array, ""] = eqx.field(converter=_vec)

    def torque(self, t, q, qd):
        return gyroscopic_force(self.kg, self.qbar_dot, qd)


class WithGyroscopic(AbstractController):
    """``u = base(...) + sum_g tau_g(t, q, qdot)``: gyroscopic force shaping (001 (3.8), (3.12)).

    The storage function is the base controller's (a gyroscopic term does no work,
    001 Lemma 3.1), so ``lyapunov`` delegates to ``base``.  ``work_terms`` returns
    every gyroscopic torque (and the base's own work terms, if any).
    """

    base: AbstractController
    terms: tuple[AbstractGyroscopicTerm, ...]
    measurement: ClassVar = StateMeasurement

    def __init__(self, base: AbstractController, terms):
        if isinstance(terms, AbstractGyroscopicTerm):
            terms = (terms,)
        self.base = base
        self.terms = tuple(terms)
        for term in self.terms:
            if not isinstance(term, AbstractGyroscopicTerm):
                raise InputError(
                    f"gyroscopic shaping: {type(term).__name__} is not a gyroscopic term"
                )

    @property
    def law(self) -> str:  # type: ignore[override]
        return f"{self.base.law} + gyroscopic force shaping (001 eq 3.12)"

    @property
    def state_size(self):
        return self.base.state_size

    def init(self):
        return self.base.init()

    def _base_measurement(self, measurement):
        if self.base.measurement is PositionMeasurement:
            return PositionMeasurement(q=measurement.q)
        return measurement

    def __call__(self, t, measurement, reference, state):
        u, x_c_dot = self.base(t, self._base_measurement(measurement), reference, state)
        for term in self.terms:
            u = u + term.torque(t, measurement.q, measurement.qd)
        return u, x_c_dot

    def lyapunov(self, q, p, reference, state):
        return self.base.lyapunov(q, p, reference, state)

    @property
    def work_terms(self):
        """``(t, q, qd, ref, x_c) -> [tau_g, ...]``, or None when there is no term at all."""
        if not self.terms and self.base.work_terms is None:
            return None
        return self._work_terms

    def _work_terms(self, t, q, qd, reference, state) -> list[Float[Array, " n"]]:
        own = self.base.work_terms
        base_terms = list(own(t, q, qd, reference, state)) if own is not None else []
        return base_terms + [term.torque(t, q, qd) for term in self.terms]


class JointGyroscopicControl(AbstractController):
    """The Appendix A law ``tau = k_g (qbar qdot^T - qdot qbar^T) qdot + N(q)`` (001 (A.1)).

    ``qbar_dot`` is the constant desired joint velocity (rad/s).  Without gravity the
    law only turns the joint velocity: kinetic energy is conserved and the direction
    error ``theta = angle(qdot, qbar)`` ends up oscillating in a band that narrows
    as k_g grows (Table A.1).  ``coriolis_compensation=True`` adds ``C(q, qdot) qbar``,
    which cancels the indefinite term of (A.2) (it is not gyroscopic).
    """

    robot: AbstractRobot
    qbar_dot: Float[Array, " n"] = param(
        unit="rad/s", doc="desired joint velocity", converter=as_float
    )
    kg: Float[Array, ""] = param(
        unit="N m s/rad^2",
        positive=True,
        search=(0.1, 100.0),
        doc="gyroscopic gain k_g (001 eq A.1)",
        converter=as_float,
    )
    coriolis_compensation: bool = param(
        static=True, default=False, doc="add C(q, qd) qbar_dot (cancels the last term of A.2)"
    )
    measurement: ClassVar = StateMeasurement
    law: ClassVar[str] = "joint-space gyroscopic control (001 eq A.1)"
    report: ClassVar[str | None] = "direction"

    def __check_init__(self):
        if self.qbar_dot.shape != (self.robot.n,):
            raise InputError(
                f"{self.law}: qbar_dot must have {self.robot.n} entries, got {self.qbar_dot.shape}"
            )

    def gyroscopic_torque(self, q, qd):
        return gyroscopic_force(self.kg, self.qbar_dot, qd)

    def __call__(self, t, measurement, reference, state):
        q, qd = measurement.q, measurement.qd
        u = self.gyroscopic_torque(q, qd) + gravity_torque(self.robot, q)
        if self.coriolis_compensation:
            u = u + coriolis_matrix(self.robot, q, qd) @ self.qbar_dot
        return u, state

    def lyapunov(self, q, p, reference, state):
        """V = 1/2 (qdot - qbar)^T M (qdot - qbar) (001 App. A)."""
        M = self.robot.mass_matrix(q)
        e = jnp.linalg.solve(M, p) - self.qbar_dot
        return 0.5 * e @ M @ e

    def work_terms(self, t, q, qd, reference, state):
        return [self.gyroscopic_torque(q, qd)]
