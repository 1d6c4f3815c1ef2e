"""Passivity-based trajectory tracking of thesis 000 chapter 4.

All three laws share ``u = dV/dq(q) + gamma(q_d, qd_d, qdd_d) + u_hat``
(4.9), (4.11), (4.42), where the model ``robot`` is the controller's internal
model (it may differ from the simulated plant):

* :class:`PDPBC`, Theorem 4.1: ``u_hat = -K_p q~ - K_d q~dot`` (needs velocity).
* :class:`PBC`, Theorem 4.2: ``u_hat = -K_I z``, ``z = q~ + x_c``,
  ``x_c_dot = -R_c (K_I z + K_c x_c)`` (positions only).
* :class:`SaturatedPBC`, Theorem 4.3: ``u_hat = -alpha tanh(beta z)``,
  ``x_c_dot = -R_c (alpha tanh(beta z) + K_c x_c)`` (positions only).

``q~ = q - q_d``.  Gains are validated at construction (symmetric positive
definite matrices, positive alpha and beta) with :class:`armctl.errors.GainError`.
"""

from collections.abc import Mapping
from typing import Any, ClassVar

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float

from .._params import Param, param
from .._types import as_float, as_gain_matrix
from ..errors import InputError
from ..references import JointSample
from ..robots import AbstractRobot, gravity_torque
from ._base import AbstractController
from ._feedforward import canonical_momentum_error, gamma_inverse_dynamics
from ._gains import check_positive, check_size, check_spd
from ._measurement import PositionMeasurement, StateMeasurement


def _spd(unit: str, doc: str, search: tuple[float, float] | None = None, **kw) -> Any:
    """The field of a symmetric positive definite gain matrix over the joints (a list: its
    diagonal), as :func:`armctl._params.param` declares it."""
    return param(unit=unit, positive=True, search=search, doc=doc, converter=as_gain_matrix, **kw)


#: K_c and R_c of Theorems 4.2 and 4.3 (the controller state's spring and damper).
def _kc() -> Any:
    return _spd(
        "N m/rad",
        "controller-state stiffness K_c = K_c^T > 0",
        (1e-3, 1e2),
        search_hardware=(1e-3, 1e3),
    )


def _rc() -> Any:
    return _spd(
        "rad/(N m s)",
        "controller-state damping R_c = R_c^T > 0",
        (1e-3, 2.0),
        search_hardware=(1e-5, 2.0),
    )


def _model_terms(robot: AbstractRobot, q, ref: JointSample) -> Array:
    """dV/dq(q) + gamma: gravity compensation at the measured q plus the feed-forward (5.34)."""
    return gravity_torque(robot, q) + gamma_inverse_dynamics(robot, ref)


def _kinetic_error(robot, q, p, ref) -> Array:
    Pt = canonical_momentum_error(robot, q, p, ref)
    return 0.5 * Pt @ Pt


class PDPBC(AbstractController):
    """PD passivity-based control, Theorem 4.1 (000 eq 4.14); needs velocities."""

    robot: AbstractRobot
    Kp: Float[Array, "n n"] = _spd("N m/rad", "position gain K_p = K_p^T > 0", (1.0, 1e3))
    Kd: Float[Array, "n n"] = _spd("N m s/rad", "velocity gain K_d = K_d^T > 0", (0.1, 1e2))
    measurement: ClassVar = StateMeasurement
    law: ClassVar[str] = "PD-PBC (Theorem 4.1)"

    def __check_init__(self):
        for name in ("Kp", "Kd"):
            check_size(name, self.law, getattr(self, name), self.robot.n)
            check_spd(name, self.law, getattr(self, name))

    def __call__(self, t, measurement, reference, state):
        e = measurement.q - reference.q
        ed = measurement.qd - reference.qd
        u = _model_terms(self.robot, measurement.q, reference) - self.Kp @ e - self.Kd @ ed
        return u, state

    def lyapunov(self, q, p, reference, state):
        """H~_d = 1/2 P~^T P~ + 1/2 q~^T K_p q~ (4.17)."""
        e = q - reference.q
        return _kinetic_error(self.robot, q, p, reference) + 0.5 * e @ self.Kp @ e


