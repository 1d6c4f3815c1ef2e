"""Robot descriptions and everything derived from them.

A robot is described once (:class:`DHRobot`: DH rows, tool, per-body inertial
data, limits, gravity, actuators; or :class:`ChainRobot`: a URDF's joint
origins and axes as written, revolute and prismatic joints); forward kinematics,
Jacobians, M(q), V(q), N(q) and C(q, qd) follow by the recursive pass and autodiff.

Importing the package imports no JAX: each name is imported from its module when first
used, and JAX is switched to float64 before the first module that computes with it.  The
robot files' loaders and checks as NumPy arrays (:func:`load_arrays`), the kernels of
:mod:`armctl.robots.numeric` and so ``armctl model`` of a DH or URDF robot run without JAX.
"""

import types as _types
import typing as _typing

from .._precision import configure_jax as _configure_jax

#: the package's names and the modules that define them (imported on first use)
_NAMES = {
    "joint_friction": "_actuators",
    "load_arrays": "_arrays",
    "ChainRobot": "_chain",
    "as_chain": "_convert",
    "chain_from_dh": "_convert",
    "christoffel": "_dynamics",
    "coriolis_matrix": "_dynamics",
    "coriolis_vector": "_dynamics",
    "end_effector_position": "_dynamics",
    "end_effector_rotation": "_dynamics",
    "forward_dynamics": "_dynamics",
    "gravity_torque": "_dynamics",
    "inertial_torque": "_dynamics",
    "inverse_dynamics": "_dynamics",
    "jacobian": "_dynamics",
    "kinetic_energy": "_dynamics",
    "kinetic_energy_gradient": "_dynamics",
    "mass_matrix_derivative": "_dynamics",
    "tool_kinematics": "_dynamics",
    "chain_to_mjcf": "_export",
    "chain_to_urdf": "_export",
    "save_mjcf": "_export",
    "chain_frames": "_kinematics",
    "dh_transform": "_kinematics",
    "load_robot_file": "_loader",
    "robot_from_dict": "_loader",
    "robot_arrays": "numeric",
    "kinematic_arrays": "numeric",
    "RobotArrays": "numeric",
    "appendix_e_psi": "_printed",
    "PrintedPera3": "_printed",
    "PrintedPera5": "_printed5",
    "check_reachable": "_reach",
    "Reach": "_reach",
    "reach_radius": "_reach",
    "require_reachable": "_reach",
    "get_robot": "_registry",
    "robot_names": "_registry",
    "AbstractRobot": "_robot",
    "DHRobot": "_robot",
    "CollisionShape": "_shapes",
    "collision_poses": "_skeleton",
    "joint_axis_points": "_skeleton",
    "load_urdf": "_urdf",
    "robot_from_urdf": "_urdf",
    "robot_to_urdf": "_urdf",
    "save_urdf": "_urdf",
}

#: the modules that import no JAX
_NUMPY_ONLY = frozenset({"_arrays", "_loader", "_registry", "_shapes", "numeric"})

if _typing.TYPE_CHECKING:
    from ._actuators import joint_friction as joint_friction
    from ._arrays import load_arrays as load_arrays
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
    from .numeric import RobotArrays as RobotArrays
    from .numeric import kinematic_arrays as kinematic_arrays
    from .numeric import robot_arrays as robot_arrays


def _module(module: str) -> _types.ModuleType:
    """The package's module ``module``, imported (a statement per module, so that the
    layering checks read every import)."""
    if module not in _NUMPY_ONLY:
        _configure_jax()  # float64 before any array of a module that computes with JAX
    if module == "_actuators":
        from . import _actuators

        return _actuators
    if module == "_arrays":
        from . import _arrays

        return _arrays
    if module == "_chain":
        from . import _chain

        return _chain
    if module == "_convert":
        from . import _convert

        return _convert
    if module == "_dynamics":
        from . import _dynamics

        return _dynamics
    if module == "_export":
        from . import _export

        return _export
    if module == "_kinematics":
        from . import _kinematics

        return _kinematics
    if module == "_loader":
        from . import _loader

        return _loader
    if module == "numeric":
        from . import numeric

        return numeric
    if module == "_printed":
        from . import _printed

        return _printed
    if module == "_printed5":
        from . import _printed5

        return _printed5
    if module == "_reach":
        from . import _reach

        return _reach
    if module == "_registry":
        from . import _registry

        return _registry
    if module == "_robot":
        from . import _robot

        return _robot
    if module == "_shapes":
        from . import _shapes

        return _shapes
    if module == "_skeleton":
        from . import _skeleton

        return _skeleton
    if module == "_urdf":
        from . import _urdf

        return _urdf
    raise AssertionError(module)


def __getattr__(name: str) -> _typing.Any:
    module = _NAMES.get(name)
    if module is None:
        raise AttributeError(f"module 'armctl.robots' has no attribute {name!r}")
    value = getattr(_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_NAMES})
