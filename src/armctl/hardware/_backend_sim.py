"""A simulated PERA that speaks counts like its boards (000 section 3.6-3.7).

The plant (:class:`armctl.sim.Plant`: the model plus viscous and Coulomb friction) is
integrated between writes, sampled-data with zero-order hold: ``write(c)`` turns the
counts into joint torques by the inverse chain (counts -> current -> torque), holds them
for one period ``1/rate`` and integrates ``substeps`` fixed solver steps
(:class:`~armctl.hardware.PlantPeriod`, one compiled function).  ``read()`` returns
what the encoders of Table 3.7 give: quantised counts per motor of the true angles plus a
start-up offset drawn at ``start()`` (and optional noise).

Joints the model does not have (R_S, Y_E, P_W, Y_W and the gripper for ``pera3``) are
rigid at their initial angles ``q_arm``: their torques are ignored.  The simulated clock
advances one period per write, so a late command is not modelled (on a real arm the
previous command would act for longer).
"""

from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from ..errors import InputError
from ..sim import Plant, get_solver
from ._actuation import ActuationChain
from ._interface import AbstractBackend, JointMap, Reading, end_stops, joint_map
from ._pera_chain import pera_chain
from ._period import PlantPeriod
from ._sensors import Encoders, default_offset_band, pera_encoders, startup_offset
from .checks import encoder_counts


