"""Peer: the PERA-3 circle closed loop in plain NumPy/SciPy (000 Appendix E, ported).

This is the code a NumPy user writes from the thesis's MATLAB listing: the printed model
(3.1)-(3.6) in closed form, the circle (5.1)/(5.2) with its derivatives by hand, the
saturated PBC of Theorem 4.3, and either a fixed-step RK4 loop (the thesis's 5 ms step)
or ``scipy.integrate.solve_ivp``.  The state is ``y = (q, qd, x_c)``; the plant is
``qdd = M(q)^-1 (u - C(q, qd) qd - dV/dq)``.

Nothing here imports armctl: the model coefficients and gains come in as numbers
(:class:`Pera3Params`), so the peer is what a user without armctl would run.
"""

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Pera3Params:
    """The printed PERA-3 model (M(q) of (3.1), V(q) of (3.3)/(3.5)) and the law's gains."""

    m11: float
    m11s: float
    m13: float
    m22: float
    m33: float
    v1: float
    v2: float
    alpha: np.ndarray  # (3,) or (B, 3) for a batch of gain sets
    beta: np.ndarray
    Kc: np.ndarray  # diagonal entries
    Rc: np.ndarray
    radius: float = 0.2
    period: float = 15.0
    length: float = 0.48


def reference(p: Pera3Params, t: float):
    """q_d, qd_d, qdd_d of the circle (5.1): q_d2 = a sin wt, q_d3 = pi/2 - a cos wt."""
    a = math.asin(p.radius / p.length)
    w = 2 * math.pi / p.period
    s, c = math.sin(w * t), math.cos(w * t)
    qd = np.array([0.0, a * s, math.pi / 2 - a * c])
    qdd = np.array([0.0, a * w * c, a * w * s])
    qddd = np.array([0.0, -a * w * w * s, a * w * w * c])
    return qd, qdd, qddd


def mass_matrix(p: Pera3Params, q):
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    a13 = p.m13 * c1
    return np.array([[p.m11 + p.m11s * s1 * s1, 0.0, a13], [0.0, p.m22, 0.0], [a13, 0.0, p.m33]])


def coriolis(p: Pera3Params, q, qd):
    """C(q, qd) qd for M(q1) above: Mdot qd - 1/2 d/dq (qd^T M qd)."""
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    w = qd[0] * qd[0]
    return np.array([p.m11s * s1 * c1 * w, 0.0, -p.m13 * s1 * w])


def gravity(p: Pera3Params, q):
    """dV/dq of V = -v1 cos q1 + v2 (cos q2 sin q1 sin q3 - cos q1 cos q3)."""
    s = np.sin(q)
    c = np.cos(q)
    return np.array(
        [
            p.v1 * s[0] + p.v2 * (c[1] * c[0] * s[2] + s[0] * c[2]),
            -p.v2 * s[1] * s[0] * s[2],
            p.v2 * (c[1] * s[0] * c[2] + c[0] * s[2]),
        ]
    )


def rhs(t, y, p: Pera3Params):
    """d/dt (q, qd, x_c) of the closed loop (control inside the integrator)."""
    q, qdot, xc = y[0:3], y[3:6], y[6:9]
    q_d, qd_d, qdd_d = reference(p, t)
    z = q - q_d + xc
    sat = p.alpha * np.tanh(p.beta * z)
    u = gravity(p, q) + mass_matrix(p, q_d) @ qdd_d + coriolis(p, q_d, qd_d) - sat
    xc_dot = -p.Rc * (sat + p.Kc * xc)
    qddot = np.linalg.solve(mass_matrix(p, q), u - coriolis(p, q, qdot) - gravity(p, q))
    return np.concatenate([qdot, qddot, xc_dot])


def initial_state(q0, qd0=None):
    q0 = np.asarray(q0, dtype=float)
    qd0 = np.zeros(3) if qd0 is None else np.asarray(qd0, dtype=float)
    return np.concatenate([q0, qd0, np.zeros(3)])


def simulate_rk4(p: Pera3Params, q0, t1: float = 20.0, dt: float = 0.005):
    """Fixed-step classical RK4, the controller evaluated at every stage; (t, y) every step."""
    n = int(round(t1 / dt))
    y = initial_state(q0)
    out = np.empty((n + 1, y.size))
    out[0] = y
    t = 0.0
    h2 = 0.5 * dt
    for k in range(n):
        t = k * dt
        k1 = rhs(t, y, p)
        k2 = rhs(t + h2, y + h2 * k1, p)
        k3 = rhs(t + h2, y + h2 * k2, p)
        k4 = rhs(t + dt, y + dt * k3, p)
        y = y + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        out[k + 1] = y
    return np.arange(n + 1) * dt, out


