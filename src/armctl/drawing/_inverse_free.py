"""Inverse-free drawing: thesis 001's transpose-Jacobian law with gyroscopic force shaping on
thesis 000's drawing task.  No inverse kinematics and no joint reference at run time.

The pen's tool point x(q) (world, m) and its Jacobian J(q) come from one forward-kinematics
pass.  On an arm with a wrist (PERA-5) the position task is the wrist centre instead (the
origin of frame ``link``, where the wrist axes meet, which moves with the arm's first three
joints only), with the depth measured ``reach`` metres further along the normal, where the
tool point is when the marker is normal to the canvas: the arm carries the pen across the
canvas and the wrist only keeps it normal.  (The Cartesian gains seen through the wrist's
0.2 m lever on its small inertia, 1e-3 kg m^2, would put the wrist's modes far beyond
what 200 Hz sampling holds.)  The canvas frame (where the canvas is meant to be: origin o, in-plane axes E = [u v],
normal n into the board) splits x into the in-plane point y = E^T (x - o) and the depth
w = n . (x - o).  The torque is (001 (3.12) with the potentials below and (3.18)'s force)

    tau = N(q) + J^T [E F_y + n F_w + F_g - D xdot] + J_o^T (gamma/2)(a x n) - C_d qdot

* ``F_y``, the pull onto the curve and the drive along it, in one of two forms (``form``):

  - ``"tangent"`` (the default): ``F_y = -F_max tanh(lambda |e|) e/|e| + f t(sigma)``,
    ``e = y - c(sigma)``, ``lambda = k_p / F_max``: the pull toward the nearest point
    c(sigma) of the curve (carried along its branch, :class:`~armctl.references.ClosedCurveField`),
    stiffness k_p near the curve and at most F_max far from it (the log-cosh APE of 001
    (3.6)-(3.7), in its radial form so that the pull stays normal to the curve), and a
    drive f (N) along the tangent t of the nearest segment.  V counts
    ``U_y = (F_max/lambda) ln cosh(lambda |e|) - f sigma``, and where the nearest point
    lies inside a segment F_y = -grad U_y (dU_y/dsigma's first term vanishes, and
    grad sigma = t).  Outside the sampled polygon's corners, in the fans of points whose
    nearest point is a vertex, sigma does not change as the pen moves, but the drive
    f t still pushes: there it does work that V does not count.  **This form is not
    passive** away from the curve (the pen's approach from the ready pose crosses such
    fans: about 0.4 J of the lemniscate's 10 J, ``docs/drawing.md``); on the curve its
    balance closes to the sampled-data hold.
  - ``"passive"``: ``F_y = -F_max tanh(lambda d) (y - c(s))/d``, d = |y - c(s)|: the
    same spring toward a virtual point c(s) of the curve whose arc length s is a state of
    the controller with its own storage and damping
    (:mod:`armctl.drawing._virtual_point`): V counts
    ``Phi(y, s) = (F_max/lambda) ln cosh(lambda d) - f s``, the drive pulls the point
    along the curve against a damper b (``point_damping``), ``b sdot = -dPhi/ds``, and
    the pen follows it on the spring.  Then
    ``Vdot = -qdot^T C_d qdot - xdot^T D xdot - b sdot^2 - (plant friction)``: the drive is
    the gradient of a potential that V counts, everywhere, and the closed loop is
    **passive by construction** (001 Lemma 3.1 with (3.10)).  The pen also needs the
    nearest point (for the gyroscopic field and the distance from the curve), tracked as
    for the tangent form.

  (001's APE has a target point; a closed curve has none, so both potentials slope down
  the unwrapped arc length instead, and the pen moves at the speed where the damping
  balances f.)
* ``F_w = -F_max tanh(lambda_n (w - w_set))``, ``lambda_n = k_n / F_max``: an impedance
  along the normal, ``U_w = (F_max/lambda_n) ln cosh(lambda_n (w - w_set))``, whose set
  depth is moved by the measured axial force exactly as the ``force`` method moves its
  Cartesian reference (:func:`~armctl.drawing.force_step`), so a canvas misplaced either
  way is found or backed off from (a change of the storage that no torque makes: the
  energy record's ``set_depth`` supply).
* ``F_g = k_g / (1 + |xdot|^2 / v_g^2) [vbar |xdot|^2 - xdot (xdot . vbar)]``: the
  gyroscopic force (001 (3.13)), vbar = E vbar_y(y, sigma) the curve's field in the plane
  at the nearest point.  The scalar roll-off above the speed v_g keeps the rate at which
  the force turns the velocity within what 200 Hz sampling follows (a pen rushing onto the
  curve from the ready pose at 0.5 m/s would otherwise be turned at over 1000 rad/s);
  being a scalar it keeps the skew form, so ``xdot . F_g = 0`` still holds exactly (3.11).
* ``D xdot`` (task) and ``C_d qdot`` (joint, 001 (3.1)): damping injection.
* ``N(q)``: gravity compensation with the controller's model (001 Remark 4).
* For an arm with a wrist (more than 3 joints): the single-axis potential
  ``U_o = gamma/2 (1 - a . n)`` (001 (4.23)) keeps the marker's world axis a along the
  canvas normal; its torque is (gamma/2) J_o^T (a x n) (the sign of
  :func:`armctl.control.axis_torque`).

The storage function is ``V = 1/2 qdot^T M qdot + U_y + U_w + U_o``; for the passive form
``Vdot = -qdot^T C_d qdot - xdot^T D xdot - (plant friction) <= 0`` while the set depth is
held and nothing touches the pen (001 (3.10)).  The law returns each torque term apart
(:data:`TERMS`, with its role in the storage balance, :data:`TERM_ROLES`), so the drawing
loop records the work each does over its hold (:func:`armctl.sim.energy_record`).
"""

