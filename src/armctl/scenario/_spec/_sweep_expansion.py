"""``[sweep]``: one scenario file, a family of runs, each a value set at one or more keys."""

from typing import Any

from ..._safe_eval import shown_value
from ...errors import ScenarioError, did_you_mean
from .._schema import Source
from ._keys import SECTIONS
from ._text import check_printable

SWEEP_KEYS = ("set", "values", "labels", "panels")


def _sweep_target(target: Any, where: str) -> tuple[str, str]:
    if not isinstance(target, str) or target.count(".") != 1:
        raise ScenarioError(
            f"{where}: 'set' must be a string 'section.key' (or a list of them), "
            f"got {shown_value(target)}"
        )
    section, key = target.split(".")
    if section not in SECTIONS["simulation"]:
        raise ScenarioError(
            f"{where}: 'set' names no section '{section}'{did_you_mean(section, SECTIONS['simulation'])}"
        )
    return section, key


def sweep_spec(raw: Any, src: Source) -> tuple[list[tuple[str, str]], list[Any], list[str], Any]:
    """``[sweep]``: ``set = "section.key"``, ``values = [...]``, optional ``labels``.

    ``set`` may be a list of keys: then each value is a list with one entry per key (the
    keys vary together, e.g. a start ``initial.q`` and the line's ``controller.start_q``).
    ``panels`` (optional, one of the keys): the runs' figure gets one panel per distinct
    value of that key, side by side.  Returns the keys, the values (one list per member,
    one entry per key), the labels and the panels key (or None).
    """
    where = src.where(("sweep",), table=True)
    if not isinstance(raw, dict):
        raise ScenarioError(f"{where}: [sweep] must be a table")
    for key in raw:
        if key not in SWEEP_KEYS:
            raise ScenarioError(
                f"{where}: unknown key '{key}'{did_you_mean(key, SWEEP_KEYS)}; "
                f"allowed: {', '.join(SWEEP_KEYS)}"
            )
    target = raw.get("set")
    several = isinstance(target, list)
    names: list[Any] = list(target) if isinstance(target, list) else [target]
    if several and not target:
        raise ScenarioError(f"{where}: 'set' must name at least one 'section.key'")
    keys = [_sweep_target(t, where) for t in names]
    values = raw.get("values")
    if not isinstance(values, list) or not values:
        raise ScenarioError(f"{where}: 'values' must be a non-empty list")
    if several:
        for v in values:
            if not isinstance(v, list) or len(v) != len(keys):
                raise ScenarioError(
                    f"{where}: with {len(keys)} keys in 'set' each value must be a list of "
                    f"{len(keys)} entries (one per key), got {shown_value(v)}"
                )
    per_member = [list(v) if several else [v] for v in values]
    last = keys[-1][1]
    labels = raw.get("labels", [f"{last}={v[-1]}" for v in per_member])
    if not isinstance(labels, list) or len(labels) != len(values):
        raise ScenarioError(f"{where}: 'labels' must have one string per value")
    for label in labels:
        check_printable(str(label), f"{where} labels")
    panels = raw.get("panels")
    if panels is not None and panels not in names:
        raise ScenarioError(
            f"{where}: 'panels' must be one of the keys of 'set' ({', '.join(names)}), "
            f"got {shown_value(panels)}"
        )
    return keys, per_member, [str(x) for x in labels], panels
