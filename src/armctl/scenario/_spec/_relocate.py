"""A scenario table's file references made valid from another folder: its ``[robot] file``
and every ``type`` that names a ``.py`` file (phases included), for a scenario written
somewhere else (``armctl tune``'s ``tuned.toml``, the studio's "save as")."""

import copy
import os
from pathlib import Path
from typing import Any


def _moved(path: str, base: Path, to: Path | None) -> str:
    p = Path(path)
    if not p.is_absolute():
        p = (base / p).resolve()
    if to is None:
        return str(p)
    return os.path.relpath(p, Path(to).resolve())


def _moved_type(name: Any, base: Path, to: Path | None) -> Any:
    if not isinstance(name, str) or ":" not in name:
        return name
    target, _, cls = name.rpartition(":")
    if not (target.endswith(".py") or "/" in target or os.sep in target):
        return name  # a module: found on the path, not in a folder
    return f"{_moved(target, base, to)}:{cls}"


def relocate_files(raw: dict[str, Any], base: Path, to: Path | None = None) -> dict[str, Any]:
    """A copy of the scenario table ``raw`` (as read from a file in the folder ``base``)
    whose file references are valid from the folder ``to`` (relative paths), or from
    anywhere (``to=None``: absolute paths)."""
    d = copy.deepcopy(raw)
    robot = d.get("robot")
    if isinstance(robot, dict) and isinstance(robot.get("file"), str):
        robot["file"] = _moved(robot["file"], base, to)
    for section in ("controller", "reference"):
        table = d.get(section)
        if not isinstance(table, dict):
            continue
        table["type"] = _moved_type(table.get("type"), base, to)
        for phase in table.get("phases") or ():
            if isinstance(phase, dict):
                phase["type"] = _moved_type(phase.get("type"), base, to)
    return d
