"""Scalar figures of merit of one run, as pure functions of a :class:`~armctl.sim.Trajectory`.

Every function reads only the trajectory's arrays (``t``, ``q``, ``q_ref``, ``u``,
``lyapunov``, ...) and returns NumPy values; none of them simulates.  Per-joint
results are arrays of shape ``(n,)``.  Time windows are closed intervals
``[start, stop]`` in seconds; ``stop=None`` means the end of the run ``T``.  An
empty window gives NaN.
"""

import math

import numpy as np

from ..errors import InputError
from ..sim import Trajectory

#: Default settling band, rad (the tracking tolerance the CLI reports).
SETTLE_BAND = 0.01
#: Default tolerance of :func:`lyapunov_nonincreasing`, in the storage function's unit (J):
#: increases below this are integration round-off, not a violated theorem.
LYAPUNOV_TOL = 1e-9


def _arrays(traj: Trajectory, *names: str) -> list[np.ndarray]:
    return [np.asarray(getattr(traj, n), dtype=float) for n in names]


def _window(t: np.ndarray, start: float, stop: float | None) -> np.ndarray:
    """Boolean mask of the samples with ``start <= t <= stop``."""
    if not math.isfinite(start) or (
        stop is not None and not (math.isfinite(stop) and stop >= start)
    ):
        raise InputError(f"time window [{start}, {stop}] is not an interval")
    stop = t[-1] if stop is None else stop  # [start, T] with start > T is empty, not an error
    eps = 1e-9 * max(1.0, abs(float(t[-1])))  # saved times carry round-off
    return (t >= start - eps) & (t <= stop + eps)


