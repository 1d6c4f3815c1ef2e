"""Robot descriptions from data (TOML files or dicts), validated with one clear message.

File format (all lengths m, masses kg, angles rad unless a key says ``_deg``;
any number may be a safe arithmetic expression such as ``"pi/2"``)::

    name = "pera3"
    summary = "PERA shoulder pitch, shoulder yaw, elbow pitch"
    convention = "modified"          # or "standard"
    inertia_model = "thesis"         # or "rigid-body" (default)
    gravity = [0, 0, -9.81]
    tool = [alpha, a, d, theta]      # a fixed DH row, or tool_matrix = 4x4
    [[joint]]
    name = "shoulder_pitch"
    dh = [alpha, a, d, theta_offset]
    limits_deg = [-90, 90]           # or limits = [lo, hi] in rad
    torque_limit = 4.64              # N m
    mass = 0.0
    com = [0, 0, 0]                  # in the joint's frame
    inertia = [ixx, iyy, izz, ixy, ixz, iyz]   # about the CoM, or a 3x3 list
    cuboid = [x, y, z]               # box sizes; gives inertia if none is given
"""

import math
import tomllib
import warnings
from pathlib import Path
from typing import Any

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .._safe_eval import number, numbers, shown_value
from ..errors import DescriptionError, DescriptionWarning, InputError, did_you_mean, one_line_errors
from ._kinematics import dh_transform
from ._robot import INERTIA_MODELS, DHRobot
from ._schema import JOINT, TOP, names

RIGID_TOLERANCE = 1e-9  # |R^T R - I| and |det R - 1| up to which a 4x4 is a rigid transform

TOP_KEYS = names(TOP)
JOINT_KEYS = names(JOINT)
INERTIA_CHECKS = ("warn", "accept", "strict")
REQUIRED_JOINT_KEYS = ("dh", "mass")


def _check_keys(table: dict, allowed: tuple[str, ...], where: str) -> None:
    for key in table:
        if key not in allowed:
            raise DescriptionError(
                f"{where}: unknown key '{key}'{did_you_mean(key, allowed)}; allowed: "
                f"{', '.join(allowed)}"
            )


def _matrix(value: Any, where: str, shape: tuple[int, int]) -> np.ndarray:
    if not isinstance(value, list) or len(value) != shape[0]:
        raise DescriptionError(f"{where}: expected a {shape[0]}x{shape[1]} list of lists")
    return np.array([numbers(row, f"{where}[{i}]", shape[1]) for i, row in enumerate(value)])


def inertia_tensor(value: Any, where: str) -> np.ndarray:
    """A symmetric 3x3 tensor from 6 numbers (ixx, iyy, izz, ixy, ixz, iyz) or a 3x3 list."""
    if isinstance(value, list) and value and isinstance(value[0], list):
        I = _matrix(value, where, (3, 3))
        if not np.allclose(I, I.T, rtol=0, atol=1e-12):
            raise DescriptionError(f"{where}: inertia tensor is not symmetric")
        return I
    ixx, iyy, izz, ixy, ixz, iyz = numbers(value, where, 6)
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def check_inertia(I: np.ndarray, where: str, mode: str = "strict") -> None:
    """Refuse a tensor that is not PSD; the triangle inequality per ``mode``.

    ``mode``: ``"strict"`` refuses principal moments a, b, c with ``a + b < c``, ``"warn"``
    accepts them with a :class:`~armctl.errors.DescriptionWarning` that gives the numbers,
    ``"accept"`` takes them silently (published data that is known to be so).
    """
    if not np.all(np.isfinite(I)):
        raise DescriptionError(f"{where}: inertia tensor is not finite (values too large)")
    eig = np.linalg.eigvalsh(0.5 * (I + I.T))
    tol = 1e-12 * max(1.0, float(np.max(np.abs(eig))))
    if eig[0] < -tol:
        raise DescriptionError(
            f"{where}: inertia tensor is not positive semi-definite "
            f"(smallest principal moment {eig[0]:.3g} kg m^2)"
        )
    a, b, c = eig
    if a + b < c - tol and mode != "accept":
        message = (
            f"{where}: principal moments {a:.3g}, {b:.3g}, {c:.3g} kg m^2 break the triangle "
            f"inequality ({a:.3g} + {b:.3g} < {c:.3g}), so no rigid body has them"
        )
        if mode == "strict":
            raise DescriptionError(message + '; inertia_check = "accept" takes them as given')
        warnings.warn(message, DescriptionWarning, stacklevel=3)


