"""Batched runs: many gain sets or initial states in one compiled, vmapped run."""

from collections.abc import Sequence

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..errors import InputError
from ._simulate import SimConfig, _simulate_core
from ._trajectory import Trajectory


def stack(modules: Sequence[eqx.Module]) -> eqx.Module:
    """Stack modules of identical structure along a new leading axis of every array."""
    if not modules:
        raise InputError("stack: need at least one module")
    arrays = [eqx.filter(m, eqx.is_array) for m in modules]
    static = eqx.filter(modules[0], eqx.is_array, inverse=True)
    stacked = jax.tree_util.tree_map(lambda *xs: jnp.stack(xs), *arrays)
    return eqx.combine(stacked, static)


def simulate_batch(
    plant,
    controllers,
    reference,
    q0,
    qd0=None,
    *,
    t1: float,
    batch_controllers: bool = True,
    dt: float = 0.005,
    mode: str = "continuous",
    rate: float = 200.0,
    substeps: int = 4,
    solver: str = "dopri8",
    save_every: int = 1,
) -> Trajectory:
    """Run a batch: ``controllers`` stacked with :func:`stack` (leading axis B) and/or
    ``q0`` of shape (B, n).  Returns a Trajectory whose arrays have a leading axis B.

    Divergence is not raised in batch mode: each member's ``diverged_at`` says when
    (NaN if it completed), so one bad member never loses the others.
    """
    q0 = jnp.asarray(q0, dtype=float)
    n = plant.n
    batch_q = q0.ndim == 2
    if q0.shape[-1] != n:
        raise InputError(f"q0 must have {n} entries per run, got shape {q0.shape}")
    qd0 = jnp.zeros_like(q0) if qd0 is None else jnp.asarray(qd0, dtype=float)
    cfg = SimConfig(
        t1=float(t1),
        dt=float(dt),
        mode=mode,
        rate=float(rate),
        substeps=int(substeps),
        solver=solver,
        save_every=int(save_every),
    )
    c_axis = 0 if batch_controllers else None
    q_axis = 0 if batch_q else None
    if c_axis is None and q_axis is None:
        raise InputError("simulate_batch: nothing to batch over")
    sample = controllers
    if batch_controllers:
        sample = jax.tree_util.tree_map(lambda a: a[0], eqx.filter(controllers, eqx.is_array))
        sample = eqx.combine(sample, eqx.filter(controllers, eqx.is_array, inverse=True))
    x_c0 = sample.init()

    def one(ctrl, q, qd):
        return _simulate_core(plant, ctrl, reference, q, qd, x_c0, cfg)

    out = eqx.filter_vmap(one, in_axes=(c_axis, q_axis, q_axis))(controllers, q0, qd0)
    q, qd = np.asarray(out["q"]), np.asarray(out["qd"])
    lo, hi = np.asarray(plant.robot.joint_limits).T
    bad = ~np.isfinite(q).all(-1) | ~np.isfinite(qd).all(-1) | ((q < lo - 1) | (q > hi + 1)).any(-1)
    t = np.asarray(out["t"])
    first = np.where(bad.any(-1), np.argmax(bad, axis=-1), -1)
    diverged = np.array([t[i, f] if f >= 0 else np.nan for i, f in enumerate(first)])
    return Trajectory(
        **out,
        diverged_at=jnp.asarray(diverged),
        robot=plant.robot.name,
        law=sample.law,
        mode=mode,
    )