import equinox as eqx
import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

from ..errors import InputError
from ..references import CanvasFrame, ClosedCurveField
from ..robots import AbstractRobot, gravity_torque, tool_kinematics
from ._virtual_point import point_update


def _f(x):
    return jnp.asarray(x, dtype=float)


#: The gains a scenario's ``[inverse_free]`` table may set, with what they are.
INVERSE_FREE_GAINS = {
    "stiffness": "k_p, pull onto the curve, N/m",
    "drive": "f, force along the curve, N",
    "gyroscopic": "k_g of (3.13), N s^2/m^3",
    "gyro_speed": "v_g, the speed above which k_g rolls off, m/s",
    "speed": "|vbar| along the curve, m/s",
    "convergence": "vbar's rate toward the curve, 1/s",
    "normal_stiffness": "k_n of the normal impedance, N/m",
    "max_force": "F_max, the largest pull of either potential, N",
    "task_damping": "D, N s/m",
    "joint_damping": "C_d, N m s/rad",
    "orientation": "gamma of (4.23), N m (arms with a wrist)",
    "depth": "the set depth of the tool point behind the canvas plane before force control, m",
    "reach": "wrist centre to tool point, m (arms with a wrist; default from the model)",
    "point_damping": "b, the passive form's damper on its virtual point, N s/m",
}

#: The forms of the pull and drive (module docstring): ``tangent`` (the default, not
#: passive off the curve) and ``passive`` (the virtual point, passive by construction).
FORMS = ("tangent", "passive")

#: The torque terms of the law, in the order of :attr:`InverseFreeOutput.terms` (the
#: passive form's virtual point adds the work of its potential and of its damper along the
#: curve, :data:`POINT_TERMS`: no torque on the arm, the two cancel).
TERMS = (
    "gravity",
    "pull",
    "drive",
    "normal",
    "orientation",
    "gyroscopic",
    "task_damping",
    "joint_damping",
)
#: Each term's role in the storage balance (:data:`armctl.sim.ENERGY_ROLES`).
TERM_ROLES = {
    "gravity": "compensation",
    "pull": "conservative",
    "drive": "conservative",
    "normal": "conservative",
    "orientation": "conservative",
    "gyroscopic": "gyroscopic",
    "task_damping": "damping",
    "joint_damping": "damping",
}
#: The passive form's virtual point: its potential's and its damper's work along the curve.
POINT_TERMS = ("point_potential", "point_damping")


