"""The thesis's drawing-enhancement heuristics, as pure update rules (000 section 5.3.7, 5.3.8).

Both lower the desired shoulder pitch by a compensation angle c, ``q_d1,new = q_d1 - c``
(5.28)/(5.48), so the marker backs off the canvas along the x axis when something says it
presses too hard, and c returns to zero when the signal says it presses too little:

    c(k) = c(k-1) + step            if signal(k) > l1(k)
           c(k-1) - step            if signal(k) < l2(k) and c(k-1) > 0        (5.29)/(5.49)
           c(k-1)                   otherwise

with ``step = 0.002`` rad per 200 Hz sample.  The signal is

* force heuristic (5.25)-(5.27): the simple moving average over M = 200 samples of the total
  force deviation ``e = |F_W1 - mu_W1| + |F_W2 - mu_W2|`` of the two wrist force-sensor
  readings (counts) from their means during the first, undisturbed lap (5.25);
* error heuristic (5.48)-(5.50), for the 5-DoF arm whose wrist motion hides the canvas from
  the wrist sensors: the squared joint error ``q~^T q~`` (rad^2), no averaging.

The limits are ``l(t) = slope * (t + time_offset) + offset`` (thesis time: the thesis's runs
start with 5 s of set-point regulation that armctl's drawing runs skip).  The printed values
are in :data:`THESIS_LIMITS`.  Everything here is a function of arrays (traceable, no state):
the drawing loop carries the state (:class:`HeuristicState`).
"""

import equinox as eqx
import jax.numpy as jnp
from jaxtyping import Array, Float, Int

from .._types import as_float
from ..errors import InputError

#: (l1 slope, l1 offset, l2 slope, l2 offset) in thesis time, per shape; units of the signal
#: (counts for the force heuristic, rad^2 for the error heuristic).
#:
#: * ``circle`` (5.30) is printed ``l1 = 4.7 t - 906``, ``l2 = 4.7 t - 606``: both negative at
#:   t = 20..35 s and l1 < l2, so the "upper" bound would lie below the "lower" one and c
#:   would grow from the first sample whatever the force.  The other two pairs keep
#:   l1 - l2 = +300; armctl reads (5.30) as ``4.7 t + 906``, ``4.7 t + 606`` (a lost sign,
#:   like others in chapter 5), and keeps the printed one as ``circle-as-printed``.
#: * ``lemniscate`` (5.31): 800, 500.  ``heart`` (5.32): ``3.3 t + 750``, ``3.3 t + 450``.
#: * ``error`` (5.50): 0.1, 0.05 rad^2 (5-DoF circle).
THESIS_LIMITS: dict[str, tuple[float, float, float, float]] = {
    "circle": (4.7, 906.0, 4.7, 606.0),
    "circle-as-printed": (4.7, -906.0, 4.7, -606.0),
    "lemniscate": (0.0, 800.0, 0.0, 500.0),
    "heart": (3.3, 750.0, 3.3, 450.0),
    "error": (0.0, 0.1, 0.0, 0.05),
}

#: The thesis's update step (5.29)/(5.49), rad per sample, and SMA length M (5.27).
THESIS_STEP = 0.002
THESIS_WINDOW = 200


class HeuristicParams(eqx.Module):
    """Settings of a heuristic (defaults: the thesis's circle).

    - ``kind``: ``"force"`` (5.25)-(5.30) or ``"error"`` (5.48)-(5.50);
    - ``limits``: (l1 slope, l1 offset, l2 slope, l2 offset), see :data:`THESIS_LIMITS`;
    - ``time_offset``: added to the run's time before the limits are evaluated, s;
    - ``step``: c's change per sample, rad; ``window``: M samples of the moving average;
    - ``joint``: the joint whose reference is compensated (0: q_d1, the shoulder pitch);
    - ``calibrate``: (t0, t1), s, the window of the undisturbed means mu (5.25);
    - ``start``: time from which c is updated, s (the thesis: after the first lap).
    """

    kind: str = eqx.field(static=True, default="force")
    limits: Float[Array, "4"] = eqx.field(default=THESIS_LIMITS["circle"], converter=as_float)
    time_offset: Float[Array, ""] = eqx.field(default=5.0, converter=as_float)
    step: Float[Array, ""] = eqx.field(default=THESIS_STEP, converter=as_float)
    window: int = eqx.field(static=True, default=THESIS_WINDOW)
    joint: int = eqx.field(static=True, default=0)
    calibrate: Float[Array, "2"] = eqx.field(default=(0.0, 15.0), converter=as_float)
    start: Float[Array, ""] = eqx.field(default=15.0, converter=as_float)

    def __check_init__(self):
        if self.kind not in ("force", "error"):
            raise InputError(f"heuristic: kind must be 'force' or 'error', not {self.kind!r}")
        if self.window < 1:
            raise InputError("heuristic: the moving-average window needs at least 1 sample")
        if self.limits.shape != (4,):
            raise InputError("heuristic: limits are (l1 slope, l1 offset, l2 slope, l2 offset)")


