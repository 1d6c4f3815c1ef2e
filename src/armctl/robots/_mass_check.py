"""The dynamics checks of a loaded robot, in NumPy: M(q) positive definite inside the joint
limits, and every centre of mass near its body.

A description passes them or is refused with one line that names the body or the joint at
fault and the kinematics-only way (``check=False``).  They evaluate the recursive M(q) of
:mod:`armctl.robots.numeric` (no JAX, nothing compiled) on a DH or chain robot or its
:class:`~armctl.robots.numeric.RobotArrays`.
"""

import dataclasses
import math

import numpy as np

from ..errors import DescriptionError
from .numeric import Pass, RobotArrays, mass_matrix, robot_arrays

#: A centre of mass farther from its body's frame than this many times the arm's length (at
#: least 1 m) is refused: a unit error (mm or km read as m), not a body.
COM_REACH_FACTOR = 10.0
#: M(q) whose largest eigenvalue is beyond this many times its smallest is ill-conditioned.
CONDITION_LIMIT = 1e12


def _arrays(robot) -> RobotArrays:
    arrays = robot if isinstance(robot, RobotArrays) else robot_arrays(robot)
    if arrays is None:
        raise TypeError(f"not a DH or chain robot: {type(robot).__name__}")
    return arrays


def _body_names(robot: RobotArrays) -> tuple[str, ...]:
    names = robot.link_names or robot.joint_names
    return tuple(names) if len(names) == robot.n else tuple(f"body {i + 1}" for i in range(robot.n))


def arm_length(robot) -> float:
    """The length of the arm at q = 0: its frames' origins joined base to tool, m."""
    arrays = _arrays(robot)
    ch = Pass(arrays, np.zeros(arrays.n))
    points = np.vstack([arrays.base[:3, 3], ch.p[1:], ch.tool()[1]])
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))


def check_com(robot) -> None:
    """Refuse a centre of mass absurdly far from its body's frame (:data:`COM_REACH_FACTOR`
    times the arm's length): it passes every other check, yet no arm has it."""
    arrays = _arrays(robot)
    length = max(1.0, arm_length(arrays))
    names = _body_names(arrays)
    for i, c in enumerate(arrays.com):
        d = float(np.linalg.norm(c))
        if d > COM_REACH_FACTOR * length:
            raise DescriptionError(
                f"robot '{arrays.name}': body {i + 1} ('{names[i]}'): its centre of mass is "
                f"{d:.4g} m from its frame, {d / length:.3g} times the arm's length "
                f"({length:.3g} m): a unit error (mm or km given as m)?"
            )


def _masked(robot: RobotArrays, keep) -> RobotArrays:
    """``robot`` with the mass and inertia of the bodies not in ``keep`` set to zero."""
    k = np.asarray(keep, dtype=float)
    return dataclasses.replace(robot, mass=robot.mass * k, inertia=robot.inertia * k[:, None, None])


def _largest_body(robot: RobotArrays, q, w) -> int:
    """The body whose mass and inertia give most of ``w^T M(q) w``."""
    n = robot.n
    base = float(w @ mass_matrix(_masked(robot, np.zeros(n)), q) @ w)
    parts = [float(w @ mass_matrix(_masked(robot, np.eye(n)[b]), q) @ w) - base for b in range(n)]
    return int(np.argmax(parts))


def _refuse_mass_matrix(robot: RobotArrays, q, M) -> None:
    """The one line that says why M(q) is not usable: what is wrong and where."""
    where = f"robot '{robot.name}': inertia matrix M(q) at q = {np.round(q, 3).tolist()}"
    kinematics = "for its kinematics only, load it with check=False (armctl model ... --kinematics)"
    if not np.all(np.isfinite(M)):
        raise DescriptionError(f"{where} is not finite; {kinematics}")
    eig, vec = np.linalg.eigh(M)
    names = _body_names(robot)
    joints = robot.joint_names or tuple(f"q{i + 1}" for i in range(robot.n))
    if eig[-1] > 1e6 and eig[-1] > CONDITION_LIMIT * max(eig[0], 0.0):
        b = _largest_body(robot, q, vec[:, -1])
        c = float(np.linalg.norm(robot.com[b]))
        raise DescriptionError(
            f"{where} is ill-conditioned: eigenvalues {eig[0]:.3g} .. {eig[-1]:.3g} "
            f"(condition {eig[-1] / max(eig[0], 1e-300):.3g}); the largest comes from body "
            f"{b + 1} ('{names[b]}': mass {float(robot.mass[b]):.4g} kg, centre of "
            f"mass {c:.4g} m from its frame): check its units"
        )
    j = int(np.argmax(np.abs(vec[:, 0])))
    moved = [names[b] for b in range(j, robot.n)
             if float(robot.mass[b]) == 0.0 and not np.any(robot.inertia[b])]  # fmt: skip
    bare = f"; the bodies it moves without mass or inertia: {', '.join(moved)}" if moved else ""
    raise DescriptionError(
        f"{where} is not positive definite (smallest eigenvalue {eig[0]:.3g}): joint {j + 1} "
        f"('{joints[j]}') moves no mass or inertia{bare} (a file with kinematics only?); "
        f"{kinematics}"
    )


def check_mass_matrix(robot, samples: int = 8) -> None:
    """Refuse a description whose M(q) is not positive definite inside its joint limits
    (at the centre of the joint box and ``samples`` seeded states), or whose centre of mass
    is absurdly far from its body (:func:`check_com`); the line names the body or joint and
    the kinematics-only way (``check=False``).  ``robot``: a DH or chain robot, or its
    :class:`~armctl.robots.numeric.RobotArrays`."""
    arrays = _arrays(robot)
    check_com(arrays)
    rng = np.random.default_rng(0)
    lo, hi = arrays.joint_limits.T
    lo, hi = np.maximum(lo, -math.pi), np.minimum(hi, math.pi)
    qs = np.stack([0.5 * (lo + hi)] + [rng.uniform(lo, hi) for _ in range(samples)])
    Ms = mass_matrix(arrays, qs)
    for q, M in zip(qs, Ms):
        if not np.all(np.isfinite(M)):
            _refuse_mass_matrix(arrays, q, M)
        eig = np.linalg.eigvalsh(M)
        if eig[0] <= 1e-12 * max(1.0, eig[-1]):
            _refuse_mass_matrix(arrays, q, M)
