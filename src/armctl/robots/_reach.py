"""How far the tool can reach: a sound bound, and the check of task-space points against it.

**The bound.**  Let ``o_i`` be the point of joint i's axis (the origin of its joint frame) and p the
tool point.  A revolute joint i turns everything outboard of it about a line through o_i, so
``|o_{i+1} - o_i|`` and ``|p - o_n|`` do not depend on q_i; a prismatic joint adds at most
``max(|lower|, |upper|)`` to its link.  By the triangle inequality, for every q

    |p(q) - o_1| <= R = sum_i |o_{i+1} - o_i|_{q=0} + |p - o_n|_{q=0} + sum_prismatic travel_i,

and o_1 does not move (it is on the base).  A point farther than R from o_1 is out of reach for
any configuration; a point inside may still be (the bound ignores joint limits and folding), so
the check never refuses a reachable target.  For a :class:`DHRobot` the joint points are those
of its chain form (:func:`~armctl.robots.chain_from_dh`), lengths in metres.
"""

from typing import NamedTuple

import numpy as np

from ..errors import InputError
from ._convert import as_chain


class Reach(NamedTuple):
    """The result of :func:`check_reachable` (metres).

    ``ok``: every point within the bound; ``index``, ``point``, ``distance``: the point farthest
    from the centre, its index and distance; ``radius``: the bound R; ``margin``: ``R -
    distance`` (negative: out of reach by that much); ``centre``: o_1.
    """

    ok: bool
    index: int
    point: np.ndarray
    distance: float
    radius: float
    margin: float
    centre: np.ndarray


def reach_radius(robot) -> tuple[np.ndarray, float]:
    """``(o_1, R)``: the fixed point of joint 1's axis and the reach bound (module docstring), m."""
    chain = as_chain(robot)
    R, p, z, o = (np.asarray(x, dtype=float) for x in chain.chain_arrays(np.zeros(chain.n)))
    tool = R[-1] @ np.asarray(chain.tool)[:3, 3] + p[-1]
    points = np.vstack([o, tool])
    radius = float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))
    limits = np.asarray(chain.joint_limits, dtype=float)
    for i, slides in enumerate(chain.prismatic):
        if slides:
            radius += float(np.max(np.abs(limits[i])))
    return o[0], radius


def check_reachable(robot, points, tolerance: float = 0.0) -> Reach:
    """Are the task-space ``points`` ((k, 3) or (3,), m, world frame) inside the reach bound?

    ``tolerance`` (m) is added to the bound.  Returns a :class:`Reach` naming the worst point.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    if pts.size == 0 or not np.all(np.isfinite(pts)):
        raise InputError("reach check: points must be finite (k, 3) positions in metres")
    centre, radius = reach_radius(robot)
    d = np.linalg.norm(pts - centre, axis=1)
    k = int(np.argmax(d))
    margin = radius + tolerance - float(d[k])
    return Reach(margin >= 0, k, pts[k], float(d[k]), radius, margin, centre)


def require_reachable(robot, points, what: str = "target", tolerance: float = 0.0) -> Reach:
    """:func:`check_reachable`, raising one :class:`InputError` line when a point is out of reach."""
    r = check_reachable(robot, points, tolerance)
    if not r.ok:
        x, y, z = (float(v) for v in r.point)
        raise InputError(
            f"{what} point {r.index} at ({x:.4g}, {y:.4g}, {z:.4g}) m is {r.distance:.4g} m from "
            f"joint 1 of robot '{robot.name}', beyond its reach of {r.radius:.4g} m by "
            f"{-r.margin:.4g} m"
        )
    return r
