"""Thesis 000 Appendix D, vectorised: the tuning loop over (R_c, K_c, beta).

The script linearises, symbolically, the error system of the saturated PBC
(Theorem 4.3) in PLvCC coordinates (q for q~, p for P~, x for x_c; lines 39-41)

    f1 = T p,   f2 = -T^T a .* tanh(b .* (q + x)),   f3 = -R (a .* tanh(b .* (q + x)) + K x),

with ``T`` the exact Psi(q) (line 37, the same constants as Appendix E), about the
origin, then loops (lines 79-122) over

    i (R_c = i I) in [0.001:0.0005:0.011, 0.02:0.0025:0.11, 0.15:0.05:0.7]   (70 values)
    j (K_c = j I) in [0.01:0.01:0.14, 0.15:0.05:1.1, 2:0.5:11, 20:5:100]    (70 values)
    k (beta = k 1) in [50:2:150]                                             (51 values)

accepting a point when ``max Re(eig) <= 0`` and ``min Re(eig) > -20`` (lines 86-88,
on the eigenvalues rounded by ``vpa(., 2)``) and keeping the three with the most
negative ``max Re(eig)`` (lines 94-117: strict ``<`` against the running best three,
which start at 0, so ties keep the earlier point in loop order and ``max Re = 0`` is
never kept).  Here every one of the 249 900 points is evaluated at once: the
Jacobian by ``jax.jacfwd`` under ``jax.vmap``, the eigenvalues batched.

The loop substitutes r, k and b only (line 82); alpha is left symbolic there.  We
take alpha from the script's trial substitution (line 56), (11, 2, 6), and make it a
parameter.
"""

import math
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

from ..robots import appendix_e_psi

#: Line 56: R = diag(1e-4, 1e-5, 0.055), K = diag(10, 20, 100), a = (11, 2, 6), b = (120, 100, 120).
TRIAL_GAINS = {
    "Rc": (0.0001, 0.00001, 0.055),
    "Kc": (10.0, 20.0, 100.0),
    "alpha": (11.0, 2.0, 6.0),
    "beta": (120.0, 100.0, 120.0),
}
#: Line 88: the lower limit on the real parts (a point with a faster pole is refused).
LOWER_LIMIT = -20.0
#: ``vpa(., 2)``: the script compares eigenvalues rounded to 2 significant digits.
SIGNIFICANT_DIGITS = 2


def matlab_range(start: float, step: float, stop: float) -> np.ndarray:
    """MATLAB's ``start:step:stop`` (its count rounded as the colon operator does)."""
    count = math.floor((stop - start) / step + 1e-10) + 1
    return start + step * np.arange(count)


def grid_axes() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three loop ranges of lines 79-80: (R_c values, K_c values, beta values)."""
    i = np.concatenate(
        [
            matlab_range(0.001, 0.0005, 0.011),
            matlab_range(0.02, 0.0025, 0.11),
            matlab_range(0.15, 0.05, 0.7),
        ]
    )
    j = np.concatenate(
        [
            matlab_range(0.01, 0.01, 0.14),
            matlab_range(0.15, 0.05, 1.1),
            matlab_range(2.0, 0.5, 11.0),
            matlab_range(20.0, 5.0, 100.0),
        ]
    )
    k = matlab_range(50.0, 2.0, 150.0)
    return i, j, k


def grid_points(axes=None) -> np.ndarray:
    """All (i, j, k) in the script's loop order (i outermost, k innermost), shape (N, 3)."""
    i, j, k = grid_axes() if axes is None else axes
    I, J, K = np.meshgrid(i, j, k, indexing="ij")
    return np.stack([I.ravel(), J.ravel(), K.ravel()], axis=1)


def error_dynamics(y, Rc, Kc, alpha, beta):
    """Lines 39-43: f(q, p, x) of the script, y = (q, p, x) (9,)."""
    q, p, x = y[:3], y[3:6], y[6:]
    T = appendix_e_psi(q)
    s = alpha * jnp.tanh(beta * (q + x))
    f1 = T @ p
    f2 = -T.T @ s
    f3 = -jnp.diag(Rc) @ (s + jnp.diag(Kc) @ x)
    return jnp.concatenate([f1, f2, f3])


