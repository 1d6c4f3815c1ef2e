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
from typing import TYPE_CHECKING, Any

import numpy as np

from .._safe_eval import number, numbers, shown_value
from ..errors import DescriptionError, DescriptionWarning, InputError, did_you_mean, one_line_errors
from ._file_format import INERTIA_MODELS, JOINT, TOP, names
from ._mass_check import check_mass_matrix
from .numeric import dh_entries

if TYPE_CHECKING:
    from ._chain import ChainRobot
    from ._robot import DHRobot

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
def robot_from_dict(
    data: dict, source: str = "<dict>", *, check: bool = True
) -> "DHRobot | ChainRobot":
    """Build and validate a robot from a parsed description (errors on one line): a
    :class:`DHRobot`, or, when a row is ``type = "prismatic"``, the :class:`ChainRobot`
    of the same rows (:func:`~armctl.robots._convert.chain_from_dh`, the joint sliding along
    the row's z).  ``check=False`` skips the dynamics checks (M(q) positive definite, the
    centres of mass near the arm): a description for kinematics only."""
    import jax.numpy as jnp

    from ._robot import DHRobot

    fields = dh_fields(data, source)
    types = fields.pop("joint_types")
    robot: DHRobot | ChainRobot = DHRobot(
        **{k: jnp.asarray(v) if isinstance(v, np.ndarray) else v for k, v in fields.items()}
    )
    if "prismatic" in types:
        from ._convert import chain_from_dh

        robot = chain_from_dh(robot, joint_types=types)
    if check:
        check_mass_matrix(robot)
    return robot


@one_line_errors
def dh_fields(data: dict, source: str = "<dict>") -> dict[str, Any]:
    """The fields of the :class:`DHRobot` a parsed description gives, as NumPy arrays and
    values, validated (errors on one line), and ``joint_types``, each row's ``"revolute"`` or
    ``"prismatic"``; no JAX."""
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
            R, p = dh_entries(alpha, a, d, theta, convention)
            tool = np.eye(4)
            tool[:3, :3], tool[:3, 3] = np.array(R, dtype=float), np.array(p, dtype=float)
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
    return dict(
        name=str(name),
        convention=convention,
        dh=np.array(dh, dtype=float),
        tool=tool,
        base=base,
        mass=np.array(mass, dtype=float),
        com=np.array(com, dtype=float),
        inertia=np.stack(inertia).astype(float),
        cuboid=np.array(cuboid, dtype=float),
        joint_limits=np.array(limits, dtype=float),
        torque_limits=np.array(tlim, dtype=float),
        gravity=np.array(gravity, dtype=float),
        inertia_model=inertia_model,
        joint_names=tuple(names),
        summary=str(data.get("summary", "")),
        **_actuator_fields(actuators),
        joint_types=tuple(types),
    )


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
            out[key] = v
    return out


def load_robot_file(path: str | Path, *, check: bool = True) -> "DHRobot | ChainRobot":
    """Read a robot description TOML file (``check``: as for :func:`robot_from_dict`)."""
    return robot_from_dict(read_robot_toml(path), str(path), check=check)


def read_robot_toml(path: str | Path) -> dict:
    """The parsed TOML of a robot description file (errors on one line)."""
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
    return data
