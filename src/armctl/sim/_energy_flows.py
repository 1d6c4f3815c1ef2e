"""The energy flows of a run whose law has no storage function, from its saved samples.

Without a storage function no passivity verdict can be made, but where the energy went can
still be told (the record of :func:`armctl.sim.energy_record`, one term ``law`` of role
``supply``):

    Delta H = W_law - D + residual,

with H = 1/2 qdot^T p + U_gravity(q) the arm's energy at each saved sample (J; p = M qdot,
so no mass matrix is formed), W_law the work the applied torque u_applied does on the arm
and D = int qdot^T f(qdot) dt >= 0 the plant's friction.

* A sampled-mode run holds u_k over each period, so with every hold saved its work is
  exactly ``u_k . (q_k+1 - q_k)``, and D is integrated again over each hold from its saved
  start with the run's own solver and steps (:func:`armctl.sim.hold_step_work`): the
  ``residual`` is the run's integration error.
* A continuous run's work and D are the trapezoid rule on the grid given (the dense grid
  of :func:`armctl.sim.dense_trajectory` where there is one): the ``residual`` is the
  integrator's error plus the quadrature's, second order in the grid's spacing.

Either way the record is a diagnostic of the run, not a verdict.
"""

import jax
import jax.numpy as jnp
import numpy as np

from ._energy import EnergyRecord, energy_record
from ._sampled import hold_step_work


def energy_flows(traj, plant, *, hold: tuple[str, int] | None = None) -> EnergyRecord:
    """The energy record of ``traj``, a run on ``plant``, as one ``law`` term (module
    docstring); ``hold = (solver, substeps)``: the run is sampled with those settings and
    every hold is saved; None: a continuous run."""
    t = np.asarray(traj.t, dtype=float)
    q, qd, p, u = (jnp.asarray(getattr(traj, k)) for k in ("q", "qd", "p", "u_applied"))
    robot = plant.robot
    H = np.asarray(0.5 * jnp.sum(qd * p, axis=1) + jax.vmap(robot.potential_energy)(q))
    dt = np.diff(t)
    qn, un = np.asarray(q), np.asarray(u)
    trapezoid = lambda f: 0.5 * (f[:-1] + f[1:]) * dt  # noqa: E731
    friction = np.asarray(jax.vmap(lambda v: v @ plant.friction(v))(qd))
    if hold is None:
        work = trapezoid(np.einsum("kn,kn->k", np.asarray(qd), un))
        return energy_record(
            t, H, work[:, None], {"law": "supply"}, dissipation=trapezoid(friction)
        )
    solver, substeps = hold

    def dyn(t_, q_, p_, u_):
        qd_, pdot = plant.dynamics(q_, p_, u_)
        return qd_, pdot, jnp.stack([qd_ @ plant.friction(qd_)])

    step = jax.vmap(
        lambda tk, Ts, qk, pk, uk: hold_step_work(dyn, solver, tk, Ts, substeps, qk, pk, uk)
    )
    ts = jnp.asarray(t)
    _, _, w = step(ts[:-1], jnp.asarray(dt), q[:-1], p[:-1], u[:-1])
    work = np.einsum("kn,kn->k", un[:-1], np.diff(qn, axis=0))
    return energy_record(t, H, work[:, None], {"law": "supply"}, dissipation=np.asarray(w)[:, 0])
