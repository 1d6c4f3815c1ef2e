"""The drawing run: a sampled-data loop with the marker against the canvas.

One ``lax.scan`` over the controller's sampling periods (200 Hz, as the PERA's board).  At
each sample k, t = k T_s:

1. the canvas contact at the sampled state gives the sensor readings: the wrist force
   sensors (counts, :class:`~armctl.hardware.WristForceSensors` of the torques of
   :class:`~armctl.drawing._wrist.WristModel`) and the marker's axial force (a load cell
   in the holder, for the force mode only);
2. the method updates its state and changes the joint reference:
   ``plain`` leaves q_d alone; ``heuristic`` lowers q_d1 by c (5.28)/(5.48); ``force``
   moves the Cartesian reference along the canvas normal (:mod:`armctl.drawing._force`);
   the changed reference is clipped to the joint limits (the arm's end stops);
   ``inverse_free`` moves the set depth of its normal impedance by the same regulator;
3. the controller (any position-measured law, the thesis's saturated PBC) computes u from
   the encoder angles (plus an optional calibration offset) and the changed reference
   (q_d, qd_d, qdd_d; the feed-forward u_d follows the reference it is given);
   ``inverse_free`` replaces it by the task-space law of
   :mod:`armctl.drawing._inverse_free` (encoder angles and joint velocities, no joint
   reference), which carries the curve's arc length as its state;
4. u is held (zero-order hold) while the plant, with the contact torque
   ``J^T F`` added at every solver stage (:func:`armctl.contact.contact_dynamics`), is
   integrated over the period with ``substeps`` fixed steps of ``solver``
   (:func:`armctl.sim.hold_step_work`, as the sampled mode of ``simulate``), together
   with the work of the plant's friction and of the canvas over the hold;
5. the controller state advances by forward Euler, x_c + T_s x_c_dot;
6. the energy record's samples: the arm's energy H(q, p), the held work
   ``tau_j . (q_k+1 - q_k)`` of each torque term (:data:`LOOP_TERMS`), the gyroscopic
   term's hold bound (:func:`armctl.sim.workless_bound`) and the change of the storage
   that the set depth's regulator makes (:func:`armctl.drawing.energy_of`).

Everything that selects a method or places the canvas is an array, so all methods and
canvas offsets for one robot and reference share one compilation.
"""

from dataclasses import dataclass

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float, Int

from ..contact import Canvas, MarkerHolder, contact_torque, tool_contact
from ..control import AbstractController, PositionMeasurement, StateMeasurement
from ..errors import InputError, SimulationDiverged
from ..hardware import WristForceSensors
from ..references import AbstractJointReference, JointSample
from ..sim import Plant, control_step, get_solver, hold_step_work
from ._force import ForceControlParams, ForceState, force_step, normal_displacement
from ._heuristics import HeuristicParams, HeuristicState, heuristic_step
from ._inverse_free import (
    POINT_TERMS,
    TERM_ROLES,
    TERMS,
    InverseFreeParams,
    initial_state,
    inverse_free_law,
    normal_potential,
)
from ._wrist import WristModel

#: The drawing methods, in the order of their integer code.
METHODS: tuple[str, ...] = ("plain", "heuristic", "force", "inverse_free")
#: The methods that need no joint reference (no inverse kinematics).
INVERSE_FREE_METHODS: tuple[str, ...] = ("inverse_free",)
#: The terms whose work over each hold a drawing run records (``term_work``): the
#: inverse-free law's torques (:data:`armctl.drawing.TERMS`) and its passive form's
#: virtual point (:data:`armctl.drawing.POINT_TERMS`), the joint-reference methods'
#: controller as one term, and what the actuators' saturation takes off the command.
LOOP_TERMS: tuple[str, ...] = (*TERMS, *POINT_TERMS, "reference_law", "saturation")
#: Each recorded term's role in the storage balance (:data:`armctl.sim.ENERGY_ROLES`).
LOOP_ROLES: dict[str, str] = {
    **TERM_ROLES,
    "point_potential": "conservative",
    "point_damping": "damping",
    "reference_law": "supply",
    "saturation": "supply",
}


