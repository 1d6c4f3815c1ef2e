"""Linearisation of a closed loop by autodiff: Lyapunov's first (indirect) method.

Thesis 000 section 2.1.3: an equilibrium of ``y' = f(y)`` is locally asymptotically
stable if every eigenvalue of the Jacobian ``A = df/dy`` has a negative real part,
unstable if one has a positive real part; with eigenvalues on the imaginary axis
(and none to the right) the linearisation decides nothing.

The closed loop is the one :func:`armctl.sim.simulate` integrates in continuous
mode, with state ``y = (q, p, x_c)`` (canonical momentum ``p = M(q) qd``, controller
state ``x_c``).  The point is the reference at time ``t``: ``q = q_d(t)``,
``p = M(q_d) qd_d(t)``, ``x_c = 0``.  For a constant reference whose point the
closed loop holds (``residual`` zero) it is an equilibrium and the verdict is
Lyapunov's.  For a moving reference the Jacobian is the frozen-time linearisation of
a time-varying system: its eigenvalues are indicative (local time scales and damping)
but are not a stability proof, and the verdict says so.

Eigenvalues at an equilibrium do not depend on the coordinates: at ``p = 0`` the
change to the PLvCC momentum ``P = Psi^T(q) p`` (000 eq 2.22) has the block-diagonal
Jacobian ``diag(I, Psi^T, I)``, a similarity transform of ``A``.  So these eigenvalues
are those of the thesis's Appendix D linearisation in ``(q~, P~, x_c)``.
"""

import math
from dataclasses import dataclass

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..errors import InputError
from ..references import AbstractJointReference

#: Real parts within ``VERDICT_RTOL * max(1, max |lambda|)`` of zero count as on the
#: imaginary axis (round-off of the eigen-solver, not a decision).
VERDICT_RTOL = 1e-9

STABLE = "locally asymptotically stable"
UNSTABLE = "unstable"
INCONCLUSIVE = "inconclusive (eigenvalues on the imaginary axis)"


@dataclass(frozen=True)
class Linearization:
    """The Jacobian of the closed loop at one point and what its eigenvalues say.

    - ``A``: ``df/dy`` at ``state`` (``(2n + m, 2n + m)``, y = (q, p, x_c)).
    - ``eigenvalues`` sorted by real part, largest first; ``damping`` the damping ratio
      ``zeta = -Re(lambda)/|lambda|`` (1 for a real negative pole, 0 on the imaginary
      axis, negative if unstable; NaN for lambda = 0); ``frequency`` ``|lambda|`` (rad/s).
    - ``residual``: ``f(t, y*) - dy*/dt``, zero where the point is a solution of the loop.
    - ``equilibrium``: the reference is at rest at ``t`` and the residual vanishes.
    - ``verdict``: :data:`STABLE`, :data:`UNSTABLE` or :data:`INCONCLUSIVE`.
    """

    t: float
    state: np.ndarray
    A: np.ndarray
    eigenvalues: np.ndarray
    damping: np.ndarray
    frequency: np.ndarray
    residual: np.ndarray
    equilibrium: bool
    verdict: str
    n: int

    @property
    def max_real(self) -> float:
        return float(np.max(self.eigenvalues.real))

    def as_dict(self) -> dict:
        return {
            "t": self.t,
            "equilibrium": self.equilibrium,
            "verdict": self.verdict,
            "max_real_part": self.max_real,
            "eigenvalues_real": self.eigenvalues.real.tolist(),
            "eigenvalues_imag": self.eigenvalues.imag.tolist(),
            "damping_ratio": self.damping.tolist(),
            "natural_frequency": self.frequency.tolist(),
            "residual_norm": float(np.linalg.norm(self.residual)),
            "state": self.state.tolist(),
            "A": self.A.tolist(),
        }


def damping_ratios(eigenvalues) -> tuple[np.ndarray, np.ndarray]:
    """``(zeta, |lambda|)`` per eigenvalue: ``zeta = -Re(lambda)/|lambda|`` (NaN at 0)."""
    lam = np.asarray(eigenvalues, dtype=complex)
    w = np.abs(lam)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(w > 0, -lam.real / np.where(w > 0, w, 1.0), np.nan)
    return zeta, w


def stability_verdict(eigenvalues, rtol: float = VERDICT_RTOL) -> str:
    """Lyapunov's first method on the eigenvalues of a Jacobian (000 section 2.1.3)."""
    lam = np.asarray(eigenvalues, dtype=complex)
    if lam.size == 0 or not np.all(np.isfinite(lam)):
        raise InputError("stability verdict: the Jacobian has no finite eigenvalues")
    tol = rtol * max(1.0, float(np.max(np.abs(lam))))
    if np.all(lam.real < -tol):
        return STABLE
    if np.any(lam.real > tol):
        return UNSTABLE
    return INCONCLUSIVE


