"""The energy record of a :func:`~armctl.sim.simulate` run in sampled mode.

A law tells the record its torque terms through an optional method

    controller.energy_terms(t, q, qd, reference_sample, x_c) -> {name: (role, tau)}

(N m each, roles :data:`armctl.sim.ENERGY_ROLES`, summing to the law's torque).  A law
without it is one ``law`` term (role ``supply``) plus its gyroscopic terms
(``work_terms``, role ``gyroscopic``).  The terms are evaluated at the saved samples (the
states the law saw), their held work taken over the saved motion, and each hold is
integrated again from its saved start with the plant's friction power
(:func:`armctl.sim.hold_step_work`: the same solver and steps as the run), so the
``residual`` of the record checks the run itself.  The storage is the law's ``lyapunov``
(the trajectory's), when it is finite.
"""

from collections.abc import Sequence

import jax
import jax.numpy as jnp
import numpy as np

from .. import hamiltonian as ph
from ..errors import InputError
from ._energy import EnergyRecord, energy_record
from ._sampled import hold_step_work
from ._simulate import reference_sample


def _terms(controller, t, q, qd, ref, x_c) -> dict:
    """The law's terms ``{name: (role, tau)}`` at one sample (module docstring)."""
    own = getattr(controller, "energy_terms", None)
    if own is not None:
        return dict(own(t, q, qd, ref, x_c))
    from ..control import StateMeasurement

    meas = StateMeasurement(q=q, qd=qd)
    if controller.measurement is not StateMeasurement:
        from ..control import PositionMeasurement

        meas = PositionMeasurement(q=q)
    u, _ = controller(t, meas, ref, x_c)
    checks = getattr(controller, "work_terms", None)
    gyro = list(checks(t, q, qd, ref, x_c)) if checks is not None else []
    out = {"law": ("supply", u - sum(gyro, jnp.zeros_like(u)))}
    out.update({f"gyroscopic_{i}": ("gyroscopic", g) for i, g in enumerate(gyro)})
    return out


def sampled_energy(
    traj,
    plant,
    controller,
    reference=None,
    *,
    rate: float,
    substeps: int = 4,
    solver: str = "rk4",
    phases: Sequence[tuple[str, float, float]] = (),
) -> EnergyRecord:
    """The energy record of ``traj``, a sampled-mode run of ``controller`` on ``plant``
    (every sample saved: ``save_every = 1``) at ``rate`` Hz with ``substeps`` steps of
    ``solver`` per hold (the run's own settings); ``phases`` as for
    :func:`armctl.sim.energy_record`."""
    t = np.asarray(traj.t, dtype=float)
    Ts = 1.0 / float(rate)
    if t.size < 2 or not np.allclose(np.diff(t), Ts, rtol=1e-9, atol=1e-12):
        raise InputError(
            "sampled_energy: the run must be a sampled-mode run at the given rate with every "
            "sample saved (save_every = 1)"
        )
    q, qd, p, u, x_c = (jnp.asarray(getattr(traj, k)) for k in ("q", "qd", "p", "u", "x_c"))
    ts = jnp.asarray(t)
    ref = jax.vmap(lambda tk: reference_sample(reference, tk))(ts) if reference else None

    def at(k):
        r = None if ref is None else jax.tree_util.tree_map(lambda a: a[k], ref)
        return _terms(controller, ts[k], q[k], qd[k], r, x_c[k])

    roles = {n: r for n, (r, _) in at(0).items()}
    names = list(roles)
    tau = jax.vmap(lambda k: jnp.stack([at(k)[n][1] for n in names]))(jnp.arange(t.size))
    tau = np.asarray(tau)  # (K + 1, m, n)
    cut = np.asarray(traj.u_applied) - np.asarray(u)  # what the actuators' saturation took off
    if np.any(cut):
        roles["saturation"] = "supply"
        names.append("saturation")
        tau = np.concatenate([tau, cut[:, None, :]], axis=1)

    def dyn(t_, q_, p_, u_):
        qd_, pdot = plant.dynamics(q_, p_, u_)
        return qd_, pdot, jnp.stack([qd_ @ plant.friction(qd_)])

    hold = jax.vmap(
        lambda tk, qk, pk, uk: hold_step_work(dyn, solver, tk, Ts, substeps, qk, pk, uk)
    )
    _, _, w = hold(ts[:-1], q[:-1], p[:-1], u[:-1])
    qn = np.asarray(q)
    dq = np.diff(qn, axis=0)
    work = np.einsum("kjn,kn->kj", tau[:-1], dq)
    work_end = np.vstack([np.zeros((1, len(names))), np.einsum("kjn,kn->kj", tau[1:], dq)])
    gyro = [j for j, n in enumerate(names) if roles[n] == "gyroscopic"]
    moved = np.linalg.norm(dq - Ts * np.asarray(qd)[:-1], axis=1)
    bound = np.linalg.norm(tau[:-1][:, gyro], axis=2) * moved[:, None]
    energy = np.asarray(jax.vmap(lambda qk, pk: ph.hamiltonian(plant.robot, qk, pk))(q, p))
    storage = np.asarray(traj.lyapunov, dtype=float)
    return energy_record(
        t,
        energy,
        work,
        roles,
        dissipation=np.asarray(w)[:, 0],
        storage=storage if np.all(np.isfinite(storage)) else None,
        work_end=work_end,
        bound=bound,
        phases=phases,
    )
