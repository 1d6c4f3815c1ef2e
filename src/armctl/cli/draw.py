"""``armctl draw``: simulate an arm drawing a shape on a canvas; write the drawing and its metrics.

``armctl draw SHAPE`` is a shortcut for a drawing scenario built from the options;
``armctl draw --scenario NAME`` runs a drawing scenario file (as ``armctl run`` does) with
``--method`` and ``--canvas-offset`` as overrides of its ``[drawing]`` table.
"""

import argparse
import math
import re

from ..errors import InputError, unknown
from ._common import add_limit_argument

SHAPES = ("circle", "lemniscate", "heart")
ROBOTS = ("pera3", "pera5")
METHOD_CHOICES = ("plain", "heuristic", "force", "inverse_free", "all")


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


_LENGTH = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(mm|cm|m)?\s*$")


def parse_length(text: str, name: str = "--canvas-offset") -> float:
    """``"-3mm"`` -> -0.003; ``"0.004"`` or ``"0.004m"`` -> 0.004 (metres)."""
    m = _LENGTH.match(text)
    if not m:
        raise InputError(f"{name}: cannot read '{text}' as a length (e.g. 0.003, 3mm, -0.4cm)")
    value = float(m.group(1)) * {"mm": 1e-3, "cm": 1e-2, "m": 1.0, None: 1.0}[m.group(2)]
    if not math.isfinite(value):
        raise InputError(f"{name}: '{text}' is not finite")
    if abs(value) > 0.05:
        raise InputError(
            f"{name}: {value * 1e3:.4g} mm is not a misplacement of a few millimetres "
            "(|DX| <= 50 mm; the marker's spring travels 5 mm)"
        )
    return value


def _choice(value: str | None, choices, kind: str, default: str) -> str:
    value = default if value is None else value
    if value not in choices:
        raise unknown(kind, value, choices)
    return value


def _scenario(args: argparse.Namespace):
    """The drawing scenario the command line describes."""
    from ..scenario import ALL_DRAWING_METHODS as ALL_METHODS
    from ..scenario import drawing_scenario_data, load, scenario_from_dict

    method = (
        None
        if args.method is None
        else _choice(args.method, METHOD_CHOICES, "drawing method", "plain")
    )
    methods = list(ALL_METHODS) if method == "all" else None if method is None else [method]
    offset = None if args.canvas_offset is None else parse_length(args.canvas_offset)
    if args.scenario is not None:
        if args.shape is not None:
            raise InputError("give a SHAPE or --scenario, not both")
        for flag in ("robot", "fit", "periods", "period", "limits"):
            if getattr(args, flag) is not None:
                raise InputError(f"--{flag} does not combine with --scenario (set it in the file)")
        overrides = []
        if methods is not None:
            overrides.append("drawing.methods=[" + ", ".join(f'"{m}"' for m in methods) + "]")
        if offset is not None:
            overrides.append(f"drawing.offsets=[{offset!r}]")
        scn = load(args.scenario, overrides)
        if scn.kind != "drawing":
            raise InputError(f"--scenario {args.scenario}: not a drawing scenario (no [shape])")
        return scn
    if args.shape is None:
        raise InputError("give a SHAPE (circle, lemniscate, heart) or --scenario NAME_OR_FILE")
    shape = _choice(args.shape, SHAPES, "shape", "circle")
    robot = _choice(args.robot, ROBOTS, "robot", "pera3")
    fit = (
        None
        if args.fit is None
        else _choice(args.fit, ("fourier", "polynomial", "thesis", "none"), "fit", "fourier")
    )
    periods = 2 if args.periods is None else args.periods
    if periods < 2:
        raise InputError(f"--periods: at least 2 (the first lap calibrates), got {periods}")
    period = 15.0 if args.period is None else float(args.period)
    if not (math.isfinite(period) and 1.0 <= period <= 600.0):
        raise InputError(f"--period: seconds per lap between 1 and 600, got {args.period}")
    raw = drawing_scenario_data(
        shape,
        robot=robot,
        methods=methods or ["plain"],
        offset=0.0 if offset is None else offset,
        fit=fit,
        periods=periods,
        period=period,
        limits=args.limits,
    )
    return scenario_from_dict(raw, name=f"draw-{robot}-{shape}")


def cmd_draw(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ._common import TerminalProgress

    scn = _scenario(args)
    progress = TerminalProgress(args.quiet)
    out = Path(args.out) if args.out else Path("out") / scn.name
    from .._io import results_lock
    from ..scenario import parse_limits, run

    limits = parse_limits(args.limit)
    with results_lock(out):
        result = run(scn, out=out, progress=progress, force=args.force, limits=limits)
        print(result.summary(), flush=True)
        written = ["metrics.json", result.data_file]
        if not args.no_plots:
            written += progress.stage("figures", lambda: result.save(out, data=False))
    print(f"wrote {out}/: {', '.join(written)}")
    progress.done()
    return 0
