"""Gain tuning: the Appendix D grid, batched searches of any law's declared gains,
gradient refinement, reports.

:func:`tune` is the entry point (``armctl tune``): it returns a :class:`TuneResult` that
saves itself.  Its stages are functions of their own: :func:`plan` (the search space from
the law's declaration, the problem), :func:`search`, :func:`refine` (from
:func:`best_known`), :func:`rerun` and :func:`write_back`.
"""

from .._precision import configure_jax as _configure_jax

_configure_jax()  # float64 before any array of this package

from . import _appendix_d as appendix_d  # noqa: F401  (the thesis script, as a namespace)
from . import _report as report  # noqa: F401
from ._family import plant_family as plant_family
from ._family import scaled_family as scaled_family
from ._metrics import METHODS as METHODS
from ._metrics import Metrics as Metrics
from ._metrics import run_metrics as run_metrics
from ._metrics import sample_unit as sample_unit
from ._metrics import worst_case as worst_case
from ._plan import Plan as Plan
from ._plan import TuneOptions as TuneOptions
from ._plan import check_tunable as check_tunable
from ._plan import plan as plan
from ._plan import problem_from_setup as problem_from_setup
from ._problem import OBJECTIVES as OBJECTIVES
from ._problem import REFINABLE as REFINABLE
from ._problem import AbstractProblem as AbstractProblem
from ._problem import LoopProblem as LoopProblem
from ._problem import Scoring as Scoring
from ._problem import SimulationProblem as SimulationProblem
from ._refine import Refinement as Refinement
from ._refine import refine as refine
from ._refine import value_and_grad_fn as value_and_grad_fn
from ._report import plot_history as plot_history
from ._report import plot_tradeoff as plot_tradeoff
from ._report import rounded_gains as rounded_gains
from ._report import samples_arrays as samples_arrays
from ._report import to_toml as to_toml
from ._report import tuned_scenario as tuned_scenario
from ._result import TUNE_FILES as TUNE_FILES
from ._result import TuneResult as TuneResult
from ._search import Evaluation as Evaluation
from ._search import evaluate as evaluate
from ._search import feasibility_first as feasibility_first
from ._search import search as search
from ._space import Axis as Axis
from ._space import Gains as Gains
from ._space import Space as Space
from ._space import declared_space as declared_space
from ._space import parse_ranges as parse_ranges
from ._standin import StandIn as StandIn
from ._standin import run_standin as run_standin
from ._standin import standin_from_experiment as standin_from_experiment
from ._standin import state_step_radius as state_step_radius
from ._tune import Rerun as Rerun
from ._tune import best_known as best_known
from ._tune import rerun as rerun
from ._tune import tune as tune
from ._tune import write_back as write_back
