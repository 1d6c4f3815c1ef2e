"""The PERA's sensors: motor encoders (Table 3.7) and the wrist force sensors (3.7.1).

All functions are pure and work under ``jit``/``vmap``; randomness (start-up offsets,
noise) comes only from ``jax.random`` keys passed in explicitly.

Encoders (section 3.7.2, L0876-L0889).  Each motor has an incremental encoder; Table 3.7
gives the conversion from encoder counts to the angle of the joint or, for a differential
drive, of the motor's final (bevel) gear, in degrees per count.  The joint angles follow
from the gear angles by (3.7): ``q_out1 = (phi_1 + phi_2) / 2``, ``q_out2 = (phi_1 - phi_2) / 2``.
A reading is ``round(phi / r)`` with ``r`` the signed resolution (W2's is negative), so the
error of each gear angle is at most half a count and a joint angle of a differential drive,
the mean of two gear angles, errs by at most ``(|r_1| + |r_2|) / 4``.

Start-up offset.  "Every time the PERA is activated, the encoders are recalibrated ...
the determination of this offset is not perfect and returns a different value every time"
(L0887-L0889); the thesis does not quantify it.  armctl models the error of the calibrated
zero as a joint-space offset drawn once per start-up, uniform in ``[-band, band]``.  The
default band is one least-significant bit of the joint's absolute Hall angle sensor
(L0874): 0.352 deg for the elbow (10-bit AS5040), 0.088 deg elsewhere (12-bit AS5145), i.e.
the assumption that the zero is found to within the absolute sensor's resolution.  This is
an assumption; pass a wider ``band`` to reproduce the drawing problems of section 5.3.5.

Noise.  Optional Gaussian noise with standard deviation ``noise`` in counts is added to the
gear angle before quantisation (count jitter).  The thesis reports no encoder noise;
the default is zero.

Velocity.  The PERA measures positions only; the original PD controller (Table 3.8) uses
the backward difference ``(q_k - q_{k-1}) / T_s`` (:func:`backward_difference`).
"""

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float, PRNGKeyArray

from ..errors import DescriptionError, InputError
from ._actuation import ActuationChain
from ._pera_chain import pera_chain

__all__ = [
    "Encoders",
    "pera_encoders",
    "startup_offset",
    "default_offset_band",
    "backward_difference",
    "WristForceSensors",
    "TABLE_3_7_DEG_PER_COUNT",
    "HALL_LSB_DEG",
    "DEFAULT_OFFSET_BAND_DEG",
]


def _f(x):
    return jnp.asarray(x, dtype=float)


#: Table 3.7 (L0878-L0883): degrees of joint (or final gear) per encoder count, per motor.
#: "4.54/4.38e-4" is E1/E2 and "2.43/-2.72e-3" is W1/W2 (the W and G rows carry no
#: joint label in the text; Table B.1 puts W1/W2 on q4/q5).
TABLE_3_7_DEG_PER_COUNT = {
    "S1": 6.45e-4,
    "S2": 6.45e-4,
    "S3": 9.45e-4,
    "E1": 4.54e-4,
    "E2": 4.38e-4,
    "W1": 2.43e-3,
    "W2": -2.72e-3,
    "G": 6.00e-4,
}

#: One LSB of the Hall angle sensors (L0874): 12-bit AS5145 and 10-bit AS5040 (elbow).
HALL_LSB_DEG = {"AS5145": 360.0 / 4096, "AS5040": 360.0 / 1024}

#: Default half-width of the start-up offset per joint, degrees (one Hall LSB; an assumption).
DEFAULT_OFFSET_BAND_DEG = {
    "R_S": HALL_LSB_DEG["AS5145"],
    "P_S": HALL_LSB_DEG["AS5145"],
    "Y_S": HALL_LSB_DEG["AS5145"],
    "P_E": HALL_LSB_DEG["AS5040"],
    "Y_E": HALL_LSB_DEG["AS5040"],
    "P_W": HALL_LSB_DEG["AS5145"],
    "Y_W": HALL_LSB_DEG["AS5145"],
    "gripper": HALL_LSB_DEG["AS5145"],
}


class Encoders(eqx.Module):
    """Motor encoders of an actuation chain: joint angles [rad] <-> counts per motor.

    ``resolution`` is rad per count per motor (signed), in the chain's motor order.
    """

    chain: ActuationChain
    resolution: Float[Array, " n_motors"] = eqx.field(converter=_f)

    def __check_init__(self):
        if self.resolution.shape != (len(self.chain.motors),):
            raise DescriptionError(
                f"encoders: need one resolution per motor {self.chain.motor_names}"
            )
        if not isinstance(self.resolution, jax.core.Tracer) and bool(jnp.any(self.resolution == 0)):
            raise DescriptionError("encoders: a resolution of zero counts nothing")

    @property
    def joints(self) -> tuple[str, ...]:
        return self.chain.joints

    def _q(self, q):
        q = _f(q)
        if q.shape[-1:] != (len(self.joints),):
            raise InputError(f"encoders: expected {len(self.joints)} joint angles {self.joints}")
        return q

    def gear_angles(self, q):
        """Final-gear angle per motor [rad] for joint angles ``q`` (inverse of 3.7)."""
        return self._q(q) @ self.chain.angle_map.T

    def joint_angles_from_gears(self, phi):
        """Joint angles from gear angles (3.7)."""
        return _f(phi) @ np.linalg.inv(self.chain.angle_map).T

    def counts(
        self,
        q,
        offset=None,
        *,
        noise: float = 0.0,
        key: PRNGKeyArray | None = None,
    ) -> Float[Array, " n_motors"]:
        """The encoder readings (integer-valued floats) for true joint angles ``q``.

        ``offset`` (joint space, rad) is the start-up calibration error: the encoders
        read ``q + offset``.  ``noise`` is a standard deviation in counts and needs ``key``.
        """
        q = self._q(q)
        if offset is not None:
            q = q + _f(offset)
        raw = self.gear_angles(q) / self.resolution
        if noise:
            if key is None:
                raise InputError("encoders: noise needs a jax.random key")
            raw = raw + noise * jax.random.normal(key, raw.shape)
        return jnp.round(raw)

    def angles(self, counts) -> Float[Array, " n_joints"]:
        """Joint angles [rad] the controller sees for encoder readings ``counts``."""
        return self.joint_angles_from_gears(_f(counts) * self.resolution)

    def measure(self, q, offset=None, *, noise: float = 0.0, key=None):
        """Quantised joint angles: ``angles(counts(q, offset, ...))``."""
        return self.angles(self.counts(q, offset, noise=noise, key=key))

    def quantisation_bound(self) -> Float[Array, " n_joints"]:
        """Largest quantisation error per joint angle, rad: half a count, mixed by (3.7)."""
        return 0.5 * jnp.abs(np.linalg.inv(self.chain.angle_map)) @ jnp.abs(self.resolution)


