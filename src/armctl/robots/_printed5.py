"""``pera5-thesis``: the thesis's printed 5-DoF PERA model (000 Appendix G), shipped as data.

The 5-DoF simulation of 000 section 5.3.8 (Figures 5.34-5.36) ran on the model of
Appendix G, not on one derived from the description (``pera5``).  Appendix G prints
M(q) symbolically, in the masses m1, m2, m3 (upper arm, lower arm, hand; Table 3.2),
the lengths L1, L2 (Table 5.2) and the moments I_1 ... I_5, and then "with
substitution of parameters" to two digits; it prints dV/dq (v1 ... v5), not V.

This module evaluates the symbolic M(q) with the parameters below, and a closed-form
V(q) whose gradient is Appendix G's v1 ... v5 (tested).  Decisions (``docs/models.md``,
section 6):

* the moments are not printed one by one.  They are the cuboid moments (2.29) that
  Appendix E implies for PERA-3 (upper arm 0.09 m x 0.09 m: I1 about its width, I2
  about its length), the lower arm's box 0.28 m x 0.06 m for I3 and the hand's box
  0.20 m x 0.06 m for both I4 and I5.  With them every substituted constant of
  Appendix G rounds to its printed digits (``APPENDIX_G_SUBSTITUTED``, checked when
  the model is built): m44 = 0.033 needs I4 = I5, the hand counted twice;
* the symbolic m12 closes its bracket one term early (its last term
  L2 cos q2 cos^2 q3 sin q1 dangles on the next line); the substituted m12 has it
  inside, and so does this model;
* the substituted m11 prints 0.072 cos^2 q1 cos q2 sin q1 sin q3 where the symbolic
  term is 4 L1 L2 m3 cos q1 cos q2 sin q1 sin q3; the symbolic form is used;
* the substituted m14 = m24 / cos q2 ... = 6.9e-23 (5.2e20 cos q3 + 4.7e20) is the
  symbolic 2 L1 L2 m3 cos q3 + 2 m3 L2^2 + I4 + I5 with its MATLAB scaling; the
  symbolic form is used.

The printed lower triangle equals the upper one (m21 = m12, ...), so M is built
symmetric from the upper triangle.  It is the frame-origin recipe of (2.28)-(2.30)
(point masses [0, m1, m2, m3, m3] at the origins of frames 1..5, column j of the
Jacobian on z_{j-1}), which is why it differs from ``pera5``'s M.
"""

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from ..errors import DescriptionError
from ._robot import AbstractRobot, DHRobot

#: Table 3.2: upper arm, lower arm, hand (kg) and Table 5.2 link lengths (m).
MASSES = (2.9, 0.8, 0.2)
LENGTHS = (0.32, 0.28, 0.20)
#: Cross-sections (m) of the cuboid moments (2.29): not printed, the values Appendix E
#: implies for PERA-3 (docs/models.md section 4.4), and 0.06 m for the hand.
UPPER_ARM_WIDTH, LOWER_ARM_WIDTH, HAND_WIDTH = 0.09, 0.06, 0.06


def cuboid_moments() -> tuple[float, ...]:
    """I_1 ... I_5 (kg m^2): m (x^2 + y^2) / 12 of each link's box, (2.29)."""
    m1, m2, m3 = MASSES
    L1, L2, L3 = LENGTHS
    hand = m3 / 12 * (L3**2 + HAND_WIDTH**2)
    return (
        m1 / 12 * (L1**2 + UPPER_ARM_WIDTH**2),
        m1 / 12 * (2 * UPPER_ARM_WIDTH**2),
        m2 / 12 * (L2**2 + LOWER_ARM_WIDTH**2),
        hand,
        hand,
    )


#: Appendix G, "substitution of parameters yields": constant, printed value, digits.
APPENDIX_G_SUBSTITUTED = {
    "m11 constant: I1+..+I5 + L1^2 (m1 + m2 + 2 m3) + 2 L2^2 m3": (0.49, 2),
    "m11 cos^2 q1: L1^2 (m1 + m2 + 2 m3)": (0.42, 2),
    "m11 cos q3: 4 L1 L2 m3": (0.072, 3),
    "m11 cos^2 q2: 2 L2^2 m3": (0.031, 3),
    "m11 cos q1 cos q2 cos q3 sin q1 sin q3: 4 L2^2 m3": (0.063, 3),
    "m12 factor: 2 L2 m3 * 0.04": (4.5e-3, 4),
    "m13 cos q1: I3 + I4 + I5 + 2 L2^2 m3": (0.038, 3),
    "m13 cos q2 sin q1 sin q3: 2 L1 L2 m3": (0.036, 3),
    "m22 constant: I2+..+I5 + L1^2 (m1 + m2 + 2 m3)": (0.43, 2),
    "m33 constant: I3 + I4 + I5": (6.9e-3, 4),
    "m44: 2 m3 L2^2 + I4 + I5": (0.033, 3),
    "m45 = m55: I5": (7.3e-4, 5),
}


