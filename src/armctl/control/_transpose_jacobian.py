"""Transpose-Jacobian control with an artificial potential (001 section 3.1, 4.1).

    tau = N(q) - d/dq U(x(q)) - C_d qdot  (+ gyroscopic terms)

(001 (3.1); the thesis writes ``+ dU/dq`` for the restoring force, which with its
own (3.2) is ``-grad_q U``.)  With the quadratic potential the second term is
``J^T K_p (xbar - x)`` (3.2), with the log-cosh potential ``J^T K_p tanh(lambda (xbar - x))``
(3.7); any smooth :class:`~armctl.control.AbstractPotential` works, its gradient
taken by autodiff through the forward kinematics, so no Jacobian is formed by hand
and no kinematics is inverted.  Gyroscopic terms (``gyroscopic=``) are added as in
(3.12)/(3.18)/(4.5); they are reported by ``work_terms``.

The storage function (3.3)/(3.9) is ``V = 1/2 qdot^T M qdot + U(x(q))`` (gravity
cancelled by N), non-increasing along the closed loop: ``Vdot = -qdot^T C_d qdot``.
"""

from collections.abc import Mapping
from typing import ClassVar

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .._params import Param
from .._types import as_gain_matrix
from ..errors import InputError
from ..robots import AbstractRobot, gravity_torque
from ._base import AbstractController
from ._gains import check_spd
from ._gyroscopic import AbstractGyroscopicTerm, TaskGyroscopic
from ._measurement import StateMeasurement
from ._orientation import OrientationGyroscopic, Pose3D, PosePotential
from ._potentials import (
    AbstractPotential,
    AbstractTaskMap,
    LogCoshPotential,
    PlanarPosition,
    Position3D,
    QuadraticPotential,
)
from ._task_table import TABLE_PARAMS, field_of, need, task_of, task_orientation


def _damping(x, n: int) -> Array:
    a = jnp.asarray(x, dtype=float)
    if a.ndim == 0:
        return a * jnp.eye(n)
    return jnp.diag(a) if a.ndim == 1 else a


