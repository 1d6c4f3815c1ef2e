"""The report's runs: each shipped scenario run once into ``DIR/runs/<scenario>/``, and a
finished run reused while nothing that made it has changed.

A run folder holds what :meth:`armctl.scenario.Result.save` writes (``metrics.json``, the
data file, the figures) and ``reproduce.json``, the stamp: the scenario's name and the
*run key*, a SHA-256 of the scenario file's bytes, armctl's version, the versions of the
numeric libraries and :func:`run_fingerprint`.  A folder whose stamp has the current key
and whose record says ``completed`` is read, not run again.
"""

import hashlib
import json
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from .._catalogue import scenario_dir
from .._io import make_out, write_json
from ..errors import ArmctlError
from ..progress import Progress

#: The stamp file of a run folder.
STAMP = "reproduce.json"

#: Folders of armctl whose code cannot change a run's numbers: the report itself (its
#: edits must not throw the cached runs away) and the command line, which only parses.
_NOT_IN_RUNS = ("report", "cli")

_LIBS = ("jax", "jaxlib", "numpy", "diffrax", "equinox", "scipy")

_fingerprint: str | None = None


def run_fingerprint() -> str:
    """SHA-256 of armctl's source and data files (``*.py``, ``*.toml``, ``*.urdf``, ``*.c``:
    code, robots, scenarios) outside :data:`_NOT_IN_RUNS`, once per process.  It is
    :func:`armctl._memo.source_fingerprint` widened to the data files (a robot file changes
    a run as much as code does) and narrowed to what runs."""
    global _fingerprint
    if _fingerprint is None:
        root = Path(__file__).resolve().parents[1]
        h = hashlib.sha256()
        for p in sorted(root.rglob("*")):
            rel = p.relative_to(root)
            if p.suffix not in (".py", ".toml", ".urdf", ".c") or rel.parts[0] in _NOT_IN_RUNS:
                continue
            h.update(rel.as_posix().encode() + b"\0" + p.read_bytes())
        _fingerprint = h.hexdigest()
    return _fingerprint


def _version(name: str) -> str:
    try:
        return version(name)
    except PackageNotFoundError:
        return "-"


def run_key(scenario: str) -> str:
    """The key a run folder of the shipped ``scenario`` must carry to be reused."""
    from .. import __version__

    h = hashlib.sha256()
    h.update((scenario_dir() / f"{scenario}.toml").read_bytes())
    libs = "\0".join(f"{n}={_version(n)}" for n in _LIBS)
    h.update(f"\0{__version__}\0{libs}\0{run_fingerprint()}".encode())
    return h.hexdigest()


@dataclass(frozen=True)
class RunRecord:
    """One scenario's run for the report: its folder, its ``metrics.json`` record (``None``
    when it failed), whether it was reused, the error of a failed run and the animation
    written (``None`` when none)."""

    scenario: str
    folder: Path
    metrics: dict[str, Any] | None
    reused: bool
    error: str = ""
    animation: Path | None = None


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def reusable(folder: Path, scenario: str) -> dict[str, Any] | None:
    """The record of a completed run of ``scenario`` with the current key in ``folder``."""
    stamp = _read_json(folder / STAMP)
    if not isinstance(stamp, dict) or stamp.get("key") != run_key(scenario):
        return None
    record = _read_json(folder / "metrics.json")
    if not isinstance(record, dict) or record.get("status", "completed") != "completed":
        return None
    return record


#: The report's animations: twice real time, 360 px a side (a 20 s run in 150 frames).
ANIMATION = {"speed": 2.0, "fps": 15, "size": 360}


def _animate(
    source: Any, gif: Path, scenario: str, progress: Progress, method: str | None = None
) -> Path | None:
    """The GIF of a result or a saved run's folder (:func:`armctl.scenario.animate`; a
    drawing's run of ``method``), or ``None`` with a warning when the run has none (a sweep,
    a kind without a view)."""
    from ..scenario import animate

    knobs = dict(ANIMATION, method=method) if method is not None else ANIMATION
    try:
        return progress.stage("animation", lambda: Path(animate(source, gif, **knobs)))
    except ArmctlError as err:
        progress.say(f"warning: {scenario}: no animation ({err})")
        return None


def ensure_run(
    scenario: str,
    folder: Path,
    progress: Progress,
    animation: Path | None = None,
    method: str | None = None,
) -> RunRecord:
    """``scenario``'s run in ``folder``: reused when :func:`reusable`, else run through
    :func:`armctl.run` and saved with its figures; ``animation``: where to write the
    run's GIF (kept when a reused run has it already, else made from the run; of a drawing,
    the run of ``method``)."""
    record = reusable(folder, scenario)
    if record is not None:
        gif = animation
        if animation is not None and not animation.is_file():
            gif = _animate(folder, animation, scenario, progress, method)
        return RunRecord(scenario, folder, record, True, animation=gif)
    from ..scenario import run

    try:
        result = run(scenario, out=folder, force=True, progress=progress, throw=False)
        progress.stage("figures", lambda: result.save(folder, data=False))
    except ArmctlError as err:
        return RunRecord(scenario, folder, None, False, error=str(err))
    gif = None if animation is None else _animate(result, animation, scenario, progress, method)
    if result.status.ok:
        write_json(make_out(folder) / STAMP, {"scenario": scenario, "key": run_key(scenario)})
    return RunRecord(scenario, folder, result.metrics, False, animation=gif)
