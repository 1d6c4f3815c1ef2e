"""Peers built on Pinocchio: the dynamics kernels (W6) and the PERA-5 control step (W3).

The arm is loaded from a URDF string (armctl's export, the way a Pinocchio user loads any
arm) with ``pinocchio.buildModelFromXML``; gravity is set to the robot's.  Kernels:

* ``M``: ``crba``, its upper triangle mirrored (armctl's M is the whole matrix);
* ``gravity``: ``computeGeneralizedGravity``;
* ``Cqd``: ``nonLinearEffects`` of a copy of the model without gravity (C(q, qd) qd alone);
* ``J``: ``computeFrameJacobian`` of the ``tool`` frame, ``LOCAL_WORLD_ALIGNED`` ([v; w] of the
  tool point in world axes, armctl's geometric Jacobian).

"Batched" is a Python loop over the states: Pinocchio has no batch API in Python.
"""

import math

import numpy as np

KERNELS = ("M", "gravity", "Cqd", "J")


class PinocchioArm:
    def __init__(self, urdf: str, gravity):
        import pinocchio as pin

        self.pin = pin
        self.model = pin.buildModelFromXML(urdf)
        self.model.gravity = pin.Motion(np.asarray(gravity, dtype=float), np.zeros(3))
        self.data = self.model.createData()
        self.model0 = self.model.copy()
        self.model0.gravity = pin.Motion(np.zeros(3), np.zeros(3))
        self.data0 = self.model0.createData()
        self.tool = self.model.getFrameId("tool")

    def kernel(self, name: str):
        """``f(q, qd)`` evaluating one kernel.  M is made whole from ``crba``'s upper triangle
        (armctl returns the whole matrix); the others return Pinocchio's own array."""
        pin, model, data, model0, data0 = self.pin, self.model, self.data, self.model0, self.data0
        tool, frame = self.tool, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

        lower = np.tril_indices(model.nv, -1)

        def mass(q, qd):
            M = pin.crba(model, data, q)  # fills the upper triangle of data.M
            M[lower] = M.T[lower]
            return M

        return {
            "M": mass,
            "gravity": lambda q, qd: pin.computeGeneralizedGravity(model, data, q),
            "Cqd": lambda q, qd: pin.nonLinearEffects(model0, data0, q, qd),
            "J": lambda q, qd: pin.computeFrameJacobian(model, data, q, tool, frame),
        }[name]

    def batched(self, name: str):
        """``f(Q, QD)`` looping over the rows; returns the stacked values (copies)."""
        f = self.kernel(name)
        return lambda Q, QD: np.array([f(q, qd).copy() for q, qd in zip(Q, QD)])


class Pera5Step:
    """One step of the saturated PBC (Theorem 4.3) with the online gamma = M(q_d) qdd_d +
    C(q_d, qd_d) qd_d, the PERA-5 circle with the wrist (5.40), and x_c by forward Euler.
    Gravity and gamma come from Pinocchio (``computeGeneralizedGravity``, ``rnea`` without
    gravity); the reference's derivatives are written out by hand."""

    def __init__(self, arm: PinocchioArm, alpha, beta, Kc, Rc, radius, period, length):
        self.arm = arm
        self.alpha, self.beta = np.asarray(alpha, float), np.asarray(beta, float)
        self.Kc, self.Rc = np.asarray(Kc, float), np.asarray(Rc, float)  # diagonals
        self.a = math.asin(radius / length)
        self.w = 2 * math.pi / period

    def reference(self, t: float):
        a, w = self.a, self.w
        s, c = math.sin(w * t), math.cos(w * t)
        q = np.array([0.0, a * s, math.pi / 2 - a * c, a * c, -a * s])
        qd = np.array([0.0, a * w * c, a * w * s, -a * w * s, -a * w * c])
        qdd = np.array([0.0, -a * w * w * s, a * w * w * c, -a * w * w * c, a * w * w * s])
        return q, qd, qdd

    def __call__(self, t: float, q, x_c, Ts: float):
        pin, arm = self.arm.pin, self.arm
        q_d, qd_d, qdd_d = self.reference(t)
        z = q - q_d + x_c
        sat = self.alpha * np.tanh(self.beta * z)
        g = pin.computeGeneralizedGravity(arm.model, arm.data, q)
        gamma = pin.rnea(arm.model0, arm.data0, q_d, qd_d, qdd_d)
        u = g + gamma - sat
        return u, x_c + Ts * (-self.Rc * (sat + self.Kc * x_c))


class SinusoidStep:
    """One step of the saturated PBC (Theorem 4.3) with the online gamma, tracking
    ``q_d = offset + amplitude sin(omega t + phase)`` in every joint (W10), x_c by forward
    Euler; gravity and gamma from Pinocchio, the reference's derivatives by hand."""

    def __init__(self, arm: PinocchioArm, alpha, beta, Kc, Rc, amplitude, omega, offset, phase):
        self.arm = arm
        self.alpha, self.beta = np.asarray(alpha, float), np.asarray(beta, float)
        self.Kc, self.Rc = np.asarray(Kc, float), np.asarray(Rc, float)  # diagonals
        self.A, self.w = np.asarray(amplitude, float), np.asarray(omega, float)
        self.offset, self.phase = np.asarray(offset, float), np.asarray(phase, float)

    def __call__(self, t: float, q, x_c, Ts: float):
        pin, arm = self.arm.pin, self.arm
        s, c = np.sin(self.w * t + self.phase), np.cos(self.w * t + self.phase)
        q_d, qd_d, qdd_d = self.offset + self.A * s, self.A * self.w * c, -self.A * self.w**2 * s
        z = q - q_d + x_c
        sat = self.alpha * np.tanh(self.beta * z)
        g = pin.computeGeneralizedGravity(arm.model, arm.data, q)
        gamma = pin.rnea(arm.model0, arm.data0, q_d, qd_d, qdd_d)
        u = g + gamma - sat
        return u, x_c + Ts * (-self.Rc * (sat + self.Kc * x_c))
