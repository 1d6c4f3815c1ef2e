"""The safety layer's checks, written once for NumPy (the real-time loop) and JAX (the
batched stand-in of the loop): each function takes the array module ``xp`` first.

- :func:`encoder_counts`, :func:`angles_from_counts`: the encoders (Table 3.7) and what a
  reading's angles are (``Reading.q``);
- :func:`encoder_jumps`: joints that moved more than ``max_step`` in one period;
- :func:`still_periods`: per joint, the periods its counts have not changed;
- :func:`outside`: joints beyond their end stops (Table 3.1, tolerance included);
- :func:`torque_band`, :func:`frozen_joints`: the frozen-encoder check (the torque on a
  still joint keeps moving);
- :func:`saturate_counts`: (3.11)/(3.12), every command clipped to its board's limit.
"""


def encoder_counts(xp, q_arm, offset, angle_map_T, resolution):
    """Quantised encoder counts of the arm angles ``q_arm`` plus the start-up ``offset``."""
    return xp.round(((q_arm + offset) @ angle_map_T) / resolution)


def angles_from_counts(counts, resolution, inv_angle_map_T):
    """The arm angles that encoder ``counts`` stand for, rad."""
    return (counts * resolution) @ inv_angle_map_T


def encoder_jumps(xp, q, q_last, max_step):
    """Per joint: moved more than ``max_step`` (rad) since the last reading."""
    return xp.abs(q - q_last) > max_step


def still_periods(xp, counts, counts_last, read_by, still):
    """Per joint: the periods without a change of the counts of a motor that reads it
    (0 when one changed, or for a joint no motor reads)."""
    changed = (counts != counts_last).astype(int)
    joint_changed = read_by.T.astype(int) @ changed > 0
    return xp.where(joint_changed | ~read_by.any(axis=0), 0, still + 1)


def outside(q, lo, hi):
    """Per joint: below ``lo`` or above ``hi``."""
    return (q < lo) | (q > hi)


def torque_band(xp, still, tau, tau_lo, tau_hi):
    """The range of the torque commanded on each joint while it has been still."""
    moving = still > 0
    return xp.where(moving, xp.minimum(tau_lo, tau), tau), xp.where(
        moving, xp.maximum(tau_hi, tau), tau
    )


def frozen_joints(controlled, still, frozen_periods, tau_lo, tau_hi, frozen_torque):
    """Controlled joints whose counts have not changed for ``frozen_periods`` while their
    torque moved by more than ``frozen_torque``."""
    return controlled & (still >= frozen_periods) & (tau_hi - tau_lo > frozen_torque)


def saturate_counts(xp, counts, limits):
    """(3.11)/(3.12): the counts clipped to ``+-limits``, and which motors were over."""
    return xp.clip(counts, -limits, limits), xp.abs(counts) > limits
