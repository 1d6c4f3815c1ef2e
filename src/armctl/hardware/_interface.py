"""The hardware boundary: what a backend (a real arm or a simulated one) must do.

A backend speaks the language of the PERA's USB boards (000 section 3.6): it takes one
command in *counts* per motor and returns encoder *counts* per motor.  Everything above
it (the safety layer, the real-time loop, the controllers) is the same for a real arm and
for :class:`~armctl.hardware.SimulatedPeraBackend`.  See ``docs/realtime.md``.

Vectors are in the order of the backend's :class:`~armctl.hardware.ActuationChain`:
``chain.motor_names`` for counts, ``chain.joints`` for joint angles.
"""

import abc
import dataclasses
import math

import numpy as np

from ..errors import InputError
from ._actuation import JOINT_ALIASES, ActuationChain
from ._sensors import Encoders

#: Table 3.1 (L0614-L0622): range of motion of every PERA joint (mechanical end stops), degrees.
TABLE_3_1_DEG = {
    "R_S": (0.0, 90.0),
    "P_S": (-90.0, 90.0),
    "Y_S": (-90.0, 90.0),
    "P_E": (-90.0, 55.0),
    "Y_E": (-105.0, 105.0),
    "P_W": (-57.0, 57.0),
    "Y_W": (-45.0, 45.0),
    "gripper": (0.0, 45.0),
}


class SensorDropout(Exception):
    """Raised by a backend's ``read()`` when no encoder sample arrived this period.

    The loop logs a ``"sensor_dropout"`` fault and carries on with the last good reading
    (the hold law acts on it); the safety layer stops the arm after
    ``SafetyLayer.dropout_limit`` dropouts in a row.
    """


@dataclasses.dataclass(frozen=True)
class Reading:
    """One sample of the sensors.

    ``counts``: encoder counts per motor (integer-valued floats, ``chain.motor_names``
    order).  ``q``: the joint angles they stand for, rad (``chain.joints`` order), i.e.
    ``encoders.angles(counts)``.  ``t``: the backend's clock when it was read, s
    (simulated time for a simulated backend, ``time.perf_counter`` for a real one).
    """

    t: float
    counts: np.ndarray
    q: np.ndarray


class AbstractBackend(abc.ABC):
    """An arm as the boards see it.  Subclass it to drive a real arm (``docs/realtime.md``).

    Protocol: ``start()`` once (power up, zero the encoders, return the first reading),
    then per period ``read()`` and ``write(counts)``, then ``stop()`` (always, also after
    an error: the loop calls it in ``finally``).  ``write`` commands are held until the
    next ``write`` (zero-order hold, as the boards do).
    """

    chain: ActuationChain
    encoders: Encoders

    @property
    def joints(self) -> tuple[str, ...]:
        return self.chain.joints

    @property
    def motor_names(self) -> tuple[str, ...]:
        return self.chain.motor_names

    @property
    def simulated(self) -> bool:
        """Whether time is simulated (then the loop may run faster than real time)."""
        return False

    @property
    def hold_rate(self) -> float | None:
        """The rate the backend holds each command for (Hz): the loop must run at it; None
        for an arm that holds a command until the next (a real arm's boards)."""
        return None

    @abc.abstractmethod
    def start(self) -> Reading:
        """Power up; return the first reading."""

    @abc.abstractmethod
    def read(self) -> Reading:
        """The current encoder counts and the joint angles they give."""

    @abc.abstractmethod
    def write(self, counts) -> None:
        """Send one command per motor, in counts (already saturated by the safety layer)."""

    @abc.abstractmethod
    def stop(self) -> None:
        """Command zero / disable the amplifiers; release the device."""

    def reading(self, t: float, counts) -> Reading:
        """A :class:`Reading` from raw counts (helper for subclasses)."""
        counts = np.asarray(counts, dtype=float)
        cache = self.__dict__.get("_reading_maps")
        if cache is None:
            cache = (np.asarray(self.encoders.resolution), np.linalg.inv(self.chain.angle_map).T)
            self.__dict__["_reading_maps"] = cache
        from .checks import angles_from_counts

        # a faulty device's non-finite count gives non-finite angles (inf * 0 in the map is
        # NaN), which the safety layer refuses: no warning on the way
        with np.errstate(invalid="ignore"):
            q = angles_from_counts(counts, *cache)
        return Reading(t=float(t), counts=counts, q=q)


