"""A fixed-step ``simulate`` run computed by the generated C.

:func:`fixed_step_states` returns what ``armctl.sim.simulate`` computes before it builds
its :class:`~armctl.sim.Trajectory` (t, q, q̇, p, u, the applied torque, x_c and the power
at every saved sample), for the fixed-step RK4 modes: ``continuous`` (the law at every
stage) and ``sampled`` (zero-order hold, ``substeps`` plant steps per period).  The
controller's gains are the C function's argument, so a gain sweep over one structure
compiles once per distinct source (the defaults are part of the source).
:func:`refuse_diverging` runs a scenario's first step in its compiled code (``armctl
codegen`` refuses a scenario that the simulation would refuse as diverged).
"""

import numpy as np

from ..errors import InputError
from ._compile import STATUS, Compiled, StatusError, compiler, load
from ._generate import ClosedLoop


def _setup(plant, controller, reference, q0, qd0, sim) -> ClosedLoop:
    return ClosedLoop(plant, controller, reference, sim, q0=q0, qd0=qd0)


def gains_of(controller) -> np.ndarray:
    """The flat ``gains`` argument of a controller (the layout of :attr:`Generated.gains`)."""
    from ._model import split_gains

    return split_gains(controller)[1]


def fixed_step_batch(
    lib: Compiled,
    gains,
    q0s,
    *,
    t1: float,
    dt: float = 0.005,
    mode: str = "continuous",
    rate: float = 200.0,
    substeps: int = 4,
    threads: int | None = None,
) -> dict[str, np.ndarray]:
    """Fixed-step RK4 runs of one compiled loop for B members, on a thread pool.

    ``gains``: (B, NGAINS) (rows from :func:`gains_of`); ``q0s``: (B, n), from rest.
    The C runs release the GIL, so members run in parallel on ``threads`` threads
    (default: one per CPU).  Returns q, p, u, x_c with a leading member axis.
    """
    import concurrent.futures
    import os

    G = np.atleast_2d(np.asarray(gains, dtype=float))
    Q = np.atleast_2d(np.asarray(q0s, dtype=float))
    if G.shape[0] != Q.shape[0]:
        raise InputError(f"codegen: {G.shape[0]} gain sets for {Q.shape[0]} initial states")
    if mode == "continuous":
        steps = int(round(t1 / dt))

        def one(i):
            return lib.simulate_continuous(dt, steps, Q[i], gains=G[i])

    elif mode == "sampled":
        K = int(round(t1 * rate))

        def one(i):
            return lib.simulate_sampled(rate, substeps, K, Q[i], gains=G[i])

    else:
        raise InputError(f"mode must be 'continuous' or 'sampled', not '{mode}'")
    workers = threads or os.cpu_count() or 1
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        runs = list(pool.map(one, range(G.shape[0])))
    return {k: np.stack([r[k] for r in runs]) for k in ("q", "p", "u", "x_c")}


def compile_run(plant, controller, reference, *, mode: str = "continuous") -> Compiled:
    """The compiled functions of one closed loop (cached by source, see :func:`load`)."""
    z = np.zeros(plant.n)
    return load(_setup(plant, controller, reference, z, z, {"mode": mode, "t1": 1.0}))


def fixed_step_states(
    plant,
    controller,
    reference,
    q0,
    qd0=None,
    *,
    t1: float,
    dt: float = 0.005,
    mode: str = "continuous",
    rate: float = 200.0,
    substeps: int = 4,
    solver: str = "rk4",
    save_every: int = 1,
    x_c0=None,
    gains=None,
    lib: Compiled | None = None,
) -> dict[str, np.ndarray]:
    """The states of ``simulate(plant, controller, reference, q0, qd0, t1=..., ...)`` in C.

    Only ``solver="rk4"`` with fixed steps; phase switches reset x_c as ``simulate`` does;
    ``save_every`` keeps every k-th sample as ``simulate`` does.
    ``gains``: default the controller's; ``lib``: a :func:`compile_run` result to reuse.
    """
    if solver != "rk4":
        raise InputError(f"codegen: the C runs integrate with rk4 only, not '{solver}'")
    if mode not in ("continuous", "sampled"):
        raise InputError(f"mode must be 'continuous' or 'sampled', not '{mode}'")
    lib = compile_run(plant, controller, reference, mode=mode) if lib is None else lib
    n = plant.n
    q0 = np.asarray(q0, dtype=float)
    qd0 = np.zeros(n) if qd0 is None else np.asarray(qd0, dtype=float)
    if mode == "continuous":
        steps = int(round(t1 / dt))
        out = lib.simulate_continuous(dt, steps, q0, qd0, x_c0, gains)
        t = np.arange(steps + 1) * dt
        t[-1] = t1
    else:
        K = int(round(t1 * rate))
        out = lib.simulate_sampled(rate, substeps, K, q0, qd0, x_c0, gains)
        t = np.arange(K + 1) / rate
    qd = np.stack([lib.plant_velocity(qk, pk) for qk, pk in zip(out["q"], out["p"])])
    u = out["u"]
    if plant.saturate:
        lim = np.asarray(plant.robot.torque_limits, dtype=float)
        u_applied = np.clip(u, -lim, lim)
    else:
        u_applied = u.copy()
    every = slice(None, None, int(save_every))
    res = dict(t=t, q=out["q"], qd=qd, p=out["p"], u=u, u_applied=u_applied, x_c=out["x_c"])
    res["power"] = np.sum(qd * u_applied, axis=-1)
    return {k: v[every] for k, v in res.items()}


def first_step(lib) -> int:
    """The status of the first step of the generated file's own run (its scenario's
    ``[simulation]``: one continuous RK4 step of ``dt``, or one period of ``substeps``
    steps) from its start with its own gains: not ARMCTL_OK (0) where the simulation of
    the scenario diverges at once (gains of 1e308, a step far beyond the law's stability)."""

    gen = lib.gen
    sim, n, m = gen.sim, gen.n, gen.m
    q0 = np.zeros(n) if gen.q0 is None else gen.q0
    qd0 = np.zeros(n) if gen.qd0 is None else gen.qd0
    try:
        if sim.get("mode", "continuous") == "continuous":
            lib.simulate_continuous(float(sim.get("dt", 0.005)), 1, q0, qd0, np.zeros(m))
        else:
            rate, substeps = float(sim.get("rate", 200.0)), int(sim.get("substeps", 4))
            lib.simulate_sampled(rate, substeps, 1, q0, qd0, np.zeros(m))
    except StatusError as err:
        return err.status
    return 0


def refuse_diverging(source: ClosedLoop, *, prefix: str | None = None) -> None:
    """Refuse, in one line, a scenario whose own run diverges in its first step (what
    ``armctl run`` refuses as diverged: gains of 1e308, a step far beyond the law's
    stability); checked in the compiled code itself (:func:`first_step`).  Without a C
    compiler nothing is checked."""

    if compiler() is None:
        return
    lib = load(source, prefix=prefix)
    status = first_step(lib)
    if status:
        mode = lib.gen.sim.get("mode", "continuous")
        step = (f"dt = {lib.gen.sim.get('dt', 0.005):g} s" if mode == "continuous"
                else f"one period at {lib.gen.sim.get('rate', 200.0):g} Hz")  # fmt: skip
        raise InputError(
            f"codegen: {lib.gen.prefix}: the scenario's run diverges in its first step "
            f"({step}: {STATUS.get(status, status)}), as the simulation refuses it: its "
            "gains are beyond what the step can integrate; check them"
        )
