"""The first stage of tuning: what a run will search, on which plants, against what.

:func:`plan` loads and builds the scenario, refuses in one line what cannot be tuned (a
sweep, a drawing, adaptive steps, a law that wraps others, no joint reference, a law with no
search range), reads the search space from the law's declaration
(:func:`~armctl.tuning.declared_space`) and makes the problem: a
:class:`~armctl.tuning.SimulationProblem`, or for an experiment scenario a
:class:`~armctl.tuning.LoopProblem` on the batched stand-in of its loop, with two more
constraints there: the saturated gain within both the bound (5.7) and the scenario's own
value, and the controller state's Euler step inside the unit circle at the loop's rate.
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import jax.numpy as jnp
import numpy as np

from .._arguments import bool_arg, choice_arg, int_arg, number_arg
from ..control import AbstractController, saturation_bound
from ..errors import InputError, ScenarioError
from ..progress import Progress, as_progress
from ..references import AbstractJointReference
from ..scenario import Scenario, Setup
from ..sim import SimConfig
from ._family import plant_family, scaled_family
from ._metrics import METHODS
from ._problem import OBJECTIVES, AbstractProblem, LoopProblem, Scoring, SimulationProblem
from ._search import LOCAL
from ._space import Gains, Ranges, check_ranges, declared_space
from ._standin import backend_plant, check_standin, standin_from_experiment

#: The settings of ``[simulation]`` a tuning run uses (fixed steps only).
SIM_KEYS = ("t1", "dt", "mode", "rate", "substeps", "solver", "save_every")
#: Sample times over one period of the reference for the saturation bound.
BOUND_SAMPLES = 301


@dataclass(frozen=True)
class TuneOptions:
    """The settings of one tuning run (:func:`armctl.tuning.tune` documents each);
    refused in one line where they make no sense."""

    budget: int
    objective: str = "tracking"
    method: str = "sobol"
    seed: int = 0
    batch: int = 32
    window: float = 1.0
    max_error: float = 0.05
    robust: int = 0
    mass_range: float = 0.2
    viscous_max: float = 0.5
    viscous_scale: float = 0.0
    refine: int = 0
    local: float = LOCAL
    ranges: Ranges = field(default_factory=dict)
    hold: tuple[str, ...] = ()
    accept_worse: bool = False

    def __post_init__(self) -> None:
        fn = "tune"  # each a value of its type first (a wrong type is one line, not a TypeError)
        for name in ("budget", "seed", "batch", "robust", "refine"):
            int_arg(fn, name, getattr(self, name))
        for name in ("window", "max_error", "mass_range", "viscous_max", "viscous_scale", "local"):
            number_arg(fn, name, getattr(self, name))
        choice_arg(fn, "objective", self.objective, OBJECTIVES)
        choice_arg(fn, "method", self.method, METHODS)
        bool_arg(fn, "accept_worse", self.accept_worse)
        if self.objective not in OBJECTIVES:
            raise InputError(
                f"--objective: '{self.objective}' is not one of {', '.join(OBJECTIVES)}"
            )
        if self.method not in METHODS:
            raise InputError(f"--method: '{self.method}' is not one of {', '.join(METHODS)}")
        for flag, count in (("budget", self.budget), ("batch", self.batch)):
            if count < 1:
                raise InputError(f"--{flag} must be at least 1, got {count}")
        for flag, count in (("robust", self.robust), ("refine", self.refine), ("seed", self.seed)):
            if count < 0:
                raise InputError(f"--{flag} must be >= 0, got {count}")
        numbers = {"window": self.window, "max-error": self.max_error,
                   "mass-range": self.mass_range, "viscous-max": self.viscous_max,
                   "viscous-scale": self.viscous_scale}  # fmt: skip
        for flag, v in numbers.items():
            if not math.isfinite(v) or v < 0:
                raise InputError(f"--{flag}: must be finite and >= 0, got {v}")
        if not 0.0 <= self.local <= 1.0:
            raise InputError(f"--local must be in [0, 1], got {self.local}")


@dataclass(frozen=True)
class Plan:
    """A tuning run ready to search: the scenario as loaded (``overrides`` applied), its
    built pieces, the problem, the scenario's own gains (``baseline``, the searched entries)
    and the plant family's (mass scale, viscous term) per member."""

    scenario: Scenario
    setup: Setup
    problem: AbstractProblem
    baseline: Gains
    family: tuple[tuple[float, float], ...]
    options: TuneOptions
    overrides: tuple[str, ...] = ()

    def settings(self) -> dict[str, Any]:
        """The run's settings as ``tuning.json`` records them."""
        o, scn = self.options, self.scenario
        return {
            "scenario_name": scn.name,
            "scenario_file": str(scn.path) if scn.path else None,
            "law": self.problem.space.law,
            "objective": o.objective,
            "method": o.method,
            "budget": o.budget,
            "local_fraction": o.local,
            "seed": o.seed,
            "refine_steps": o.refine,
            "batch": o.batch,
        }


