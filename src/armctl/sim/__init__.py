"""Closed-loop simulation: plants, solvers, ``simulate`` and its :class:`Trajectory`."""

from .._precision import configure_jax as _configure_jax

_configure_jax()  # float64 before any array of this package

from ._batch import simulate_batch as simulate_batch
from ._batch import stack as stack
from ._dense import REFINE as REFINE
from ._dense import dense_trajectory as dense_trajectory
from ._energy import ENERGY_ROLES as ENERGY_ROLES
from ._energy import EnergyBalance as EnergyBalance
from ._energy import EnergyRecord as EnergyRecord
from ._energy import energy_record as energy_record
from ._energy import held_work as held_work
from ._energy import workless_bound as workless_bound
from ._energy_flows import energy_flows as energy_flows
from ._plant import Plant as Plant
from ._sampled import control_step as control_step
from ._sampled import hold_step as hold_step
from ._sampled import hold_step_work as hold_step_work
from ._sampled import plant_dynamics as plant_dynamics
from ._sampled_energy import sampled_energy as sampled_energy
from ._simulate import PROGRESS_STEPS as PROGRESS_STEPS
from ._simulate import AbstractRunBackend as AbstractRunBackend
from ._simulate import SimConfig as SimConfig
from ._simulate import closed_loop_control as closed_loop_control
from ._simulate import reference_sample as reference_sample
from ._simulate import run_states as run_states
from ._simulate import simulate as simulate
from ._solvers import ADAPTIVE as ADAPTIVE
from ._solvers import RK4 as RK4
from ._solvers import SOLVERS as SOLVERS
from ._solvers import get_solver as get_solver
from ._trajectory import TRAJECTORY_ARRAYS as TRAJECTORY_ARRAYS
from ._trajectory import Trajectory as Trajectory
