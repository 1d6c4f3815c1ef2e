"""The report's runs: each shipped scenario run once into ``DIR/runs/<scenario>/``, and a
finished run reused while nothing that made it has changed.

A run folder holds what :meth:`armctl.scenario.Result.save` writes (``metrics.json``, the
data file, the figures) and ``reproduce.json``, the stamp: the scenario's name, its *run
key* (:func:`run_key`: a SHA-256 of the scenario file's bytes, armctl's version, the
versions of the numeric libraries and the bytes of every file the scenario names, such as
a robot file) and ``sources``, the files the run used, each with its SHA-256, recorded
while it ran (:class:`SourceRecorder`): armctl's modules imported by then (from
``sys.modules``; the report and the command line, which cannot change a run's numbers,
left out) and armctl's data files opened (robot and scenario files: an audit hook on
``open``); a user's files enter the key itself, as the scenario names them.  The sets are the
process's so far, so a module a run reuses from an earlier run's import (or a robot file
read once and cached) is still in them.  A folder whose stamp has the current key, whose
sources all hash as recorded and whose record says ``completed`` is read, not run again:
an edit to a module the run did not import leaves it reused.
"""

import hashlib
import json
import sys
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

#: armctl's package folder: its files are named relative to it (``armctl/sim/_plant.py``).
_ROOT = Path(__file__).resolve().parents[1]
#: The data files opened since the audit hook was installed (this process), resolved.
_OPENED: set[Path] = set()
_HOOKED = False


def _audit(event: str, args: tuple) -> None:
    if event == "open" and args and isinstance(args[0], str | Path):
        mode = args[1] if len(args) > 1 else "r"
        if mode is None or (isinstance(mode, str) and not set(mode) & set("wax+")):
            _OPENED.add(Path(args[0]))


def _hook() -> None:
    global _HOOKED
    if not _HOOKED:
        sys.addaudithook(_audit)
        _HOOKED = True


def _name(path: Path) -> str | None:
    """The stamp's name of a source file: ``armctl/...`` inside armctl (None for the report's
    and the command line's own), the absolute path elsewhere."""
    if path.is_relative_to(_ROOT):
        rel = path.relative_to(_ROOT)
        if rel.parts and rel.parts[0] in _NOT_IN_RUNS:
            return None
        return "armctl/" + rel.as_posix()
    return str(path)


def _path(name: str) -> Path:
    return _ROOT / name[len("armctl/") :] if name.startswith("armctl/") else Path(name)


_HASHES: dict[tuple[str, int, int], str] = {}


def _sha(path: Path) -> str | None:
    """SHA-256 of a file's bytes (None if it cannot be read), kept per size and mtime."""
    try:
        st = path.stat()
        key = (str(path), st.st_mtime_ns, st.st_size)
        if key not in _HASHES:
            _HASHES[key] = hashlib.sha256(path.read_bytes()).hexdigest()
        return _HASHES[key]
    except OSError:
        return None


class SourceRecorder:
    """The files a run used (module docstring), as ``{name: sha256}`` after the run:
    ``with SourceRecorder(exclude=[out_folder]) as rec: ...; rec.sources``."""

    def __init__(self, exclude: tuple[Path, ...] = ()):
        _hook()
        self.exclude = tuple(Path(p).resolve() for p in exclude)
        self.sources: dict[str, str] = {}

    def __enter__(self) -> "SourceRecorder":
        return self

    def __exit__(self, *exc) -> None:
        files: set[Path] = set()
        for module in list(sys.modules.values()):
            f = getattr(module, "__file__", None)
            if f and getattr(module, "__name__", "").startswith("armctl"):
                p = Path(f).resolve()
                if p.suffix == ".py" and p.is_relative_to(_ROOT):
                    files.add(p)
        for p in list(_OPENED):
            try:
                r = p.resolve()
            except OSError:
                continue
            if r.suffix != ".py" and r.is_relative_to(_ROOT) and r.is_file():
                files.add(r)  # armctl's data: robot and scenario files (a user's: the key)
        out = {}
        for p in sorted(files):
            if any(p.is_relative_to(e) for e in self.exclude) or "__pycache__" in p.parts:
                continue
            name, sha = _name(p), _sha(p)
            if name is not None and sha is not None:
                out[name] = sha
        self.sources = out


def _version(name: str) -> str:
    try:
        return version(name)
    except PackageNotFoundError:
        return "-"


def _named_files(scenario_file: Path) -> list[Path]:
    """The files a scenario file names: its string values that are files beside it."""
    import tomllib

    try:
        raw = tomllib.loads(scenario_file.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    found: list[Path] = []
    stack: list[Any] = [raw]
    while stack:
        node = stack.pop()
        if isinstance(node, dict):
            stack.extend(node.values())
        elif isinstance(node, list):
            stack.extend(node)
        elif isinstance(node, str) and 0 < len(node) < 300 and "\n" not in node:
            p = scenario_file.parent / node
            try:
                if p.is_file():
                    found.append(p.resolve())
            except (OSError, ValueError):
                pass
    return sorted(set(found))


def run_key(scenario: str) -> str:
    """The key a run folder of the shipped ``scenario`` must carry to be reused (before its
    recorded sources are checked): the scenario file, armctl's and the libraries' versions
    and the files the scenario names."""
    from .. import __version__

    path = scenario_dir() / f"{scenario}.toml"
    h = hashlib.sha256()
    h.update(path.read_bytes())
    libs = "\0".join(f"{n}={_version(n)}" for n in _LIBS)
    h.update(f"\0{__version__}\0{libs}".encode())
    for f in _named_files(path):
        h.update(b"\0" + f.name.encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


def sources_current(sources: Any) -> bool:
    """Whether every recorded source still has its recorded SHA-256."""
    if not isinstance(sources, dict) or not sources:
        return False
    return all(_sha(_path(str(name))) == sha for name, sha in sources.items())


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
    """The record of a completed run of ``scenario`` in ``folder`` whose stamp has the
    current key and whose recorded sources are unchanged."""
    stamp = _read_json(folder / STAMP)
    if not isinstance(stamp, dict) or stamp.get("key") != run_key(scenario):
        return None
    if not sources_current(stamp.get("sources")):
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

    rec = SourceRecorder(exclude=(folder,) if animation is None else (folder, animation))
    with rec:
        try:
            result = run(scenario, out=folder, force=True, progress=progress, throw=False)
            for origin in result.scenario.code:
                progress.say(f"{scenario} imports code from {origin}")
            progress.stage("figures", lambda: result.save(folder, data=False))
        except ArmctlError as err:
            return RunRecord(scenario, folder, None, False, error=str(err))
        gif = None if animation is None else _animate(result, animation, scenario, progress, method)
    if result.status.ok:
        stamp = {"scenario": scenario, "key": run_key(scenario), "sources": rec.sources}
        write_json(make_out(folder) / STAMP, stamp)
    return RunRecord(scenario, folder, result.metrics, False, animation=gif)
