"""Per-candidate metrics of batched runs, the worst case over a plant family, and the
unit-cube samples: shared by the simulated search and the stand-in of the loop."""

import warnings

import numpy as np

from ..errors import InputError

#: Per-candidate results, each an array with the candidates on its leading axis:
#: ``tracking``, ``energy``, ``overshoot`` (k,), ``max_u`` (k, n), ``bad`` (k,) and, once
#: scored, ``feasible`` and ``cost``.
Metrics = dict[str, np.ndarray]
METHODS = ("sobol", "random", "es")


def run_metrics(t, q, q_ref, u, diverged_at, window: float, members: int) -> Metrics:
    """Vectorised per-member metrics of batched runs (leading axis B): times ``t`` (k,),
    angles ``q`` and their reference ``q_ref`` (B, k, n) rad, torques ``u`` (B, k, n) N m,
    and when each diverged ``diverged_at`` (B,) s (NaN: it completed).  A diverged member's
    non-finite samples give non-finite metrics, silently: a failed candidate is data."""
    with np.errstate(invalid="ignore", over="ignore"):
        return _run_metrics(t, q, q_ref, u, diverged_at, window, members)


def _run_metrics(t, q, q_ref, u, diverged_at, window: float, members: int) -> Metrics:
    t = np.asarray(t, dtype=float)
    e = np.asarray(q, dtype=float) - np.asarray(q_ref, dtype=float)
    u = np.asarray(u, dtype=float)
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
        "diverged": np.isfinite(np.asarray(diverged_at, dtype=float))[:members],
    }


def worst_case(runs: list[Metrics]) -> Metrics:
    """The worst case over a plant family of per-plant metrics (as :func:`run_metrics`
    gives them): a diverged member's tracking error counts as inf, every metric its
    largest value, ``bad`` where any plant diverged."""
    worst: Metrics = {}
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


def sample_normal(method: str, count: int, dim: int, seed: int) -> np.ndarray:
    """``count`` standard normal points of R^dim: the inverse normal CDF of scrambled Sobol
    points for ``sobol`` (quasi-random, as the method's global phase), pseudo-random else."""
    if method == "sobol":
        from scipy.stats import norm

        u = sample_unit("sobol", count, dim, seed)
        return norm.ppf(np.clip(u, 1e-12, 1 - 1e-12))
    return np.random.default_rng(seed).standard_normal((count, dim))