def check_rigid(T: np.ndarray, where: str) -> None:
    """Refuse a 4x4 that is not a rigid transform (rotation block orthonormal, det +1)."""
    R = T[:3, :3]
    err = float(np.max(np.abs(R.T @ R - np.eye(3))))
    if (
        not np.all(np.isfinite(T))
        or err > RIGID_TOLERANCE
        or abs(float(np.linalg.det(R)) - 1.0) > RIGID_TOLERANCE
        or np.max(np.abs(T[3] - [0.0, 0.0, 0.0, 1.0])) > 0.0
    ):
        raise DescriptionError(
            f"{where}: not a rigid transform (rotation block off orthonormal by {err:.3g}, "
            f"det {float(np.linalg.det(R)):.6g}, last row {T[3].tolist()})"
        )


def _actuator(joint: dict, jw: str) -> tuple[float, float, float, float]:
    """(armature kg m^2, viscous, coulomb, velocity limit) of a [[joint]] table."""
    values = {}
    for key, default in (
        ("gear_ratio", 1.0),
        ("rotor_inertia", 0.0),
        ("armature", 0.0),
        ("viscous", 0.0),
        ("coulomb", 0.0),
        ("velocity_limit", math.inf),
    ):
        v = number(joint[key], f"{jw}: {key}") if key in joint else default
        if key != "gear_ratio" and not v >= 0:
            raise DescriptionError(f"{jw}: {key} must be non-negative, got {v}")
        values[key] = v
    if "armature" in joint and ("rotor_inertia" in joint or "gear_ratio" in joint):
        raise DescriptionError(f"{jw}: give 'armature' or 'rotor_inertia' and 'gear_ratio'")
    gear = values["gear_ratio"]
    armature = values["armature"] + values["rotor_inertia"] * gear * gear  # inf, not OverflowError
    if not math.isfinite(armature):
        raise DescriptionError(f"{jw}: rotor_inertia * gear_ratio^2 must be finite")
    velocity = values["velocity_limit"]
    if velocity == 0:
        raise DescriptionError(f"{jw}: velocity_limit must be positive")
    return armature, values["viscous"], values["coulomb"], velocity


def cuboid_inertia(mass: float, size: list[float]) -> np.ndarray:
    """Solid box of uniform density about its centre, axes along its edges."""
    x, y, z = size
    return mass / 12.0 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])


#: the joint types of a [[joint]] row
ROW_TYPES = ("revolute", "prismatic")


