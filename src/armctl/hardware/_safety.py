"""The safety layer between a controller and a backend (issue 5 item 4).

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

Every fault is a :class:`Fault` ``(t, kind, detail)`` in :attr:`SafetyLayer.faults`; kinds
are ``"saturation"``, ``"end_stop"``, ``"deadline_miss"``, ``"watchdog"``.
"""

import collections
import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np

from ..control._pd import TABLE_3_8
from ..robots._dynamics import gravity_torque
from ._actuation import GRIPPER_HOLD_COUNTS, ActuationChain
from ._interface import JointMap, Reading, end_stops, fast_jit


@dataclasses.dataclass(frozen=True)
class Fault:
    """One logged fault: time (s, the loop's clock), kind, and a readable detail."""

    t: float
    kind: str
    detail: str


def _raw_counts(chain, tau):
    return chain.counts(tau, saturate=False)


def _running_period(objs, t, q_arm, q_arm_prev, x_c, q_hold, Ts):
    """One running period as one compiled function (the loop's hot path).

    The controller on the model's joints, the hold law (Table 3.8) on the others, the
    gripper's constant command (4.43) and torque -> counts by the chain, unsaturated.
    Returns ``concatenate([u, x_c + Ts x_c_dot, counts])`` (one transfer to the host).
    """
    from ..control._measurement import PositionMeasurement, StateMeasurement

    controller, reference, chain, idx, offset, Kp, Kd, gripper, gripper_motor, g_counts = objs
    ix = jnp.asarray(idx)
    qd_arm = (q_arm - q_arm_prev) / Ts
    q = q_arm[ix] + offset
    if controller.measurement is StateMeasurement:
        meas = StateMeasurement(q=q, qd=qd_arm[ix])
    else:
        meas = PositionMeasurement(q=q)
    ref = None if reference is None else reference.sample(t)
    u, x_c_dot = controller(t, meas, ref, x_c)
    tau = (-Kp * (q_arm - q_hold) - Kd * qd_arm).at[ix].set(u)
    if gripper is not None:
        tau = tau.at[gripper].set(0.0)
    counts = chain.counts(tau, saturate=False)
    if gripper_motor is not None:
        counts = counts.at[gripper_motor].set(g_counts)
    return jnp.concatenate([u, x_c + Ts * x_c_dot, counts])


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
        self.faults: list[Fault] = []
        self.mode = "run"
        self.q_hold = np.zeros(nj)
        self.q_prev: np.ndarray | None = None
        self.saturated = np.zeros(len(chain.motors), dtype=bool)
        self.saturated_samples = 0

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
        jax.block_until_ready(self._counts(jnp.zeros(len(self.chain.joints))))

    @property
    def running(self) -> bool:
        """Whether the controller may act (no latched fault)."""
        return self.mode == "run"

    def log(self, t: float, kind: str, detail: str) -> None:
        self.faults.append(Fault(float(t), kind, detail))

    # checks -----------------------------------------------------------------------
    def check(self, t: float, reading: Reading) -> bool:
        """End stops on a reading; returns :attr:`running`."""
        q = reading.q
        lo, hi = self.stops[:, 0] - self.tol, self.stops[:, 1] + self.tol
        bad = np.flatnonzero((q < lo) | (q > hi))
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
    def compile_running(self, controller, reference):
        """The fused hot path for a running period: ``run(t, q_arm, x_c) -> (u, x_c, counts)``.

        Equivalent to calling the controller, then :meth:`command` with its torques, but as
        one compiled call (controller, hold law, gripper, torque -> counts) followed by
        :meth:`saturate`; ``x_c`` is returned after its Euler step ``x_c + Ts x_c_dot``.
        Compiles on the first call.
        """
        n = len(self.jmap.index)
        objs = (
            controller,
            reference,
            self.chain,
            tuple(self.jmap.index),
            jnp.asarray(self.jmap.offset, dtype=float),
            jnp.asarray(self.Kp, dtype=float),
            jnp.asarray(self.Kd, dtype=float),
            self.gripper,
            self.gripper_motor,
            self.gripper_counts,
        )
        # The models are baked into the compiled function as constants: a call passes five
        # small arrays instead of flattening every leaf of robot, controller and chain.
        f = jax.jit(lambda *args: _running_period(objs, *args))
        Ts = np.float64(self.Ts)

        def run(t, q_arm, x_c):
            q_arm = np.asarray(q_arm, dtype=float)
            prev = q_arm if self.q_prev is None else self.q_prev
            out = np.asarray(f(np.float64(t), q_arm, prev, x_c, self.q_hold, Ts))
            self.q_prev = q_arm
            m = x_c.shape[0]
            return out[:n], out[n : n + m], self.saturate(t, out[n + m :])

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

    def saturate(self, t: float, counts) -> np.ndarray:
        """(3.11)/(3.12): clip to the board limits; log each motor's onset of saturation."""
        counts = np.asarray(counts, dtype=float)
        over = np.abs(counts) > self.limits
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
        return np.clip(counts, -self.limits, self.limits)
