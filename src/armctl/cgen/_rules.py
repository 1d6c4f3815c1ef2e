"""How each JAX primitive becomes atoms and C statements (see :mod:`._emit`).

Elementwise arithmetic folds constant operands at generation time with numpy's float64
arithmetic (the same IEEE operations C performs); reductions and ``dot_general`` sum in
index order; data movement rearranges atoms; gathers and scatters need constant indices
(an arm's indices always are: they come from joint maps and ``.at[i]`` updates).
"""

import math
import operator
from collections.abc import Callable

import numpy as np

from ._control_flow import _CALLS, _closed, _cond, _scan, _while
from ._emit import (
    Body,
    CodegenError,
    _const_array,
    atom_text,
    ctype_of,
    emit_jaxpr,
    is_const,
)
from ._movement import _move

# --- elementwise ---------------------------------------------------------------------------


def _cast(x, dtype):
    kind = np.dtype(dtype).kind
    if kind == "b":
        return bool(x)
    if kind in "iu":
        return int(x)
    return float(x)


def _ew(body: Body, dtype, fold: Callable, expr: Callable, xs, simplify=None) -> np.ndarray:
    arrs = np.broadcast_arrays(*xs)
    out = np.empty(arrs[0].shape, dtype=object)
    ct = ctype_of(dtype)
    for idx in np.ndindex(out.shape):
        vals = [a[idx] for a in arrs]
        if all(is_const(v) for v in vals):
            with np.errstate(all="ignore"):
                out[idx] = _cast(fold(*vals), dtype)
            continue
        s = simplify(*vals) if simplify is not None else None
        if s is not None:
            out[idx] = s
        else:
            out[idx] = body.emit(ct, expr(*[atom_text(v) for v in vals]), vals)
    return out


def _zero(a) -> bool:
    return is_const(a) and not isinstance(a, bool) and a == 0


def _one(a) -> bool:
    return is_const(a) and not isinstance(a, bool) and a == 1


def _f(x):
    return np.float64(x) if isinstance(x, float) else x


def _simp_add(a, b):
    if _zero(b):
        return a
    if _zero(a):
        return b
    return None


def _simp_mul(a, b):
    if _zero(a) or _zero(b):
        return 0.0 if isinstance(a if is_const(a) else b, float) else 0
    if _one(b):
        return a
    if _one(a):
        return b
    return None


def _int_div(a, b):
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b >= 0) else -q


def _fmax(a, b):
    return a if (a != a or a > b) else b


def _fmin(a, b):
    return a if (a != a or a < b) else b


def _binary(name: str, dtype, body: Body, a, b):
    isf = np.dtype(dtype).kind == "f"
    if name == "add":
        return _ew(body, dtype, lambda x, y: _f(x) + _f(y), "({} + {})".format, [a, b], _simp_add)
    if name == "sub":
        return _ew(
            body,
            dtype,
            lambda x, y: _f(x) - _f(y),
            "({} - {})".format,
            [a, b],
            lambda x, y: x if _zero(y) else None,
        )
    if name == "mul":
        return _ew(body, dtype, lambda x, y: _f(x) * _f(y), "({} * {})".format, [a, b], _simp_mul)
    if name == "div":
        fold = (lambda x, y: _f(x) / _f(y)) if isf else _int_div
        return _ew(
            body, dtype, fold, "({} / {})".format, [a, b], lambda x, y: x if _one(y) else None
        )
    if name == "rem":
        if isf:
            return _ew(body, dtype, math.fmod, "fmod({}, {})".format, [a, b])
        return _ew(body, dtype, lambda x, y: x - _int_div(x, y) * y, "({} % {})".format, [a, b])
    if name in ("max", "min"):
        fold = _fmax if name == "max" else _fmin
        fn = f"armctl_{name}" if isf else f"armctl_i{name}"
        return _ew(body, dtype, fold, (fn + "({}, {})").format, [a, b])
    if name == "pow":
        return _ew(body, dtype, lambda x, y: np.power(_f(x), _f(y)), "pow({}, {})".format, [a, b])
    if name == "atan2":
        return _ew(body, dtype, math.atan2, "atan2({}, {})".format, [a, b])
    if name in _COMPARE:
        op = _COMPARE[name]
        return _ew(body, dtype, _COMPARE_FOLD[name], f"({{}} {op} {{}})".format, [a, b])
    if name in ("and", "or", "xor"):
        op = {"and": "&", "or": "|", "xor": "^"}[name]
        bits = {"and": operator.and_, "or": operator.or_, "xor": operator.xor}[name]
        return _ew(body, dtype, bits, f"({{}} {op} {{}})".format, [a, b])
    return None


_COMPARE = {"eq": "==", "ne": "!=", "lt": "<", "le": "<=", "gt": ">", "ge": ">="}
_COMPARE_FOLD = {
    "eq": operator.eq,
    "ne": operator.ne,
    "lt": operator.lt,
    "le": operator.le,
    "gt": operator.gt,
    "ge": operator.ge,
}

