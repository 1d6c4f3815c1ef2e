"""Joint references from a Cartesian shape: IK samples fitted by a polynomial or a Fourier series.

The thesis (000 section 5.3.6, Appendix F) solved the inverse kinematics of the lemniscate
and the heart at sampled times over one period and fitted each joint with MATLAB's
``polyfit(t, q, 20)``: a 20th-order polynomial in the raw time t in [0, 15] s.  That fit
is kept here as :class:`PolynomialReference`, but computed in the scaled variable
``s = 2 (t - t0) / T - 1`` in [-1, 1] with a Chebyshev basis, so its least-squares problem
is well conditioned (the raw-t Vandermonde matrix of degree 20 on [0, 15] has a condition
number near 1e28, far beyond float64).  :meth:`PolynomialReference.monomial_coefficients`
converts it to raw-t coefficients for a comparison with Appendix F's printed ones
(:data:`APPENDIX_F`), and :func:`polyfit_like_matlab` repeats the raw-t QR solve.

A polynomial is not periodic: repeated every period it jumps in position and velocity at
the seam.  :class:`FourierReference` is the representation of armctl's design: a truncated
Fourier series of the IK samples over one period, periodic by construction, with analytic
derivatives of every order (for the feed-forward u_d), whose truncation error falls
geometrically for a smooth shape.  :func:`fit_shape` does IK + fit and reports the
Cartesian error of the result between the samples (:class:`ShapeFit`).
"""

import math
from dataclasses import dataclass, field
from typing import Literal

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from ..errors import InputError
from ..robots import AbstractRobot
from ._ik import IKReport, solve_ik
from ._joint import AbstractJointReference
from ._shapes import AbstractShape

#: Appendix F (000, lines 2979-3001 of ``/work/shared/seeds/000_*.txt``): the printed
#: 20th-order polynomials in raw t (s), coefficients from t^20 down to t^0, two significant
#: figures as printed.  The script that made them: lemniscate sampled at
#: ``t = 0:0.005:15`` (3001 points), heart at ``t = 0:0.1:15`` (151 points).
APPENDIX_F: dict[str, tuple[tuple[float, ...], ...]] = {
    "lemniscate": (
        (3.0e-16, -4.2e-14, 2.7e-12, -1.0e-10, 2.7e-9, -4.9e-8, 6.6e-7, -6.3e-6, 4.2e-5,
         -1.7e-4, 1.4e-4, 3.3e-3, -0.025, 0.1, -0.26, 0.43, -0.45, 0.31, -0.15, -0.021, 0.046),
        (-1.8e-15, 2.7e-13, -1.8e-11, 7.5e-10, -2.1e-8, 4.3e-7, -6.6e-6, 7.6e-5, -6.8e-4,
         4.7e-3, -0.025, 0.1, -0.31, 0.69, -1.1, 1.2, -0.84, 0.37, -0.19, -0.014, 0.5),
        (2.2e-16, -4.9e-14, 4.6e-12, -2.5e-10, 8.9e-9, -2.2e-7, 4.2e-6, -5.9e-5, 6.3e-4,
         -5.2e-3, 0.033, -0.16, 0.6, -1.6, 3.3, -4.6, 4.4, -2.7, 0.87, 0.16, 1.4),
    ),
    "heart": (
        (8.9e-16, -1.3e-13, 9.3e-12, -4.0e-10, 1.2e-8, -2.5e-7, 4.0e-6, -4.9e-5, 4.7e-4,
         -3.5e-3, 0.021, -0.093, 0.32, -0.84, 1.6, -2.2, 2.0, -1.1, 0.22, -0.042, 0.19),
        (1.7e-19, 1.1e-15, -1.6e-13, 1.1e-11, -4.3e-10, 1.2e-8, -2.3e-7, 3.2e-6, -3.5e-5,
         2.9e-4, -1.8e-3, 8.2e-3, -0.028, 0.067, -0.1, 0.089, -6.8e-4, -0.085, 0.024, -5.0e-3,
         2.2e-4),
        (-7.3e-16, 1.1e-13, -7.6e-12, 3.2e-10, -9.4e-9, 2.0e-7, -3.2e-6, 3.9e-5, -3.7e-4,
         2.7e-3, -0.016, 0.07, -0.24, 0.62, -1.2, 1.6, -1.4, 0.76, -0.018, 0.029, 0.71),
    ),
}  # fmt: skip
#: The sample times of Appendix F's script, per shape (start, step, stop), s.
APPENDIX_F_SAMPLING = {"lemniscate": (0.0, 0.005, 15.0), "heart": (0.0, 0.1, 15.0)}

Extend = Literal["wrap", "hold"]