def method_code(name: str) -> int:
    """The integer code of a method name (``plain``, ``heuristic``, ``force``,
    ``inverse_free``)."""
    from ..errors import unknown

    if name not in METHODS:
        raise unknown("drawing method", name, METHODS)
    return METHODS.index(name)


def _f(x):
    return jnp.asarray(x, dtype=float)


class DrawingSetup(eqx.Module):
    """Everything one drawing run needs.

    - ``plant``, ``controller`` (a law of :mod:`armctl.control`), ``reference`` (a joint
      reference with ``sample(t)``), ``q0`` (start; the run starts on the reference with
      its velocity, as the thesis's set-point phase left the arm; ``qd0`` overrides that
      velocity, rad/s);
    - ``canvas``, ``marker``; ``sensors`` and ``wrist`` (the wrist force sensors);
    - ``method``: 0 plain, 1 heuristic, 2 force, 3 inverse_free (an array: :data:`METHODS`);
    - ``heuristic``, ``force``, ``inverse_free``: the methods' settings (the last, with its
      curve field, is needed for method 3 only);
    - ``encoder_offset`` (n,): what the encoders add to the true angles, rad (the
      start-up calibration error of section 3.7.2);
    - ``duration`` (s), ``rate`` (Hz), ``substeps``, ``solver``: the sampled-data loop;
    - ``force_noise``: standard deviation of the load cell, N; ``seed``: for the noises.
    """

    plant: Plant
    controller: AbstractController
    reference: AbstractJointReference
    q0: Float[Array, " n"] = eqx.field(converter=_f)
    canvas: Canvas = eqx.field(default_factory=Canvas)
    marker: MarkerHolder = eqx.field(default_factory=MarkerHolder)
    sensors: WristForceSensors = eqx.field(default_factory=WristForceSensors)
    wrist: WristModel = eqx.field(default_factory=WristModel)
    method: Int[Array, ""] = eqx.field(default=0, converter=lambda x: jnp.asarray(x, dtype=int))
    heuristic: HeuristicParams = eqx.field(default_factory=HeuristicParams)
    force: ForceControlParams = eqx.field(default_factory=ForceControlParams)
    inverse_free: InverseFreeParams | None = None
    qd0: Float[Array, " n"] | None = None
    encoder_offset: Float[Array, " n"] | None = None
    duration: float = eqx.field(static=True, default=30.0)
    rate: float = eqx.field(static=True, default=200.0)
    substeps: int = eqx.field(static=True, default=4)
    solver: str = eqx.field(static=True, default="rk4")
    force_noise: float = eqx.field(static=True, default=0.0)
    seed: int = eqx.field(static=True, default=0)

    def __check_init__(self):
        n = self.plant.n
        if self.q0.shape != (n,):
            raise InputError(f"drawing: q0 must have {n} entries, got shape {self.q0.shape}")
        if self.encoder_offset is not None and jnp.shape(self.encoder_offset) != (n,):
            raise InputError(f"drawing: encoder_offset must have {n} entries")
        if not (self.duration > 0 and self.rate > 0 and self.substeps >= 1):
            raise InputError("drawing: duration and rate must be positive, substeps at least 1")
        if self.controller.measurement not in (PositionMeasurement, StateMeasurement):
            raise InputError("drawing: the controller must read joint positions (or states)")
        get_solver(self.solver)
        if self.wrist.kind == "joints" and max(self.wrist.joints) >= n:
            raise InputError(f"drawing: wrist joints {self.wrist.joints} beyond the {n} joints")
        if self.heuristic.joint >= n:
            raise InputError(f"drawing: heuristic joint {self.heuristic.joint + 1} beyond {n}")
        if self.qd0 is not None and jnp.shape(self.qd0) != (n,):
            raise InputError(f"drawing: qd0 must have {n} entries")
        code = self.method
        if (
            self.inverse_free is None
            and not isinstance(code, jax.core.Tracer)
            and int(code) == METHODS.index("inverse_free")
        ):
            raise InputError("drawing: the inverse_free method needs its settings (inverse_free)")

    @property
    def period(self) -> float:
        return 1.0 / self.rate

    @property
    def samples(self) -> int:
        return int(round(self.duration * self.rate))


