"""The scenario the studio edits: its table as written, the edits, and saving it as a file.

A :class:`Document` keeps the scenario's table as read (a ``[sweep]`` table left out: the
studio edits one run) and the file it came from, whose folder the table's relative file
names are read from.  Every edit makes a new table (:func:`with_value`); :func:`scenario_of`
validates one exactly as ``armctl run`` does, and :func:`save` writes it as a ``.toml`` that
``armctl run`` reproduces: numbers written as their shortest round-trip decimals, and every
relative file name rewritten so that it names the same file from the saved file's folder.
"""

import copy
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..scenario.parts import relocate_files


@dataclass(frozen=True)
class Document:
    """A scenario open in the studio: ``name``, the file ``path`` and its table ``raw``."""

    name: str
    path: Path
    raw: dict[str, Any]

    @property
    def folder(self) -> Path:
        return self.path.parent


def open_document(scenario: str | Path) -> Document:
    """The scenario (a shipped name or a ``.toml`` path) as a :class:`Document`; its kind is
    checked (the studio runs simulations, sampled-data runs and experiments)."""
    from ..scenario.parts import raw_kind, read_toml, scenario_path

    path = scenario_path(scenario)
    raw, _ = read_toml(path)
    raw.pop("sweep", None)
    kind = raw_kind(raw)
    if kind == "drawing":
        raise InputError(
            f"studio: {path.stem} is a drawing scenario; the studio runs simulations, "
            "sampled-data runs and experiments"
        )
    return Document(path.stem, path.resolve(), raw)


def scenario_of(doc: Document, raw: dict[str, Any]):
    """``raw`` validated as the scenario ``armctl run`` would load from ``doc``'s file (the
    same name and folder); a :class:`~armctl.scenario.Scenario`."""
    from ..scenario import scenario_from_dict

    return scenario_from_dict(copy.deepcopy(raw), name=doc.name, path=doc.path)


def value_at(raw: dict[str, Any], resolved: dict[str, Any], section: str, key: str) -> Any:
    """The value of ``section.key``: as written in ``raw``, else the resolved default."""
    table = raw.get(section, {})
    if key in table:
        return table[key]
    return resolved.get(section, {}).get(key)


def with_value(
    raw: dict[str, Any], resolved: dict[str, Any], section: str, key: str, index, value
) -> dict[str, Any]:
    """A copy of ``raw`` with ``section.key`` (entry ``index`` of a per-joint list) set to
    ``value``.  A list's other entries keep their resolved numbers."""
    out = copy.deepcopy(raw)
    table = out.setdefault(section, {})
    if index is None:
        table[key] = value
        return out
    current = resolved.get(section, {}).get(key)
    written = table.get(key, current)
    if isinstance(written, int | float) and not isinstance(written, bool):
        n = len(current) if isinstance(current, list) else index + 1
        written = [float(written)] * n
    entries = list(current if isinstance(written, str) or written is None else written)
    entries[index] = value
    table[key] = entries
    return out


# ---------------------------------------------------------------------------
# TOML
# ---------------------------------------------------------------------------

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(k: str) -> str:
    return k if _BARE_KEY.match(k) else '"' + k.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)  # the shortest decimal that reads back as the same double
    if isinstance(v, str):
        escaped = v.replace("\\", "\\\\").replace('"', '\\"')
        return '"' + "".join(c if c.isprintable() else f"\\u{ord(c):04x}" for c in escaped) + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    raise InputError(f"studio: cannot write a {type(v).__name__} into a scenario file")