@one_line_errors
def robot_from_dict(data: dict, source: str = "<dict>", *, check: bool = True):
    """Build and validate a robot from a parsed description (errors on one line): a
    :class:`DHRobot`, or, when a row is ``type = "prismatic"``, the :class:`ChainRobot`
    of the same rows (:func:`~armctl.robots._convert.chain_from_dh`, the joint sliding along
    the row's z).  ``check=False`` skips the dynamics checks (M(q) positive definite, the
    centres of mass near the arm): a description for kinematics only."""
    if not isinstance(data, dict):
        raise DescriptionError(f"{source}: a robot description must be a table")
    _check_keys(data, TOP_KEYS, source)
    name = data.get("name", Path(source).stem)
    where = f"robot '{name}'"
    convention = data.get("convention", "modified")
    if convention not in ("modified", "standard"):
        raise DescriptionError(
            f"{where}: convention must be 'modified' or 'standard', not '{convention}'"
            f"{did_you_mean(str(convention), ('modified', 'standard'))}"
        )
    inertia_model = data.get("inertia_model", "rigid-body")
    if inertia_model not in INERTIA_MODELS:
        raise DescriptionError(
            f"{where}: inertia_model must be one of {', '.join(INERTIA_MODELS)}, not "
            f"'{inertia_model}'{did_you_mean(str(inertia_model), INERTIA_MODELS)}"
        )
    inertia_check = data.get("inertia_check", "warn")
    if inertia_check not in INERTIA_CHECKS:
        raise DescriptionError(
            f"{where}: inertia_check must be one of {', '.join(INERTIA_CHECKS)}, not "
            f"'{inertia_check}'{did_you_mean(str(inertia_check), INERTIA_CHECKS)}"
        )
    joints = data.get("joint")
    if not isinstance(joints, list) or not joints:
        raise DescriptionError(f"{where}: needs at least one [[joint]] table")
    try:
        gravity = numbers(data.get("gravity", [0.0, 0.0, -9.81]), f"{where}: gravity", 3)
        dh, mass, com, inertia, cuboid, limits, tlim, names = [], [], [], [], [], [], [], []
        actuators, types = [], []
        for i, joint in enumerate(joints):
            jw = f"{where}: joint {i + 1}"
            if not isinstance(joint, dict):
                raise DescriptionError(f"{jw}: must be a table")
            _check_keys(joint, JOINT_KEYS, jw)
            for key in REQUIRED_JOINT_KEYS:
                if key not in joint:
                    raise DescriptionError(f"{jw}: missing required key '{key}'")
            names.append(str(joint.get("name", f"q{i + 1}")))
            kind = joint.get("type", "revolute")
            if kind not in ROW_TYPES:
                raise DescriptionError(
                    f"{jw}: type must be 'revolute' or 'prismatic', not {shown_value(kind)}"
                    f"{did_you_mean(str(kind), ROW_TYPES)}"
                )
            types.append(kind)
            dh.append(numbers(joint["dh"], f"{jw}: dh (alpha, a, d, theta_offset)", 4))
            m = number(joint["mass"], f"{jw}: mass")
            if m < 0:
                raise DescriptionError(f"{jw}: mass must be non-negative, got {m} kg")
            mass.append(m)
            com.append(numbers(joint.get("com", [0.0, 0.0, 0.0]), f"{jw}: com", 3))
            size = numbers(joint.get("cuboid", [0.0, 0.0, 0.0]), f"{jw}: cuboid", 3)
            if min(size) < 0:
                raise DescriptionError(f"{jw}: cuboid sizes must be non-negative")
            cuboid.append(size)
            if "inertia" in joint:
                I = inertia_tensor(joint["inertia"], f"{jw}: inertia")
            else:
                I = cuboid_inertia(m, size)
            check_inertia(I, f"{jw}: inertia", inertia_check)
            inertia.append(I)
            if "limits" in joint and "limits_deg" in joint:
                raise DescriptionError(f"{jw}: give 'limits' or 'limits_deg', not both")
            if kind == "prismatic" and "limits" not in joint:
                raise DescriptionError(f"{jw}: a prismatic joint needs limits = [lo, hi] in m")
            if "limits_deg" in joint:
                lo, hi = (
                    math.radians(v) for v in numbers(joint["limits_deg"], f"{jw}: limits_deg", 2)
                )
            else:
                lo, hi = numbers(joint.get("limits", [-math.pi, math.pi]), f"{jw}: limits", 2)
            if not lo < hi:
                raise DescriptionError(f"{jw}: joint limits must satisfy lower < upper")
            limits.append([lo, hi])
            t = (
                number(joint["torque_limit"], f"{jw}: torque_limit")
                if "torque_limit" in joint
                else math.inf  # no actuator limit stated
            )
            if t <= 0:
                raise DescriptionError(f"{jw}: torque_limit must be positive, got {t}")
            tlim.append(t)
            actuators.append(_actuator(joint, jw))
        if "tool" in data and "tool_matrix" in data:
            raise DescriptionError(f"{where}: give 'tool' or 'tool_matrix', not both")
        if "tool_matrix" in data:
            tool = _matrix(data["tool_matrix"], f"{where}: tool_matrix", (4, 4))
        elif "tool" in data:
            alpha, a, d, theta = numbers(data["tool"], f"{where}: tool (alpha, a, d, theta)", 4)
            tool = np.asarray(
                dh_transform(
                    jnp.asarray(alpha),
                    jnp.asarray(a),
                    jnp.asarray(d),
                    jnp.asarray(theta),
                    convention,
                )
            )
        else:
            tool = np.eye(4)
        base = (
            _matrix(data["base_matrix"], f"{where}: base_matrix", (4, 4))
            if "base_matrix" in data
            else np.eye(4)
        )
        check_rigid(tool, f"{where}: tool")
        check_rigid(base, f"{where}: base_matrix")
    except InputError as err:
        raise DescriptionError(str(err)) from None
    robot = DHRobot(
        name=str(name),
        convention=convention,
        dh=jnp.asarray(dh),
        tool=jnp.asarray(tool),
        base=jnp.asarray(base),
        mass=jnp.asarray(mass),
        com=jnp.asarray(com),
        inertia=jnp.asarray(np.stack(inertia)),
        cuboid=jnp.asarray(cuboid),
        joint_limits=jnp.asarray(limits),
        torque_limits=jnp.asarray(tlim),
        gravity=jnp.asarray(gravity),
        inertia_model=inertia_model,
        joint_names=tuple(names),
        summary=str(data.get("summary", "")),
        **_actuator_fields(actuators),
    )
    if "prismatic" in types:
        from ._convert import chain_from_dh

        robot = chain_from_dh(robot, joint_types=tuple(types))
    if check:
        check_mass_matrix(robot)
    return robot


