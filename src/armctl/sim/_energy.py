"""The energy record of a sampled-data run: where every joule went, hold by hold.

A digital controller holds each torque u_k over its period [t_k, t_k+1] while the arm moves
from q_k to q_k+1, so the work a held torque term tau_j does is exactly

    W_j = sum_k tau_j,k . (q_k+1 - q_k)        (J; no quadrature: int qdot dt = Delta q)

and the arm's energy H = 1/2 qdot^T M qdot + U_gravity(q) obeys, over any run of holds,

    Delta H = sum_j W_j + W_ext - D,

with D = int qdot^T f(qdot) dt >= 0 the plant's friction and W_ext = int qdot^T tau_ext dt
the work of external torques (the canvas), both integrated over each hold with the plant's
own solver stages (:func:`armctl.sim.hold_step_work`).  ``residual`` is what this identity
leaves over: the integration error, which a few RK4 steps per hold keep to micro-joules.

A law with a storage function V (a closed loop's energy, 001 (3.3)) is passive when V
falls by at least what its damping takes out.  Each term has a *role*:

* ``damping``: injected damping; its work (<= 0) is counted as dissipated;
* ``conservative``: the gradient of a potential that V counts (its work is -Delta U);
* ``compensation``: gravity compensation N(q) (its work is Delta U_gravity);
* ``gyroscopic``: qdot^T tau = 0 in continuous time (001 Definition 2.2);
* ``supply``: anything else (a joint-reference law with its own storage, the actuators'
  saturation).

and the balance of the storage is

    Delta V = sum_{damping} W_j - D + W_ext + sum S_i + storage_residual,

with S_i the changes of V that no torque makes (a set point the controller moves itself,
J).  In continuous time a passive law has ``storage_residual = 0``: what is left is the
sampled-data hold (second order in the period) and any energy the law makes that V does
not count.

A held gyroscopic torque does work: tau_k . qdot_k = 0 at the sample, but qdot changes
during the hold.  That work is bounded by what the hold itself moved,

    |W_g| <= B_g = sum_k |tau_g,k| |q_k+1 - q_k - T_s qdot_k|,

so ``|W_g| <= B_g`` checks that the torque the loop applied was orthogonal to the velocity
at every sample, whatever the formula says: a loop that holds the term longer, feeds it
another velocity or applies another torque than it reports breaks it.

The hold's own share of ``storage_residual`` is, to second order in the period, what the
potential terms' held work differs from their work with the torque at both ends of each
hold (the trapezoid rule, which follows -Delta U to second order):

    hold_error = sum_{conservative, compensation} sum_k 1/2 (tau_j,k - tau_j,k+1) . Delta q_k,

and ``hold_band = |hold_error| + sum_g B_g`` is what the sampled-data hold explains: a
passive law's ``storage_residual`` lies within it (up to third order), energy the law makes
that V does not count does not.

:func:`energy_record` makes the record from per-sample arrays (a drawing run's, or
:func:`sampled_energy` for a :func:`~armctl.sim.simulate` run in sampled mode); its
:meth:`EnergyRecord.record` is JSON data (``metrics.json``).
"""

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

#: The roles a torque term may have in the storage balance (module docstring).
ENERGY_ROLES = ("damping", "conservative", "compensation", "gyroscopic", "supply")