class InverseFreeParams(eqx.Module):
    """The inverse-free law's gains (see :data:`INVERSE_FREE_GAINS`), its curve field and
    its ``form`` (:data:`FORMS`)."""

    field: ClosedCurveField
    frame: CanvasFrame
    stiffness: Float[Array, ""] = eqx.field(default=400.0, converter=_f)
    drive: Float[Array, ""] = eqx.field(default=2.0, converter=_f)
    gyroscopic: Float[Array, ""] = eqx.field(default=300.0, converter=_f)
    gyro_speed: Float[Array, ""] = eqx.field(default=0.2, converter=_f)
    normal_stiffness: Float[Array, ""] = eqx.field(default=1500.0, converter=_f)
    max_force: Float[Array, ""] = eqx.field(default=10.0, converter=_f)
    task_damping: Float[Array, ""] = eqx.field(default=20.0, converter=_f)
    joint_damping: Float[Array, " n"] = eqx.field(default=0.05, converter=_f)
    orientation: Float[Array, ""] = eqx.field(default=0.0, converter=_f)
    depth: Float[Array, ""] = eqx.field(default=0.0, converter=_f)
    reach: Float[Array, ""] = eqx.field(default=0.0, converter=_f)
    point_damping: Float[Array, ""] = eqx.field(default=10.0, converter=_f)
    link: int = eqx.field(static=True, default=-1)
    form: str = eqx.field(static=True, default="tangent")

    def __check_init__(self):
        for name in ("stiffness", "normal_stiffness", "max_force", "gyro_speed", "point_damping"):
            v = getattr(self, name)
            if not isinstance(v, jax.core.Tracer) and not float(v) > 0:
                raise InputError(f"inverse_free: '{name}' must be positive, got {float(v)!r}")
        for name in ("drive", "gyroscopic", "task_damping", "joint_damping", "orientation"):
            v = getattr(self, name)
            if not isinstance(v, jax.core.Tracer) and bool(jnp.any(v < 0)):
                raise InputError(f"inverse_free: '{name}' must be non-negative")
        if self.form not in FORMS:
            raise InputError(
                f"inverse_free: form must be one of {', '.join(FORMS)}, not {self.form!r}"
            )

    @property
    def state_size(self) -> int:
        """The law's state: the nearest point's arc length, and the passive form's point's."""
        return 2 if self.form == "passive" else 1


class InverseFreeOutput(eqx.Module):
    """One evaluation of the law: torque ``u`` (N m), the law's next ``state``
    (:func:`initial_state`), the nearest point's arc length ``sigma`` (m), the gyroscopic
    torque ``tau_g`` (N m), the storage ``V`` (J), the distance of the pen's point from the
    curve (m; the nearest point's), the power the injected damping takes out,
    ``qdot^T C_d qdot + xdot^T D xdot`` (W), each torque term (:data:`TERMS`, rows of
    ``terms``, N m), the depth w of the controlled point behind the canvas plane (m), and
    for the passive form dPhi/ds at the point (``point_slope``, N) and its step along the
    curve to the next sample (``point_step``, m; both 0 for the tangent form)."""

    u: Float[Array, " n"]
    state: Float[Array, " s"]
    sigma: Float[Array, ""]
    tau_g: Float[Array, " n"]
    storage: Float[Array, ""]
    distance: Float[Array, ""]
    damping_power: Float[Array, ""]
    terms: Float[Array, "m n"]
    depth: Float[Array, ""]
    point_slope: Float[Array, ""]
    point_step: Float[Array, ""]


def _task(params: "InverseFreeParams", robot: AbstractRobot, q):
    """The controlled point x (3,), its Jacobian (3, n), the tool rotation, J_o, E = [u v]."""
    x, R, J6 = tool_kinematics(robot, q)
    frame = params.frame
    E = jnp.stack([frame.u_axis, frame.v_axis], axis=1)  # (3, 2)
    if params.link >= 0:

        def point(q_):
            return robot.link_frames(q_)[params.link, :3, 3] + params.reach * frame.normal

        x, Jv = point(q), jax.jacfwd(point)(q)
    else:
        Jv = J6[:3]
    return x, Jv, R, J6[3:], E


def _log_cosh(z):
    """ln cosh z without overflow."""
    z = jnp.abs(z)
    return z + jnp.log1p(jnp.exp(-2.0 * z)) - jnp.log(2.0)


def normal_potential(params: InverseFreeParams, w, w_set) -> Float[Array, ""]:
    """U_w = (F_max/lambda_n) ln cosh(lambda_n (w - w_set)), J."""
    lam_w = params.normal_stiffness / params.max_force
    return params.max_force / lam_w * _log_cosh(lam_w * (w - w_set))


def _potentials(params: InverseFreeParams, x, R, E, Uy, w_set, marker_axis):
    frame = params.frame
    y = E.T @ (x - frame.origin)
    w = (x - frame.origin) @ frame.normal
    Uw = normal_potential(params, w, w_set)
    a = R @ marker_axis
    Uo = 0.5 * params.orientation * (1.0 - a @ frame.normal)
    return y, w, a, Uy + Uw + Uo


