"""Finding and reading a scenario file: a shipped name or a path, TOML with its errors named."""

import os
import re
import tomllib
from pathlib import Path
from typing import Any

from ..._catalogue import scenario_dir, scenario_names
from ...errors import ScenarioError, unknown


def is_path(name_or_path: str) -> bool:
    """Whether a scenario argument is a path (ends in ``.toml`` or holds a path separator)
    rather than the name of a shipped scenario."""
    seps = {"/", os.sep} | ({os.altsep} if os.altsep else set())
    return name_or_path.endswith(".toml") or any(c in name_or_path for c in seps)


def scenario_path(name_or_path: str | Path) -> Path:
    """The file of a shipped scenario (a bare name), or the given path.

    A bare name is always a shipped scenario: a file or folder of that name in the working
    directory does not hide it.  A path is anything ending in ``.toml`` or holding a path
    separator (``./my-scenario`` for a file without the suffix).
    """
    text = str(name_or_path)
    if not text.strip():
        raise ScenarioError(
            "no scenario given (a shipped name, see 'armctl list', or a .toml file)"
        )
    if isinstance(name_or_path, Path) or is_path(text):
        p = Path(name_or_path)
        if p.is_dir():
            raise ScenarioError(f"scenario file '{text}' is a folder, not a file")
        if not p.is_file():
            raise ScenarioError(f"no scenario file '{text}'")
        return p
    if text in scenario_names():
        return scenario_dir() / f"{text}.toml"
    err = unknown("scenario", text, scenario_names())
    if Path(text).exists():
        raise type(err)(f"{err} (for the file in this folder, write ./{text})")
    raise err


_AT_LINE = re.compile(r"\s*\(at line (\d+), column (\d+)\)\s*$")


def read_toml(path: Path) -> tuple[dict[str, Any], str]:
    """The parsed file and its text; a syntax error names the file and line."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise ScenarioError(f"cannot read scenario file {path}: {err}") from None
    try:
        return tomllib.loads(text), text
    except (RecursionError, MemoryError):
        raise ScenarioError(f"{path}: TOML nested too deeply to read") from None
    except tomllib.TOMLDecodeError as err:
        msg = str(err)
        m = _AT_LINE.search(msg)
        if m:
            msg = msg[: m.start()]
            raise ScenarioError(
                f"{path}:{m.group(1)}: TOML syntax error (column {m.group(2)}): {msg}"
            ) from None
        raise ScenarioError(f"{path}: TOML syntax error: {msg}") from None
    except ValueError:  # an integer of more than 4300 digits
        raise ScenarioError(f"{path}: a TOML value too large to read") from None
