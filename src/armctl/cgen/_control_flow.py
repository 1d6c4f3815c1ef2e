"""Calls and control flow: inlined ``pjit``/``custom_jvp``/``checkpoint`` calls, ``cond`` as
``if``/``else`` blocks (or the one branch a constant index selects), unrolled ``scan`` and
``while`` loops whose condition is known at generation time."""

import numpy as np

from ._emit import Body, CodegenError, _Cond, ctype_of, emit_jaxpr, is_const


def _closed(j):
    return (j.jaxpr, j.consts) if hasattr(j, "consts") else (j, [])


def _cond(body: Body, eqn, ins):
    index, ops = ins[0][()], ins[1:]
    branches = eqn.params["branches"]
    if is_const(index):
        jx, consts = _closed(branches[int(index)])
        return emit_jaxpr(body, jx, consts, ops)
    results = []
    for br in branches:
        sub = body.nested()
        jx, consts = _closed(br)
        results.append((sub, emit_jaxpr(sub, jx, consts, ops)))
    outs: list[np.ndarray] = []
    names: list[tuple[str, str]] = []
    atoms: list[list] = [[] for _ in branches]
    for k, v in enumerate(eqn.outvars):
        o = np.empty(v.aval.shape, dtype=object)
        ct = ctype_of(v.aval.dtype)
        for idx in np.ndindex(o.shape):
            cand = [r[1][k][idx] for r in results]
            if all(c is cand[0] for c in cand):
                o[idx] = cand[0]
                continue
            n = body.fresh()
            names.append((n, ct))
            for b, c in enumerate(cand):
                atoms[b].append(c)
            o[idx] = n
        outs.append(o)
    if names:
        body.stmts.append(
            _Cond(index, names, [(r[0].stmts, atoms[b]) for b, r in enumerate(results)])
        )
    return outs


def _scan(body: Body, eqn, ins):
    p = eqn.params
    jx, consts = _closed(p["jaxpr"])
    nc, ncar = p["num_consts"], p["num_carry"]
    cs, carry, xs = ins[:nc], list(ins[nc : nc + ncar]), ins[nc + ncar :]
    order = range(p["length"] - 1, -1, -1) if p["reverse"] else range(p["length"])
    ys: list = [None] * p["length"]
    for i in order:
        outs = emit_jaxpr(body, jx, consts, list(cs) + carry + [x[i] for x in xs])
        carry, ys[i] = list(outs[:ncar]), outs[ncar:]
    stacked = [np.stack([y[k] for y in ys]) for k in range(len(eqn.outvars) - ncar)]
    return carry + stacked


def _while(body: Body, eqn, ins):
    p = eqn.params
    cj, cc = _closed(p["cond_jaxpr"])
    bj, bc = _closed(p["body_jaxpr"])
    ncc, nbc = p["cond_nconsts"], p["body_nconsts"]
    ccs, bcs, carry = ins[:ncc], ins[ncc : ncc + nbc], list(ins[ncc + nbc :])
    for _ in range(100_000):
        (go,) = emit_jaxpr(body, cj, cc, list(ccs) + carry)
        if not is_const(go[()]):
            raise CodegenError("codegen: a while loop with a run-time condition is not supported")
        if not go[()]:
            return carry
        carry = list(emit_jaxpr(body, bj, bc, list(bcs) + carry))
    raise CodegenError("codegen: a while loop ran more than 100000 iterations at generation")


_CALLS = {
    "jit": "jaxpr",
    "pjit": "jaxpr",
    "closed_call": "call_jaxpr",
    "core_call": "call_jaxpr",
    "custom_jvp_call": "call_jaxpr",
    "custom_vjp_call": "call_jaxpr",
    "custom_vjp_call_jaxpr": "fun_jaxpr",
    "checkpoint": "jaxpr",
    "remat": "jaxpr",
}