def _pull(params: InverseFreeParams, y, state, period):
    """(pull force, drive force, U_y, the next state, the nearest point, dPhi/ds, the
    point's step) of the form (module docstring)."""
    Fmax = params.max_force
    nearest = params.field.track(y, state[0])
    zero = jnp.zeros(())
    if params.form == "passive":
        phi, grad, slope, step, _ = point_update(
            params.field,
            y,
            state[1],
            max_force=Fmax,
            stiffness=params.stiffness,
            drive=params.drive,
            damping=params.point_damping,
            period=period,
        )
        nxt = jnp.stack([nearest.sigma, state[1] + step])
        return -grad, jnp.zeros(2), phi, nxt, nearest, slope, step
    e, r = y - nearest.point, nearest.distance
    lam_y = params.stiffness / Fmax
    Uy = Fmax / lam_y * _log_cosh(lam_y * r) - params.drive * nearest.sigma
    pull = jnp.tanh(lam_y * r) / jnp.where(r > 0, r, 1.0)  # tanh(lam r)/r
    pull = jnp.where(r > 0, pull, lam_y)
    drive = params.drive * nearest.tangent
    return -Fmax * pull * e, drive, Uy, nearest.sigma[None], nearest, zero, zero


def inverse_free_law(
    params: InverseFreeParams,
    robot: AbstractRobot,
    q: Float[Array, " n"],
    qd: Float[Array, " n"],
    state: Float[Array, " s"],
    w_set: Float[Array, ""],
    marker_axis: Float[Array, "3"],
    period: float = 0.005,
) -> InverseFreeOutput:
    """The torque of the module docstring at (q, qdot), with the law's ``state``
    (:func:`initial_state`; the nearest point tracked from its arc length), the normal
    set depth ``w_set`` (m behind the canvas plane) and the sampling ``period`` (s: the
    passive form's point moves by forward Euler over it)."""
    frame = params.frame
    x, Jv, R, Jo, E = _task(params, robot, q)
    xdot = Jv @ qd
    y = E.T @ (x - frame.origin)
    state = jnp.reshape(jnp.asarray(state, dtype=float), (params.state_size,))
    F_pull, F_drive, Uy, state1, nearest, slope, step = _pull(params, y, state, period)
    y, w, a, U = _potentials(params, x, R, E, Uy, w_set, marker_axis)
    Fmax = params.max_force
    F_y = F_pull + F_drive
    F_w = -Fmax * jnp.tanh(params.normal_stiffness / Fmax * (w - w_set))
    vbar = E @ params.field.velocity(y, nearest)
    k = params.gyroscopic / (1.0 + (xdot @ xdot) / params.gyro_speed**2)
    F_g = k * (vbar * (xdot @ xdot) - xdot * (xdot @ vbar))  # 001 (3.13)
    tau_g = Jv.T @ F_g
    F = E @ F_y + F_w * frame.normal - params.task_damping * xdot
    tau_o = 0.5 * params.orientation * Jo.T @ jnp.cross(a, frame.normal)
    Cd = jnp.broadcast_to(params.joint_damping, qd.shape)
    N = gravity_torque(robot, q)
    u = N + Jv.T @ F + tau_g + tau_o - Cd * qd
    terms = jnp.stack(
        [
            N,
            Jv.T @ (E @ F_pull),
            Jv.T @ (E @ F_drive),
            Jv.T @ (F_w * frame.normal),
            tau_o,
            tau_g,
            -params.task_damping * (Jv.T @ xdot),
            -Cd * qd,
        ]
    )
    T = 0.5 * qd @ robot.mass_matrix(q) @ qd
    return InverseFreeOutput(
        u=u,
        state=state1,
        sigma=nearest.sigma,
        tau_g=tau_g,
        storage=T + U,
        distance=nearest.distance,
        damping_power=qd @ (Cd * qd) + params.task_damping * (xdot @ xdot),
        terms=terms,
        depth=w,
        point_slope=slope,
        point_step=step,
    )


def initial_arc(params: InverseFreeParams, robot: AbstractRobot, q) -> Float[Array, ""]:
    """sigma at the start: the globally nearest point of the curve to the pen's point."""
    x, _, _, _, E = _task(params, robot, jnp.asarray(q, dtype=float))
    return params.field.start(E.T @ (x - params.frame.origin)).sigma


def initial_state(params: InverseFreeParams, robot: AbstractRobot, q) -> Float[Array, " s"]:
    """The law's state at the start: the nearest point's arc length (:func:`initial_arc`),
    and for the passive form its virtual point, starting there too."""
    sigma = initial_arc(params, robot, q)
    return jnp.full((params.state_size,), sigma)
