"""Drawing on a canvas: the sampled-data drawing run, the thesis's heuristics, force control,
the inverse-free method (001's gyroscopic path following), metrics and pictures (000
sections 5.3.5-5.3.8).  See ``docs/drawing.md``."""

from .._precision import configure_jax as _configure_jax

_configure_jax()  # float64 before any array of this package

from ._energy import drawing_phases as drawing_phases
from ._energy import energy_of as energy_of
from ._force import ForceControlParams as ForceControlParams
from ._force import ForceState as ForceState
from ._force import force_step as force_step
from ._force import normal_displacement as normal_displacement
from ._heuristics import THESIS_LIMITS as THESIS_LIMITS
from ._heuristics import HeuristicParams as HeuristicParams
from ._heuristics import HeuristicState as HeuristicState
from ._heuristics import calibration_means as calibration_means
from ._heuristics import force_deviation as force_deviation
from ._heuristics import heuristic_step as heuristic_step
from ._heuristics import limits_at as limits_at
from ._heuristics import sma_push as sma_push
from ._heuristics import sma_value as sma_value
from ._heuristics import update_compensation as update_compensation
from ._inverse_free import FORMS as FORMS
from ._inverse_free import INVERSE_FREE_GAINS as INVERSE_FREE_GAINS
from ._inverse_free import POINT_TERMS as POINT_TERMS
from ._inverse_free import TERM_ROLES as TERM_ROLES
from ._inverse_free import TERMS as TERMS
from ._inverse_free import InverseFreeOutput as InverseFreeOutput
from ._inverse_free import InverseFreeParams as InverseFreeParams
from ._inverse_free import initial_arc as initial_arc
from ._inverse_free import initial_state as initial_state
from ._inverse_free import inverse_free_law as inverse_free_law
from ._inverse_free import normal_potential as normal_potential
from ._loop import INVERSE_FREE_METHODS as INVERSE_FREE_METHODS
from ._loop import LOOP_ROLES as LOOP_ROLES
from ._loop import LOOP_TERMS as LOOP_TERMS
from ._loop import METHODS as METHODS
from ._loop import DrawingRun as DrawingRun
from ._loop import DrawingSetup as DrawingSetup
from ._loop import method_code as method_code
from ._loop import run_batch as run_batch
from ._loop import run_drawing as run_drawing
from ._metrics import chamfer as chamfer
from ._metrics import coverage as coverage
from ._metrics import drawing_metrics as drawing_metrics
from ._metrics import time_to_draw as time_to_draw
from ._render import drawing_figure as drawing_figure
from ._render import grid_figure as grid_figure
from ._render import signals_figure as signals_figure
from ._report import drawing_window as drawing_window
from ._report import evaluate as evaluate
from ._report import run_ink as run_ink
from ._setup import ROBOTS as ROBOTS
from ._setup import DrawingTask as DrawingTask
from ._setup import build_setup as build_setup
from ._setup import default_canvas_frame as default_canvas_frame
from ._setup import drawing_task as drawing_task
from ._wrist import WristModel as WristModel