def pera_encoders(chain: ActuationChain | None = None) -> Encoders:
    """The PERA's encoders with the resolutions of Table 3.7."""
    chain = pera_chain() if chain is None else chain
    try:
        deg = [TABLE_3_7_DEG_PER_COUNT[m] for m in chain.motor_names]
    except KeyError as e:
        raise DescriptionError(f"encoders: Table 3.7 has no motor {e.args[0]}") from None
    return Encoders(chain, np.deg2rad(np.asarray(deg)))


def default_offset_band(joints) -> Float[Array, " n"]:
    """The default start-up offset half-width per joint, rad (see the module docstring)."""
    return jnp.asarray([math.radians(DEFAULT_OFFSET_BAND_DEG.get(j, 0.0)) for j in joints])


def startup_offset(key: PRNGKeyArray, band) -> Float[Array, " n"]:
    """One start-up's calibration error per joint: uniform in ``[-band, band]`` (rad).

    Draw it once per (simulated) power-up with a fresh key; ``band`` is per joint, e.g.
    ``default_offset_band(chain.joints)``.
    """
    band = _f(band)
    return jax.random.uniform(key, band.shape, minval=-1.0, maxval=1.0) * band


def backward_difference(q, q_prev, dt) -> Float[Array, " n"]:
    """Velocity estimate ``(q_k - q_{k-1}) / T_s`` of the original PD controller."""
    return (_f(q) - _f(q_prev)) / dt


class WristForceSensors(eqx.Module):
    """The two wrist force sensors of section 3.7.1, in counts.

    Model (assumptions; the thesis gives no calibration): each sensor reads the torque
    transmitted by the compliant element on the load side of its wrist DoF, linearly,
    "the deformation ... is proportional to the load force" (L0858)::

        counts = round(bias + gain @ tau + drift * t + noise),  clipped to ``range``

    ``tau`` = (P_W, Y_W) element torques in N m: the output torque of the wrist drive on
    that DoF, which in a quasi-static state equals the gravity load plus the external
    (canvas) load, the sum (3.15) describes.  ``gain`` is a 2x2 matrix (counts per N m) so
    a sensor can also see the other DoF; the default is ``diag(1000, 1000)``, chosen so that
    a marker pressing a few newtons on the 0.2 m hand (about 0.5 N m) moves a reading by
    hundreds of counts, the scale of the thresholds (5.30)-(5.32).  ``bias`` is the reading
    at zero load, ``drift`` a slow change in counts per second (the time-dependent
    thresholds (5.30) suggest one), ``noise`` a standard deviation in counts.  ``range`` is
    the saturation (``None``: none).  The gripper's sensor saturates at [0, 200] (3.16);
    the wrist's range is unknown.
    """

    gain: Float[Array, "2 2"] = eqx.field(converter=_f, default=((1000.0, 0.0), (0.0, 1000.0)))
    bias: Float[Array, " 2"] = eqx.field(converter=_f, default=(0.0, 0.0))
    drift: Float[Array, " 2"] = eqx.field(converter=_f, default=(0.0, 0.0))
    noise: float = eqx.field(static=True, default=0.0)
    range: tuple[float, float] | None = eqx.field(static=True, default=None)

    def __check_init__(self):
        if self.gain.shape != (2, 2):
            raise DescriptionError("wrist force sensors: gain must be a 2x2 matrix")
        for name in ("bias", "drift"):
            if getattr(self, name).shape != (2,):
                raise DescriptionError(f"wrist force sensors: {name} must have 2 values")
        if self.noise < 0:
            raise DescriptionError("wrist force sensors: noise must be non-negative")
        if self.range is not None and not self.range[0] < self.range[1]:
            raise DescriptionError("wrist force sensors: range must be (low, high) with low < high")

    def counts(self, tau, t=0.0, *, key: PRNGKeyArray | None = None):
        """Readings (integer-valued floats) for element torques ``tau`` = (P_W, Y_W) at time t."""
        tau = _f(tau)
        raw = self.bias + tau @ self.gain.T + self.drift * t
        if self.noise:
            if key is None:
                raise InputError("wrist force sensors: noise needs a jax.random key")
            raw = raw + self.noise * jax.random.normal(key, raw.shape)
        if self.range is not None:
            raw = jnp.clip(raw, *self.range)
        return jnp.round(raw)

    def torque(self, counts, t=0.0):
        """The element torques [N m] a reading stands for (inverse map, no saturation)."""
        return jnp.linalg.solve(self.gain, (_f(counts) - self.bias - self.drift * t).T).T
