"""``simulate``: one closed-loop run, compiled once, control inside the integrator
or sampled-data with zero-order hold.

Modes (000 Appendix E and section 5.3):

* ``continuous`` -- the controller is evaluated at every solver stage, its state x_c
  integrated with the plant's (q, p), as Simulink did (fixed step 5 ms, ``dopri8``).
* ``sampled`` -- the controller runs at ``rate`` Hz; the torque is held between
  samples (zero-order hold) while the plant is integrated with ``substeps`` fixed
  steps; x_c is advanced by forward Euler ``x_c + Ts x_c_dot``, as a real-time
  implementation does.

The whole run is one traced computation (``lax.scan``/``diffeqsolve``), compiled once
per model structure and cached across calls.  Phase switches of the reference
(``reference.reset_times``) reset x_c to 0 (000 section 5.3.2).
"""

import abc
import dataclasses
import functools
from collections.abc import Callable
from typing import Any, Literal

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import ArrayLike, Float

from .. import hamiltonian as ph
from .._programs import compiled
from ..control import AbstractController, StateMeasurement, reset_times
from ..errors import InputError, SimulationDiverged
from ..robots import end_effector_position, end_effector_rotation
from ._plant import Plant
from ._sampled import control_step, hold_step, plant_dynamics
from ._solvers import ADAPTIVE, fixed_step_scan, get_solver
from ._trajectory import Trajectory

Mode = Literal["continuous", "sampled"]


class SimConfig(eqx.Module):
    """Static settings of a run (part of the compilation key)."""

    t1: float
    dt: float
    mode: str = "continuous"
    rate: float = 200.0
    substeps: int = 4
    solver: str = "dopri8"
    adaptive: bool = False
    rtol: float = 1e-8
    atol: float = 1e-10
    save_every: int = 1
    divergence_margin: float = 1.0
    max_steps: int = 1_000_000
    #: > 0: a fixed-step run reports the time it reached every this many saved samples
    #: (periods, sampled) to the progress sink of :func:`simulate` (0: no reports)
    report_every: int = 0

    def __check_init__(self):
        if not self.t1 > 0:
            raise InputError(f"duration must be positive, got {self.t1}")
        if self.mode not in ("continuous", "sampled"):
            raise InputError(f"mode must be 'continuous' or 'sampled', not '{self.mode}'")
        if self.mode == "continuous" and not self.dt > 0:
            raise InputError(f"step size dt must be positive, got {self.dt}")
        if self.mode == "sampled" and not self.rate > 0:
            raise InputError(f"sampling rate must be positive, got {self.rate}")
        if self.substeps < 1 or self.save_every < 1:
            raise InputError("substeps and save_every must be at least 1")
        if self.adaptive and self.solver not in ADAPTIVE:
            raise InputError(f"solver '{self.solver}' has no error estimate for adaptive steps")
        get_solver(self.solver)


def explicit_tableau(solver) -> diffrax.ButcherTableau | None:
    """The Butcher tableau of an explicit Runge-Kutta solver, or ``None`` (e.g. Euler)."""
    if isinstance(solver, diffrax.AbstractERK) and isinstance(
        solver.tableau, diffrax.ButcherTableau
    ):
        return solver.tableau
    return None


def _tree_axpy(y, coeffs, ks):
    """y + sum_j coeffs[j] * ks[j] over the leaves of a pytree (zero coefficients skipped)."""
    terms = [(float(a), k) for a, k in zip(coeffs, ks) if a != 0.0]

    def leaf(y_, *k_):
        out = y_
        for (a, _), kj in zip(terms, k_):
            out = out + a * kj
        return out

    return jax.tree_util.tree_map(leaf, y, *[k for _, k in terms])