def _is_tables(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def to_toml(data: dict[str, Any], prefix: str = "") -> str:
    """``data`` as TOML: scalars and arrays first, then tables and arrays of tables."""
    lines = [f"{_key(k)} = {_value(v)}" for k, v in data.items()
             if not isinstance(v, dict) and not _is_tables(v)]  # fmt: skip
    out = "\n".join(lines)
    for k, v in data.items():
        name = f"{prefix}{_key(k)}"
        if isinstance(v, dict):
            body = to_toml(v, prefix=f"{name}.")
            out = out.rstrip("\n") + f"\n\n[{name}]\n" + body
        elif _is_tables(v):
            for item in v:
                out = out.rstrip("\n") + f"\n\n[[{name}]]\n" + to_toml(item, prefix=f"{name}.")
    return out.strip("\n") + "\n"


# ---------------------------------------------------------------------------
# saving
# ---------------------------------------------------------------------------


def _file_refs(raw: dict[str, Any], base: Path) -> list[tuple[str, Path]]:
    """(where, file) of every file the table names from its folder ``base``: ``[robot]
    file`` and a ``type`` naming a ``.py`` file (phases included), read through
    :func:`armctl.scenario.parts.relocate_files` (to absolute paths)."""
    absolute = relocate_files(raw, base, None)
    out = []
    robot = absolute.get("robot")
    if isinstance(robot, dict) and isinstance(robot.get("file"), str):
        out.append(("[robot] file", Path(robot["file"])))
    for section in ("controller", "reference"):
        table = absolute.get(section)
        if not isinstance(table, dict):
            continue
        types = [table.get("type")] + [p.get("type") for p in table.get("phases") or ()
                                       if isinstance(p, dict)]  # fmt: skip
        for t in types:
            if isinstance(t, str) and ":" in t and Path(t.rpartition(":")[0]).is_absolute():
                out.append((f"[{section}] type", Path(t.rpartition(":")[0])))
    return out


def _inside(path: Path, folder: Path) -> bool:
    try:
        path.resolve().relative_to(folder.resolve())
    except ValueError:
        return False
    return True


def relocated(raw: dict[str, Any], source: Path, dest: Path) -> tuple[dict[str, Any], list[str]]:
    """``raw`` (written for the file ``source``) rewritten for a file at ``dest``: every
    relative file name names the same file from ``dest``'s folder
    (:func:`armctl.scenario.parts.relocate_files`).  The warnings: one per file outside
    ``dest``'s folder tree (``armctl run`` then needs ``--allow-outside``)."""
    out = relocate_files(raw, source.parent, dest.parent)
    warnings = [
        f"{where} names {target}, outside the saved file's folder: "
        f"'armctl run {dest}' needs --allow-outside"
        for where, target in _file_refs(raw, source.parent)
        if not _inside(target, dest.parent)
    ]
    return out, warnings


def save(doc: Document, raw: dict[str, Any], dest: str | Path, *, force: bool = False):
    """Write ``raw`` to ``dest`` as a scenario file that ``armctl run`` reproduces; the
    path written and the warnings (files outside its folder).  An existing file is refused
    unless ``force``."""
    from .._io import write_text

    dest = Path(dest).expanduser()
    if dest.suffix != ".toml":
        raise InputError(f"studio: save as '{dest}': a scenario file ends in .toml")
    if dest.exists() and not force:
        raise InputError(f"studio: {dest} exists; choose another name or overwrite it")
    if not dest.parent.is_dir():
        raise InputError(f"studio: no folder {dest.parent}")
    table, warnings = relocated(raw, doc.path, dest)
    write_text(dest, to_toml(table))
    return dest, warnings


def default_save_path(doc: Document, folder: Path) -> Path:
    """``<folder>/<name>-studio.toml``, numbered when it exists."""
    base = folder / f"{doc.name}-studio.toml"
    i = 2
    while base.exists():
        base = folder / f"{doc.name}-studio-{i}.toml"
        i += 1
    return base


def local_scenarios(folder: Path) -> list[Path]:
    """The ``.toml`` files of ``folder`` that read as closed-loop scenarios (they have
    ``[controller]`` and ``[simulation]`` tables)."""
    import tomllib

    out = []
    for p in sorted(folder.glob("*.toml")):
        try:
            raw = tomllib.loads(p.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, ValueError):
            continue
        if isinstance(raw.get("controller"), dict) and isinstance(raw.get("simulation"), dict):
            out.append(p)
    return out
