"""``armctl draw``: simulate an arm drawing a shape on a canvas; write the drawing and its metrics.

``armctl draw SHAPE`` is a shortcut for a drawing scenario built from the options;
``armctl draw --scenario NAME`` runs a drawing scenario file (as ``armctl run`` does) with
``--method`` and ``--canvas-offset`` as overrides of its ``[drawing]`` table.
"""

import argparse

from ._common import add_limit_argument


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "draw",
        help="simulate the arm drawing a shape on a canvas: the drawing (PNG) and its metrics",
        description=(
            "Simulate the PERA drawing a shape on an upright canvas (thesis 000 sections "
            "5.3.5-5.3.8): inverse kinematics and a fitted joint reference, the saturated PBC "
            "at 200 Hz, a compliant canvas and a sprung marker, and a drawing method."
        ),
    )
    p.add_argument("shape", nargs="?", metavar="SHAPE", help="circle, lemniscate or heart")
    p.add_argument("--robot", default=None, metavar="ROBOT", help="pera3 (default) or pera5")
    p.add_argument(
        "--method",
        default=None,
        metavar="METHOD",
        help="plain (default), heuristic (000 5.25-5.32 / 5.48-5.50), force, inverse_free "
        "(001's transpose-Jacobian and gyroscopic law, no IK), or all",
    )
    p.add_argument(
        "--canvas-offset",
        default=None,
        metavar="DX",
        help="canvas misplacement along its normal, m or with a unit (0.004, 3mm; write a negative "
        "one as --canvas-offset=-3mm); > 0 is farther from the arm",
    )
    p.add_argument("--out", metavar="DIR", help="results folder (default out/draw-ROBOT-SHAPE)")
    p.add_argument(
        "--scenario", metavar="NAME_OR_FILE", help="a drawing scenario (pera3-draw-circle, ...)"
    )
    p.add_argument(
        "--fit", default=None, metavar="FIT", help="fourier (default), polynomial, thesis, none"
    )
    p.add_argument(
        "--periods", type=int, default=None, help="laps: 1 to calibrate + the drawn ones (2)"
    )
    p.add_argument("--period", type=float, default=None, help="seconds per lap (15)")
    p.add_argument(
        "--limits", default=None, metavar="L", help="heuristic limits: thesis, calibrated"
    )
    p.add_argument("--force", action="store_true", help="overwrite results already in DIR")
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages on stderr")
    add_limit_argument(p)
    p.set_defaults(func=cmd_draw)


def _scenario(args: argparse.Namespace):
    """The drawing scenario the command line describes."""
    from ..scenario import drawing_scenario

    return drawing_scenario(
        args.shape,
        scenario=args.scenario,
        robot=args.robot,
        method=args.method,
        offset=args.canvas_offset,
        fit=args.fit,
        periods=args.periods,
        period=args.period,
        limits=args.limits,
    )


def cmd_draw(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ._common import terminal_progress

    scn = _scenario(args)
    progress = terminal_progress(args.quiet)
    out = Path(args.out) if args.out else Path("out") / scn.name
    from .._io import results_lock
    from ..scenario import run
    from ..scenario.parts import parse_limits

    limits = parse_limits(args.limit)
    with results_lock(out):
        result = run(scn, out=out, progress=progress, force=args.force, limits=limits,
                     throw=False)  # fmt: skip
        print(result.summary(), flush=True)
        written = ["metrics.json", result.data_file]
        if not args.no_plots:
            written += progress.stage("figures", lambda: result.save(out, data=False))
    print(f"wrote {out}/: {', '.join(written)}")
    progress.done()
    return 0
