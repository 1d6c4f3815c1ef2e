"""Ready-made drawing set-ups: the thesis's arms, gains, shapes and timeline.

:func:`drawing_task` picks the robot, the shape on its canvas plane and the joint
reference; :func:`build_setup` adds the plant, controller, canvas, marker, sensors and
method.  The timeline follows section 5.3.7: the first lap is drawn *without* the canvas
(the wrist sensors' undisturbed means (5.25) are taken over it), the canvas is there from
the second lap on, and the heuristic (or the force regulator) acts from then on.  The
thesis's 5 s set-point phase is skipped: the arm starts on the reference.

Robot defaults (``ROBOTS``):

* ``pera3``: the experiment gains (5.14), alpha = (11, 2, 6), beta = (400, 100, 120),
  K_c = diag(30, 20, 200), R_c = diag(1e-4, 1e-5, 0.45); plant viscous friction
  (10, 1, 1) N m s/rad (an assumption: without damping, (5.14) at 200 Hz limit-cycles at
  about 14 Hz with 1 cm of tip motion; the thesis blamed the gap between its simulation
  and experiment gains on "the natural damping of the PERA"); canvas plane
  x = sqrt(0.48^2 - 0.2^2) = 0.4363 m, normal +x; wrist sensors on the rigid hand.
* ``pera5``: alpha (5.44) = (11, 2, 6, 0.85, 0.85), beta, K_c, R_c of the experiments
  (5.46); viscous (10, 1, 1, 0.1, 0.1); canvas plane x = sqrt(0.28^2 - 0.14^2) + 0.2 =
  0.4425 m; the circle (5.40) of radius 0.14 m with the wrist keeping the marker normal.

The ``inverse_free`` method (:mod:`armctl.drawing._inverse_free`) needs no joint reference:
it starts at rest from the robot's ``ready`` pose (round numbers picked by hand, the tool
point a few centimetres from the canvas plane; no inverse kinematics), is pulled onto the
curve during the first lap, and uses the gains of ``inverse_free`` below (the ``drive``
was set so that a lap takes about the thesis's 15 s against the plant's assumed viscous
friction; ``docs/drawing.md`` gives the measured lap times).
"""

import math
from dataclasses import dataclass, field
from typing import Any

import jax.numpy as jnp
import numpy as np

from ..contact import Canvas, MarkerHolder
from ..control import SaturatedPBC
from ..errors import InputError, unknown
from ..hardware import WristForceSensors
from ..references import (
    AbstractShape,
    CanvasFrame,
    Circle,
    CircleReference,
    ClosedCurveField,
    SetPoint,
    ShapeFit,
    fit_shape,
    thesis_shape,
)
from ..robots import AbstractRobot, get_robot
from ..sim import Plant
from ._drawing_run import INVERSE_FREE_METHODS, DrawingSetup, method_code
from ._force import ForceControlParams
from ._heuristics import THESIS_LIMITS, HeuristicParams
from ._inverse_free import InverseFreeParams
from ._wrist import WristModel

ROBOTS: dict[str, dict[str, Any]] = {
    "pera3": {
        "alpha": [11.0, 2.0, 6.0],
        "beta": [400.0, 100.0, 120.0],
        "Kc": [30.0, 20.0, 200.0],
        "Rc": [1e-4, 1e-5, 0.45],
        "viscous": [10.0, 1.0, 1.0],
        "plane_x": math.sqrt(0.48**2 - 0.2**2),
        "wrist": "hand",
        "heuristic": "force",
        "ready": [0.2, 0.0, 0.7],
        "inverse_free": {
            "stiffness": 1500.0,
            "drive": 4.0,
            "gyroscopic": 300.0,
            "gyro_speed": 0.2,
            "convergence": 5.0,
            "normal_stiffness": 1500.0,
            "max_force": 10.0,
            "task_damping": 20.0,
            "joint_damping": [0.05, 0.05, 0.05],
            "orientation": 0.0,
            "depth": 0.0,
        },
    },
    "pera5": {
        "alpha": [11.0, 2.0, 6.0, 0.85, 0.85],
        "beta": [400.0, 100.0, 120.0, 50.0, 50.0],
        "Kc": [30.0, 20.0, 200.0, 0.1, 0.1],
        "Rc": [1e-4, 1e-5, 0.055, 1e-4, 1e-4],
        "viscous": [10.0, 1.0, 1.0, 0.1, 0.1],
        "plane_x": math.sqrt(0.28**2 - 0.14**2) + 0.2,
        "wrist": "joints",
        "heuristic": "error",
        "ready": [0.0, 0.0, 1.0, 0.5, 0.0],
        "inverse_free": {
            "stiffness": 1500.0,
            "drive": 4.0,
            "gyroscopic": 300.0,
            "gyro_speed": 0.2,
            "convergence": 5.0,
            "normal_stiffness": 1500.0,
            "max_force": 10.0,
            "task_damping": 20.0,
            "joint_damping": [0.05, 0.05, 0.05, 0.02, 0.02],
            "orientation": 2.0,
            "depth": 0.0,
        },
    },
}