def unrolled_step_scan_aux(
    f, solver, t0: Float[ArrayLike, ""], dt: float, nsteps: int, y0, save_every: int = 1
):
    """Fixed explicit Runge-Kutta steps of ``dy/dt = f(t, y)[0]`` with the stages written
    out in the trace: k_i = dt f(t + c_i dt, y + sum_j a_ij k_j), y1 = y + sum_j b_j k_j
    from the solver's tableau (first-same-as-last tableaus carry the last stage into the
    next step, as diffrax does).  The same method as :func:`fixed_step_scan`, the same
    results to round-off.  ``f(t, y)`` returns ``(dy, aux)``; aux (the controller's torque,
    the velocity) is kept from the first stage of each saved step, so it is f's value at
    each saved state with no second evaluation.

    Used for a batched sampled run's substeps: under ``vmap`` it ran about 1.2x faster than
    diffrax's stage loop (a while-loop over stage buffers) for RK4 on XLA:CPU (B = 64).  A
    continuous run, batched or not, keeps diffrax's ``step`` (written out, its stages ran no
    faster and compiled longer) and evaluates u and qd at the saved states afterwards
    (carrying them through diffrax's stage buffers instead made a dopri8 run 1.7x slower).

    Returns ``(y_end, ys, aux)``: the state after the last step, the states after every
    ``save_every``-th step and aux at the start of every block of ``save_every`` steps
    (leading axis ``nsteps // save_every`` for both).
    """
    tableau = solver.tableau
    fsal = bool(tableau.fsal)

    def one(carry, k):
        y, fa = carry
        t = t0 + k * dt
        f0, aux0 = fa if fsal else f(t, y)
        ks = [jax.tree_util.tree_map(lambda v: dt * v, f0)]
        last = (f0, aux0)
        for c, a_row in zip(tableau.c, tableau.a_lower):
            fi, ai = f(t + float(c) * dt, _tree_axpy(y, a_row, ks))
            ks.append(jax.tree_util.tree_map(lambda v: dt * v, fi))
            last = (fi, ai)
        y1 = _tree_axpy(y, tableau.b_sol, ks)
        return (y1, last if fsal else fa), aux0

    def block(carry, j):
        ks = j * save_every + jnp.arange(save_every, dtype=float)
        carry, auxs = jax.lax.scan(one, carry, ks)
        return carry, (carry[0], jax.tree_util.tree_map(lambda a: a[0], auxs))

    nblocks = nsteps // save_every
    (y, _), (ys, aux) = jax.lax.scan(block, (y0, f(t0, y0)), jnp.arange(nblocks, dtype=float))
    return y, ys, aux


def reference_sample(reference, t):
    return None if reference is None else reference.sample(t)


def closed_loop_control(plant: Plant, controller: AbstractController, reference, t, q, p, x_c):
    meas = plant.measure(controller.measurement, q, p)
    return controller(t, meas, reference_sample(reference, t), x_c)


def _segments(t1: float, resets: tuple[float, ...]) -> list[tuple[float, float]]:
    edges = [0.0] + [r for r in resets if 0.0 < r < t1] + [t1]
    return list(zip(edges[:-1], edges[1:]))


def _run_continuous(plant, controller, reference, y0, cfg: SimConfig):
    """(t, q, p, x_c, None, None) at the saved times: :func:`_fill_u_qd` evaluates u and qd
    at the saved states."""
    solver = get_solver(cfg.solver)
    if cfg.adaptive:
        ctrl = diffrax.PIDController(rtol=cfg.rtol, atol=cfg.atol, dtmax=cfg.dt)
    else:
        ctrl = diffrax.ConstantStepSize()

    def rhs(t, y, args):
        q, p, x_c = y
        u, x_c_dot = closed_loop_control(plant, controller, reference, t, q, p, x_c)
        qd, pdot = plant.dynamics(q, p, u)
        return qd, pdot, x_c_dot

    term = diffrax.ODETerm(rhs)
    save_dt = cfg.dt * cfg.save_every
    n_save = int(round(cfg.t1 / save_dt))
    ts_all = np.arange(n_save + 1) * save_dt
    ts_all[-1] = cfg.t1
    outs = []
    y = y0
    segs = _segments(cfg.t1, reset_times(controller, reference))
    for k, (a, b) in enumerate(segs):
        last = k == len(segs) - 1
        ts = ts_all[(ts_all >= a - 1e-12) & ((ts_all < b - 1e-12) | last)]
        if k > 0:
            y = (y[0], y[1], jnp.zeros_like(y[2]))  # x_c = 0 at the phase switch
        if not cfg.adaptive:
            nsteps = int(round((b - a) / cfg.dt))
            if abs(nsteps * cfg.dt - (b - a)) > 1e-9 or nsteps % cfg.save_every:
                raise InputError(
                    f"phase [{a}, {b}] s is not a whole number of {cfg.save_every} x {cfg.dt} s "
                    "steps; choose dt (and save_every) that divide every phase"
                )
            report = _report if cfg.report_every else None
            y_end, ys = fixed_step_scan(term, solver, a, cfg.dt, nsteps, y,
                                        save_every=cfg.save_every, report=report,
                                        report_every=cfg.report_every)  # fmt: skip
            qs, ps, xs = (jnp.concatenate([y[i][None], ys[i]]) for i in range(3))
            if not last:
                qs, ps, xs = qs[:-1], ps[:-1], xs[:-1]
            outs.append((jnp.asarray(ts), qs, ps, xs))
            y = y_end
            continue
        sol = diffrax.diffeqsolve(
            term,
            solver,
            t0=a,
            t1=b,
            dt0=cfg.dt,
            y0=y,
            saveat=diffrax.SaveAt(ts=jnp.asarray(ts), t1=True),
            stepsize_controller=ctrl,
            max_steps=cfg.max_steps,
            throw=False,
        )
        qs, ps, xs = sol.ys
        outs.append((jnp.asarray(ts), qs[:-1], ps[:-1], xs[:-1]))
        y = (qs[-1], ps[-1], xs[-1])
    t = jnp.concatenate([o[0] for o in outs])
    q = jnp.concatenate([o[1] for o in outs])
    p = jnp.concatenate([o[2] for o in outs])
    x = jnp.concatenate([o[3] for o in outs])
    return t, q, p, x, None, None