#: unary float primitives: (numpy fold, C expression)
_UNARY: dict[str, tuple[Callable, str]] = {
    "neg": (np.negative, "(-{})"),
    "sin": (np.sin, "sin({})"),
    "cos": (np.cos, "cos({})"),
    "tan": (np.tan, "tan({})"),
    "asin": (np.arcsin, "asin({})"),
    "acos": (np.arccos, "acos({})"),
    "atan": (np.arctan, "atan({})"),
    "sinh": (np.sinh, "sinh({})"),
    "cosh": (np.cosh, "cosh({})"),
    "tanh": (np.tanh, "tanh({})"),
    "exp": (np.exp, "exp({})"),
    "exp2": (np.exp2, "exp2({})"),
    "log": (np.log, "log({})"),
    "log1p": (np.log1p, "log1p({})"),
    "expm1": (np.expm1, "expm1({})"),
    "sqrt": (np.sqrt, "sqrt({})"),
    "rsqrt": (lambda x: 1.0 / np.sqrt(x), "(1.0 / sqrt({}))"),
    "cbrt": (np.cbrt, "cbrt({})"),
    "abs": (np.abs, "fabs({})"),
    "floor": (np.floor, "floor({})"),
    "ceil": (np.ceil, "ceil({})"),
    "sign": (np.sign, "armctl_sign({})"),
    "logistic": (lambda x: 1.0 / (1.0 + np.exp(-x)), "(1.0 / (1.0 + exp(-{})))"),
    "square": (lambda x: x * x, "({0} * {0})"),
    "is_finite": (np.isfinite, "(isfinite({}) != 0)"),
}


def _integer_pow(body: Body, dtype, x, y: int):
    """x**y by squaring, in the order JAX's lowering multiplies."""

    def mul(a, b):
        return _binary("mul", dtype, body, a, b)

    acc, base, k = None, x, abs(y)
    while k > 0:
        if k & 1:
            acc = base if acc is None else mul(acc, base)
        k >>= 1
        if k:
            base = mul(base, base)
    if acc is None:
        acc = np.full(x.shape, _cast(1, dtype), dtype=object)
    if y < 0:
        acc = _binary("div", dtype, body, np.full(x.shape, 1.0, dtype=object), acc)
    return acc


def _convert(body: Body, x, old, new):
    okind, nkind = np.dtype(old).kind, np.dtype(new).kind
    ct = ctype_of(new)
    if nkind == "b":
        expr = "({} != 0)".format
    elif okind == nkind or (okind in "iu" and nkind in "iu"):
        expr = ("(" + ct + "){}").format
    else:
        expr = ("(" + ct + "){}").format
    if okind == nkind and nkind == "f":
        return x
    fold = (lambda v: v != 0) if nkind == "b" else (lambda v: math.trunc(v) if nkind in "iu" else v)
    return _ew(body, new, fold, expr, [x])


def _select(body: Body, dtype, pred, cases):
    arrs = np.broadcast_arrays(pred, *cases)
    p, cs = arrs[0], arrs[1:]
    out = np.empty(p.shape, dtype=object)
    ct = ctype_of(dtype)
    for idx in np.ndindex(out.shape):
        k = p[idx]
        vals = [c[idx] for c in cs]
        if is_const(k):
            out[idx] = vals[int(k)]
        elif all(
            v is vals[0] or (is_const(v) and is_const(vals[0]) and v == vals[0]) for v in vals
        ):
            out[idx] = vals[0]
        else:
            expr = atom_text(vals[-1])
            for j in range(len(vals) - 2, -1, -1):
                expr = f"({k} == {j} ? {atom_text(vals[j])} : {expr})"
            out[idx] = body.emit(ct, expr, [k, *vals])
    return out


# --- contractions and reductions --------------------------------------------------------


def _sum_chain(body: Body, dtype, terms):
    acc = None
    for t in terms:
        acc = t if acc is None else _binary("add", dtype, body, np.asarray(acc), np.asarray(t))[()]
    return _cast(0, dtype) if acc is None else acc


def _dot_general(body: Body, dtype, a, b, dims):
    (lc, rc), (lb, rb) = dims
    lf = [d for d in range(a.ndim) if d not in lc and d not in lb]
    rf = [d for d in range(b.ndim) if d not in rc and d not in rb]
    A = np.transpose(a, list(lb) + lf + list(lc))
    B = np.transpose(b, list(rb) + rf + list(rc))
    bshape = A.shape[: len(lb)]
    lshape, rshape = A.shape[len(lb) : len(lb) + len(lf)], B.shape[len(rb) : len(rb) + len(rf)]
    nb, nl, nr = (int(np.prod(s)) for s in (bshape, lshape, rshape))
    K = int(np.prod(A.shape[len(lb) + len(lf) :]))
    A = A.reshape(nb, nl, K)
    B = B.reshape(nb, nr, K)
    out = np.empty((nb, nl, nr), dtype=object)
    for i in range(nb):
        for j in range(nl):
            for k in range(nr):
                prods = [
                    _binary("mul", dtype, body, np.asarray(A[i, j, m]), np.asarray(B[i, k, m]))[()]
                    for m in range(K)
                ]
                out[i, j, k] = _sum_chain(body, dtype, prods)
    return out.reshape(tuple(bshape) + tuple(lshape) + tuple(rshape))


