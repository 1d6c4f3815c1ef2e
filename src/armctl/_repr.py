"""Short reprs of controllers and references: the class, then each field, with the values
of small arrays, the robot by name and joint count, and nested laws the same way.

``SaturatedPBC(robot=PrintedPera3('pera3-thesis', n=3), alpha=[11, 1.7, 6], beta=[40, 30,
30], Kc=diag([1, 2, 0.1]), Rc=diag([0.4, 0.11, 0.5]))`` instead of equinox's ``alpha=f64[3]``.  Arrays of more than :data:`SMALL` entries,
and arrays being traced (under ``jit``/``vmap``), show their dtype and shape.
"""

import dataclasses
from typing import Any

import jax
import numpy as np

#: arrays of at most this many entries are shown by value
SMALL = 16


def _number(x: Any) -> str:
    if isinstance(x, bool | np.bool_):
        return str(bool(x))
    return f"{float(x):.6g}" if np.issubdtype(type(x), np.floating) else str(x)


def _nested(a: np.ndarray | np.generic) -> str:
    """An array's numbers as nested lists; the items of a 1-d array are NumPy scalars."""
    if isinstance(a, np.generic) or a.ndim == 0:
        return _number(a.item())
    return "[" + ", ".join(_nested(x) for x in a) + "]"


def _shape(dtype: Any, shape: tuple[int, ...]) -> str:
    """``f64[7,7]``, as equinox writes an array it does not show."""
    kind = np.dtype(dtype)
    short = {"f": "f", "i": "i", "u": "u", "c": "c"}.get(kind.kind)
    name = f"{short}{kind.itemsize * 8}" if short else kind.name
    return f"{name}[{','.join(str(d) for d in shape)}]"


def value_repr(v: Any) -> str:
    """One field's value, short: small arrays by value (a diagonal matrix as ``diag([...])``),
    larger ones and traced ones by dtype and shape."""
    if isinstance(v, jax.core.Tracer):
        return _shape(v.dtype, v.shape)
    if isinstance(v, np.ndarray | jax.Array):
        a = np.asarray(v)
        if a.ndim == 2 and a.shape[0] == a.shape[1] and a.shape[0] <= SMALL:
            if np.array_equal(a, np.diag(np.diag(a))):
                return f"diag({_nested(np.diag(a))})"
        if a.size <= SMALL:
            return _nested(a)
        return _shape(a.dtype, a.shape)
    from .robots import AbstractRobot  # the robots' repr is theirs; a law shows its robot short

    if isinstance(v, AbstractRobot):
        return f"{type(v).__name__}({v.name!r}, n={v.n})"
    if isinstance(v, tuple | list) and v and not isinstance(v[0], int | float | str):
        inner = ", ".join(value_repr(x) for x in v)
        return f"({inner},)" if isinstance(v, tuple) and len(v) == 1 else f"({inner})"
    if isinstance(v, float):
        return _number(v)
    return repr(v)


def params_repr(obj: Any) -> str:
    """``ClassName(field=value, ...)`` over the dataclass fields of an equinox module."""
    parts = []
    for f in dataclasses.fields(obj):
        if not f.repr:
            continue
        try:
            value = getattr(obj, f.name)
        except AttributeError:  # not yet set (a repr during __init__)
            continue
        parts.append(f"{f.name}={value_repr(value)}")
    return f"{type(obj).__name__}({', '.join(parts)})"
