"""A drawing scenario from a few options: what ``armctl draw`` builds from its command line.

:func:`drawing_scenario` checks each option (one :class:`~armctl.errors.InputError` per
mistake, naming the option) and returns a :class:`~armctl.scenario.Scenario` of kind
``"drawing"``: either a thesis shape drawn by a built-in robot, or a drawing scenario file
with its ``[drawing]`` methods and offsets replaced.
"""

import math
import re

from ...errors import InputError, unknown
from ._drawing import ALL_DRAWING_METHODS, drawing_scenario_data
from ._load import load_scenario, scenario_from_dict
from ._scenario import Scenario

#: The thesis shapes ``armctl draw SHAPE`` knows, the robots it draws with, and its methods.
SHAPES = ("circle", "lemniscate", "heart")
ROBOTS = ("pera3", "pera5")
METHOD_CHOICES = (*ALL_DRAWING_METHODS, "all")
FITS = ("fourier", "polynomial", "thesis", "none")

_LENGTH = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(mm|cm|m)?\s*$")


def parse_length(text: str, name: str = "--canvas-offset") -> float:
    """A canvas misplacement in metres: ``"-3mm"`` -> -0.003; ``"0.004"``, ``"0.004m"`` -> 0.004.

    Refuses what is not a length or is more than 50 mm (the marker's spring travels 5 mm)."""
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


def drawing_scenario(
    shape: str | None = None,
    *,
    scenario: str | None = None,
    robot: str | None = None,
    method: str | None = None,
    offset: str | float | None = None,
    fit: str | None = None,
    periods: int | None = None,
    period: float | None = None,
    limits: str | None = None,
) -> Scenario:
    """The drawing scenario of ``armctl draw``'s options.

    ``shape`` (circle, lemniscate, heart) drawn by ``robot`` (pera3, pera5) with ``method``
    (plain, heuristic, force, inverse_free, or all), the canvas ``offset`` (m, or a string
    with a unit such as ``"-3mm"``; > 0 is farther), the joint reference's ``fit``, the
    number of laps ``periods`` (>= 2, the first calibrates) of ``period`` s each and the
    heuristic's ``limits``; or ``scenario``, a drawing scenario name or file, whose methods
    and offsets ``method`` and ``offset`` replace (the other options belong in the file).
    """
    if method is not None:
        method = _choice(method, METHOD_CHOICES, "drawing method", "plain")
    methods = list(ALL_DRAWING_METHODS) if method == "all" else None if method is None else [method]
    if isinstance(offset, str):
        offset = parse_length(offset)
    if scenario is not None:
        if shape is not None:
            raise InputError("give a SHAPE or --scenario, not both")
        given = dict(robot=robot, fit=fit, periods=periods, period=period, limits=limits)
        for flag, value in given.items():
            if value is not None:
                raise InputError(f"--{flag} does not combine with --scenario (set it in the file)")
        overrides = []
        if methods is not None:
            overrides.append("drawing.methods=[" + ", ".join(f'"{m}"' for m in methods) + "]")
        if offset is not None:
            overrides.append(f"drawing.offsets=[{float(offset)!r}]")
        scn = load_scenario(scenario, overrides)
        if scn.kind != "drawing":
            raise InputError(f"--scenario {scenario}: not a drawing scenario (no [shape])")
        return scn
    if shape is None:
        raise InputError("give a SHAPE (circle, lemniscate, heart) or --scenario NAME_OR_FILE")
    shape = _choice(shape, SHAPES, "shape", "circle")
    robot = _choice(robot, ROBOTS, "robot", "pera3")
    if fit is not None:
        fit = _choice(fit, FITS, "fit", "fourier")
    periods = 2 if periods is None else periods
    if periods < 2:
        raise InputError(f"--periods: at least 2 (the first lap calibrates), got {periods}")
    lap = 15.0 if period is None else float(period)
    if not (math.isfinite(lap) and 1.0 <= lap <= 600.0):
        raise InputError(f"--period: seconds per lap between 1 and 600, got {period}")
    raw = drawing_scenario_data(
        shape,
        robot=robot,
        methods=methods or ["plain"],
        offset=0.0 if offset is None else float(offset),
        fit=fit,
        periods=periods,
        period=lap,
        limits=limits,
    )
    return scenario_from_dict(raw, name=f"draw-{robot}-{shape}")
