"""Variable gains for the saturated PBC: the future work of thesis 000 section 6.2 (L1938).

The law is Theorem 4.3's (000 eq 4.32, 4.33, 4.42) with the two gains made variable::

    u      = dV/dq(q) + gamma(q_d, qd_d, qdd_d) - s(t, z),     z = q - q_d + x_c
    x_c'   = -R_c (s(t, z) + K_c x_c)
    s_i    = alpha_i(t) tanh(g_i(z_i)),    g_i(z_i) = beta_i(z_i) z_i

* **beta as a function of the error** (``beta_shape``).  The schedule acts on the
  law's own error z_i (what the law measures: q~ + x_c), per joint, from
  ``beta`` (the slope at z = 0, stiff for small errors) down to ``beta_min``
  (large errors, smooth), over the error scale ``error_scale`` = e_0:

  - ``"tanh"``:     g(z) = beta_min z + (beta - beta_min) e_0 tanh(z / e_0), so
    beta_eff(z) = g(z)/z falls from beta to beta_min; g' > 0 for every ratio.
  - ``"gaussian"``: beta_eff(z) = beta_min + (beta - beta_min) exp(-z^2 / e_0^2);
    g is strictly increasing only while beta / beta_min <= 1 + e^{3/2}/2 (about 3.24).

* **alpha from the actuators' authority** (``alpha_schedule = "authority"``).
  The bound (5.7) takes the worst gravity over the whole joint box.  Along the
  reference the torque the feed-forward needs is known at each instant:
  ``a_i(t) = tau_max,i - |dV/dq_i(q_d(t)) + gamma_i(t)| - margin_i`` and, since
  |tanh| <= 1, ``alpha_i(t) = smoothmin(alpha_i, a_i(t))`` keeps |u_i| <= tau_max,i
  on the reference, and wherever |dV/dq_i(q) - dV/dq_i(q_d)| <= margin_i off it.
  alpha(t) is a function of the reference sample only: a known function of time,
  not of the state.  ``alpha`` is the cap; ``"fixed"`` uses it as a constant.

The storage function is (4.35) with the log-cosh replaced by the integral of the
saturation (the same construction, which (4.35) is the closed form of for constant
beta)::

    H~ = sum_i alpha_i(t) F_i(z_i) + 1/2 P~^T P~ + 1/2 x_c^T K_c x_c,
    F_i(z) = int_0^z tanh(g_i(zeta)) dzeta

and along the closed loop (derivation in ``docs/variable_gains.md``)::

    dH~/dt = sum_i (alpha_i'/alpha_i) alpha_i F_i(z_i) - (dH~/dx_c)^T R_c (dH~/dx_c).

With constant schedules the law is :class:`~armctl.control.SaturatedPBC` exactly
(``tests/control/test_variable_gains.py``).
"""

from collections.abc import Mapping
from typing import ClassVar

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .._params import Param, param
from .._types import as_float
from ..errors import GainError
from ..references import JointSample
from ..robots import AbstractRobot, gravity_torque
from ._base import AbstractController
from ._feedforward import gamma_inverse_dynamics
from ._gains import _concrete, check_positive, check_size, check_spd
from ._measurement import PositionMeasurement
from ._pbc import SaturatedPBC, _kc, _kinetic_error, _model_terms, _rc

BETA_SHAPES = ("tanh", "gaussian")
ALPHA_SCHEDULES = ("fixed", "authority")

#: Largest beta / beta_min for which the gaussian schedule keeps g(z) = beta(z) z
#: strictly increasing: min over x of e^{-x}(1 - 2x) is -2 e^{-3/2} (x = 3/2).
GAUSSIAN_MONOTONE_RATIO = 1.0 + float(np.exp(1.5)) / 2.0

#: F(z) = ln cosh(beta_min z)/beta_min + int_0^b (tanh g - tanh(beta_min zeta)), the
#: correction's integrand decays like exp(-2 beta_min zeta): b = min(|z|, CUT / beta_min).
CUT = 20.0
#: Composite Gauss-Legendre panels on [0, b], graded towards 0 where g is stiffest.
_EDGES = np.array([0.0, 1 / 1024, 1 / 256, 1 / 64, 1 / 16, 1 / 4, 1.0])
_X, _W = np.polynomial.legendre.leggauss(24)


