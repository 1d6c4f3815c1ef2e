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

from typing import Literal

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .. import hamiltonian as ph
from ..control._base import AbstractController, reset_times
from ..control._measurement import StateMeasurement
from ..errors import InputError, SimulationDiverged
from ..robots._dynamics import end_effector_position, end_effector_rotation
from ._plant import Plant
from ._solvers import ADAPTIVE, get_solver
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


def fixed_step_scan(
    term, solver, t0: float, dt: float, nsteps: int, y0, args=None, save_every: int = 1
):
    """Integrate ``nsteps`` fixed steps with a diffrax solver's own ``step``, in one ``lax.scan``.

    For fixed steps this avoids ``diffeqsolve``'s adaptive while-loop, checkpointing
    and dense-output machinery: one step is traced once and XLA fuses it.  Returns the
    states after every ``save_every``-th step (shape (nsteps // save_every, ...)).
    """
    state = solver.init(term, t0, t0 + dt, y0, args)

    def one(carry, k):
        y, st = carry
        t = t0 + k * dt
        y1, _, _, st1, _ = solver.step(term, t, t + dt, y, args, st, made_jump=False)
        return (y1, st1), None

    def block(carry, j):
        ks = j * save_every + jnp.arange(save_every, dtype=float)
        carry, _ = jax.lax.scan(one, carry, ks)
        return carry, carry[0]

    nblocks = nsteps // save_every
    (y, _), ys = jax.lax.scan(block, (y0, state), jnp.arange(nblocks, dtype=float))
    return y, ys


def _reference_sample(reference, t):
    return None if reference is None else reference.sample(t)


def _control(plant: Plant, controller: AbstractController, reference, t, q, p, x_c):
    meas = plant.measure(controller.measurement, q, p)
    return controller(t, meas, _reference_sample(reference, t), x_c)


def _segments(t1: float, resets: tuple[float, ...]) -> list[tuple[float, float]]:
    edges = [0.0] + [r for r in resets if 0.0 < r < t1] + [t1]
    return list(zip(edges[:-1], edges[1:]))


def _run_continuous(plant, controller, reference, y0, cfg: SimConfig):
    solver = get_solver(cfg.solver)
    if cfg.adaptive:
        ctrl = diffrax.PIDController(rtol=cfg.rtol, atol=cfg.atol, dtmax=cfg.dt)
    else:
        ctrl = diffrax.ConstantStepSize()

    def rhs(t, y, args):
        q, p, x_c = y
        u, x_c_dot = _control(plant, controller, reference, t, q, p, x_c)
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
            y_end, ys = fixed_step_scan(
                term, solver, a, cfg.dt, nsteps, y, save_every=cfg.save_every
            )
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
    return t, q, p, x, None


def _run_sampled(plant, controller, reference, y0, cfg: SimConfig):
    Ts = 1.0 / cfg.rate
    K = int(round(cfg.t1 / Ts))
    resets = np.zeros(K + 1, dtype=bool)
    for r in reset_times(controller, reference):
        k = int(round(r / Ts))
        if 0 < k <= K:
            resets[k] = True
    solver = get_solver(cfg.solver)
    h = Ts / cfg.substeps

    def plant_rhs(t, y, u):
        q, p = y
        return plant.dynamics(q, p, u)

    term = diffrax.ODETerm(plant_rhs)

    def step(carry, inp):
        q, p, x_c = carry
        k, reset = inp
        t = k * Ts
        x_c = jnp.where(reset, jnp.zeros_like(x_c), x_c)
        u, x_c_dot = _control(plant, controller, reference, t, q, p, x_c)
        (q1, p1), _ = fixed_step_scan(term, solver, t, h, cfg.substeps, (q, p), args=u)
        return (q1, p1, x_c + Ts * x_c_dot), (q, p, x_c, u)

    ks = jnp.arange(K + 1, dtype=float)
    _, (q, p, x, u) = jax.lax.scan(step, y0, (ks, jnp.asarray(resets)))
    t = ks * Ts
    sl = slice(None, None, cfg.save_every)
    return t[sl], q[sl], p[sl], x[sl], u[sl]


def _post(plant, controller, reference, t, q, p, x, u_held, cfg):
    """Everything a Trajectory holds, evaluated along the saved states (vmapped)."""
    robot = plant.robot

    def at(t, q, p, x):
        u, _ = _control(plant, controller, reference, t, q, p, x)
        ref = _reference_sample(reference, t)
        qd = plant.velocity(q, p)
        nan = jnp.full_like(q, jnp.nan)
        qr, qdr, qddr = (ref.q, ref.qd, ref.qdd) if ref is not None else (nan, nan, nan)
        lyap = controller.lyapunov(q, p, ref, x)
        checks = getattr(controller, "work_terms", None)
        terms = list(checks(t, q, qd, ref, x)) if checks is not None else []
        work = jnp.stack([qd @ tau for tau in terms]) if terms else jnp.zeros((0,))
        return dict(
            u=u,
            qd=qd,
            P=ph.psi(robot, q).T @ p,
            q_ref=qr,
            qd_ref=qdr,
            qdd_ref=qddr,
            ee=end_effector_position(robot, q),
            ee_rotation=end_effector_rotation(robot, q),
            energy=ph.hamiltonian(robot, q, p),
            lyapunov=lyap,
            work=work,
        )

    out = jax.vmap(at)(t, q, p, x)
    u = out["u"] if u_held is None else u_held
    u_applied = jax.vmap(plant.applied_torque)(u)
    return dict(
        t=t,
        q=q,
        qd=out["qd"],
        p=p,
        P=out["P"],
        u=u,
        u_applied=u_applied,
        x_c=x,
        q_ref=out["q_ref"],
        qd_ref=out["qd_ref"],
        qdd_ref=out["qdd_ref"],
        ee=out["ee"],
        ee_rotation=out["ee_rotation"],
        energy=out["energy"],
        lyapunov=out["lyapunov"],
        power=jnp.sum(out["qd"] * u_applied, axis=-1),
        work_checks=out["work"],
    )


@eqx.filter_jit
def _simulate_core(plant, controller, reference, q0, qd0, x_c0, cfg: SimConfig):
    p0 = plant.robot.mass_matrix(q0) @ qd0
    y0 = (q0, p0, x_c0)
    run = _run_continuous if cfg.mode == "continuous" else _run_sampled
    t, q, p, x, u = run(plant, controller, reference, y0, cfg)
    return _post(plant, controller, reference, t, q, p, x, u, cfg)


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
    out = _simulate_core(plant, controller, reference, q0, qd0, x_c0, cfg)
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
    )
    if bad is not None:
        partial = traj.slice(max(bad, 1))
        raise SimulationDiverged(
            f"the run diverged at t = {float(out['t'][bad]):.4g} s "
            f"(NaN/Inf or a joint more than {divergence_margin} rad beyond its limits); "
            f"{bad} samples up to then are kept",
            partial=partial,
        )
    return traj
