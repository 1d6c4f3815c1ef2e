"""The drawing kind of scenario: a shape on a canvas (``armctl run``, ``armctl draw``).

A scenario file with a ``[shape]`` table is a drawing scenario.  It is read by
:func:`armctl.scenario.load_scenario` like every other kind, with the same validation
helpers (:mod:`armctl.scenario._schema`: one :class:`~armctl.errors.ScenarioError` per
mistake, naming the file, line and key, with a did-you-mean for a misspelt key), and gives
a :class:`~armctl.scenario.Scenario` of kind ``"drawing"``.  The format is documented in
``docs/drawing.md``; every table but ``description``, ``[robot]`` and ``[shape]`` is
optional::

    description = "one line"
    [robot]      name = "pera3"                   # pera3 | pera5
    [shape]      type = "circle"                  # circle | lemniscate | heart | points | parametric
                 period = 15                      # + the type's keys (radius, center, ...)
    [fit]        method = "fourier"               # fourier | polynomial | thesis (pera5 circle) | none
    [canvas]     offset = 0.0                     # m; + stiffness, damping, friction, tilt, ...
    [marker]     extension = 0.004                # m; + stiffness, preload, travel, ink_threshold
    [sensors]    noise = 0                        # wrist force sensors: noise, bias, drift
    [controller] alpha = [11, 2, 6]               # gains override: alpha, beta, Kc, Rc
    [plant]      viscous = [10, 1, 1]             # N m s/rad
    [drawing]    methods = ["plain", "heuristic", "force", "inverse_free"]; periods = 2; offsets
    [heuristic]  limits = "thesis"                # thesis | calibrated | [4 numbers]; step, window
    [force]      target = 1.0                     # N; gain, max_rate, max_offset, filter_tau
    [inverse_free] drive = 4.0                    # N; the inverse-free law's gains (below)

``fit = "none"`` solves no inverse kinematics; it is what a scenario whose every method is
``inverse_free`` uses, whatever its ``[fit]`` says (the method needs no joint reference).
    [simulation] rate = 200; substeps = 2; solver = "rk4"; seed = 0; force_noise = 0
"""

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ...drawing import (
    FORMS,
    INVERSE_FREE_GAINS,
    INVERSE_FREE_METHODS,
    METHODS,
    THESIS_LIMITS,
    build_setup,
    default_canvas_frame,
    drawing_task,
)
from ...errors import ArmctlError, ScenarioError
from ...references import CanvasFrame, Circle, Heart, Lemniscate, ParametricShape, PolylineShape
from ...robots import get_robot
from .._schema import Key, Source, check_lengths, check_value


@dataclass(frozen=True)
class ShapeType:
    """A ``[shape] type``: its keys besides ``type`` and ``period``, and
    ``build(table, robot_name, canvas_frame)`` -> the shape."""

    keys: dict[str, Key]
    build: Callable[[dict[str, Any], str, CanvasFrame], Any]
    doc: str = ""


def _circle(s: dict, robot: str, frame: CanvasFrame):
    radius = s.get("radius", 0.14 if robot == "pera5" else 0.2)  # (5.3); PERA-5 (5.40)
    return Circle(
        radius=radius,
        period=s["period"],
        center=tuple(s.get("center", (0.0, -0.32))),
        canvas=frame,
    )


def _lemniscate(s: dict, robot: str, frame: CanvasFrame):
    kw = {k: s[k] for k in ("half_width", "half_height") if k in s}
    return Lemniscate(
        period=s["period"], center=tuple(s.get("center", (0.0, -0.36))), canvas=frame, **kw
    )


def _heart(s: dict, robot: str, frame: CanvasFrame):
    kw = {k: s[k] for k in ("scale", "shift") if k in s}
    return Heart(period=s["period"], center=tuple(s.get("center", (0.0, -0.4))), canvas=frame, **kw)