@dataclasses.dataclass(frozen=True)
class JointMap:
    """Where a model's joints sit on the arm: ``q_model = q_arm[index] + offset``.

    ``names`` are chain joint names (``P_S``), ``offset`` per model joint, rad.
    """

    names: tuple[str, ...]
    index: tuple[int, ...]
    offset: np.ndarray

    def to_model(self, q_arm) -> np.ndarray:
        return np.asarray(q_arm)[list(self.index)] + self.offset

    def to_arm(self, q_model, q_arm) -> np.ndarray:
        out = np.array(q_arm, dtype=float)
        out[list(self.index)] = np.asarray(q_model) - self.offset
        return out


def joint_map(robot, chain: ActuationChain) -> JointMap:
    """The map between a robot model's joints and the chain's, with the angle offsets.

    Joint names go through :data:`JOINT_ALIASES` (``elbow_pitch`` is ``P_E``).  The offset is
    computed, not typed: the model's lower joint limit minus Table 3.1's, and the two
    ranges must have the same width (pera3's ``elbow_pitch`` [0, 145] deg is P_E [-90, 55]
    deg + 90 deg).  A joint Table 3.1 does not list gets offset 0.
    """
    names = robot.joint_names
    if len(names) != robot.n:
        raise InputError(f"hardware: robot '{robot.name}' has no joint names to place on the arm")
    lims = np.degrees(np.asarray(robot.joint_limits, dtype=float))
    arm, idx, off = [], [], []
    for name, (lo, hi) in zip(names, lims):
        key = JOINT_ALIASES.get(name, name)
        i = chain.joint_index(key)
        arm.append(chain.joints[i])
        idx.append(i)
        if key in TABLE_3_1_DEG:
            alo, ahi = TABLE_3_1_DEG[key]
            if not math.isclose(hi - lo, ahi - alo, abs_tol=1e-6):
                raise InputError(
                    f"hardware: joint '{name}' spans [{lo:g}, {hi:g}] deg in the model but "
                    f"{key} spans [{alo:g}, {ahi:g}] deg on the arm (Table 3.1)"
                )
            off.append(math.radians(lo - alo))
        else:
            off.append(0.0)
    return JointMap(tuple(arm), tuple(idx), np.asarray(off))


def end_stops(chain: ActuationChain) -> np.ndarray:
    """(n_joints, 2) end stops of the arm's joints, rad (Table 3.1)."""
    out = np.full((len(chain.joints), 2), [-np.inf, np.inf])
    for i, j in enumerate(chain.joints):
        if j in TABLE_3_1_DEG:
            out[i] = np.radians(TABLE_3_1_DEG[j])
    return out


_JITS: dict = {}


def fast_jit(fn, obj):
    """``fn(obj, *args)`` compiled once per structure of ``obj``, with a cheap dispatch.

    ``eqx.filter_jit`` re-partitions its module arguments on every call (about 1 ms for a
    robot model on this machine, too much at 200 Hz).  Here ``obj`` is partitioned once;
    the returned ``call(*args)`` is a plain ``jax.jit`` call on its arrays.
    """
    import equinox as eqx
    import jax

    params, static = eqx.partition(obj, eqx.is_array)
    leaves, treedef = jax.tree_util.tree_flatten(static)
    try:
        key = (fn, treedef, tuple(leaves))
        hash(key)
    except TypeError:
        key = None
    f = _JITS.get(key) if key is not None else None
    if f is None:
        f = jax.jit(lambda p, *a: fn(eqx.combine(p, static), *a))
        if key is not None:
            _JITS[key] = f
    return lambda *a: f(params, *a)