def _clenshaw(c: Array, s: Array) -> Array:
    """Chebyshev series sum_k c[..., k] T_k(s) by Clenshaw's recurrence (c: (n, deg+1))."""
    b1 = jnp.zeros(c.shape[:-1])
    b2 = jnp.zeros(c.shape[:-1])
    for k in range(c.shape[-1] - 1, 0, -1):
        b1, b2 = 2 * s * b1 - b2 + c[..., k], b1
    return s * b1 - b2 + c[..., 0]


class PolynomialReference(AbstractJointReference):
    """q_d(t) as one polynomial per joint over ``[t0, t0 + period]`` (000 Appendix F).

    Stored as Chebyshev coefficients ``coef`` (n, degree + 1) in ``s = 2 (t - t0)/T - 1``.
    Outside the interval, ``extend = "wrap"`` repeats it every period (the shape drawn again;
    the polynomial is not periodic, so q_d and its derivatives jump at the seam, see
    :meth:`seam_jump`) and ``"hold"`` evaluates it at the nearest end (q_d stops there).
    """

    coef: Float[Array, "n k"]
    period: float = eqx.field(static=True)
    t0: float = eqx.field(static=True, default=0.0)
    extend: str = eqx.field(static=True, default="wrap")

    def __check_init__(self):
        if self.extend not in ("wrap", "hold"):
            raise InputError(
                f"polynomial reference: extend must be 'wrap' or 'hold', not {self.extend!r}"
            )
        if not self.period > 0:
            raise InputError("polynomial reference: period must be positive")

    @property
    def degree(self) -> int:
        return int(self.coef.shape[-1]) - 1

    def position(self, t):
        tau = jnp.asarray(t, dtype=float) - self.t0
        if self.extend == "wrap":
            tau = jnp.mod(tau, self.period)
        else:
            tau = jnp.clip(tau, 0.0, self.period)
        return _clenshaw(self.coef, 2 * tau / self.period - 1)

    def monomial_coefficients(self) -> np.ndarray:
        """Coefficients in raw ``t - t0`` (s), highest power first (MATLAB's ``polyfit`` order)."""
        out = []
        for c in np.asarray(self.coef):
            cheb = np.polynomial.Chebyshev(c, domain=[0.0, self.period])
            out.append(cheb.convert(kind=np.polynomial.Polynomial).coef[::-1])
        return np.array(out)

    def seam_jump(self) -> tuple[np.ndarray, np.ndarray]:
        """|q_d(T-) - q_d(0)| and |qd_d(T-) - qd_d(0)| per joint: the discontinuity of ``wrap``."""
        a = self.sample(self.t0 + self.period * (1 - 1e-12))
        b = self.sample(self.t0)
        return np.abs(np.asarray(a.q - b.q)), np.abs(np.asarray(a.qd - b.qd))


class FourierReference(AbstractJointReference):
    """q_d(t) = a_0 + sum_k a_k cos(k w (t - t0)) + b_k sin(k w (t - t0)), w = 2 pi / T.

    ``cos`` (n, K + 1) holds a_0..a_K, ``sin`` (n, K) holds b_1..b_K.  Periodic by
    construction; every derivative is analytic (``sample`` differentiates the formula).
    """

    cos: Float[Array, "n k1"]
    sin: Float[Array, "n k"]
    period: float = eqx.field(static=True)
    t0: float = eqx.field(static=True, default=0.0)

    def __check_init__(self):
        if self.cos.shape[-1] != self.sin.shape[-1] + 1:
            raise InputError("Fourier reference: need K + 1 cosine and K sine coefficients")
        if not self.period > 0:
            raise InputError("Fourier reference: period must be positive")

    @property
    def harmonics(self) -> int:
        return int(self.sin.shape[-1])

    def position(self, t):
        w = 2 * math.pi / self.period
        k = jnp.arange(1, self.harmonics + 1, dtype=float)
        x = k * w * (jnp.asarray(t, dtype=float) - self.t0)
        return self.cos[:, 0] + self.cos[:, 1:] @ jnp.cos(x) + self.sin @ jnp.sin(x)