@dataclass(frozen=True)
class DrawingTask:
    """What to draw: robot, shape (on its canvas plane), joint reference and its fit."""

    robot_name: str
    robot: AbstractRobot
    shape: AbstractShape
    shape_name: str
    reference: Any
    fit: ShapeFit | None
    axis: np.ndarray | None = None
    notes: dict = field(default_factory=dict)

    @property
    def period(self) -> float:
        return float(self.shape.period)


def default_canvas_frame(robot_name: str) -> CanvasFrame:
    """The thesis's canvas plane for a robot: upright, normal +x, at the robot's x."""
    return CanvasFrame(origin=(ROBOTS[robot_name]["plane_x"], 0.0, 0.0), normal=(1.0, 0.0, 0.0))


def drawing_task(
    robot_name: str,
    shape: str | AbstractShape,
    fit: str = "fourier",
    *,
    harmonics: int | None = None,
    samples: int = 3001,
    period: float = 15.0,
) -> DrawingTask:
    """The task for a built-in robot and a named shape (``circle``, ``lemniscate``, ``heart``)
    or a shape object.

    PERA-5's circle uses the thesis's joint-space circle (5.40) (``fit = "thesis"``, the
    default for it); any other PERA-5 shape is solved with the marker axis kept along the
    canvas normal.  ``fit``: ``fourier`` or ``polynomial`` (Appendix F), or ``none``: no
    inverse kinematics and no fit, the reference a set point at the robot's ``ready`` pose
    (for the ``inverse_free`` method alone).  ``period``: the time of one lap of a named
    shape, s.
    """
    if robot_name not in ROBOTS:
        raise unknown("drawing robot", robot_name, ROBOTS)
    robot = get_robot(robot_name)
    frame = default_canvas_frame(robot_name)
    if isinstance(shape, str):
        name = shape
        if robot_name == "pera5" and name == "circle":
            obj: AbstractShape = Circle(
                radius=0.14, center=(0.0, -0.32), canvas=frame, period=period
            )
        else:
            obj = thesis_shape(name, canvas=frame, period=period)
    else:
        name, obj = type(shape).__name__.lower(), shape
    axis = None if robot.n <= 3 else np.asarray(obj.canvas.normal)
    if fit not in ("fourier", "polynomial", "thesis", "none"):
        raise InputError(f"fit must be 'fourier', 'polynomial', 'thesis' or 'none', not {fit!r}")
    if fit == "none":
        ref0 = SetPoint(q=ROBOTS[robot_name]["ready"])
        return DrawingTask(robot_name, robot, obj, name, ref0, None, axis, {"fit": "none"})
    if (
        robot_name == "pera5"
        and name == "circle"
        and isinstance(shape, str)
        and fit != "polynomial"
    ):
        ref = CircleReference(radius=0.14, period=obj.period, length=0.28, n=5, wrist=True)
        return DrawingTask(robot_name, robot, obj, name, ref, None, axis, {"fit": "thesis (5.40)"})
    if fit == "thesis":
        raise InputError("fit 'thesis' (the analytic joint circle) exists for pera5's circle only")
    lo, hi = np.asarray(robot.joint_limits).T
    q0 = 0.5 * (lo + hi)
    sf = fit_shape(robot, obj, fit, samples=samples, harmonics=harmonics, q0=q0, axis=axis)
    return DrawingTask(robot_name, robot, obj, name, sf.reference, sf, axis, {"fit": fit})