def _trapezoid(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Trapezoid-rule integral of y (k, n) over t (k,) along axis 0."""
    dt = np.diff(t)[:, None]
    return np.sum(0.5 * (y[1:] + y[:-1]) * dt, axis=0)


def _per_joint_nan(x: np.ndarray) -> np.ndarray:
    return np.full(x.shape[-1], np.nan)


def window_label(start: float, stop: float | None) -> str:
    """``"[1, T]"`` for the window (1, None); ``"[0.5, 2]"`` for (0.5, 2)."""

    def fmt(v: float) -> str:
        return f"{v:g}"

    return f"[{fmt(start)}, {'T' if stop is None else fmt(stop)}]"


def max_abs_error(traj: Trajectory, start: float = 0.0, stop: float | None = None) -> np.ndarray:
    """``max |q_i - q_ref,i|`` over the samples in ``[start, stop]``, per joint, rad."""
    t, e = np.asarray(traj.t, dtype=float), np.abs(np.asarray(traj.error, dtype=float))
    m = _window(t, start, stop)
    return e[m].max(axis=0) if m.any() else _per_joint_nan(e)


def mean_abs_error(traj: Trajectory, start: float = 0.0, stop: float | None = None) -> np.ndarray:
    """Time average of ``|q_i - q_ref,i|`` over ``[start, stop]``, per joint, rad.

    The average is ``(1 / (t_last - t_first)) * integral |e| dt`` over the samples in
    the window, the integral by the trapezoid rule (so unevenly spaced samples
    are weighted by the time they cover).  A window holding one sample gives
    that sample's ``|e|``.
    """
    t, e = np.asarray(traj.t, dtype=float), np.abs(np.asarray(traj.error, dtype=float))
    m = _window(t, start, stop)
    if not m.any():
        return _per_joint_nan(e)
    tw, ew = t[m], e[m]
    if tw.size == 1 or tw[-1] == tw[0]:
        return ew.mean(axis=0)
    return _trapezoid(ew, tw) / (tw[-1] - tw[0])


def settle_time(traj: Trajectory, band: float = SETTLE_BAND, joints=None) -> float:
    """The first sample time after which every joint error stays within ``band``, s.

    ``t_s = t_k`` for the smallest k with ``|q_i(t_j) - q_ref,i(t_j)| <= band`` for all
    joints i (or those in ``joints``, 0-based) and all samples j >= k.  A run that
    starts inside the band and stays there gives ``t[0]``.  NaN if the last sample
    is outside the band (the run never settles) or the error is NaN.
    """
    if not band > 0:
        raise InputError(f"settling band must be positive, got {band}")
    t, e = np.asarray(traj.t, dtype=float), np.abs(np.asarray(traj.error, dtype=float))
    if joints is not None:
        e = e[:, list(joints)]
    inside = np.all(e <= band, axis=1)  # NaN compares False: never inside
    if not inside.size or not inside[-1]:
        return math.nan
    outside = np.flatnonzero(~inside)
    return float(t[0] if outside.size == 0 else t[outside[-1] + 1])


def _first_reach(e: np.ndarray, atol: float) -> np.ndarray:
    """Per joint: the first sample where the joint has reached its reference (0 for a joint
    that starts on it, -1 for one that never reaches it or whose error is NaN at t_0)."""
    out = np.full(e.shape[1], -1)
    for i in range(e.shape[1]):
        if not np.isfinite(e[0, i]):
            continue
        if abs(e[0, i]) <= atol:
            out[i] = 0
            continue
        crossed = np.flatnonzero(np.sign(e[0, i]) * e[:, i] <= 0)
        out[i] = crossed[0] if crossed.size else -1
    return out


def _overshoot_peaks(traj: Trajectory, atol: float) -> tuple[np.ndarray, np.ndarray]:
    """Per joint: the overshoot (rad) and the sample index of its peak (-1 for none)."""
    e = np.asarray(traj.error, dtype=float)
    reach = _first_reach(e, atol)
    out = np.full(e.shape[1], np.nan)
    peak = np.full(e.shape[1], -1)
    for i, k in enumerate(reach):
        if not np.isfinite(e[0, i]) or abs(e[0, i]) <= atol:
            continue  # NaN, or on the reference from the start: nothing to overshoot
        far = -np.sign(e[0, i]) * e[max(k, 0) :, i]
        if k < 0 or np.all(np.isnan(far)):  # never reached, or diverged right after
            out[i] = 0.0
            continue
        j = int(np.nanargmax(far))
        out[i] = max(0.0, float(far[j]))
        peak[i] = k + j if out[i] > 0 else -1
    return out, peak


def overshoot(traj: Trajectory, relative: bool = False, atol: float = 1e-12) -> np.ndarray:
    """How far each joint goes past its reference after first reaching it, rad.

    With ``e_i(t) = q_i(t) - q_ref,i(t)`` and ``s_i = sign(e_i(t_0))`` the side the
    joint starts on, the first crossing is the first sample k* where
    ``s_i e_i(t_k) <= 0`` (the joint has reached or passed the moving reference).
    The overshoot is

        ``max_{k >= k*} -s_i e_i(t_k)``  (>= 0),

    the largest excursion to the far side of the reference from then on (the
    first peak for an underdamped response; later tracking errors on that side
    count too, so a run that oscillates keeps a large value).  It is 0 for a
    joint that never reaches its reference, and NaN for a joint that starts on
    it (``|e_i(t_0)| <= atol``: there is nothing to overshoot).  With
    ``relative=True`` the result is divided by ``|e_i(t_0)|`` (1.0 = 100 %).
    """
    out, _ = _overshoot_peaks(traj, atol)
    if relative:
        with np.errstate(divide="ignore", invalid="ignore"):  # NaN stays NaN
            out = out / np.abs(np.asarray(traj.error, dtype=float)[0])
    return out


def overshoot_time(traj: Trajectory, atol: float = 1e-12) -> np.ndarray:
    """When each joint's :func:`overshoot` peaks: the sample time of ``max -s_i e_i``, s.

    NaN for a joint with no overshoot (it never passes its reference, or it starts on
    it), so the time of an overshoot of 0 is never reported.
    """
    t = np.asarray(traj.t, dtype=float)
    _, peak = _overshoot_peaks(traj, atol)
    return np.where(peak >= 0, t[np.maximum(peak, 0)], np.nan)


def excursion(traj: Trajectory, atol: float = 1e-12) -> tuple[np.ndarray, np.ndarray]:
    """How far each joint strays from its reference once it has reached it: (rad, s).

    ``max_{k >= k*} |e_i(t_k)|`` with k* the first sample where the joint has reached its
    moving reference (as in :func:`overshoot`; k* = 0 for a joint that starts on it), and
    the sample time of that maximum.  Unlike the overshoot it is defined for every joint:
    for one that starts on its reference it is how far the start-up of the others pushes
    it off; for one that starts off it, it is at least the overshoot (excursions back to
    the starting side count too).  0 rad (time NaN) for a joint that never reaches its
    reference; NaN for an error that is NaN throughout.
    """
    t = np.asarray(traj.t, dtype=float)
    e = np.abs(np.asarray(traj.error, dtype=float))
    k0 = _first_reach(np.asarray(traj.error, dtype=float), atol)
    size = np.zeros(e.shape[1])
    when = np.full(e.shape[1], np.nan)
    for i, k in enumerate(k0):
        if not np.isfinite(e[0, i]):
            size[i] = np.nan
        elif k >= 0 and not np.all(np.isnan(e[k:, i])):
            j = k + int(np.nanargmax(e[k:, i]))
            size[i], when[i] = e[j, i], t[j]
    return size, when


def max_abs_input(traj: Trajectory, applied: bool = False) -> np.ndarray:
    """``max_t |u_i|`` per joint, N m (``applied=True``: after actuator saturation)."""
    (u,) = _arrays(traj, "u_applied" if applied else "u")
    return np.abs(u).max(axis=0)


def integral_abs_input(traj: Trajectory, applied: bool = False) -> np.ndarray:
    """``integral |u_i| dt`` over the run by the trapezoid rule, per joint, N m s."""
    t, u = _arrays(traj, "t", "u_applied" if applied else "u")
    if t.size < 2:
        return np.zeros(u.shape[-1])
    return _trapezoid(np.abs(u), t)


def lyapunov_max_increase(traj: Trajectory) -> float:
    """``max_k (V(t_k+1) - V(t_k))`` of the stored Lyapunov function, J.

    Negative when V strictly decreases at every step; NaN when the controller
    reports no storage function (``traj.lyapunov`` is NaN) or the run has one sample.
    """
    (V,) = _arrays(traj, "lyapunov")
    if V.size < 2 or not np.all(np.isfinite(V)):
        return math.nan
    return float(np.max(np.diff(V)))


def lyapunov_nonincreasing(traj: Trajectory, tol: float = LYAPUNOV_TOL) -> bool:
    """Whether ``V(t_k+1) <= V(t_k) + tol`` at every step (the theorem's claim).

    False where the controller has no storage function (NaN).  See
    :func:`lyapunov_max_increase` for the size of the worst step.
    """
    inc = lyapunov_max_increase(traj)
    return bool(math.isfinite(inc) and inc <= tol)


#: The windows :func:`summary` reports by default: the whole run, after 1 s, after 5 s.
DEFAULT_WINDOWS: tuple[tuple[float, float | None], ...] = ((0.0, None), (1.0, None), (5.0, None))


def summary(
    traj: Trajectory,
    windows=DEFAULT_WINDOWS,
    band: float = SETTLE_BAND,
    lyapunov_tol: float = LYAPUNOV_TOL,
) -> dict:
    """All the metrics above in one JSON-ready dict (lists, floats, bools; NaN kept).

    Error metrics are keyed by :func:`window_label` (``"[1, T]"``).
    """
    t = np.asarray(traj.t, dtype=float)
    n = int(np.asarray(traj.q).shape[-1])
    away, away_at = excursion(traj)
    return {
        "T": float(t[-1]),
        "samples": int(t.size),
        "max_abs_error": {
            window_label(a, b): max_abs_error(traj, a, b).tolist() for a, b in windows
        },
        "mean_abs_error": {
            window_label(a, b): mean_abs_error(traj, a, b).tolist() for a, b in windows
        },
        "settle_band": float(band),
        "settle_time": settle_time(traj, band),
        "settle_time_per_joint": [settle_time(traj, band, [i]) for i in range(n)],
        "overshoot": overshoot(traj).tolist(),
        "overshoot_relative": overshoot(traj, relative=True).tolist(),
        "overshoot_time": overshoot_time(traj).tolist(),
        "excursion": away.tolist(),
        "excursion_time": away_at.tolist(),
        "max_abs_u": max_abs_input(traj).tolist(),
        "max_abs_u_applied": max_abs_input(traj, applied=True).tolist(),
        "integral_abs_u": integral_abs_input(traj).tolist(),
        "lyapunov_nonincreasing": lyapunov_nonincreasing(traj, lyapunov_tol),
        "lyapunov_max_increase": lyapunov_max_increase(traj),
        "lyapunov_initial": float(np.asarray(traj.lyapunov)[0]),
        "lyapunov_final": float(np.asarray(traj.lyapunov)[-1]),
    }
