"""A URDF tree to a :class:`ChainRobot`, exactly as written: the chain from the root to a tip.

* **The chain** is the path of joints from the root link to the ``tip`` link.  Its revolute,
  continuous and prismatic joints are the robot's joints, in path order; fixed joints on it fuse
  the links they join.  Without ``tip`` the tree must have one moving chain and one leaf link at
  its end; otherwise the error lists the candidate tips.
* **Locked joints**: every moving joint off the path (a gripper's fingers, a second arm), and any
  joint named in ``locked``, is held at ``locked[name]`` (default 0; a mimic joint at
  ``multiplier * q_target + offset``) and treated as fixed: its links' mass and inertia are
  lumped into the chain body they hang from (parallel-axis theorem).
* **Mimic joints** on the chain (or off it, following a chain joint) are refused: armctl's
  joints are independent coordinates, and a coupled joint would need a constraint.  Lock the
  joint, or make it an independent joint by removing ``<mimic>``.
* **Bodies**: body 0 is the root and everything fixed to it (it never moves and is dropped);
  body i is the child link of chain joint i with the links fused to it, its inertial data the
  sum of theirs in that link's frame.  A link with zero mass keeps its inertia tensor.
* **Tool**: the tip link's frame in body n.  The base is the root link's frame (identity).
* **Collision shapes** (box, cylinder, sphere; meshes are not read) go with the body their link
  is fused into, posed in that body's frame (a locked joint at its locked position).
"""

import math
import warnings
from pathlib import Path

import jax.numpy as jnp
import numpy as np

from ..errors import DescriptionError, DescriptionWarning
from ._chain import ChainRobot, axis_rotation
from ._urdf_tree import Inertial, Joint, Tree, homog, parse_tree

MAX_CHAIN_JOINTS = 64  # every pass over the joints is unrolled: compile time grows with n


def _path(tree: Tree, tip: str) -> list[Joint]:
    path, link = [], tip
    while link != tree.root:
        j = tree.parent_joint[link]
        path.append(j)
        link = j.parent
    return path[::-1]


def _leaves(tree: Tree) -> list[str]:
    return [name for name, kids in tree.children.items() if not kids]


def _default_tip(tree: Tree, locked: dict[str, float], source: str) -> str:
    moving = {n for n, j in tree.joints.items() if j.kind != "fixed" and n not in locked}
    if not moving:
        raise DescriptionError(f"{source}: no revolute or prismatic joint")
    full = [leaf for leaf in _leaves(tree) if moving <= {j.name for j in _path(tree, leaf)}]
    if len(full) == 1:
        return full[0]
    if not full:
        ends = sorted(
            {leaf for leaf in _leaves(tree) if any(j.name in moving for j in _path(tree, leaf))}
        )
        raise DescriptionError(
            f"{source}: the tree branches into several moving chains; choose the tip link "
            f"(tip = one of {', '.join(ends[:8])}) and the others are locked"
        )
    raise DescriptionError(
        f"{source}: several links could be the tip ({', '.join(sorted(full)[:8])}); choose one "
        "with tip = ..."
    )


def _locked_position(tree: Tree, j: Joint, locked: dict[str, float], chain: set[str], source):
    """The position of a locked joint: ``locked[name]``, else 0, a mimic joint following
    the joints it mimics (walked without recursion; a cycle of mimics is refused)."""
    steps: list[tuple[float, float]] = []  # (multiplier, offset) from j down the mimics
    seen = [j.name]
    while j.name not in locked and j.mimic is not None:
        target, multiplier, offset = j.mimic
        if target in chain:
            raise DescriptionError(
                f"{source}: joint '{j.name}' mimics chain joint '{target}' (a coupled joint); "
                "armctl has no joint constraints: lock it or remove its <mimic>"
            )
        if target in seen:
            loop = " -> ".join([*seen[seen.index(target) :], target])
            raise DescriptionError(
                f"{source}: joint '{seen[0]}' mimics itself through a cycle of <mimic> ({loop}); "
                "give one of them a position with locked = {...} or remove a <mimic>"
            )
        steps.append((multiplier, offset))
        seen.append(target)
        j = tree.joints[target]
    q = float(locked[j.name]) if j.name in locked else 0.0
    for multiplier, offset in reversed(steps):
        q = multiplier * q + offset
    return q


def _motion(j: Joint, q: float) -> np.ndarray:
    if j.kind == "fixed":
        return np.eye(4)
    if j.kind == "prismatic":
        return homog(np.eye(3), j.axis * q)
    return homog(np.asarray(axis_rotation(jnp.asarray(j.axis), jnp.asarray(q))), np.zeros(3))