#: ``[shape] type`` -> its keys and builder.
SHAPES: dict[str, ShapeType] = {
    "circle": ShapeType(
        keys={
            "radius": Key("number", positive=True, doc="radius r, m (default 0.2; pera5 0.14)"),
            "center": Key("vector", doc="centre (u, v) on the canvas, m (default (0, -0.32))"),
        },
        build=_circle,
        doc="the circle of 000 (5.3)-(5.5)",
    ),
    "lemniscate": ShapeType(
        keys={
            "half_width": Key("number", positive=True, doc="a_u of (5.19), m (default 0.16)"),
            "half_height": Key("number", positive=True, doc="a_v of (5.19), m (default 0.2)"),
            "center": Key("vector", doc="centre (u, v), m (default (0, -0.36))"),
        },
        build=_lemniscate,
        doc="the lemniscate of 000 (5.19)",
    ),
    "heart": ShapeType(
        keys={
            "scale": Key("number", positive=True, doc="a of (5.22), m per unit (default 1/80)"),
            "center": Key("vector", doc="(u0, v0), m (default (0, -0.4))"),
            "shift": Key("number", doc="time shift t' = t - shift, s (default T/2, Appendix F)"),
        },
        build=_heart,
        doc="the heart of 000 (5.22)",
    ),
    "points": ShapeType(
        keys={"points": Key("matrix", required=True, doc="closed polygon [[u, v], ...], m")},
        build=lambda s, robot, frame: PolylineShape(s["points"], period=s["period"], canvas=frame),
        doc="a closed polygon",
    ),
    "parametric": ShapeType(
        keys={
            "u": Key("str", required=True, doc="u(t), m, a safe expression in t"),
            "v": Key("str", required=True, doc="v(t), m, a safe expression in t"),
        },
        build=lambda s, robot, frame: ParametricShape(
            u_expr=s["u"], v_expr=s["v"], period=s["period"], canvas=frame
        ),
        doc="u(t), v(t) as safe expressions",
    ),
}
#: The keys every shape has.
COMMON_SHAPE_KEYS = {
    "type": Key("str", required=True, choices=tuple(SHAPES)),
    "period": Key("number", default=15.0, positive=True, doc="time of one lap, s"),
}


def shape_keys(kind: str) -> dict[str, Key]:
    """The keys of a ``[shape]`` of type ``kind`` (``type`` and ``period`` included)."""
    return {**COMMON_SHAPE_KEYS, **SHAPES[kind].keys}


#: The inverse-free gains that must be positive (the others may be 0: e.g. no gyroscopic term).
_POSITIVE_GAINS = (
    "stiffness",
    "normal_stiffness",
    "max_force",
    "gyro_speed",
    "speed",
    "convergence",
    "point_damping",
)

#: The fixed tables of a drawing scenario (``[shape]`` is typed: :data:`SHAPES`).
DRAWING_TABLES: dict[str, dict[str, Key]] = {
    "robot": {"name": Key("str", required=True, choices=("pera3", "pera5"))},
    "fit": {
        "method": Key(
            "str", choices=("fourier", "polynomial", "thesis", "none"), doc="joint reference"
        ),
        "harmonics": Key("int", positive=True, doc="Fourier terms (default: the fewest for 10 um)"),
        "samples": Key("int", default=3001, positive=True, doc="IK samples over one period"),
    },
    "canvas": {
        "offset": Key("number", default=0.0, doc="misplacement along the normal, m (> 0: farther)"),
        "tilt": Key("vector", doc="rotation about the canvas u and v axes, rad"),
        "origin": Key("vector", doc="a point of the plane, m (default the robot's plane)"),
        "normal": Key("vector", doc="unit normal into the board (default +x)"),
        "u_axis": Key("vector", doc="first in-plane axis (default world y)"),
        "stiffness": Key("number", positive=True, doc="k_c, N/m"),
        "damping": Key("number", doc="b_c, N s/m"),
        "friction": Key("number", doc="Coulomb mu"),
        "slip_velocity": Key("number", positive=True, doc="friction regularisation, m/s"),
        "arrival": Key("number", doc="s the canvas takes to arrive"),
        "approach": Key("number", doc="m it arrives from"),
    },
    "marker": {
        "extension": Key("number", doc="free tip past the tool point, m"),
        "stiffness": Key("number", positive=True, doc="holder spring k_s, N/m"),
        "preload": Key("number", doc="spring preload, N"),
        "travel": Key("number", doc="spring travel, m"),
        "ink_threshold": Key("number", doc="normal force that leaves ink, N"),
    },
    "sensors": {
        "noise": Key("number", doc="wrist sensor noise, counts (std)"),
        "bias": Key("vector", doc="reading at zero load, counts"),
        "drift": Key("vector", doc="counts per second"),
    },
    "controller": {
        "alpha": Key("vector", per_joint=True, positive=True, doc="saturation levels, N m"),
        "beta": Key("vector", per_joint=True, positive=True, doc="slopes, 1/rad"),
        "Kc": Key("matrix", per_joint=True, doc="K_c (diagonal as a list)"),
        "Rc": Key("matrix", per_joint=True, doc="R_c (diagonal as a list)"),
    },
    "plant": {
        "viscous": Key("number_or_vector", per_joint=True, doc="viscous friction, N m s/rad")
    },
    "drawing": {
        "periods": Key(
            "int", default=2, positive=True, doc="laps: one to calibrate, the rest drawn"
        ),
        "offsets": Key("vector", doc="canvas offsets to compare, m (default [canvas.offset])"),
        "methods": Key("any", doc="a method name or a list of them (default every method)"),
    },
    "heuristic": {
        "step": Key("number", positive=True, doc="c change per sample, rad (0.002)"),
        "window": Key("int", positive=True, doc="moving-average samples M (200)"),
        "time_offset": Key("number", doc="added to t for the limits, s (5)"),
        "limits": Key("any", doc="a name (thesis, calibrated, ...) or 4 numbers"),
    },
    "force": {
        "target": Key("number", positive=True, doc="axial marker force, N"),
        "gain": Key("number", positive=True, doc="m/(N s)"),
        "max_rate": Key("number", positive=True, doc="m/s"),
        "max_offset": Key("number", positive=True, doc="m"),
        "filter_tau": Key("number", doc="force filter time constant, s"),
    },
    "inverse_free": {
        **{
            k: Key("number", positive=k in _POSITIVE_GAINS, doc=doc)
            for k, doc in INVERSE_FREE_GAINS.items()
            if k != "joint_damping"
        },
        "joint_damping": Key(
            "number_or_vector", per_joint=True, doc=INVERSE_FREE_GAINS["joint_damping"]
        ),
        "form": Key("str", choices=FORMS, doc="tangent (not passive off the curve) | passive"),
    },
    "simulation": {
        "rate": Key("number", default=200.0, positive=True, doc="controller rate, Hz"),
        "substeps": Key("int", default=2, positive=True, doc="plant steps per sample"),
        "solver": Key(
            "str", default="rk4", choices=("euler", "heun", "rk4", "tsit5", "dopri5", "dopri8")
        ),
        "seed": Key("int", default=0, doc="seed of the sensor noises"),
        "force_noise": Key("number", default=0.0, doc="load-cell noise, N (std)"),
    },
}


