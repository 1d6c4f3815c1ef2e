"""The PERA's actuation chain: joint torque -> motor current -> board counts, and back.

Thesis 000 section 3.6 (eqs 3.7-3.14, Tables 3.4-3.6) and section 5.3.8 (eqs 5.36-5.39).
Every number below is data from the thesis, quoted with its line (``L0822`` is line 822 of
``/work/shared/seeds/000_*.txt``); every derived quantity (torque limits, the effective
``k_d`` of Table 3.5) is computed from the chain and checked against the thesis in
``tests/hardware/test_actuation.py``.

The chain, per drive::

    joint torques tau  --(3.7) differential / direct-->  output torque per motor T
    T  --(3.10) I = 1e6 T / (G_r eta k_m)-->  motor current I [mA]
    I  --(3.13) quadratic amplifier or (5.36) linear-->  board command c [counts]
    c  --(3.11)/(3.12) saturation-->  +-28000 (gripper) or +-16000 (all others)

``k_d`` of (3.10) is not a parameter here: it is what the drive mixing (3.7) gives for a
torque on one output of a differential drive with the other output unloaded, and
:func:`effective_kd` recovers Table 3.5 from it.

Negative currents.  The thesis fits each amplifier with a quadratic on the positive side
and computes the torque limits (3.14) from the +16000-count end only; it never says how a
negative current is commanded.  ``negative="symmetric"`` (the default) makes the command
map odd, ``c(-I) = -c(I)``, so the limits are symmetric as (3.14) states; ``"literal"``
evaluates the printed polynomial for every current, which gives the asymmetric limits
listed in ``docs/hardware.md``.  See :class:`QuadraticAmplifier`.
"""

from typing import Literal

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from .._types import as_float
from ..errors import DescriptionError, InputError, unknown

__all__ = [
    "AbstractAmplifier",
    "QuadraticAmplifier",
    "LinearAmplifier",
    "Motor",
    "Drive",
    "ActuationChain",
    "current_from_torque",
    "effective_kd",
    "JOINT_ALIASES",
]

Negative = Literal["symmetric", "literal"]


def _concrete(*xs) -> bool:
    import jax

    return not any(isinstance(x, jax.core.Tracer) for x in xs)


def current_from_torque(torque, gear_ratio, efficiency, torque_constant, kd):
    """Eq (3.10) as printed: motor current [mA] for a joint torque [N m].

    ``u_current = 1000 * 1000 * u_torque / (G_r * eta * k_m * k_d)`` with ``k_m`` in
    mN m / A (L0807).  The chain uses the same formula per motor with the drive mixing
    in place of ``k_d`` (see :meth:`Motor.current`).
    """
    return 1000.0 * 1000.0 * torque / (gear_ratio * efficiency * torque_constant * kd)


# ----------------------------------------------------------------------------- amplifiers


class AbstractAmplifier(eqx.Module):
    """A board channel: motor current [mA] <-> command [counts], saturated at +-``limit``."""

    limit: eqx.AbstractVar[Float[Array, ""]]

    def counts(self, current):
        """The command [counts] that asks for ``current`` [mA] (not saturated)."""
        raise NotImplementedError

    def current(self, counts):
        """The current [mA] a command gives (the inverse of :meth:`counts`)."""
        raise NotImplementedError

    def saturate(self, counts):
        """Eq (3.11)/(3.12): clip a command to ``[-limit, limit]``."""
        return jnp.clip(counts, -self.limit, self.limit)

    def current_range(self) -> tuple[Float[Array, ""], Float[Array, ""]]:
        """(lowest, highest) current reachable inside the count limits, mA."""
        return self.current(-self.limit), self.current(self.limit)


