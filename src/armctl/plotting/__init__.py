"""Figures of simulation results (PNG, matplotlib's Agg canvas) and their animations
(GIF, MP4: :func:`animate_arm`, :func:`animate_drawing`).

Plotting is a leaf: it reads a :class:`~armctl.sim.Trajectory` (and, for the 3-D
view, the robot's kinematics) and nothing depends on it.
"""

from .._precision import configure_jax as _configure_jax

_configure_jax()  # float64 before any array of this package

from ._animate_arm import animate_arm as animate_arm
from ._animate_arm import is_planar as is_planar
from ._animate_drawing import animate_drawing as animate_drawing
from ._animation import ANIMATION_FORMATS as ANIMATION_FORMATS
from ._animation import at_times as at_times
from ._animation import check_animation as check_animation
from ._animation import frame_times as frame_times
from ._arm3d import pose_figure as pose_figure
from ._arm_drawing import ArmFrames as ArmFrames
from ._arm_drawing import arm_frames as arm_frames
from ._fields import draw_frames as draw_frames
from ._fields import field_grid as field_grid
from ._fields import fit_limits as fit_limits
from ._fields import plot_field as plot_field
from ._fields import plot_paths_over_field as plot_paths_over_field
from ._fields import save_paths_over_field as save_paths_over_field
from ._figures import arm_points as arm_points
from ._figures import plot_arm as plot_arm
from ._figures import plot_counts as plot_counts
from ._figures import plot_errors as plot_errors
from ._figures import plot_inputs as plot_inputs
from ._figures import plot_overlay as plot_overlay
from ._figures import plot_positions as plot_positions
from ._figures import run_figures as run_figures
from ._figures import save_figures as save_figures
from ._figures import write_figures as write_figures
