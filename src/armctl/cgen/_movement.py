"""Data movement as rearranged atoms: slices, reshapes, broadcasts, transposes,
concatenation, padding, and gathers/scatters/dynamic slices at constant indices (applied
by JAX itself to arrays of element ids).  None of these emits C."""

import numpy as np

from ._emit import CodegenError, is_const


def _pad(x, padval, config):
    for d, (lo, hi, interior) in enumerate(config):
        n = x.shape[d]
        size = n + max(n - 1, 0) * interior
        shape = list(x.shape)
        shape[d] = size
        y = np.empty(shape, dtype=object)
        y[...] = padval
        sl = [slice(None)] * x.ndim
        sl[d] = slice(0, size, interior + 1)
        y[tuple(sl)] = x
        parts = []
        if lo > 0:
            shape[d] = lo
            parts.append(np.full(shape, padval, dtype=object))
        cut = [slice(None)] * x.ndim
        cut[d] = slice(max(-lo, 0), size - max(-hi, 0))
        parts.append(y[tuple(cut)])
        if hi > 0:
            shape[d] = hi
            parts.append(np.full(shape, padval, dtype=object))
        x = np.concatenate(parts, axis=d) if len(parts) > 1 else parts[0]
    return x


_INDEXED = {"gather": (1,), "scatter": (1,), "dynamic_slice": None, "dynamic_update_slice": None}


def _by_ids(eqn, ins):
    """Gather/scatter/dynamic slices at constant indices, by applying them to element ids."""
    name = eqn.primitive.name
    if name == "dynamic_slice":
        idx_pos = tuple(range(1, len(ins)))
    elif name == "dynamic_update_slice":
        idx_pos = tuple(range(2, len(ins)))
    else:
        idx_pos = _INDEXED[name]
    pool: list = []
    vals = []
    for k, (v, x) in enumerate(zip(eqn.invars, ins)):
        if k in idx_pos:
            if not all(is_const(a) for a in x.flat):
                raise CodegenError(f"codegen: {name} at run-time indices is not supported")
            vals.append(np.asarray(x.tolist() if x.ndim else x[()], dtype=v.aval.dtype))
        else:
            ids = np.arange(len(pool), len(pool) + x.size, dtype=np.int64).reshape(x.shape)
            pool.extend(x.flat)
            vals.append(ids)
    params = dict(eqn.params)
    if name == "gather" and params.get("fill_value") is None:
        params["fill_value"] = -1
    out = np.asarray(eqn.primitive.bind(*vals, **params))
    if np.any(out < 0):
        raise CodegenError(f"codegen: {name} reads out of bounds")
    return [np.asarray([pool[i] for i in out.flat], dtype=object).reshape(out.shape)]


def _move(eqn, ins):
    name, p = eqn.primitive.name, eqn.params
    x = ins[0] if ins else None
    shape = tuple(eqn.outvars[0].aval.shape)
    if name == "slice":
        strides = p["strides"] or (1,) * x.ndim
        sl = tuple(
            slice(a, b, s) for a, b, s in zip(p["start_indices"], p["limit_indices"], strides)
        )
        return [x[sl]]
    if name in ("stop_gradient", "optimization_barrier"):  # values pass through
        return list(ins)
    if name in ("squeeze", "reshape", "expand_dims", "copy", "copy_p"):
        return [x.reshape(shape)]
    if name == "broadcast_in_dim":
        ns = [1] * len(shape)
        for i, d in enumerate(p["broadcast_dimensions"]):
            ns[d] = x.shape[i]
        return [np.broadcast_to(x.reshape(ns), shape)]
    if name == "transpose":
        return [np.transpose(x, p["permutation"])]
    if name == "concatenate":
        return [np.concatenate(ins, axis=p["dimension"])]
    if name == "stack":
        return [np.stack(ins, axis=p["axis"])]
    if name == "pad":
        return [_pad(x, ins[1][()], p["padding_config"])]
    if name == "rev":
        return [np.flip(x, axis=tuple(p["dimensions"]))]
    if name == "split":
        cuts = np.cumsum(p["sizes"])[:-1]
        return list(np.split(x, cuts, axis=p["axis"]))
    if name in _INDEXED:
        return _by_ids(eqn, ins)
    return None
