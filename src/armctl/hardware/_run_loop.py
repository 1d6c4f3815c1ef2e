"""The real-time loop: a controller at a fixed rate against a backend.

Per period k (scheduled start ``t0 + k Ts``)::

    reading = backend.read()                      # encoder counts -> joint angles
    reading = safety.sensors(t_k, reading)        # dropout, overflow, jump, frozen
    safety.check(t_k, reading)                    # end stops
    u, x_c, counts = run_period(t_k, reading.q, x_c)   # ONE compiled call, see below
    backend.write(counts)                         # saturated counts, held joints, gripper

Period 0 uses the reading ``backend.start()`` returned, after the same sensor checks
(:meth:`SafetyLayer.check_start`: the loop does not start on a reading that fails them).
``run_period`` (:meth:`SafetyLayer.compile_running`) builds the measurement the controller
declares (q on the model's joints, plus the backward-difference velocity for controllers
that ask for it), calls ``controller(t_k, measurement, reference.sample(t_k), x_c)``, takes
the Euler step ``x_c + Ts x_c_dot`` (x_c = 0 at the reference's phase switches), puts the
hold law on the other joints and the gripper command, and maps torques to counts; only the
saturation and its fault log run in NumPy.  After a fault, :meth:`SafetyLayer.command`
(the hold law) replaces it.

``realtime=True`` sleeps until the next period (``time.perf_counter``, with a short spin
before the deadline) and records the measured period, jitter and deadline misses (a
period's work that ends after the next period's scheduled start); the safety layer's
watchdog sees every miss.  ``realtime=False`` runs the same code as fast as it goes
(simulated backends only): the controller's time is always ``k Ts``.
"""

import dataclasses
import gc
import time

import numpy as np

from ..control import reset_times
from ..errors import InputError, SafetyStop
from ._interface import AbstractBackend, SensorDropout, joint_map
from ._safety import Fault, SafetyLayer


@dataclasses.dataclass
class LoopResult:
    """What a run of the loop recorded, one row per period.

    ``t``: controller time k Ts; ``q``: measured model joint angles; ``q_arm``: measured arm
    angles (chain order); ``u``: controller torques (NaN once it no longer runs);
    ``counts``: the commands written; ``x_c``; ``period``: measured wall-clock time between
    period starts (NaN in the first row); ``compute``: read-to-write time; ``missed``: deadline
    missed; ``faults``: the safety layer's log; ``mode``: its final mode; ``interrupted``:
    stopped by Ctrl-C (the arrays hold the periods that finished; the arm was stopped).
    """

    t: np.ndarray
    q: np.ndarray
    q_arm: np.ndarray
    u: np.ndarray
    counts: np.ndarray
    x_c: np.ndarray
    period: np.ndarray
    compute: np.ndarray
    missed: np.ndarray
    faults: list[Fault]
    mode: str
    rate: float
    realtime: bool
    law: str = ""
    interrupted: bool = False

    def trajectory(self, robot, reference, chain):
        """The run as a :class:`~armctl.sim.Trajectory` of what was *measured*.

        ``q``: the measured model joint angles (encoders, start-up offset included);
        ``q_ref`` etc. from ``reference``; ``u``: the controller's torques; ``u_applied``:
        the torques the written counts give by the inverse chain (saturation included);
        velocities, momenta, energies and the Lyapunov function are NaN (not measured);
        ``ee`` by forward kinematics of the measured q.  ``robot`` is the controller's
        model, ``chain`` the backend's.
        """
        import jax
        import jax.numpy as jnp

        from ..robots import end_effector_position, end_effector_rotation
        from ..sim import Trajectory
        from ._interface import joint_map

        jmap = joint_map(robot, chain)
        t = jnp.asarray(self.t)
        k, n = self.q.shape
        nan = jnp.full((k, n), jnp.nan)
        if reference is not None:
            ref = jax.vmap(reference.sample)(t)
            q_ref, qd_ref, qdd_ref = ref.q, ref.qd, ref.qdd
        else:
            q_ref = qd_ref = qdd_ref = nan
        tau = jax.vmap(chain.torque_from_counts)(jnp.asarray(self.counts))
        u_applied = tau[:, jnp.asarray(jmap.index)]
        q = jnp.asarray(self.q)
        ee = jax.vmap(lambda x: end_effector_position(robot, x))(q)
        rot = jax.vmap(lambda x: end_effector_rotation(robot, x))(q)
        return Trajectory(
            t=t,
            q=q,
            qd=nan,
            p=nan,
            P=nan,
            u=jnp.asarray(self.u),
            u_applied=u_applied,
            x_c=jnp.asarray(self.x_c),
            q_ref=q_ref,
            qd_ref=qd_ref,
            qdd_ref=qdd_ref,
            ee=ee,
            ee_rotation=rot,
            energy=jnp.full(k, jnp.nan),
            lyapunov=jnp.full(k, jnp.nan),
            power=jnp.full(k, jnp.nan),
            work_checks=jnp.zeros((k, 0)),
            diverged_at=jnp.asarray(jnp.nan),
            robot=robot.name,
            law=str(self.law),
            mode="experiment",
        )

    def timing(self) -> dict[str, float]:
        """Period and jitter statistics (seconds) and deadline misses."""
        Ts = 1.0 / self.rate
        per = self.period[np.isfinite(self.period)]
        jit = per - Ts
        out = dict(
            periods=int(self.t.size),
            misses=int(self.missed.sum()),
            compute_mean=float(np.mean(self.compute)) if self.compute.size else np.nan,
            compute_max=float(np.max(self.compute)) if self.compute.size else np.nan,
        )
        if per.size:
            out.update(
                period_mean=float(per.mean()),
                jitter_std=float(jit.std()),
                jitter_p99=float(np.percentile(np.abs(jit), 99)),
                jitter_max=float(np.abs(jit).max()),
            )
        return out


