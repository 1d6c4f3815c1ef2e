"""The array vocabulary shared by every package: aliases, converters and the tracer test.

``JointVec`` is one value per joint, ``JointMat`` an n x n matrix over the joints,
``Scalar`` a 0-d array.  The converters are the ones equinox fields take
(``eqx.field(converter=as_float)``): they make float64 arrays, so that a gain written as a
list or an int is stored as the same leaf as one written as an array.
"""

from typing import Any

import jax
import jax.numpy as jnp
from jaxtyping import Array, Float

JointVec = Float[Array, " n"]
JointMat = Float[Array, "n n"]
Scalar = Float[Array, ""]


def as_float(x: Any) -> Array:
    """``x`` as a float64 JAX array (any shape)."""
    return jnp.asarray(x, dtype=float)


def as_gain_matrix(x: Any) -> Array:
    """A gain written as its diagonal (a list of n numbers) or as a full matrix, n x n.

    The scenario files' convention: ``Kc = [1, 2, 0.1]`` is ``diag(1, 2, 0.1)``.
    """
    a = jnp.asarray(x, dtype=float)
    return jnp.diag(a) if a.ndim == 1 else a


def with_rank(x: Any, ndim: int) -> Array:
    """``x`` with leading axes of length 1 up to ``ndim`` axes: NumPy's rank promotion,
    written out (the strict test session refuses the implicit one).  The operation that
    takes it broadcasts the axes of length 1 as before, with the same result to the bit
    (broadcasting the whole array first can change a division: XLA divides by an implicitly
    broadcast value as a multiplication by its reciprocal)."""
    x = jnp.asarray(x)
    return x.reshape((1,) * (ndim - x.ndim) + x.shape)


def is_concrete(*xs: Any) -> bool:
    """Whether every ``x`` has a value now (False while any is traced by jit or vmap)."""
    return not any(isinstance(x, jax.core.Tracer) for x in xs)