#: How long the canvas takes to arrive at the end of the first lap, s (see :class:`Canvas`).
ARRIVAL = 1.0

#: The force heuristic's limits (l1 slope, l1 offset, l2 slope, l2 offset) for armctl's
#: sensor model, found by the thesis's procedure ("by comparison of the values of e_SMA
#: during experiments without external disturbances and during experiments where the canvas
#: acted as an external disturbance", section 5.3.7): l1 = 1.25 x the largest e_SMA of a
#: plain drawing lap at the nominal canvas (so it is not exceeded without a disturbance),
#: l2 = 0.625 l1 (the ratio of (5.31)).  A cache per (robot, shape), filled by
#: :func:`calibrate_limits` (one plain run) the first time ``limits = "calibrated"`` is asked.
CALIBRATED_LIMITS: dict[tuple[str, str], tuple[float, float, float, float]] = {}


def resolve_limits(value, task: "DrawingTask"):
    """Limits from a name (``calibrated``, ``thesis``, a key of :data:`THESIS_LIMITS`) or 4 numbers."""
    if not isinstance(value, str):
        return value
    if value == "thesis":
        value = (
            task.shape_name if task.shape_name in ("circle", "lemniscate", "heart") else "circle"
        )
        if ROBOTS[task.robot_name]["heuristic"] == "error":
            value = "error"
    if value == "calibrated":
        key = (task.robot_name, task.shape_name)
        if key not in CALIBRATED_LIMITS:
            CALIBRATED_LIMITS[key] = calibrate_limits(task)
        return CALIBRATED_LIMITS[key]
    if value not in THESIS_LIMITS:
        raise unknown("heuristic limits", value, [*THESIS_LIMITS, "thesis", "calibrated"])
    return THESIS_LIMITS[value]


def calibrate_limits(task: "DrawingTask", margin: float = 1.25, ratio: float = 0.625, **kw):
    """The force heuristic's limits for ``task`` by the thesis's procedure (see
    :data:`CALIBRATED_LIMITS`): one plain run at the nominal canvas."""
    from ._drawing_run import run_drawing

    setup = build_setup(task, "plain", 0.0, heuristic={"limits": (0.0, 1e9, 0.0, 0.0)}, **kw)
    run = run_drawing(setup)
    full = float(setup.canvas.present_from) + setup.heuristic.window / setup.rate
    top = float(np.max(run.signal[run.t >= full]))
    l1 = margin * top
    return (0.0, l1, 0.0, ratio * l1)


def _inverse_free_params(task: DrawingTask, overrides: dict | None) -> InverseFreeParams:
    """The robot's inverse-free gains with ``overrides``, and the shape's curve field."""
    d = ROBOTS[task.robot_name]
    robot = task.robot
    ip = dict(d["inverse_free"])
    ip.update(overrides or {})
    speed = ip.pop("speed", float(task.shape.length()) / task.period)  # one lap per period
    curve = ClosedCurveField.from_shape(task.shape, speed=speed, convergence=ip.pop("convergence"))
    if robot.n > 3 and "link" not in ip:  # the wrist centre carries the position task
        qr = jnp.asarray(d["ready"], dtype=float)
        wrist = robot.link_frames(qr)[3, :3, 3]
        ip["link"] = 3
        ip.setdefault("reach", float(jnp.linalg.norm(robot.tool_frame(qr)[:3, 3] - wrist)))
    return InverseFreeParams(field=curve, frame=task.shape.canvas, **ip)


