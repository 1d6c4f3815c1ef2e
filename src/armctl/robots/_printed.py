"""``pera3-thesis``: the thesis's printed numeric PERA model, shipped as data.

The thesis's simulations (000 Appendix E) did not use a model derived from the
robot description: they used the closed-form Psi(q) printed in Appendix E
(line 50 of its listing) and the potential coefficients 6.17 and 1.57 of
(3.5)/(3.6).  This module ships exactly that model so the published runs can
be reproduced, beside the derived ``pera3``.  ``docs/models.md`` compares the
two and explains where the printed numbers come from.

M(q) has the structure of (3.1):
``[[m11 + m11s sin^2 q1, 0, m13 cos q1], [0, m22, 0], [m13 cos q1, 0, m33]]``.
Its five coefficients are not typed in: they are recovered from the exact
rational constants of Appendix E's Psi (``APPENDIX_E_PSI``) by
``M = (Psi Psi^T)^-1`` at q1 = 0 and q1 = pi/2, and round to the printed
(3.2) digits (tested).

The potential is (3.3) with the coefficients of (3.5):
``V = -6.17 cos q1 + 1.57 (cos q2 sin q1 sin q3 - cos q1 cos q3)``.  The printed
(3.5) has ``cos(q3)`` in place of ``sin(q3)`` in its first bracket term; (3.3),
(3.6) and Appendix E line 59 all agree on ``sin(q3)``, so (3.5) is a typo.
"""

import math

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from ._robot import AbstractRobot, DHRobot

#: Appendix E listing, line 50: psi = [a/sqrt(b sin^2 q1 + c), 0, 0; 0, p22, 0;
#: -a cos q1/sqrt(d - b cos^2 q1), 0, p33] with these exact MATLAB constants.
APPENDIX_E_PSI = {
    "a": 26843545600 * math.sqrt(5),
    "b": 1509102191936324763648.0,
    "c": 110317174072316078125.0,
    "d": 1619419366008640841773.0,
    "p22": 26843545600 * math.sqrt(7616037329846245771365) / 1523207465969249154273,
    "p33": 20 * math.sqrt(195) / 39,
}
#: (3.5)/(3.6) and Appendix E line 59: (m1/3 + m2) g L1 and m2 g L2 / 3, rounded to 3 digits.
PRINTED_POTENTIAL = {"v1": 6.17, "v2": 1.57}


def appendix_e_psi(q: Float[Array, " 3"]) -> Float[Array, "3 3"]:
    """Psi(q) exactly as the closed form of Appendix E (line 50)."""
    k = APPENDIX_E_PSI
    s, c = jnp.sin(q[0]), jnp.cos(q[0])
    z = jnp.zeros(())
    return jnp.array(
        [
            [k["a"] / jnp.sqrt(k["b"] * s**2 + k["c"]), z, z],
            [z, jnp.asarray(k["p22"]), z],
            [-k["a"] * c / jnp.sqrt(k["d"] - k["b"] * c**2), z, jnp.asarray(k["p33"])],
        ]
    )


def _coefficients_from_appendix_e() -> dict[str, float]:
    def M_at(q1: float) -> np.ndarray:
        P = np.asarray(appendix_e_psi(jnp.array([q1, 0.0, 0.0])))
        return np.linalg.inv(P @ P.T)

    M0, M90 = M_at(0.0), M_at(math.pi / 2)
    return {
        "m11": float(M0[0, 0]),
        "m11s": float(M90[0, 0] - M0[0, 0]),
        "m13": float(M0[0, 2]),
        "m22": float(M0[1, 1]),
        "m33": float(M0[2, 2]),
    }


class PrintedPera3(AbstractRobot):
    """The PERA-3 model as printed in thesis 000 ((3.1)-(3.6), (4.4), Appendix E).

    Kinematics (frames, end effector, Jacobians) come from the DH description
    ``kinematics``; M(q) and V(q) are the printed closed forms.
    """

    name: str = eqx.field(static=True)
    kinematics: DHRobot
    joint_limits: Float[Array, "3 2"]
    torque_limits: Float[Array, " 3"]
    m11: Float[Array, ""]
    m11s: Float[Array, ""]
    m13: Float[Array, ""]
    m22: Float[Array, ""]
    m33: Float[Array, ""]
    v1: Float[Array, ""]
    v2: Float[Array, ""]
    summary: str = eqx.field(static=True, default="")

    @property
    def kinematic_chain(self) -> AbstractRobot | None:
        return self.kinematics

    @property
    def joint_names(self):
        return self.kinematics.joint_names

    def link_frames(self, q):
        return self.kinematics.link_frames(q)

    def tool_frame(self, q):
        return self.kinematics.tool_frame(q)

    def mass_matrix(self, q):
        s, c = jnp.sin(q[0]), jnp.cos(q[0])
        z = jnp.zeros_like(s)
        a11 = self.m11 + self.m11s * s**2
        a13 = self.m13 * c
        return jnp.array(
            [[a11, z, a13], [z, self.m22 + z, z], [a13, z, self.m33 + z]],
        )

    def potential_energy(self, q):
        q1, q2, q3 = q[0], q[1], q[2]
        return -self.v1 * jnp.cos(q1) + self.v2 * (
            jnp.cos(q2) * jnp.sin(q1) * jnp.sin(q3) - jnp.cos(q1) * jnp.cos(q3)
        )


def printed_pera3(kinematics: DHRobot) -> PrintedPera3:
    """Build ``pera3-thesis`` on the kinematics of ``pera3``."""
    coeffs = _coefficients_from_appendix_e()
    return PrintedPera3(
        name="pera3-thesis",
        kinematics=kinematics,
        joint_limits=kinematics.joint_limits,
        torque_limits=kinematics.torque_limits,
        **{k: jnp.asarray(v) for k, v in coeffs.items()},
        **{k: jnp.asarray(v) for k, v in PRINTED_POTENTIAL.items()},
        summary="PERA 3 DoF, the thesis's printed numeric model (Appendix E Psi, eq 3.5/3.6)",
    )
