"""One type a scenario names: a class, its declared parameters, and how a table builds it.

A :class:`TypeEntry` is made from the class alone (:func:`controller_type`,
:func:`reference_type`): its keys are the class's parameters (:func:`armctl.control.parameters`,
from its fields' declarations and annotations and its ``table_params``), its one-line doc is
the first line of its docstring, what it measures, whether the saturation bound applies and
which metrics it adds are its class variables.  The shipped laws and a user's own law are
entries of this one kind, found by the same lookup (:mod:`._registry`).
"""

import dataclasses
import inspect
from collections.abc import Callable, Mapping
from typing import Any

import jax.numpy as jnp
import numpy as np

from ..._params import REQUIRED, Param, parameters
from ...control import AbstractController
from ...errors import ScenarioError
from ...references import AbstractJointReference
from .._schema import Key, Source, check_lengths, check_table, check_value

Table = dict[str, Any]

#: The sections whose ``type`` names an entry.
SECTIONS = ("controller", "reference")


def _doc_line(cls: type) -> str:
    doc = inspect.getdoc(cls) or ""
    return doc.strip().splitlines()[0].rstrip(".") if doc.strip() else cls.__name__


def key_of(p: Param) -> Key:
    """The scenario-file key of a parameter (how a table's value is checked)."""
    kind = {"free": "any", "phases": "tables"}.get(p.kind, p.kind)
    default = None if p.default is REQUIRED else p.default
    if default is not None and not isinstance(default, bool | int | float | str | list | tuple):
        default = None  # an object default stays the constructor's, not the table's
    return Key(
        kind,
        required=p.required,
        default=list(default) if isinstance(default, tuple) else default,
        per_joint=p.per_joint,
        # a matrix's positivity is positive definiteness, which the class checks
        positive=p.positive and kind in ("number", "vector", "number_or_vector", "int"),
        choices=p.choices,
        doc=(p.doc + (f", {p.unit}" if p.unit else "")) if p.doc else p.unit,
    )


def _as_declared(p: Param, value: Any) -> Any:
    """A checked table value as the array its declaration says (lists of numbers as arrays,
    a list of n numbers for an n x n gain as its diagonal); others as written."""
    if value is None or p.dims is None:
        return value
    if p.kind == "matrix":
        a = jnp.asarray(value, dtype=float)
        return jnp.diag(a) if a.ndim == 1 else a
    if p.kind in ("vector", "number"):
        return jnp.asarray(value, dtype=float)
    return value


def _check_fixed_sizes(table: Table, params: Mapping[str, Param], path, src: Source) -> None:
    """Arrays of a fixed declared size (``Float[Array, "3"]``) have that many entries."""
    for name, p in params.items():
        if name not in table or p.dims is None or p.per_joint or not p.dims:
            continue
        shape = p.shape(0)
        if shape is None or p.kind not in ("vector", "matrix"):
            continue
        a = np.asarray(table[name], dtype=float)
        if p.kind == "matrix" and a.ndim == 1 and a.shape == shape[:1]:
            continue  # the diagonal
        if a.shape != shape:
            got = "x".join(str(s) for s in a.shape) if a.ndim > 1 else str(a.size)
            want = (
                f"{shape[0]} numbers (the diagonal) or a {shape[0]}x{shape[1]} matrix"
                if p.kind == "matrix"
                else f"{shape[0]} numbers"
            )
            raise ScenarioError(f"{src.where((*path, name))}: expected {want}, got {got}")


