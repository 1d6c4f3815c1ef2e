"""The safety layer between a controller and a backend.

Safety lives here, not in each controller:

* **Command saturation** in counts, (3.11)/(3.12): every command is clipped to its board
  limit; the onset of saturation on a motor is logged.
* **End stops** (Table 3.1): a joint more than ``end_stop_tolerance`` beyond its range
  triggers a *safe stop*: the controller is no longer called, and every joint is held at
  its reading (clipped into its range) by the hold law below.
* **Watchdog:** more than ``watchdog_misses`` missed deadlines within the last
  ``watchdog_window`` periods switch to *hold* (the same hold law, at the angles of that
  instant).  Both are latched: a person looks at the arm before it moves again.
* **Held joints:** joints outside the controlled set are held at their start-up angles by
  the original PD law (Table 3.8, velocity by backward difference); the gripper gets the
  constant command (4.43).  The hold law after a fault is the same PD on every joint,
  plus the model's gravity torque on the controlled joints when a robot model is given.

* **Sensor faults** (checked on every reading, before the controller runs):

  - ``"sensor_dropout"``: ``read()`` raised :class:`SensorDropout` or gave non-finite
    counts; the period uses the last good reading; ``dropout_limit`` (3) in a row latch
    *hold*.
  - ``"count_overflow"``: a count outside the board counter's range ``count_range``
    (signed 32 bit) -- a wrapped or corrupt counter: *safe stop*.
  - ``"encoder_jump"``: a joint moved more than ``max_speed`` times ``Ts`` in one period
    (30 rad/s: far above what the PERA's drives can do -- no-load motor speed over a gear
    ratio of 350-550 is of the order of 1-2 rad/s -- and above the simulated start-up
    transient of the circle from q = 0, 11 rad/s on the elbow): *safe stop*.
  - ``"frozen_encoder"``: a controlled joint's counts did not change for
    ``frozen_periods`` (100, 0.5 s at 200 Hz) while the torque commanded on it moved by more
    than ``frozen_torque`` (10 % of the joint's limit) -- the controller pushes and the
    joint does not answer: *hold*.

* **Controller faults:** ``"controller_nan"``: the controller returned a non-finite torque
  or state; nothing non-finite is ever written; *hold* at once.
* **Start-up:** the reading ``backend.start()`` returns is the first period's reading and
  the hold target, so it passes the sensor checks first (:meth:`SafetyLayer.check_start`):
  a non-finite count or joint angle, or a count outside ``count_range``, refuses to start
  (:class:`~armctl.errors.SafetyStop`; nothing is written).
* **Commands:** ``"command_nan"``: a non-finite count reached :meth:`SafetyLayer.saturate`
  (from any law, the hold law included): that motor gets ``SAFE_COUNTS`` (0 counts, no
  current beyond the amplifier's dead band) and the arm is *held*.  Every count written
  is finite and inside its board limit (3.11)/(3.12), so every applied torque is inside
  (3.14)/(5.39).

Every fault is a :class:`Fault` ``(t, kind, detail)`` in :attr:`SafetyLayer.faults`; kinds
are ``"saturation"``, ``"end_stop"``, ``"deadline_miss"``, ``"watchdog"``, and the sensor,
controller and command faults above.  ``"saturation"`` and ``"deadline_miss"`` are logged
and do not latch by themselves.
"""

import collections
import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np

from ..control import TABLE_3_8
from ..errors import SafetyStop
from ..robots import gravity_torque
from . import checks
from ._actuation import ActuationChain
from ._interface import JointMap, Reading, end_stops, fast_jit
from ._pera_chain import GRIPPER_HOLD_COUNTS
from ._period import RunningPeriod

#: The command that replaces a non-finite count, counts: no current beyond the dead band.
SAFE_COUNTS = 0.0