def fit_polynomial(ts, qs, degree: int = 20, period: float | None = None, t0: float | None = None,
                   extend: Extend = "wrap") -> PolynomialReference:  # fmt: skip
    """Least-squares polynomial of ``degree`` through samples ``qs`` (k, n) at times ``ts``.

    Solved in the scaled Chebyshev basis on ``[t0, t0 + period]`` (default: the span of
    ``ts``), so the fit is well conditioned for any degree.
    """
    ts, qs = np.asarray(ts, dtype=float), np.asarray(qs, dtype=float)
    if qs.ndim == 1:
        qs = qs[:, None]
    if ts.ndim != 1 or qs.shape[0] != ts.shape[0]:
        raise InputError("polynomial fit: need one sample row per time")
    if len(ts) <= degree:
        raise InputError(f"polynomial fit: {len(ts)} samples cannot determine degree {degree}")
    t0 = float(ts[0]) if t0 is None else float(t0)
    period = float(ts[-1] - t0) if period is None else float(period)
    s = 2 * (ts - t0) / period - 1
    V = np.polynomial.chebyshev.chebvander(s, degree)
    coef, *_ = np.linalg.lstsq(V, qs, rcond=None)
    return PolynomialReference(coef=jnp.asarray(coef.T), period=period, t0=t0, extend=extend)


def polyfit_like_matlab(ts, q, degree: int = 20) -> np.ndarray:
    """MATLAB's ``polyfit(t, q, degree)`` without centring: QR of the raw-t Vandermonde matrix.

    Returns the coefficients highest power first.  In float64 (as MATLAB) the problem is
    so ill conditioned for degree 20 on [0, 15] s that these coefficients differ from the
    exact least-squares ones; the fitted *values* are still good.
    """
    ts, q = np.asarray(ts, dtype=float), np.asarray(q, dtype=float)
    V = np.vander(ts, degree + 1)
    Q, R = np.linalg.qr(V)
    return np.linalg.solve(R, Q.T @ q)


def fit_fourier(ts, qs, harmonics: int, period: float, t0: float = 0.0) -> FourierReference:
    """Least-squares truncated Fourier series with ``harmonics`` terms through (ts, qs (k, n))."""
    ts, qs = np.asarray(ts, dtype=float), np.asarray(qs, dtype=float)
    if qs.ndim == 1:
        qs = qs[:, None]
    if harmonics < 0 or len(ts) < 2 * harmonics + 1:
        raise InputError(
            f"Fourier fit: {len(ts)} samples cannot determine {harmonics} harmonics "
            f"(need at least {2 * harmonics + 1})"
        )
    w = 2 * math.pi / period
    k = np.arange(1, harmonics + 1)
    x = np.outer(ts - t0, k * w)
    A = np.hstack([np.ones((len(ts), 1)), np.cos(x), np.sin(x)])
    c, *_ = np.linalg.lstsq(A, qs, rcond=None)
    c = c.T
    return FourierReference(
        cos=jnp.asarray(c[:, : harmonics + 1]),
        sin=jnp.asarray(c[:, harmonics + 1 :]),
        period=float(period),
        t0=float(t0),
    )


def _fourier_spectrum(qs: np.ndarray) -> np.ndarray:
    """rfft of samples at t0 + k T / N (k < N): for such samples the truncated DFT is the
    least-squares Fourier fit of every order K < N / 2."""
    return np.fft.rfft(np.asarray(qs, dtype=float), axis=0) / len(qs)


def _fourier_from_spectrum(
    c: np.ndarray, harmonics: int, period: float, t0: float
) -> FourierReference:
    K = harmonics
    cos = np.concatenate([c[:1].real, 2 * c[1 : K + 1].real], axis=0).T
    sin = (-2 * c[1 : K + 1].imag).T
    return FourierReference(
        cos=jnp.asarray(cos), sin=jnp.asarray(sin), period=float(period), t0=float(t0)
    )


def evaluate_monomial(coef_high_first, t) -> np.ndarray:
    """A raw-t polynomial (highest power first) at times t, by Horner in float64."""
    return np.polyval(np.asarray(coef_high_first, dtype=float), np.asarray(t, dtype=float))


@dataclass(frozen=True)
class ShapeFit:
    """A joint reference for a shape and how well it draws it.

    - ``reference``: the fitted :class:`PolynomialReference` or :class:`FourierReference`;
    - ``ik``: the :class:`~armctl.references._ik.IKReport` of the samples;
    - ``ts``, ``q_samples``: the IK sample times (s) and solutions (rad);
    - ``cartesian_max``, ``cartesian_rms``: |p(q_d(t)) - shape(t)| between the samples
      (on a grid 4x finer, offset from them), m;
    - ``joint_max``: max |q_d - IK| at the samples, rad.
    """

    reference: AbstractJointReference
    ik: IKReport
    ts: np.ndarray
    q_samples: np.ndarray
    cartesian_max: float
    cartesian_rms: float
    joint_max: float
    method: str
    extra: dict = field(default_factory=dict)


@eqx.filter_jit
def _tool_points(robot, qs):
    return jax.vmap(lambda q: robot.tool_frame(q)[:3, 3])(qs)