def simulate_solve_ivp(
    p: Pera3Params,
    q0,
    t1: float = 20.0,
    dt: float = 0.005,
    method: str = "DOP853",
    rtol: float = 1e-8,
    atol: float = 1e-10,
):
    """``scipy.integrate.solve_ivp`` (adaptive, error-controlled), sampled every ``dt``."""
    from scipy.integrate import solve_ivp

    n = int(round(t1 / dt))
    t_eval = np.arange(n + 1) * dt
    t_eval[-1] = t1
    sol = solve_ivp(
        rhs,
        (0.0, t1),
        initial_state(q0),
        method=method,
        t_eval=t_eval,
        rtol=rtol,
        atol=atol,
        args=(p,),
    )
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return sol.t, sol.y.T


# -- a batch of gain sets, vectorised over the batch (what a NumPy user does for a sweep) --


def _batch_rhs(t, Q, QD, XC, p: Pera3Params):
    """The closed loop for B gain sets at once: Q, QD, XC of shape (B, 3)."""
    q_d, qd_d, qdd_d = reference(p, t)
    Z = Q - q_d + XC
    sat = p.alpha * np.tanh(p.beta * Z)
    ff = mass_matrix(p, q_d) @ qdd_d + coriolis(p, q_d, qd_d)
    S, C = np.sin(Q), np.cos(Q)
    s1, c1 = S[:, 0], C[:, 0]
    g = np.stack(
        [
            p.v1 * s1 + p.v2 * (C[:, 1] * c1 * S[:, 2] + s1 * C[:, 2]),
            -p.v2 * S[:, 1] * s1 * S[:, 2],
            p.v2 * (C[:, 1] * s1 * C[:, 2] + c1 * S[:, 2]),
        ],
        axis=1,
    )
    U = g + ff - sat
    XC_dot = -p.Rc * (sat + p.Kc * XC)
    w = QD[:, 0] ** 2
    b = U - g
    b[:, 0] -= p.m11s * s1 * c1 * w
    b[:, 2] += p.m13 * s1 * w
    # M = [[a11, 0, a13], [0, m22, 0], [a13, 0, m33]]: the 2x2 block (1, 3) in closed form
    a11 = p.m11 + p.m11s * s1 * s1
    a13 = p.m13 * c1
    det = a11 * p.m33 - a13 * a13
    QDD = np.empty_like(Q)
    QDD[:, 0] = (p.m33 * b[:, 0] - a13 * b[:, 2]) / det
    QDD[:, 1] = b[:, 1] / p.m22
    QDD[:, 2] = (a11 * b[:, 2] - a13 * b[:, 0]) / det
    return QD, QDD, XC_dot


def simulate_batch_rk4(p: Pera3Params, q0, t1: float = 20.0, dt: float = 0.005, save_every=1):
    """RK4 for B gain sets (``p.alpha`` etc. of shape (B, 3)), vectorised over B.

    Returns (t, q) with q of shape (B, samples, 3), saved every ``save_every`` steps.
    """
    B = np.atleast_2d(p.alpha).shape[0]
    n = int(round(t1 / dt))
    Q = np.tile(np.asarray(q0, dtype=float), (B, 1))
    QD = np.zeros_like(Q)
    XC = np.zeros_like(Q)
    saved = [Q.copy()]
    h2 = 0.5 * dt
    for k in range(n):
        t = k * dt
        a1, b1, c1 = _batch_rhs(t, Q, QD, XC, p)
        a2, b2, c2 = _batch_rhs(t + h2, Q + h2 * a1, QD + h2 * b1, XC + h2 * c1, p)
        a3, b3, c3 = _batch_rhs(t + h2, Q + h2 * a2, QD + h2 * b2, XC + h2 * c2, p)
        a4, b4, c4 = _batch_rhs(t + dt, Q + dt * a3, QD + dt * b3, XC + dt * c3, p)
        Q = Q + (dt / 6.0) * (a1 + 2 * a2 + 2 * a3 + a4)
        QD = QD + (dt / 6.0) * (b1 + 2 * b2 + 2 * b3 + b4)
        XC = XC + (dt / 6.0) * (c1 + 2 * c2 + 2 * c3 + c4)
        if (k + 1) % save_every == 0:
            saved.append(Q.copy())
    t = np.arange(len(saved)) * dt * save_every
    return t, np.stack(saved, axis=1)