class QuadraticAmplifier(AbstractAmplifier):
    """Eq (3.13): ``c = a2 I^2 + a1 I + a0`` (I in mA), fitted on positive currents.

    ``negative="literal"`` uses the polynomial for every current.  Its inverse is the root
    on the rising branch ``I < -a1 / (2 a2)``; the fits rise past the count limit
    (the peak is checked at construction), so the map is one-to-one inside the limits.

    ``negative="symmetric"`` (default) makes the map odd, ``c(I) = sign(I) p(|I|)``:

    * ``a0 > 0`` (S1/S2, E1/E2, G): ``c`` jumps from ``-a0`` to ``+a0`` at ``I = 0``, i.e. the
      intercept is read as an amplifier dead band that the command steps over; the inverse
      maps ``|c| < a0`` to zero current.
    * ``a0 < 0`` (S3: -545.36): ``p(|I|)`` is negative for ``|I| < 9.56`` mA, so the odd
      extension would command small positive currents with negative counts and would not
      be one-to-one.  Below the tangent point ``I_t = sqrt(a0 / a2)`` (105.9 mA for S3,
      5003 counts) the map is the tangent line from the origin, ``c = p'(I_t) I``, which
      joins the polynomial with the same slope.  At and above ``I_t`` it is (3.13) as printed,
      so the +-16000-count limits, and with them (3.14), are unchanged.

    Both maps are strictly increasing, so ``current(counts(I)) == I`` for every current
    inside the count limits (``I = 0`` and the dead band give 0).
    """

    a2: Float[Array, ""] = eqx.field(converter=as_float)
    a1: Float[Array, ""] = eqx.field(converter=as_float)
    a0: Float[Array, ""] = eqx.field(converter=as_float)
    limit: Float[Array, ""] = eqx.field(converter=as_float)
    negative: Negative = eqx.field(static=True, default="symmetric")

    def __check_init__(self):
        if self.negative not in ("symmetric", "literal"):
            raise InputError(
                f"amplifier: negative must be 'symmetric' or 'literal', not '{self.negative}'"
            )
        if _concrete(self.a2, self.a1, self.a0, self.limit):
            if not float(self.a1) > 0:
                raise DescriptionError("amplifier: the linear coefficient a1 must be positive")
            if float(self.a2) < 0 and not self.peak_counts() > float(self.limit):
                raise DescriptionError(
                    f"amplifier: the polynomial peaks at {float(self.peak_counts()):.0f} counts, "
                    f"inside the count limit {float(self.limit):.0f}; it has no inverse there"
                )

    def peak_counts(self):
        """The polynomial's maximum (``inf`` when ``a2 >= 0``)."""
        return jnp.where(
            self.a2 < 0, self.a0 - self.a1**2 / (4.0 * jnp.minimum(self.a2, -1e-300)), jnp.inf
        )

    def polynomial(self, current):
        """``p(I) = a2 I^2 + a1 I + a0`` exactly as printed in (3.13)."""
        return (self.a2 * current + self.a1) * current + self.a0

    def _inverse_polynomial(self, counts):
        """The root of ``p(I) = counts`` on the rising branch (numerically stable form).

        Commands above the polynomial's peak (only reachable without saturation) give the
        peak current.
        """
        d = jnp.minimum(counts, self.peak_counts()) - self.a0
        disc = jnp.maximum(self.a1**2 + 4.0 * self.a2 * d, 0.0)
        return 2.0 * d / (self.a1 + jnp.sqrt(disc))

    def tangent_point(self):
        """(I_t, c_t, slope) of the origin tangent used when ``a0 < 0``; I_t = 0 otherwise."""
        a0_neg = jnp.minimum(self.a0, 0.0)
        safe_a2 = jnp.where(self.a2 < 0, self.a2, -1.0)
        I_t = jnp.where(self.a0 < 0, jnp.sqrt(a0_neg / safe_a2), 0.0)
        slope = self.a1 + 2.0 * self.a2 * I_t
        return I_t, slope * I_t, slope

    def peak_current(self):
        """Where the polynomial peaks (``inf`` when ``a2 >= 0``); beyond it the command is held."""
        return jnp.where(self.a2 < 0, -self.a1 / (2.0 * jnp.minimum(self.a2, -1e-300)), jnp.inf)

    def counts(self, current):
        current = jnp.minimum(as_float(current), self.peak_current())
        if self.negative == "literal":
            return self.polynomial(current)
        current = jnp.clip(current, -self.peak_current(), self.peak_current())
        mag = jnp.abs(current)
        I_t, _, slope = self.tangent_point()
        on_poly = jnp.sign(current) * self.polynomial(mag)
        return jnp.where(mag >= I_t, on_poly, slope * current)

    def current(self, counts):
        counts = as_float(counts)
        if self.negative == "literal":
            return self._inverse_polynomial(counts)
        mag = jnp.abs(counts)
        I_t, c_t, slope = self.tangent_point()
        # dead band |c| < a0 (a0 > 0) gives zero current
        on_poly = jnp.sign(counts) * jnp.maximum(self._inverse_polynomial(mag), 0.0)
        on_tangent = counts / slope
        return jnp.where((self.a0 < 0) & (mag < c_t), on_tangent, on_poly)


