"""Shared CLI helpers: parsing numeric vectors, printing arrays and JSON."""

import json
import math
from typing import Any

import numpy as np

from .._safe_eval import number
from ..errors import InputError


def parse_vector(text: str, name: str, length: int | None = None) -> np.ndarray:
    """``"0.1,0.2,pi/4"`` -> array; one clear error for a bad entry or length."""
    parts = [s for s in text.replace(" ", "").split(",")]
    if any(not s for s in parts):
        raise InputError(f"--{name}: empty entry in '{text}'")
    values = [number(s, f"--{name} entry '{s}'") for s in parts]
    if length is not None and len(values) != length:
        raise InputError(f"--{name}: expected {length} values (one per joint), got {len(values)}")
    return np.array(values, dtype=float)


def to_jsonable(x: Any) -> Any:
    """Arrays to nested lists; NaN/Inf to None (JSON has neither)."""
    if isinstance(x, dict):
        return {k: to_jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [to_jsonable(v) for v in x]
    if hasattr(x, "shape") or isinstance(x, np.generic):
        return to_jsonable(np.asarray(x).tolist())
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def dumps(obj: Any) -> str:
    return json.dumps(to_jsonable(obj), indent=2)


def format_array(name: str, value: Any) -> str:
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return f"{name} = {a:.6g}"
    text = np.array2string(a, precision=6, suppress_small=True, max_line_width=100)
    pad = " " * (len(name) + 3)
    return f"{name} = " + text.replace("\n", "\n" + pad)
