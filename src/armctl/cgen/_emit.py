"""A jaxpr as one straight-line C99 function body.

Every array of the traced function is *scalarised*: each element is an atom, either a
known constant (a Python number, folded at generation time) or the name of a C local.
Data movement (slicing, reshapes, broadcasts, transposes, concatenation, padding, and
gathers/scatters at constant indices) therefore costs nothing in the generated code: it
only rearranges atoms.  Arithmetic emits one ``const`` local per element.  ``pjit`` and
``custom_jvp`` calls are inlined; ``cond`` with a run-time index becomes ``if``/``else``
blocks.  Statements whose value no output needs are dropped before rendering.

Floating-point semantics are kept: nothing is reassociated, sums run in index order,
and the only algebraic folds are ``x + 0``, ``x - 0``, ``x * 1``, ``x / 1`` (exact) and
``x * 0 = 0`` (exact for finite x; the generated period checks its inputs and outputs for
finiteness).
"""

import dataclasses
import math

import numpy as np

from ..errors import ArmctlError


class CodegenError(ArmctlError):
    """A function that the C emitter cannot translate (a primitive it does not know)."""


@dataclasses.dataclass
class _Stmt:
    """``ctype name = expr;`` with the names it reads."""

    name: str
    ctype: str
    expr: str
    uses: frozenset[str]


@dataclasses.dataclass
class _Cond:
    """A run-time branch: ``outs`` are assigned in every branch of ``branches``."""

    index: str
    outs: list[tuple[str, str]]  # (name, ctype)
    branches: list[tuple[list, list]]  # (statements, atoms assigned to outs)
    uses: frozenset[str] = frozenset()


_CTYPE = {"float64": "double", "int32": "int", "int64": "long long", "bool": "int"}


def ctype_of(dtype) -> str:
    name = np.dtype(dtype).name
    if name not in _CTYPE:
        raise CodegenError(f"codegen: dtype {name} is not supported (float64 only)")
    return _CTYPE[name]


def literal(x) -> str:
    """A C literal of a constant atom (shortest round-trip decimal; exact)."""
    if isinstance(x, (bool, np.bool_)):
        return "1" if x else "0"
    if isinstance(x, (int, np.integer)):
        return str(int(x)) if x >= 0 else f"({int(x)})"
    x = float(x)
    if math.isnan(x):
        return "NAN"
    if math.isinf(x):
        return "INFINITY" if x > 0 else "(-INFINITY)"
    s = repr(x)
    return s if x >= 0 and not s.startswith("-") else f"({s})"


def is_const(a) -> bool:
    return not isinstance(a, str)


def atom_text(a) -> str:
    return a if isinstance(a, str) else literal(a)


class Body:
    """Statements of one C block, with fresh names from a shared counter, and the rule table
    (``apply(body, eqn, ins) -> output atoms``) that translates its primitives (a nested
    block, such as a branch of a ``cond``, shares both)."""

    def __init__(self, counter: list[int], rules):
        self.counter = counter
        self.rules = rules
        self.stmts: list = []

    def nested(self) -> "Body":
        """A block inside this one: the same names' counter and rules."""
        return Body(self.counter, self.rules)

    def fresh(self) -> str:
        self.counter[0] += 1
        return f"t{self.counter[0]}"

    def emit(self, ctype: str, expr: str, uses) -> str:
        name = self.fresh()
        self.stmts.append(_Stmt(name, ctype, expr, frozenset(u for u in uses if is_str(u))))
        return name


def is_str(a) -> bool:
    return isinstance(a, str)


def _live_outs(s: "_Cond", live: set[str]) -> list[int]:
    return [j for j, (n, _) in enumerate(s.outs) if n in live]


def render(stmts: list, live: set[str], indent: str = "    ") -> list[str]:
    """C lines of ``stmts`` keeping only what ``live`` (names read afterwards) needs."""
    keep: list = []
    live = set(live)
    for s in reversed(stmts):
        if isinstance(s, _Stmt):
            if s.name in live:
                keep.append(s)
                live.discard(s.name)
                live |= s.uses
            continue
        js = _live_outs(s, live)
        if not js:
            continue
        s = _Cond(
            s.index,
            [s.outs[j] for j in js],
            [(body, [atoms[j] for j in js]) for body, atoms in s.branches],
        )
        keep.append(s)
        for n, _ in s.outs:
            live.discard(n)
        live.add(s.index)
        for body, atoms in s.branches:
            live |= _free(body, {a for a in atoms if is_str(a)})
    lines: list[str] = []
    for s in reversed(keep):
        if isinstance(s, _Stmt):
            lines.append(f"{indent}const {s.ctype} {s.name} = {s.expr};")
            continue
        for n, ct in s.outs:
            lines.append(f"{indent}{ct} {n};")
        for k, (body, atoms) in enumerate(s.branches):
            last = k == len(s.branches) - 1
            head = "else" if last else f"if ({s.index} == {k})"
            if k and not last:
                head = "else " + head
            lines.append(f"{indent}{head} {{")
            need = {a for a in atoms if is_str(a)}
            lines += render(body, need, indent + "    ")
            for (n, _), a in zip(s.outs, atoms):
                lines.append(f"{indent}    {n} = {atom_text(a)};")
            lines.append(f"{indent}}}")
    return lines


def _free(stmts: list, live: set[str]) -> set[str]:
    """Names a block reads from outside for the values in ``live``."""
    live = set(live)
    for s in reversed(stmts):
        if isinstance(s, _Stmt):
            if s.name in live:
                live.discard(s.name)
                live |= s.uses
            continue
        js = _live_outs(s, live)
        if not js:
            continue
        for j in js:
            live.discard(s.outs[j][0])
        live.add(s.index)
        for body, atoms in s.branches:
            live |= _free(body, {atoms[j] for j in js if is_str(atoms[j])})
    return live


def emit_jaxpr(body: Body, jaxpr, consts, args) -> list[np.ndarray]:
    """Atoms of ``jaxpr``'s outputs, its statements appended to ``body``.

    ``consts``: concrete values of the constvars; ``args``: atom arrays of the invars.
    """
    apply = body.rules
    env: dict = {}

    def read(v):
        if hasattr(v, "val"):  # a Literal
            return _const_array(v.val)
        return env[v]

    for v, c in zip(jaxpr.constvars, consts):
        env[v] = _const_array(c)
    for v, a in zip(jaxpr.invars, args):
        env[v] = np.asarray(a, dtype=object).reshape(v.aval.shape)
    for eqn in jaxpr.eqns:
        ins = [read(v) for v in eqn.invars]
        outs = apply(body, eqn, ins)
        for v, o in zip(eqn.outvars, outs):
            env[v] = np.asarray(o, dtype=object).reshape(v.aval.shape)
    return [read(v) for v in jaxpr.outvars]


def _const_array(val) -> np.ndarray:
    a = np.asarray(val)
    out = np.empty(a.shape, dtype=object)
    kind = a.dtype.kind
    for i, x in np.ndenumerate(a):
        out[i] = bool(x) if kind == "b" else int(x) if kind in "iu" else float(x)
    return out