class LinearAmplifier(AbstractAmplifier):
    """Eq (5.36): ``c = gain * I`` (the wrist, ``gain`` = 70.5 counts / mA, L1749)."""

    gain: Float[Array, ""] = eqx.field(converter=as_float)
    limit: Float[Array, ""] = eqx.field(converter=as_float)

    def __check_init__(self):
        if _concrete(self.gain) and not float(self.gain) > 0:
            raise DescriptionError("amplifier: the gain must be positive")

    def counts(self, current):
        return self.gain * as_float(current)

    def current(self, counts):
        return as_float(counts) / self.gain


# ----------------------------------------------------------------------------- motors


class Motor(eqx.Module):
    """One DC motor with its gearbox and board channel.

    ``torque_constant`` k_m [mN m / A], ``gear_ratio`` G_r (total, motor to output) and
    ``efficiency`` eta of the gearing, ``nominal_voltage`` [V] (NaN where the thesis does
    not give it), the board channel's amplifier, and the board/channel of Table 3.4.
    The *output torque* T of a motor is the torque at the output of its gearing (for a
    differential drive, on the motor's bevel gear of Figure 3.6).
    """

    name: str = eqx.field(static=True)
    torque_constant: Float[Array, ""] = eqx.field(converter=as_float)
    gear_ratio: Float[Array, ""] = eqx.field(converter=as_float)
    efficiency: Float[Array, ""] = eqx.field(converter=as_float)
    amplifier: AbstractAmplifier
    nominal_voltage: Float[Array, ""] = eqx.field(converter=as_float, default=float("nan"))
    board: int = eqx.field(static=True, default=0)
    channel: int = eqx.field(static=True, default=0)
    source: str = eqx.field(static=True, default="")

    def __check_init__(self):
        if _concrete(self.torque_constant, self.gear_ratio, self.efficiency):
            if not (float(self.torque_constant) > 0 and float(self.gear_ratio) > 0):
                raise DescriptionError(f"motor {self.name}: k_m and G_r must be positive")
            if not 0 < float(self.efficiency) <= 1:
                raise DescriptionError(f"motor {self.name}: efficiency must be in (0, 1]")

    @property
    def torque_per_current(self):
        """Output torque per motor current, N m / mA: ``G_r eta k_m / 1e6`` (3.10 inverted)."""
        return self.gear_ratio * self.efficiency * self.torque_constant / 1e6

    def current(self, output_torque):
        """Eq (3.10) with ``k_d = 1``: current [mA] for an output torque [N m]."""
        return current_from_torque(
            output_torque, self.gear_ratio, self.efficiency, self.torque_constant, 1.0
        )

    def output_torque(self, current):
        """The output torque [N m] a current [mA] gives (eta applied as in 3.10)."""
        return current * self.torque_per_current

    def output_torque_range(self):
        """(lowest, highest) output torque inside the count limits, N m."""
        lo, hi = self.amplifier.current_range()
        return self.output_torque(lo), self.output_torque(hi)


