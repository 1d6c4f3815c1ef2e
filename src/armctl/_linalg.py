"""Small dense linear algebra, unrolled for n <= ~12.

XLA on CPU dispatches ``jnp.linalg`` calls (LAPACK custom calls) with a large
fixed overhead and does not fuse them with the surrounding step.  For the
3x3 to 7x7 matrices of an arm, unrolling Cholesky and the triangular solves
into scalar operations lets XLA fuse a whole integrator step.  The loops below
run at trace time: ``n`` is a static Python integer.
"""

import jax.numpy as jnp
from jaxtyping import Array, Float

from ._precision import configure_jax as _configure_jax

# the first armctl module that robots, sim and drawing import: float64 before their arrays
_configure_jax()


def cholesky(A: Float[Array, "n n"]) -> Float[Array, "n n"]:
    """Lower Cholesky factor ``L`` with ``L @ L.T == A`` (A symmetric positive definite)."""
    n = A.shape[-1]
    L = [[jnp.zeros(A.shape[:-2], A.dtype) for _ in range(n)] for _ in range(n)]
    for j in range(n):
        s = A[..., j, j] - sum((L[j][k] ** 2 for k in range(j)), start=0.0)
        L[j][j] = jnp.sqrt(s)
        for i in range(j + 1, n):
            s = A[..., i, j] - sum((L[i][k] * L[j][k] for k in range(j)), start=0.0)
            L[i][j] = s / L[j][j]
    return jnp.stack([jnp.stack(row, axis=-1) for row in L], axis=-2)


def solve_lower(L: Float[Array, "n n"], b: Float[Array, "n ..."]) -> Float[Array, "n ..."]:
    """Solve ``L x = b`` by forward substitution (``b`` a vector or matrix)."""
    n = L.shape[-1]
    x: list = []
    for i in range(n):
        s = b[i] - sum((L[i, k] * x[k] for k in range(i)), start=0.0)
        x.append(s / L[i, i])
    return jnp.stack(x, axis=0)


def solve_upper(U: Float[Array, "n n"], b: Float[Array, "n ..."]) -> Float[Array, "n ..."]:
    """Solve ``U x = b`` by back substitution."""
    n = U.shape[-1]
    x: list = [None] * n
    for i in reversed(range(n)):
        s = b[i] - sum((U[i, k] * x[k] for k in range(i + 1, n)), start=0.0)
        x[i] = s / U[i, i]
    return jnp.stack(x, axis=0)


def solve_spd(A: Float[Array, "n n"], b: Float[Array, "n ..."]) -> Float[Array, "n ..."]:
    """Solve ``A x = b`` for symmetric positive definite ``A``."""
    L = cholesky(A)
    return solve_upper(L.T, solve_lower(L, b))


def inv_spd(A: Float[Array, "n n"]) -> Float[Array, "n n"]:
    """Inverse of a symmetric positive definite matrix, symmetrised."""
    n = A.shape[-1]
    X = solve_spd(A, jnp.eye(n, dtype=A.dtype))
    return 0.5 * (X + X.T)


def skew(w: Float[Array, "3"]) -> Float[Array, "3 3"]:
    """The matrix ``[w]x`` with ``[w]x v = w x v``."""
    z = jnp.zeros((), w.dtype)
    return jnp.array([[z, -w[2], w[1]], [w[2], z, -w[0]], [-w[1], w[0], z]])


def vee(S: Float[Array, "3 3"]) -> Float[Array, "3"]:
    """Inverse of :func:`skew` (antisymmetric part)."""
    return 0.5 * jnp.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]])
