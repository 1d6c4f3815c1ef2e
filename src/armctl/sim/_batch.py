"""Batched runs: many gain sets or initial states in one compiled, vmapped run."""

from collections.abc import Sequence

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..errors import InputError
from ._simulate import SimConfig, _simulate_core, explicit_tableau
from ._solvers import get_solver
from ._trajectory import Trajectory


def stack(modules: Sequence[eqx.Module]) -> eqx.Module:
    """Stack modules of identical structure along a new leading axis of every array."""
    if not modules:
        raise InputError("stack: need at least one module")
    arrays = [eqx.filter(m, eqx.is_array) for m in modules]
    static = eqx.filter(modules[0], eqx.is_array, inverse=True)
    stacked = jax.tree_util.tree_map(lambda *xs: jnp.stack(xs), *arrays)
    return eqx.combine(stacked, static)


#: explicit Runge-Kutta methods with at most this many stages run unrolled in a sampled batch
UNROLL_MAX_STAGES = 4


def _batch_size(args, axes) -> int:
    for a, ax in zip(args, axes):
        if ax is not None:
            return int(jax.tree_util.tree_leaves(eqx.filter(a, eqx.is_array))[0].shape[0])
    raise InputError("simulate_batch: nothing to batch over")


def _shard(args, axes, size: int):
    """Spread the batch over the JAX CPU devices (one per core where the process was
    started with ``--xla_force_host_platform_device_count``; ``armctl`` does so): the
    batched leaves are padded to a multiple of the device count by repeating the last
    member, and placed along a one-axis mesh, so that XLA splits the vmapped run between
    the devices.  Members are independent, so each one's result is the same as unsharded.
    With one device (or a batch smaller than two per device) nothing changes."""
    devices = jax.devices()
    nd = len(devices)
    if nd < 2 or size < 2 * nd:
        return args, size
    padded = -(-size // nd) * nd
    sharding = jax.sharding.NamedSharding(
        jax.sharding.Mesh(np.array(devices), ("batch",)), jax.sharding.PartitionSpec("batch")
    )

    def place(a):
        if padded != size:
            a = jnp.concatenate([a, jnp.repeat(a[-1:], padded - size, axis=0)])
        return jax.device_put(a, sharding)

    out = []
    for a, ax in zip(args, axes):
        if ax is None:
            out.append(a)
            continue
        arrays, static = eqx.partition(a, eqx.is_array)
        out.append(eqx.combine(jax.tree_util.tree_map(place, arrays), static))
    return tuple(out), padded


def _run_batch(one, axes, *args):
    return eqx.filter_vmap(one, in_axes=axes)(*args)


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
    if q0.ndim not in (1, 2):
        raise InputError(f"q0 must have shape ({n},) or (B, {n}), got {q0.shape}")
    qd0 = jnp.zeros_like(q0) if qd0 is None else jnp.asarray(qd0, dtype=float)
    if qd0.shape != q0.shape:
        raise InputError(f"qd0 must have the shape of q0 {q0.shape}, got {qd0.shape}")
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
    # A sampled run's substeps written out under vmap run about 1.2x faster for RK4 (B = 64,
    # PERA-3) and compile about 10 % longer; a continuous run's steps do not gain (diffrax's
    # step was 1.3x faster at B = 64 and 1.1x at B = 256) and compiled up to 1.7x longer
    # (a 4-member planar2 PD-PBC batch: 21 s against 12 s), so only sampled runs with
    # methods of at most UNROLL_MAX_STAGES stages are unrolled.
    tableau = explicit_tableau(get_solver(cfg.solver))
    unrolled = mode == "sampled" and tableau is not None and len(tableau.c) + 1 <= UNROLL_MAX_STAGES

    def one(ctrl, q, qd):
        return _simulate_core(plant, ctrl, reference, q, qd, x_c0, cfg, unrolled=unrolled)

    args = (controllers, q0, qd0)
    axes = (c_axis, q_axis, q_axis)
    size = _batch_size(args, axes)
    if batch_controllers and batch_q and q0.shape[0] != size:
        raise InputError(
            f"simulate_batch: {size} stacked controllers but {q0.shape[0]} initial states"
        )
    args, padded = _shard(args, axes, size)
    out = _run_batch(one, axes, *args)
    if padded != size:
        out = {k: v[:size] for k, v in out.items()}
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