@dataclass(frozen=True)
class EnergyBalance:
    """The energy balance over the holds of one phase (or of the whole run), J.

    - ``phase``; ``t0``, ``t1``: the first and last sample times the holds join, s;
      ``holds``: how many holds;
    - ``storage_change``: Delta V of the law's storage function (None without one);
    - ``arm_energy_change``: Delta H, the arm's kinetic plus gravitational energy;
    - ``dissipation``: D, the plant friction's int qdot^T f(qdot) dt (>= 0);
    - ``external_work``: W_ext, int qdot^T tau_ext dt (the canvas);
    - ``work``: term name -> W_j = sum_k tau_j,k . Delta q_k (held torques);
    - ``workless_bound``: gyroscopic term name -> B_g (module docstring);
    - ``supply``: name -> S_i, changes of V made without a torque;
    - ``residual``: Delta H - sum_j W_j - W_ext + D (the integration's closure);
    - ``storage_residual``: Delta V - (sum_{damping} W_j - D + W_ext + sum_i S_i)
      (None without a storage function);
    - ``hold_error``, ``hold_band``: the hold's second-order share of it and the band it
      explains (module docstring).
    """

    phase: str
    t0: float
    t1: float
    holds: int
    storage_change: float | None
    arm_energy_change: float
    dissipation: float
    external_work: float
    work: dict[str, float]
    workless_bound: dict[str, float]
    supply: dict[str, float]
    residual: float
    storage_residual: float | None
    hold_error: float
    hold_band: float

    def record(self) -> dict[str, Any]:
        """The balance as JSON data (the field names, numbers in J)."""
        return {
            "phase": self.phase,
            "t0_s": self.t0,
            "t1_s": self.t1,
            "holds": self.holds,
            "storage_change_j": self.storage_change,
            "arm_energy_change_j": self.arm_energy_change,
            "dissipation_j": self.dissipation,
            "external_work_j": self.external_work,
            "work_j": dict(self.work),
            "workless_bound_j": dict(self.workless_bound),
            "supply_j": dict(self.supply),
            "residual_j": self.residual,
            "storage_residual_j": self.storage_residual,
            "hold_error_j": self.hold_error,
            "hold_band_j": self.hold_band,
        }


@dataclass(frozen=True)
class EnergyRecord:
    """A run's energy balance, over the whole run (``run``) and per phase, and each torque
    term's role (:data:`ENERGY_ROLES`)."""

    run: EnergyBalance
    phases: tuple[EnergyBalance, ...]
    roles: dict[str, str]

    def phase(self, name: str) -> EnergyBalance:
        """The balance of the phase ``name``."""
        for p in self.phases:
            if p.phase == name:
                return p
        raise KeyError(f"no phase '{name}' (phases: {', '.join(p.phase for p in self.phases)})")

    def record(self) -> dict[str, Any]:
        """JSON data: ``roles``, ``run`` and ``phases`` (name -> :meth:`EnergyBalance.record`)."""
        return {
            "roles": dict(self.roles),
            "run": self.run.record(),
            "phases": {p.phase: p.record() for p in self.phases},
        }


def held_work(tau, q) -> np.ndarray:
    """``W[k, j] = tau[k, j] . (q[k+1] - q[k])`` for torques ``tau`` (K, m, n) held over the
    holds between the K + 1 states ``q`` (K + 1, n): J per hold and term."""
    tau, q = np.asarray(tau, dtype=float), np.asarray(q, dtype=float)
    return np.einsum("kjn,kn->kj", tau, np.diff(q, axis=0))


def workless_bound(tau, q, qd, Ts: float) -> np.ndarray:
    """``B[k, j] = |tau[k, j]| |q[k+1] - q[k] - Ts qd[k]|``: the most a torque orthogonal to
    qd[k] can do over hold k (J; ``tau`` (K, m, n), ``q`` (K + 1, n), ``qd`` (K + 1, n))."""
    tau, q, qd = (np.asarray(a, dtype=float) for a in (tau, q, qd))
    moved = np.linalg.norm(np.diff(q, axis=0) - Ts * qd[:-1], axis=1)
    return np.linalg.norm(tau, axis=2) * moved[:, None]


def _balance(name, t, k0, k1, storage, energy, work, work_end, names, roles, bound, gyro,
             supply, supply_names, dissipation, external) -> EnergyBalance:  # fmt: skip
    sl = slice(k0, k1)
    held = [j for j, n in enumerate(names) if roles[n] in ("conservative", "compensation")]
    hold_error = 0.5 * float(np.sum(work[sl][:, held] - work_end[k0 + 1 : k1 + 1][:, held]))
    W = {n: float(np.sum(work[sl, j])) for j, n in enumerate(names)}
    B = {n: float(np.sum(bound[sl, i])) for i, n in enumerate(gyro)}
    S = {n: float(np.sum(supply[sl, i])) for i, n in enumerate(supply_names)}
    D = float(np.sum(dissipation[sl]))
    E = float(np.sum(external[sl]))
    dH = float(energy[k1] - energy[k0])
    dV = None if storage is None else float(storage[k1] - storage[k0])
    damped = sum(W[n] for n in names if roles[n] == "damping")
    return EnergyBalance(
        phase=name,
        t0=float(t[k0]),
        t1=float(t[k1]),
        holds=k1 - k0,
        storage_change=dV,
        arm_energy_change=dH,
        dissipation=D,
        external_work=E,
        work=W,
        workless_bound=B,
        supply=S,
        residual=dH - sum(W.values()) - E + D,
        storage_residual=None if dV is None else dV - (damped - D + E + sum(S.values())),
        hold_error=hold_error,
        hold_band=abs(hold_error) + sum(B.values()),
    )


