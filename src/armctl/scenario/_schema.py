"""Keys of a scenario file: what each one may hold, and one clear error per mistake.

A :class:`Key` describes one entry of a table (its kind, whether it is required,
its default, whether it has one value per joint).  :func:`check_table` checks a
table against a ``dict[str, Key]`` and returns it resolved: expressions
evaluated, defaults filled in.  Per-joint lengths are checked later, by
:func:`check_lengths`, once the robot (and so n) is known.

Every error is a :class:`armctl.errors.ScenarioError` whose message starts with the
place of the mistake: ``file.toml:12: [controller] alpha: ...`` (the line is found
by a look at the text, so it is given where it can be found), or
``--set controller.alpha: ...`` for a command-line override.
"""

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .._safe_eval import counted, number, shown_value
from ..errors import InputError, ScenarioError, did_you_mean

#: The kinds of value a key may hold.
KEY_KINDS = (
    "str",  # a string (optionally one of ``choices``)
    "bool",  # true / false
    "int",  # an integer
    "number",  # a number or a safe expression string ("pi/2")
    "vector",  # a list of numbers
    "number_or_vector",  # one number for every joint, or a list
    "matrix",  # a list (the diagonal) or a list of lists (the full matrix)
    "tables",  # an array of tables, checked by the owner of the key
    "numbers_by_name",  # a table of names to numbers ({ joint = 0.02 })
    "any",  # any value, passed as written (checked by the key's owner)
)


@dataclass(frozen=True)
class Key:
    """One key of a scenario table.

    - ``kind``: one of :data:`KEY_KINDS`.
    - ``required``: the key must be given (``default`` is then unused).
    - ``default``: the value when the key is absent (``None``: no value, or a
      per-joint default filled in by the builder, documented in ``doc``).
    - ``per_joint``: a vector has n entries, a matrix is n x n (n = the robot's joints).
    - ``positive``: numbers (every entry) must be > 0.
    - ``choices``: the allowed strings of a ``str`` key.
    - ``doc``: one line for the documentation and ``armctl list --keys``.
    """

    kind: str
    required: bool = False
    default: Any = None
    per_joint: bool = False
    positive: bool = False
    choices: tuple[str, ...] = ()
    doc: str = ""

    def __post_init__(self):
        if self.kind not in KEY_KINDS:
            raise ValueError(f"unknown key kind '{self.kind}'")


@dataclass
class Source:
    """Where the values came from, to name the place of a mistake."""

    file: str
    text: str = ""
    overrides: set[tuple[str | int, ...]] = field(default_factory=set)

    def where(self, path: tuple[str | int, ...], table: bool = False) -> str:
        """``"file.toml:12: [controller] alpha"`` or ``"--set controller.alpha"``.

        ``table=True``: ``path`` names a table (``("simulation",)``), not a key.
        """
        for k in range(len(path), 0, -1):
            if path[:k] in self.overrides:
                return printable(
                    "--set " + ".".join(str(p + 1) if isinstance(p, int) else p for p in path)
                )
        line = _line_of(self.text, path, table)
        head = f"{self.file}:{line}" if line else self.file
        return printable(f"{head}: {_describe(path, table)}")


def printable(text: str) -> str:
    """``text`` with control characters (escape codes, CR, newlines) written as escapes."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else ascii(c)[1:-1] for c in text)


def _label(path: tuple[str | int, ...]) -> str:
    """``reference.phases #2`` for ``("reference", "phases", 1)``."""
    text = ""
    for p in path:
        text += f" #{p + 1}" if isinstance(p, int) else (f".{p}" if text else str(p))
    return text


def _describe(path: tuple[str | int, ...], table: bool) -> str:
    """``[controller] alpha``, ``[reference.phases #2] q``, ``description``, ``[simulation]``."""
    if table:
        return f"[{_label(path)}]" if path else "(top level)"
    if len(path) == 1:
        return str(path[0])
    return f"[{_label(path[:-1])}] {path[-1]}"


_HEADER = re.compile(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")


def _line_of(text: str, path: tuple[str | int, ...], table: bool) -> int | None:
    """The line of ``path`` in the TOML text, a best effort (None where not found).

    A key's line inside its table, or a table's header line.
    """
    if not text or not path:
        return None
    tpath, key = (path, None) if table else (path[:-1], path[-1])
    want = ".".join(str(p) for p in tpath if not isinstance(p, int))
    index = next((p for p in tpath if isinstance(p, int)), 0)
    key_re = re.compile(rf"^\s*[\"']?{re.escape(str(key))}[\"']?\s*=") if key else None
    current, seen = "", {"": 0}
    header_line = None
    for no, line in enumerate(text.splitlines(), start=1):
        m = _HEADER.match(line)
        if m:
            current = re.sub(r"[\s\"']", "", m.group(1))
            seen[current] = seen.get(current, -1) + 1
            if current == want and seen[current] == index and header_line is None:
                header_line = no
            continue
        if key_re and current == want and seen.get(current) == index and key_re.match(line):
            return no
    if key is not None:  # the key may be a table of its own: its header
        sub = f"{want}.{key}" if want else str(key)
        for no, line in enumerate(text.splitlines(), start=1):
            m = _HEADER.match(line)
            if m and re.sub(r"[\s\"']", "", m.group(1)) == sub:
                return no
    return header_line


def _type_name(value: Any) -> str:
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, int | float):
        return "number"
    if isinstance(value, str):
        return "string"
    if isinstance(value, list):
        return "list"
    if isinstance(value, dict):
        return "table"
    return type(value).__name__


