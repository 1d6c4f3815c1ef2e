"""Experiment scenarios: ``[simulation] mode = "experiment"`` runs through the hardware loop.

The PERA's experiments (000 §5.3) ran at 200 Hz through its boards.  An experiment
scenario runs the *same* code that would drive the real arm: the real-time loop
(:func:`armctl.hardware.run_loop`) with its safety layer, torques -> counts by the
actuation chain, against the simulated PERA backend (the plant with friction, Table 3.7
encoders with a start-up offset, counts -> torques by the inverse chain)::

    [simulation]
    mode = "experiment"        # duration, rate, solver, substeps as for "sampled"

    [hardware]                 # all optional
    offset = "random"          # encoder start-up offset: "random" (drawn from seed) or "none"
    seed = 0
    noise = 0.0                # encoder noise, counts (std)
    elbow_yaw = 0.0            # the simulated arm's (rigid) elbow-yaw angle Y_E, rad
    watchdog_misses = 5        # the watchdog (counted in real time only)
    realtime = false           # true: wall-clock 200 Hz, as on the arm
    period = "jax"             # or "c": the generated C period (armctl.codegen)

This module also registers the experiment laws: ``gravity_compensation`` (5.10),
``phased`` controllers (SPR initialisation then tracking, §5.3.2–5.3.4) and the
``sinusoid`` reference (5.12).
"""

from typing import Any

import jax
import numpy as np

from ...control import GravityCompensation, PhasedController
from ...errors import InputError, ScenarioError
from ...references import Sinusoid
from .._schema import Key
from .._types._phased import phases_nested
from .._types._registry import (
    CONTROLLERS,
    ControllerType,
    ReferenceType,
    Table,
    register_controller,
    register_reference,
    vector,
)


def _per_joint(v, n: int):
    a = np.asarray(v, dtype=float)
    return np.broadcast_to(a, (n,)).copy()


def _sinusoid(n: int, r: Table) -> Sinusoid:
    return Sinusoid(
        amplitude=vector(r["amplitude"]),
        omega=_per_joint(r["omega"], n),
        offset=_per_joint(r["offset"], n),
        phase=_per_joint(r["phase"], n),
    )


register_reference(
    "sinusoid",
    ReferenceType(
        build=_sinusoid,
        keys={
            "amplitude": Key("vector", required=True, per_joint=True, doc="amplitude, rad"),
            "omega": Key(
                "number_or_vector", required=True, per_joint=True, doc="angular frequency, rad/s"
            ),
            "offset": Key("number_or_vector", default=0.0, per_joint=True, doc="offset, rad"),
            "phase": Key("number_or_vector", default=0.0, per_joint=True, doc="phase, rad"),
        },
        doc="q_d = offset + amplitude sin(omega t + phase) (the SPR initialisation, 000 eq 5.12)",
    ),
)

register_controller(
    "gravity_compensation",
    ControllerType(
        build=lambda model, c: GravityCompensation(robot=model),
        keys={},
        doc="u = dV/dq(q): the arm should stay where it is put (000 eq 5.10)",
    ),
)


def _phased_controller(model, c: Table) -> PhasedController:
    laws = tuple(CONTROLLERS[p["type"]].build(model, p) for p in c["phases"])
    try:
        return PhasedController(
            controllers=laws, starts=tuple(float(p["start"]) for p in c["phases"])
        )
    except InputError as err:
        raise ScenarioError(f"[controller]: {err}") from None


register_controller(
    "phased",
    ControllerType(
        build=_phased_controller,
        keys={"phases": Key("tables", required=True, doc="[[controller.phases]] tables")},
        doc="one law per phase, x_c reset at each switch (000 sections 5.3.2-5.3.4)",
        nested=phases_nested(CONTROLLERS),
    ),
)

#: ``[hardware]``: the simulated arm and the safety layer of an experiment scenario.
HARDWARE_KEYS: dict[str, Key] = {
    "offset": Key(
        "str",
        default="random",
        choices=("random", "none"),
        doc="encoder start-up offset (000 section 3.7.2): drawn from 'seed', or none",
    ),
    "seed": Key("int", default=0, doc="random seed of the offset and the noise"),
    "noise": Key("number", default=0.0, doc="encoder noise, counts (standard deviation)"),
    "elbow_yaw": Key(
        "number", default=0.0, doc="the simulated arm's rigid elbow-yaw angle Y_E, rad"
    ),
    "watchdog_misses": Key(
        "int", default=5, positive=True, doc="misses in 20 periods that hold the arm"
    ),
    "realtime": Key("bool", default=False, doc="run in wall-clock time, as on the arm"),
    "period": Key(
        "str",
        default="jax",
        choices=("jax", "c"),
        doc="the running period: the JAX function, or the generated C (armctl.codegen)",
    ),
}


def build_backend(scn, setup) -> tuple[Any, Any]:
    """The simulated PERA and its safety layer for an experiment scenario."""
    from ...hardware import SafetyLayer, SimulatedPeraBackend, joint_map, pera_chain
    from ...sim import Plant

    d = scn.data
    hw, sim = d["hardware"], d["simulation"]
    where = scn.path.name if scn.path else scn.name
    if hw["noise"] < 0:
        raise ScenarioError(f"{where}: [hardware] noise must be non-negative")
    chain = pera_chain()
    try:
        jmap = joint_map(scn.robot, chain)
    except InputError as err:
        raise ScenarioError(f"{where}: mode 'experiment' drives a PERA: {err}") from None
    q_arm = np.zeros(len(chain.joints))
    q_arm[chain.joint_index("Y_E")] = hw["elbow_yaw"]
    plant = Plant(
        robot=setup.plant.robot,
        viscous=setup.plant.viscous,
        coulomb=setup.plant.coulomb,
        coulomb_velocity=setup.plant.coulomb_velocity,
        saturate=False,  # the boards saturate, in counts
        sensors="position",
    )
    key = jax.random.PRNGKey(hw["seed"])
    try:
        backend = SimulatedPeraBackend(
            plant,
            setup.q0,
            setup.qd0,
            rate=sim["rate"],
            substeps=sim["substeps"],
            solver=sim["solver"],
            chain=chain,
            q_arm=q_arm,
            offset=None if hw["offset"] == "random" else np.zeros(len(chain.joints)),
            key=key,
            noise=hw["noise"],
        )
    except InputError as err:
        raise ScenarioError(f"{where}: [hardware] {err}") from None
    safety = SafetyLayer(
        chain, jmap, rate=sim["rate"], robot=scn.model, watchdog_misses=hw["watchdog_misses"]
    )
    return backend, safety


def run_experiment(scn, setup, on_time=None):
    """Run an experiment scenario through the real-time loop: ``(LoopResult, backend)``.

    ``on_time(t)``: the loop's progress in simulated seconds (:func:`armctl.hardware.run_loop`)."""
    from ...hardware import run_loop
    from .._types._backends import period_backend

    backend, safety = build_backend(scn, setup)
    d = scn.data
    hw = d["hardware"]
    period = None if hw["period"] == "jax" else period_backend(hw["period"])(scn)
    res = run_loop(
        backend,
        setup.controller,
        setup.reference,
        duration=d["simulation"]["duration"],
        rate=d["simulation"]["rate"],
        realtime=d["hardware"]["realtime"],
        safety=safety,
        robot=scn.model,
        compile_period=period,
        on_time=on_time,
    )
    return res, backend
