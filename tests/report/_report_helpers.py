"""What the report's tests share: the cheap scenario they run, and how a generated block of
``docs/reproduction.md`` is compared with one rendered from fresh runs."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "reproduction.md"

#: The scenario the shared report runs (one 20 s simulation), and the topic it judges fully.
SCENARIO = "pera3-circle-sim"
TOPIC = "000-5.2-circle"

#: Differences below this are below the solver's tolerance (a storage function's largest
#: step change of -2e-11, printed as it is, is noise of that size).
ATOL = 1e-9

_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def rows(block: str) -> list[list[str]]:
    """The cells of a generated table's body rows."""
    out = []
    for line in block.strip().splitlines()[2:]:
        cells = re.split(r"(?<!\\)\|", line.strip())[1:-1]
        out.append([c.strip() for c in cells])
    return out


def _numbers(cell: str) -> list[str]:
    return _NUMBER.findall(cell.split(" (`", 1)[0])


def _unit_of_last_digit(text: str) -> float:
    """One unit in the last printed digit of a number written as ``%.4g`` does."""
    mantissa, _, exp = text.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (-decimals + (int(exp) if exp else 0))


def differences(doc_block: str, fresh_block: str) -> list[str]:
    """Where the page's block and a fresh one disagree: a row's text, its verdict, or an
    armctl number by more than one unit in its last printed digit (4 significant digits:
    a fresh run within the solver's tolerance may round the other way, no more)."""
    old, new = rows(doc_block), rows(fresh_block)
    if len(old) != len(new):
        return [f"{len(old)} rows in the page, {len(new)} from the claims"]
    bad = []
    for a, b in zip(old, new):
        if a[:3] != b[:3] or a[4] != b[4]:
            bad.append(f"row {a[:2]}: page {a[2:]} vs fresh {b[2:]}")
            continue
        na, nb = _numbers(a[3]), _numbers(b[3])
        if len(na) != len(nb) or any(
            abs(float(x) - float(y)) > max(1.01 * _unit_of_last_digit(x), ATOL)
            for x, y in zip(na, nb)
        ):
            bad.append(f"row {a[:2]}: armctl {a[3]!r} in the page, {b[3]!r} now")
    return bad
