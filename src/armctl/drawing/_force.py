"""Force control along the canvas normal: what the thesis recommends and did not build.

The PBC loops of the PERA are stiff position loops (alpha beta = 4400 N m/rad on q1 with
(5.14)); a force term added to their torque would mostly fight them.  So the force mode is
an *admittance* (outer-loop, "position-based") force regulator: it moves the Cartesian
reference along the canvas normal n by an offset s, and the joint reference follows,

    q_d,new = q_d + J^+(q_d) n s,    qd_d,new = qd_d + J^+(q_d) n s_dot,

with the offset integrating the error of the marker's axial force F (a load cell in the
holder, sampled with the controller, low-pass filtered with time constant ``filter_tau``):

    s_dot = clip(gain (F_target - F_f), -max_rate, max_rate),   |s| <= max_offset.

J is the position Jacobian; for an arm with more than three joints the marker-axis rows
are added with a zero target, so the offset moves the marker along the normal without
tilting it.  Away from the canvas F = 0 and the reference advances at
``gain * F_target`` (capped at ``max_rate``) until the marker touches; pressed too hard it
backs off; so the canvas may be misplaced either way.  With the holder spring k_s the loop
is first order with time constant ``1 / (gain k_s)`` (0.17 s with the defaults).
"""

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from .. import _linalg
from .._types import as_float
from ..errors import InputError


class ForceControlParams(eqx.Module):
    """Settings of the normal-force regulator.

    - ``target``: the desired axial marker force, N;
    - ``gain``: offset rate per newton of force error, m/(N s);
    - ``max_rate``: the largest |s_dot|, m/s; ``max_offset``: the largest |s|, m;
    - ``filter_tau``: time constant of the force filter, s (0: none);
    - ``start``: time from which the offset moves, s (before: s = 0).
    """

    target: Float[Array, ""] = eqx.field(default=1.0, converter=as_float)
    gain: Float[Array, ""] = eqx.field(default=0.02, converter=as_float)
    max_rate: Float[Array, ""] = eqx.field(default=0.02, converter=as_float)
    max_offset: Float[Array, ""] = eqx.field(default=0.02, converter=as_float)
    filter_tau: Float[Array, ""] = eqx.field(default=0.02, converter=as_float)
    start: Float[Array, ""] = eqx.field(default=15.0, converter=as_float)

    def __check_init__(self):
        for name in ("target", "gain", "max_rate", "max_offset"):
            v = getattr(self, name)
            if not isinstance(v, jax.core.Tracer) and not float(v) > 0:
                raise InputError(f"force control: '{name}' must be positive, got {float(v)!r}")
        if not isinstance(self.filter_tau, jax.core.Tracer) and float(self.filter_tau) < 0:
            raise InputError("force control: 'filter_tau' must be non-negative")


class ForceState(eqx.Module):
    """The regulator's memory: offset ``s`` (m), its rate (m/s) and the filtered force (N)."""

    s: Float[Array, ""]
    rate: Float[Array, ""]
    force: Float[Array, ""]

    @staticmethod
    def zeros() -> "ForceState":
        return ForceState(s=jnp.zeros(()), rate=jnp.zeros(()), force=jnp.zeros(()))


def force_step(params: ForceControlParams, state: ForceState, t, measured, Ts: float) -> ForceState:
    """One sample of the regulator: filter the measured force, integrate the offset."""
    tau = params.filter_tau
    a = jnp.where(tau > 0, Ts / (tau + Ts), 1.0)
    F = state.force + a * (measured - state.force)
    active = jnp.asarray(t, dtype=float) >= params.start
    rate = jnp.clip(params.gain * (params.target - F), -params.max_rate, params.max_rate)
    s_new = jnp.clip(state.s + Ts * rate, -params.max_offset, params.max_offset)
    rate = (s_new - state.s) / Ts
    return ForceState(
        s=jnp.where(active, s_new, state.s),
        rate=jnp.where(active, rate, 0.0),
        force=F,
    )


def normal_displacement(robot, q, normal, marker_axis, damping: float = 1e-4):
    """dq for a unit move of the tool point along ``normal`` (world), keeping the marker axis.

    ``J^T (J J^T + lambda^2 I)^-1 [n; 0]`` with J the position Jacobian, and for more than
    three joints also the rows of the marker's world axis (3 more, rank 2): a damped
    least-squares solve, exact for the 3-joint arm away from singularities.
    """

    def task(q):
        T = robot.tool_frame(q)
        if robot.n <= 3:
            return T[:3, 3]
        return jnp.concatenate([T[:3, 3], T[:3, :3] @ marker_axis])

    J = jax.jacfwd(task)(q)
    rhs = jnp.concatenate([normal, jnp.zeros(J.shape[0] - 3)])
    m = J.shape[0]
    return J.T @ _linalg.solve_spd(J @ J.T + damping**2 * jnp.eye(m), rhs)
