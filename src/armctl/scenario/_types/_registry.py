"""The controller and reference types a scenario file may name, and how each is built.

``CONTROLLERS`` maps ``[controller] type`` to a :class:`ControllerType`,
``REFERENCES`` maps ``[reference] type`` to a :class:`ReferenceType`.  Each entry
lists its keys (:class:`~armctl.scenario._schema.Key`) and a ``build`` function that
receives the checked, resolved table (numbers as floats, lists as lists) and
returns the object.  See :mod:`armctl.scenario` for how to add a type.
"""

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import jax.numpy as jnp
from jaxtyping import Array

from ...control import (
    PBC,
    PDPBC,
    AbstractController,
    ElbowYawCompensation,
    JointPD,
    SaturatedPBC,
    VariableGainPBC,
)
from ...references import CircleReference, SetPoint
from ...robots import AbstractRobot
from .._schema import Key, Source

Table = dict[str, Any]


@dataclass(frozen=True)
class ControllerType:
    """A controller a scenario can name.

    - ``build(model, table)``: the controller for the internal ``model`` robot and
      the checked ``[controller]`` table (``type`` included).
    - ``keys``: the keys of ``[controller]`` besides ``type``.
    - ``doc``: one line (the law and the theorem it implements).
    - ``saturated``: the law has an ``alpha`` that the saturation bound
      (:func:`armctl.control.alpha_bound`) applies to; ``armctl run`` checks it.
    - ``nested``: as for :class:`ReferenceType` (the ``phased`` controller).
    - ``report(model, table, trajectory) -> dict``: the metrics of a run that matter for
      this law beyond the joint-tracking ones (a task-space law's path deviation, ...);
      they go into the run's record and its summary.  ``None``: joint tracking only.
    - ``figure(model, tables, trajectories, labels, title) -> (file name, Figure)``: the
      law's own figure of one run or of a sweep's runs (the path over the velocity field,
      ...); ``tables``: each run's ``[controller]`` table.
    - ``comparison(model, groups, title) -> (file name, Figure)``: the law's figure of a
      sweep with ``panels``, one panel per group ``(panel title, tables, trajectories,
      labels)`` side by side (001 Figures 3.2 and 3.8).
    """

    build: Callable[[AbstractRobot, Table], AbstractController]
    keys: Mapping[str, Key]
    doc: str
    saturated: bool = False
    nested: Callable[[Table, tuple, Source, int | None, str], Table] | None = None
    report: Callable[[AbstractRobot, Table, Any], dict[str, Any]] | None = None
    figure: Callable[[AbstractRobot, list, list, list, str], tuple[str, Any]] | None = None
    comparison: Callable[[AbstractRobot, list, str], tuple[str, Any]] | None = None


@dataclass(frozen=True)
class ReferenceType:
    """A joint reference a scenario can name.

    - ``build(n, table)``: the reference for an ``n``-joint robot from the checked
      ``[reference]`` table.
    - ``keys``, ``doc``: as for :class:`ControllerType`.
    - ``period(table)``: the time over which the reference repeats (s), or None;
      the saturation bound is evaluated over one period (else over the run).
    - ``nested(table, path, source, n, robot)``: for a type whose keys hold tables
      of their own (``phased``): checks them and returns the resolved table.  It is
      called once with ``n=None`` (keys and types) and once with the robot's ``n``
      (per-joint lengths).
    """

    build: Callable[[int, Table], Any]
    keys: Mapping[str, Key]
    doc: str
    period: Callable[[Table], float | None] = lambda table: None
    nested: Callable[[Table, tuple, Source, int | None, str], Table] | None = None


def matrix(value: list) -> Array:
    """A gain written as a diagonal (list) or a full matrix (list of rows), as an array."""
    a = jnp.asarray(value, dtype=float)
    return jnp.diag(a) if a.ndim == 1 else a


def vector(value: list) -> Array:
    """A per-joint list as an array."""
    return jnp.asarray(value, dtype=float)