def _actuator_fields(actuators: list) -> dict:
    """The DHRobot actuator fields that a file states (None for those all at their default)."""
    arm, visc, coul, vel = (np.array(col, dtype=float) for col in zip(*actuators))
    out = {}
    for key, v, default in (
        ("armature", arm, 0.0),
        ("viscous", visc, 0.0),
        ("coulomb", coul, 0.0),
        ("velocity_limits", vel, math.inf),
    ):
        if np.any(v != default):
            out[key] = jnp.asarray(v)
    return out


@eqx.filter_jit
def _batched_mass_matrix(robot, qs):
    return jax.vmap(robot.mass_matrix)(qs)


#: A centre of mass farther from its body's frame than this many times the arm's length (at
#: least 1 m) is refused: a unit error (mm or km read as m), not a body.
COM_REACH_FACTOR = 10.0
#: M(q) whose largest eigenvalue is beyond this many times its smallest is ill-conditioned.
CONDITION_LIMIT = 1e12


def _body_names(robot) -> tuple[str, ...]:
    names = getattr(robot, "link_names", ()) or getattr(robot, "joint_names", ())
    return tuple(names) if len(names) == robot.n else tuple(f"body {i + 1}" for i in range(robot.n))


def arm_length(robot) -> float:
    """The length of the arm at q = 0: its frames' origins joined base to tool, m."""
    q = jnp.zeros(robot.n)
    points = np.asarray(robot.link_frames(q))[:, :3, 3]
    points = np.vstack(
        [np.asarray(robot.base)[:3, 3], points, np.asarray(robot.tool_frame(q))[:3, 3]]
    )
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))


def check_com(robot) -> None:
    """Refuse a centre of mass absurdly far from its body's frame (:data:`COM_REACH_FACTOR`
    times the arm's length): it passes every other check, yet no arm has it."""
    length = max(1.0, arm_length(robot))
    names = _body_names(robot)
    for i, c in enumerate(np.asarray(robot.com, dtype=float)):
        d = float(np.linalg.norm(c))
        if d > COM_REACH_FACTOR * length:
            raise DescriptionError(
                f"robot '{robot.name}': body {i + 1} ('{names[i]}'): its centre of mass is "
                f"{d:.4g} m from its frame, {d / length:.3g} times the arm's length "
                f"({length:.3g} m): a unit error (mm or km given as m)?"
            )


def _masked(robot, keep):
    """``robot`` with the mass and inertia of the bodies not in ``keep`` set to zero."""
    k = jnp.asarray(keep, dtype=float)
    out = eqx.tree_at(lambda r: r.mass, robot, robot.mass * k)
    return eqx.tree_at(lambda r: r.inertia, out, robot.inertia * k[:, None, None])


