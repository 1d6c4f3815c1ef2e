"""Gain validation: refuse gains that break a theorem's conditions."""

import warnings

import jax
import numpy as np
from jaxtyping import Array, ArrayLike, Float

from ..errors import GainError


def _concrete(x) -> np.ndarray | None:
    """The value of x, or None while it is being traced (vmap/jit)."""
    if isinstance(x, jax.core.Tracer):
        return None
    return np.asarray(x)


def check_spd(name: str, law: str, K: Float[Array, "n n"]) -> None:
    """Symmetric positive definite, or :class:`GainError` naming the condition."""
    a = _concrete(K)
    if a is None:
        return
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise GainError(f"{law}: {name} must be a square matrix, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise GainError(f"{law}: {name} contains NaN or Inf")
    if not np.allclose(a, a.T, rtol=1e-12, atol=1e-12):
        raise GainError(f"{law}: {name} must be symmetric ({name} = {name}^T)")
    eig = np.linalg.eigvalsh(a)
    if eig[0] <= 0:
        raise GainError(
            f"{law}: {name} must be positive definite (smallest eigenvalue {eig[0]:.3g})"
        )


def check_positive(name: str, law: str, v: Float[Array, " n"]) -> None:
    """Every entry strictly positive and finite."""
    a = _concrete(v)
    if a is None:
        return
    if not np.all(np.isfinite(a)):
        raise GainError(f"{law}: {name} contains NaN or Inf")
    if np.any(a <= 0):
        bad = [int(i) + 1 for i in np.flatnonzero(a <= 0)]
        raise GainError(f"{law}: {name} must be > 0 (entries {bad} are not)")


def check_size(name: str, law: str, x, n: int) -> None:
    a = _concrete(x)
    if a is None:
        return
    if a.shape[0] != n:
        raise GainError(f"{law}: {name} has {a.shape[0]} entries for a {n}-joint robot")


def _over(a: float, b: float) -> str:
    """``"a > b"`` with enough significant digits (4 to 15) that the two differ."""
    for digits in range(4, 16):
        sa, sb = f"{a:.{digits}g}", f"{b:.{digits}g}"
        if sa != sb:
            break
    return f"{sa} > {sb}"


def warn_saturation(law: str, alpha: ArrayLike, bound: ArrayLike) -> bool:
    """Warn when alpha exceeds the saturation bound; return True when it does."""
    a, b = _concrete(alpha), _concrete(bound)
    if a is None or b is None:
        return False
    over = np.flatnonzero(a > b + 1e-12)
    if over.size:
        joints = ", ".join(f"alpha_{i + 1} = {_over(a[i], b[i])}" for i in over)
        warnings.warn(
            f"{law}: {joints}: the commanded torque can exceed the torque limits "
            "(saturation bound of 000 eq 5.7 violated)",
            stacklevel=3,
        )
        return True
    return False
