"""``--set section.key=value``: overrides of a scenario's values, read as TOML values."""

import copy
import re
import tomllib
from collections.abc import Iterable
from typing import Any

from ..._safe_eval import shown
from ...errors import ScenarioError

_BARE = re.compile(r"^[A-Za-z_][A-Za-z0-9_.+\-/]*$")


def parse_override(text: str) -> tuple[tuple[str | int, ...], Any]:
    """``"controller.alpha=[11, 2, 6]"`` -> (("controller", "alpha"), [11, 2, 6]).

    The value is read as a TOML value; a bare word that is not one (``sampled``,
    ``pera3``) is taken as a string.  A numeric path part indexes an array of
    tables, counting from 1 (``reference.phases.2.q``).
    """
    if "=" not in text:
        raise ScenarioError(f"--set '{shown(text)}': expected section.key=value")
    lhs, rhs = text.split("=", 1)
    parts = [p.strip() for p in lhs.strip().split(".")]
    if len(parts) < 1 or any(not p for p in parts):
        raise ScenarioError(f"--set '{shown(text)}': expected section.key=value")
    path = tuple(int(p) - 1 if p.isdigit() else p for p in parts)
    if any(isinstance(p, int) and p < 0 for p in path):
        raise ScenarioError(f"--set '{shown(text)}': array positions count from 1")
    rhs = rhs.strip()
    try:
        value = tomllib.loads(f"v = {rhs}")["v"]
    except (RecursionError, MemoryError):
        raise ScenarioError(f"--set {shown(lhs.strip())}: the value is nested too deeply") from None
    except tomllib.TOMLDecodeError:
        if not _BARE.match(rhs):
            raise ScenarioError(
                f"--set {shown(lhs.strip())}: cannot read '{shown(rhs)}' as a TOML value "
                "(quote a string, write lists as [1, 2, 3])"
            ) from None
        value = rhs
    except ValueError:  # an integer of more than 4300 digits
        raise ScenarioError(f"--set {shown(lhs.strip())}: the value is too large to read") from None
    return path, value


def apply_overrides(
    raw: dict[str, Any], overrides: Iterable[str]
) -> tuple[dict[str, Any], set[tuple[str | int, ...]]]:
    """A copy of ``raw`` with each ``section.key=value`` set; and the paths set."""
    data = copy.deepcopy(raw)
    paths: set[tuple[str | int, ...]] = set()
    for text in overrides:
        path, value = parse_override(text)
        node: Any = data
        for i, p in enumerate(path[:-1]):
            container = path[:i] if isinstance(p, int) else path[: i + 1]
            where = ".".join(str(x + 1) if isinstance(x, int) else x for x in container)
            if isinstance(p, int):
                if not isinstance(node, list) or p >= len(node):
                    raise ScenarioError(
                        f"--set {shown(text.split('=')[0])}: no entry {p + 1} in {shown(where)}"
                    )
                node = node[p]
            else:
                if not isinstance(node, dict):
                    raise ScenarioError(
                        f"--set {shown(text.split('=')[0])}: {shown(where)} is not a table"
                    )
                node = node.setdefault(p, {})
        last = path[-1]
        if isinstance(last, int) or not isinstance(node, dict):
            raise ScenarioError(f"--set {shown(text.split('=')[0])}: expected section.key=value")
        node[last] = value
        paths.add(path)
    return data, paths
