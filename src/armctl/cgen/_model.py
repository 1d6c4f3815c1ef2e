"""The JAX functions a generated C file holds, built from a scenario's objects.

The controller is split into its *gains* (every floating-point array that is not part of
a robot model: alpha, beta, K_c, R_c, targets, the elbow-yaw angle, ...), passed to C as
one flat ``gains`` array, and everything else (robot models, static settings), which is
baked into the code as constants.  Plant, reference and actuation chain are constants.

Functions (inputs -> outputs; shapes with ``n`` model joints, ``m`` controller states,
``n_q`` measured joints and ``n_cmd`` commands, see :class:`Generated`):

* ``reference(t) -> (q_d, qd_d, qdd_d)``: the reference sample (zeros for task-space laws);
* ``law(t, q, qd, q_d, qd_d, qdd_d, x_c, gains) -> (u, x_c_dot)``: the controller;
* ``period(t, Ts, q, q_prev, q_hold, q_d, qd_d, qdd_d, x_c, gains) -> (u, x_c_next, cmd)``:
  one real-time period before saturation: the measurement (backward-difference velocity
  ``(q - q_prev)/Ts`` where the law asks for one), the law, ``x_c + Ts x_c_dot`` and the
  command -- board counts by the actuation chain, with the hold law (Table 3.8) on the
  arm's other joints towards ``q_hold`` and the gripper command (4.43), for a PERA
  experiment (exactly the safety layer's running period); the torque ``u`` otherwise;
* ``hold(Ts, q, q_prev, q_hold) -> cmd``: the command that holds the arm after a refused
  period -- for a PERA experiment the safety layer's hold law (Table 3.8 PD of every arm
  joint towards ``q_hold``, velocity by backward difference, plus the model's gravity
  torque on the controlled joints; the gripper command (4.43)), else the model's gravity
  torque at ``q``;
* ``plant_input(cmd) -> u``: the model-joint torque a command gives the plant;
* ``plant_rhs(q, p, u) -> (qd, pdot)``, ``plant_velocity``, ``plant_momentum``;
* ``closed_loop(t, q, p, x_c, gains) -> (qd, pdot, x_c_dot, u)`` and
  ``sampled_control(t, q, p, x_c, gains) -> (u, x_c_dot)``: what ``simulate`` evaluates.
"""

import dataclasses
import re
from typing import Any

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..control import PositionMeasurement, StateMeasurement, reset_times
from ..references import JointSample
from ..robots import AbstractRobot


@dataclasses.dataclass(frozen=True)
class Gain:
    """One gain in the flat ``gains`` array: ``gains[offset : offset + size]``, row-major."""

    name: str
    offset: int
    shape: tuple[int, ...]

    @property
    def size(self) -> int:
        return int(np.prod(self.shape)) if self.shape else 1


def _gain_name(path) -> str:
    s = jax.tree_util.keystr(path)
    s = re.sub(r"[^0-9A-Za-z]+", "_", s).strip("_")
    return s or "gain"


def split_gains(controller) -> tuple[list[Gain], np.ndarray, Any]:
    """(layout, default values, rebuild) with ``rebuild(flat) -> controller``."""
    spec = jax.tree_util.tree_map(
        lambda x: False if isinstance(x, AbstractRobot) else eqx.is_inexact_array(x),
        controller,
        is_leaf=lambda x: isinstance(x, AbstractRobot),
    )
    dyn, static = eqx.partition(controller, spec)
    leaves, treedef = jax.tree_util.tree_flatten_with_path(dyn)
    layout, values, off = [], [], 0
    for path, leaf in leaves:
        a = np.asarray(leaf, dtype=float)
        layout.append(Gain(_gain_name(path), off, tuple(a.shape)))
        values.append(a.reshape(-1))
        off += a.size
    default = np.concatenate(values) if values else np.zeros(0)

    def rebuild(flat):
        parts = [flat[g.offset : g.offset + g.size].reshape(g.shape) for g in layout]
        return eqx.combine(jax.tree_util.tree_unflatten(treedef, parts), static)

    return layout, default, rebuild


class _GivenSample:
    """A stand-in reference whose sample is the one passed in (the period's input)."""

    def __init__(self, sample):
        self._sample = sample

    def sample(self, t):
        return self._sample


@dataclasses.dataclass(frozen=True)
class Hardware:
    """The arm side of a PERA experiment: chain, joint map, hold-law gains, gripper."""

    chain: Any
    jmap: Any
    safety: Any  # a SafetyLayer with the experiment's settings (hold gains, gripper)


