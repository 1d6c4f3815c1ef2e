"""``armctl linearize SCENARIO``: the closed loop's Jacobian, eigenvalues, damping ratios
and Lyapunov's first-method verdict (000 section 2.1.3)."""

import argparse
import math

import numpy as np

from ..errors import InputError, ScenarioError
from ._common import add_set_argument, dumps, load_from_args, parse_vector


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "linearize",
        help="linearise a scenario's closed loop: eigenvalues, damping, local stability",
        description=(
            "Linearise the closed loop (plant, controller, reference) of a scenario by "
            "autodiff about the reference at time T (an equilibrium for a set point), "
            "print its eigenvalues, damping ratios and Lyapunov's first-method verdict."
        ),
    )
    p.add_argument("scenario", metavar="NAME_OR_PATH", help="scenario name or .toml file")
    p.add_argument(
        "--at", type=float, default=0.0, metavar="T", help="time of the point, s (default 0)"
    )
    p.add_argument(
        "--q",
        metavar="Q1,Q2,...",
        help="linearise at these joint positions (rad) at rest, x_c = 0, instead of the "
        "reference (needed for task-space laws)",
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    add_set_argument(p)
    p.set_defaults(func=cmd_linearize)


def cmd_linearize(args: argparse.Namespace) -> int:
    from ..analysis import linearize
    from ..scenario import build

    if not math.isfinite(args.at) or args.at < 0:
        raise InputError(f"--at: the time must be finite and non-negative, got {args.at}")
    scn = load_from_args(args)
    if scn.members:
        raise ScenarioError(
            f"{scn.name}: a [sweep] scenario; linearize one member (e.g. --set on a plain file)"
        )
    setup = build(scn)
    q = None if args.q is None else parse_vector(args.q, "q", scn.robot.n)
    lin = linearize(setup.plant, setup.controller, setup.reference, t=args.at, q=q)
    if args.json:
        record = {"scenario": scn.name, "law": setup.controller.law, **lin.as_dict()}
        print(dumps(record))
        return 0
    n = lin.n
    m = lin.A.shape[0] - 2 * n
    kind = (
        "equilibrium (reference at rest)"
        if lin.equilibrium
        else "point on the reference (frozen-time linearisation of a time-varying loop)"
    )
    print(f"{scn.name}: {setup.controller.law} on {scn.robot.name}, t = {lin.t:g} s")
    print(f"state (q, p, x_c): {n} + {n} + {m}; {kind}")
    res = float(np.linalg.norm(lin.residual))
    if res > 1e-12:
        print(f"residual |f(y*) - dy*/dt| = {res:.3g} (0 where the point solves the loop)")
    print(f"{'':4s}{'Re':>14s}{'Im':>14s}{'zeta':>10s}{'|lambda|':>12s}")
    for k, (lam, z, w) in enumerate(zip(lin.eigenvalues, lin.damping, lin.frequency)):
        zs = "nan" if not np.isfinite(z) else f"{z:.4f}"
        print(f"{k + 1:<4d}{lam.real:14.6g}{lam.imag:14.6g}{zs:>10s}{w:12.5g}")
    print(f"max Re(lambda) = {lin.max_real:.6g}")
    if lin.equilibrium:
        print(f"verdict (Lyapunov's first method): {lin.verdict}")
    else:
        print(
            f"eigenvalue test: {lin.verdict} (indicative only: not an equilibrium, "
            "so Lyapunov's first method does not apply)"
        )
    return 0
