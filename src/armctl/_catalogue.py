"""The shipped scenarios, read without building anything (``armctl list`` imports no JAX).

:func:`shipped_scenarios` lists each shipped scenario file with its kind and description,
from the TOML alone; :func:`raw_kind` says what kind of run a scenario file describes.
"""

import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class ShippedScenario:
    """A shipped scenario: its name, its kind (``"sweep of 5 (simulation)"``, ...) and its
    one-line description."""

    name: str
    kind: str
    description: str
    path: Path


def scenario_dir() -> Path:
    """The folder of the shipped scenario files."""
    return Path(str(resources.files("armctl") / "scenarios"))


def scenario_names() -> list[str]:
    """Names of the scenarios shipped with armctl."""
    return sorted(p.stem for p in scenario_dir().glob("*.toml"))


#: Tables only a drawing scenario has (besides ``[shape]``).
DRAWING_ONLY = ("shape", "fit", "canvas", "marker", "sensors", "drawing", "heuristic", "force")


def raw_kind(raw: dict[str, Any]) -> str:
    """The kind of a scenario as read from its file, before validation: ``"drawing"`` for
    one with a ``[shape]`` (or another drawing-only) table, else from ``[simulation]
    mode`` (default continuous)."""
    if any(k in raw for k in DRAWING_ONLY):
        return "drawing"
    sim = raw.get("simulation")
    mode = sim.get("mode", "continuous") if isinstance(sim, dict) else "continuous"
    if not isinstance(mode, str):  # a wrong type: the schema check names it later
        return "simulation"
    return {"sampled": "sampled", "experiment": "experiment"}.get(mode, "simulation")


def kind_label(raw: dict[str, Any]) -> str:
    """``"simulation"``, ``"sweep of 5 (simulation)"``, ``"drawing of 9 runs"``."""
    kind = raw_kind(raw)
    sweep = raw.get("sweep")
    if isinstance(sweep, dict) and isinstance(sweep.get("values"), list):
        return f"sweep of {len(sweep['values'])} ({kind})"
    if kind == "drawing":
        d = raw.get("drawing", {})
        every = ["plain", "heuristic", "force", "inverse_free"]  # armctl.drawing.METHODS
        methods = d.get("methods", every) if isinstance(d, dict) else []
        offsets = d.get("offsets", [0.0]) if isinstance(d, dict) else []
        k = (1 if isinstance(methods, str) else len(methods)) * max(len(offsets), 1)
        return f"drawing of {k} run{'s' if k != 1 else ''}"
    return kind


def shipped_scenarios() -> list[ShippedScenario]:
    """Every shipped scenario, sorted by name."""
    out = []
    for name in scenario_names():
        path = scenario_dir() / f"{name}.toml"
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
        out.append(ShippedScenario(name, kind_label(raw), str(raw.get("description", "")), path))
    return out
