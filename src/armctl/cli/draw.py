"""``armctl draw``: simulate an arm drawing a shape on a canvas; write the drawing and its metrics."""

import argparse
import math
import re
import sys
from pathlib import Path

import numpy as np

from ..errors import InputError, unknown

#: What a results folder of ``armctl draw`` holds (refused without --force).
DRAW_FILES = ("metrics.json", "drawing.npz")
SHAPES = ("circle", "lemniscate", "heart")
ROBOTS = ("pera3", "pera5")
METHOD_CHOICES = ("plain", "heuristic", "force", "all")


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
        help="plain (default), heuristic (000 5.25-5.32 / 5.48-5.50), force, or all",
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
        "--fit", default=None, metavar="FIT", help="fourier (default), polynomial, thesis"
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


def _say(args, text: str) -> None:
    if not args.quiet:
        print(f"armctl: {text}", file=sys.stderr, flush=True)


def _label(method: str, offset: float, several_offsets: bool) -> str:
    return f"{method}_{offset * 1e3:+.1f}mm" if several_offsets else method


def _plan(args):
    """(task, [(method, offset, setup)], name) from the command line or a scenario."""
    from ..drawing import build_setup, drawing_task
    from ..drawing._scenario import load_drawing_scenario, scenario_runs

    if args.scenario is not None:
        if args.shape is not None:
            raise InputError("give a SHAPE or --scenario, not both")
        for flag in ("robot", "fit", "periods", "period", "limits"):
            if getattr(args, flag) is not None:
                raise InputError(f"--{flag} does not combine with --scenario (set it in the file)")
        scn = load_drawing_scenario(args.scenario)
        if args.method is not None:
            scn.data["drawing"]["methods"] = (
                ["plain", "heuristic", "force"] if args.method == "all" else [args.method]
            )
            _choice(args.method, METHOD_CHOICES, "drawing method", "plain")
        if args.canvas_offset is not None:
            scn.data["drawing"]["offsets"] = [parse_length(args.canvas_offset)]
        task, runs = scenario_runs(scn)
        return task, runs, scn.name
    if args.shape is None:
        raise InputError("give a SHAPE (circle, lemniscate, heart) or --scenario NAME_OR_FILE")
    shape = _choice(args.shape, SHAPES, "shape", "circle")
    robot = _choice(args.robot, ROBOTS, "robot", "pera3")
    method = _choice(args.method, METHOD_CHOICES, "drawing method", "plain")
    fit = _choice(args.fit, ("fourier", "polynomial", "thesis"), "fit", "fourier")
    if robot == "pera5" and shape == "circle" and args.fit is None:
        fit = "thesis"
    offset = parse_length(args.canvas_offset) if args.canvas_offset is not None else 0.0
    periods = 2 if args.periods is None else args.periods
    if periods < 2:
        raise InputError(f"--periods: at least 2 (the first lap calibrates), got {periods}")
    period = 15.0 if args.period is None else float(args.period)
    if not (math.isfinite(period) and 1.0 <= period <= 600.0):
        raise InputError(f"--period: seconds per lap between 1 and 600, got {args.period}")
    heuristic = {} if args.limits is None else {"limits": args.limits}
    _say(args, f"{robot} {shape}: inverse kinematics and the {fit} fit")
    task = drawing_task(robot, shape, fit=fit, period=period)
    methods = ["plain", "heuristic", "force"] if method == "all" else [method]
    runs = [
        (m, offset, build_setup(task, m, offset, periods=periods, heuristic=heuristic, substeps=2))
        for m in methods
    ]
    return task, runs, f"draw-{robot}-{shape}"


def cmd_draw(args: argparse.Namespace) -> int:
    from .. import __version__
    from ..drawing import run_batch, run_drawing
    from ..drawing._report import drawing_window, evaluate, run_ink
    from ..errors import SimulationDiverged
    from .run import _atomic_write, _make_out, _write_json

    task, runs, name = _plan(args)
    out = Path(args.out) if args.out else Path("out") / name
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    existing = sorted(p.name for p in out.iterdir() if p.name in DRAW_FILES) if out.is_dir() else []
    if existing and not args.force:
        raise InputError(
            f"--out {out} already holds results ({', '.join(existing)}); use --force to overwrite them"
        )
    _make_out(out)
    several = len({off for _, off, _ in runs}) > 1
    _say(args, f"{len(runs)} run(s) of {runs[0][2].duration:g} s at {runs[0][2].rate:g} Hz "
               "(compiling the first takes a while)")  # fmt: skip
    try:
        results = run_batch([s for _, _, s in runs]) if len(runs) > 1 else [run_drawing(runs[0][2])]
    except SimulationDiverged as err:
        raise SimulationDiverged(f"{name}: {err}") from None
    records, arrays, written = [], {}, []
    curve = np.asarray(task.shape.points(2000))
    for (method, off, _), run in zip(runs, results):
        label = _label(method, off, several)
        m = evaluate(run, task)
        records.append({"label": label, "method": method, "canvas_offset_m": off, **m})
        arrays.update({f"{label}/{k}": v for k, v in run.arrays.items()})
        if not args.no_plots:
            from ..drawing._render import drawing_figure, signals_figure

            t0, t1 = drawing_window(run)
            ink = run_ink(run).window(t0, t1)
            title = f"{task.robot_name} {task.shape_name}, {method}, canvas {off * 1e3:+.1f} mm"
            drawing_figure(ink, curve, m, out / f"drawing-{label}.png", title, method)
            signals_figure(run, out / f"signals-{label}.png", title)
            written += [f"drawing-{label}.png", f"signals-{label}.png"]
    fit = task.fit
    record = {
        "name": name,
        "robot": task.robot_name,
        "shape": task.shape_name,
        "fit": task.notes.get("fit"),
        "fit_cartesian_max_m": None if fit is None else fit.cartesian_max,
        "fit_cartesian_rms_m": None if fit is None else fit.cartesian_rms,
        "ik_max_residual_m": None if fit is None else fit.ik.max_residual,
        "runs": records,
        "armctl_version": __version__,
    }
    _atomic_write(out / "drawing.npz", lambda f: np.savez(f, **arrays))
    _write_json(out / "metrics.json", record)
    print(f"{name}: {task.robot_name} draws the {task.shape_name} ({record['fit']} reference)")
    print(
        f"{'run':22s}{'drawn':>8s}{'in 1 cm':>9s}{'Chamfer':>10s}{'F mean':>9s}{'F std':>8s}"
        f"{'F max':>8s}{'c max':>8s}{'s range (mm)':>16s}"
    )
    for r in records:
        ch = r["chamfer_m"]
        ch_txt = "-" if not np.isfinite(ch) else f"{ch * 1e3:.2f}mm"
        lo, hi = r["offset_range_m"]
        print(
            f"{r['label']:22s}{100 * r['coverage']:7.1f}%{100 * r['coverage_loose']:8.1f}%{ch_txt:>10s}{r['force_mean_n']:8.2f}N"
            f"{r['force_std_n']:7.2f}N{r['force_max_n']:7.1f}N{r['compensation_max_rad']:8.3f}"
            f"{lo * 1e3:8.2f}..{hi * 1e3:.2f}"
        )
    print(f"wrote {out}/: {', '.join([*DRAW_FILES, *written])}")
    return 0