def jacobian(Rc, Kc, alpha, beta):
    """Lines 45-52: A = df/d(q, p, x) at the origin, by autodiff."""
    return jax.jacfwd(error_dynamics)(jnp.zeros(9), Rc, Kc, alpha, beta)


def eigenvalues(Rc, Kc, alpha, beta) -> np.ndarray:
    """Lines 56-60: the eigenvalues of A for one gain set (per-joint vectors)."""
    args = [jnp.asarray(v, dtype=float) for v in (Rc, Kc, alpha, beta)]
    return np.asarray(jnp.linalg.eigvals(jax.jit(jacobian)(*args)))


def round_significant(x: np.ndarray, digits: int) -> np.ndarray:
    """Round to ``digits`` significant digits (as ``vpa(x, digits)`` displays)."""
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore"):
        mag = np.where(x == 0, 0, np.floor(np.log10(np.abs(np.where(x == 0, 1, x)))))
    scale = 10.0 ** (digits - 1 - mag)
    return np.round(x * scale) / scale


@jax.jit
def _batch_real_parts(points, alpha):
    def one(pt):
        i, j, k = pt[0], pt[1], pt[2]
        A = jacobian(jnp.full(3, i), jnp.full(3, j), alpha, jnp.full(3, k))
        return A

    A = jax.vmap(one)(points)
    lam = jnp.linalg.eigvals(A)
    return jnp.max(lam.real, axis=-1), jnp.min(lam.real, axis=-1), lam


@dataclass(frozen=True)
class GridResult:
    """The search's outcome: every point's extreme real parts, the best three."""

    points: np.ndarray  # (N, 3): R_c, K_c, beta (scalars applied to every joint)
    max_real: np.ndarray  # (N,) max Re(eig), unrounded
    min_real: np.ndarray  # (N,)
    accepted: np.ndarray  # (N,) bool, lines 86-94
    best: list[dict]  # up to three, best first: {"Rc", "Kc", "beta", "max_real", "eigenvalues"}
    alpha: np.ndarray

    @property
    def size(self) -> int:
        return int(self.points.shape[0])


def search(
    alpha=TRIAL_GAINS["alpha"],
    points: np.ndarray | None = None,
    digits: int | None = SIGNIFICANT_DIGITS,
    lower_limit: float = LOWER_LIMIT,
    keep: int = 3,
) -> GridResult:
    """The tuning loop of lines 63-133 over ``points`` (default: the whole grid).

    ``digits`` rounds the real parts before the comparisons as the script's
    ``vpa(., 2)`` does (``None``: compare the exact values).
    """
    pts = grid_points() if points is None else np.asarray(points, dtype=float)
    a = jnp.asarray(alpha, dtype=float)
    mx, mn, lam = _batch_real_parts(jnp.asarray(pts), a)
    mx, mn, lam = np.asarray(mx), np.asarray(mn), np.asarray(lam)
    cmx = mx if digits is None else round_significant(mx, digits)
    cmn = mn if digits is None else round_significant(mn, digits)
    accepted = (cmx <= 0) & (cmn > lower_limit)
    # strict '<' against a running best three that starts at 0 = a stable sort of the
    # accepted points with max Re < 0, earlier loop order first among ties
    cand = np.flatnonzero(accepted & (cmx < 0))
    order = cand[np.argsort(cmx[cand], kind="stable")][:keep]
    best = [
        {
            "Rc": float(pts[i, 0]),
            "Kc": float(pts[i, 1]),
            "beta": float(pts[i, 2]),
            "max_real": float(mx[i]),
            "max_real_rounded": float(cmx[i]),
            "eigenvalues": lam[i][np.argsort(-lam[i].real, kind="stable")],
        }
        for i in order
    ]
    return GridResult(
        points=pts, max_real=mx, min_real=mn, accepted=accepted, best=best, alpha=np.asarray(a)
    )