def _wrapped(controller: AbstractController) -> list[str]:
    """The laws ``controller`` wraps (its fields that are controllers), by class name."""
    out = []
    for value in vars(controller).values():
        items = value if isinstance(value, tuple | list) else (value,)
        out += [type(v).__name__ for v in items if isinstance(v, AbstractController)]
    return out


def check_tunable(setup: Setup, scn: Scenario) -> None:
    """Refuse, with one line, what this search cannot tune (before any work)."""
    mode = setup.sim.get("mode")
    if mode not in ("continuous", "sampled", "experiment"):
        raise ScenarioError(f"tune: mode '{mode}' is not tunable")
    if mode == "experiment":
        check_standin(scn)
    if setup.sim.get("adaptive"):
        raise ScenarioError("tune: adaptive steps are not batchable; use fixed steps")
    inner = _wrapped(setup.controller)
    if inner:
        raise ScenarioError(
            f"tune: the controller {type(setup.controller).__name__} wraps {', '.join(inner)}; "
            "tune a scenario whose [controller] is the law itself"
        )
    if not isinstance(setup.reference, AbstractJointReference):
        raise ScenarioError(
            "tune: the scenario has no joint reference, and every objective measures the "
            "tracking of one"
        )


def problem_from_setup(setup: Setup, options: TuneOptions, family: list,
                       scn: Scenario | None = None) -> AbstractProblem:  # fmt: skip
    """The problem of a built scenario (see the module text); ``scn`` for an experiment
    scenario (its ``[hardware]`` table)."""
    ctrl = setup.controller
    span = setup.period or setup.sim["t1"]
    bound = saturation_bound(ctrl, setup.reference, jnp.linspace(0.0, span, BOUND_SAMPLES))
    loop = setup.sim.get("mode") == "experiment"
    gain = type(ctrl).saturated_gain
    if loop and bound is not None and gain is not None:  # within the scenario's own too
        bound = np.minimum(bound, np.asarray(getattr(ctrl, gain), dtype=float))
    space = declared_space(ctrl, bound=bound, ranges=options.ranges, hold=options.hold,
                           hardware=loop)  # fmt: skip
    limits = np.asarray(setup.plant.robot.torque_limits, dtype=float)
    scoring = Scoring(options.objective, float(options.window), float(options.max_error),  # type: ignore[arg-type]
                      limits, bound)  # fmt: skip
    reference = setup.reference
    assert isinstance(reference, AbstractJointReference)
    if loop:
        if scn is None:
            raise InputError("tune: an experiment scenario needs scn= (its [hardware] table)")
        plants = tuple(backend_plant(p) for p in family)
        si = standin_from_experiment(scn, setup)
        return LoopProblem(space, ctrl, reference, plants, scoring, options.batch, si)
    config = SimConfig(**{k: setup.sim[k] for k in SIM_KEYS if k in setup.sim})
    return SimulationProblem(space, ctrl, reference, tuple(family), scoring, options.batch,
                             np.asarray(setup.q0, dtype=float), np.asarray(setup.qd0, dtype=float),
                             config)  # fmt: skip


def plan(
    scenario: str | Path | Scenario,
    options: TuneOptions,
    *,
    overrides=None,
    limits: Mapping[str, float] | None = None,
    progress: Progress | None = None,
) -> Plan:
    """Load and build ``scenario`` (a name, a path or a Scenario, with ``overrides``),
    refuse what cannot be tuned and make its problem (see the module text)."""
    from ..scenario import build, load
    from ..scenario.parts import check_limits, check_tuning_resources

    prog = as_progress(progress)
    o = options
    limits = check_limits(limits, "tune")
    scn = load(scenario, overrides, limits=limits)
    if scn.members:
        raise ScenarioError(f"{scn.name}: a [sweep] scenario; tune one plain scenario")
    if scn.kind == "drawing":
        raise ScenarioError(f"{scn.name}: a drawing scenario; tune a closed-loop scenario")
    check_tuning_resources(scn, o.budget, o.batch, max(o.robust, 1), limits)
    setup = build(scn)
    check_tunable(setup, scn)
    loop = setup.sim.get("mode") == "experiment"
    check_ranges(setup.controller, o.ranges, o.hold, hardware=loop)  # before any stage line
    family, desc = [setup.plant], [(1.0, 0.0)]
    if o.robust > 1 and o.viscous_scale > 0:
        family, desc = scaled_family(setup.plant, o.robust, o.mass_range, o.viscous_scale, o.seed)
    elif o.robust > 1:
        family, desc = plant_family(setup.plant, o.robust, o.mass_range, o.viscous_max, o.seed)
    problem = prog.stage(
        "the search space and the saturation bound (5.7) on the controller's model",
        lambda: problem_from_setup(setup, o, family, scn),
    )
    if o.refine:
        problem.refinable()
    baseline = problem.space.read(setup.controller)
    return Plan(scn, setup, problem, baseline, tuple(desc), o, tuple(overrides or ()))