def _spd(doc: str) -> Key:
    return Key("matrix", required=True, per_joint=True, doc=doc)


def _vec(doc: str, positive: bool = True) -> Key:
    return Key("vector", required=True, per_joint=True, positive=positive, doc=doc)


def _saturated_pbc(model: AbstractRobot, c: Table) -> AbstractController:
    law = SaturatedPBC(
        robot=model,
        alpha=vector(c["alpha"]),
        beta=vector(c["beta"]),
        Kc=matrix(c["Kc"]),
        Rc=matrix(c["Rc"]),
    )
    if c.get("elbow_yaw_compensation"):
        return ElbowYawCompensation(inner=law, elbow_yaw=0.0)  # Y_E set at start-up
    return law


def _variable_gain_pbc(model: AbstractRobot, c: Table) -> AbstractController:
    n = model.n
    alpha = vector(c["alpha"])

    def per_joint(v):
        return jnp.broadcast_to(jnp.asarray(v, dtype=float), (n,))

    return VariableGainPBC(
        robot=model,
        alpha=alpha,
        beta=vector(c["beta"]),
        Kc=matrix(c["Kc"]),
        Rc=matrix(c["Rc"]),
        beta_min=vector(c["beta"] if c.get("beta_min") is None else c["beta_min"]),
        error_scale=per_joint(c["error_scale"]),
        torque_margin=per_joint(c["torque_margin"]),
        alpha_min=alpha / 10 if c.get("alpha_min") is None else per_joint(c["alpha_min"]),
        smoothing=c["smoothing"],
        beta_shape=c["beta_shape"],
        alpha_schedule=c["alpha_schedule"],
    )


CONTROLLERS: dict[str, ControllerType] = {
    "saturated_pbc": ControllerType(
        build=lambda model, c: _saturated_pbc(model, c),
        keys={
            "alpha": _vec("saturation levels alpha_i > 0, N m (000 eq 4.42)"),
            "beta": _vec("saturation slopes beta_i > 0, 1/rad"),
            "Kc": _spd("controller-state stiffness K_c = K_c^T > 0 (diagonal as a list)"),
            "Rc": _spd("controller-state damping R_c = R_c^T > 0 (diagonal as a list)"),
            "elbow_yaw_compensation": Key(
                "bool",
                default=False,
                doc="rotate the wrist terms by the elbow-yaw angle Y_E (000 eq 5.47, 5 DoF)",
            ),
        },
        doc="saturated PBC without velocity measurements (000 Theorem 4.3)",
        saturated=True,
    ),
    "variable_gain_pbc": ControllerType(
        build=lambda model, c: _variable_gain_pbc(model, c),
        keys={
            "alpha": _vec(
                "cap on alpha_i(t) (the constant alpha with alpha_schedule 'fixed'), N m"
            ),
            "beta": _vec("slope beta_i(0) of the saturation for small errors, 1/rad"),
            "Kc": _spd("controller-state stiffness K_c = K_c^T > 0 (diagonal as a list)"),
            "Rc": _spd("controller-state damping R_c = R_c^T > 0 (diagonal as a list)"),
            "beta_min": Key(
                "vector",
                per_joint=True,
                positive=True,
                doc="slope for large errors, <= beta, 1/rad (default: beta, a constant beta)",
            ),
            "error_scale": Key(
                "number_or_vector",
                default=0.1,
                positive=True,
                doc="error scale e_0 of beta(z), rad",
            ),
            "beta_shape": Key(
                "str", default="tanh", choices=("tanh", "gaussian"), doc="shape of beta(z)"
            ),
            "alpha_schedule": Key(
                "str",
                default="fixed",
                choices=("fixed", "authority"),
                doc="alpha(t) = smoothmin(alpha, tau_max - |dV/dq(q_d) + gamma| - torque_margin)",
            ),
            "torque_margin": Key(
                "number_or_vector",
                default=0.0,
                doc="torque kept for gravity off the reference, N m",
            ),
            "alpha_min": Key(
                "number_or_vector",
                positive=True,
                doc="floor of alpha(t), N m (default: alpha / 10)",
            ),
            "smoothing": Key(
                "number", default=0.05, positive=True, doc="width of the smooth minimum, N m"
            ),
        },
        doc="saturated PBC with beta(z) and alpha(t) (000 Theorem 4.3, section 6.2 future work)",
    ),
    "pbc": ControllerType(
        build=lambda model, c: PBC(
            robot=model, KI=matrix(c["KI"]), Kc=matrix(c["Kc"]), Rc=matrix(c["Rc"])
        ),
        keys={
            "KI": _spd("proportional gain on z = q~ + x_c, K_I = K_I^T > 0, N m/rad"),
            "Kc": _spd("controller-state stiffness K_c = K_c^T > 0"),
            "Rc": _spd("controller-state damping R_c = R_c^T > 0"),
        },
        doc="PBC without velocity measurements (000 Theorem 4.2)",
    ),
    "pd_pbc": ControllerType(
        build=lambda model, c: PDPBC(robot=model, Kp=matrix(c["Kp"]), Kd=matrix(c["Kd"])),
        keys={
            "Kp": _spd("position gain K_p = K_p^T > 0, N m/rad"),
            "Kd": _spd("velocity gain K_d = K_d^T > 0, N m s/rad"),
        },
        doc="PD passivity-based control, needs velocities (000 Theorem 4.1)",
    ),
    "joint_pd": ControllerType(
        build=lambda model, c: JointPD(
            robot=model,
            Kp=vector(c["Kp"]),
            Kd=vector(c["Kd"]),
            gravity_compensation=c["gravity_compensation"],
        ),
        keys={
            "Kp": _vec("position gain per joint, N m/rad", positive=False),
            "Kd": _vec("velocity gain per joint, N m s/rad", positive=False),
            "gravity_compensation": Key(
                "bool", default=False, doc="add dV/dq(q) (the original PERA code has none)"
            ),
        },
        doc="independent joint PD, the PERA's original controller (000 Table 3.8)",
    ),
}