class PBC(AbstractController):
    """PBC without velocity measurements, Theorem 4.2 (000 eq 4.23, 4.24)."""

    robot: AbstractRobot
    KI: Float[Array, "n n"] = _spd(
        "N m/rad", "proportional gain on z = q~ + x_c, K_I = K_I^T > 0", (1.0, 1e3)
    )
    Kc: Float[Array, "n n"] = _kc()
    Rc: Float[Array, "n n"] = _rc()
    measurement: ClassVar = PositionMeasurement
    law: ClassVar[str] = "PBC without velocity measurements (Theorem 4.2)"

    def __check_init__(self):
        for name in ("KI", "Kc", "Rc"):
            check_size(name, self.law, getattr(self, name), self.robot.n)
            check_spd(name, self.law, getattr(self, name))

    @property
    def state_size(self):
        return self.robot.n

    def __call__(self, t, measurement, reference, x_c):
        z = measurement.q - reference.q + x_c
        u = _model_terms(self.robot, measurement.q, reference) - self.KI @ z
        x_c_dot = -self.Rc @ (self.KI @ z + self.Kc @ x_c)
        return u, x_c_dot

    def lyapunov(self, q, p, reference, x_c):
        """H~_d = 1/2 z^T K_I z + 1/2 P~^T P~ + 1/2 x_c^T K_c x_c (4.26)."""
        z = q - reference.q + x_c
        return (
            0.5 * z @ self.KI @ z
            + _kinetic_error(self.robot, q, p, reference)
            + 0.5 * x_c @ self.Kc @ x_c
        )


class SaturatedPBC(AbstractController):
    """Saturated PBC without velocity measurements, Theorem 4.3 (000 eq 4.32, 4.33, 4.42)."""

    robot: AbstractRobot
    alpha: Float[Array, " n"] = param(
        unit="N m",
        positive=True,
        search=(0.05, 1.0),  # a fraction of the saturation bound (5.7)
        doc="saturation levels alpha_i > 0 (000 eq 4.42)",
        converter=as_float,
    )
    beta: Float[Array, " n"] = param(
        unit="1/rad",
        positive=True,
        search=(1.0, 300.0),
        search_hardware=(1.0, 1e3),
        doc="saturation slopes beta_i > 0",
        converter=as_float,
    )
    Kc: Float[Array, "n n"] = _kc()
    Rc: Float[Array, "n n"] = _rc()
    measurement: ClassVar = PositionMeasurement
    law: ClassVar[str] = "saturated PBC without velocity measurements (Theorem 4.3)"
    saturated_gain: ClassVar[str | None] = "alpha"
    table_params: ClassVar[Mapping[str, Param]] = {
        "elbow_yaw_compensation": Param(
            "bool",
            default=False,
            doc="rotate the wrist terms by the elbow-yaw angle Y_E (000 eq 5.47, 5 DoF)",
        ),
    }

    @classmethod
    def from_table(cls, robot, table):
        """The law; with ``elbow_yaw_compensation`` wrapped in the correction (5.47), whose
        Y_E the loop reads from the arm at start-up."""
        gains = {k: v for k, v in table.items() if k != "elbow_yaw_compensation"}
        law = cls(robot=robot, **gains)
        if table.get("elbow_yaw_compensation"):
            return ElbowYawCompensation(inner=law, elbow_yaw=0.0)
        return law

    def __check_init__(self):
        for name in ("alpha", "beta", "Kc", "Rc"):
            check_size(name, self.law, getattr(self, name), self.robot.n)
        check_positive("alpha", self.law, self.alpha)
        check_positive("beta", self.law, self.beta)
        check_spd("Kc", self.law, self.Kc)
        check_spd("Rc", self.law, self.Rc)

    @property
    def state_size(self):
        return self.robot.n

    def saturation(self, z):
        """sum_i e_i alpha_i tanh(beta_i z_i) = dPhi/dz."""
        return self.alpha * jnp.tanh(self.beta * z)

    def __call__(self, t, measurement, reference, x_c):
        z = measurement.q - reference.q + x_c
        s = self.saturation(z)
        u = _model_terms(self.robot, measurement.q, reference) - s
        x_c_dot = -self.Rc @ (s + self.Kc @ x_c)
        return u, x_c_dot

    def lyapunov(self, q, p, reference, x_c):
        """H~_d = sum alpha_i/beta_i ln cosh(beta_i z_i) + 1/2 P~^T P~ + 1/2 x_c^T K_c x_c (4.35)."""
        z = q - reference.q + x_c
        bz = self.beta * z
        # ln cosh(x) = |x| + log1p(exp(-2|x|)) - ln 2, stable for large |x|
        lncosh = jnp.abs(bz) + jnp.log1p(jnp.exp(-2 * jnp.abs(bz))) - jnp.log(2.0)
        return (
            jnp.sum(self.alpha / self.beta * lncosh)
            + _kinetic_error(self.robot, q, p, reference)
            + 0.5 * x_c @ self.Kc @ x_c
        )


