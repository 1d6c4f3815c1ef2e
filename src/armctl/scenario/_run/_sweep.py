"""The units of work of a ``[sweep]`` scenario, here or on a cluster.

A sweep is one vmapped batch when its members differ only in array values
(:func:`batchable`), else its members run one after another (:mod:`._members`).  The unit
of work is the same with and without a cluster: a chunk of members (default: all of
them, one batch) or one member, computed by the functions below, so a cluster run's
results are bit-for-bit those of the single-machine run.  A worker returns plain arrays
(:func:`ship`).
"""

from typing import Any

import numpy as np

from ...errors import SimulationDiverged

#: the keyword arguments of ``simulate`` that ``simulate_batch`` takes too
SIM_KEYS = ("t1", "dt", "mode", "rate", "substeps", "solver", "save_every")


def ship(tr) -> tuple:
    """A Trajectory as plain arrays (every derived field computed) and its names."""
    return tr.arrays(), tr.robot, tr.law, tr.mode


def unship(payload: tuple):
    """The Trajectory back from :func:`ship`."""
    import jax.numpy as jnp

    from ...sim import Trajectory

    arrays, robot, law, mode = payload
    return Trajectory(
        **{k: jnp.asarray(v) for k, v in arrays.items()}, robot=robot, law=law, mode=mode
    )


def trajectory_from_arrays(arrays: dict):
    """A :class:`~armctl.sim.Trajectory` back from its saved arrays (``trajectory.npz``)."""
    import jax.numpy as jnp

    from ...sim import Trajectory

    return Trajectory(**{k: jnp.asarray(v) for k, v in arrays.items()})


def run_member(shared, member: tuple) -> dict:
    """One member of a member-by-member sweep: ``(plant, controller, reference, q0, qd0,
    sim)``.  A diverged run comes back as its message and partial run."""
    from ...sim import simulate

    plant, controller, reference, q0, qd0, sim = member
    try:
        tr = simulate(plant, controller, reference, q0, qd0, **sim)
    except SimulationDiverged as err:
        partial = None if err.partial is None else ship(err.partial)
        return {"diverged": str(err), "partial": partial}
    return {"run": ship(tr)}


def member_result(out: dict):
    """The Trajectory of :func:`run_member`'s result, or its SimulationDiverged raised."""
    if "diverged" in out:
        partial = None if out["partial"] is None else unship(out["partial"])
        raise SimulationDiverged(out["diverged"], partial=partial)
    return unship(out["run"])


def run_batch(shared: tuple, chunk: tuple) -> list[tuple]:
    """One vmapped batch: ``shared = (plant, reference, sim keywords)``, ``chunk =
    (stacked controllers, q0 (B, n), qd0 (B, n), m)``; the first ``m`` members, shipped."""
    import jax

    from ...sim import simulate_batch

    plant, reference, kw = shared
    ctrls, q0, qd0, m = chunk
    batch = simulate_batch(plant, ctrls, reference, q0, qd0, **kw)
    return [ship(jax.tree_util.tree_map(lambda a, i=i: a[i], batch)) for i in range(m)]


def batch_chunks(setups, size: int | None) -> list[tuple]:
    """The members in chunks of ``size`` (all by default), the last padded with its last
    member so every chunk is the same compiled batch."""
    import jax.numpy as jnp

    from ...sim import stack

    n = len(setups)
    size = n if size is None else min(size, n)
    chunks = []
    for start in range(0, n, size):
        part = list(setups[start : start + size])
        m = len(part)
        part += [part[-1]] * (size - m)
        q0 = jnp.stack([jnp.asarray(s.q0) for s in part])
        qd0 = jnp.stack([jnp.asarray(s.qd0) for s in part])
        chunks.append((stack([s.controller for s in part]), q0, qd0, m))
    return chunks


def batchable(setups) -> bool:
    """Whether the members differ only in array values (one vmapped compiled run)."""
    import equinox as eqx
    import jax
    import jax.numpy as jnp

    first = setups[0]

    def static(c):
        return eqx.filter(c, eqx.is_array, inverse=True)

    def shapes(c):
        return jax.tree_util.tree_map(jnp.shape, eqx.filter(c, eqx.is_array))

    for s in setups[1:]:
        if s.sim != first.sim or not eqx.tree_equal(s.plant, first.plant):
            return False
        if not eqx.tree_equal(s.reference, first.reference) or not np.array_equal(s.qd0, first.qd0):
            return False
        # tree_equal of modules with different structures is False (not an error); the
        # shape comparison is of plain tuples
        if eqx.tree_equal(static(s.controller), static(first.controller)) is not True:
            return False
        a, b = shapes(s.controller), shapes(first.controller)
        if str(jax.tree_util.tree_structure(a)) != str(jax.tree_util.tree_structure(b)):
            return False
        if jax.tree_util.tree_leaves(a) != jax.tree_util.tree_leaves(b):
            return False
    return True


def batch_shared(setups) -> tuple[Any, Any, dict]:
    """What every chunk of a batched sweep shares: (plant, reference, sim keywords)."""
    first = setups[0]
    kw = {k: v for k, v in first.sim.items() if k in SIM_KEYS}
    return first.plant, first.reference, kw
