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

The experiment laws (``gravity_compensation`` (5.10), ``phased`` controllers, the
``sinusoid`` reference (5.12)) are entries of the one registry (:mod:`.._types`).
"""

from typing import Any

import jax
import numpy as np

from ...errors import InputError, ScenarioError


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


def running_period(scn, setup, name: str):
    """The real-time loop's running period ``[hardware] period`` names: None for the JAX
    function (the loop's own), or the generated C of the scenario's loop (:mod:`armctl.cgen`,
    compiled once per structure into the cache)."""
    if name == "jax":
        return None
    from ... import cgen

    loop = cgen.ClosedLoop(
        setup.plant, setup.controller, setup.reference, dict(setup.sim), model=scn.model,
        q0=setup.q0, qd0=setup.qd0, name=scn.name, description=scn.description,
    )  # fmt: skip
    return cgen.compiled_running(cgen.load(loop))


def run_experiment(scn, setup, on_time=None):
    """Run an experiment scenario through the real-time loop: ``(LoopResult, backend)``.

    ``on_time(t)``: the loop's progress in simulated seconds (:func:`armctl.hardware.run_loop`)."""
    from ...hardware import run_loop

    backend, safety = build_backend(scn, setup)
    d = scn.data
    hw = d["hardware"]
    period = running_period(scn, setup, hw["period"])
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
