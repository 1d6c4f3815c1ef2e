"""Scenarios: declarative TOML files describing one run, and :func:`run`, which runs them.

A scenario names a robot, a plant, a controller, a reference, the initial state and the
simulation settings; ``armctl.run(NAME)`` (and ``armctl run NAME``) runs it and returns a
:class:`Result`.  Kinds (:data:`KINDS`): ``simulation``, ``sampled``, ``experiment`` (the
real-time loop), ``drawing`` (a ``[shape]`` on a canvas); a ``[sweep]`` table makes any of the
first three a family of runs.  The shipped ones live in ``armctl/scenarios/*.toml``
(``armctl list``).  Format (every number may be a safe expression such as ``"pi/2"``, see
:mod:`armctl._safe_eval`)::

    description = "one line"

    [robot]
    name = "pera3-thesis"     # or file = "my_robot.toml" (relative to this file)
    model = "pera3"           # optional: the controller's internal model robot
    mass_scale = 1.2          # optional: perturb the plant (masses and inertias)

    [plant]                   # optional
    viscous = 0.0             # N m s/rad, one number or one per joint
    coulomb = 0.0             # N m
    saturate = false          # clip torques to the robot's limits

    [controller]
    type = "saturated_pbc"    # a shipped type (armctl list --types), or your own law:
                              # "my_laws.py:MyLaw" (a file beside this one), "pkg.mod:MyLaw"
    alpha = [11, 1.7, 6]      # the law's parameters; an n x n gain as its diagonal
    beta = [40, 30, 30]
    Kc = [1, 2, 0.1]
    Rc = [0.4, 0.11, 0.5]

    [reference]
    type = "circle"           # a shipped type, or "file.py:MyReference"
    radius = 0.2

    [initial]                 # optional, default 0
    q = [0, 0, 0]

    [simulation]
    duration = 20             # s
    mode = "continuous"       # or "sampled" (rate Hz, substeps plant steps per sample)
    dt = 0.005
    solver = "dopri8"

Validation gives one :class:`~armctl.errors.ScenarioError` per mistake, naming the file and
(where it can be found) the line: a TOML syntax error, an unknown key (with a did-you-mean
suggestion and the valid keys), a wrong type, a missing key, a per-joint list of the wrong
length.  Gains that break their theorem raise :class:`~armctl.errors.GainError` when the
controller is built.

**The registry.**  A ``type`` names a class: a shipped law or reference (the literal table
of ``_types/_builtin.py``), a class in a Python file or module of yours, or a name an
installed package registers in the entry-point group ``armctl.controllers``
(``armctl.references``).  The table's other keys are the class's parameters, declared once
on its fields (:func:`armctl.control.param`; without a declaration, from the field's
jaxtyping annotation).  Shipped and user laws are entries of the same kind
(:class:`TypeEntry`), found by the same lookup; ``CONTROLLERS`` and ``REFERENCES`` list the
named ones.  A ``type`` that names code imports it (its top-level code runs, as a
``conftest.py`` does); ``allow_code=False`` (``--no-code``, ``ARMCTL_NO_CODE=1``) refuses that.
``register_controller``/``register_reference`` with a :class:`ControllerType` are deprecated.
"""

from .._catalogue import ShippedScenario as ShippedScenario
from .._catalogue import shipped_scenarios as shipped_scenarios
from ._after._animate_run import animate as animate
from ._after._compare import Comparison as Comparison
from ._after._compare import compare_experiments as compare_experiments
from ._results._records import AbstractRecord as AbstractRecord
from ._results._records import DrawingRecord as DrawingRecord
from ._results._records import ExperimentRecord as ExperimentRecord
from ._results._records import SimulationRecord as SimulationRecord
from ._results._records import SweepRecord as SweepRecord
from ._results._result import AbstractResult as AbstractResult
from ._results._result import DrawingResult as DrawingResult
from ._results._result import ExperimentResult as ExperimentResult
from ._results._result import Result as Result
from ._results._result import SimulationResult as SimulationResult
from ._results._result import SweepResult as SweepResult
from ._results._status import RunStatus as RunStatus
from ._run._build import Setup as Setup
from ._run._build import build as build
from ._run._build import saturation_warnings as saturation_warnings
from ._run._run import load as load
from ._run._run import run as run
from ._schema import Key as Key
from ._spec import ALL_DRAWING_METHODS as ALL_DRAWING_METHODS
from ._spec import KINDS as KINDS
from ._spec import LIMITS as LIMITS
from ._spec import SECTIONS as SECTIONS
from ._spec import ResourceLimit as ResourceLimit
from ._spec import Scenario as Scenario
from ._spec import scenario_from_dict as scenario_from_dict
from ._spec import scenario_names as scenario_names
from ._spec._drawing_options import drawing_scenario as drawing_scenario
from ._spec._drawing_options import parse_length as parse_length
from ._types import CONTROLLERS as CONTROLLERS
from ._types import REFERENCES as REFERENCES
from ._types import ControllerType as ControllerType
from ._types import ReferenceType as ReferenceType
from ._types import TypeEntry as TypeEntry
from ._types import register_controller as register_controller
from ._types import register_reference as register_reference

#: The earlier name of :func:`load` (the same function).
load_scenario = load
