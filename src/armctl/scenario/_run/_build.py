"""From a validated :class:`Scenario` to the objects ``simulate`` takes."""

from dataclasses import dataclass
from typing import Any

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ...control import AbstractController
from ...errors import ArmctlError, GainError, InputError, ScenarioError
from ...robots import AbstractRobot, ChainRobot, DHRobot, PrintedPera3, PrintedPera5
from ...sim import Plant
from .._spec import Scenario
from .._types import TypeEntry


def scale_mass(robot: AbstractRobot, s: float) -> AbstractRobot:
    """The robot with every mass and inertia multiplied by ``s`` (a perturbed plant).

    For a :class:`~armctl.robots.DHRobot` the body masses and inertia tensors are
    scaled (cuboid inertias follow the mass); for ``pera3-thesis`` every printed
    coefficient of M(q) and V(q) is, since each is a sum of mass terms; for
    ``pera5-thesis`` its masses and moments.
    """
    if s == 1.0:
        return robot
    if isinstance(robot, DHRobot | ChainRobot):
        return robot.replace(mass=robot.mass * s, inertia=robot.inertia * s)
    if isinstance(robot, PrintedPera3):
        names = ("m11", "m11s", "m13", "m22", "m33", "v1", "v2")
        return eqx.tree_at(
            lambda r: tuple(getattr(r, k) for k in names),
            robot,
            tuple(getattr(robot, k) * s for k in names),
        )
    if isinstance(robot, PrintedPera5):
        return eqx.tree_at(lambda r: (r.mass, r.moment), robot, (robot.mass * s, robot.moment * s))
    raise ScenarioError(
        f"[robot] mass_scale: not supported for robot '{robot.name}' ({type(robot).__name__})"
    )


@dataclass(frozen=True)
class Setup:
    """Everything one run needs: ``simulate(plant, controller, reference, q0, qd0, **sim)``."""

    plant: Plant
    controller: AbstractController
    reference: Any
    q0: np.ndarray
    qd0: np.ndarray
    sim: dict[str, Any]
    controller_type: TypeEntry
    reference_type: TypeEntry
    period: float | None = None
    #: points per step at which a continuous fixed-step run's peaks are read (1: saved grid)
    peak_refine: int = 1


def simulation_kwargs(table: dict[str, Any]) -> dict[str, Any]:
    """``[simulation]`` as keyword arguments of :func:`armctl.sim.simulate`."""
    out = {k: v for k, v in table.items() if k not in ("duration", "peak_refine")}
    out["t1"] = table["duration"]
    return out


def _check_reference_limits(where: str, robot: AbstractRobot, reference, t1: float) -> None:
    """Refuse a joint reference that leaves the robot's joint limits during the run."""
    import jax

    position = getattr(reference, "position", None)
    if position is None:
        return
    t = jnp.linspace(0.0, float(t1), 201)
    q = np.asarray(jax.vmap(position)(t), dtype=float)
    limits = np.asarray(robot.joint_limits, dtype=float)
    if q.ndim != 2 or q.shape[1] != limits.shape[0]:
        return
    lo, hi = limits[:, 0], limits[:, 1]
    bad = (q < lo - 1e-9) | (q > hi + 1e-9)
    if bad.any():
        k, j = (int(x) for x in np.argwhere(bad)[0])
        unit = "m" if robot.prismatic[j] else "rad"
        raise ScenarioError(
            f"{where}: [reference] joint {j + 1} reaches {q[k, j]:.4g} {unit} at t = "
            f"{t[k]:.3g} s, outside its limits [{lo[j]:.4g}, {hi[j]:.4g}] {unit}"
        )


