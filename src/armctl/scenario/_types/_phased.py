"""The ``phased`` reference: a list of phases, each a reference of another type.

::

    [reference]
    type = "phased"
    local_time = true          # each phase sees t - start (default false: global t)

    [[reference.phases]]
    start = 0
    type = "setpoint"
    q = [0, 0, 1.141]

    [[reference.phases]]
    start = 5
    type = "circle"

The controller state x_c is reset at every phase start after the first
(:class:`armctl.references.PhasedReference`, 000 section 5.3.2).
"""

from typing import Any

from ...errors import InputError, ScenarioError
from ...references import PhasedReference
from .._schema import Key, Source, check_lengths, check_table, check_value
from ._registry import REFERENCES, ReferenceType, Table, register_reference

_START = Key("number", required=True, doc="time the phase becomes active, s (the first: 0)")


def phases_nested(registry: dict[str, Any]):
    """The ``nested`` check of a ``phased`` type: each of ``[[SECTION.phases]]`` is a table
    of another type of ``registry`` with a ``start`` time (starting at 0, increasing)."""

    def nested(table: Table, path: tuple, src: Source, n: int | None, robot: str) -> Table:
        phases: list[dict[str, Any]] = table["phases"]
        if not phases:
            raise ScenarioError(f"{src.where((*path, 'phases'))}: needs at least one phase")
        choices = tuple(k for k in registry if k != "phased")
        out = []
        for i, phase in enumerate(phases):
            ppath = (*path, "phases", i)
            if n is None:
                if not isinstance(phase, dict) or "type" not in phase:
                    raise ScenarioError(
                        f"{src.where(ppath, table=True)}: missing required key 'type'"
                    )
                type_key = Key("str", choices=choices)
                kind = check_value(type_key, phase["type"], src.where((*ppath, "type")))
                keys = {"type": Key("str", required=True), "start": _START, **registry[kind].keys}
                out.append(check_table(phase, keys, ppath, src))
            else:
                check_lengths(phase, registry[phase["type"]].keys, n, robot, ppath, src)
                out.append(phase)
        if n is None:
            starts = [p["start"] for p in out]
            if starts[0] != 0.0 or any(b <= a for a, b in zip(starts, starts[1:])):
                raise ScenarioError(
                    f"{src.where((*path, 'phases'))}: phase start times must begin at 0 and "
                    f"increase, got {starts}"
                )
        return {**table, "phases": out}

    return nested


def _build(n: int, table: Table) -> PhasedReference:
    phases = tuple(REFERENCES[p["type"]].build(n, p) for p in table["phases"])
    try:
        return PhasedReference(
            phases=phases,
            starts=tuple(float(p["start"]) for p in table["phases"]),
            local_time=table["local_time"],
        )
    except InputError as err:
        raise ScenarioError(f"[reference]: {err}") from None


register_reference(
    "phased",
    ReferenceType(
        build=_build,
        keys={
            "phases": Key("tables", required=True, doc="[[reference.phases]] tables"),
            "local_time": Key("bool", default=False, doc="each phase sees t - start"),
        },
        doc="a sequence of references switched at given start times (000 section 5.3.2)",
        nested=phases_nested(REFERENCES),
    ),
)