def _largest_body(robot, q, w) -> int:
    """The body whose mass and inertia give most of ``w^T M(q) w``."""
    n = robot.n
    base = float(w @ np.asarray(_masked(robot, np.zeros(n)).mass_matrix(q)) @ w)
    parts = [float(w @ np.asarray(_masked(robot, np.eye(n)[b]).mass_matrix(q)) @ w) - base
             for b in range(n)]  # fmt: skip
    return int(np.argmax(parts))


def _refuse_mass_matrix(robot, q, M) -> None:
    """The one line that says why M(q) is not usable: what is wrong and where."""
    where = f"robot '{robot.name}': inertia matrix M(q) at q = {np.round(q, 3).tolist()}"
    kinematics = "for its kinematics only, load it with check=False (armctl model ... --kinematics)"
    if not np.all(np.isfinite(M)):
        raise DescriptionError(f"{where} is not finite; {kinematics}")
    eig, vec = np.linalg.eigh(M)
    names = _body_names(robot)
    joints = getattr(robot, "joint_names", ()) or tuple(f"q{i + 1}" for i in range(robot.n))
    if eig[-1] > 1e6 and eig[-1] > CONDITION_LIMIT * max(eig[0], 0.0):
        b = _largest_body(robot, jnp.asarray(q), vec[:, -1])
        c = float(np.linalg.norm(np.asarray(robot.com)[b]))
        raise DescriptionError(
            f"{where} is ill-conditioned: eigenvalues {eig[0]:.3g} .. {eig[-1]:.3g} "
            f"(condition {eig[-1] / max(eig[0], 1e-300):.3g}); the largest comes from body "
            f"{b + 1} ('{names[b]}': mass {float(np.asarray(robot.mass)[b]):.4g} kg, centre of "
            f"mass {c:.4g} m from its frame): check its units"
        )
    j = int(np.argmax(np.abs(vec[:, 0])))
    moved = [names[b] for b in range(j, robot.n)
             if float(np.asarray(robot.mass)[b]) == 0.0
             and not np.any(np.asarray(robot.inertia)[b])]  # fmt: skip
    bare = f"; the bodies it moves without mass or inertia: {', '.join(moved)}" if moved else ""
    raise DescriptionError(
        f"{where} is not positive definite (smallest eigenvalue {eig[0]:.3g}): joint {j + 1} "
        f"('{joints[j]}') moves no mass or inertia{bare} (a file with kinematics only?); "
        f"{kinematics}"
    )


def check_mass_matrix(robot, samples: int = 8) -> None:
    """Refuse a description whose M(q) is not positive definite inside its joint limits,
    or whose centre of mass is absurdly far from its body (:func:`check_com`); the line
    names the body or joint and the kinematics-only way (``check=False``)."""
    check_com(robot)
    rng = np.random.default_rng(0)
    lo, hi = np.asarray(robot.joint_limits).T
    lo, hi = np.maximum(lo, -math.pi), np.minimum(hi, math.pi)
    qs = np.stack([0.5 * (lo + hi)] + [rng.uniform(lo, hi) for _ in range(samples)])
    Ms = np.asarray(_batched_mass_matrix(robot, jnp.asarray(qs)))
    for q, M in zip(qs, Ms):
        if not np.all(np.isfinite(M)):
            _refuse_mass_matrix(robot, q, M)
        eig = np.linalg.eigvalsh(M)
        if eig[0] <= 1e-12 * max(1.0, eig[-1]):
            _refuse_mass_matrix(robot, q, M)


def load_robot_file(path: str | Path, *, check: bool = True):
    """Read a robot description TOML file (``check``: as for :func:`robot_from_dict`)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as err:
        raise DescriptionError(f"cannot read robot file '{path}': {err.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise DescriptionError(
            f"{path}: not UTF-8 text (byte {err.start}: 0x{raw[err.start]:02x}); TOML files are UTF-8"
        ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise DescriptionError(f"{path}: TOML syntax error: {err}") from None
    except RecursionError:
        raise DescriptionError(f"{path}: TOML nested too deeply") from None
    return robot_from_dict(data, str(path), check=check)