def _check_reach(where: str, robot: AbstractRobot, table: dict[str, Any]) -> None:
    """Refuse a task-space target out of the arm's reach (before anything is compiled)."""
    from ...robots import require_reachable

    if table.get("type") != "transpose_jacobian" or not isinstance(robot, DHRobot | ChainRobot):
        return
    target = np.asarray(table["target"], dtype=float)
    point = target[:3] if table["task"] == "position3d" else np.append(target[:2], 0.0)
    points = [point]
    if table.get("field") == "circle" and table.get("centre") is not None:
        c = np.asarray(table["centre"], dtype=float)[:2]
        r = float(table["radius"])
        points += [np.append(c + r * np.array(d), 0.0) for d in ((1, 0), (-1, 0), (0, 1), (0, -1))]
    try:
        require_reachable(robot, np.stack(points), what="[controller] target")
    except InputError as err:
        raise ScenarioError(f"{where}: {err}") from None


#: Where each fixed-step solver's stability region meets the negative real axis.
REAL_STABILITY_LIMIT = {"euler": 2.0, "heun": 2.0, "rk4": 2.785}


def check_friction_stiffness(where: str, plant: Plant, q0, h: float, solver: str) -> None:
    """Refuse friction too stiff for an explicit fixed step.

    Near rest, viscous plus smoothed Coulomb friction is a damper ``D = diag(b + c/v_c)``;
    its fastest mode decays at ``lambda = max eig(M(q0)^-1 D)``.  With ``h lambda`` beyond
    the solver's real stability limit the integration rings and the arm creeps without
    cause (a ``c/v_c`` of 150 N m s/rad on the PERA's elbow does at 4 RK4 steps per 5 ms).
    """
    limit = REAL_STABILITY_LIMIT.get(solver)
    if limit is None:
        return
    D = np.asarray(plant.viscous + plant.coulomb / plant.coulomb_velocity, dtype=float)
    D = np.broadcast_to(D, (plant.n,))
    if not np.any(D > 0):
        return
    M = np.asarray(plant.robot.mass_matrix(jnp.asarray(q0, dtype=float)), dtype=float)
    lam = float(np.max(np.real(np.linalg.eigvals(np.linalg.solve(M, np.diag(D))))))
    if h * lam > limit:
        raise ScenarioError(
            f"{where}: [plant] friction too stiff for {solver} steps of {h * 1e3:.3g} ms: "
            f"h (b + c/v_c)/m reaches {h * lam:.3g} > {limit} (the solver's stability limit); "
            "raise [simulation] substeps or [plant] coulomb_velocity"
        )


def _period(rtype: TypeEntry, table: dict[str, Any], reference) -> float | None:
    """The time over which the reference repeats (s), or None."""
    if rtype.legacy is not None:
        return rtype.legacy.period(table)
    return None if reference is None else reference.repeat_period


def _source_line(cls: type) -> str:
    """``file.py:LINE`` of a class's ``__call__`` (or the class), for an error's head."""
    import inspect

    target = cls.__call__
    try:
        file = inspect.getsourcefile(target) or inspect.getsourcefile(cls)
        line = inspect.getsourcelines(target)[1]
    except (OSError, TypeError):
        return cls.__name__
    return f"{file}:{line}"


def check_first_call(where: str, setup: Setup) -> None:
    """A user's law, called once at t = 0 on the initial state, returns a torque of one value
    per joint and a state derivative of its ``state_size``, all finite; else one error line
    naming the law's file and line.  (The shipped laws are tested; this costs one call.)"""
    c, plant = setup.controller, setup.plant
    n = plant.n
    head = f"{where}: [controller] {type(c).__name__} ({_source_line(type(c))})"
    q0 = jnp.asarray(setup.q0, dtype=float)
    p0 = plant.robot.mass_matrix(q0) @ jnp.asarray(setup.qd0, dtype=float)
    try:
        meas = plant.measure(c.measurement, q0, p0)
        ref = None if setup.reference is None else setup.reference.sample(0.0)
        u, x_c_dot = c(0.0, meas, ref, c.init())  # op by op: nothing is compiled
    except ArmctlError:
        raise
    except Exception as err:  # the user's code failed: one line, not its traceback
        raise ScenarioError(
            f"{head}: calling it at t = 0 raised {type(err).__name__}: {err}"
        ) from None
    u, x_c_dot = np.asarray(u), np.asarray(x_c_dot)
    if u.shape != (n,):
        raise ScenarioError(f"{head}: returns a torque of shape {u.shape}, not ({n},)")
    if x_c_dot.shape != (c.state_size,):
        raise ScenarioError(
            f"{head}: returns a state derivative of shape {x_c_dot.shape}, not "
            f"({c.state_size},) (its state_size)"
        )
    if not np.all(np.isfinite(u)) or not np.all(np.isfinite(x_c_dot)):
        bad = [int(i) + 1 for i in np.flatnonzero(~np.isfinite(u))]
        raise ScenarioError(
            f"{head}: its torque at t = 0 is not finite"
            + (f" (joints {bad})" if bad else " (its state derivative)")
        )