def _run_sampled(plant, controller, reference, y0, cfg: SimConfig, unrolled: bool = False):
    Ts = 1.0 / cfg.rate
    K = int(round(cfg.t1 / Ts))
    resets = np.zeros(K + 1, dtype=bool)
    for r in reset_times(controller, reference):
        k = int(round(r / Ts))
        if 0 < k <= K:
            resets[k] = True
    solver = get_solver(cfg.solver)
    tableau = explicit_tableau(solver)
    h = Ts / cfg.substeps
    dynamics = plant_dynamics(plant)

    def step(carry, inp):
        q, p, x_c = carry
        k, reset = inp
        t = k * Ts
        x_c = jnp.where(reset, jnp.zeros_like(x_c), x_c)
        meas = plant.measure(controller.measurement, q, p)
        u, x_c1 = control_step(controller, t, meas, reference_sample(reference, t), x_c, Ts)
        if tableau is None or not unrolled:
            q1, p1 = hold_step(dynamics, cfg.solver, t, Ts, cfg.substeps, q, p, u)
            qd = plant.velocity(q, p)
        else:  # batched runs: the same hold with the stages written out (see above)

            def f(t_, y_):
                qd_, pdot_ = plant.dynamics(y_[0], y_[1], u)
                return (qd_, pdot_), qd_

            (q1, p1), _, qds = unrolled_step_scan_aux(f, solver, t, h, cfg.substeps, (q, p))
            qd = qds[0]
        if cfg.report_every:
            jax.lax.cond(k % cfg.report_every == 0, lambda x: jax.debug.callback(_report, x),
                         lambda x: None, t + Ts)  # fmt: skip
        return (q1, p1, x_c1), (q, p, x_c, u, qd)

    ks = jnp.arange(K + 1, dtype=float)
    _, (q, p, x, u, qd) = jax.lax.scan(step, y0, (ks, jnp.asarray(resets)))
    t = ks * Ts
    sl = slice(None, None, cfg.save_every)
    return t[sl], q[sl], p[sl], x[sl], u[sl], qd[sl]


#: Runs of at least this many integrator steps report their progress (fixed steps only).
PROGRESS_STEPS = 100_000
#: How many reports such a run makes.
PROGRESS_REPORTS = 200
#: The progress sink of the run in progress: ``sink(t)`` with the time reached, s (the
#: callbacks arrive on XLA's own thread, so the sink is the process's, not a thread's)
_SINK: list = [None]


def _report(t) -> None:
    sink = _SINK[0]
    if sink is not None:
        sink(float(t))