def _run_scan(setup: DrawingSetup):
    plant, robot = setup.plant, setup.plant.robot
    canvas, marker, ctrl = setup.canvas, setup.marker, setup.controller
    Ts = setup.period
    K = setup.samples
    n = robot.n
    offset = jnp.zeros(n) if setup.encoder_offset is None else jnp.asarray(setup.encoder_offset)
    e_j = jnp.zeros(n).at[setup.heuristic.joint].set(1.0)
    normal = canvas.frame.normal
    key = jax.random.PRNGKey(setup.seed)

    def dynamics(t, q, p, u):  # the plant with the canvas's contact torque J^T F
        qd, pdot = plant.dynamics(q, p, u)
        tau_c = contact_torque(robot, q, tool_contact(canvas, marker, robot, q, qd, t))
        # and the powers whose work over the hold the energy record keeps (W)
        return qd, pdot + tau_c, jnp.stack([qd @ plant.friction(qd), qd @ tau_c])

    def hand_velocity(q, qd):
        return jax.jvp(lambda q_: setup.wrist.hand_com_world(robot.tool_frame(q_)), (q,), (qd,))[1]

    ref0 = setup.reference.sample(0.0)
    q0 = setup.q0
    qd0 = ref0.qd if setup.qd0 is None else setup.qd0
    p0 = robot.mass_matrix(q0) @ qd0
    x0 = ctrl.init()
    ifp = setup.inverse_free
    is_if = setup.method == 3
    state0 = jnp.zeros(1) if ifp is None else initial_state(ifp, robot, q0 + offset)
    carry0 = (
        q0,
        p0,
        x0,
        HeuristicState.zeros(setup.heuristic.window),
        ForceState.zeros(),
        hand_velocity(q0, qd0),
        jnp.zeros(n),
        state0,
        jnp.zeros(()) if ifp is None else jnp.asarray(ifp.depth, dtype=float),
        jnp.zeros(n),
        jnp.zeros(()),
    )
    m = len(LOOP_TERMS)
    n_if = len(TERMS)

    def step(carry, k):
        q, p, xc, hs, fs, vh_prev, u_prev, state, w_set_prev, dq_prev, ds_prev = carry
        t = k * Ts
        qd = plant.velocity(q, p)
        T = robot.tool_frame(q)
        contact = tool_contact(canvas, marker, robot, q, qd, t)
        vh = hand_velocity(q, qd)
        ah = (vh - vh_prev) / Ts
        tau_w = setup.wrist.torques(T, contact.tip, contact.force, robot.gravity, ah, u_prev)
        kk = jax.random.fold_in(key, k.astype(int))
        k1, k2 = jax.random.split(kk)
        counts = setup.sensors.counts(tau_w, t, key=k1 if setup.sensors.noise else None)
        axial = contact.axial_force
        if setup.force_noise:
            axial = axial + setup.force_noise * jax.random.normal(k2, ())

        ref = setup.reference.sample(t)
        q_meas = q + offset
        is_h = setup.method == 1
        is_f = setup.method == 2
        c_prev = jnp.where(is_h, hs.c, 0.0)
        dqn = normal_displacement(robot, ref.q, normal, marker.axis)
        s_prev = jnp.where(is_f | is_if, fs.s, 0.0)
        q_err = q_meas - (ref.q - c_prev * e_j + s_prev * dqn)
        hs1, signal, e = heuristic_step(setup.heuristic, hs, t, counts, q_err)
        fs1 = force_step(setup.force, fs, t, axial, Ts)
        c = jnp.where(is_h, hs1.c, 0.0)
        s = jnp.where(is_f | is_if, fs1.s, 0.0)
        s_rate = jnp.where(is_f, fs1.rate, 0.0)
        lo, hi = robot.joint_limits[:, 0], robot.joint_limits[:, 1]
        q_cmd = jnp.clip(ref.q - c * e_j + s * dqn, lo, hi)  # the end stops bound any reference
        ref_cmd = JointSample(q=q_cmd, qd=ref.qd + s_rate * dqn, qdd=ref.qdd)
        if ctrl.measurement is PositionMeasurement:
            meas = PositionMeasurement(q=q_meas)
        else:
            meas = StateMeasurement(q=q_meas, qd=qd)
        u, xc1 = control_step(ctrl, t, meas, ref_cmd, xc, Ts)
        storage = ctrl.lyapunov(q, p, ref_cmd, xc)
        tau_g = jnp.zeros(n)
        state1, sigma, distance, injected = state, state[0], jnp.zeros(()), jnp.zeros(())
        terms = jnp.zeros((m, n)).at[m - 2].set(u)
        w_set, supply = w_set_prev, jnp.zeros(())
        slope, ds = jnp.zeros(()), jnp.zeros(())
        if ifp is not None:  # the inverse-free law: encoder angles, joint velocities, no q_d
            w_set = ifp.depth + s
            o = inverse_free_law(ifp, robot, q_meas, qd, state, w_set, marker.axis, Ts)
            u = jnp.where(is_if, o.u, u)
            xc1 = jnp.where(is_if, xc, xc1)
            storage = jnp.where(is_if, o.storage, storage)
            tau_g = jnp.where(is_if, o.tau_g, tau_g)
            state1 = jnp.where(is_if, o.state, state)
            sigma = jnp.where(is_if, o.sigma, sigma)
            distance = jnp.where(is_if, o.distance, distance)
            injected = jnp.where(is_if, o.damping_power, injected)
            terms = jnp.where(is_if, terms.at[:n_if].set(o.terms).at[m - 2].set(0.0), terms)
            slope = jnp.where(is_if, o.point_slope, 0.0)
            ds = jnp.where(is_if, o.point_step, 0.0)
            # the storage's change from moving the set depth at this sample (no torque)
            moved = normal_potential(ifp, o.depth, w_set) - normal_potential(
                ifp, o.depth, w_set_prev
            )
            supply = jnp.where(is_if & (k > 0), moved, 0.0)
        u_applied = plant.applied_torque(u)
        terms = terms.at[m - 1].set(u_applied - u)
        q1, p1, w = hold_step_work(dynamics, setup.solver, t, Ts, setup.substeps, q, p, u)
        dq = q1 - q
        # the work of the virtual point's potential and damper along the curve (they cancel)
        point = jnp.stack([-slope * ds, slope * ds])
        point_end = jnp.stack([-slope * ds_prev, jnp.zeros(())])
        term_work = (terms @ dq).at[n_if : n_if + 2].set(point)
        # each term at this sample over the previous hold: the hold's other end
        term_work_end = (terms @ dq_prev).at[n_if : n_if + 2].set(point_end)
        out = dict(
            q=q,
            qd=qd,
            q_ref=ref.q,
            q_cmd=q_cmd,
            u=u,
            tool=T[:3, 3],
            tip=contact.tip,
            normal_force=contact.normal_force,
            force=contact.force,
            axial_force=contact.axial_force,
            penetration=contact.penetration,
            compression=contact.compression,
            counts=counts,
            deviation=e,
            signal=signal,
            c=c,
            s=s,
            force_filtered=fs1.force,
            storage=storage,
            gyro_power=qd @ tau_g,
            gyro_torque=jnp.linalg.norm(tau_g),
            sigma=sigma,
            point_sigma=state[-1],
            curve_distance=distance,
            dissipation=qd @ plant.friction(qd) + injected,
            energy=0.5 * (qd @ p) + robot.potential_energy(q),  # H(q, p), qd = M^-1 p
            term_work=term_work,
            term_work_end=term_work_end,
            friction_work=w[0],
            contact_work=w[1],
            workless_bound=jnp.linalg.norm(tau_g) * jnp.linalg.norm(dq - Ts * qd),
            storage_supply=supply,
        )
        carry1 = (q1, p1, xc1, hs1, fs1, vh, u_applied, state1, w_set, dq, ds)
        return carry1, out

    ks = jnp.arange(K, dtype=float)
    _, out = jax.lax.scan(step, carry0, ks)
    out["t"] = ks * Ts
    return out


