"""W2 (W1 over seeded gain sets in one vmapped batch) and W7's batch sizes."""

import numpy as np

from armctl.bench import Entry, Workload

from ._common import SEED, max_dev, pera3_params, pera3_setup
from .targets import TOL_SAME_METHOD_BATCH


def _gain_sets(setup, B: int):
    """B seeded gain sets around (5.8)/(5.9): alpha below the saturation bound."""
    c = setup.controller
    rng = np.random.default_rng(SEED)
    alpha = np.asarray(c.alpha) * rng.uniform(0.6, 1.0, (B, 3))
    beta = np.asarray(c.beta) * rng.uniform(0.5, 1.0, (B, 3))  # stiffer loops need a finer step
    Kc = np.diag(np.asarray(c.Kc)) * rng.uniform(0.5, 1.5, (B, 3))
    Rc = np.diag(np.asarray(c.Rc)) * rng.uniform(0.5, 1.5, (B, 3))
    return alpha, beta, Kc, Rc


#: up to this batch the controllers are built one by one and stacked (``armctl.sim.stack``, as a
#: user sweeping gains does); above it, building and validating each would take minutes
#: (5-20 ms per controller here), so one validated controller is tiled and its gains set
STACK_LIMIT = 1024


def _batched_controllers(setup, B: int):
    import equinox as eqx
    import jax
    import jax.numpy as jnp

    from armctl.control import SaturatedPBC
    from armctl.sim import stack

    alpha, beta, Kc, Rc = _gain_sets(setup, B)
    c0 = setup.controller
    if B <= STACK_LIMIT:
        return stack(
            [
                SaturatedPBC(
                    c0.robot,
                    alpha=jnp.asarray(alpha[i]),
                    beta=jnp.asarray(beta[i]),
                    Kc=jnp.asarray(Kc[i]),
                    Rc=jnp.asarray(Rc[i]),
                )
                for i in range(B)
            ]
        )
    if not all(np.all(g > 0) for g in (alpha, beta, Kc, Rc)):  # what the constructor checks
        raise ValueError("gain sets must be positive")
    arrays = eqx.filter(c0, eqx.is_array)
    tiled = jax.tree_util.tree_map(lambda a: jnp.broadcast_to(a, (B, *a.shape)), arrays)
    ctrls = eqx.combine(tiled, eqx.filter(c0, eqx.is_array, inverse=True))
    diag = jax.vmap(jnp.diag)
    return eqx.tree_at(
        lambda c: (c.alpha, c.beta, c.Kc, c.Rc),
        ctrls,
        (jnp.asarray(alpha), jnp.asarray(beta), diag(jnp.asarray(Kc)), diag(jnp.asarray(Rc))),
    )


def _armctl_batch(B: int, save_every: int):
    def prepare():
        from armctl.sim import simulate_batch

        s = pera3_setup("rk4")
        ctrls = _batched_controllers(s, B)
        kw = dict(t1=s.sim["t1"], dt=s.sim["dt"], solver="rk4", save_every=save_every)

        def run():
            tr = simulate_batch(s.plant, ctrls, s.reference, s.q0, **kw)
            return np.asarray(tr.q)

        return run

    return prepare


def _numpy_batch(B: int, save_every: int):
    def prepare():
        from .pera3_numpy import simulate_batch_rk4

        s = pera3_setup("rk4")
        alpha, beta, Kc, Rc = _gain_sets(s, B)
        p = pera3_params(s, alpha, beta, Kc, Rc)
        q0, t1, dt = s.q0, s.sim["t1"], s.sim["dt"]
        return lambda: simulate_batch_rk4(p, q0, t1, dt, save_every)[1]

    return prepare


W2_BATCH, W2_BATCH_QUICK, W2_SAVE_EVERY = 1024, 256, 20
W7_SAVE_EVERY = 400


#: from this batch on one call is the sample: its compilation is about 1 % of it, and a call
#: takes minutes (65,536 runs: 824 s at load 5 on the 2-core machine)
ONE_CALL_BATCH = 16384


def _batch_entries(B: int, save_every: int, numpy_peer: bool) -> list[Entry]:
    huge = B >= ONE_CALL_BATCH
    entries = [
        Entry(
            "armctl",
            _armctl_batch(B, save_every),
            kind="armctl",
            per=B,
            first_call_counts=huge,
            repeats=1 if huge else None,
            note="one call, compilation included" if huge else "",
        )
    ]
    if numpy_peer:
        entries.append(
            Entry(
                "numpy_rk4_vectorized",
                _numpy_batch(B, save_every),
                check=max_dev("armctl"),
                tolerance=TOL_SAME_METHOD_BATCH,
                per=B,
                first_call_counts=True,
                note="RK4 vectorised over the batch with NumPy arrays (B, 3)",
            )
        )
    return entries


def w2(quick: bool) -> Workload:
    B = W2_BATCH_QUICK if quick else W2_BATCH
    return Workload(
        "W2",
        f"W1 with {B} seeded gain sets in one batch (simulate_batch, vmap); "
        f"states saved every {W2_SAVE_EVERY} steps (0.1 s)",
        _batch_entries(B, W2_SAVE_EVERY, True),
        note=f"--quick batches {B} of the {W2_BATCH} gain sets" if quick else "",
    )


def w7_batches(quick: bool) -> list[Workload]:
    sizes = (1, 64) if quick else (1, 16, 256, 4096, 65536)
    top_numpy = 1024 if quick else 4096
    return [
        Workload(
            "W7",
            f"W2 with a batch of {B} (states saved every {W7_SAVE_EVERY} steps, 2 s)",
            _batch_entries(B, W7_SAVE_EVERY, B <= top_numpy),
            size=f"batch_{B}",
        )
        for B in sizes
    ]


# -- W3: one control step of the saturated PBC on PERA-5 with the online gamma -------------