def measurement(controller, q, qd):
    if controller.measurement is StateMeasurement:
        return StateMeasurement(q=q, qd=qd)
    return PositionMeasurement(q=q)


class Functions:
    """The JAX functions of one generated file (see the module docstring)."""

    def __init__(self, plant, controller, reference, hardware: Hardware | None, model):
        self.plant, self.reference, self.hardware, self.model = plant, reference, hardware, model
        self.gains, self.gains_default, self.rebuild = split_gains(controller)
        self.controller = controller
        self.n = plant.n
        self.m = int(controller.state_size)
        self.needs_qd = controller.measurement is StateMeasurement
        self.resets = tuple(float(r) for r in reset_times(controller, reference))
        if hardware is None:
            self.joint_index = tuple(range(self.n))
            self.joint_offset = np.zeros(self.n)
            self.n_q = self.n_cmd = self.n
            lim = np.asarray(model.torque_limits, dtype=float)
            self.cmd_limits = np.broadcast_to(lim, (self.n,)).copy()
        else:
            self.joint_index = tuple(int(i) for i in hardware.jmap.index)
            self.joint_offset = np.asarray(hardware.jmap.offset, dtype=float)
            self.n_q = len(hardware.chain.joints)
            self.n_cmd = len(hardware.chain.motors)
            self.cmd_limits = np.asarray(hardware.safety.limits, dtype=float)

    def _ref(self, q_d, qd_d, qdd_d):
        return None if self.reference is None else JointSample(q=q_d, qd=qd_d, qdd=qdd_d)

    def reference_fn(self, t):
        if self.reference is None:
            z = jnp.zeros(self.n)
            return z, z, z
        s = self.reference.sample(t)
        return s.q, s.qd, s.qdd

    def law(self, t, q, qd, q_d, qd_d, qdd_d, x_c, gains):
        c = self.rebuild(gains)
        return c(t, measurement(c, q, qd), self._ref(q_d, qd_d, qdd_d), x_c)

    def period(self, t, Ts, q, q_prev, q_hold, q_d, qd_d, qdd_d, x_c, gains):
        c = self.rebuild(gains)
        ref = self._ref(q_d, qd_d, qdd_d)
        if self.hardware is None:
            u, x_c_dot = c(t, measurement(c, q, (q - q_prev) / Ts), ref, x_c)
            return u, x_c + Ts * x_c_dot, u
        s = self.hardware.safety
        period = s.running_period(c, None if ref is None else _GivenSample(ref))
        out = period(t, q, q_prev, x_c, q_hold, Ts)
        n, m = self.n, self.m
        return out[:n], out[n : n + m], out[n + m :]

    def hold(self, Ts, q, q_prev, q_hold):
        from ..robots import gravity_torque

        if self.hardware is None:
            return (gravity_torque(self.model, q),)
        s, jm = self.hardware.safety, self.hardware.jmap
        ix = jnp.asarray(jm.index)
        tau = -jnp.asarray(s.Kp) * (q - q_hold) - jnp.asarray(s.Kd) * (q - q_prev) / Ts
        tau = tau.at[ix].set(tau[ix] + gravity_torque(self.model, q[ix] + jnp.asarray(jm.offset)))
        if s.gripper is not None:
            tau = tau.at[s.gripper].set(0.0)
        counts = self.hardware.chain.counts(tau, saturate=False)
        if s.gripper_motor is not None:
            counts = counts.at[s.gripper_motor].set(s.gripper_counts)
        return (counts,)

    def plant_input(self, cmd):
        if self.hardware is None:
            return cmd
        tau = self.hardware.chain.torque_from_counts(cmd)
        return tau[jnp.asarray(self.hardware.jmap.index)]

    def plant_rhs(self, q, p, u):
        return self.plant.dynamics(q, p, u)

    def plant_velocity(self, q, p):
        return self.plant.velocity(q, p)

    def plant_momentum(self, q, qd):
        return self.plant.robot.mass_matrix(q) @ qd

    def _control(self, t, q, p, x_c, gains):
        c = self.rebuild(gains)
        meas = self.plant.measure(c.measurement, q, p)
        ref = None if self.reference is None else self.reference.sample(t)
        return c(t, meas, ref, x_c)

    def closed_loop(self, t, q, p, x_c, gains):
        u, x_c_dot = self._control(t, q, p, x_c, gains)
        qd, pdot = self.plant.dynamics(q, p, u)
        return qd, pdot, x_c_dot, u

    def sampled_control(self, t, q, p, x_c, gains):
        return self._control(t, q, p, x_c, gains)