def _positions(reference, ts) -> np.ndarray:
    """q_d at times ``ts`` (numpy for the Fourier series, so no compile per harmonic count)."""
    ts = np.asarray(ts, dtype=float)
    if isinstance(reference, FourierReference):
        w = 2 * math.pi / reference.period
        x = np.outer(ts - reference.t0, np.arange(1, reference.harmonics + 1) * w)
        c, s = np.asarray(reference.cos), np.asarray(reference.sin)
        return c[:, 0] + np.cos(x) @ c[:, 1:].T + np.sin(x) @ s.T
    return np.asarray(jax.vmap(reference.position)(jnp.asarray(ts)))


def cartesian_error(
    robot: AbstractRobot, reference, shape: AbstractShape, ts, targets=None
) -> np.ndarray:
    """|p(q_d(t)) - shape(t)| at times ``ts``, m (``targets``: shape(ts) if known)."""
    p = _tool_points(robot, jnp.asarray(_positions(reference, ts)))
    if targets is None:
        targets = _shape_points(shape, jnp.asarray(ts, dtype=float))
    return np.linalg.norm(np.asarray(p) - np.asarray(targets), axis=1)


@eqx.filter_jit
def _shape_points(shape, ts):
    return jax.vmap(shape.position)(ts)


def fit_shape(
    robot: AbstractRobot,
    shape: AbstractShape,
    method: Literal["fourier", "polynomial"] = "fourier",
    *,
    samples: int = 3001,
    degree: int = 20,
    harmonics: int | None = None,
    tol: float = 1e-5,
    max_harmonics: int = 60,
    q0=None,
    axis=None,
    t0: float = 0.0,
) -> ShapeFit:
    """IK of ``shape`` at ``samples`` times over one period, then a fit.

    **Arguments:**

    - ``method``: ``"polynomial"`` (Appendix F: one polynomial of ``degree`` over
      ``[t0, t0 + T]`` through ``samples`` points including both ends, like the thesis's
      ``t = 0:0.005:15``) or ``"fourier"`` (``samples`` points over one period without the
      repeated end point; ``harmonics`` terms, or with ``None`` the fewest, up to
      ``max_harmonics``, whose Cartesian error is below ``tol`` metres).
    - ``q0``: IK start of the first point (default: the middle of the joint limits).
    - ``axis``: a tool-axis direction for :func:`solve_ik` (e.g. the canvas normal, to keep
      a 5-joint arm's marker perpendicular); ``None`` for position only.

    **Returns:** a :class:`ShapeFit`.  Raises
    :class:`~armctl.references._ik.UnreachableError` if a point is out of reach.
    """
    T = float(shape.period)
    if method == "polynomial":
        ts = t0 + np.linspace(0.0, T, samples)
    elif method == "fourier":
        ts = t0 + np.arange(samples) * (T / samples)
    else:
        raise InputError(f"fit method must be 'fourier' or 'polynomial', not {method!r}")
    targets = np.asarray(_shape_points(shape, jnp.asarray(ts)))
    ik = solve_ik(robot, targets, q0=q0, axis=axis)
    qs = ik.q
    # evaluation grid: 4 points per sample interval, none on a sample
    fine = t0 + (np.arange(4 * samples) + 0.5) * (T / (4 * samples))
    fine_targets = np.asarray(_shape_points(shape, jnp.asarray(fine)))
    extra: dict = {}
    if method == "polynomial":
        ref: AbstractJointReference = fit_polynomial(ts, qs, degree, period=T, t0=t0)
        jumps = ref.seam_jump()  # type: ignore[attr-defined]
        extra = {"seam_jump_q": jumps[0], "seam_jump_qd": jumps[1]}
    else:
        if harmonics is not None and 2 * harmonics + 1 > samples:
            raise InputError(
                f"Fourier fit: {samples} samples cannot determine {harmonics} harmonics"
            )
        spectrum = _fourier_spectrum(qs)  # uniform samples over one period: the DFT is the fit
        top = min(max_harmonics, (samples - 1) // 2)
        ks = [harmonics] if harmonics is not None else range(1, top + 1)
        for K in ks:
            ref = _fourier_from_spectrum(spectrum, K, T, t0)
            err = cartesian_error(robot, ref, shape, fine, fine_targets)
            if float(err.max()) <= tol:
                break
        extra = {"harmonics": ref.harmonics}  # type: ignore[attr-defined]
    err = cartesian_error(robot, ref, shape, fine, fine_targets)
    qfit = _positions(ref, ts)
    return ShapeFit(
        reference=ref,
        ik=ik,
        ts=ts,
        q_samples=qs,
        cartesian_max=float(err.max()),
        cartesian_rms=float(np.sqrt(np.mean(err**2))),
        joint_max=float(np.max(np.abs(qfit - qs))),
        method=method,
        extra=extra,
    )
