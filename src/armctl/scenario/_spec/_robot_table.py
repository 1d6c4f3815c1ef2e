"""The ``[robot]`` table: the plant's robot and the controller's model, mounted, and every
per-joint entry of the scenario checked against the robot's joints."""

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..._safe_eval import counted, shown
from ...errors import ArmctlError, ScenarioError
from ...robots import AbstractRobot, get_robot, load_robot_file
from .._schema import Source, check_lengths
from ._keys import SECTIONS


def _inside(path: Path, folder: Path) -> bool:
    """Whether ``path`` (links followed) lies under ``folder``; looks at no file's content."""
    try:
        path.resolve().relative_to(folder.resolve())
    except (ValueError, OSError, RuntimeError):  # elsewhere, or a link loop
        return False
    return True


def _is_file(path: Path) -> bool:
    """``path.is_file()``, False for a name the system cannot look up (too long, NUL)."""
    try:
        return path.is_file()
    except (OSError, ValueError):
        return False


def _urdf_only(table: dict[str, Any], src: Source) -> None:
    """``tip`` and ``locked`` choose a URDF file's chain: refused for any other robot."""
    for k in ("tip", "locked"):
        if k in table:
            raise ScenarioError(
                f"{src.where(('robot', k))}: '{k}' applies to URDF files "
                '([robot] file = "arm.urdf")'
            )


def _load_robot(
    table: dict[str, Any], key: str, base: Path | None, src: Source, allow_outside: bool = False
) -> AbstractRobot:
    where = src.where(("robot", key))
    try:
        if key == "file":
            p = Path(table["file"])
            if not p.is_absolute() and base is not None:
                p = base / p
            folder = Path.cwd() if base is None else base
            if not allow_outside and not _inside(p, folder):
                raise ScenarioError(
                    f"{where}: '{shown(table['file'])}' is not under the scenario's folder; a "
                    "scenario may name only files under its own folder (allow_outside=True, "
                    "--allow-outside on the command line, permits others)"
                )
            if not _is_file(p):
                raise ScenarioError(f"{where}: no robot file '{shown(table['file'])}'")
            if p.suffix.lower() == ".urdf":
                from ...robots import load_urdf

                return load_urdf(
                    p,
                    tip=table.get("tip"),
                    locked=table.get("locked"),
                    inertia_check=table["inertia_check"],
                )
            _urdf_only(table, src)
            return load_robot_file(p)
        if key == "name":
            _urdf_only(table, src)
        return get_robot(table[key])
    except ScenarioError:
        raise
    except ArmctlError as err:
        raise ScenarioError(f"{where}: {err}") from None


def _mounted(robot: AbstractRobot, table: dict[str, Any], src: Source) -> AbstractRobot:
    """The robot with ``base_offset`` before its base and ``tool_offset`` after its tool."""
    import jax.numpy as jnp

    from ...control import pose_matrix
    from ...robots import ChainRobot, DHRobot

    changes = {}
    for key in ("base_offset", "tool_offset"):
        if key not in table:
            continue
        v, where = table[key], src.where(("robot", key))
        if len(v) not in (3, 6):
            raise ScenarioError(
                f"{where}: expected [x, y, z] or [x, y, z, roll, pitch, yaw], got "
                f"{counted(len(v), 'number')}"
            )
        if not isinstance(robot, DHRobot | ChainRobot):
            raise ScenarioError(
                f"{where}: robot '{robot.name}' has no base and tool frames to offset"
            )
        T = pose_matrix(v[:3], v[3:] if len(v) == 6 else (0.0, 0.0, 0.0))
        changes["base" if key == "base_offset" else "tool"] = (
            T @ robot.base if key == "base_offset" else robot.tool @ T
        )
    if not changes or not isinstance(robot, DHRobot | ChainRobot):
        return robot
    return robot.replace(**{k: jnp.asarray(v) for k, v in changes.items()})


RobotCache = dict[str, AbstractRobot]


def _cached(cache: RobotCache | None, key: tuple, make: Callable[[], AbstractRobot]):
    """A robot built once per distinct table (a sweep's members mostly share one)."""
    if cache is None:
        return make()
    k = json.dumps(key, sort_keys=True, default=str)
    if k not in cache:
        cache[k] = make()
    return cache[k]


def check_robot(
    data: dict[str, Any],
    base: Path | None,
    src: Source,
    allow_outside: bool = False,
    *,
    kind: str = "simulation",
    types: dict[str, Any] | None = None,
    lookup: Callable | None = None,
    cache: RobotCache | None = None,
):
    """The plant and model robots; per-joint lengths checked; per-joint defaults filled.

    ``[robot] file`` must lie under ``base`` (the scenario's folder; the current folder for
    a scenario without a file) unless ``allow_outside``.  ``types``: the entries of the
    typed sections, whose own per-joint keys (and phases) they check; ``cache``: robots
    already built by this load, by table.
    """
    rt = data["robot"]
    key = "file" if "file" in rt else "name"
    robot = _cached(
        cache,
        ("robot", key, str(base), rt),
        lambda: _mounted(_load_robot(rt, key, base, src, allow_outside), rt, src),
    )
    if "model" in rt:
        model = _cached(
            cache,
            ("model", str(base), rt),
            lambda: _mounted(_load_robot(rt, "model", base, src), rt, src),
        )
    else:
        model = robot
    n = robot.n
    if model.n != n:
        raise ScenarioError(
            f"{src.where(('robot', 'model'))}: the model '{model.name}' has {model.n} joints, "
            f"the robot '{robot.name}' {n}"
        )
    for section, spec in SECTIONS[kind].items():
        table = data[section]
        if spec.typed is not None and types is not None:
            find = lookup(section) if lookup is not None else None
            types[section].check_lengths(table, n, robot.name, (section,), src, find)
        elif spec.keys is not None:
            check_lengths(table, spec.keys, n, robot.name, (section,), src)
    data["initial"].setdefault("q", [0.0] * n)
    data["initial"].setdefault("qd", [0.0] * n)
    return robot, model