def build(scn: Scenario) -> Setup:
    """Plant, controller and reference of a scenario.

    Gains that break their theorem's conditions raise :class:`~armctl.errors.GainError`
    (its message prefixed with the scenario's name).
    """
    d = scn.data
    ctype, rtype = scn.controller_type, scn.reference_type
    where = scn.path.name if scn.path else scn.name
    try:
        controller = ctype.build(scn.model, d["controller"], scn.finder("controller"))
    except GainError as err:
        raise GainError(f"{where}: [controller] {err}") from None
    except InputError as err:
        raise ScenarioError(f"{where}: [controller] {err}") from None
    try:
        reference = rtype.build(scn.robot, d["reference"], scn.finder("reference"))
    except InputError as err:
        raise ScenarioError(f"{where}: [reference] {err}") from None
    _check_reference_limits(where, scn.robot, reference, d["simulation"]["duration"])
    _check_reach(where, scn.robot, d["controller"])
    p = d["plant"]
    try:
        plant = Plant(
            robot=scale_mass(scn.robot, d["robot"]["mass_scale"]),
            viscous=jnp.asarray(p["viscous"], dtype=float),
            coulomb=jnp.asarray(p["coulomb"], dtype=float),
            coulomb_velocity=p["coulomb_velocity"],
            saturate=p["saturate"],
        )
    except InputError as err:
        raise ScenarioError(f"{where}: [plant] {err}") from None
    sim = d["simulation"]
    if sim["mode"] in ("sampled", "experiment"):
        h = 1.0 / (sim["rate"] * sim["substeps"])
    else:
        h = sim["dt"]
    if not (sim["mode"] == "continuous" and sim["adaptive"]):
        check_friction_stiffness(where, plant, d["initial"]["q"], h, sim["solver"])
    setup = Setup(
        plant=plant,
        controller=controller,
        reference=reference,
        q0=np.asarray(d["initial"]["q"], dtype=float),
        qd0=np.asarray(d["initial"]["qd"], dtype=float),
        sim=simulation_kwargs(d["simulation"]),
        controller_type=ctype,
        reference_type=rtype,
        period=_period(rtype, d["reference"], reference),
        peak_refine=int(d["simulation"].get("peak_refine", 1)),
    )
    if ctype.origin != "armctl":
        check_first_call(where, setup)
    return setup


def saturation_warnings(setup: Setup, samples: int = 301) -> list[str]:
    """The warnings of :func:`armctl.control.warn_saturation` for a saturated law.

    The bound ``alpha_i <= u_max,i - max |dV/dq_i| - max |gamma_i|`` (000 eq 5.7) is
    evaluated for the controller's model over one period of the reference (over
    the whole run for a reference without a period).  Empty for laws without alpha.
    """
    if setup.controller_type.saturated_gain is None:
        return []
    import warnings

    from ...control import alpha_bound, warn_saturation

    span = setup.period or setup.sim["t1"]
    t = jnp.linspace(0.0, span, samples)
    controller: Any = setup.controller  # a saturated law: has .robot and its bounded gain
    gain = getattr(controller, setup.controller_type.saturated_gain)
    bound = jnp.asarray(alpha_bound(controller.robot, setup.reference, t)["alpha"])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        warn_saturation(controller.law, gain, bound)
    return [str(w.message) for w in caught]