def _rotate_pair(v: Float[Array, " n"], i: int, j: int, angle) -> Float[Array, " n"]:
    """(5.47): ``(v_i, v_j) <- (v_i cos Y + v_j sin Y, -v_i sin Y + v_j cos Y)``."""
    c, s = jnp.cos(angle), jnp.sin(angle)
    vi, vj = v[i], v[j]
    return v.at[i].set(vi * c + vj * s).at[j].set(-vi * s + vj * c)


class ElbowYawCompensation(AbstractController):
    """The saturated law with the elbow-yaw correction (5.47) of the 5-DoF experiment.

    With ``Y`` the elbow-yaw angle (``elbow_yaw``, rad, not a joint of the model), the
    wrist's desired positions q_d4, q_d5, its gravity terms dV/dq4, dV/dq5 and its
    feed-forward gamma_4, gamma_5 are rotated by ``Y`` (``wrist`` = their indices);
    the feedback ``-alpha tanh(beta z)`` uses the rotated q_d.  ``elbow_yaw = 0`` is
    :class:`SaturatedPBC` exactly.  The thesis measured Y on the arm at every period; a
    backend whose Y_E does not move (the simulated PERA holds it rigid) may pass it once
    at start-up (:meth:`with_arm_reading`).
    """

    inner: SaturatedPBC
    elbow_yaw: Float[Array, ""] = eqx.field(converter=as_float)
    wrist: tuple[int, int] = eqx.field(static=True, default=(3, 4))

    measurement: ClassVar = PositionMeasurement
    law: ClassVar[str] = "saturated PBC (Theorem 4.3) with the elbow-yaw correction (5.47)"

    def __check_init__(self):
        if max(self.wrist) >= self.inner.robot.n:
            raise InputError(
                f"elbow-yaw correction (5.47): the model has {self.inner.robot.n} joints, "
                f"no wrist joints {self.wrist[0] + 1} and {self.wrist[1] + 1}"
            )

    @property
    def robot(self):
        return self.inner.robot

    @property
    def internal_model(self):
        return self.inner.robot

    @property
    def alpha(self):
        return self.inner.alpha

    @property
    def state_size(self) -> int:
        return self.inner.state_size

    def with_arm_reading(self, chain, q_arm) -> "ElbowYawCompensation":
        """This law with ``elbow_yaw`` = the arm's measured Y_E (chain order ``q_arm``)."""
        y = jnp.asarray(q_arm, dtype=float)[chain.joint_index("Y_E")]
        return eqx.tree_at(lambda c: c.elbow_yaw, self, y)

    def __call__(self, t, measurement, reference: JointSample, x_c):
        i, j = self.wrist
        y = self.elbow_yaw
        q_d = _rotate_pair(reference.q, i, j, y)
        model = gravity_torque(self.robot, measurement.q) + gamma_inverse_dynamics(
            self.robot, reference
        )
        z = measurement.q - q_d + x_c
        s = self.inner.saturation(z)
        u = _rotate_pair(model, i, j, y) - s
        return u, -self.inner.Rc @ (s + self.inner.Kc @ x_c)