@dataclasses.dataclass(frozen=True)
class Fault:
    """One logged fault: time (s, the loop's clock), kind, and a readable detail."""

    t: float
    kind: str
    detail: str


def _raw_counts(chain, tau):
    return chain.counts(tau, saturate=False)


class SafetyLayer:
    """Turns a controller's model torques into safe board counts; watches sensors and timing."""

    def __init__(
        self,
        chain: ActuationChain,
        jmap: JointMap,
        *,
        rate: float = 200.0,
        robot=None,
        hold_gains: dict[str, tuple[float, float]] = TABLE_3_8,
        gripper_counts: float = GRIPPER_HOLD_COUNTS,
        end_stop_tolerance: float = math.radians(0.5),
        watchdog_misses: int = 5,
        watchdog_window: int = 20,
        dropout_limit: int = 3,
        count_range: float = 2.0**31 - 1,
        max_speed: float = 30.0,
        frozen_periods: int = 100,
        frozen_torque: float = 0.1,
    ):
        self.chain = chain
        self.jmap = jmap
        self.Ts = 1.0 / float(rate)
        nj = len(chain.joints)
        self.Kp = np.array([hold_gains.get(j, (0.0, 0.0))[0] for j in chain.joints])
        self.Kd = np.array([hold_gains.get(j, (0.0, 0.0))[1] for j in chain.joints])
        self.gripper = chain.joints.index("gripper") if "gripper" in chain.joints else None
        self.gripper_motor = chain.motor_names.index("G") if "G" in chain.motor_names else None
        self.gripper_counts = float(gripper_counts)
        self.stops = end_stops(chain)
        self.tol = float(end_stop_tolerance)
        self.watchdog_misses = int(watchdog_misses)
        self.misses: collections.deque[bool] = collections.deque(maxlen=int(watchdog_window))
        self.limits = np.asarray(chain.count_limits)
        self.controlled = np.zeros(nj, dtype=bool)
        self.controlled[list(jmap.index)] = True
        self._counts = fast_jit(_raw_counts, chain)
        if robot is not None:
            g = jax.jit(lambda q: gravity_torque(robot, q))
            self._gravity = lambda q_model: np.asarray(g(jnp.asarray(q_model)))
        else:
            self._gravity = None
        self.dropout_limit = int(dropout_limit)
        self.count_range = float(count_range)
        self.max_step = float(max_speed) * self.Ts
        self.frozen_periods = int(frozen_periods)
        self.read_by = np.abs(np.asarray(chain.angle_map)) > 0  # (motor, joint): who reads whom
        tl = np.asarray(chain.torque_limits(), dtype=float)
        self.frozen_torque = float(frozen_torque) * np.max(np.abs(tl), axis=0)
        self.faults: list[Fault] = []
        self.mode = "run"
        self.q_hold = np.zeros(nj)
        self.q_prev: np.ndarray | None = None
        self.saturated = np.zeros(len(chain.motors), dtype=bool)
        self.saturated_samples = 0
        self.non_finite = np.zeros(len(chain.motors), dtype=bool)
        self._compiled: tuple | None = None

    # state ----------------------------------------------------------------------
    def start(self, reading: Reading) -> None:
        """Hold targets = the start-up angles (the original code's desired positions)."""
        self.faults = []
        self.mode = "run"
        self.misses.clear()
        self.q_hold = np.array(reading.q, dtype=float)
        self.q_prev = None
        self.saturated[:] = False
        self.saturated_samples = 0
        self.non_finite[:] = False
        self.dropouts = 0
        self.last_good = reading
        self.q_last = np.array(reading.q, dtype=float)
        self.counts_last = np.array(reading.counts, dtype=float)
        self.still = np.zeros(len(self.chain.joints), dtype=int)  # periods without a count change
        self.tau_lo = np.full(len(self.chain.joints), np.inf)
        self.tau_hi = np.full(len(self.chain.joints), -np.inf)
        jax.block_until_ready(self._counts(jnp.zeros(len(self.chain.joints))))

    def check_start(self, reading: Reading) -> Reading:
        """The start-up reading through the sensor checks; :class:`SafetyStop` if it fails.

        It becomes period 0's reading and the hold target, and there is no earlier good
        reading to fall back on: one motor without a finite count, a count outside
        ``count_range`` or a non-finite joint angle, and the loop does not start.
        """
        counts = np.asarray(reading.counts, dtype=float)
        q = np.asarray(reading.q, dtype=float)
        if counts.shape != (len(self.chain.motors),) or q.shape != (len(self.chain.joints),):
            raise SafetyStop(
                f"hardware: the first reading has {counts.size} counts and {q.size} angles, "
                f"expected {len(self.chain.motors)} and {len(self.chain.joints)}: not started"
            )
        bad = ~np.isfinite(counts) | (np.abs(counts) > self.count_range)
        if bad.any() or not np.all(np.isfinite(q)):
            names = ", ".join(
                f"{self.chain.motor_names[i]} = {counts[i]:.6g}" for i in np.flatnonzero(bad)
            )
            raise SafetyStop(
                "hardware: the first reading is not usable "
                f"({names or 'non-finite joint angles'}; counts must be finite and within "
                f"+-{self.count_range:.0f}): the arm was not started"
            )
        return reading

    @property
    def running(self) -> bool:
        """Whether the controller may act (no latched fault)."""
        return self.mode == "run"

    def log(self, t: float, kind: str, detail: str) -> None:
        self.faults.append(Fault(float(t), kind, detail))

    def latch(self, t: float, mode: str, kind: str, detail: str, q=None) -> None:
        """Log a fault and latch ``mode`` ("hold" or "safe_stop") holding at ``q``."""
        self.log(t, kind, detail)
        if self.mode == "safe_stop" or (self.mode == "hold" and mode == "hold"):
            return
        self.mode = mode
        q = self.q_last if q is None else q
        self.q_hold = np.clip(np.asarray(q, dtype=float), self.stops[:, 0], self.stops[:, 1])

    # checks -----------------------------------------------------------------------
    def dropout(self, t: float, detail: str) -> Reading:
        """A period without a usable reading: log it, return the last good one."""
        self.dropouts += 1
        self.log(t, "sensor_dropout", f"{detail} (dropout {self.dropouts} in a row)")
        if self.dropouts >= self.dropout_limit and self.mode == "run":
            self.latch(
                t, "hold", "sensor_dropout", f"{self.dropouts} dropouts in a row: holding the arm"
            )
        return self.last_good

    def sensors(self, t: float, reading: Reading) -> Reading:
        """Sensor faults of one reading (dropout, overflow, jump, frozen); the reading to use."""
        counts = np.asarray(reading.counts, dtype=float)
        if not np.all(np.isfinite(counts)):
            bad = [self.chain.motor_names[i] for i in np.flatnonzero(~np.isfinite(counts))]
            return self.dropout(t, f"no count from {', '.join(bad)}")
        if not np.all(np.isfinite(reading.q)):
            return self.dropout(t, "non-finite joint angles from finite counts")
        self.dropouts = 0
        over = np.flatnonzero(np.abs(counts) > self.count_range)
        if over.size:
            if self.mode != "safe_stop":  # logged once; the arm is already stopped after it
                names = ", ".join(f"{self.chain.motor_names[i]} = {counts[i]:.0f}" for i in over)
                self.latch(
                    t,
                    "safe_stop",
                    "count_overflow",
                    f"{names} outside the counter range: safe stop",
                )
            return self.last_good
        step = np.abs(reading.q - self.q_last)
        jump = np.flatnonzero(checks.encoder_jumps(np, reading.q, self.q_last, self.max_step))
        if jump.size and self.mode != "safe_stop":
            names = ", ".join(
                f"{self.chain.joints[i]} by {math.degrees(step[i]):.2f} deg" for i in jump
            )
            self.latch(t, "safe_stop", "encoder_jump", f"{names} in one period: safe stop")
            self.last_good = reading
            self.q_last = np.array(reading.q, dtype=float)
            return reading
        self.still = checks.still_periods(np, counts, self.counts_last, self.read_by, self.still)
        self.counts_last = counts
        self.last_good = reading
        self.q_last = np.array(reading.q, dtype=float)
        return reading

    def watch_torque(self, t: float, tau_joints) -> None:
        """Frozen-encoder check: the torque on a still joint keeps moving."""
        tau = np.asarray(tau_joints, dtype=float)
        self.tau_lo, self.tau_hi = checks.torque_band(np, self.still, tau, self.tau_lo, self.tau_hi)
        frozen = checks.frozen_joints(
            self.controlled,
            self.still,
            self.frozen_periods,
            self.tau_lo,
            self.tau_hi,
            self.frozen_torque,
        )
        if frozen.any() and self.mode == "run":
            i = int(np.flatnonzero(frozen)[0])
            self.latch(
                t,
                "hold",
                "frozen_encoder",
                f"{self.chain.joints[i]}: counts unchanged for {self.still[i]} periods while its "
                f"torque moved by {self.tau_hi[i] - self.tau_lo[i]:.3g} N m: holding the arm",
            )

    def check(self, t: float, reading: Reading) -> bool:
        """End stops on a reading; returns :attr:`running`."""
        q = reading.q
        lo, hi = self.stops[:, 0] - self.tol, self.stops[:, 1] + self.tol
        bad = np.flatnonzero(checks.outside(q, lo, hi))
        if bad.size and self.mode != "safe_stop":
            parts = [
                f"{self.chain.joints[i]} at {math.degrees(q[i]):.2f} deg outside "
                f"[{math.degrees(self.stops[i, 0]):g}, {math.degrees(self.stops[i, 1]):g}] deg"
                for i in bad
            ]
            self.log(t, "end_stop", "; ".join(parts) + ": safe stop")
            self.mode = "safe_stop"
            self.q_hold = np.clip(q, self.stops[:, 0], self.stops[:, 1])
        return self.running

    def deadline(self, t: float, missed: bool, detail: str = "") -> None:
        """Record one period's deadline; the watchdog holds the arm when misses pile up."""
        self.misses.append(bool(missed))
        if missed:
            self.log(t, "deadline_miss", detail)
        if self.mode == "run" and sum(self.misses) > self.watchdog_misses:
            self.log(
                t,
                "watchdog",
                f"{sum(self.misses)} deadline misses in the last {len(self.misses)} periods "
                f"(allowed {self.watchdog_misses}): holding the arm",
            )
            self.mode = "hold"
            self.q_hold = np.array(self.q_prev if self.q_prev is not None else self.q_hold)

    # commands ---------------------------------------------------------------------
    def running_period(self, controller, reference) -> RunningPeriod:
        """The running period of this layer's chain, joint map and hold law."""
        return RunningPeriod(
            controller=controller,
            reference=reference,
            chain=self.chain,
            index=tuple(self.jmap.index),
            offset=jnp.asarray(self.jmap.offset, dtype=float),
            Kp=jnp.asarray(self.Kp, dtype=float),
            Kd=jnp.asarray(self.Kd, dtype=float),
            gripper=self.gripper,
            gripper_motor=self.gripper_motor,
            gripper_counts=self.gripper_counts,
        )

    def compile_running(self, controller, reference):
        """The fused hot path for a running period: ``run(t, q_arm, x_c) -> (u, x_c, counts)``.

        ``counts`` is ``None`` when the controller's output is not finite (the caller must
        then latch a fault and use :meth:`command`).

        Equivalent to calling the controller, then :meth:`command` with its torques, but as
        one compiled call (controller, hold law, gripper, torque -> counts) followed by
        :meth:`saturate`; ``x_c`` is returned after its Euler step ``x_c + Ts x_c_dot``.
        Compiles on the first call; the compiled function is kept for the next call with
        the same ``controller`` and ``reference`` objects.
        """
        if (
            self._compiled is not None
            and self._compiled[0] is controller
            and self._compiled[1] is reference
        ):
            return self._compiled[2]
        n = len(self.jmap.index)
        period = self.running_period(controller, reference)
        # The models are baked into the compiled function as constants: a call passes five
        # small arrays instead of flattening every leaf of robot, controller and chain.
        f = jax.jit(lambda *args: period(*args))
        Ts = np.float64(self.Ts)

        def run(t, q_arm, x_c):
            q_arm = np.asarray(q_arm, dtype=float)
            prev = q_arm if self.q_prev is None else self.q_prev
            out = np.asarray(f(np.float64(t), q_arm, prev, x_c, self.q_hold, Ts))
            self.q_prev = q_arm
            m = x_c.shape[0]
            u, x_next = out[:n], out[n : n + m]
            if not np.all(np.isfinite(out)):  # never write a non-finite command
                return u, x_next, None
            return u, x_next, self.saturate(t, out[n + m :])

        self._compiled = (controller, reference, run)
        return run

    def command(self, t: float, reading: Reading, u_model=None) -> np.ndarray:
        """Board counts for this period.

        ``u_model``: the controller's torques on the model's joints (N m), used only while
        running.  Other joints (all joints after a fault) get the hold law.
        """
        q = reading.q
        qd = np.zeros_like(q) if self.q_prev is None else (q - self.q_prev) / self.Ts
        self.q_prev = np.array(q)
        tau = -self.Kp * (q - self.q_hold) - self.Kd * qd
        idx = list(self.jmap.index)
        if self.running and u_model is not None:
            tau[idx] = np.asarray(u_model)
        elif self._gravity is not None:
            tau[idx] = tau[idx] + self._gravity(self.jmap.to_model(q))
        if self.gripper is not None:
            tau[self.gripper] = 0.0
        counts = np.array(self._counts(jnp.asarray(tau)))
        if self.gripper_motor is not None:
            counts[self.gripper_motor] = self.gripper_counts
        return self.saturate(t, counts)

    def replace_non_finite(self, t: float, counts) -> np.ndarray:
        """``counts`` with every non-finite entry replaced by :data:`SAFE_COUNTS`.

        The first period a motor's command is not finite is logged (``"command_nan"``) and
        latches *hold*.
        """
        counts = np.asarray(counts, dtype=float)
        bad = ~np.isfinite(counts)
        onset = np.flatnonzero(bad & ~self.non_finite)
        self.non_finite = bad
        if onset.size:
            names = ", ".join(f"{self.chain.motor_names[i]} = {counts[i]}" for i in onset)
            self.latch(
                t,
                "hold",
                "command_nan",
                f"non-finite command {names}: wrote {SAFE_COUNTS:g} counts, holding the arm",
            )
        return np.where(bad, SAFE_COUNTS, counts) if bad.any() else counts

    def saturate(self, t: float, counts) -> np.ndarray:
        """(3.11)/(3.12): clip to the board limits; log each motor's onset of saturation.

        A non-finite count never passes: :meth:`replace_non_finite` first.
        """
        counts = self.replace_non_finite(t, counts)
        clipped, over = checks.saturate_counts(np, counts, self.limits)
        if over.any():
            self.saturated_samples += 1
        onset = np.flatnonzero(over & ~self.saturated)
        if onset.size:
            self.log(
                t,
                "saturation",
                ", ".join(
                    f"{self.chain.motor_names[i]} commanded {counts[i]:.0f} counts "
                    f"(limit +-{self.limits[i]:.0f})"
                    for i in onset
                ),
            )
        self.saturated = over
        return clipped