def closed_loop_rhs(plant, controller, reference):
    """``f(t, y)`` of the continuous closed loop, ``y = (q, p, x_c)`` flattened."""
    from ..sim import closed_loop_control

    n = plant.n

    def f(t, y):
        q, p, x_c = y[:n], y[n : 2 * n], y[2 * n :]
        u, x_c_dot = closed_loop_control(plant, controller, reference, t, q, p, x_c)
        qd, pdot = plant.dynamics(q, p, u)
        return jnp.concatenate([qd, pdot, jnp.atleast_1d(x_c_dot)])

    return f


@eqx.filter_jit
def _value_and_jacobian(plant, controller, reference, t, y):
    """f(t, y) and df/dy in one compiled call (cached per model structure)."""
    f = closed_loop_rhs(plant, controller, reference)
    return f(t, y), jax.jacfwd(f, argnums=1)(t, y)


@eqx.filter_jit
def _reference_point(plant, reference, t, m: int):
    ref = reference.sample(t)
    M = plant.robot.mass_matrix

    def p_of(s):
        r = reference.sample(s)
        return M(r.q) @ r.qd

    p, pdot = jax.jvp(p_of, (t,), (jnp.ones_like(t),))
    y = jnp.concatenate([ref.q, p, jnp.zeros(m)])
    ydot = jnp.concatenate([ref.qd, pdot, jnp.zeros(m)])
    return y, ydot, ref


def reference_state(plant, controller, reference, t: float):
    """``(y*, dy*/dt)``: the closed-loop state that tracks the reference exactly at t."""
    if not isinstance(reference, AbstractJointReference):
        raise InputError(
            "linearize: the controller has no joint reference (a task-space law); "
            "give the point q explicitly (armctl linearize --q)"
        )
    m = controller.state_size
    y, ydot, ref = _reference_point(plant, reference, jnp.asarray(t, dtype=float), m)
    return y, ydot, ref


def linearize(
    plant,
    controller,
    reference,
    t: float = 0.0,
    q=None,
    qd=None,
    x_c=None,
    rtol: float = VERDICT_RTOL,
) -> Linearization:
    """Linearise the closed loop at time ``t`` about the reference (or a given point).

    ``q``, ``qd``, ``x_c`` override the point (``qd`` defaults to zero, ``x_c`` to zero
    when ``q`` is given).  The Jacobian is exact (``jax.jacfwd``), in float64.
    """
    if not math.isfinite(float(t)):
        raise InputError(f"linearize: time must be finite, got {t}")
    n, m = plant.n, controller.state_size
    if q is None:
        y, ydot, ref = reference_state(plant, controller, reference, t)
        at_rest = bool(np.all(np.asarray(ref.qd) == 0) and np.all(np.asarray(ref.qdd) == 0))
    else:
        q_ = jnp.asarray(q, dtype=float)
        if q_.shape != (n,):
            raise InputError(f"linearize: q must have {n} entries, got shape {q_.shape}")
        qd_ = jnp.zeros(n) if qd is None else jnp.asarray(qd, dtype=float)
        xc_ = jnp.zeros(m) if x_c is None else jnp.asarray(x_c, dtype=float)
        if qd_.shape != (n,) or xc_.shape != (m,):
            raise InputError(f"linearize: qd must have {n} entries and x_c {m}")
        p_ = plant.robot.mass_matrix(q_) @ qd_
        y = jnp.concatenate([q_, p_, xc_])
        ydot = jnp.zeros_like(y)
        at_rest = bool(np.all(np.asarray(qd_) == 0))
    t_ = jnp.asarray(t, dtype=float)

    fy, A = _value_and_jacobian(plant, controller, reference, t_, y)
    A = np.asarray(A, dtype=float)
    fy = np.asarray(fy, dtype=float)
    residual = fy - np.asarray(ydot, dtype=float)
    if not np.all(np.isfinite(A)):
        raise InputError("linearize: the Jacobian is not finite at this point")
    lam = np.linalg.eigvals(A)
    lam = lam[np.lexsort((-lam.imag, -lam.real))]
    zeta, w = damping_ratios(lam)
    scale = max(1.0, float(np.max(np.abs(fy))))
    equilibrium = at_rest and float(np.max(np.abs(residual))) <= 1e-9 * scale
    return Linearization(
        t=float(t),
        state=np.asarray(y, dtype=float),
        A=A,
        eigenvalues=lam,
        damping=zeta,
        frequency=w,
        residual=residual,
        equilibrium=equilibrium,
        verdict=stability_verdict(lam, rtol),
        n=n,
    )