def _panel_nodes() -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the composite rule on [0, 1]."""
    xs, ws = [], []
    for a, b in zip(_EDGES[:-1], _EDGES[1:]):
        xs.append(a + (b - a) * (_X + 1) / 2)
        ws.append((b - a) / 2 * _W)
    return np.concatenate(xs), np.concatenate(ws)


_NODES, _WEIGHTS = _panel_nodes()


def _lncosh(x):
    """ln cosh(x), stable for large |x|."""
    ax = jnp.abs(x)
    return ax + jnp.log1p(jnp.exp(-2 * ax)) - jnp.log(2.0)


def smooth_min(a, b, eps):
    """A smooth minimum, never above min(a, b): min(a, b) - eps ln(1 + exp(-|a - b|/eps))."""
    return jnp.minimum(a, b) - eps * jnp.log1p(jnp.exp(-jnp.abs(a - b) / eps))


def available_authority(
    robot: AbstractRobot, ref: JointSample, torque_limits, margin
) -> Float[Array, " n"]:
    """a(t) = tau_max - |dV/dq(q_d) + gamma| - margin, N m: what is left for alpha tanh."""
    ff = gravity_torque(robot, ref.q) + gamma_inverse_dynamics(robot, ref)
    return jnp.asarray(torque_limits) - jnp.abs(ff) - margin


@eqx.filter_jit
def authority_along(robot: AbstractRobot, reference, t, torque_limits, margin):
    """a(t_k) of :func:`available_authority` at the times t, shape (k, n)."""
    return jax.vmap(
        lambda s: available_authority(robot, reference.sample(s), torque_limits, margin)
    )(jnp.asarray(t))


class VariableGainPBC(AbstractController):
    """Saturated PBC (000 Theorem 4.3) with beta(z) and alpha(t) (000 section 6.2)."""

    robot: AbstractRobot
    alpha: Float[Array, " n"] = param(
        unit="N m",
        positive=True,
        doc="cap on alpha_i(t) (the constant alpha with alpha_schedule 'fixed')",
        converter=as_float,
    )
    beta: Float[Array, " n"] = param(
        unit="1/rad",
        positive=True,
        search=(1.0, 300.0),
        doc="slope beta_i(0) of the saturation for small errors",
        converter=as_float,
    )
    Kc: Float[Array, "n n"] = _kc()
    Rc: Float[Array, "n n"] = _rc()
    beta_min: Float[Array, " n"] = param(
        unit="1/rad", positive=True, doc="slope for large errors, <= beta", converter=as_float
    )
    error_scale: Float[Array, " n"] = param(
        unit="rad", positive=True, doc="error scale e_0 of beta(z)", converter=as_float
    )
    torque_margin: Float[Array, " n"] = param(
        unit="N m", doc="torque kept for gravity off the reference", converter=as_float
    )
    alpha_min: Float[Array, " n"] = param(
        unit="N m", positive=True, doc="floor of alpha(t)", converter=as_float
    )
    smoothing: Float[Array, ""] = param(
        unit="N m", positive=True, doc="width of the smooth minimum", converter=as_float
    )
    beta_shape: str = param(
        static=True, default="tanh", choices=BETA_SHAPES, doc="shape of beta(z)"
    )
    alpha_schedule: str = param(
        static=True,
        default="fixed",
        choices=ALPHA_SCHEDULES,
        doc="alpha(t) = smoothmin(alpha, tau_max - |dV/dq(q_d) + gamma| - torque_margin)",
    )
    measurement: ClassVar = PositionMeasurement
    law: ClassVar[str] = "variable-gain saturated PBC (000 Theorem 4.3, section 6.2)"
    #: keys whose defaults come from other keys, and that take one number for every joint
    table_params: ClassVar[Mapping[str, Param]] = {
        "beta_min": Param(
            "vector",
            dims="n",
            unit="1/rad",
            positive=True,
            doc="slope for large errors, <= beta (default: beta, a constant beta)",
        ),
        "error_scale": Param(
            "number_or_vector",
            dims="n",
            unit="rad",
            positive=True,
            default=0.1,
            doc="error scale e_0 of beta(z)",
        ),
        "torque_margin": Param(
            "number_or_vector",
            dims="n",
            unit="N m",
            default=0.0,
            doc="torque kept for gravity off the reference",
        ),
        "alpha_min": Param(
            "number_or_vector",
            dims="n",
            unit="N m",
            positive=True,
            doc="floor of alpha(t) (default: alpha / 10)",
        ),
        "smoothing": Param(
            "number",
            dims="",
            unit="N m",
            positive=True,
            default=0.05,
            doc="width of the smooth minimum",
        ),
    }

    @classmethod
    def from_table(cls, robot, table):
        """The law, ``beta_min`` defaulting to ``beta`` and ``alpha_min`` to ``alpha / 10``."""
        n = robot.n

        def per_joint(v):
            return jnp.broadcast_to(as_float(v), (n,))

        t = dict(table)
        alpha = as_float(t["alpha"])
        t["beta_min"] = as_float(t["beta"] if t.get("beta_min") is None else t["beta_min"])
        t["alpha_min"] = alpha / 10 if t.get("alpha_min") is None else per_joint(t["alpha_min"])
        for k in ("error_scale", "torque_margin"):
            t[k] = per_joint(t[k])
        return cls(robot=robot, **t)

    def __check_init__(self):
        n = self.robot.n
        for name in ("alpha", "beta", "Kc", "Rc", "beta_min", "error_scale"):
            check_size(name, self.law, getattr(self, name), n)
        for name in ("torque_margin", "alpha_min"):
            check_size(name, self.law, getattr(self, name), n)
        for name in ("alpha", "beta", "beta_min", "error_scale", "alpha_min", "smoothing"):
            check_positive(name, self.law, jnp.atleast_1d(getattr(self, name)))
        check_spd("Kc", self.law, self.Kc)
        check_spd("Rc", self.law, self.Rc)
        if self.beta_shape not in BETA_SHAPES:
            raise GainError(f"{self.law}: beta_shape must be one of {BETA_SHAPES}")
        if self.alpha_schedule not in ALPHA_SCHEDULES:
            raise GainError(f"{self.law}: alpha_schedule must be one of {ALPHA_SCHEDULES}")
        b, bmin = _concrete(self.beta), _concrete(self.beta_min)
        if b is not None and bmin is not None and np.any(bmin > b):
            raise GainError(f"{self.law}: beta_min must be <= beta (beta is the small-error slope)")
        m = _concrete(self.torque_margin)
        if m is not None and np.any(m < 0):
            raise GainError(f"{self.law}: torque_margin must be >= 0")

    @classmethod
    def constant(cls, law: SaturatedPBC) -> "VariableGainPBC":
        """Constant schedules: Theorem 4.3's law with the gains of ``law``, exactly."""
        n = law.robot.n
        return cls(
            robot=law.robot,
            alpha=law.alpha,
            beta=law.beta,
            Kc=law.Kc,
            Rc=law.Rc,
            beta_min=law.beta,
            error_scale=jnp.ones(n),
            torque_margin=jnp.zeros(n),
            alpha_min=law.alpha,
            smoothing=1.0,
        )

    @property
    def state_size(self):
        return self.robot.n

    # --- the schedules -----------------------------------------------------------------
    def argument(self, z):
        """g(z) = beta(z) z, the argument of tanh, per joint."""
        d = self.beta - self.beta_min
        e0 = self.error_scale
        if self.beta_shape == "tanh":
            return self.beta_min * z + d * e0 * jnp.tanh(z / e0)
        return (self.beta_min + d * jnp.exp(-((z / e0) ** 2))) * z

    def effective_beta(self, z):
        """beta(z) = g(z)/z (beta at z = 0)."""
        small = jnp.abs(z) < 1e-12
        zs = jnp.where(small, 1.0, z)
        return jnp.where(small, self.beta, self.argument(zs) / zs)

    def alpha_at(self, ref: JointSample):
        """alpha(t) from the reference sample only (a known function of time)."""
        if self.alpha_schedule == "fixed":
            return self.alpha
        a = available_authority(self.robot, ref, self.robot.torque_limits, self.torque_margin)
        return jnp.maximum(smooth_min(self.alpha, a, self.smoothing), self.alpha_min)

    def saturation(self, z, ref: JointSample):
        """s = alpha(t) tanh(g(z)) = dPhi/dz."""
        return self.alpha_at(ref) * jnp.tanh(self.argument(z))

    # --- the law ---------------------------------------------------------------------
    def __call__(self, t, measurement, reference, x_c):
        z = measurement.q - reference.q + x_c
        s = self.saturation(z, reference)
        u = _model_terms(self.robot, measurement.q, reference) - s
        x_c_dot = -self.Rc @ (s + self.Kc @ x_c)
        return u, x_c_dot

    # --- the storage function -----------------------------------------------------------
    def spring(self, z):
        """F_i(z_i) = int_0^{z_i} tanh(g_i) dzeta, per joint (>= 0, even in z_i)."""
        a = jnp.abs(z)
        bmin = self.beta_min
        b = jnp.minimum(a, CUT / bmin)
        zeta = b[:, None] * jnp.asarray(_NODES)[None, :]
        g = jax.vmap(self.argument, in_axes=1, out_axes=1)(zeta)
        corr = jnp.tanh(g) - jnp.tanh(bmin[:, None] * zeta)
        return _lncosh(bmin * a) / bmin + b * (corr @ jnp.asarray(_WEIGHTS))

    def lyapunov(self, q, p, reference, x_c):
        """H~ = sum alpha_i(t) F_i(z_i) + 1/2 P~^T P~ + 1/2 x_c^T K_c x_c ((4.35) generalised)."""
        z = q - reference.q + x_c
        return (
            jnp.sum(self.alpha_at(reference) * self.spring(z))
            + _kinetic_error(self.robot, q, p, reference)
            + 0.5 * x_c @ self.Kc @ x_c
        )


def check_authority(law: VariableGainPBC, reference, t) -> np.ndarray:
    """min over t of the authority a(t) per joint; GainError where it is below alpha_min.

    Below alpha_min the floor keeps alpha(t) > 0 (Theorem 4.3 needs alpha > 0) but the
    torque limit can no longer be met on the reference.
    """
    a = np.asarray(
        authority_along(law.robot, reference, t, law.robot.torque_limits, law.torque_margin)
    )
    low = a.min(axis=0)
    bad = np.flatnonzero(low < np.asarray(law.alpha_min))
    if law.alpha_schedule == "authority" and bad.size:
        j = [int(i) + 1 for i in bad]
        raise GainError(
            f"{law.law}: on the reference the torque left for alpha on joints {j} "
            f"falls to {low[bad].round(4).tolist()} N m, below alpha_min "
            f"{np.asarray(law.alpha_min)[bad].round(4).tolist()} (lower torque_margin or alpha_min)"
        )
    return low
