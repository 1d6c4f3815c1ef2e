"""What a scenario's strings and nesting must be: printable, one line, not too deep."""

from typing import Any

from ..._safe_eval import shown_value
from ...errors import ScenarioError


def check_printable(text: str, where: str) -> None:
    """A string printed to the terminal holds no control characters (escape codes, CR)."""
    bad = sorted({c for c in text if not c.isprintable()})
    if bad:
        codes = ", ".join(ascii(c) for c in bad)
        raise ScenarioError(f"{where}: must be printable text, got the control characters {codes}")


#: The deepest nesting of tables and lists a scenario may have, levels.
MAX_NESTING = 32


def check_nesting(raw: Any, where: str) -> None:
    """Tables and lists nested at most :data:`MAX_NESTING` deep (no recursion), and every
    key a string (as TOML's are)."""
    stack = [(raw, 0)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_NESTING:
            raise ScenarioError(f"{where}: tables or lists nested deeper than {MAX_NESTING}")
        if isinstance(node, dict):
            for key in node:
                if not isinstance(key, str):
                    raise ScenarioError(f"{where}: a key must be a string, got {shown_value(key)}")
            stack.extend((v, depth + 1) for v in node.values())
        elif isinstance(node, list | tuple):
            stack.extend((v, depth + 1) for v in node)