def _methods(value: Any, src: Source) -> list[str]:
    where = src.where(("drawing", "methods"))
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
        raise ScenarioError(f"{where}: expected a list of method names ({', '.join(METHODS)})")
    for v in value:
        check_value(Key("str", choices=METHODS), v, where)
    return list(value)


def _limits(value: Any, src: Source) -> Any:
    where = src.where(("heuristic", "limits"))
    if isinstance(value, str):
        return check_value(
            Key("str", choices=("thesis", "calibrated", *THESIS_LIMITS)), value, where
        )
    nums = check_value(Key("vector"), value, where)
    if len(nums) != 4:
        raise ScenarioError(
            f"{where}: expected 4 numbers (l1 slope, l1 offset, l2 slope, l2 offset)"
        )
    return nums


def check_drawing(out: dict[str, Any], src: Source) -> None:
    """What a drawing scenario's sections must hold together, after each is checked: the
    methods, at least two laps, the heuristic's limits, per-joint lengths for the robot's
    joints, and the sizes of points and vectors."""
    d = out["drawing"]
    d["methods"] = _methods(d.get("methods", list(METHODS)), src)
    if d["periods"] < 2:
        raise ScenarioError(f"{src.where(('drawing', 'periods'))}: at least 2 (one lap calibrates)")
    if "limits" in out["heuristic"]:
        out["heuristic"]["limits"] = _limits(out["heuristic"]["limits"], src)
    robot = out["robot"]["name"]
    n = get_robot(robot).n
    for section in ("controller", "plant", "inverse_free"):
        check_lengths(out[section], DRAWING_TABLES[section], n, robot, (section,), src)
    if "center" in out["shape"] and len(out["shape"]["center"]) != 2:
        raise ScenarioError(f"{src.where(('shape', 'center'))}: expected 2 numbers (u, v)")
    for key in ("origin", "normal", "u_axis"):
        if key in out["canvas"] and len(out["canvas"][key]) != 3:
            raise ScenarioError(f"{src.where(('canvas', key))}: expected 3 numbers (x, y, z)")
    if "tilt" in out["canvas"] and len(out["canvas"]["tilt"]) != 2:
        raise ScenarioError(
            f"{src.where(('canvas', 'tilt'))}: expected 2 angles (about u, about v)"
        )
    if out["shape"]["type"] == "points":
        pts = out["shape"]["points"]
        if not (
            isinstance(pts, list) and pts and all(isinstance(p, list) and len(p) == 2 for p in pts)
        ):
            raise ScenarioError(
                f"{src.where(('shape', 'points'))}: expected a list of [u, v] pairs"
            )