# ----------------------------------------------------------------------------- drives

_DIFF_TORQUE = np.array([[0.5, 0.5], [0.5, -0.5]])  # T_motor = . @ (tau_out1, tau_out2)
_DIFF_ANGLE = np.array([[1.0, 1.0], [1.0, -1.0]])  # phi_motor = . @ (phi_out1, phi_out2)


class Drive(eqx.Module):
    """Motors driving joints: ``"direct"`` (one motor, one joint) or ``"differential"``.

    Differential, eq (3.7) (L0729-L0738)::

        phi_out1 = (phi_m1 + phi_m2) / 2      T_out1 = T_m1 + T_m2
        phi_out2 = (phi_m1 - phi_m2) / 2      T_out2 = T_m1 - T_m2

    so ``T_m1 = (T_out1 + T_out2) / 2``, ``T_m2 = (T_out1 - T_out2) / 2`` and
    ``phi_m1 = phi_out1 + phi_out2``, ``phi_m2 = phi_out1 - phi_out2``.  The map conserves
    power: ``T_out . phi_out' = T_m . phi_m'``.  ``joints`` lists (out1, out2): (R_S, P_S) for
    the shoulder, (P_E, Y_E) for the elbow, (P_W, Y_W) for the wrist (footnotes 1-2, L0750).
    """

    name: str = eqx.field(static=True)
    kind: Literal["direct", "differential"] = eqx.field(static=True)
    joints: tuple[str, ...] = eqx.field(static=True)
    motors: tuple[Motor, ...]

    def __check_init__(self):
        want = {"direct": 1, "differential": 2}.get(self.kind)
        if want is None:
            raise DescriptionError(f"drive {self.name}: kind must be 'direct' or 'differential'")
        if len(self.joints) != want or len(self.motors) != want:
            raise DescriptionError(
                f"drive {self.name}: a {self.kind} drive has {want} joint(s) and motor(s)"
            )

    @property
    def torque_map(self) -> np.ndarray:
        """Matrix A with ``T_motor = A @ tau_joint``."""
        return np.eye(1) if self.kind == "direct" else _DIFF_TORQUE

    @property
    def angle_map(self) -> np.ndarray:
        """Matrix B with ``phi_motor = B @ q_joint`` (``A.T @ B = I``: power balance)."""
        return np.eye(1) if self.kind == "direct" else _DIFF_ANGLE


def _block_diag(blocks) -> np.ndarray:
    n = sum(b.shape[0] for b in blocks)
    out = np.zeros((n, n))
    i = 0
    for b in blocks:
        k = b.shape[0]
        out[i : i + k, i : i + k] = b
        i += k
    return out


#: Readable armctl robot joint names -> the PERA's joint names (Table 3.1 / 3.4).
JOINT_ALIASES = {
    "shoulder_roll": "R_S",
    "shoulder_pitch": "P_S",
    "shoulder_yaw": "Y_S",
    "elbow_pitch": "P_E",
    "elbow_yaw": "Y_E",
    "wrist_pitch": "P_W",
    "wrist_yaw": "Y_W",
}


