"""``armctl robots`` and ``armctl model``."""

import argparse

from ..errors import InputError
from ._common import dumps, format_array, parse_vector


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("robots", help="list the built-in robots")
    p.set_defaults(func=cmd_robots)
    p = sub.add_parser("model", help="print a robot's model quantities at a configuration")
    p.add_argument("robot", help="built-in robot name, or a robot .toml or .urdf file")
    p.add_argument("--q", required=True, help="joint positions, comma-separated (rad; m prismatic)")
    p.add_argument("--qdot", help="joint velocities, comma-separated (rad/s); default 0")
    p.add_argument("--tip", metavar="LINK", help="a URDF file: the link the chain ends at")
    p.add_argument("--locked", action="append", default=[], metavar="JOINT=VALUE",
                   help="a URDF file: hold a joint at VALUE (rad or m); repeatable")  # fmt: skip
    p.add_argument("--kinematics", action="store_true",
                   help="forward kinematics only (a file without inertial data): the "
                   "dynamics checks and quantities are skipped")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_model)


def _locked(texts: list[str]) -> dict[str, float]:
    from .._safe_eval import number, shown

    out = {}
    for text in texts:
        name, sep, value = text.partition("=")
        if not sep or not name.strip():
            raise InputError(f"--locked '{shown(text)}': expected JOINT=VALUE")
        out[name.strip()] = number(value.strip(), f"--locked {shown(name.strip())}")
    return out


def cmd_robots(args: argparse.Namespace) -> int:
    from ..robots import get_robot, robot_names

    for name in robot_names():
        r = get_robot(name)
        print(f"{name:14s} {r.n} DoF  {getattr(r, 'summary', '')}")
    return 0


def cmd_model(args: argparse.Namespace) -> int:
    import numpy as np

    from ..hamiltonian import model_quantities
    from ..robots import end_effector_position, end_effector_rotation, get_robot, jacobian

    robot = get_robot(args.robot, tip=args.tip, locked=_locked(args.locked),
                      check=not args.kinematics)  # fmt: skip
    q = parse_vector(args.q, "q", robot.n)
    lo, hi = np.asarray(robot.joint_limits, dtype=float).T
    outside = np.flatnonzero((q < lo) | (q > hi))
    if outside.size:
        i = int(outside[0])
        unit = "m" if robot.prismatic[i] else "rad"
        raise InputError(
            f"--q: joint {i + 1} at {q[i]:.6g} {unit} is outside its limits "
            f"[{lo[i]:.6g}, {hi[i]:.6g}] {unit}"
        )
    qd = parse_vector(args.qdot, "qdot", robot.n) if args.qdot else np.zeros(robot.n)
    if args.kinematics:
        out = {"ee_position": end_effector_position(robot, q),
               "ee_rotation": end_effector_rotation(robot, q), "jacobian": jacobian(robot, q)}  # fmt: skip
    else:
        out = model_quantities(robot, q, qd)
    if args.json:
        print(dumps({"robot": robot.name, "q": q, "qdot": qd, **out}))
    else:
        print(f"robot {robot.name}, q = {q.tolist()}, qdot = {qd.tolist()}")
        for k, v in out.items():
            print(format_array(k, v))
    return 0
