"""Scenarios: declarative TOML files describing one run, and :func:`run`, which runs them.

A scenario names a robot, a plant, a controller, a reference, the initial state
and the simulation settings; ``armctl.run(NAME)`` (and ``armctl run NAME``) runs it and
returns a :class:`Result`.  Kinds (:data:`KINDS`): ``simulation``, ``sampled``,
``experiment`` (the real-time loop), ``drawing`` (a ``[shape]`` on a canvas); a
``[sweep]`` table makes any of the first three a family of runs.  The shipped ones live
in ``armctl/scenarios/*.toml`` (``armctl list``).  Format (every number may be a
safe expression such as ``"pi/2"``, see :mod:`armctl._safe_eval`)::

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
    type = "saturated_pbc"    # a name in CONTROLLERS
    alpha = [11, 1.7, 6]      # the type's gains; diagonal matrices as lists
    beta = [40, 30, 30]
    Kc = [1, 2, 0.1]
    Rc = [0.4, 0.11, 0.5]

    [reference]
    type = "circle"           # a name in REFERENCES
    radius = 0.2

    [initial]                 # optional, default 0
    q = [0, 0, 0]

    [simulation]
    duration = 20             # s
    mode = "continuous"       # or "sampled" (rate Hz, substeps plant steps per sample)
    dt = 0.005
    solver = "dopri8"

Validation gives one :class:`~armctl.errors.ScenarioError` per mistake, naming the
file and (where it can be found) the line: a TOML syntax error, an unknown key
(with a did-you-mean suggestion), a wrong type, a missing key, a per-joint list
of the wrong length.  Gains that break their theorem raise
:class:`~armctl.errors.GainError` when the controller is built.

**The registry.**  ``CONTROLLERS`` maps each ``[controller] type`` to a
:class:`ControllerType` and ``REFERENCES`` each ``[reference] type`` to a
:class:`ReferenceType` (both in ``_registry.py``).  An entry holds

- ``keys``: ``{key name: Key(kind, required=..., default=..., per_joint=..., doc=...)}``
  for the table's keys besides ``type`` (kinds: ``str bool int number vector
  number_or_vector matrix tables``; ``per_joint`` lists are checked against the
  robot's number of joints);
- ``build``: ``build(model_robot, table) -> controller`` or
  ``build(n_joints, table) -> reference``, called with the checked table
  (numbers as floats, matrices as a diagonal list or a list of rows; use
  ``matrix(value)`` for an array);
- ``doc``: one line; and for controllers ``saturated=True`` if the law has an
  ``alpha`` that the torque-saturation bound applies to, for references
  ``period(table)`` if it repeats.

To add a type, add one entry to the dict in ``_registry.py``, or from your own
module call ``register_controller("my_law", ControllerType(...))`` /
``register_reference(...)`` (names must be new); nothing else changes.  For
example::

    CONTROLLERS["my_pd"] = ControllerType(
        build=lambda model, c: MyPD(robot=model, Kp=matrix(c["Kp"])),
        keys={"Kp": Key("matrix", required=True, per_joint=True, doc="N m/rad")},
        doc="my PD law (paper, eq 3)",
    )
"""

from .._catalogue import ShippedScenario as ShippedScenario
from .._catalogue import raw_kind as raw_kind
from .._catalogue import shipped_scenarios as shipped_scenarios
from ._after._animate_run import animate as animate
from ._after._compare import COMPARE_FILES as COMPARE_FILES
from ._after._compare import Comparison as Comparison
from ._after._compare import compare_experiments as compare_experiments
from ._results._result import VOLATILE_KEYS as VOLATILE_KEYS
from ._results._result import DrawingResult as DrawingResult
from ._results._result import ExperimentResult as ExperimentResult
from ._results._result import Result as Result
from ._results._result import SimulationResult as SimulationResult
from ._results._result import SweepResult as SweepResult
from ._run import _experiment as _experiment  # registers the experiment laws  # noqa: F401
from ._run._build import Setup as Setup
from ._run._build import build as build
from ._run._build import saturation_warnings as saturation_warnings
from ._run._build import scale_mass as scale_mass
from ._run._experiment import build_backend as build_backend
from ._run._run import RESULT_FILES as RESULT_FILES
from ._run._run import RUNNERS as RUNNERS
from ._run._run import load as load
from ._run._run import run as run
from ._schema import Key as Key
from ._spec._drawing import ALL_DRAWING_METHODS as ALL_DRAWING_METHODS
from ._spec._drawing import drawing_scenario_data as drawing_scenario_data
from ._spec._drawing_options import drawing_scenario as drawing_scenario
from ._spec._drawing_options import parse_length as parse_length
from ._spec._limits import LIMITS as LIMITS
from ._spec._limits import ResourceLimit as ResourceLimit
from ._spec._limits import check_limits as check_limits
from ._spec._limits import check_resources as check_resources
from ._spec._limits import check_tuning_resources as check_tuning_resources
from ._spec._limits import parse_limits as parse_limits
from ._spec._loader import KINDS as KINDS
from ._spec._loader import SECTIONS as SECTIONS
from ._spec._loader import Scenario as Scenario
from ._spec._loader import apply_overrides as apply_overrides
from ._spec._loader import load_scenario as load_scenario
from ._spec._loader import parse_override as parse_override
from ._spec._loader import read_toml as read_toml
from ._spec._loader import scenario_from_dict as scenario_from_dict
from ._spec._loader import scenario_names as scenario_names
from ._spec._loader import scenario_path as scenario_path
from ._types import _phased as _phased  # registers the "phased" reference  # noqa: F401
from ._types import (
    _task_space as _task_space,  # registers transpose_jacobian, joint_gyroscopic, none  # noqa: F401
)
from ._types._backends import register_period_backend as register_period_backend
from ._types._registry import CONTROLLERS as CONTROLLERS
from ._types._registry import REFERENCES as REFERENCES
from ._types._registry import ControllerType as ControllerType
from ._types._registry import ReferenceType as ReferenceType
from ._types._registry import matrix as matrix
from ._types._registry import register_controller as register_controller
from ._types._registry import register_reference as register_reference