class ActuationChain(eqx.Module):
    """All drives of an arm; vectors are ordered as :attr:`joints` and :attr:`motors`.

    Joint-space vectors hold one torque (N m) or angle (rad) per joint of :attr:`joints`;
    motor-space vectors one value per motor of :attr:`motors` (in drive order).  Use
    :meth:`embed` / :meth:`select` to go between a model's joints (e.g. the 3-DoF
    ``shoulder_pitch, shoulder_yaw, elbow_pitch``) and the full arm.
    """

    drives: tuple[Drive, ...]

    def __check_init__(self):
        for kind, names in (("joint", self.joints), ("motor", self.motor_names)):
            if len(set(names)) != len(names):
                raise DescriptionError(f"actuation chain: duplicate {kind} names in {names}")

    # structure ---------------------------------------------------------------
    @property
    def joints(self) -> tuple[str, ...]:
        return tuple(j for d in self.drives for j in d.joints)

    @property
    def motors(self) -> tuple[Motor, ...]:
        return tuple(m for d in self.drives for m in d.motors)

    @property
    def motor_names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.motors)

    @property
    def torque_map(self) -> np.ndarray:
        """A with ``T_motor = A @ tau`` (block diagonal over the drives)."""
        return _block_diag([d.torque_map for d in self.drives])

    @property
    def angle_map(self) -> np.ndarray:
        """B with ``phi_motor = B @ q``."""
        return _block_diag([d.angle_map for d in self.drives])

    def joint_index(self, name: str) -> int:
        """Index of a joint by its PERA name (``P_S``) or armctl alias (``shoulder_pitch``)."""
        key = JOINT_ALIASES.get(name, name)
        if key not in self.joints:
            raise unknown("joint", name, list(self.joints) + list(JOINT_ALIASES))
        return self.joints.index(key)

    def motor_index(self, name: str) -> int:
        if name not in self.motor_names:
            raise unknown("motor", name, self.motor_names)
        return self.motor_names.index(name)

    def embed(self, values, names) -> Float[Array, " n_joints"]:
        """A full joint vector with ``values`` at ``names`` and zero elsewhere."""
        idx = [self.joint_index(n) for n in names]
        values = as_float(values)
        if values.shape != (len(idx),):
            raise InputError(f"actuation chain: expected {len(idx)} values for {list(names)}")
        return jnp.zeros(len(self.joints)).at[jnp.asarray(idx)].set(values)

    def select(self, full, names) -> Float[Array, " k"]:
        """The entries of a full joint vector at ``names``."""
        return as_float(full)[jnp.asarray([self.joint_index(n) for n in names])]

    def _check_joint_vec(self, x):
        x = as_float(x)
        if x.shape[-1:] != (len(self.joints),):
            raise InputError(
                f"actuation chain: expected {len(self.joints)} joint values {self.joints}, got shape {x.shape}"
            )
        return x

    def _check_motor_vec(self, x):
        x = as_float(x)
        if x.shape[-1:] != (len(self.motors),):
            raise InputError(
                f"actuation chain: expected {len(self.motors)} motor values {self.motor_names}, got shape {x.shape}"
            )
        return x

    def _per_motor(self, fn, x):
        return jnp.stack([fn(m, x[..., i]) for i, m in enumerate(self.motors)], axis=-1)

    # torque <-> current ---------------------------------------------------------
    def motor_torque(self, tau):
        """Output torque per motor [N m] for joint torques ``tau`` (3.7-3.9)."""
        return self._check_joint_vec(tau) @ self.torque_map.T

    def joint_torque(self, motor_torque):
        """Joint torques from motor output torques (3.7): ``tau = A^-1 T``."""
        return self._check_motor_vec(motor_torque) @ np.linalg.inv(self.torque_map).T

    def motor_current(self, tau):
        """Motor currents [mA] for joint torques [N m]: (3.10) after the drive mixing."""
        T = self.motor_torque(tau)
        return self._per_motor(lambda m, t: m.current(t), T)

    def torque_from_current(self, current):
        """Joint torques [N m] from motor currents [mA]."""
        T = self._per_motor(lambda m, i: m.output_torque(i), self._check_motor_vec(current))
        return self.joint_torque(T)

    # current <-> counts ---------------------------------------------------------
    def counts_from_current(self, current):
        """Board commands [counts], not saturated, from motor currents [mA] (3.13, 5.36)."""
        return self._per_motor(lambda m, i: m.amplifier.counts(i), self._check_motor_vec(current))

    def current_from_counts(self, counts):
        """Motor currents [mA] from board commands [counts]."""
        return self._per_motor(lambda m, c: m.amplifier.current(c), self._check_motor_vec(counts))

    def saturate(self, counts):
        """Eq (3.11)/(3.12): clip every command to its board limit."""
        return self._per_motor(lambda m, c: m.amplifier.saturate(c), self._check_motor_vec(counts))

    @property
    def count_limits(self) -> Float[Array, " n_motors"]:
        return jnp.stack([m.amplifier.limit for m in self.motors])

    def counts(self, tau, saturate: bool = True):
        """Board commands for joint torques: the whole chain, saturated by default.

        Counts are real numbers; the board takes integers (``jnp.round`` them at the
        hardware boundary, 1 count is about 0.017 mA on S1/S2).
        """
        c = self.counts_from_current(self.motor_current(tau))
        return self.saturate(c) if saturate else c

    def torque_from_counts(self, counts):
        """Joint torques [N m] that board commands give (for logging, energy, simulation)."""
        return self.torque_from_current(self.current_from_counts(counts))

    # limits -----------------------------------------------------------------
    def current_limits(self):
        """(lowest, highest) current per motor inside the count limits, mA."""
        lo, hi = zip(*(m.amplifier.current_range() for m in self.motors))
        return jnp.stack(lo), jnp.stack(hi)

    def motor_torque_limits(self):
        """(lowest, highest) output torque per motor inside the count limits, N m."""
        lo, hi = zip(*(m.output_torque_range() for m in self.motors))
        return jnp.stack(lo), jnp.stack(hi)

    def torque_limits(self):
        """(lowest, highest) torque per joint with the other joints unloaded, N m.

        For a joint j, each motor m it drives (``A[m, j] != 0``) must stay inside its
        output-torque range; with the other output of a differential drive at zero torque
        this is a bound on tau_j alone.  This is how (3.14) and (5.39) are defined: (3.14)
        with R_S and Y_E unloaded, and (5.39)'s ``|u4 +- u5| <= 1.95`` is the per-motor bound
        ``2 T_max`` of the wrist drive.  With several joints of a drive loaded use
        :meth:`within_limits`.
        """
        A = self.torque_map
        T_lo, T_hi = self.motor_torque_limits()
        lo, hi = [], []
        for j in range(A.shape[1]):
            up, down = [], []
            for m in np.flatnonzero(A[:, j]):
                a = float(A[m, j])
                up.append((T_hi[m] if a > 0 else T_lo[m]) / a)
                down.append((T_lo[m] if a > 0 else T_hi[m]) / a)
            hi.append(jnp.min(jnp.stack(up)))
            lo.append(jnp.max(jnp.stack(down)))
        return jnp.stack(lo), jnp.stack(hi)

    def within_limits(self, tau):
        """Whether every motor's command stays inside its count limit (no saturation)."""
        T_lo, T_hi = self.motor_torque_limits()
        T = self.motor_torque(tau)
        T_lo, T_hi = jnp.broadcast_to(T_lo, T.shape), jnp.broadcast_to(T_hi, T.shape)
        return jnp.all((T >= T_lo) & (T <= T_hi), axis=-1)


def effective_kd(chain: ActuationChain, joint: str, motor: str) -> float:
    """The ``k_d`` of (3.10) implied by the drive mixing: ``1 / A[motor, joint]``.

    A torque tau on ``joint`` alone gives motor ``motor`` the output torque
    ``A[m, j] tau``, i.e. the current (3.10) with ``k_d = 1 / A[m, j]``.  Table 3.5 is this
    number for the 3-DoF joints (tested against :data:`TABLE_3_5_KD`).
    """
    a = chain.torque_map[chain.motor_index(motor), chain.joint_index(joint)]
    if a == 0:
        raise InputError(f"motor {motor} does not drive joint {joint}")
    return 1.0 / float(a)