def build_setup(
    task: DrawingTask,
    method: str = "plain",
    canvas_offset: float = 0.0,
    *,
    periods: int = 2,
    canvas: dict | None = None,
    marker: dict | None = None,
    sensors: dict | None = None,
    heuristic: dict | None = None,
    force: dict | None = None,
    inverse_free: dict | None = None,
    controller: dict | None = None,
    viscous=None,
    encoder_offset=None,
    rate: float = 200.0,
    substeps: int = 4,
    solver: str = "rk4",
    force_noise: float = 0.0,
    seed: int = 0,
    with_inverse_free: bool | None = None,
) -> DrawingSetup:
    """A :class:`~armctl.drawing.DrawingSetup` for ``task`` with the robot's defaults.

    The dictionaries override fields of :class:`~armctl.contact.Canvas`,
    :class:`~armctl.contact.MarkerHolder`, :class:`~armctl.hardware.WristForceSensors`,
    :class:`~armctl.drawing.HeuristicParams`, :class:`~armctl.drawing.ForceControlParams`,
    the inverse-free law's gains (:data:`armctl.drawing.INVERSE_FREE_GAINS`) and the
    controller gains (``alpha``, ``beta``, ``Kc``, ``Rc``).  A joint-reference method needs
    a task with a fit (not ``fit = "none"``).  ``with_inverse_free`` (default: for the
    ``inverse_free`` method only) includes the inverse-free law's settings, and so its law
    in the compiled loop: set-ups run together in one batch must all have them or none.
    """
    if not (isinstance(periods, int) and periods >= 2):
        raise InputError(f"periods must be an integer >= 2 (one lap to calibrate), got {periods!r}")
    d = ROBOTS[task.robot_name]
    robot = task.robot
    T = task.period
    gains = {k: d[k] for k in ("alpha", "beta", "Kc", "Rc")}
    gains.update(controller or {})
    ctrl = SaturatedPBC(robot=robot, **gains)
    plant = Plant(robot, viscous=d["viscous"] if viscous is None else viscous)
    cv = {"present_from": T, "arrival": min(ARRIVAL, 0.25 * T), "offset": canvas_offset}
    cv.update(canvas or {})
    cv["frame"] = task.shape.canvas
    hk = d["heuristic"]
    cal_end = float(cv["present_from"]) - float(cv["arrival"])
    hp = {"kind": hk, "limits": "thesis"}
    hp.update({"calibrate": (0.0, cal_end), "start": float(cv["present_from"])})
    hp.update(heuristic or {})
    hp["limits"] = resolve_limits(hp["limits"], task)
    fp = {"start": float(cv["present_from"])}
    fp.update(force or {})
    if task.fit is None and task.notes.get("fit") == "none" and method not in INVERSE_FREE_METHODS:
        raise InputError(
            f"the {method} method tracks a joint reference: it needs inverse kinematics and a "
            "fit (fit 'none' serves the inverse_free method only)"
        )
    if with_inverse_free is None:
        with_inverse_free = method in INVERSE_FREE_METHODS
    if method in INVERSE_FREE_METHODS and not with_inverse_free:
        raise InputError(f"the {method} method needs its settings (with_inverse_free=True)")
    ifp = _inverse_free_params(task, inverse_free) if with_inverse_free else None
    if method in INVERSE_FREE_METHODS:
        q0 = jnp.asarray(d["ready"], dtype=float)
        qd0 = jnp.zeros(robot.n)
    else:
        q0 = jnp.asarray(task.reference.position(0.0))
        qd0 = jnp.asarray(task.reference.sample(0.0).qd)
    return DrawingSetup(
        plant=plant,
        controller=ctrl,
        reference=task.reference,
        q0=q0,
        canvas=Canvas(**cv),
        marker=MarkerHolder(**(marker or {})),
        sensors=WristForceSensors(**(sensors or {})),
        wrist=WristModel(kind=d["wrist"]),
        method=method_code(method),
        heuristic=HeuristicParams(**hp),
        force=ForceControlParams(**fp),
        inverse_free=ifp,
        qd0=qd0,
        encoder_offset=None if encoder_offset is None else jnp.asarray(encoder_offset, dtype=float),
        duration=periods * T,
        rate=rate,
        substeps=substeps,
        solver=solver,
        force_noise=force_noise,
        seed=seed,
    )