class TransposeJacobian(AbstractController):
    """Transpose-Jacobian control ``tau = N - grad_q U(x(q)) - C_d qdot + sum tau_g``.

    **Fields:**

    - ``robot``: the controller's model (for N(q), the kinematics and the storage function).
    - ``potential``: U(x) in task coordinates (:class:`QuadraticPotential`,
      :class:`LogCoshPotential`, or any :class:`AbstractPotential`).
    - ``Cd``: damping (scalar, diagonal or SPD matrix), N m s/rad.
    - ``task``: the task map x(q) (default :class:`PlanarPosition`).
    - ``gyroscopic``: gyroscopic terms added to the torque (default none).
    - ``gravity_compensation``: include N(q) (default True).
    """

    robot: AbstractRobot
    potential: AbstractPotential
    Cd: Float[Array, "n n"]
    task: AbstractTaskMap
    gyroscopic: tuple[AbstractGyroscopicTerm, ...]
    gravity_compensation: bool = eqx.field(static=True)
    measurement: ClassVar = StateMeasurement
    law: ClassVar[str] = "transpose-Jacobian control (001 eq 3.1)"
    report: ClassVar[str | None] = "path"
    # a table declares the task, the potential, the path and the orientation target
    # (armctl.control._task_table), not the objects they make
    table_params: ClassVar[Mapping[str, Param]] = TABLE_PARAMS
    built_fields: ClassVar[tuple[str, ...]] = (
        "potential",
        "Cd",
        "task",
        "gyroscopic",
        "gravity_compensation",
    )

    @classmethod
    def from_table(cls, robot, table):
        """The law a ``transpose_jacobian`` table declares (001 (3.1), (3.13), (4.5), (4.16)):
        the potential on the target, the gyroscopic force along the field, the pose terms."""
        c = table
        orient = task_orientation(c)
        task = task_of(c)
        dim = task.dim
        target = np.asarray(c["target"], dtype=float)
        if target.shape != (dim,):
            raise InputError(f"'target' must have {dim} entries for task '{c['task']}'")
        Kp = as_gain_matrix(c["Kp"])
        pot: AbstractPotential
        if c["potential"] == "logcosh":
            need(c, "lambda", why="potential 'logcosh'")
            if Kp.ndim == 2 and not np.allclose(Kp, np.diag(np.diag(Kp))):
                raise InputError("potential 'logcosh' takes a diagonal Kp (a list)")
            pot = LogCoshPotential(target, np.diag(Kp), c["lambda"])
        else:
            pot = QuadraticPotential(target, Kp)
        gyro: tuple = ()
        if c["field"] != "none" and c["gyro_gain"] != 0.0:
            field = field_of(robot, c, task, dim)
            # a pose task shares no coordinates with the 3-D field: the term has its own map
            gyro = (
                TaskGyroscopic(robot, field, c["gyro_gain"], task=Position3D() if orient else None),
            )
        elif c["field"] == "none" and c["gyro_gain"] != 0.0:
            raise InputError("'gyro_gain' needs a 'field' (line, circle or ellipse)")
        if orient:
            pot = PosePotential(pot, **orient)
            task = Pose3D()
            if c.get("orientation_gyro_gain", 0.0) != 0.0:
                omega = {
                    k: v
                    for k, v in orient.items()
                    if k in ("target_rotation", "target_axis", "axis")
                }
                gyro = (*gyro, OrientationGyroscopic(robot, c["orientation_gyro_gain"], **omega))
        return cls(
            robot,
            pot,
            as_gain_matrix(c["Cd"]),
            task=task,
            gyroscopic=gyro,
            gravity_compensation=c["gravity_compensation"],
        )

    def __init__(
        self,
        robot: AbstractRobot,
        potential: AbstractPotential,
        Cd,
        task: AbstractTaskMap | None = None,
        gyroscopic=(),
        gravity_compensation: bool = True,
    ):
        self.robot = robot
        self.potential = potential
        self.Cd = _damping(Cd, robot.n)
        self.task = PlanarPosition() if task is None else task
        if isinstance(gyroscopic, AbstractGyroscopicTerm):
            gyroscopic = (gyroscopic,)
        self.gyroscopic = tuple(gyroscopic)
        self.gravity_compensation = gravity_compensation

    def __check_init__(self):
        check_spd("Cd", self.law, self.Cd)

    def task_potential(self, q: Float[Array, " n"]) -> Float[Array, ""]:
        """U(x(q)), J."""
        return self.potential(self.task(self.robot, q))

    def potential_torque(self, q: Float[Array, " n"]) -> Float[Array, " n"]:
        """The restoring torque ``-grad_q U(x(q))`` (= J^T K_p (xbar - x) for (3.2))."""
        return -jax.grad(self.task_potential)(jnp.asarray(q, dtype=float))

    def _gyroscopic_torques(self, t, q, qd, x, J) -> list[Float[Array, " n"]]:
        xdot = J @ qd
        out = []
        for term in self.gyroscopic:
            if isinstance(term, TaskGyroscopic) and term.task is None:
                out.append(term.torque_from_task(x, xdot, J))
            else:
                out.append(term.torque(t, q, qd))
        return out

    def __call__(self, t, measurement, reference, state):
        q, qd = measurement.q, measurement.qd
        # one forward-mode pass gives x and J; -grad_q U = -J^T dU/dx (chain rule)
        x, J = self.task.value_and_jacobian(self.robot, q)
        u = -J.T @ self.potential.gradient(x) - self.Cd @ qd
        if self.gravity_compensation:
            u = u + gravity_torque(self.robot, q)
        for tau in self._gyroscopic_torques(t, q, qd, x, J):
            u = u + tau
        return u, state

    def lyapunov(self, q, p, reference, state):
        """Total artificial energy ``1/2 p^T M^-1 p + U(x(q))`` (001 (3.3), (3.9))."""
        M = self.robot.mass_matrix(q)
        return 0.5 * p @ jnp.linalg.solve(M, p) + self.task_potential(q)

    def energy_terms(self, t, q, qd, reference, state) -> dict[str, tuple[str, Array]]:
        """The torque's terms with their roles in the storage balance
        (:func:`armctl.sim.energy_record`): ``gravity`` N(q) (compensation), ``potential``
        -grad_q U (conservative: V counts U), ``damping`` -C_d qdot and each gyroscopic
        term ``gyroscopic_i``; they sum to the law's torque."""
        x, J = self.task.value_and_jacobian(self.robot, q)
        out = {
            "potential": ("conservative", -J.T @ self.potential.gradient(x)),
            "damping": ("damping", -self.Cd @ qd),
        }
        if self.gravity_compensation:
            out["gravity"] = ("compensation", gravity_torque(self.robot, q))
        for i, tau in enumerate(self._gyroscopic_torques(t, q, qd, x, J)):
            out[f"gyroscopic_{i}"] = ("gyroscopic", tau)
        return out

    @property
    def work_terms(self):
        """``(t, q, qd, ref, x_c) -> [tau_g, ...]``, or None without gyroscopic terms."""
        return self._work_terms if self.gyroscopic else None

    def _work_terms(self, t, q, qd, reference, state) -> list[Float[Array, " n"]]:
        x, J = self.task.value_and_jacobian(self.robot, q)
        return self._gyroscopic_torques(t, q, qd, x, J)