def substituted_constants(m, L, I) -> dict[str, float]:
    """The constants of ``APPENDIX_G_SUBSTITUTED`` from masses, lengths and moments."""
    m1, m2, m3 = m
    L1, L2 = L[0], L[1]
    return dict(
        zip(
            APPENDIX_G_SUBSTITUTED,
            (
                sum(I) + L1**2 * (m1 + m2 + 2 * m3) + 2 * L2**2 * m3,
                L1**2 * (m1 + m2 + 2 * m3),
                4 * L1 * L2 * m3,
                2 * L2**2 * m3,
                4 * L2**2 * m3,
                2 * L2 * m3 * 0.04,
                I[2] + I[3] + I[4] + 2 * L2**2 * m3,
                2 * L1 * L2 * m3,
                sum(I[1:]) + L1**2 * (m1 + m2 + 2 * m3),
                I[2] + I[3] + I[4],
                2 * m3 * L2**2 + I[3] + I[4],
                I[4],
            ),
            strict=True,
        )
    )


class PrintedPera5(AbstractRobot):
    """The PERA-5 model as printed in thesis 000 Appendix G.

    Kinematics (frames, end effector, Jacobians) come from the DH description
    ``kinematics`` (``pera5``, Table 5.2); M(q) (kg m^2) is Appendix G's symbolic form,
    V(q) (J) the potential whose gradient is Appendix G's v1 ... v5.
    """

    name: str = eqx.field(static=True)
    kinematics: DHRobot
    joint_limits: Float[Array, "5 2"]
    torque_limits: Float[Array, " 5"]
    mass: Float[Array, " 3"]  # m1, m2, m3 (kg): upper arm, lower arm, hand
    length: Float[Array, " 3"]  # L1, L2, L3 (m)
    moment: Float[Array, " 5"]  # I_1 ... I_5 (kg m^2)
    g: Float[Array, ""]  # m/s^2
    summary: str = eqx.field(static=True, default="")

    @property
    def kinematic_chain(self) -> AbstractRobot | None:
        return self.kinematics

    def __check_init__(self):
        shapes = {"mass": (3,), "length": (3,), "moment": (5,), "joint_limits": (5, 2)}
        for key, want in shapes.items():
            if tuple(getattr(self, key).shape) != want:
                raise DescriptionError(
                    f"robot '{self.name}': '{key}' has shape "
                    f"{tuple(getattr(self, key).shape)}, expected {want}"
                )
        if self.kinematics.n != 5:
            raise DescriptionError(f"robot '{self.name}': kinematics must have 5 joints")

    @property
    def joint_names(self):
        return self.kinematics.joint_names

    def link_frames(self, q):
        return self.kinematics.link_frames(q)

    def tool_frame(self, q):
        return self.kinematics.tool_frame(q)

    def mass_matrix(self, q):
        """Appendix G's m_ij (i <= j; m34 = m35 = 0), mirrored: M = M^T by construction."""
        m3 = self.mass[2]
        L1, L2 = self.length[0], self.length[1]
        mL1 = self.mass[0] + self.mass[1] + 2 * m3  # on the lever L1: m1, m2 and the hand twice
        I1, I2, I3, I4, I5 = (self.moment[i] for i in range(5))
        s1, s2, s3 = jnp.sin(q[0]), jnp.sin(q[1]), jnp.sin(q[2])
        c1, c2, c3 = jnp.cos(q[0]), jnp.cos(q[1]), jnp.cos(q[2])
        a = 2 * L2**2 * m3  # the hand at the wrist, on the lever L2, counted twice
        b = 4 * L1 * L2 * m3
        m11 = (
            I1 + I2 + I3 + I4 + I5 + L1**2 * mL1 * (1 - c1**2) + a
            - a * c2**2 + b * c3
            + a * c1**2 * c2**2 - a * c1**2 * c3**2 + a * c2**2 * c3**2
            - a * c1**2 * c2**2 * c3**2 - b * c1**2 * c3
            + 2 * a * c1 * c2 * c3 * s1 * s3 + b * c1 * c2 * s1 * s3
        )  # fmt: skip
        bracket = L1 * c1 * s3 - L2 * c2 * s1 + L2 * c1 * c3 * s3 + L2 * c2 * c3**2 * s1
        m12 = -2 * L2 * m3 * s2 * bracket
        m13 = (
            (I3 + I4 + I5 + a) * c1 - a * c1 * c3**2
            + b / 2 * c2 * s1 * s3 + a * c2 * c3 * s1 * s3
        )  # fmt: skip
        k = a + b / 2 * c3 + I4 + I5
        m22 = I2 + I3 + I4 + I5 + L1**2 * mL1 + a * c2**2 + a * c3**2 + b * c3 - a * c2**2 * c3**2
        m23 = -2 * L2 * m3 * s2 * s3 * (L1 + L2 * c3)
        m33 = I3 + I4 + I5 + a * s3**2
        z = jnp.zeros_like(s1)
        m44 = a + I4 + I5 + z
        i5 = I5 + z
        return jnp.array(
            [
                [m11, m12, m13, s1 * s2 * k, I5 * s1 * s2],
                [m12, m22, m23, c2 * k, I5 * c2],
                [m13, m23, m33, z, z],
                [s1 * s2 * k, c2 * k, z, m44, i5],
                [I5 * s1 * s2, I5 * c2, z, i5, i5],
            ]
        )

    def potential_energy(self, q):
        """V = g [-(m1/3 + m2 + m3) L1 c1 + (m2/3 + m3) L2 X + m3 L3/3 H] (J).

        X = -c3 c1 + s3 c2 s1 and H = c5 (c4 X + s4 Y) - s5 s1 s2 (Y = dX/dq3) are the
        vertical components of the lower arm's and the hand's directions; the CoMs sit
        at a third of each link (2.33).  Its gradient is Appendix G's v1 ... v5.
        """
        m1, m2, m3 = (self.mass[i] for i in range(3))
        L1, L2, L3 = (self.length[i] for i in range(3))
        s1, s2, s3, s4, s5 = (jnp.sin(q[i]) for i in range(5))
        c1, c2, c3, c4, c5 = (jnp.cos(q[i]) for i in range(5))
        X = -c3 * c1 + s3 * c2 * s1
        Y = s3 * c1 + c3 * c2 * s1
        H = c5 * (c4 * X + s4 * Y) - s5 * s1 * s2
        return self.g * (-(m1 / 3 + m2 + m3) * L1 * c1 + (m2 / 3 + m3) * L2 * X + m3 * L3 / 3 * H)


