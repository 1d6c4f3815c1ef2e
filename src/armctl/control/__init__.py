"""Controllers: the calling convention, measurement types, PBC laws, PD baseline,
transpose-Jacobian control with artificial potentials and gyroscopic force shaping."""

from .._precision import configure_jax as _configure_jax

_configure_jax()  # float64 before any array of this package

from .._params import REQUIRED as REQUIRED
from .._params import Param as Param
from .._params import param as param
from .._params import parameters as parameters
from .._types import as_float as as_float
from .._types import as_gain_matrix as as_gain_matrix
from ._base import AbstractController as AbstractController
from ._base import reset_times as reset_times
from ._bounds import alpha_bound as alpha_bound
from ._bounds import gravity_bound as gravity_bound
from ._experiment import GravityCompensation as GravityCompensation
from ._experiment import PhasedController as PhasedController
from ._feedforward import canonical_momentum_error as canonical_momentum_error
from ._feedforward import desired_canonical_momentum as desired_canonical_momentum
from ._feedforward import desired_input as desired_input
from ._feedforward import gamma as gamma
from ._feedforward import gamma_bound as gamma_bound
from ._feedforward import gamma_inverse_dynamics as gamma_inverse_dynamics
from ._gains import warn_saturation as warn_saturation
from ._gyroscopic import AbstractGyroscopicTerm as AbstractGyroscopicTerm
from ._gyroscopic import JointGyroscopic as JointGyroscopic
from ._gyroscopic import JointGyroscopicControl as JointGyroscopicControl
from ._gyroscopic import TaskGyroscopic as TaskGyroscopic
from ._gyroscopic import WithGyroscopic as WithGyroscopic
from ._gyroscopic import gyroscopic_force as gyroscopic_force
from ._measurement import AbstractMeasurement as AbstractMeasurement
from ._measurement import PositionMeasurement as PositionMeasurement
from ._measurement import StateMeasurement as StateMeasurement
from ._measurement import needs_velocity as needs_velocity
from ._orientation import BODY_AXES as BODY_AXES
from ._orientation import OrientationGyroscopic as OrientationGyroscopic
from ._orientation import Pose3D as Pose3D
from ._orientation import PosePotential as PosePotential
from ._orientation import angular_jacobian as angular_jacobian
from ._orientation import axis_angular_velocity as axis_angular_velocity
from ._orientation import axis_potential as axis_potential
from ._orientation import desired_angular_velocity as desired_angular_velocity
from ._orientation import matrix_rpy as matrix_rpy
from ._orientation import orientation_error as orientation_error
from ._orientation import orientation_gyroscopic_force as orientation_gyroscopic_force
from ._orientation import pose_matrix as pose_matrix
from ._orientation import rpy_matrix as rpy_matrix
from ._orientation import so3_potential as so3_potential
from ._orientation import tilt_deg as tilt_deg
from ._pbc import PBC as PBC
from ._pbc import PDPBC as PDPBC
from ._pbc import ElbowYawCompensation as ElbowYawCompensation
from ._pbc import SaturatedPBC as SaturatedPBC
from ._pd import TABLE_3_8 as TABLE_3_8
from ._pd import JointPD as JointPD
from ._potentials import AbstractPotential as AbstractPotential
from ._potentials import AbstractTaskMap as AbstractTaskMap
from ._potentials import LogCoshPotential as LogCoshPotential
from ._potentials import PlanarPose as PlanarPose
from ._potentials import PlanarPosition as PlanarPosition
from ._potentials import Position3D as Position3D
from ._potentials import QuadraticPotential as QuadraticPotential
from ._potentials import SumPotential as SumPotential
from ._transpose_jacobian import TransposeJacobian as TransposeJacobian
from ._variable_gains import VariableGainPBC as VariableGainPBC
