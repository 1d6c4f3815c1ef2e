"""The batched search: a global sample of the search space, then a local one around the
best points known.

1. The scenario's own gains (the *baseline*) are evaluated first, in the same setting, and
   not counted in the budget.
2. **Global**: ``(1 - local) * budget`` points of the unit cube (:class:`~armctl.tuning.Space`),
   scrambled Sobol (``sobol``, ``es``) or uniform (``random``).
3. **Local**: the rest, in chunks of ``batch``, around the best points known so far, the
   baseline among them.  ``sobol`` and ``random``: a Gaussian cloud (quasi-random for
   ``sobol``) around the best point, a (1 + lambda) strategy; ``es``: an elitist
   (mu + lambda) evolution strategy, each offspring a Gaussian step from one of the mu best
   points (drawn with log-rank weights).  The step ``sigma`` (unit-cube coordinates) grows by
   1.2 after a chunk that improved the best and shrinks by 0.82 after one that did not.

Ranking: feasible points by cost, then infeasible ones with a finite tracking error by that
error (so a search that has not met the error bound of ``energy``/``overshoot`` yet is
pulled towards it); diverged ones never.  Candidates are simulated in batches; the last
batch is padded to the same size so one compiled run serves the whole search.
"""

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..cluster import Cluster
from ..errors import InputError
from ..progress import Countdown
from ._metrics import METHODS, Metrics, sample_normal, sample_unit
from ._problem import AbstractProblem
from ._space import Gains

#: First step of the local phase, in unit-cube coordinates (a fraction of each range).
SIGMA0 = 0.1
#: Parents of the evolution strategy.
MU = 8
#: Default share of the budget spent around the best points known.
LOCAL = 0.5
#: An evaluator stands in for :func:`evaluate`: ``(problem, gains, each=None) -> Metrics``.
Evaluator = Callable[..., Metrics]


@dataclass
class Evaluation:
    """Every evaluated candidate, in order: gains, objective values, feasibility."""

    gains: list[Gains] = field(default_factory=list)
    cost: list[float] = field(default_factory=list)
    tracking: list[float] = field(default_factory=list)
    energy: list[float] = field(default_factory=list)
    overshoot: list[float] = field(default_factory=list)
    max_u: list[np.ndarray] = field(default_factory=list)
    feasible: list[bool] = field(default_factory=list)
    phase: list[str] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.cost)

    def best_index(self) -> int | None:
        c = np.asarray(self.cost)
        if c.size == 0 or not np.any(np.isfinite(c)):
            return None
        return int(np.nanargmin(np.where(np.isfinite(c), c, np.nan)))

    def history(self) -> np.ndarray:
        """Best cost after each evaluation (inf until a feasible one)."""
        c = np.asarray(self.cost, dtype=float)
        return np.minimum.accumulate(np.where(np.isfinite(c), c, np.inf))

    def record(self, gains: Sequence[Gains], res: Metrics, phase: str) -> None:
        """Append the evaluated ``gains`` and their scored results ``res``."""
        for i, g in enumerate(gains):
            self.gains.append({k: np.asarray(v, dtype=float) for k, v in g.items()})
            self.cost.append(float(res["cost"][i]))
            self.tracking.append(float(res["tracking"][i]))
            self.energy.append(float(res["energy"][i]))
            self.overshoot.append(float(res["overshoot"][i]))
            self.max_u.append(np.asarray(res["max_u"][i]))
            self.feasible.append(bool(res["feasible"][i]))
            self.phase.append(phase)


def _chunk(problem: AbstractProblem, chunk: tuple[list[Gains], int]) -> Metrics:
    """One batch, ``(gains padded to problem.batch, m)``: a cluster task."""
    return problem.chunk_metrics(*chunk)


def evaluate(
    problem: AbstractProblem,
    gains: Sequence[Gains],
    cluster: Cluster | None = None,
    each: Callable[[int], None] | None = None,
) -> Metrics:
    """Simulate every candidate on every plant of the family; worst case per candidate,
    scored (:meth:`AbstractProblem.score`).

    Candidates run in chunks of ``problem.batch`` (the last padded: one compiled batch
    size), here or on ``cluster`` (:class:`armctl.cluster.Cluster`, the same chunks, so
    the same results); ``each(m)`` is called as each chunk of ``m`` candidates finishes.
    A :class:`~armctl.cluster.ClusterError` carries the scored candidates finished
    before it as ``partial = (gains, result)``."""
    from ..cluster import LOCAL as HERE
    from ..cluster import ClusterError

    B = problem.batch
    chunks = []
    for start in range(0, len(gains), B):
        part = list(gains[start : start + B])
        chunks.append((part + [part[-1]] * (B - len(part)), len(part)))
    try:
        tally = None if each is None else (lambda i: each(chunks[i][1]))
        parts = (cluster or HERE).map(_chunk, chunks, shared=problem, each=tally)
    except ClusterError as err:
        n = sum(m for _, m in chunks[: len(err.done)])
        err.partial = (gains[:n], _scored(problem, gains[:n], err.done)) if n else None
        raise
    return _scored(problem, gains, parts)


def _scored(problem: AbstractProblem, gains: Sequence[Gains], parts: list[Metrics]) -> Metrics:
    res = {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}
    return problem.score(gains, res)


def ranking(cost, tracking) -> np.ndarray:
    """Indices ranked: feasible (finite cost) by cost, then infeasible ones with a finite
    tracking error by that error; diverged ones (no finite tracking) left out."""
    cost = np.asarray(cost, dtype=float)
    track = np.asarray(tracking, dtype=float)
    feas = np.isfinite(cost)
    tier = np.where(feas, 0, np.where(np.isfinite(track), 1, 2))
    key = np.where(feas, cost, track)
    order = np.lexsort((key, tier))
    return order[tier[order] < 2]


