"""One JAX function as one C99 function: ``void name(inputs..., outputs...)``.

Scalar inputs are passed by value (``double t``), arrays as ``const double *`` in
row-major (C) order, outputs as ``double *`` in the order the JAX function returns them.
Every input element the body reads is loaded into a local first and every output is
written last, so outputs may alias inputs (in-place updates are safe).  The function
touches no memory besides its arguments: no allocation, no static state, re-entrant.
"""

import dataclasses
from collections.abc import Callable, Sequence

import jax
import numpy as np

from ._emit import Body, _free, atom_text, emit_jaxpr, render
from ._rules import apply


@dataclasses.dataclass(frozen=True)
class Arg:
    """A named argument: ``shape`` () for a scalar by value; ``doc`` for the header."""

    name: str
    shape: tuple[int, ...]
    doc: str = ""

    @property
    def size(self) -> int:
        return int(np.prod(self.shape)) if self.shape else 1


def c_signature(name: str, inputs: Sequence[Arg], outputs: Sequence[Arg], static: bool) -> str:
    parts = [f"double {a.name}" if not a.shape else f"const double *{a.name}" for a in inputs] + [
        f"double *{a.name}" for a in outputs
    ]
    return f"{'static ' if static else ''}void {name}({', '.join(parts) or 'void'})"


def c_function(
    name: str,
    fn: Callable,
    inputs: Sequence[Arg],
    outputs: Sequence[Arg],
    *,
    static: bool = False,
) -> tuple[str, int]:
    """C source of ``fn`` (returning a flat tuple of arrays matching ``outputs``) and its
    number of statements."""
    jx = jax.make_jaxpr(fn)(*[np.zeros(a.shape) for a in inputs])
    flat_out = jax.tree_util.tree_leaves(jax.eval_shape(fn, *[np.zeros(a.shape) for a in inputs]))
    if len(flat_out) != len(outputs) or any(
        tuple(o.shape) != a.shape for o, a in zip(flat_out, outputs)
    ):
        raise ValueError(
            f"codegen: {name} returns shapes {[o.shape for o in flat_out]}, "
            f"declared {[a.shape for a in outputs]}"
        )
    body = Body([0], apply)
    args = []
    for a in inputs:
        if not a.shape:
            args.append(np.asarray(a.name, dtype=object))
        else:
            names = np.asarray([f"{a.name}_{i}" for i in range(a.size)], dtype=object)
            args.append(names.reshape(a.shape))
    outs = emit_jaxpr(body, jx.jaxpr, jx.consts, args)
    live = {x for o in outs for x in o.flat if isinstance(x, str)}
    lines = render(body.stmts, live)
    free = _free(body.stmts, live)
    head = []
    for a in inputs:
        if not a.shape:
            if a.name not in free:
                head.append(f"    (void){a.name};")
            continue
        used = [i for i in range(a.size) if f"{a.name}_{i}" in free]
        if not used:
            head.append(f"    (void){a.name};")
        head += [f"    const double {a.name}_{i} = {a.name}[{i}];" for i in used]
    tail = [f"    (void){a.name};" for a in outputs if a.size == 0]
    for a, o in zip(outputs, outs):
        tail += [f"    {a.name}[{i}] = {atom_text(x)};" for i, x in enumerate(o.flat)]
    src = "\n".join(
        [c_signature(name, inputs, outputs, static), "{", *head, *lines, *tail, "}", ""]
    )
    return src, len(lines)