def _report_every(cfg: "SimConfig") -> int:
    """Saved samples (or periods) between two progress reports of a long fixed-step run."""
    if cfg.adaptive:
        return 0
    if cfg.mode == "continuous":
        steps, units = cfg.t1 / cfg.dt, cfg.t1 / (cfg.dt * cfg.save_every)
    else:
        steps, units = cfg.t1 * cfg.rate * cfg.substeps, cfg.t1 * cfg.rate
    if steps < PROGRESS_STEPS:
        return 0
    return max(1, int(units // PROGRESS_REPORTS))


def _fill_u_qd(plant, controller, reference, t, q, p, x, u, qd):
    """u (the controller at each saved state) and qd where the run did not keep them."""
    if u is None:
        u = jax.vmap(
            lambda t_, q_, p_, x_: closed_loop_control(
                plant, controller, reference, t_, q_, p_, x_
            )[0]
        )(t, q, p, x)
    if qd is None:
        qd = jax.vmap(plant.velocity)(q, p)
    return u, qd


def run_states(plant, controller, reference, q0, qd0, x_c0, cfg: SimConfig, unrolled: bool = False):
    """The run itself: t, q, qd, p, u, u_applied, x_c and power at the saved samples."""
    p0 = plant.robot.mass_matrix(q0) @ qd0
    y0 = (q0, p0, x_c0)
    if cfg.mode == "continuous":
        t, q, p, x, u, qd = _run_continuous(plant, controller, reference, y0, cfg)
    else:
        t, q, p, x, u, qd = _run_sampled(plant, controller, reference, y0, cfg, unrolled)
    u, qd = _fill_u_qd(plant, controller, reference, t, q, p, x, u, qd)
    u_applied = jax.vmap(plant.applied_torque)(u)
    return dict(
        t=t,
        q=q,
        qd=qd,
        p=p,
        u=u,
        u_applied=u_applied,
        x_c=x,
        power=jnp.sum(qd * u_applied, axis=-1),
    )


def _derived(plant, controller, reference, t, q, qd, p, x):
    """The quantities a Trajectory derives from the saved states (vmapped over samples):
    P, the reference, the end-effector pose, H, the Lyapunov function, the work checks."""
    robot = plant.robot

    def at(t, q, qd, p, x):
        ref = reference_sample(reference, t)
        nan = jnp.full_like(q, jnp.nan)
        qr, qdr, qddr = (ref.q, ref.qd, ref.qdd) if ref is not None else (nan, nan, nan)
        checks = controller.work_terms
        terms = list(checks(t, q, qd, ref, x)) if checks is not None else []
        work = jnp.stack([qd @ tau for tau in terms]) if terms else jnp.zeros((0,))
        return dict(
            P=ph.psi(robot, q).T @ p,
            q_ref=qr,
            qd_ref=qdr,
            qdd_ref=qddr,
            ee=end_effector_position(robot, q),
            ee_rotation=end_effector_rotation(robot, q),
            energy=ph.hamiltonian(robot, q, p),
            lyapunov=controller.lyapunov(q, p, ref, x),
            work_checks=work,
        )

    return jax.vmap(at)(t, q, qd, p, x)


_states_jit = compiled(run_states)


class AbstractRunBackend(abc.ABC):
    """Another implementation of a fixed-step run's states (the generated C:
    :data:`armctl.codegen.C_BACKEND`), passed to :func:`simulate` as ``backend=``."""

    @abc.abstractmethod
    def states(self, plant, controller, reference, q0, qd0, *, t1: float, dt: float,
               mode: str, rate: float, substeps: int, solver: str, save_every: int,
               x_c0) -> dict[str, Any]:  # fmt: skip
        """What :func:`run_states` computes: t, q, qd, p, u, u_applied, x_c, power."""


def _backend(backend: Any) -> AbstractRunBackend:
    if isinstance(backend, AbstractRunBackend):
        return backend
    if backend == "c":
        raise InputError(
            "simulate: a backend is an object: pass backend=armctl.codegen.C_BACKEND for the "
            "generated C"
        )
    raise InputError(
        f"simulate: backend must be 'jax' or an armctl.sim.AbstractRunBackend, got {backend!r}"
    )


_derived_jit = compiled(_derived)


@eqx.filter_jit
def _simulate_core(
    plant, controller, reference, q0, qd0, x_c0, cfg: SimConfig, unrolled: bool = False
):
    """Everything a Trajectory holds (the states and their derived quantities), one trace."""
    out = run_states(plant, controller, reference, q0, qd0, x_c0, cfg, unrolled)
    der = _derived(
        plant, controller, reference, out["t"], out["q"], out["qd"], out["p"], out["x_c"]
    )
    return {**out, **der}


def _first_bad(robot, q, qd, margin: float) -> int | None:
    q, qd = np.asarray(q), np.asarray(qd)
    lo, hi = np.asarray(robot.joint_limits).T
    bad = ~np.all(np.isfinite(q), axis=-1) | ~np.all(np.isfinite(qd), axis=-1)
    bad |= np.any((q < lo - margin) | (q > hi + margin), axis=-1)
    idx = np.flatnonzero(bad)
    return int(idx[0]) if idx.size else None


def simulate(
    plant: Plant,
    controller: AbstractController,
    reference,
    q0,
    qd0=None,
    *,
    t1: float,
    dt: float = 0.005,
    mode: Mode = "continuous",
    rate: float = 200.0,
    substeps: int = 4,
    solver: str = "dopri8",
    adaptive: bool = False,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    save_every: int = 1,
    x_c0=None,
    divergence_margin: float = 1.0,
    check_divergence: bool = True,
    backend: "str | AbstractRunBackend" = "jax",
    progress: Callable[[float], None] | None = None,
) -> Trajectory:
    """Run ``controller`` on ``plant`` tracking ``reference`` from (q0, qd0) for t1 seconds.

    **Arguments:**

    - ``plant``: the simulated :class:`Plant`; ``controller``: any
      :class:`~armctl.control.AbstractController`; ``reference``: a joint reference
      (or ``None`` for task-space controllers that hold their targets).
    - ``q0``, ``qd0``: initial joint positions (rad) and velocities (rad/s, default 0).
    - ``t1``: duration, s.  ``dt``: integrator step (continuous mode), s.
    - ``mode``: ``"continuous"`` or ``"sampled"`` (``rate`` Hz, ``substeps`` plant steps
      per sample).  ``solver``: a name from :data:`armctl.sim.SOLVERS`;
      ``adaptive=True`` uses error control (``rtol``, ``atol``) with ``dt`` as the
      largest step.  ``save_every``: keep every k-th step.
    - ``divergence_margin``: a run whose joints leave the limits by more than this
      (rad), or that produces NaN/Inf, raises :class:`~armctl.errors.SimulationDiverged`
      carrying the finite part of the run as ``err.partial``.
    - ``backend``: ``"jax"``, or an :class:`AbstractRunBackend` such as
      :data:`armctl.codegen.C_BACKEND` for a fixed-step RK4 run in generated C (equal to the
      JAX run to round-off).
    - ``progress``: ``progress(t)`` is called with the simulated time reached (s) about
      :data:`PROGRESS_REPORTS` times during a fixed-step run of at least
      :data:`PROGRESS_STEPS` steps (the numbers are those of a run without it).

    **Returns:** a :class:`Trajectory`.
    """
    n = plant.n
    q0 = jnp.asarray(q0, dtype=float)
    qd0 = jnp.zeros(n) if qd0 is None else jnp.asarray(qd0, dtype=float)
    for name, v in (("q0", q0), ("qd0", qd0)):
        if v.shape != (n,):
            raise InputError(f"{name} must have {n} entries (one per joint), got shape {v.shape}")
        if not bool(jnp.all(jnp.isfinite(v))):
            raise InputError(f"{name} contains NaN or Inf: {np.asarray(v).tolist()}")
    if controller.measurement is StateMeasurement and plant.sensors == "position":
        raise InputError(
            f"{controller.law} needs joint velocities, but the plant measures only positions "
            "(choose a controller without velocity measurements, e.g. saturated_pbc)"
        )
    if controller.state_size and x_c0 is None:
        x_c0 = controller.init()
    x_c0 = jnp.zeros(0) if x_c0 is None else jnp.asarray(x_c0, dtype=float)
    cfg = SimConfig(
        t1=float(t1),
        dt=float(dt),
        mode=mode,
        rate=float(rate),
        substeps=int(substeps),
        solver=solver,
        adaptive=bool(adaptive),
        rtol=float(rtol),
        atol=float(atol),
        save_every=int(save_every),
        divergence_margin=float(divergence_margin),
    )
    if progress is not None and backend == "jax" and _report_every(cfg):
        cfg = dataclasses.replace(cfg, report_every=_report_every(cfg))
    if backend == "jax":
        _SINK[0] = progress if cfg.report_every else None
        try:
            out = _states_jit(plant, controller, reference, q0, qd0, x_c0, cfg)
        finally:
            _SINK[0] = None
    else:
        if adaptive:
            raise InputError(f"simulate: backend '{backend}' runs fixed steps only")
        out = _backend(backend).states(
            plant, controller, reference, q0, qd0, t1=cfg.t1, dt=cfg.dt, mode=mode,
            rate=cfg.rate, substeps=cfg.substeps, solver=solver, save_every=cfg.save_every,
            x_c0=x_c0,
        )  # fmt: skip
    bad = (
        _first_bad(plant.robot, out["q"], out["qd"], divergence_margin)
        if check_divergence
        else None
    )
    traj = Trajectory(
        **out,
        diverged_at=jnp.asarray(np.nan if bad is None else float(out["t"][bad])),
        robot=plant.robot.name,
        law=controller.law,
        mode=mode,
        derive=functools.partial(_derived_jit, plant, controller, reference),
    )
    if bad is not None:
        partial = traj.slice(max(bad, 1))
        raise SimulationDiverged(
            f"the run diverged at t = {float(out['t'][bad]):.4g} s "
            f"(NaN/Inf or a joint more than {divergence_margin} rad, or m, beyond its limits); "
            + ("1 sample up to then is kept" if bad <= 1 else f"{bad} samples up to then are kept"),
            partial=partial,
        )
    return traj
