"""Robots from their files as :class:`~armctl.robots.numeric.RobotArrays`, without JAX.

What ``armctl model`` reads: a built-in robot, a robot TOML file or a URDF file as
:func:`armctl.robots.get_robot` finds and checks it, as NumPy arrays for the kernels of
:mod:`armctl.robots.numeric`.
"""

from pathlib import Path

import numpy as np

from ..errors import DescriptionError, one_line_errors
from .numeric import RobotArrays, thesis_izz


def _float(x) -> np.ndarray:
    return np.array(x, dtype=float)


def arrays_from_fields(fields: dict) -> RobotArrays:
    """The arrays of a DH or chain robot's fields (:func:`armctl.robots._loader.dh_fields`
    of revolute rows, :func:`armctl.robots._urdf_import.chain_fields`: NumPy values)."""
    n = int(np.shape(fields["joint_limits"])[0])
    common = dict(
        name=str(fields["name"]), base=_float(fields["base"]), tool=_float(fields["tool"]),
        mass=_float(fields["mass"]), com=_float(fields["com"]), gravity=_float(fields["gravity"]),
        joint_limits=_float(fields["joint_limits"]), torque_limits=_float(fields["torque_limits"]),
        armature=_float(fields["armature"]) if fields.get("armature") is not None else np.zeros(n),
        joint_names=tuple(fields.get("joint_names", ())),
        link_names=tuple(fields.get("link_names", ())),
    )  # fmt: skip
    if "dh" in fields:
        inertia = _float(fields["inertia"])
        if fields.get("inertia_model", "rigid-body") == "thesis":
            inertia = np.zeros((n, 3, 3))
            inertia[:, 2, 2] = thesis_izz(_float(fields["mass"]), _float(fields["cuboid"]))
        kind = str(fields.get("convention", "modified"))
        return RobotArrays(
            kind=kind, inertia=inertia, dh=_float(fields["dh"]), prismatic=(False,) * n, **common
        )
    return RobotArrays(
        kind="chain", inertia=_float(fields["inertia"]), origin=_float(fields["origin"]),
        axis=_float(fields["axis"]),
        prismatic=tuple(t == "prismatic" for t in fields["joint_types"]), **common,
    )  # fmt: skip


@one_line_errors
def load_arrays(
    name: str, *, tip: str | None = None, locked: dict[str, float] | None = None,
    check: bool = True,
) -> RobotArrays | None:  # fmt: skip
    """The arrays of a built-in robot or a robot file as :func:`armctl.robots.get_robot`
    reads it with these options (a name, a ``.toml`` or a ``.urdf`` path; ``tip``,
    ``locked``, ``check`` as there), checked as it checks them, without JAX.

    None where the robot has no such arrays: a printed model (pera3-thesis, pera5-thesis),
    whose M and V are given expressions, and a TOML file with a prismatic row (read as the
    :class:`~armctl.robots.ChainRobot` of its rows, through JAX)."""
    from ._loader import dh_fields, read_robot_toml
    from ._mass_check import check_mass_matrix
    from ._registry import robot_source

    source = robot_source(name, tip=tip, locked=locked, check=check)
    where = str(source.where)
    if source.kind == "printed":
        return None
    if source.kind == "toml":
        fields = dh_fields(read_robot_toml(where), where)
        if "prismatic" in fields["joint_types"]:
            return None
        arrays = arrays_from_fields(fields)
    else:
        from ._urdf_import import chain_fields
        from ._urdf_tree import parse_tree

        try:
            data = Path(where).read_bytes()
        except OSError as err:
            raise DescriptionError(f"cannot read URDF file '{where}': {err.strerror}") from None
        fields = chain_fields(parse_tree(data, where), where, tip=source.tip, locked=source.locked)
        arrays = arrays_from_fields(fields)
    if source.check:
        check_mass_matrix(arrays)
    return arrays
