"""Robot descriptions and everything derived from them.

A robot is described once (:class:`DHRobot`: DH rows, tool, per-body inertial
data, limits, gravity, actuators; or :class:`ChainRobot`: a URDF's joint
origins and axes as written, revolute and prismatic joints); forward kinematics,
Jacobians, M(q), V(q), N(q) and C(q, qd) follow by the recursive pass and autodiff.
"""

from .._precision import configure_jax as _configure_jax

_configure_jax()  # float64 before any array of this package

from ._actuators import joint_friction as joint_friction
from ._chain import ChainRobot as ChainRobot
from ._convert import as_chain as as_chain
from ._convert import chain_from_dh as chain_from_dh
from ._dynamics import christoffel as christoffel
from ._dynamics import coriolis_matrix as coriolis_matrix
from ._dynamics import coriolis_vector as coriolis_vector
from ._dynamics import end_effector_position as end_effector_position
from ._dynamics import end_effector_rotation as end_effector_rotation
from ._dynamics import forward_dynamics as forward_dynamics
from ._dynamics import gravity_torque as gravity_torque
from ._dynamics import inertial_torque as inertial_torque
from ._dynamics import inverse_dynamics as inverse_dynamics
from ._dynamics import jacobian as jacobian
from ._dynamics import kinetic_energy as kinetic_energy
from ._dynamics import kinetic_energy_gradient as kinetic_energy_gradient
from ._dynamics import mass_matrix_derivative as mass_matrix_derivative
from ._dynamics import tool_kinematics as tool_kinematics
from ._export import chain_to_mjcf as chain_to_mjcf
from ._export import chain_to_urdf as chain_to_urdf
from ._export import save_mjcf as save_mjcf
from ._kinematics import chain_frames as chain_frames
from ._kinematics import dh_transform as dh_transform
from ._loader import load_robot_file as load_robot_file
from ._loader import robot_from_dict as robot_from_dict
from ._printed import PrintedPera3 as PrintedPera3
from ._printed import appendix_e_psi as appendix_e_psi
from ._printed5 import PrintedPera5 as PrintedPera5
from ._reach import Reach as Reach
from ._reach import check_reachable as check_reachable
from ._reach import reach_radius as reach_radius
from ._reach import require_reachable as require_reachable
from ._registry import get_robot as get_robot
from ._registry import robot_names as robot_names
from ._robot import AbstractRobot as AbstractRobot
from ._robot import DHRobot as DHRobot
from ._shapes import CollisionShape as CollisionShape
from ._skeleton import collision_poses as collision_poses
from ._skeleton import joint_axis_points as joint_axis_points
from ._urdf import load_urdf as load_urdf
from ._urdf import robot_from_urdf as robot_from_urdf
from ._urdf import robot_to_urdf as robot_to_urdf
from ._urdf import save_urdf as save_urdf