class SimulatedPeraBackend(AbstractBackend):
    """A :class:`~armctl.sim.Plant` behind the PERA's boards.

    **Arguments:** ``plant``; ``q0``, ``qd0``: initial model state (rad, rad/s);
    ``rate``: the period a write is held for, Hz; ``substeps``/``solver``: plant steps per
    period; ``chain``/``encoders``: default :func:`pera_chain` / :func:`pera_encoders`;
    ``q_arm``: initial angles of all arm joints (the model's joints are overwritten by q0);
    ``offset``: the start-up encoder offset per arm joint, rad, or ``None`` to draw one in
    ``default_offset_band`` from ``key`` at every ``start()`` (``key=None``: no offset);
    ``noise``: encoder noise, counts (needs ``key``).
    """

    _q: Any  # the true state, a device array while a period is being integrated
    _p: Any

    def __init__(
        self,
        plant: Plant,
        q0,
        qd0=None,
        *,
        rate: float = 200.0,
        substeps: int = 4,
        solver: str = "rk4",
        chain: ActuationChain | None = None,
        encoders: Encoders | None = None,
        q_arm=None,
        offset=None,
        noise: float = 0.0,
        key=None,
    ):
        self.plant = plant
        self.chain = pera_chain() if chain is None else chain
        self.encoders = pera_encoders(self.chain) if encoders is None else encoders
        self.jmap: JointMap = joint_map(plant.robot, self.chain)
        n = plant.n
        self.q0 = np.asarray(q0, dtype=float)
        self.qd0 = np.zeros(n) if qd0 is None else np.asarray(qd0, dtype=float)
        if self.q0.shape != (n,) or self.qd0.shape != (n,):
            raise InputError(f"simulated backend: q0 and qd0 need {n} entries")
        if not rate > 0 or substeps < 1:
            raise InputError("simulated backend: rate must be positive and substeps at least 1")
        self.rate = float(rate)
        self.Ts = 1.0 / self.rate
        nj = len(self.chain.joints)
        self.q_arm0 = np.zeros(nj) if q_arm is None else np.asarray(q_arm, dtype=float)
        if self.q_arm0.shape != (nj,):
            raise InputError(f"simulated backend: q_arm needs {nj} entries {self.chain.joints}")
        self.fixed_offset = None if offset is None else np.asarray(offset, dtype=float)
        self._check_start_state()
        self.noise = float(noise)
        if self.noise and key is None:
            raise InputError("simulated backend: encoder noise needs a jax.random key")
        self.key = key
        self.offset = np.zeros(nj)
        self._advance = self._compile(solver, int(substeps))
        self._angle = np.asarray(self.chain.angle_map)
        self._res = np.asarray(self.encoders.resolution)
        self._limits = np.asarray(self.chain.count_limits)
        self.t = 0.0
        self.q = self.q0.copy()
        self.p = np.zeros(n)
        self.last_counts = np.zeros(len(self.chain.motors))
        self.started = False

    @property
    def simulated(self) -> bool:
        return True

    @property
    def hold_rate(self) -> float | None:
        return self.rate

    def plant_period(self, plant: Plant | None = None) -> PlantPeriod:
        """One zero-order-hold period of this backend's plant (or of ``plant``)."""
        return PlantPeriod(
            plant=self.plant if plant is None else plant,
            chain=self.chain,
            Ts=jnp.asarray(self.Ts),
            index=tuple(self.jmap.index),
            solver=self.solver,
            substeps=self.substeps,
        )

    def _check_start_state(self) -> None:
        """Finite start state and offset; rigid joints inside their end stops (Table 3.1).

        The joints the model does not have never move, so one outside its range could
        only give readings the encoders cannot count.
        """
        for name, v in (("q0", self.q0), ("qd0", self.qd0), ("q_arm", self.q_arm0)):
            if not np.all(np.isfinite(v)):
                raise InputError(f"simulated backend: {name} must be finite, got {v.tolist()}")
        if self.fixed_offset is not None and (
            self.fixed_offset.shape != self.q_arm0.shape
            or not np.all(np.isfinite(self.fixed_offset))
        ):
            raise InputError(
                f"simulated backend: offset needs {self.q_arm0.size} finite angles, rad"
            )
        stops = end_stops(self.chain)
        rigid = [i for i in range(len(self.chain.joints)) if i not in self.jmap.index]
        for i in rigid:
            lo, hi = stops[i]
            if not lo <= self.q_arm0[i] <= hi:
                raise InputError(
                    f"simulated backend: the rigid joint {self.chain.joints[i]} at "
                    f"{self.q_arm0[i]:.6g} rad is outside its end stops "
                    f"[{np.degrees(lo):g}, {np.degrees(hi):g}] deg (Table 3.1)"
                )

    def _compile(self, solver_name: str, substeps: int):
        self.solver, self.substeps = solver_name, substeps
        get_solver(solver_name)
        period = self.plant_period()
        # the models are compile-time constants: a write passes three small arrays
        return jax.jit(lambda *args: period(*args))

    # the protocol ------------------------------------------------------------
    def start(self) -> Reading:
        self.t = 0.0
        self.q = self.q0.copy()
        self.p = np.asarray(self.plant.robot.mass_matrix(jnp.asarray(self.q0)) @ self.qd0)
        self.last_counts = np.zeros(len(self.chain.motors))
        if self.fixed_offset is not None:
            self.offset = self.fixed_offset
        elif self.key is not None:
            self.key, sub = jax.random.split(self.key)
            self.offset = np.asarray(startup_offset(sub, default_offset_band(self.chain.joints)))
        else:
            self.offset = np.zeros(len(self.chain.joints))
        # compile outside the timed loop
        jax.block_until_ready(self._advance(np.float64(0.0), self.q, self.p, self.last_counts))
        self.started = True
        return self.read()

    def true_arm_angles(self) -> np.ndarray:
        """All arm joint angles (rad, chain order) of the true state."""
        return self.jmap.to_arm(self.q, self.q_arm0)

    def read(self) -> Reading:
        if not self.started:
            raise InputError("simulated backend: read() before start()")
        if not self.noise:
            counts = encoder_counts(
                np, self.true_arm_angles(), self.offset, self._angle.T, self._res
            )
            return self.reading(self.t, counts)
        raw = ((self.true_arm_angles() + self.offset) @ self._angle.T) / self._res
        self.key, sub = jax.random.split(self.key)
        raw = raw + self.noise * np.asarray(jax.random.normal(sub, raw.shape))
        return self.reading(self.t, np.round(raw))

    def write(self, counts) -> None:
        if not self.started:
            raise InputError("simulated backend: write() before start()")
        c = np.asarray(counts, dtype=float)
        if c.shape != (len(self.chain.motors),):
            raise InputError(
                f"simulated backend: need one count per motor {self.chain.motor_names}"
            )
        c = np.clip(c, -self._limits, self._limits)  # the board clips whatever it is sent
        # Asynchronous dispatch: the plant integrates this period while the loop sleeps,
        # as a real arm moves while the controller waits; the next read() waits for it.
        self._q, self._p = self._advance(np.float64(self.t), self._q, self._p, c)
        self.t += self.Ts
        self.last_counts = c

    @property
    def q(self) -> np.ndarray:
        """True model joint angles, rad (waits for the period being integrated)."""
        return np.asarray(self._q)

    @q.setter
    def q(self, value) -> None:
        self._q = np.asarray(value, dtype=float)

    @property
    def p(self) -> np.ndarray:
        """True model momenta."""
        return np.asarray(self._p)

    @p.setter
    def p(self, value) -> None:
        self._p = np.asarray(value, dtype=float)

    def stop(self) -> None:
        self.started = False

    def velocity(self) -> np.ndarray:
        """True model joint velocities, rad/s (for analysis)."""
        M = np.asarray(self.plant.robot.mass_matrix(jnp.asarray(self.q)))
        return np.linalg.solve(M, self.p)
