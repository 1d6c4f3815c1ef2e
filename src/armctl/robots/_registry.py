"""Built-in robots, by name.  Each is a data file in ``robots/data`` (or, for
``pera3-thesis`` and ``pera5-thesis``, the printed model built on the kinematics of
``pera3`` and ``pera5``)."""

from collections.abc import Callable
from functools import cache
from importlib import resources
from pathlib import Path

from ..errors import InputError, UnknownNameError, unknown
from ._loader import load_robot_file
from ._printed import printed_pera3
from ._printed5 import printed_pera5
from ._robot import AbstractRobot


def _data_file(name: str) -> Path:
    return Path(str(resources.files("armctl.robots") / "data" / f"{name}.toml"))


def _data_names() -> list[str]:
    folder = Path(str(resources.files("armctl.robots") / "data"))
    return sorted(p.stem for p in folder.glob("*.toml"))


_SPECIAL: dict[str, Callable[[], AbstractRobot]] = {
    "pera3-thesis": lambda: printed_pera3(load_robot_file(_data_file("pera3"))),  # type: ignore[arg-type]
    "pera5-thesis": lambda: printed_pera5(load_robot_file(_data_file("pera5"))),  # type: ignore[arg-type]
}


def robot_names() -> list[str]:
    """Names of the built-in robots."""
    return sorted([*_data_names(), *_SPECIAL])


def get_robot(
    name: str, *, tip: str | None = None, locked: dict[str, float] | None = None,
    check: bool = True,
) -> AbstractRobot:  # fmt: skip
    """A built-in robot by name, or a robot file by path (``*.toml``, or ``*.urdf``).

    For a URDF file, ``tip`` and ``locked`` choose its chain (:func:`load_urdf`); for a file,
    ``check=False`` skips the dynamics checks (a description with kinematics only)."""
    if tip is None and not locked and check:
        return _cached(name)
    urdf = name.lower().endswith(".urdf")
    if (tip is not None or locked) and not urdf:
        raise InputError(f"tip and locked choose a URDF file's chain; '{name}' is no .urdf file")
    if urdf and Path(name).is_file():
        from ._urdf import load_urdf

        return load_urdf(name, tip=tip, locked=dict(locked or {}), check=check)
    if name.lower().endswith(".toml") and Path(name).is_file():
        return load_robot_file(name, check=check)
    return _cached(name)


@cache
def _cached(name: str) -> AbstractRobot:
    if name in _SPECIAL:
        return _SPECIAL[name]()
    if name in _data_names():
        return load_robot_file(_data_file(name))
    if name.endswith(".toml") and Path(name).exists():
        return load_robot_file(name)
    if name.endswith(".urdf") and Path(name).exists():
        from ._urdf import load_urdf

        return load_urdf(name)
    if name.endswith((".toml", ".urdf")):
        raise UnknownNameError(f"no robot file '{name}' (a robot name or an existing .toml/.urdf)")
    raise unknown("robot", name, robot_names())