def _lengths_of(kinematics: DHRobot) -> tuple[float, float, float]:
    """L1, L2, L3 as Table 5.2 places them in the description: -d_2, a_3 (row 4), tool x."""
    dh, tool = np.asarray(kinematics.dh), np.asarray(kinematics.tool)
    return float(-dh[1, 2]), float(dh[3, 1]), float(np.linalg.norm(tool[:3, 3]))


def printed_pera5(kinematics: DHRobot) -> PrintedPera5:
    """Build ``pera5-thesis`` on the kinematics of ``pera5``, refusing parameters that do
    not reproduce Appendix G's substituted constants or the description's link lengths."""
    moments = cuboid_moments()
    got = substituted_constants(MASSES, LENGTHS, moments)
    for key, (printed, digits) in APPENDIX_G_SUBSTITUTED.items():
        if round(got[key], digits) != printed:
            raise DescriptionError(
                f"pera5-thesis: {key} = {got[key]:.6g} does not round to Appendix G's {printed}"
            )
    if not np.allclose(_lengths_of(kinematics), LENGTHS, rtol=0, atol=1e-12):
        raise DescriptionError(
            f"pera5-thesis: the kinematics' link lengths {_lengths_of(kinematics)} are not "
            f"Table 5.2's {LENGTHS}"
        )
    gravity = np.asarray(kinematics.gravity)
    if not (gravity[0] == gravity[1] == 0 and gravity[2] < 0):
        raise DescriptionError("pera5-thesis: Appendix G's V needs gravity along -z")
    robot = PrintedPera5(
        name="pera5-thesis",
        kinematics=kinematics,
        joint_limits=kinematics.joint_limits,
        torque_limits=kinematics.torque_limits,
        mass=jnp.asarray(MASSES),
        length=jnp.asarray(LENGTHS),
        moment=jnp.asarray(moments),
        g=jnp.asarray(float(np.linalg.norm(gravity))),
        summary="PERA 5 DoF, the thesis's printed model (Appendix G M(q) and dV/dq)",
    )
    # M must be positive definite for Psi = chol(M^-1) (2.20).  Its smallest eigenvalue
    # hardly depends on q (7.08e-4 kg m^2 at q = 0 and over random states, tested), so
    # one configuration catches parameters that break it.
    if np.linalg.eigvalsh(np.asarray(robot.mass_matrix(jnp.zeros(5))))[0] <= 0:
        raise DescriptionError("pera5-thesis: M(0) is not positive definite")
    return robot
