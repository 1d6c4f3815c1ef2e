"""The figure map: which file of which shipped run stands for which thesis figure.

``src/armctl/report/figures.toml`` (optional) holds one ``[[figure]]`` table per figure::

    [[figure]]
    thesis = "001"
    number = "Figure 3.8"                # as the thesis numbers it
    scenario = "planar3-gyro-initials"   # the shipped scenario whose run writes it
    file = "path.png"                    # relative to that run's output folder
    caption = "gyroscopic law from the four starts of Figure 3.2"

The reproduction report shows a topic's figures (its ``figures`` list and every entry of
this map whose scenario the topic reads), each captioned with its thesis figure number.
"""

import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from .._catalogue import scenario_names
from ..errors import ClaimsError, did_you_mean

_KEYS = ("thesis", "number", "scenario", "file", "caption")


@dataclass(frozen=True)
class FigureEntry:
    """One thesis figure and the run file that reproduces it."""

    thesis: str
    number: str
    scenario: str
    file: str
    caption: str


def figure_map_path() -> Path:
    """Where the shipped figure map lives (the file may not exist)."""
    return Path(str(resources.files("armctl") / "report" / "figures.toml"))


def load_figures(path: str | Path | None = None) -> tuple[FigureEntry, ...]:
    """The figure map at ``path`` (default: the shipped one), validated; empty when the
    default file does not exist."""
    if path is None:
        path = figure_map_path()
        if not path.is_file():
            return ()
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as err:
        raise ClaimsError(f"{path}: cannot read: {err.strerror or err}") from None
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as err:
        raise ClaimsError(f"{path.name}: not valid TOML: {err}") from None
    for key in raw:
        if key != "figure":
            raise ClaimsError(f"{path.name}: top level: unknown key '{key}' (expected [[figure]])")
    tables = raw.get("figure", [])
    if not isinstance(tables, list):
        raise ClaimsError(f"{path.name}: figure: expected [[figure]] tables")
    shipped = scenario_names()
    out = []
    for i, t in enumerate(tables):
        where = f"{path.name}: figure[{i}]"
        if not isinstance(t, dict):
            raise ClaimsError(f"{where}: expected a table")
        for key in t:
            if key not in _KEYS:
                raise ClaimsError(f"{where}: unknown key '{key}'{did_you_mean(key, _KEYS)}")
        for key in _KEYS:
            if not isinstance(t.get(key), str):
                raise ClaimsError(f"{where}: '{key}' must be a string")
        if t["thesis"] not in ("000", "001"):
            raise ClaimsError(f'{where}.thesis: expected "000" or "001", got {t["thesis"]!r}')
        if t["scenario"] not in shipped:
            hint = did_you_mean(t["scenario"], shipped)
            raise ClaimsError(f"{where}.scenario: unknown scenario '{t['scenario']}'{hint}")
        if not t["file"] or ".." in Path(t["file"]).parts or Path(t["file"]).is_absolute():
            raise ClaimsError(f"{where}.file: '{t['file']}' is not a file inside the run's folder")
        out.append(FigureEntry(*(t[k] for k in _KEYS)))
    return tuple(out)