_run_compiled = eqx.filter_jit(_run_scan)


@dataclass(frozen=True)
class DrawingRun:
    """The samples of a drawing run (NumPy arrays, one row per 200 Hz sample).

    ``t``; ``q``, ``qd`` true joint state; ``q_ref`` the reference, ``q_cmd`` what the
    controller was given; ``u`` torque; ``tool``, ``tip`` (k, 3) world; ``normal_force``,
    ``axial_force`` (N), ``force`` (k, 3); ``penetration``, ``compression`` (m); ``counts``
    (k, 2) wrist sensors; ``deviation`` e (5.26); ``signal`` (e_SMA or q~^T q~); ``c`` (rad);
    ``s`` (m); ``force_filtered`` (N); ``storage`` the closed loop's storage function (the
    PBC's H~_d, or V of the inverse-free law), J; ``gyro_power`` qdot^T tau_g (W) and
    ``gyro_torque`` |tau_g| (N m) of the gyroscopic term; ``sigma`` the carried arc length
    and ``curve_distance`` the tool point's distance to its arc point (m; inverse_free
    only); ``point_sigma`` the passive form's virtual point's arc length (m);
    ``dissipation`` the power taken out by the plant's friction and the inverse-free law's
    injected damping at the sample (W).  The energy record's samples (J, per hold from
    sample k to k + 1; :func:`armctl.drawing.energy_of`): ``energy`` the arm's H(q, p) at
    the sample, ``term_work`` (k, m) each term's held work (:data:`LOOP_TERMS`),
    ``term_work_end`` (k, m) each term at sample k over the hold before it,
    ``friction_work`` and ``contact_work`` integrated over the hold, ``workless_bound``
    the gyroscopic term's hold bound, ``storage_supply`` the storage's change from moving
    the set depth at the sample.  ``method`` names the method.
    """

    arrays: dict
    method: str
    setup: DrawingSetup

    def __getattr__(self, name):
        try:
            return self.__dict__["arrays"][name]
        except KeyError:
            raise AttributeError(name) from None