def chain_from_tree(
    tree: Tree,
    source: str = "<urdf>",
    *,
    name: str | None = None,
    tip: str | None = None,
    locked: dict[str, float] | None = None,
    gravity=(0.0, 0.0, -9.81),
    inertia_check: str = "warn",
) -> ChainRobot:
    """The :class:`ChainRobot` of a checked tree (see the module docstring).

    ``inertia_check``: what a body whose principal moments break the triangle inequality gets,
    ``"warn"``, ``"accept"`` or ``"strict"`` (:func:`armctl.robots._loader.check_inertia`).
    """
    locked = dict(locked or {})
    for key, value in locked.items():
        if key not in tree.joints:
            raise DescriptionError(f"{source}: locked joint '{key}' is not a joint of the file")
        if not math.isfinite(float(value)):
            raise DescriptionError(f"{source}: locked joint '{key}' position must be finite")
        lo, hi = tree.joints[key].limits
        if tree.joints[key].kind != "fixed" and not lo <= float(value) <= hi:
            unit = "m" if tree.joints[key].kind == "prismatic" else "rad"
            warnings.warn(
                f"{source}: locked joint '{key}' at {float(value):g} {unit} is outside its limits "
                f"[{lo:g}, {hi:g}] {unit}: the arm is built with it there",
                DescriptionWarning,
                stacklevel=3,
            )
    if tip is None:
        tip = _default_tip(tree, locked, source)
        ends = sorted(set(_leaves(tree)) - {tip})
        if ends:  # the tree has other ends: a choice was made, say which
            on = [j.name for j in _path(tree, tip) if j.kind != "fixed" and j.name not in locked]
            more = ", ..." if len(ends) > 6 else ""
            warnings.warn(
                f"{source}: no tip given: the chain ends at link '{tip}', its {len(on)} moving "
                f"joints {on[0]} .. {on[-1]} (the only end that every moving joint reaches; "
                f"other ends: {', '.join(ends[:6])}{more}); choose another with tip = ...",
                DescriptionWarning,
                stacklevel=3,
            )
    if tip not in tree.links:
        raise DescriptionError(f"{source}: tip link '{tip}' is not a link of the file")
    chain = [j for j in _path(tree, tip) if j.kind != "fixed" and j.name not in locked]
    if not chain:
        raise DescriptionError(f"{source}: no moving joint between the root and tip '{tip}'")
    if len(chain) > MAX_CHAIN_JOINTS:
        raise DescriptionError(
            f"{source}: {len(chain)} moving joints to '{tip}', more than {MAX_CHAIN_JOINTS}"
        )
    names = {j.name for j in chain}
    for j in chain:
        if j.mimic is not None:
            raise DescriptionError(
                f"{source}: joint '{j.name}' mimics '{j.mimic[0]}' (a coupled joint); armctl has "
                "no joint constraints: lock it or remove its <mimic>"
            )
    index = {j.name: i + 1 for i, j in enumerate(chain)}
    # body and pose within the body of every link, walking the tree from the root
    body = {tree.root: 0}
    pose = {tree.root: np.eye(4)}
    origins: list[np.ndarray] = [np.eye(4)] * len(chain)
    stack = [tree.root]
    while stack:
        link = stack.pop()
        for j in tree.children[link]:
            T = pose[link] @ j.origin
            if j.name in index:
                origins[index[j.name] - 1] = T
                body[j.child], pose[j.child] = index[j.name], np.eye(4)
            else:
                q = 0.0 if j.kind == "fixed" else _locked_position(tree, j, locked, names, source)
                body[j.child], pose[j.child] = body[link], T @ _motion(j, q)
            stack.append(j.child)
    n = len(chain)
    parts = [Inertial() for _ in range(n + 1)]
    for link, b in body.items():
        parts[b] = parts[b] + tree.links[link].moved(pose[link])
    from ._loader import check_inertia

    for i, part in enumerate(parts[1:]):
        check_inertia(part.inertia, f"{source}: body {i + 1} ('{chain[i].child}')", inertia_check)
    mass = np.array([p.mass for p in parts[1:]])
    com = np.array([p.com for p in parts[1:]])
    inertia = np.array([0.5 * (p.inertia + p.inertia.T) for p in parts[1:]])
    if body[tip] != n:
        raise DescriptionError(f"{source}: tip '{tip}' is not on the last moving body")

    def per_joint(key):
        return jnp.asarray([float(getattr(j, key)) for j in chain])

    return ChainRobot(
        name=name or tree.name or Path(source).stem,
        joint_types=tuple(j.kind for j in chain),
        origin=jnp.asarray(np.array(origins)),
        axis=jnp.asarray(np.array([j.axis for j in chain])),
        tool=jnp.asarray(pose[tip]),
        base=jnp.eye(4),
        mass=jnp.asarray(mass),
        com=jnp.asarray(com),
        inertia=jnp.asarray(inertia),
        joint_limits=jnp.asarray([list(j.limits) for j in chain]),
        torque_limits=per_joint("effort"),
        velocity_limits=per_joint("velocity"),
        armature=per_joint("armature"),
        viscous=per_joint("viscous"),
        coulomb=per_joint("coulomb"),
        gravity=jnp.asarray(gravity, dtype=float),
        joint_names=tuple(j.name for j in chain),
        link_names=tuple(j.child for j in chain),
        tip_link=tip,
        summary=f"imported from {Path(source).name}, tip '{tip}'",
        collision=tuple(
            shape.moved(body[link], pose[link])
            for link in tree.links
            for shape in tree.collisions.get(link, ())
        ),
    )


def chain_from_urdf(data: str | bytes, source: str = "<urdf>", **options) -> ChainRobot:
    """:func:`chain_from_tree` of :func:`~armctl.robots._urdf_tree.parse_tree` of URDF text."""
    return chain_from_tree(parse_tree(data, source), source, **options)
