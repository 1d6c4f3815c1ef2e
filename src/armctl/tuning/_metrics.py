"""Per-candidate metrics of batched runs, the worst case over a plant family, and the
candidates' controllers: shared by the simulated search and the stand-in of the loop."""

import warnings
from typing import Any

import numpy as np

from ..errors import InputError


def run_metrics(traj, window: float, members: int) -> dict[str, np.ndarray]:
    """Vectorised per-member metrics of a batched Trajectory (leading axis B)."""
    t = np.asarray(traj.t, dtype=float)[0]
    e = np.asarray(traj.q, dtype=float) - np.asarray(traj.q_ref, dtype=float)
    u = np.asarray(traj.u, dtype=float)
    mask = t >= window - 1e-9
    if not mask.any():
        raise InputError(f"--window {window:g} s: after the end of the run ({t[-1]:g} s)")
    track = np.max(np.abs(e[:, mask, :]), axis=(1, 2))
    u2 = np.sum(u**2, axis=-1)
    energy = np.sum(0.5 * (u2[:, 1:] + u2[:, :-1]) * np.diff(t), axis=-1)
    # overshoot as armctl.analysis.overshoot, vectorised over members and joints
    e0 = e[:, :1, :]
    s = np.sign(e0)
    crossed = s * e <= 0
    first = np.where(crossed.any(1), np.argmax(crossed, axis=1), e.shape[1])
    k = np.arange(e.shape[1])[None, :, None]
    after = k >= first[:, None, :]
    over = np.where(after, -s * e, -np.inf).max(axis=1)
    over = np.where(crossed.any(1), np.maximum(over, 0.0), 0.0)
    over = np.where(np.abs(e0[:, 0, :]) <= 1e-12, 0.0, over)
    return {
        "tracking": track[:members],
        "energy": energy[:members],
        "overshoot": np.max(over, axis=-1)[:members],
        "max_u": np.max(np.abs(u), axis=1)[:members],
        "diverged": np.isfinite(np.asarray(traj.diverged_at))[:members],
    }


def controllers_for(problem, gains: list[dict[str, np.ndarray]]):
    from ..sim import stack

    """The problem's controller with each gain set, stacked (leading axis: the gain sets)."""
    c: Any = problem.controller
    mods = [
        type(c)(robot=c.robot, alpha=g["alpha"], beta=g["beta"], Kc=g["Kc"], Rc=g["Rc"])
        for g in gains
    ]
    return stack(mods)


def worst_case(runs: list[dict]) -> dict:
    """The worst case over a plant family of per-plant metrics (as :func:`run_metrics`
    gives them): a diverged member's tracking error counts as inf, every metric its
    largest value, ``bad`` where any plant diverged."""
    worst: dict[str, np.ndarray] = {}
    for r in runs:
        r = dict(r)
        r["tracking"] = np.where(r["diverged"], np.inf, r["tracking"])
        if not worst:
            worst = {key: np.array(v, dtype=float) for key, v in r.items()}
        else:
            for key in ("tracking", "energy", "overshoot", "max_u", "diverged"):
                worst[key] = np.maximum(worst[key], np.asarray(r[key], dtype=float))
    return {
        "tracking": worst["tracking"],
        "energy": worst["energy"],
        "overshoot": worst["overshoot"],
        "max_u": worst["max_u"],
        "bad": worst["diverged"] > 0,
    }


def sample_unit(method: str, count: int, dim: int, seed: int) -> np.ndarray:
    """``count`` points of [0, 1]^dim: scrambled Sobol (scipy.stats.qmc) or uniform."""
    if method in ("sobol", "es"):
        from scipy.stats import qmc

        with warnings.catch_warnings():  # a count that is not a power of 2 is still fine
            warnings.simplefilter("ignore")
            return qmc.Sobol(d=dim, scramble=True, seed=seed).random(count)
    return np.random.default_rng(seed).uniform(size=(count, dim))
