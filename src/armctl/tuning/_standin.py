"""A batched stand-in of an experiment scenario's real-time loop, for tuning.

An experiment scenario (``[simulation] mode = "experiment"``) runs through
:func:`armctl.hardware.run_loop` against :class:`armctl.hardware.SimulatedPeraBackend`: one
Python iteration per 5 ms period, so it cannot be batched.  :func:`run_standin` runs the
*same* sampled-data closed loop as one pure ``lax.scan`` over the periods, which ``vmap``s
over gain sets (and takes the plant as an argument, so a family of plants reuses one
compiled run).  Per period k (t_k = k T_s, as the loop)::

    counts_enc = round(((q_arm_true + offset) A^T) / r)      # SimulatedPeraBackend.read
    q_arm      = (counts_enc r) A^-T                           # Reading.q
    (safety checks: end stops, encoder jump, frozen encoder -- SafetyLayer.sensors/check/
     watch_torque; any of them latching ends the "run" mode: the candidate is infeasible)
    x_c        = 0 at the reference's phase switches          # run_loop's resets
    u, x_c, c  = RunningPeriod(...)(...)                       # the loop's fused period
    c          = clip(c, -limit, limit)                        # SafetyLayer.saturate (3.12)
    (q, p)     = PlantPeriod(...)(..., c)                      # the backend's ZOH period:
                                                               # counts -> torque, substeps

The pieces that hold the physics, the control law and the safety checks
(:class:`~armctl.hardware.RunningPeriod`, :class:`~armctl.hardware.PlantPeriod` and the
checks of :mod:`armctl.hardware.checks`) are the ones the loop and the simulated backend
call, here with ``jax.numpy`` as the array module.  The encoder maps have entries 0, +-1,
+-0.5 only, so those products and sums are exact and the encoder counts agree bit for bit
as long as the true state does;
``tests/tuning/test_experiment_tuning.py`` checks counts and angles against ``run_loop``.

Not reproduced (refused or outside a feasible candidate): encoder noise (``[hardware]
noise > 0`` is refused: its random stream is drawn per read), deadline misses and the
watchdog (simulated time has none), and what happens *after* a fault latches (the loop
holds the arm; the stand-in only records the first faulted period and the candidate is
infeasible).
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..control import AbstractController
from ..errors import ScenarioError
from ..hardware import ActuationChain, RunningPeriod
from ..references import AbstractJointReference
from ..scenario import Scenario, Setup
from ..sim import Plant


class StandIn(eqx.Module):
    """Everything the batched loop needs, taken from the scenario's backend and safety layer.

    An ``equinox.Module``: its arrays are traced, its static fields hashed, so every stand-in
    of the same structure (same scenario layout, duration and batch size) shares one
    compiled run.  ``plant`` is the backend's plant (the nominal member of a family),
    ``period`` the loop's fused period as the safety layer builds it
    (:meth:`armctl.hardware.SafetyLayer.running_period`) with the scenario's law in it; each
    candidate's law takes that law's place.
    """

    plant: Plant
    period: RunningPeriod  # the loop's fused period, the scenario's law in it
    reference: AbstractJointReference
    chain: ActuationChain
    joint_offset: np.ndarray  # q_model = q_arm[index] + joint_offset
    q_arm0: np.ndarray  # rigid arm joints' angles (chain order)
    encoder_offset: np.ndarray  # the start-up offset, arm joints, rad
    angle_map: np.ndarray
    inv_angle_map_T: np.ndarray
    resolution: np.ndarray
    limits: np.ndarray
    stops_lo: np.ndarray  # end stops minus the tolerance
    stops_hi: np.ndarray
    read_by: np.ndarray  # (motor, joint) bool
    controlled: np.ndarray  # arm joints the model drives
    frozen_torque: np.ndarray
    t: np.ndarray  # (K,) the loop's controller times k T_s
    resets: np.ndarray  # (K,) bool: x_c = 0 before period k
    q0: np.ndarray
    qd0: np.ndarray
    index: tuple[int, ...] = eqx.field(static=True)  # model joint i is arm joint index[i]
    max_step: float = eqx.field(static=True)
    frozen_periods: int = eqx.field(static=True)
    Ts: float = eqx.field(static=True)
    solver: str = eqx.field(static=True)
    substeps: int = eqx.field(static=True)

    @property
    def K(self) -> int:
        return int(self.t.shape[0])


def check_standin(scn: Scenario) -> None:
    """Refuse, with one line, an experiment scenario the stand-in does not reproduce."""
    where = scn.path.name if scn.path else scn.name
    if scn.data["hardware"]["noise"]:
        raise ScenarioError(
            f"{where}: tune: encoder noise ([hardware] noise > 0) is not reproduced by the "
            "batched stand-in of the loop; tune with noise = 0"
        )


def standin_from_experiment(scn: Scenario, setup: Setup) -> StandIn:
    """The stand-in of an experiment scenario (same backend and safety layer settings)."""
    from ..control import reset_times
    from ..hardware import default_offset_band, startup_offset
    from ..scenario.parts import build_backend

    check_standin(scn)
    sim = scn.data["simulation"]
    backend, safety = build_backend(scn, setup)
    # SimulatedPeraBackend.start's offset, drawn the same way from the same key
    if backend.fixed_offset is not None:
        offset = np.asarray(backend.fixed_offset, dtype=float)
    elif backend.key is not None:
        _, sub = jax.random.split(backend.key)
        offset = np.asarray(startup_offset(sub, default_offset_band(backend.chain.joints)))
    else:
        offset = np.zeros(len(backend.chain.joints))
    rate = float(sim["rate"])
    Ts = 1.0 / rate
    K = int(round(float(sim["duration"]) / Ts))
    resets = np.zeros(K, dtype=bool)
    for r in reset_times(setup.controller, setup.reference):
        k = int(round(r / Ts))
        if 0 <= k < K:
            resets[k] = True
    return StandIn(
        plant=backend.plant,
        period=safety.running_period(setup.controller, setup.reference),
        reference=setup.reference,
        chain=backend.chain,
        index=tuple(int(i) for i in backend.jmap.index),
        joint_offset=np.asarray(backend.jmap.offset, dtype=float),
        q_arm0=np.asarray(backend.q_arm0, dtype=float),
        encoder_offset=offset,
        angle_map=np.asarray(backend.chain.angle_map, dtype=float),
        inv_angle_map_T=np.linalg.inv(np.asarray(backend.chain.angle_map)).T,
        resolution=np.asarray(backend.encoders.resolution, dtype=float),
        limits=np.asarray(safety.limits, dtype=float),
        stops_lo=np.asarray(safety.stops[:, 0] - safety.tol, dtype=float),
        stops_hi=np.asarray(safety.stops[:, 1] + safety.tol, dtype=float),
        max_step=float(safety.max_step),
        read_by=np.asarray(safety.read_by, dtype=bool),
        controlled=np.asarray(safety.controlled, dtype=bool),
        frozen_periods=int(safety.frozen_periods),
        frozen_torque=np.asarray(safety.frozen_torque, dtype=float),
        Ts=Ts,
        t=np.array([k * Ts for k in range(K)]),  # as run_loop: t = k * Ts
        resets=resets,
        solver=str(sim["solver"]),
        substeps=int(sim["substeps"]),
        q0=np.asarray(setup.q0, dtype=float),
        qd0=np.asarray(setup.qd0, dtype=float),
    )


def _run_one(si: StandIn, controller: AbstractController, plant: Plant):
    """One run of the loop as a scan; returns per-period histories (see :func:`run_standin`)."""
    from ..hardware import PlantPeriod, checks

    idx = jnp.asarray(si.index)
    A_T = jnp.asarray(si.angle_map.T)
    inv_T = jnp.asarray(si.inv_angle_map_T)
    res = jnp.asarray(si.resolution)
    lim = jnp.asarray(si.limits)
    q_arm0 = jnp.asarray(si.q_arm0)
    joff = jnp.asarray(si.joint_offset)
    enc_off = jnp.asarray(si.encoder_offset)
    read_by = jnp.asarray(si.read_by)
    controlled = jnp.asarray(si.controlled)
    nj = si.q_arm0.size
    n = len(si.index)
    Ts = np.float64(si.Ts)
    period = eqx.tree_at(lambda r: r.controller, si.period, controller)
    plant_period = PlantPeriod(  # as SimulatedPeraBackend.plant_period builds it
        plant=plant,
        chain=si.chain,
        Ts=jnp.asarray(si.Ts),
        index=si.index,
        solver=si.solver,
        substeps=si.substeps,
    )

    def read(q):
        true_arm = q_arm0.at[idx].set(q - joff)  # JointMap.to_arm
        counts = checks.encoder_counts(jnp, true_arm, enc_off, A_T, res)
        return counts, checks.angles_from_counts(counts, res, inv_T)  # Reading.q

    q0 = jnp.asarray(si.q0)
    p0 = plant.robot.mass_matrix(q0) @ jnp.asarray(si.qd0)
    c0, qa0 = read(q0)
    x_c0 = jnp.asarray(controller.init(), dtype=float).reshape(-1)
    m = x_c0.shape[0]
    init = (
        q0,
        p0,
        qa0,  # q_prev of the velocity estimate (the first period uses its own reading)
        x_c0,
        c0,  # counts_last
        qa0,  # q_last
        jnp.zeros(nj, dtype=jnp.int32),  # still
        jnp.full(nj, jnp.inf),
        jnp.full(nj, -jnp.inf),
    )

    def step(carry, inp):
        q, p, q_prev, x_c, c_last, q_last, still, tau_lo, tau_hi = carry
        k, tk, reset = inp
        counts, q_arm = read(q)
        first = k == 0
        # SafetyLayer.sensors (periods k >= 1): jump, frozen-encoder bookkeeping
        jump = ~first & jnp.any(checks.encoder_jumps(jnp, q_arm, q_last, si.max_step))
        still = jnp.where(first, still, checks.still_periods(jnp, counts, c_last, read_by, still))
        bad_read = ~jnp.all(jnp.isfinite(counts))
        # SafetyLayer.check: end stops
        stop = jnp.any(checks.outside(q_arm, si.stops_lo, si.stops_hi))
        x_c = jnp.where(reset, jnp.zeros_like(x_c), x_c)
        prev = jnp.where(first, q_arm, q_prev)
        out = period(tk, q_arm, prev, x_c, qa0, Ts)
        u, x_next, raw = out[:n], out[n : n + m], out[n + m :]
        nonfinite = ~jnp.all(jnp.isfinite(out))
        cmd, _ = checks.saturate_counts(jnp, raw, lim)
        # SafetyLayer.watch_torque
        tau = jnp.zeros(nj).at[idx].set(u)
        tau_lo, tau_hi = checks.torque_band(jnp, still, tau, tau_lo, tau_hi)
        frozen = jnp.any(
            checks.frozen_joints(
                controlled, still, si.frozen_periods, tau_lo, tau_hi, si.frozen_torque
            )
        )
        fault = jump | bad_read | stop | nonfinite | frozen
        q1, p1 = plant_period(tk, q, p, cmd)
        q_model = q_arm[idx] + joff  # JointMap.to_model
        carry = (q1, p1, q_arm, x_next, counts, q_arm, still, tau_lo, tau_hi)
        return carry, (q_model, q_arm, counts, cmd, u, x_next, fault, q)

    ks = jnp.arange(si.t.shape[0])
    _, (q_meas, q_arm, enc, cmd, u, x_c, fault, q_true) = jax.lax.scan(
        step, init, (ks, jnp.asarray(si.t), jnp.asarray(si.resets))
    )
    return {
        "q": q_meas,
        "q_arm": q_arm,
        "encoder_counts": enc,
        "counts": cmd,
        "u": u,
        "x_c": x_c,
        "fault": fault,
        "q_true": q_true,
    }


@eqx.filter_jit
def _batched(si: StandIn, controllers, plant):
    return eqx.filter_vmap(lambda c: _run_one(si, c, plant))(controllers)


def run_standin(si: StandIn, controllers, plant: Plant | None = None) -> dict[str, np.ndarray]:
    """Run the stand-in for stacked ``controllers`` (leading axis B, :func:`armctl.sim.stack`)
    on ``plant`` (default the backend's).  Returns NumPy arrays with leading axis B:
    ``q`` (K, n) measured model angles, ``q_arm`` (K, arm joints) measured arm angles,
    ``encoder_counts`` (K, motors), ``counts`` (K,
    motors) the commands written, ``u`` (K, n), ``x_c`` (K, m) after each period's update,
    ``fault`` (K,) a safety fault in that period, ``q_true`` (K, n) the true angles at the
    period's start; and ``t`` (K,).
    """
    out = _batched(si, controllers, si.plant if plant is None else plant)
    res = {k: np.asarray(v) for k, v in out.items()}
    res["t"] = np.asarray(si.t)
    return res


def backend_plant(plant: Plant) -> Plant:
    """``plant`` as the simulated backend integrates it: no torque saturation in the plant
    (the boards saturate, in counts) and position sensors (``build_backend``)."""
    return Plant(
        robot=plant.robot,
        viscous=plant.viscous,
        coulomb=plant.coulomb,
        coulomb_velocity=plant.coulomb_velocity,
        saturate=False,
        sensors="position",
    )


def reference_q(si: StandIn) -> np.ndarray:
    """q_d at the loop's times (K, n), as ``LoopResult.trajectory`` samples it."""
    return np.asarray(jax.vmap(lambda t: si.reference.sample(t).q)(jnp.asarray(si.t)))


def loop_result(si: StandIn, out: dict, i: int, law: str = ""):
    """Member ``i`` of a stand-in run as a :class:`armctl.hardware.LoopResult` (timing
    rows NaN/zero: simulated time), so ``.trajectory(...)`` and ``table_5_1`` apply."""
    from ..hardware import LoopResult

    K = si.K
    return LoopResult(
        t=np.asarray(si.t),
        q=out["q"][i],
        q_arm=out["q_arm"][i],
        u=out["u"][i],
        counts=out["counts"][i],
        x_c=out["x_c"][i],
        period=np.full(K, np.nan),
        compute=np.zeros(K),
        missed=np.zeros(K, dtype=bool),
        faults=[],
        mode="run" if not out["fault"][i].any() else "hold",
        rate=1.0 / si.Ts,
        realtime=False,
        law=law,
    )


@eqx.filter_jit
def _step_radius(controllers, plant: Plant, reference, Ts):
    from ..sim import closed_loop_control

    ref = reference.sample(0.0)
    q = ref.q
    p = plant.robot.mass_matrix(q) @ ref.qd

    def one(c):
        if c.state_size == 0:
            return jnp.zeros(())
        x0 = jnp.zeros(c.state_size)
        J = jax.jacfwd(lambda x: closed_loop_control(plant, c, reference, 0.0, q, p, x)[1])(x0)
        return jnp.max(jnp.abs(jnp.linalg.eigvals(jnp.eye(x0.size) + Ts * J)))

    return eqx.filter_vmap(one)(controllers)


def state_step_radius(si: StandIn, controllers) -> np.ndarray:
    """The spectral radius of the loop's Euler step of the controller state,
    ``x_c <- x_c + T_s x_c_dot``, linearised in x_c at the reference (q = q_d(0),
    qd = qd_d(0), x_c = 0), for stacked ``controllers`` (leading axis B).  At 1 or more the
    sampled x_c does not decay: it flips sign every period until a saturation stops it
    (docs/hardware.md, "q3 cannot be stabilised by damping", gives the factor of the
    saturated PBC per joint).  Zeros for a law without a state."""
    out = _step_radius(controllers, si.plant, si.reference, jnp.asarray(si.Ts))
    return np.asarray(out, dtype=float)