def build_shape(data: dict, robot_name: str):
    """The shape object of a resolved ``[shape]`` (and ``[canvas]`` plane) table."""
    s, cv = data["shape"], data["canvas"]
    frame = default_canvas_frame(robot_name)
    if any(k in cv for k in ("origin", "normal", "u_axis")):
        frame = CanvasFrame(
            origin=cv.get("origin", tuple(float(x) for x in frame.origin)),
            normal=cv.get("normal", (1.0, 0.0, 0.0)),
            u_axis=cv.get("u_axis"),
        )
    try:
        return SHAPES[s["type"]].build(s, robot_name, frame)
    except ArmctlError as err:
        raise ScenarioError(f"[shape] {err}") from None


def scenario_runs(scn):
    """(task, list of (method, offset, setup)) for a validated drawing scenario."""
    d = scn.data
    robot = d["robot"]["name"]
    shape = build_shape(d, robot)
    thesis_named = (
        d["shape"]["type"] in ("circle", "lemniscate", "heart")
        and not any(
            k in d["shape"]
            for k in ("radius", "center", "half_width", "half_height", "scale", "shift")
        )
        and d["shape"]["period"] == 15.0
        and not any(k in d["canvas"] for k in ("origin", "normal", "u_axis"))
    )
    ik_free = all(m in INVERSE_FREE_METHODS for m in d["drawing"]["methods"])
    default_fit = "thesis" if robot == "pera5" and d["shape"]["type"] == "circle" else "fourier"
    # no method needs a joint reference: no inverse kinematics, whatever [fit] says
    fit = "none" if ik_free else d["fit"].get("method", default_fit)
    where = scn.path.name if scn.path else scn.name
    try:
        task = drawing_task(
            robot,
            d["shape"]["type"] if thesis_named else shape,
            fit=fit,
            harmonics=d["fit"].get("harmonics"),
            samples=d["fit"]["samples"],
        )
    except ArmctlError as err:
        raise type(err)(f"{where}: {err}") from None
    canvas = {
        k: v for k, v in d["canvas"].items() if k not in ("offset", "origin", "normal", "u_axis")
    }
    offsets = d["drawing"].get("offsets", [d["canvas"]["offset"]])
    sim = d["simulation"]
    runs = []
    for off in offsets:
        for method in d["drawing"]["methods"]:
            try:
                setup = build_setup(
                    task,
                    method,
                    off,
                    periods=d["drawing"]["periods"],
                    canvas=canvas,
                    marker=d["marker"],
                    sensors={
                        k: (tuple(v) if isinstance(v, list) else v) for k, v in d["sensors"].items()
                    },
                    heuristic=d["heuristic"],
                    force=d["force"],
                    inverse_free=d["inverse_free"],
                    controller=d["controller"],
                    viscous=d["plant"].get("viscous"),
                    rate=sim["rate"],
                    substeps=sim["substeps"],
                    solver=sim["solver"],
                    force_noise=sim["force_noise"],
                    seed=sim["seed"],
                    with_inverse_free=any(
                        m in INVERSE_FREE_METHODS for m in d["drawing"]["methods"]
                    ),
                )
            except ArmctlError as err:
                raise ScenarioError(f"{where}: {err}") from None
            runs.append((method, float(off), setup))
    return task, runs


#: The methods ``armctl draw --method all`` compares.
ALL_DRAWING_METHODS = ("plain", "heuristic", "force", "inverse_free")


def drawing_scenario_data(
    shape: str,
    *,
    robot: str = "pera3",
    methods=("plain",),
    offset: float = 0.0,
    fit: str | None = None,
    periods: int = 2,
    period: float = 15.0,
    limits: str | None = None,
) -> dict[str, Any]:
    """The scenario table of a thesis shape drawn by a built-in robot (``armctl draw SHAPE``),
    as a scenario file would hold it: ``load`` it with
    :func:`armctl.scenario.scenario_from_dict`."""
    raw: dict[str, Any] = {
        "description": f"{robot} draws the {shape} ({', '.join(methods)})",
        "robot": {"name": robot},
        "shape": {"type": shape, "period": float(period)},
        "drawing": {"methods": list(methods), "periods": int(periods), "offsets": [offset]},
    }
    if fit is not None:
        raw["fit"] = {"method": fit}
    if limits is not None:
        raw["heuristic"] = {"limits": limits}
    return raw
