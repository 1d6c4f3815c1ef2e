"""A claim's verdict: armctl's number read from the run's record and checked.

A claim whose check holds *agrees*: ``"agrees to the printed digits"`` (an ``approx``
check whose band is the thesis's printed digits), ``"agrees within a modelling band"``
(a band from a named modelling difference, stated or computed by the run; the verdict's
text gives its size) or ``"agrees"`` (an inequality, an argmax, a plot's reading error).
A claim that differs is ``"differs (known cause)"`` only when its cause is backed: every
computation of its ``[claim.cause]`` holds on its run's record; otherwise it is
``"differs (unexplained)"``, whatever its prose says.  A claim with ``op = "none"`` is
``"shown"`` (not judged); a claim whose scenario was not run is ``"not run"``; a metric
path the record does not have (or a value of the wrong type) is ``"error"`` with the
reason, so one bad claim never stops the report.
"""

from dataclasses import dataclass, field
from typing import Any

from ._claims import CauseCheck, Check, Claim

AGREES_DIGITS = "agrees to the printed digits"
AGREES_MODEL = "agrees within a modelling band"
AGREES = "agrees"
KNOWN = "differs (known cause)"
UNEXPLAINED = "differs (unexplained)"
SHOWN = "shown"
NOT_RUN = "not run"
ERROR = "error"

#: Every verdict, in the order the summary counts them.
VERDICTS = (AGREES_DIGITS, AGREES_MODEL, AGREES, KNOWN, UNEXPLAINED, NOT_RUN, SHOWN, ERROR)
#: The verdicts of a claim whose check holds.
AGREEING = (AGREES_DIGITS, AGREES_MODEL, AGREES)


@dataclass(frozen=True)
class CauseOutcome:
    """One computation of a cause judged: its value (``None`` when it could not be read)
    and whether it holds (``None``: not read, ``detail`` says why)."""

    check: CauseCheck
    value: Any
    holds: bool | None
    detail: str = ""
    band: float | None = None


@dataclass(frozen=True)
class Outcome:
    """A claim judged: armctl's value (as the record holds it; ``None`` when not read),
    the verdict and, for ``error`` and ``not run``, why; the band the run computed (for a
    ``band`` check) and the cause's computations."""

    claim: Claim
    value: Any
    verdict: str
    detail: str = ""
    band: float | None = None
    causes: tuple[CauseOutcome, ...] = field(default_factory=tuple)

    def why(self) -> str:
        """What the report prints beside the verdict: the modelling band, the cause with
        its computed numbers, or why a claim differs unexplained or was not judged."""
        c = self.claim
        if self.verdict == AGREES_MODEL:
            size = c.check.band_text(self.band) if c.check.band else c.check.share()
            return f"of {size}: {c.check.model}"
        if self.verdict == KNOWN and c.cause is not None:
            shown = "; ".join(_cause_text(o, c.unit) for o in self.causes)
            return f"{c.cause.text} [computed: {shown}]"
        if self.verdict == UNEXPLAINED:
            parts = []
            if c.cause is not None:
                failed = [o for o in self.causes if not o.holds]
                shown = "; ".join(_cause_text(o, c.unit) for o in failed)
                parts.append(f"the cause given is not backed ({shown}): {c.cause.text}")
            elif c.explanation:
                parts.append(f"open, no computation backs a cause: {c.explanation}")
            return " ".join(parts)
        if self.verdict in AGREEING and c.explanation:
            return c.explanation
        return self.detail


def _cause_text(o: CauseOutcome, unit: str) -> str:
    ok = "holds" if o.holds else ("not read: " + o.detail if o.holds is None else "fails")
    return f"{o.check.shows}: {value_text(o.value)}, {o.check.check.text(o.band)}: {ok}"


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


def _check(check: Check, record: dict, metric: str) -> tuple[Any, bool | None, float | None]:
    """(value, holds, band) of ``check`` on ``metric`` of ``record``; raises ``KeyError`` /
    ``TypeError`` with the reason."""
    value = lookup(record, metric)
    band = None
    if check.band:
        band = lookup(record, check.band)
        if isinstance(band, bool) or not isinstance(band, int | float):
            raise TypeError(f"band '{check.band}' is not a number")
        band = float(band)
    return value, check.holds(value, band), band


def _judge_cause(c: CauseCheck, records: dict[str, Any]) -> CauseOutcome:
    record = records.get(c.scenario)
    if record is None:
        return CauseOutcome(c, None, None, f"{c.scenario} was not run")
    if record.get("status", "completed") != "completed":
        return CauseOutcome(c, None, None, f"{c.scenario} did not complete")
    try:
        value, holds, band = _check(c.check, record, c.metric)
    except (KeyError, TypeError) as err:
        return CauseOutcome(c, None, None, f"metric '{c.metric}': {err.args[0]}")
    return CauseOutcome(c, value, holds, band=band)


def judge(
    claim: Claim,
    record: dict[str, Any] | None,
    why_not: str = "",
    records: dict[str, Any] | None = None,
) -> Outcome:
    """The outcome of ``claim`` on its scenario's ``record`` (``None``: not run, ``why_not``
    says why); ``records``: every run's record by scenario, for the cause's computations
    (default: the claim's own record only)."""
    if record is None:
        return Outcome(claim, None, NOT_RUN, why_not)
    if record.get("status", "completed") != "completed":
        return Outcome(claim, None, ERROR, f"the run did not complete ({record.get('status')})")
    try:
        value, holds, band = _check(claim.check, record, claim.metric)
    except KeyError as err:
        return Outcome(claim, None, ERROR, f"metric '{claim.metric}': {err.args[0]}")
    except TypeError as err:
        return Outcome(claim, None, ERROR, f"metric '{claim.metric}': {err}")
    if holds is None:
        return Outcome(claim, value, SHOWN, band=band)
    if holds:
        kind = claim.check.kind
        verdict = {"digits": AGREES_DIGITS, "model": AGREES_MODEL, "band": AGREES_MODEL}
        return Outcome(claim, value, verdict.get(kind, AGREES), band=band)
    if claim.cause is None:
        return Outcome(claim, value, UNEXPLAINED, band=band)
    every = {claim.scenario: record, **(records or {})}
    causes = tuple(_judge_cause(c, every) for c in claim.cause.checks)
    backed = all(o.holds for o in causes)
    return Outcome(claim, value, KNOWN if backed else UNEXPLAINED, band=band, causes=causes)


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