def _circle(n: int, r: Table) -> CircleReference:
    return CircleReference(
        radius=r["radius"], period=r["period"], length=r["length"], n=n, wrist=r["wrist"]
    )


REFERENCES: dict[str, ReferenceType] = {
    "circle": ReferenceType(
        build=_circle,
        keys={
            # defaults: the PERA-3 circle of 000 eq (5.1)/(5.2)
            "radius": Key("number", default=0.2, positive=True, doc="circle radius r, m"),
            "period": Key("number", default=15.0, positive=True, doc="period T, s"),
            "length": Key(
                "number",
                default=0.48,
                positive=True,
                doc="lever arm L, m (0.48 PERA-3 (5.2), 0.28 PERA-5 (5.41))",
            ),
            "wrist": Key(
                "bool", default=False, doc="wrist keeps the marker normal to the canvas (5.40)"
            ),
        },
        doc="the PERA circle in joint space (000 eq 5.1; 5.40 with the wrist)",
        period=lambda r: r["period"],
    ),
    "setpoint": ReferenceType(
        build=lambda n, r: SetPoint(q=vector(r["q"])),
        keys={"q": Key("vector", required=True, per_joint=True, doc="constant q_d, rad")},
        doc="set-point regulation, constant q_d (000 section 5.3.2)",
    ),
    # "phased" is added by _phased.py: its phases are references of the other types.
}


def register_controller(name: str, entry: ControllerType) -> None:
    """Add a controller type (refuses to replace an existing one)."""
    if name in CONTROLLERS:
        raise ValueError(f"controller type '{name}' is already registered")
    CONTROLLERS[name] = entry


def register_reference(name: str, entry: ReferenceType) -> None:
    """Add a reference type (refuses to replace an existing one)."""
    if name in REFERENCES:
        raise ValueError(f"reference type '{name}' is already registered")
    REFERENCES[name] = entry