def run_drawing(setup: DrawingSetup) -> DrawingRun:
    """Run ``setup``; raises :class:`~armctl.errors.SimulationDiverged` on NaN/Inf."""
    out = _run_compiled(setup)
    arrays = {k: np.asarray(v) for k, v in out.items()}
    bad = ~np.all(np.isfinite(arrays["q"]), axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise SimulationDiverged(f"the drawing run diverged at t = {arrays['t'][i]:.4g} s")
    return DrawingRun(arrays=arrays, method=METHODS[int(setup.method)], setup=setup)


def run_batch(setups: list[DrawingSetup]) -> list[DrawingRun]:
    """Several set-ups, vmapped into one compiled run when they differ only in array values
    (method, canvas offset, gains, ...); otherwise run one after the other."""
    if not setups:
        return []
    arrs = [eqx.filter(s, eqx.is_array) for s in setups]
    static = eqx.filter(setups[0], eqx.is_array, inverse=True)

    def signature(a) -> tuple:
        leaves, treedef = jax.tree_util.tree_flatten(a)
        return (str(treedef), tuple(x.shape for x in leaves))

    same = all(
        signature(a) == signature(arrs[0])
        and eqx.tree_equal(eqx.filter(s, eqx.is_array, inverse=True), static) is True
        for a, s in zip(arrs, setups)
    )
    if not same:  # different structures (e.g. references of other sizes): one by one
        return [run_drawing(s) for s in setups]
    stacked = jax.tree_util.tree_map(lambda *xs: jnp.stack(xs), *arrs)

    @eqx.filter_jit
    def many(stacked, static):
        return jax.vmap(lambda a: _run_scan(eqx.combine(a, static)))(stacked)

    out = many(stacked, static)
    runs = []
    for i, s in enumerate(setups):
        arrays = {k: np.asarray(v[i]) for k, v in out.items()}
        if not np.all(np.isfinite(arrays["q"])):
            j = int(np.flatnonzero(~np.all(np.isfinite(arrays["q"]), axis=1))[0])
            raise SimulationDiverged(f"drawing run {i + 1} diverged at t = {arrays['t'][j]:.4g} s")
        runs.append(DrawingRun(arrays=arrays, method=METHODS[int(s.method)], setup=s))
    return runs