def _show(value: Any) -> str:
    return shown_value(value)


def _number(value: Any, where: str, positive: bool) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise ScenarioError(f"{where}: expected a number, got {_type_name(value)} {_show(value)}")
    try:
        x = number(value, where)
    except InputError as err:
        detail = str(err).removeprefix(f"{where}: ")
        if isinstance(value, str):
            detail = f'expected a number or an arithmetic expression like "pi/2"; {detail}'
        raise ScenarioError(f"{where}: {detail}") from None
    if positive and not x > 0:
        raise ScenarioError(f"{where}: must be positive, got {_show(value)}")
    return x


def _numbers(value: Any, where: str, positive: bool) -> list[float]:
    if not isinstance(value, list):
        raise ScenarioError(
            f"{where}: expected a list of numbers, got {_type_name(value)} {_show(value)}"
        )
    return [_number(v, f"{where}[{i}]", positive) for i, v in enumerate(value)]


def check_value(key: Key, value: Any, where: str) -> Any:
    """One value checked against its :class:`Key`; the resolved value (floats for numbers)."""
    kind = key.kind
    if kind == "str":
        if not isinstance(value, str):
            raise ScenarioError(
                f"{where}: expected a string, got {_type_name(value)} {_show(value)}"
            )
        if key.choices and value not in key.choices:
            raise ScenarioError(
                f"{where}: '{printable(value)}' is not one of {', '.join(key.choices)}"
                f"{did_you_mean(value, key.choices)}"
            )
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise ScenarioError(
                f"{where}: expected true or false, got {_type_name(value)} {_show(value)}"
            )
        return value
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(
                f"{where}: expected an integer, got {_type_name(value)} {_show(value)}"
            )
        if key.positive and value < 1:
            raise ScenarioError(f"{where}: must be at least 1, got {value}")
        return value
    if kind == "number":
        return _number(value, where, key.positive)
    if kind == "vector":
        return _numbers(value, where, key.positive)
    if kind == "number_or_vector":
        if isinstance(value, list):
            return _numbers(value, where, key.positive)
        return _number(value, where, key.positive)
    if kind == "matrix":
        if isinstance(value, list) and value and all(isinstance(r, list) for r in value):
            return [_numbers(r, f"{where}[{i}]", False) for i, r in enumerate(value)]
        if isinstance(value, list) and any(isinstance(r, list) for r in value):
            raise ScenarioError(
                f"{where}: mixes numbers and lists; write the diagonal as a list of "
                "numbers or the full matrix as a list of rows"
            )
        if not isinstance(value, list):
            raise ScenarioError(
                f"{where}: expected a list (the diagonal) or a list of rows, "
                f"got {_type_name(value)} {_show(value)}"
            )
        return _numbers(value, where, key.positive)
    if kind == "numbers_by_name":
        if not isinstance(value, dict):
            raise ScenarioError(
                f"{where}: expected a table of names to numbers ({{ name = 0.0 }}), "
                f"got {_type_name(value)} {_show(value)}"
            )
        return {
            name: _number(v, f"{where}.{printable(str(name))}", key.positive)
            for name, v in value.items()
        }
    if kind == "any":
        return value
    if kind == "tables":
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise ScenarioError(
                f"{where}: expected an array of tables ([[...]] sections), "
                f"got {_type_name(value)} {_show(value)}"
            )
        return value
    raise AssertionError(kind)


def check_table(
    table: Any,
    keys: Mapping[str, Key],
    path: tuple[str | int, ...],
    src: Source,
) -> dict[str, Any]:
    """``table`` checked against ``keys``: unknown keys, missing keys, types; defaults filled."""
    if not isinstance(table, dict):
        raise ScenarioError(
            f"{src.where(path, table=True)}: expected a table, got {_type_name(table)} {_show(table)}"
        )
    for name in table:
        if name not in keys:
            raise ScenarioError(
                f"{src.where((*path, name))}: unknown key '{printable(str(name))}'"
                f"{did_you_mean(name, keys)}; "
                f"allowed: {', '.join(sorted(keys))}"
            )
    out: dict[str, Any] = {}
    for name, key in keys.items():
        if name in table:
            out[name] = check_value(key, table[name], src.where((*path, name)))
        elif key.required:
            raise ScenarioError(f"{src.where(path, table=True)}: missing required key '{name}'")
        elif key.default is not None:
            out[name] = key.default
    return out


def check_lengths(
    table: dict[str, Any],
    keys: Mapping[str, Key],
    n: int,
    robot: str,
    path: tuple[str | int, ...],
    src: Source,
) -> None:
    """Per-joint keys have n entries (vectors) or are n x n (matrices)."""
    for name, key in keys.items():
        if not key.per_joint or name not in table:
            continue
        value, where = table[name], src.where((*path, name))
        joints = f"one per joint of the {n}-joint robot '{robot}'"
        if key.kind == "number_or_vector" and not isinstance(value, list):
            continue
        if key.kind == "matrix" and value and isinstance(value[0], list):
            if len(value) != n or any(len(r) != n for r in value):
                shape = f"{len(value)}x{max((len(r) for r in value), default=0)}"
                raise ScenarioError(f"{where}: expected a {n}x{n} matrix ({joints}), got {shape}")
            continue
        if len(value) != n:
            raise ScenarioError(
                f"{where}: expected {counted(n, 'number')} ({joints}), got {len(value)}"
            )
