"""The claims registry: the theses' statements and numbers, one TOML file per topic.

A topic file (``src/armctl/report/claims/<topic>.toml``) names the shipped scenarios it
reads and holds one ``[[claim]]`` table per statement::

    title = "000 §5.2: the circle (Figures 5.3-5.5)"
    thesis = "000"
    scenarios = ["pera3-circle-sim"]
    figures = ["pera3-circle-sim/positions.png"]     # optional, run-relative
    animation = "pera3-circle-sim"                   # optional
    animation_method = "inverse_free"                # optional: a drawing's run to animate

    [[claim]]
    id = "000-5.2-settle"
    where = "§5.2, L1350"
    statement = "Convergence is achieved well within one second"
    thesis_value = "well within 1 s"
    scenario = "pera3-circle-sim"
    metric = "settle_time"          # dotted path into the run's metrics.json record
    unit = "s"
    check = { op = "<", value = 1.0 }
    explanation = ""

``check.value`` is the thesis's printed number, never an armctl result: armctl's number is
read from the run's record when the report is made (:mod:`armctl.report._judge`).  Every
file is validated as it is read; a mistake is one :class:`~armctl.errors.ClaimsError` that
names the file and the key.
"""

import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from .._catalogue import scenario_names
from ..errors import ClaimsError, did_you_mean

#: The comparison operators of ``check.op``.
OPS = ("approx", "<=", ">=", "<", ">", "argmax", "none")

_TOPIC_KEYS = {"title", "thesis", "scenarios", "figures", "animation", "animation_method", "claim"}
_CLAIM_KEYS = {
    "id", "where", "statement", "thesis_value", "scenario", "metric", "unit", "check",
    "explanation",
}  # fmt: skip
_CHECK_KEYS = {"op", "value", "rtol", "atol"}


@dataclass(frozen=True)
class Check:
    """How armctl's number ``x`` is judged against the thesis's ``value``: ``approx``
    (``|x - value| <= atol + rtol |value|``), an inequality ``x op value``, ``argmax``
    (``x`` is a list whose largest entry is at index ``value``) or ``none`` (not judged).
    A record's ``true``/``false`` is 1/0 (``{ op = ">=", value = 1 }``: it holds)."""

    op: str
    value: float | None = None
    rtol: float = 0.0
    atol: float = 0.0

    def holds(self, x: Any) -> bool | None:
        """Whether the check holds for ``x``; ``None`` for ``op = "none"``.  Raises
        ``TypeError`` when ``x`` has the wrong type for the operator."""
        if self.op == "none":
            return None
        v = float(self.value or 0.0)
        if self.op == "argmax":
            if not isinstance(x, list) or not x or any(_num(e) is None for e in x):
                raise TypeError("argmax needs a list of numbers")
            nums = [float(e) for e in x]
            return nums.index(max(nums)) == int(v)
        num = float(x) if isinstance(x, bool) else _num(x)  # a record's yes/no counts as 1/0
        if num is None:
            raise TypeError(f"{self.op} needs a number, the record holds {_kind(x)}")
        if self.op == "approx":
            return abs(num - v) <= self.atol + self.rtol * abs(v)
        return {"<=": num <= v, ">=": num >= v, "<": num < v, ">": num > v}[self.op]

    def text(self) -> str:
        """The check as a reader sees it: ``"≈ 0.012 (±10 %)"``, ``"< 1"``, ``"argmax = 2"``."""
        if self.op == "none":
            return "shown, not judged"
        if self.op == "argmax":
            return f"largest at index {int(self.value or 0)}"
        if self.op == "approx":
            tol = []
            if self.rtol:
                tol.append(f"{self.rtol * 100:g} %")
            if self.atol:
                tol.append(f"{self.atol:g}")
            return f"≈ {self.value:g} (± {' + '.join(tol) or '0'})"
        return f"{self.op} {self.value:g}"


@dataclass(frozen=True)
class Claim:
    """One statement of a thesis, with where armctl's number for it is read."""

    id: str
    where: str
    statement: str
    thesis_value: str
    scenario: str
    metric: str
    unit: str
    check: Check
    explanation: str
    topic: str


@dataclass(frozen=True)
class Topic:
    """One claims file: a section or figure of a thesis and its claims."""

    name: str
    title: str
    thesis: str
    scenarios: tuple[str, ...]
    figures: tuple[str, ...]
    animation: str | None
    claims: tuple[Claim, ...]
    path: Path
    #: the drawing method whose run the animation shows (None: the drawing's first run)
    animation_method: str | None = None


def _num(x: Any) -> float | None:
    if isinstance(x, bool) or not isinstance(x, int | float):
        return None
    return float(x)


def _kind(x: Any) -> str:
    return "nothing (null)" if x is None else f"a {type(x).__name__}"


def claims_dir() -> Path:
    """The folder of the shipped claims files."""
    return Path(str(resources.files("armctl") / "report" / "claims"))


def _fail(path: Path, where: str, text: str) -> ClaimsError:
    return ClaimsError(f"{path.name}: {where}: {text}")


def _str(path: Path, table: dict, key: str, where: str, required: bool = True) -> str:
    if key not in table:
        if required:
            raise _fail(path, where, f"missing key '{key}'")
        return ""
    value = table[key]
    if not isinstance(value, str):
        raise _fail(path, f"{where}.{key}", f"expected a string, got {_kind(value)}")
    return value


def _unknown(path: Path, table: dict, known: set[str], where: str) -> None:
    for key in table:
        if key not in known:
            hint = did_you_mean(key, known)
            raise _fail(path, where, f"unknown key '{key}'{hint}")


