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
read from the run's record when the report is made (:mod:`armctl.report._judge`).

**Where a band comes from.**  An ``approx`` check says why its band is what it is, with
exactly one of:

* ``digits = D``: the thesis prints D significant digits; the band is half a unit in the
  last of them (``value = 0.012, digits = 2`` for "1.2 cm": +- 0.0005 m);
* ``reading = "..."`` with ``atol``: the number is read off a plot, with the reading
  error stated;
* ``model = "..."`` with ``rtol`` or ``atol``: a named modelling difference between the
  thesis's set-up and armctl's, of the size the band states;
* ``band = "dotted.path"`` with ``model = "..."``: the band's size is a number the run
  computes (read from the same record: e.g. what a sampled-data hold can do).

**Causes.**  A claim that differs has a known cause only when a computation the report
runs backs it: a ``[claim.cause]`` table with ``text`` and one or more
``[[claim.cause.check]]`` tables (``metric``, ``check`` as above, optional ``scenario`` of
the topic, default the claim's, and ``shows``: what the number is), each judged on its
run's record.  ``explanation`` is prose beside the verdict; without a cause a claim that
differs is ``differs (unexplained)``, whatever the prose says.

Every file is validated as it is read; a mistake is one
:class:`~armctl.errors.ClaimsError` that names the file and the key.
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
    "explanation", "cause",
}  # fmt: skip
_CHECK_KEYS = {"op", "value", "rtol", "atol", "digits", "reading", "model", "band"}
_CAUSE_KEYS = {"text", "check"}
_CAUSE_CHECK_KEYS = {"scenario", "metric", "check", "shows"}


def digits_tolerance(value: float, digits: int) -> float:
    """Half a unit in the last of ``digits`` significant digits of ``value``."""
    if value == 0:
        return 0.0
    return 0.5 * 10.0 ** (math.floor(math.log10(abs(value))) - digits + 1)


@dataclass(frozen=True)
class Check:
    """How armctl's number ``x`` is judged against the thesis's ``value``: ``approx``
    (``|x - value| <= atol + rtol |value|``), an inequality ``x op value``, ``argmax``
    (``x`` is a list whose largest entry is at index ``value``) or ``none`` (not judged).
    A record's ``true``/``false`` is 1/0 (``{ op = ">=", value = 1 }``: it holds).

    An ``approx`` band comes from the printed ``digits``, a plot ``reading`` error, a
    named modelling difference (``model``), or a ``band`` the run computes (the dotted
    path of a number in the same record, the band's atol); see the module docstring."""

    op: str
    value: float | None = None
    rtol: float = 0.0
    atol: float = 0.0
    digits: int | None = None
    reading: str = ""
    model: str = ""
    band: str = ""

    @property
    def kind(self) -> str:
        """Where the band comes from: ``digits``, ``reading``, ``model``, ``band`` (or ``""``
        for a check that is not ``approx``)."""
        if self.op != "approx":
            return ""
        if self.digits is not None:
            return "digits"
        if self.band:
            return "band"
        return "reading" if self.reading else "model"

    def tolerance(self, band: float | None = None) -> float:
        """The band's half-width (the record's ``band`` value for a computed band)."""
        v = float(self.value or 0.0)
        if self.digits is not None:
            return digits_tolerance(v, self.digits)
        if self.band:
            return abs(float(band or 0.0))
        return self.atol + self.rtol * abs(v)

    def holds(self, x: Any, band: float | None = None) -> bool | None:
        """Whether the check holds for ``x`` (``band``: the computed band's value);
        ``None`` for ``op = "none"``.  Raises ``TypeError`` when ``x`` has the wrong type
        for the operator."""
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
            return abs(num - v) <= self.tolerance(band) * (1 + 1e-12)
        return {"<=": num <= v, ">=": num >= v, "<": num < v, ">": num > v}[self.op]

    def band_text(self, band: float | None = None) -> str:
        """The band as a reader sees it: ``"± 0.0005 (the printed digits)"``, ``"± 10 %"``,
        ``"± 3.1e-4 (computed by the run)"``."""
        if self.digits is not None:
            return f"± {self.tolerance():.3g} (the printed digits)"
        if self.band:
            shown = "?" if band is None else f"{abs(band):.3g}"
            return f"± {shown} (computed by the run)"
        tol = []
        if self.rtol:
            tol.append(f"{self.rtol * 100:g} %")
        if self.atol:
            tol.append(f"{self.atol:g}")
        return f"± {' + '.join(tol) or '0'}"

    def share(self) -> str:
        """A modelling band's size as a share of the thesis's number: ``"10 %"``."""
        v = abs(float(self.value or 0.0))
        if self.rtol and not self.atol:
            return f"{self.rtol * 100:g} %"
        if v:
            return f"{(self.atol + self.rtol * v) / v * 100:.2g} %"
        return f"± {self.atol:g}"

    def text(self, band: float | None = None) -> str:
        """The check as a reader sees it: ``"≈ 0.012 ± 10 %"``, ``"< 1"``, ``"argmax = 2"``."""
        if self.op == "none":
            return "shown, not judged"
        if self.op == "argmax":
            return f"largest at index {int(self.value or 0)}"
        if self.op == "approx":
            return f"≈ {self.value:g} {self.band_text(band)}"
        return f"{self.op} {self.value:g}"