class HeuristicState(eqx.Module):
    """What the heuristic remembers between samples.

    ``sums`` (2,) and ``count``: running sums of the readings in the calibration window
    (5.25); ``buffer`` (M,) and ``filled``: the last M deviations e (5.27), a ring buffer;
    ``c``: the compensation angle, rad.
    """

    sums: Float[Array, "2"]
    count: Float[Array, ""]
    buffer: Float[Array, " M"]
    filled: Int[Array, ""]
    c: Float[Array, ""]

    @staticmethod
    def zeros(window: int) -> "HeuristicState":
        return HeuristicState(
            sums=jnp.zeros(2),
            count=jnp.zeros(()),
            buffer=jnp.zeros(window),
            filled=jnp.zeros((), dtype=int),
            c=jnp.zeros(()),
        )


def force_deviation(readings: Float[Array, "2"], mu: Float[Array, "2"]) -> Float[Array, ""]:
    """Total force deviation e = |F_W1 - mu_W1| + |F_W2 - mu_W2| (5.26), counts."""
    return jnp.sum(jnp.abs(jnp.asarray(readings) - jnp.asarray(mu)))


def calibration_means(sums, count) -> Float[Array, "2"]:
    """mu = sum F / N over the calibration window (5.25); zeros before any sample."""
    return jnp.where(count > 0, jnp.asarray(sums) / jnp.maximum(count, 1.0), 0.0)


def sma_push(buffer, filled, e):
    """Put e into the ring buffer of the last M values; returns (buffer, filled)."""
    M = buffer.shape[0]
    buffer = buffer.at[jnp.mod(filled, M)].set(e)
    return buffer, filled + 1


def sma_value(buffer) -> Float[Array, ""]:
    """(1/M) sum of the last M values (5.27); the buffer starts as zeros, as a real-time
    ring buffer does, so the first M averages include zeros for the samples before."""
    return jnp.sum(buffer) / buffer.shape[0]


def limits_at(limits, t) -> tuple[Float[Array, ""], Float[Array, ""]]:
    """(l1, l2) at thesis time t: ``slope * t + offset`` (5.30)-(5.32), (5.50)."""
    limits = jnp.asarray(limits)
    return limits[0] * t + limits[1], limits[2] * t + limits[3]


def update_compensation(c, signal, l1, l2, step) -> Float[Array, ""]:
    """One step of (5.29)/(5.49).

    ``c(k-1) > 0`` is tested as ``c > step / 2`` and the step down stops at 0: c moves in
    multiples of ``step``, and a float sum of such steps may leave 1e-17 instead of 0.
    """
    up = signal > l1
    down = (signal < l2) & (c > 0.5 * step)
    return jnp.where(up, c + step, jnp.where(down, jnp.maximum(c - step, 0.0), c))


def heuristic_step(params: HeuristicParams, state: HeuristicState, t, readings, q_error):
    """One sample of the heuristic at time t: returns (new state, signal, e).

    ``readings`` (2,): the wrist sensors (counts); ``q_error`` (n,): q - q_d,new (rad).
    The calibration sums grow while ``calibrate[0] <= t < calibrate[1]``; e and its moving
    average are kept from the end of calibration on; c changes from ``start`` on.
    """
    t = jnp.asarray(t, dtype=float)
    in_cal = (t >= params.calibrate[0]) & (t < params.calibrate[1])
    sums = jnp.where(in_cal, state.sums + readings, state.sums)
    count = jnp.where(in_cal, state.count + 1.0, state.count)
    mu = calibration_means(sums, count)
    e = force_deviation(readings, mu)
    after = t >= params.calibrate[1]
    buffer, filled = sma_push(state.buffer, state.filled, e)
    buffer = jnp.where(after, buffer, state.buffer)
    filled = jnp.where(after, filled, state.filled)
    if params.kind == "force":
        signal = jnp.where(after, sma_value(buffer), 0.0)
    else:
        signal = jnp.sum(jnp.asarray(q_error) ** 2)
    l1, l2 = limits_at(params.limits, t + params.time_offset)
    c = jnp.where(
        t >= params.start, update_compensation(state.c, signal, l1, l2, params.step), state.c
    )
    new = HeuristicState(sums=sums, count=count, buffer=buffer, filled=filled, c=c)
    return new, signal, e
