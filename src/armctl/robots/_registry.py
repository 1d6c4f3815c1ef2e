"""Built-in robots, by name.  Each is a data file in ``robots/data`` (or, for
``pera3-thesis`` and ``pera5-thesis``, the printed model built on the kinematics of
``pera3`` and ``pera5``)."""

from collections.abc import Callable
from functools import cache
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

from ..errors import InputError, UnknownNameError, unknown
from ._loader import load_robot_file

if TYPE_CHECKING:
    from ._robot import AbstractRobot


def _data_file(name: str) -> Path:
    return Path(str(resources.files("armctl.robots") / "data" / f"{name}.toml"))


def _data_names() -> list[str]:
    folder = Path(str(resources.files("armctl.robots") / "data"))
    return sorted(p.stem for p in folder.glob("*.toml"))


def _printed3() -> "AbstractRobot":
    from ._printed import printed_pera3

    return printed_pera3(load_robot_file(_data_file("pera3")))  # type: ignore[arg-type]


def _printed5() -> "AbstractRobot":
    from ._printed5 import printed_pera5

    return printed_pera5(load_robot_file(_data_file("pera5")))  # type: ignore[arg-type]


_SPECIAL: dict[str, Callable[[], "AbstractRobot"]] = {
    "pera3-thesis": _printed3,
    "pera5-thesis": _printed5,
}


def robot_names() -> list[str]:
    """Names of the built-in robots."""
    return sorted([*_data_names(), *_SPECIAL])


class RobotSource(NamedTuple):
    """Where :func:`get_robot` reads a robot, and with which options."""

    kind: str  #: "printed" (a printed model), "toml" or "urdf"
    where: str | Path  #: the printed model's name, or the file
    tip: str | None = None
    locked: dict[str, float] | None = None
    check: bool = True

    @property
    def default(self) -> bool:
        """Read with the default options (so :func:`get_robot` keeps it)."""
        return self.tip is None and not self.locked and self.check


def robot_source(
    name: str, *, tip: str | None = None, locked: dict[str, float] | None = None,
    check: bool = True,
) -> RobotSource:  # fmt: skip
    """Where :func:`get_robot` finds ``name`` with these options; an unknown name, or ``tip``
    or ``locked`` for a file that is no URDF, is a one-line error.  The options apply to a
    file given by path; a built-in robot is always read with the defaults."""
    if tip is not None or locked or not check:
        urdf = name.lower().endswith(".urdf")
        if (tip is not None or locked) and not urdf:
            raise InputError(
                f"tip and locked choose a URDF file's chain; '{name}' is no .urdf file"
            )
        if urdf and Path(name).is_file():
            return RobotSource("urdf", name, tip, dict(locked or {}), check)
        if name.lower().endswith(".toml") and Path(name).is_file():
            return RobotSource("toml", name, check=check)
    if name in _SPECIAL:
        return RobotSource("printed", name)
    if name in _data_names():
        return RobotSource("toml", _data_file(name))
    if name.endswith(".toml") and Path(name).exists():
        return RobotSource("toml", name)
    if name.endswith(".urdf") and Path(name).exists():
        return RobotSource("urdf", name)
    if name.endswith((".toml", ".urdf")):
        raise UnknownNameError(f"no robot file '{name}' (a robot name or an existing .toml/.urdf)")
    raise unknown("robot", name, robot_names())


def get_robot(
    name: str, *, tip: str | None = None, locked: dict[str, float] | None = None,
    check: bool = True,
) -> "AbstractRobot":  # fmt: skip
    """A built-in robot by name, or a robot file by path (``*.toml``, or ``*.urdf``).

    For a URDF file, ``tip`` and ``locked`` choose its chain (:func:`load_urdf`); for a file,
    ``check=False`` skips the dynamics checks (a description with kinematics only)."""
    if tip is None and not locked and check:
        return _cached(name)
    source = robot_source(name, tip=tip, locked=locked, check=check)
    return _cached(name) if source.default else _read(source)


@cache
def _cached(name: str) -> "AbstractRobot":
    return _read(robot_source(name))


def _read(source: RobotSource) -> "AbstractRobot":
    if source.kind == "printed":
        return _SPECIAL[str(source.where)]()
    if source.kind == "toml":
        return load_robot_file(source.where, check=source.check)
    from ._urdf import load_urdf

    return load_urdf(source.where, tip=source.tip, locked=source.locked, check=source.check)
