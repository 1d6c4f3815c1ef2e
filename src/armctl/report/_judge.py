"""A claim's verdict: armctl's number read from the run's record and checked.

The verdict of a claim is ``"agrees"`` when its check holds; otherwise ``"differs (known
cause)"`` when the claim carries an explanation, else ``"differs (unexplained)"``.  A
claim with ``op = "none"`` is ``"shown"`` (not judged); a claim whose scenario was not run
is ``"not run"``; a metric path the record does not have (or a value of the wrong type) is
``"error"`` with the reason, so one bad claim never stops the report.
"""

from dataclasses import dataclass
from typing import Any

from ._claims import Claim

AGREES = "agrees"
KNOWN = "differs (known cause)"
UNEXPLAINED = "differs (unexplained)"
SHOWN = "shown"
NOT_RUN = "not run"
ERROR = "error"

#: Every verdict, in the order the summary counts them.
VERDICTS = (AGREES, KNOWN, UNEXPLAINED, NOT_RUN, SHOWN, ERROR)


@dataclass(frozen=True)
class Outcome:
    """A claim judged: armctl's value (as the record holds it; ``None`` when not read),
    the verdict and, for ``error`` and ``not run``, why."""

    claim: Claim
    value: Any
    verdict: str
    detail: str = ""


def lookup(record: Any, path: str) -> Any:
    """The value at a dotted ``path`` in a metrics record: keys of tables, indices of lists
    (``"runs.2.max_path_deviation_m"``).  Raises ``KeyError`` naming the part missing."""
    value = record
    done: list[str] = []
    for part in path.split("."):
        if isinstance(value, dict):
            if part not in value:
                where = ".".join(done) or "the record"
                raise KeyError(f"no '{part}' in {where} (keys: {', '.join(sorted(value))})")
            value = value[part]
        elif isinstance(value, list):
            try:
                value = value[int(part)]
            except (ValueError, IndexError):
                raise KeyError(
                    f"'{part}' is not an index of {'.'.join(done)} (length {len(value)})"
                ) from None
        else:
            raise KeyError(f"{'.'.join(done)} is a {type(value).__name__}, it has no '{part}'")
        done.append(part)
    return value


def judge(claim: Claim, record: dict[str, Any] | None, why_not: str = "") -> Outcome:
    """The outcome of ``claim`` on its scenario's ``record`` (``None``: not run, ``why_not``
    says why)."""
    if record is None:
        return Outcome(claim, None, NOT_RUN, why_not)
    if record.get("status", "completed") != "completed":
        return Outcome(claim, None, ERROR, f"the run did not complete ({record.get('status')})")
    try:
        value = lookup(record, claim.metric)
    except KeyError as err:
        return Outcome(claim, None, ERROR, f"metric '{claim.metric}': {err.args[0]}")
    try:
        holds = claim.check.holds(value)
    except TypeError as err:
        return Outcome(claim, value, ERROR, f"metric '{claim.metric}': {err}")
    if holds is None:
        return Outcome(claim, value, SHOWN)
    if holds:
        return Outcome(claim, value, AGREES)
    return Outcome(claim, value, KNOWN if claim.explanation else UNEXPLAINED)


def counts(outcomes: "list[Outcome] | tuple[Outcome, ...]") -> dict[str, int]:
    """How many outcomes have each verdict (every verdict present, zeros included)."""
    out = dict.fromkeys(VERDICTS, 0)
    for o in outcomes:
        out[o.verdict] += 1
    return out


def value_text(value: Any, unit: str = "") -> str:
    """armctl's value as the report prints it: 4 significant digits (whole numbers from
    10 000 to 10 million: counts), lists joined by ``" / "``, the unit after."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int | float):
        text = f"{value:.0f}" if 1e4 <= abs(value) < 1e7 else f"{value:.4g}"
    elif isinstance(value, list):
        text = " / ".join(value_text(v) for v in value)
    else:
        text = str(value)
    if not unit:
        return text
    return f"{text}{unit}" if unit == "°" else f"{text} {unit}"