def run_loop(
    backend: AbstractBackend,
    controller,
    reference,
    *,
    duration: float,
    rate: float = 200.0,
    realtime: bool | None = None,
    safety: SafetyLayer | None = None,
    robot=None,
    x_c0=None,
    spin: float = 5e-4,
    clock=time.perf_counter,
    sleep=time.sleep,
    compile_period=None,
    on_time=None,
) -> LoopResult:
    """Run ``controller`` (tracking ``reference``) on ``backend`` for ``duration`` seconds.

    ``robot``: the controller's model (default ``controller.robot``), which says which arm
    joints it drives.  ``safety``: default a :class:`SafetyLayer` with the thesis's
    settings and the model's gravity in the hold law.  ``realtime``: default ``True``
    for a real backend and ``False`` for a simulated one.  ``compile_period``: how the
    running period is built, ``compile_period(safety, controller, reference) -> run(t,
    q_arm, x_c)``
    returning ``(u, x_c_next, counts or None)`` (default
    :meth:`SafetyLayer.compile_running`, the JAX period; ``armctl.codegen.compiled_running``
    gives the generated C one).  ``on_time(t)``: called with the loop time reached (s)
    every tenth of a simulated second and at the end (a progress report).

    Raises :class:`~armctl.errors.SafetyStop` (after ``backend.stop()``, nothing written)
    when the start-up reading fails the sensor checks.
    """
    if not rate > 0 or not duration > 0:
        raise InputError("loop: rate and duration must be positive")
    if realtime is None:
        realtime = not backend.simulated
    if not realtime and not backend.simulated:
        raise InputError(
            "loop: a real arm runs in real time only (realtime=False is for simulation)"
        )
    backend_rate = rate if backend.hold_rate is None else backend.hold_rate
    if backend_rate != rate:
        raise InputError(
            f"loop: the backend holds commands at {backend_rate} Hz, the loop runs at {rate} Hz"
        )
    robot = controller.internal_model if robot is None else robot
    if robot is None:
        raise InputError("loop: pass robot= (the model whose joints the controller drives)")
    jmap = joint_map(robot, backend.chain)
    if safety is None:
        safety = SafetyLayer(backend.chain, jmap, rate=rate, robot=robot)
    Ts = 1.0 / float(rate)
    K = int(round(duration / Ts))
    report_every = max(1, int(round(0.1 / Ts)))  # periods per report: 0.1 s of loop time
    resets = {int(round(r / Ts)) for r in reset_times(controller, reference)}
    x_c = np.asarray(controller.init() if x_c0 is None else x_c0, dtype=float).reshape(-1)
    n, m = robot.n, x_c.shape[0]
    n_arm, n_mot = len(backend.chain.joints), len(backend.chain.motors)

    # preallocated history: no allocation in the loop beyond what numpy's ops make
    q_hist = np.full((K, n), np.nan)
    q_arm_hist = np.full((K, n_arm), np.nan)
    u_hist = np.full((K, n), np.nan)
    counts_hist = np.full((K, n_mot), np.nan)
    x_c_hist = np.full((K, m), np.nan)
    period = np.full(K, np.nan)
    compute = np.zeros(K)
    missed = np.zeros(K, dtype=bool)
    interrupted = False
    done = 0
    try:
        reading = backend.start()
    except SensorDropout as err:
        backend.stop()
        raise SafetyStop(
            f"hardware: no first reading ({err or 'sensor dropout'}): the arm was not started"
        ) from None
    try:
        reading = safety.check_start(reading)  # period 0 and the hold target: checked first
        # a law that reads non-model joints (5.47) specialises itself; others return self
        controller = controller.with_arm_reading(backend.chain, reading.q)
        safety.start(reading)
        make = SafetyLayer.compile_running if compile_period is None else compile_period
        run_period = make(safety, controller, reference)
        run_period(0.0, reading.q, x_c)  # compile before the clock starts
        safety.start(reading)  # forget the warm-up call's state
        if realtime:  # no garbage-collector pauses inside the timed loop
            gc.collect()
            gc.disable()
        t0 = clock()
        last_start = None
        for k in range(K):
            t = k * Ts
            if realtime:
                deadline = t0 + k * Ts
                while (now := clock()) < deadline - spin:
                    sleep(max(deadline - spin - now, 0.0))
                while (now := clock()) < deadline:
                    pass
                start = now
                if last_start is not None:
                    period[k] = start - last_start
                last_start = start
            else:
                start = clock()
            if k:
                try:
                    reading = safety.sensors(t, backend.read())
                except SensorDropout as err:
                    reading = safety.dropout(t, str(err) or "no reading")
            safety.check(t, reading)
            if k in resets:
                x_c = np.zeros_like(x_c)
            counts = None
            if safety.running:
                u, x_next, counts = run_period(t, reading.q, x_c)
                if counts is None:
                    safety.latch(
                        t,
                        "hold",
                        "controller_nan",
                        f"non-finite controller output u = {np.array2string(u, precision=3)}: "
                        "holding the arm",
                    )
                else:
                    u_hist[k], x_c = u, x_next
                    tau = np.zeros(n_arm)
                    tau[list(jmap.index)] = u
                    safety.watch_torque(t, tau)
            if counts is None:
                counts = safety.command(t, reading, None)
            backend.write(counts)
            end = clock()
            compute[k] = end - start
            if realtime:
                late = end - (t0 + (k + 1) * Ts)
                missed[k] = late > 0
                safety.deadline(
                    t, bool(missed[k]), f"period {k} ended {late * 1e3:.2f} ms after its deadline"
                )
            q_arm_hist[k] = reading.q
            q_hist[k] = jmap.to_model(reading.q)
            counts_hist[k] = counts
            x_c_hist[k] = x_c
            done = k + 1
            if on_time is not None and (done % report_every == 0 or done == K):
                on_time(done * Ts)
    except KeyboardInterrupt:  # Ctrl-C: stop the arm, keep every finished period
        interrupted = True
    finally:
        gc.enable()
        backend.stop()
    if interrupted:
        safety.log(done * Ts, "interrupted", f"stopped by the user after {done} of {K} periods")
    return LoopResult(
        t=np.arange(done) * Ts,
        q=q_hist[:done],
        q_arm=q_arm_hist[:done],
        u=u_hist[:done],
        counts=counts_hist[:done],
        x_c=x_c_hist[:done],
        period=period[:done],
        compute=compute[:done],
        missed=missed[:done],
        faults=list(safety.faults),
        mode=safety.mode,
        rate=float(rate),
        realtime=bool(realtime),
        law=str(controller.law),
        interrupted=interrupted,
    )