@dataclasses.dataclass(frozen=True)
class TypeEntry:
    """A controller or reference type of a scenario file (see the module docstring).

    - ``name``: the ``type`` as a scenario writes it; ``section``: ``controller`` or
      ``reference``; ``origin``: ``"armctl"`` for a shipped type, else where its code lives.
    - ``cls``: the class (None for the ``none`` reference, which builds nothing).
    - ``params``: the declared parameters, the table's keys besides ``type``.
    - ``doc``: one line.
    - ``make``: a builder other than the class's own ``from_table`` (the deprecated
      :func:`~armctl.scenario.register_controller` entries only).
    """

    name: str
    section: str
    cls: type | None
    params: Mapping[str, Param]
    doc: str
    origin: str = "armctl"
    make: Callable[[Any, Table], Any] | None = None
    legacy: Any = None

    @property
    def keys(self) -> dict[str, Key]:
        """The table's keys besides ``type`` (:class:`~armctl.scenario.Key`)."""
        if self.legacy is not None:
            return dict(self.legacy.keys)
        return {k: key_of(p) for k, p in self.params.items()}

    @property
    def saturated_gain(self) -> str | None:
        """The parameter that the saturation bound (000 eq 5.7) applies to, or None."""
        if self.legacy is not None:
            return "alpha" if self.legacy.saturated else None
        return self.cls.saturated_gain if self.section == "controller" else None  # type: ignore[union-attr]

    @property
    def report(self) -> str | None:
        """The family of metrics a run of this law adds (``"path"``, ``"direction"``)."""
        if self.section != "controller" or self.cls is None:
            return None
        return self.cls.report  # type: ignore[attr-defined]

    @property
    def gains(self) -> dict[str, Param]:
        """The numeric, non-structural parameters: what a tuner or a slider may change."""
        return {k: p for k, p in self.params.items() if p.is_gain}

    def phase_params(self) -> str | None:
        """The key holding this type's phases (tables of other types), or None."""
        return next((k for k, p in self.params.items() if p.kind == "phases"), None)

    def check(self, table: Table, path: tuple, src: Source, lookup: Callable) -> Table:
        """The table's keys, kinds and required entries (no robot needed); phases each
        checked as a table of the type it names (``lookup(type_string, where)``)."""
        keys = {"type": Key("str", required=True), **self.keys}
        out = check_table(table, keys, path, src)
        phases = self.phase_params()
        if phases is not None:
            out[phases] = _check_phases(out[phases], (*path, phases), src, lookup)
        if self.legacy is not None and self.legacy.nested is not None:
            out = self.legacy.nested(out, path, src, None, "")
        return out

    def check_lengths(
        self, table: Table, n: int, robot: str, path: tuple, src: Source, lookup: Callable
    ) -> None:
        """Per-joint entries against the robot's ``n`` joints, fixed sizes as declared."""
        if self.legacy is not None and self.legacy.nested is not None:
            self.legacy.nested(table, path, src, n, robot)
        check_lengths(table, self.keys, n, robot, path, src)
        _check_fixed_sizes(table, self.params, path, src)
        phases = self.phase_params()
        if phases is not None:
            for i, phase in enumerate(table[phases]):
                entry = lookup(phase["type"], src.where((*path, phases, i, "type")))
                entry.check_lengths(phase, n, robot, (*path, phases, i), src, lookup)

    def build(self, robot: Any, table: Table, lookup: Callable) -> Any:
        """The object for ``robot`` (the controller's internal model, or the plant's robot
        for a reference) from a checked table: its fields as arrays of their declared shape,
        its builder keys as written, its phases built."""
        if self.make is not None:
            return self.make(robot, table)
        if self.cls is None:
            return None
        fields = {f.name for f in dataclasses.fields(self.cls)}
        own = set(self.cls.table_params)  # type: ignore[attr-defined]
        values: Table = {}
        for k, v in table.items():
            if k == "type":
                continue
            p = self.params.get(k)
            if p is not None and p.kind == "phases":
                values[k] = tuple(
                    (
                        phase["start"],
                        lookup(phase["type"], k).build(
                            robot, {x: y for x, y in phase.items() if x != "start"}, lookup
                        ),
                    )
                    for phase in v
                )
            elif p is not None and k in fields and k not in own:
                values[k] = _as_declared(p, v)
            else:
                values[k] = v
        return self.cls.from_table(robot, values)  # type: ignore[attr-defined]


_START = Key("number", required=True, doc="time the phase becomes active, s (the first: 0)")


def _check_phases(phases: list, path: tuple, src: Source, lookup: Callable) -> list[Table]:
    """Each of ``[[SECTION.phases]]``: a table of another type with a ``start`` time
    (beginning at 0, increasing)."""
    if not phases:
        raise ScenarioError(f"{src.where(path)}: needs at least one phase")
    out = []
    for i, phase in enumerate(phases):
        ppath = (*path, i)
        if not isinstance(phase, dict) or "type" not in phase:
            raise ScenarioError(f"{src.where(ppath, table=True)}: missing required key 'type'")
        name = check_value(Key("str"), phase["type"], src.where((*ppath, "type")))
        entry = lookup(name, src.where((*ppath, "type")))
        if entry.phase_params() is not None:
            raise ScenarioError(f"{src.where((*ppath, 'type'))}: a phase cannot be phased itself")
        keys = {"type": Key("str", required=True), "start": _START, **entry.keys}
        resolved = check_table(phase, keys, ppath, src)
        out.append(resolved)
    starts = [p["start"] for p in out]
    if starts[0] != 0.0 or any(b <= a for a, b in zip(starts, starts[1:])):
        raise ScenarioError(
            f"{src.where(path)}: phase start times must begin at 0 and increase, got {starts}"
        )
    return out


def _entry(section: str, cls: type, name: str, origin: str) -> TypeEntry:
    return TypeEntry(
        name=name,
        section=section,
        cls=cls,
        params=parameters(cls),
        doc=_doc_line(cls),
        origin=origin,
    )


def controller_type(cls: type, name: str | None = None, origin: str = "armctl") -> TypeEntry:
    """The entry of a controller class (an :class:`~armctl.control.AbstractController`)."""
    if not (isinstance(cls, type) and issubclass(cls, AbstractController)):
        raise TypeError(f"{cls!r} is not a controller (an armctl.control.AbstractController)")
    return _entry("controller", cls, name or cls.__name__, origin)


def reference_type(cls: type, name: str | None = None, origin: str = "armctl") -> TypeEntry:
    """The entry of a joint reference class (an
    :class:`~armctl.references.AbstractJointReference`)."""
    if not (isinstance(cls, type) and issubclass(cls, AbstractJointReference)):
        raise TypeError(f"{cls!r} is not a reference (an armctl.references.AbstractJointReference)")
    return _entry("reference", cls, name or cls.__name__, origin)


def no_reference(name: str = "none") -> TypeEntry:
    """The entry of the ``none`` reference: task-space laws hold their own targets."""
    return TypeEntry(
        name=name,
        section="reference",
        cls=None,
        params={},
        doc="no joint reference (task-space laws hold their own targets)",
    )
