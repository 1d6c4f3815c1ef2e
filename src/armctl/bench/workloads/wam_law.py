"""The 7-DoF WAM pose law of thesis 001 (4.16) in NumPy, for the MuJoCo and rtb peers.

``tau = N(q) + Jp^T Kp (xbar - x) + ko_pot Jo^T e_o - Cd qd + Jp^T F_p + Jo^T F_o`` with

* ``e_o = 1/2 sum_k R[:, k] x Rbar[:, k]`` (4.7), the gradient of ``1/2 Tr(K_o (I - Rbar^T R))``
  for ``K_o = ko_pot I`` (Theorem 4.1);
* ``F_p = k_p (vbar |xdot|^2 - xdot (xdot . vbar))`` (3.13), ``vbar`` the rectilinear field
  (3.16) from the start point to the target;
* ``F_o = k_o (wbar |w|^2 - w (w . wbar))`` (4.14), ``wbar = vee(Rbar R^T)`` (4.22).

The peers supply x, R, the 6xn Jacobian ``[Jp; Jo]`` and N(q) from their own tool (MuJoCo's
``mj_jacBody`` and gravity compensation, rtb's ``fkine``/``jacob0``/``gravload``); this module
only does the arithmetic a user would write once for both.  No armctl import.
"""

from dataclasses import dataclass

import numpy as np


def rotation_to_x1(u: np.ndarray) -> np.ndarray:
    """A rotation R with ``R u/|u| = e1`` (Rodrigues about ``u x e1``)."""
    u = np.asarray(u, dtype=float) / np.linalg.norm(u)
    e1 = np.array([1.0, 0.0, 0.0])
    w = np.cross(u, e1)
    c = float(u @ e1)
    if c < -1.0 + 1e-12:
        return np.diag([-1.0, -1.0, 1.0])
    K = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    return np.eye(3) + K + K @ K / (1.0 + c)


@dataclass
class PoseLaw:
    target: np.ndarray  # xbar (3,), m
    Rbar: np.ndarray  # (3, 3)
    Kp: np.ndarray  # (3, 3)
    ko_pot: float  # K_o = ko_pot I
    Cd: np.ndarray  # (n, n)
    kp_gyro: float
    ko_gyro: float
    start: np.ndarray  # the field's start point (3,)
    rho: float

    def __post_init__(self):
        d = np.asarray(self.start, dtype=float) - self.target
        self._L = float(np.linalg.norm(d))
        self._A = rotation_to_x1(d)

    def field(self, x: np.ndarray) -> np.ndarray:
        """The unit-speed rectilinear field from ``start`` to ``target`` (001 (3.16))."""
        y = self._A @ (x - self.target) / self._L
        perp = y.copy()
        perp[0] = 0.0
        v = -(np.array([1.0, 0.0, 0.0]) + self.rho * perp) / np.sqrt(
            1.0 + self.rho**2 * (perp @ perp)
        )
        return self._A.T @ v

    def torque(self, x, R, Jp, Jo, qd, gravity=None) -> np.ndarray:
        """The joint torque (N m) at tool position x, rotation R, Jacobians Jp, Jo."""
        e_o = 0.5 * np.cross(R.T, self.Rbar.T).sum(axis=0)
        xdot = Jp @ qd
        w = Jo @ qd
        vbar = self.field(x)
        wbar_m = self.Rbar @ R.T
        wbar = 0.5 * np.array(
            [wbar_m[2, 1] - wbar_m[1, 2], wbar_m[0, 2] - wbar_m[2, 0], wbar_m[1, 0] - wbar_m[0, 1]]
        )
        F_p = self.Kp @ (self.target - x) + self.kp_gyro * (
            vbar * (xdot @ xdot) - xdot * (xdot @ vbar)
        )
        F_o = self.ko_pot * e_o + self.ko_gyro * (wbar * (w @ w) - w * (w @ wbar))
        tau = Jp.T @ F_p + Jo.T @ F_o - self.Cd @ qd
        if gravity is not None:
            tau = tau + gravity
        return tau
