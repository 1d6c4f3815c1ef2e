"""``armctl.scenario.animate``: an animation from a result, a saved run or a scenario.

::

    from armctl.scenario import animate
    animate("pera3-circle-sim", "circle.gif")        # runs the scenario, then animates it
    animate("out/pera3-circle-sim", "circle.mp4")    # a saved run (armctl run --out)
    armctl.run("planar3-se2-line").animate("se2.gif")  # a result in memory

The knobs (checked before anything runs): ``speed`` simulated seconds per second of
animation, ``fps`` frames per second, ``size`` pixels a side; the format is the file's
suffix, ``.gif`` or ``.mp4``.
"""

from collections.abc import Iterable
from pathlib import Path
from typing import Any

from ...errors import InputError
from .._results._result import DrawingResult, Result, SweepResult


def _drawing_overrides(method: str | None, offset_mm: float | None) -> list[str]:
    """Overrides that make a drawing scenario run only the chosen method and offset."""
    out = [] if method is None else [f'drawing.methods=["{method}"]']
    return out + ([] if offset_mm is None else [f"drawing.offsets=[{offset_mm * 1e-3!r}]"])


def animate(
    source: "str | Path | Result | Any",
    path: str | Path,
    *,
    speed: float = 1.0,
    fps: int = 15,
    size: int = 480,
    method: str | None = None,
    offset: float | None = None,
    member: int | None = None,
    overrides: Iterable[str] | None = None,
    progress: Any = None,
) -> Path:
    """Write the animation of ``source`` to ``path`` (``.gif`` or ``.mp4``); ``path``.

    **Arguments:**

    - ``source``: a :class:`~armctl.scenario.Result`; a saved run's folder (it holds
      ``metrics.json``; a sweep's member folder ``members/NNN``); or a scenario (a shipped
      name, a ``.toml`` path, a :class:`~armctl.scenario.Scenario`), run first through
      :func:`armctl.run` (with ``overrides`` and ``progress``).
    - ``speed``, ``fps``, ``size``: see the module docstring.
    - ``method``, ``offset`` (mm): a drawing's run (default: its first method and offset);
      a drawing scenario then runs only that one.  ``member``: a sweep's member (index;
      of a sweep scenario only that member runs).
    """
    from ...plotting import check_animation
    from ...progress import as_progress
    from .._run._run import load, run
    from .._spec import is_path
    from ._animate import animate_saved, read_saved, saved_kind

    path = check_animation(path, speed, fps, size)
    knobs = {"speed": speed, "fps": fps, "size": size}
    prog = as_progress(progress)
    if isinstance(source, Result):
        result = source
    elif isinstance(source, str | Path) and Path(source).is_dir():
        folder = Path(source)
        if not (folder / "metrics.json").is_file():
            raise InputError(f"{folder} is a folder without metrics.json: not a saved run")
        if member is not None:
            raise InputError(f"member: give the member's folder, {folder / 'members' / '000'}")
        if overrides:
            raise InputError("--set changes a scenario before it runs; a saved run is as it ran")
        record, data, _ = read_saved(folder)  # a folder not one run's fails before the stage
        _check_choice(saved_kind(record, data) == "drawing", False, method, offset, None)
        return prog.stage(
            f"animating {folder}",
            lambda: animate_saved(folder, path, method=method, offset_mm=offset, **knobs),
        )
    else:
        if isinstance(source, str | Path) and is_path(str(source)) and not Path(source).exists():
            raise InputError(f"no saved run folder or scenario file '{source}'")
        scn = load(source, overrides)
        _check_choice(scn.kind == "drawing", bool(scn.members), method, offset, member)
        if scn.members:  # only the chosen member runs
            n = len(scn.members)
            if member is None or not 0 <= member < n:
                raise InputError(f"{scn.name} is a sweep of {n} runs: choose one with --member 0..{n - 1}")  # fmt: skip
            scn, member = scn.members[member], None
        if scn.kind == "drawing" and (method is not None or offset is not None):
            if scn.path is None:
                raise InputError("method/offset of a Scenario without a file: run it and animate the result")  # fmt: skip
            scn = load(scn.path, [*(overrides or ()), *_drawing_overrides(method, offset)])
        result = run(scn, progress=prog, throw=False)  # a run that diverged animates too
    return prog.stage(
        f"animating {result.scenario.name}",
        lambda: _animate_result(result, path, knobs, method, offset, member),
    )


def _check_choice(drawing: bool, sweep: bool, method, offset, member) -> None:
    """``method``/``offset`` only for a drawing, ``member`` only for a sweep (before a run)."""
    if not drawing and (method is not None or offset is not None):
        raise InputError("method and offset choose a drawing's run; this run is not a drawing")
    if not sweep and member is not None:
        raise InputError("member chooses a sweep's run; this run is not a sweep")


def _animate_result(result: Result, path: Path, knobs, method, offset, member) -> Path:
    _check_choice(isinstance(result, DrawingResult), isinstance(result, SweepResult),
                  method, offset, member)  # fmt: skip
    if isinstance(result, DrawingResult):
        return result.animate(path, method=method, offset=offset, **knobs)
    if isinstance(result, SweepResult):
        return result.animate(path, member=member, **knobs)
    return result.animate(path, **knobs)