def _reduce(body: Body, name: str, dtype, x, axes):
    keep = [d for d in range(x.ndim) if d not in axes]
    xt = np.transpose(x, keep + list(axes))
    oshape = xt.shape[: len(keep)]
    xt = xt.reshape(int(np.prod(oshape)), -1)
    op = {"reduce_sum": "add", "reduce_max": "max", "reduce_min": "min", "reduce_prod": "mul"}
    op.update(reduce_and="and", reduce_or="or")
    out = np.empty(xt.shape[0], dtype=object)
    for i in range(xt.shape[0]):
        acc = None
        for v in xt[i]:
            acc = (
                v
                if acc is None
                else _binary(op[name], dtype, body, np.asarray(acc), np.asarray(v))[()]
            )
        out[i] = acc
    return out.reshape(oshape)


def apply(body: Body, eqn, ins) -> list:
    """Atom arrays of ``eqn``'s outputs."""
    name = eqn.primitive.name
    out_dtype = eqn.outvars[0].aval.dtype if eqn.outvars else None
    if name in _CALLS:
        jx, consts = _closed(eqn.params[_CALLS[name]])
        return emit_jaxpr(body, jx, consts, ins)
    if name == "cond":
        return _cond(body, eqn, ins)
    if name == "scan":
        return _scan(body, eqn, ins)
    if name == "while":
        return _while(body, eqn, ins)
    if name == "add_any":
        name = "add"
    if len(ins) == 2 and name not in ("pad", "concatenate", "stack", "dot_general"):
        r = _binary(name, out_dtype, body, ins[0], ins[1])
        if r is not None:
            return [r]
    if name in _UNARY and len(ins) == 1:
        fold, c = _UNARY[name]
        if np.dtype(out_dtype).kind != "f" and name in ("neg", "abs", "sign"):
            c = {"neg": "(-{})", "abs": "armctl_iabs({})", "sign": "armctl_isign({})"}[name]
        return [_ew(body, out_dtype, lambda v: fold(_f(v)), c.format, [ins[0]])]
    if name == "not":
        dt = np.dtype(out_dtype)
        return [
            _ew(
                body,
                dt,
                lambda v: not v if dt.kind == "b" else ~v,
                "(!{})".format if dt.kind == "b" else "(~{})".format,
                [ins[0]],
            )
        ]
    if name == "integer_pow":
        return [_integer_pow(body, out_dtype, ins[0], int(eqn.params["y"]))]
    if name == "convert_element_type":
        return [_convert(body, ins[0], eqn.invars[0].aval.dtype, eqn.params["new_dtype"])]
    if name == "select_n":
        return [_select(body, out_dtype, ins[0], ins[1:])]
    if name == "clamp":
        lo, x, hi = ins
        return [_binary("min", out_dtype, body, _binary("max", out_dtype, body, x, lo), hi)]
    if name == "iota":
        p = eqn.params
        shape = tuple(p["shape"])
        vals = np.broadcast_to(
            np.arange(shape[p["dimension"]]).reshape(
                [-1 if d == p["dimension"] else 1 for d in range(len(shape))]
            ),
            shape,
        )
        return [_const_array(vals.astype(p["dtype"]))]
    if name == "dot_general":
        return [_dot_general(body, out_dtype, ins[0], ins[1], eqn.params["dimension_numbers"])]
    if name in ("reduce_sum", "reduce_max", "reduce_min", "reduce_prod", "reduce_and", "reduce_or"):
        return [_reduce(body, name, out_dtype, ins[0], tuple(eqn.params["axes"]))]
    if name == "round":
        method = int(eqn.params.get("rounding_method", 0))
        c = "round({})" if method == 0 else "nearbyint({})"
        fold = (lambda v: math.copysign(math.floor(abs(v) + 0.5), v)) if method == 0 else np.rint
        return [_ew(body, out_dtype, fold, c.format, [ins[0]])]
    moved = _move(eqn, ins)
    if moved is not None:
        return moved
    where = _source_line(eqn)
    raise CodegenError(
        f"codegen: the primitive '{name}' is not supported by the C emitter"
        + (f" (at {where})" if where else "")
    )


def _source_line(eqn) -> str | None:
    """``file.py:LINE`` of the user's code that made ``eqn``, where JAX records it."""
    try:  # jax keeps the Python frames of each traced operation; a private but stable helper
        from jax._src import source_info_util

        frame = source_info_util.user_frame(eqn.source_info.traceback)
    except Exception:  # noqa: BLE001 -- no source information is no error
        return None
    return None if frame is None else f"{frame.file_name}:{frame.start_line}"