def _number(path: Path, table: dict, key: str, where: str) -> float | None:
    if key not in table:
        return None
    value = _num(table[key])
    if value is None or not math.isfinite(value):
        raise _fail(path, f"{where}.{key}", f"expected a finite number, got {table[key]!r}")
    return value


def _check(path: Path, raw: Any, where: str) -> Check:
    if not isinstance(raw, dict):
        raise _fail(path, where, f"expected a table {{ op = ..., value = ... }}, got {_kind(raw)}")
    _unknown(path, raw, _CHECK_KEYS, where)
    op = _str(path, raw, "op", where)
    if op not in OPS:
        raise _fail(path, f"{where}.op", f"unknown op '{op}'{did_you_mean(op, OPS)}; "
                    f"choose from: {', '.join(OPS)}")  # fmt: skip
    value = _number(path, raw, "value", where)
    rtol = _number(path, raw, "rtol", where) or 0.0
    atol = _number(path, raw, "atol", where) or 0.0
    if op != "none" and value is None:
        raise _fail(path, where, f"op '{op}' needs a 'value' (the thesis's number)")
    if op == "approx" and rtol <= 0 and atol <= 0:
        raise _fail(path, where, "op 'approx' needs a positive 'rtol' or 'atol'")
    if rtol < 0 or atol < 0:
        raise _fail(path, where, "'rtol' and 'atol' must not be negative")
    if op == "argmax" and (value is None or value != int(value) or value < 0):
        raise _fail(path, f"{where}.value", "op 'argmax' needs a list index (0, 1, ...)")
    return Check(op, value, rtol, atol)


def read_topic(path: str | Path) -> Topic:
    """One claims file, validated (see the module docstring)."""
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as err:
        raise ClaimsError(f"{path}: cannot read: {err.strerror or err}") from None
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as err:
        raise ClaimsError(f"{path.name}: not valid TOML: {err}") from None
    _unknown(path, raw, _TOPIC_KEYS, "top level")
    title = _str(path, raw, "title", "top level")
    thesis = _str(path, raw, "thesis", "top level")
    if thesis not in ("000", "001"):
        raise _fail(path, "thesis", f'expected "000" or "001", got {thesis!r}')
    shipped = scenario_names()
    scenarios = raw.get("scenarios")
    if (
        not isinstance(scenarios, list)
        or not scenarios
        or not all(isinstance(s, str) for s in scenarios)
    ):
        raise _fail(path, "scenarios", "expected a non-empty list of scenario names")
    for s in scenarios:
        if s not in shipped:
            raise _fail(path, "scenarios", f"unknown scenario '{s}'{did_you_mean(s, shipped)}")
    figures = raw.get("figures", [])
    if not isinstance(figures, list) or not all(isinstance(f, str) for f in figures):
        raise _fail(path, "figures", "expected a list of 'scenario/file' strings")
    for f in figures:
        scn, _, file = f.partition("/")
        if scn not in scenarios or not file or ".." in Path(file).parts:
            raise _fail(path, "figures", f"'{f}' is not '<one of the topic's scenarios>/<file>'")
    animation = raw.get("animation")
    if animation is not None and animation not in scenarios:
        raise _fail(path, "animation", f"'{animation}' is not one of the topic's scenarios")
    method = raw.get("animation_method")
    if method is not None and (animation is None or not isinstance(method, str)):
        raise _fail(path, "animation_method", "a method name, beside an animation")
    tables = raw.get("claim")
    if not isinstance(tables, list) or not tables:
        raise _fail(path, "claim", "expected at least one [[claim]] table")
    claims = tuple(_claim(path, t, i, tuple(scenarios)) for i, t in enumerate(tables))
    return Topic(path.stem, title, thesis, tuple(scenarios), tuple(figures), animation,
                 claims, path, method)  # fmt: skip


def _claim(path: Path, t: Any, i: int, scenarios: tuple[str, ...]) -> Claim:
    where = f"claim[{i}]"
    if not isinstance(t, dict):
        raise _fail(path, where, f"expected a table, got {_kind(t)}")
    cid = _str(path, t, "id", where)
    where = f"claim '{cid}'"
    _unknown(path, t, _CLAIM_KEYS, where)
    scenario = _str(path, t, "scenario", where)
    if scenario not in scenarios:
        raise _fail(path, f"{where}.scenario", f"'{scenario}' is not in the topic's scenarios"
                    f"{did_you_mean(scenario, scenarios)}")  # fmt: skip
    metric = _str(path, t, "metric", where)
    if not metric or any(not part for part in metric.split(".")):
        raise _fail(path, f"{where}.metric", f"'{metric}' is not a dotted path")
    if "check" not in t:
        raise _fail(path, where, "missing key 'check'")
    return Claim(
        id=cid,
        where=_str(path, t, "where", where),
        statement=_str(path, t, "statement", where),
        thesis_value=_str(path, t, "thesis_value", where),
        scenario=scenario,
        metric=metric,
        unit=_str(path, t, "unit", where, required=False),
        check=_check(path, t["check"], f"{where}.check"),
        explanation=_str(path, t, "explanation", where, required=False),
        topic=path.stem,
    )


def load_claims(folder: str | Path | None = None) -> tuple[Topic, ...]:
    """Every topic file of ``folder`` (default: the shipped claims), sorted by name, with
    claim ids unique across all of them."""
    folder = claims_dir() if folder is None else Path(folder)
    if not folder.is_dir():
        raise ClaimsError(f"{folder}: no claims folder there")
    topics = tuple(read_topic(p) for p in sorted(folder.glob("*.toml")))
    seen: dict[str, str] = {}
    for topic in topics:
        for c in topic.claims:
            if c.id in seen:
                raise ClaimsError(
                    f"{topic.path.name}: claim '{c.id}': id used already in {seen[c.id]}"
                )
            seen[c.id] = topic.path.name
    return topics
