"""Analysis of simulation results: metrics computed from a :class:`~armctl.sim.Trajectory`.

Analysis depends on the result object, never the reverse: every function here is
a pure function of a trajectory's arrays.
"""

from .._precision import configure_jax as _configure_jax

_configure_jax()  # float64 before any array of this package

from ._linearize import INCONCLUSIVE as INCONCLUSIVE
from ._linearize import STABLE as STABLE
from ._linearize import UNSTABLE as UNSTABLE
from ._linearize import Linearization as Linearization
from ._linearize import closed_loop_rhs as closed_loop_rhs
from ._linearize import damping_ratios as damping_ratios
from ._linearize import linearize as linearize
from ._linearize import stability_verdict as stability_verdict
from ._metrics import DEFAULT_WINDOWS as DEFAULT_WINDOWS
from ._metrics import LYAPUNOV_TOL as LYAPUNOV_TOL
from ._metrics import SETTLE_BAND as SETTLE_BAND
from ._metrics import excursion as excursion
from ._metrics import integral_abs_input as integral_abs_input
from ._metrics import lyapunov_max_increase as lyapunov_max_increase
from ._metrics import lyapunov_nonincreasing as lyapunov_nonincreasing
from ._metrics import max_abs_error as max_abs_error
from ._metrics import max_abs_input as max_abs_input
from ._metrics import mean_abs_error as mean_abs_error
from ._metrics import overshoot as overshoot
from ._metrics import overshoot_time as overshoot_time
from ._metrics import settle_time as settle_time
from ._metrics import summary as summary
from ._metrics import window_label as window_label
from ._orientation import axis_tilt_deg as axis_tilt_deg
from ._orientation import max_line_deviation as max_line_deviation
from ._orientation import max_orientation_potential as max_orientation_potential
from ._orientation import max_tilt_deg as max_tilt_deg
from ._orientation import orientation_potential as orientation_potential
from ._orientation import path_length as path_length
from ._orientation import relative_rpy_deg as relative_rpy_deg
from ._orientation import rpy_at_max_potential_deg as rpy_at_max_potential_deg
from ._path import Circle as Circle
from ._path import SampledCurve as SampledCurve
from ._path import Segment as Segment
from ._path import contour_error as contour_error
from ._path import direction_error_deg as direction_error_deg
from ._path import distance_to_target as distance_to_target
from ._path import final_distance as final_distance
from ._path import max_abs_torque as max_abs_torque
from ._path import max_orientation_error_deg as max_orientation_error_deg
from ._path import max_path_deviation as max_path_deviation
from ._path import oscillation_band_deg as oscillation_band_deg
from ._path import planar_angle as planar_angle
from ._path import planar_angle_error_deg as planar_angle_error_deg
from ._path import reach_time as reach_time
from ._path import rotation_angle_deg as rotation_angle_deg
from ._path import wrap_angle as wrap_angle
from ._table_5_1 import OSCILLATION_BAND as OSCILLATION_BAND
from ._table_5_1 import OSCILLATION_SETTLE as OSCILLATION_SETTLE
from ._table_5_1 import THESIS_TABLE_5_1 as THESIS_TABLE_5_1
from ._table_5_1 import input_oscillation as input_oscillation
from ._table_5_1 import joint_motors as joint_motors
from ._table_5_1 import table_5_1 as table_5_1