def feasibility_first(ev: Evaluation) -> np.ndarray:
    """:func:`ranking` of the candidates of ``ev``."""
    return ranking(ev.cost, ev.tracking)


def ranked_points(
    ev: Evaluation, baseline: Gains | None = None, base: Metrics | None = None
) -> list[Gains]:
    """The points known, best first (:func:`ranking`): the candidates of ``ev`` and, when
    given, the baseline ``baseline`` with its scored result ``base``."""
    gains, cost, track = list(ev.gains), list(ev.cost), list(ev.tracking)
    if baseline is not None and base is not None:
        gains.insert(0, baseline)
        cost.insert(0, float(base["cost"]))
        track.insert(0, float(base["tracking"]))
    return [gains[i] for i in ranking(cost, track)]


def _rank_key(cost: float, tracking: float) -> tuple[int, float]:
    if math.isfinite(cost):
        return (0, cost)
    return (1, tracking) if math.isfinite(tracking) else (3, math.inf)


def _best_key(ev: Evaluation, base: Metrics | None) -> tuple[int, float]:
    keys = [_rank_key(c, t) for c, t in zip(ev.cost, ev.tracking)]
    if base is not None:
        keys.append(_rank_key(float(base["cost"]), float(base["tracking"])))
    return min(keys, default=(3, math.inf))


def _best(ev: Evaluation) -> str:
    h = ev.history()
    c = float(h[-1]) if h.size else math.inf
    return "none feasible" if not math.isfinite(c) else f"{c:.4g}"


def search(
    problem: AbstractProblem,
    budget: int,
    method: str = "sobol",
    seed: int = 0,
    baseline: Gains | None = None,
    local: float = LOCAL,
    mu: int = MU,
    sigma0: float = SIGMA0,
    say: Callable[[str], None] | None = None,
    evaluator: Evaluator | None = None,
    clock: Callable[[], float] = time.perf_counter,
) -> tuple[Evaluation, Metrics | None]:
    """Spend ``budget`` candidate evaluations (see the module text); returns every
    evaluation and the baseline's scored result (``None`` without a baseline).

    ``local``: the share of the budget spent around the best points known.
    ``evaluator(problem, gains, each=...)`` stands in for :func:`evaluate` (it may call
    ``each(m)`` as each chunk of ``m`` candidates finishes).  ``say`` gets a line per
    chunk of the global sample and per local step: the candidates evaluated and about how
    long the rest takes (the mean time per candidate so far, by ``clock`` in seconds, the
    baseline's compilation left out)."""
    if method not in METHODS:
        raise InputError(f"--method: '{method}' is not one of {', '.join(METHODS)}")
    if budget < 1:
        raise InputError(f"--budget must be at least 1, got {budget}")
    if not 0.0 <= local <= 1.0:
        raise InputError(f"--local must be in [0, 1], got {local}")
    say = say or (lambda s: None)
    run = evaluate if evaluator is None else evaluator
    space = problem.space
    ev = Evaluation()
    base = None
    if baseline is not None:
        r = run(problem, [baseline])
        base = {k: np.asarray(v)[0] for k, v in r.items()}
    n_local = int(round(local * budget))
    n_global = budget - n_local
    t0 = time.perf_counter()
    count = Countdown(budget, clock)

    def counted(gains: list[Gains], lines: bool) -> Metrics:
        """``run`` on candidates of the budget, counted; a line per chunk if ``lines``."""
        target = count.done + len(gains)

        def each(m: int) -> None:
            count.add(m)
            if lines:
                say(f"candidates {count.done} of {budget} evaluated{count.left_text()}")

        res = run(problem, gains, each=each)
        if count.done < target:  # an evaluator that does not report its chunks
            each(target - count.done)
        return res

    if n_global:
        gains = space.from_unit(sample_unit(method, n_global, space.dim, seed))
        ev.record(gains, counted(gains, True), "random" if method == "random" else "sobol")
        say(f"{len(ev)} candidates in {time.perf_counter() - t0:.1f} s; best {_best(ev)}")
    rng = np.random.default_rng(seed + 1)
    sigma, step = sigma0, 0
    label = "ES generation" if method == "es" else "local step"
    while len(ev) < budget:
        k = min(problem.batch, budget - len(ev))
        pool = ranked_points(ev, baseline, base)[: mu if method == "es" else 1]
        if method == "sobol":
            z = sample_normal("sobol", k, space.dim, seed + 1 + step)
        else:
            z = rng.standard_normal((k, space.dim))
        if not pool:  # nothing ranked yet: keep sampling the whole cube
            u = rng.uniform(size=(k, space.dim))
        else:
            parents = np.clip(np.array([space.to_unit(g) for g in pool]), 0.0, 1.0)
            w = np.log(len(pool) + 0.5) - np.log(np.arange(1, len(pool) + 1))
            w /= w.sum()
            pick = parents[rng.choice(len(pool), size=k, p=w)]
            u = np.clip(0.5 * (pick + w @ parents) + sigma * z, 0.0, 1.0)
        gains = space.from_unit(u)
        before = _best_key(ev, base)
        ev.record(gains, counted(gains, False), "es" if method == "es" else "local")
        step += 1
        sigma *= 1.2 if _best_key(ev, base) < before else 0.82
        sigma = float(np.clip(sigma, 0.005, 0.5))
        say(
            f"{label} {step}: candidates {len(ev)} of {budget} evaluated, sigma {sigma:.3g}, "
            f"best {_best(ev)}{count.left_text()}"
        )
    return ev, base