@dataclass(frozen=True)
class CauseCheck:
    """One computation that backs a cause: the number at ``metric`` in ``scenario``'s
    record, judged by ``check``; ``shows`` says what it is."""

    scenario: str
    metric: str
    check: Check
    shows: str


@dataclass(frozen=True)
class Cause:
    """Why a claim differs (``text``), and the computations that back it."""

    text: str
    checks: tuple[CauseCheck, ...]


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
    cause: Cause | None = None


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
    if rtol < 0 or atol < 0:
        raise _fail(path, where, "'rtol' and 'atol' must not be negative")
    if op == "argmax" and (value is None or value != int(value) or value < 0):
        raise _fail(path, f"{where}.value", "op 'argmax' needs a list index (0, 1, ...)")
    digits = raw.get("digits")
    if digits is not None and (
        isinstance(digits, bool) or not isinstance(digits, int) or digits < 1
    ):
        raise _fail(
            path, f"{where}.digits", f"expected a count of digits (1, 2, ...), got {digits!r}"
        )
    if op == "approx" and digits is None and "band" not in raw and rtol <= 0 and atol <= 0:
        raise _fail(path, where, "op 'approx' needs a positive 'rtol' or 'atol' (or 'digits', "
                    "or a computed 'band')")  # fmt: skip
    reading = _str(path, raw, "reading", where, required=False)
    model = _str(path, raw, "model", where, required=False)
    band = _str(path, raw, "band", where, required=False)
    if band and any(not part for part in band.split(".")):
        raise _fail(path, f"{where}.band", f"'{band}' is not a dotted path")
    if op == "approx":
        kinds = [k for k, v in (("digits", digits is not None), ("reading", reading),
                                ("band", band)) if v]  # fmt: skip
        if len(kinds) > 1:
            raise _fail(path, where, f"one source of the band, not {' and '.join(kinds)}")
        if not kinds and not model:
            raise _fail(path, where, "op 'approx' needs where its band comes from: 'digits' "
                        "(the printed digits), 'reading' (a plot's reading error), 'model' "
                        "(a named modelling difference) or 'band' (computed by the run)")  # fmt: skip
        if band and not model:
            raise _fail(path, where, "a computed 'band' needs 'model': the difference it measures")
        if digits is not None and (rtol or atol or (value or 0.0) == 0.0):
            raise _fail(
                path, where, "'digits' is the whole band (no rtol or atol), of a non-zero value"
            )
    elif digits is not None or reading or band:
        raise _fail(path, where, f"'digits', 'reading' and 'band' are for op 'approx', not '{op}'")
    return Check(op, value, rtol, atol, digits, reading, model, band)


def _cause(path: Path, raw: Any, where: str, scenario: str, scenarios: tuple[str, ...]) -> Cause:
    if not isinstance(raw, dict):
        raise _fail(
            path, where, f"expected a table {{ text = ..., check = [...] }}, got {_kind(raw)}"
        )
    _unknown(path, raw, _CAUSE_KEYS, where)
    text = _str(path, raw, "text", where)
    checks = raw.get("check")
    if not isinstance(checks, list) or not checks:
        raise _fail(path, where, "a cause needs at least one [[...cause.check]]: the "
                    "computation that backs it")  # fmt: skip
    out = []
    for i, c in enumerate(checks):
        w = f"{where}.check[{i}]"
        if not isinstance(c, dict):
            raise _fail(path, w, f"expected a table, got {_kind(c)}")
        _unknown(path, c, _CAUSE_CHECK_KEYS, w)
        scn = _str(path, c, "scenario", w, required=False) or scenario
        if scn not in scenarios:
            raise _fail(path, f"{w}.scenario", f"'{scn}' is not in the topic's scenarios"
                        f"{did_you_mean(scn, scenarios)}")  # fmt: skip
        metric = _str(path, c, "metric", w)
        if not metric or any(not part for part in metric.split(".")):
            raise _fail(path, f"{w}.metric", f"'{metric}' is not a dotted path")
        if "check" not in c:
            raise _fail(path, w, "missing key 'check'")
        check = _check(path, c["check"], f"{w}.check")
        if check.op == "none":
            raise _fail(path, f"{w}.check", "a cause's check must judge (not op 'none')")
        out.append(CauseCheck(scn, metric, check, _str(path, c, "shows", w)))
    return Cause(text, tuple(out))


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
    cause = None if "cause" not in t else _cause(path, t["cause"], f"{where}.cause", scenario,
                                                  scenarios)  # fmt: skip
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
        cause=cause,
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