def energy_record(
    t,
    energy,
    work,
    roles: Mapping[str, str],
    *,
    dissipation,
    external=None,
    storage=None,
    work_end=None,
    bound=None,
    supply: Mapping[str, Any] | None = None,
    phases: Sequence[tuple[str, float, float]] = (),
) -> EnergyRecord:
    """The energy record of a sampled-data run.

    **Arguments** (K + 1 samples at times ``t``, s; hold k runs from sample k to k + 1;
    arrays of K + 1 rows may be given for per-hold ones, their last row is not used):

    - ``energy``: H at each sample, J; ``storage``: V at each sample (J) or None;
    - ``work``: (K, m) held work of each term per hold (:func:`held_work`), J, in the order
      of ``roles`` (name -> role, :data:`ENERGY_ROLES`);
    - ``work_end``: (K + 1, m), row k + 1 the work ``tau_j,k+1 . Delta q_k`` of each term
      at the end of hold k (row 0 unused), for ``hold_error`` (default: the held work, no
      estimate);
    - ``dissipation``, ``external``: (K,) the plant friction's and the external torques'
      work per hold, J (``external`` default zero);
    - ``bound``: (K, g) :func:`workless_bound` per hold of the ``gyroscopic`` terms, in
      their order in ``roles`` (default zero);
    - ``supply``: name -> (K,) changes of V per hold that no torque makes, J;
    - ``phases``: (name, start, stop) in s: a phase holds the holds that start at
      ``start <= t_k < stop`` (clipped to the run).
    """
    t = np.asarray(t, dtype=float)
    K = t.size - 1
    if K < 1:
        raise ValueError("energy_record: a run of one sample has no hold")
    names = list(roles)
    for n, r in roles.items():
        if r not in ENERGY_ROLES:
            raise ValueError(f"energy_record: term '{n}' has no role '{r}' (roles: {ENERGY_ROLES})")
    gyro = [n for n in names if roles[n] == "gyroscopic"]

    def per_hold(a, cols: int | None) -> np.ndarray:
        a = np.zeros((K,) if cols is None else (K, cols)) if a is None else np.asarray(a, float)
        return a[:K]

    work_a = per_hold(work, len(names))
    if work_a.shape != (K, len(names)):
        raise ValueError(f"energy_record: work has shape {work_a.shape}, not {(K, len(names))}")
    supply = dict(supply or {})
    sup = (
        np.stack([per_hold(v, None) for v in supply.values()], axis=1)
        if supply
        else np.zeros((K, 0))
    )
    if work_end is None:
        end = np.vstack([np.zeros((1, len(names))), work_a])
    else:
        end = np.asarray(work_end, dtype=float)[: K + 1]
    if end.shape != (K + 1, len(names)):
        raise ValueError(
            f"energy_record: work_end has shape {end.shape}, not {(K + 1, len(names))}"
        )
    args = dict(
        t=t,
        work_end=end,
        storage=None if storage is None else np.asarray(storage, dtype=float),
        energy=np.asarray(energy, dtype=float),
        work=work_a,
        names=names,
        roles=dict(roles),
        bound=per_hold(bound, len(gyro)),
        gyro=gyro,
        supply=sup,
        supply_names=list(supply),
        dissipation=per_hold(dissipation, None),
        external=per_hold(external, None),
    )
    whole = _balance("run", k0=0, k1=K, **args)
    parts = []
    for name, start, stop in phases:
        idx = np.flatnonzero((t[:K] >= start - 1e-12) & (t[:K] < stop - 1e-12))
        if idx.size:
            parts.append(_balance(name, k0=int(idx[0]), k1=int(idx[-1]) + 1, **args))
    return EnergyRecord(run=whole, phases=tuple(parts), roles=dict(roles))
