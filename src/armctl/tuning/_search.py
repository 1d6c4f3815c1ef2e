"""Gain tuning by batched simulation: quasi-random (Sobol) or random search, then an
elitist (mu + lambda) evolution strategy, over the saturated PBC's gains (000 Theorem 4.3).

The search space is per-joint ``alpha, beta, K_c, R_c`` (diagonal gains), log-uniform
between bounds.  Hard constraints, never traded against the cost:

* positivity: every gain is ``10**x`` of a bounded ``x``;
* the saturation bound on alpha (000 eq 5.7): ``alpha_i <= alpha_bound_i`` from
  :func:`armctl.control.alpha_bound` on the controller's model and reference, the upper
  end of the alpha range (so every candidate meets it by construction);
* torque limits: a run whose commanded ``max |u_i|`` exceeds the robot's limit is
  infeasible, as is one that diverges (NaN or out of the joint range);
* for ``energy`` and ``overshoot``: the tracking error over the window stays within
  ``max_error`` (otherwise the cheapest controller is the one that does nothing).

Objectives (smaller is better), from each run's arrays over ``[window, T]``:

* ``tracking``: ``max_i max_t |q_i - q_d,i|``, rad;
* ``energy``: ``int sum_i u_i^2 dt`` over the whole run, N^2 m^2 s;
* ``overshoot``: ``max_i`` of :func:`armctl.analysis.overshoot`, rad.

Robust tuning evaluates every candidate on a family of plants (mass scale and viscous
damping drawn by Sobol in a box, plus the nominal plant) and scores the worst member.
Candidates are simulated in batches with :func:`armctl.sim.simulate_batch`; the last
batch is padded to the same size so one compiled run serves the whole search.
"""

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import jax.numpy as jnp
import numpy as np

from ..errors import InputError, ScenarioError
from ..progress import Countdown
from ._metrics import controllers_for, run_metrics, sample_unit, worst_case

OBJECTIVES = ("tracking", "energy", "overshoot")
METHODS = ("sobol", "random", "es")
GAINS = ("alpha", "beta", "Kc", "Rc")
#: log10 ranges of beta, K_c, R_c (per joint) and of alpha as a fraction of its bound.
DEFAULT_RANGES = {
    "alpha": (math.log10(0.05), 0.0),
    "beta": (0.0, math.log10(300.0)),
    "Kc": (-3.0, 2.0),
    "Rc": (-3.0, math.log10(2.0)),
}
#: Experiment scenarios (the hardware plant): wider beta, K_c, R_c ranges, so that the
#: experiment gains (5.14) (beta up to 400, K_c up to 200, R_c down to 1e-5) lie inside.
EXPERIMENT_RANGES = {
    "alpha": DEFAULT_RANGES["alpha"],
    "beta": (0.0, 3.0),
    "Kc": (-3.0, 3.0),
    "Rc": (-5.0, math.log10(2.0)),
}
#: A commanded torque beyond the limit by more than this relative margin is infeasible.
TORQUE_RTOL = 1e-9


@dataclass(frozen=True)
class Space:
    """log10 bounds per gain and joint: ``lo[g]``, ``hi[g]`` arrays of shape (n,)."""

    lo: dict[str, np.ndarray]
    hi: dict[str, np.ndarray]
    n: int

    @property
    def dim(self) -> int:
        return 4 * self.n

    def from_unit(self, u: np.ndarray) -> list[dict[str, np.ndarray]]:
        """Points of the unit cube (k, 4n) to gain dicts."""
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        out = []
        for row in u:
            g = {}
            for i, name in enumerate(GAINS):
                x = row[i * self.n : (i + 1) * self.n]
                g[name] = 10.0 ** (self.lo[name] + x * (self.hi[name] - self.lo[name]))
            out.append(g)
        return out

    def to_unit(self, gains: dict[str, np.ndarray]) -> np.ndarray:
        parts = []
        for name in GAINS:
            x = np.log10(np.asarray(gains[name], dtype=float))
            parts.append((x - self.lo[name]) / (self.hi[name] - self.lo[name]))
        return np.concatenate(parts)


def default_space(alpha_max: np.ndarray, ranges=None) -> Space:
    r = dict(DEFAULT_RANGES if ranges is None else ranges)
    a = np.asarray(alpha_max, dtype=float)
    if not np.all(a > 0):
        raise InputError(
            f"tune: the saturation bound on alpha is not positive ({np.round(a, 4).tolist()}): "
            "gravity and feed-forward already use the whole torque limit"
        )
    n = a.size
    lo = {k: np.full(n, v[0]) for k, v in r.items()}
    hi = {k: np.full(n, v[1]) for k, v in r.items()}
    lo["alpha"] = lo["alpha"] + np.log10(a)
    hi["alpha"] = hi["alpha"] + np.log10(a)
    return Space(lo=lo, hi=hi, n=n)


@dataclass
class Evaluation:
    """Every evaluated candidate, in order: gains, objective values, feasibility."""

    gains: list[dict[str, np.ndarray]] = field(default_factory=list)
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


@dataclass(frozen=True)
class Problem:
    """What one tuning run evaluates: the scenario's pieces and the search's settings."""

    plants: list  # the family (the nominal plant first)
    controller: object  # the scenario's SaturatedPBC (its model and static fields)
    reference: object
    q0: np.ndarray
    qd0: np.ndarray
    sim: dict
    objective: str
    window: float
    max_error: float
    torque_limits: np.ndarray
    alpha_max: np.ndarray
    batch: int = 32
    #: experiment scenarios: the batched stand-in of the real-time loop
    #: (:class:`armctl.tuning._experiment.StandIn`); ``None`` for simulations
    standin: Any = None
    #: sampled-data stability: ``|1 - T_s R_c,i (alpha_i beta_i + K_c,i)|`` must stay below
    #: this (the x_c Euler step, docs/tuning.md "Tuning against the hardware plant")
    xc_factor_max: float | None = None
    #: log10 ranges of the search space (``None``: :data:`DEFAULT_RANGES`)
    ranges: dict | None = None


def chunk_metrics(problem: Problem, chunk: tuple[list[dict[str, np.ndarray]], int]) -> dict:
    """One batch: ``chunk = (gains padded to problem.batch, m)``; the worst case over the
    family of the first ``m`` candidates (the unit of work of a cluster task)."""
    from ..sim import simulate_batch

    padded, m = chunk
    if problem.standin is not None:  # an experiment scenario: the loop's batched stand-in
        from ._standin import chunk_metrics as loop_chunk

        return loop_chunk(problem, chunk)
    keep = ("t1", "dt", "mode", "rate", "substeps", "solver", "save_every")
    kw = {key: v for key, v in problem.sim.items() if key in keep}
    ctrls = controllers_for(problem, padded)
    runs = []
    for plant in problem.plants:
        traj = simulate_batch(
            plant,
            ctrls,
            problem.reference,
            jnp.asarray(problem.q0),
            jnp.asarray(problem.qd0),
            **kw,
        )
        runs.append(run_metrics(traj, problem.window, m))
    return worst_case(runs)


def evaluate(
    problem: Problem,
    gains: list[dict[str, np.ndarray]],
    cluster=None,
    each: Callable[[int], None] | None = None,
) -> dict:
    """Simulate every candidate on every plant of the family; worst case per candidate.

    Candidates run in chunks of ``problem.batch`` (the last padded: one compiled batch
    size), here or on ``cluster`` (:class:`armctl.cluster.Cluster`, the same chunks, so
    the same results); ``each(m)`` is called as each chunk of ``m`` candidates finishes.
    A :class:`~armctl.cluster.ClusterError` carries the scored candidates finished
    before it as ``partial = (gains, result)``."""
    from ..cluster import LOCAL, ClusterError

    B = problem.batch
    chunks = []
    for start in range(0, len(gains), B):
        chunk = gains[start : start + B]
        chunks.append((chunk + [chunk[-1]] * (B - len(chunk)), len(chunk)))
    try:
        tally = None if each is None else (lambda i: each(chunks[i][1]))
        parts = (cluster or LOCAL).map(chunk_metrics, chunks, shared=problem, each=tally)
    except ClusterError as err:
        n = sum(m for _, m in chunks[: len(err.done)])
        err.partial = (gains[:n], _scored(problem, gains[:n], err.done)) if n else None
        raise
    return _scored(problem, gains, parts)


def _scored(problem: Problem, gains: list, parts: list[dict]) -> dict:
    res = {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}
    return score(problem, gains, res)


def score(problem, gains: list[dict[str, np.ndarray]], res: dict) -> dict:
    """The hard constraints and the objective: adds ``feasible`` and ``cost`` (inf when
    infeasible) to the per-candidate metrics ``res`` (tracking, energy, overshoot,
    max_u (k, n), bad)."""
    lim = np.asarray(problem.torque_limits, dtype=float)
    ok = ~np.asarray(res["bad"], dtype=bool)
    ok &= np.all(np.asarray(res["max_u"]) <= lim * (1 + TORQUE_RTOL), axis=-1)
    ok &= np.isfinite(res["tracking"]) & np.isfinite(res["energy"])
    alpha = np.array([g["alpha"] for g in gains])
    ok &= np.all(alpha <= problem.alpha_max * (1 + 1e-12), axis=-1)
    ok &= np.all(np.array([[np.all(g[k] > 0) for k in GAINS] for g in gains]), axis=-1)
    if problem.objective != "tracking":
        ok &= np.asarray(res["tracking"]) <= problem.max_error
    xc_max = getattr(problem, "xc_factor_max", None)  # duck-typed problems have none
    if xc_max is not None:
        from ._standin import xc_euler_factor

        Ts = 1.0 / float(problem.sim["rate"])
        f = np.array([np.abs(xc_euler_factor(g, Ts)) for g in gains]).reshape(len(gains), -1)
        ok &= np.all(f < xc_max, axis=-1)
    res["feasible"] = ok
    res["cost"] = np.where(ok, np.asarray(res[problem.objective], dtype=float), np.inf)
    return res


def record_candidates(ev: Evaluation, gains, res, phase: str) -> None:
    """Append the evaluated ``gains`` and their results ``res`` to ``ev``."""
    for i, g in enumerate(gains):
        ev.gains.append({k: np.asarray(v, dtype=float) for k, v in g.items()})
        ev.cost.append(float(res["cost"][i]))
        ev.tracking.append(float(res["tracking"][i]))
        ev.energy.append(float(res["energy"][i]))
        ev.overshoot.append(float(res["overshoot"][i]))
        ev.max_u.append(np.asarray(res["max_u"][i]))
        ev.feasible.append(bool(res["feasible"][i]))
        ev.phase.append(phase)


def search(
    problem: Problem,
    space: Space,
    budget: int,
    method: str = "sobol",
    seed: int = 0,
    baseline: dict[str, np.ndarray] | None = None,
    es_fraction: float = 0.5,
    mu: int = 8,
    sigma0: float = 0.15,
    say: Callable[[str], None] | None = None,
    evaluator: Callable[..., dict] | None = None,
    clock: Callable[[], float] = time.perf_counter,
) -> tuple[Evaluation, dict | None]:
    """Spend ``budget`` candidate evaluations; returns every evaluation and the baseline's
    result (the scenario's own gains, evaluated first and not counted in the budget).

    ``evaluator(problem, gains, each=...)`` stands in for :func:`evaluate` (it may call
    ``each(m)`` as each chunk of ``m`` candidates finishes).  ``say`` gets a line per
    chunk of the first sample and per ES generation: the candidates evaluated and about
    how long the rest takes (the mean time per candidate so far, by ``clock`` in seconds,
    the baseline's compilation left out)."""
    if method not in METHODS:
        raise InputError(f"--method: '{method}' is not one of {', '.join(METHODS)}")
    if budget < 1:
        raise InputError(f"--budget must be at least 1, got {budget}")
    say = say or (lambda s: None)
    run = evaluate if evaluator is None else evaluator
    ev = Evaluation()
    base = None
    if baseline is not None:
        b = {k: np.asarray(v, dtype=float) for k, v in baseline.items()}
        r = run(problem, [b])
        base = {k: (np.asarray(v)[0]) for k, v in r.items()}
    n_init = budget if method != "es" else max(1, int(round(budget * (1 - es_fraction))))
    t0 = time.perf_counter()
    count = Countdown(budget, clock)

    def counted(gains: list, lines: bool) -> dict:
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

    u = sample_unit(method, n_init, space.dim, seed)
    gains = space.from_unit(u)
    record_candidates(ev, gains, counted(gains, True), method if method != "es" else "sobol")
    say(f"{len(ev)} candidates in {time.perf_counter() - t0:.1f} s; best {_best(ev)}")
    if method == "es":
        rng = np.random.default_rng(seed + 1)
        lam = problem.batch
        sigma = sigma0
        gen = 0
        while len(ev) < budget:
            k = min(lam, budget - len(ev))
            idx = feasibility_first(ev)[:mu]
            if idx.size == 0:  # nothing ranked yet: keep sampling
                u = rng.uniform(size=(k, space.dim))
            else:
                parents = np.array([space.to_unit(ev.gains[i]) for i in idx])
                w = np.log(idx.size + 0.5) - np.log(np.arange(1, idx.size + 1))
                centre = (w / w.sum()) @ parents
                pick = parents[rng.integers(0, idx.size, size=k)]
                mix = 0.5 * (pick + centre)
                u = np.clip(mix + sigma * rng.standard_normal((k, space.dim)), 0, 1)
            gains = space.from_unit(u)
            before = _rank_key(ev, feasibility_first(ev)[:1])
            record_candidates(ev, gains, counted(gains, False), "es")
            gen += 1
            improved = _rank_key(ev, feasibility_first(ev)[:1]) < before
            sigma = sigma * (1.2 if improved else 0.82)
            sigma = float(np.clip(sigma, 0.005, 0.5))
            say(
                f"ES generation {gen}: candidates {len(ev)} of {budget} evaluated, sigma "
                f"{sigma:.3g}, best {_best(ev)}{count.left_text()}"
            )
    return ev, base


def feasibility_first(ev: Evaluation) -> np.ndarray:
    """Indices ranked for parent selection: feasible candidates by cost, then infeasible
    ones with a finite tracking error by that error (so a search that has not met the
    error bound of ``energy``/``overshoot`` yet is pulled towards it), diverged ones never."""
    cost = np.asarray(ev.cost, dtype=float)
    track = np.asarray(ev.tracking, dtype=float)
    feas = np.isfinite(cost)
    tier = np.where(feas, 0, np.where(np.isfinite(track), 1, 2))
    key = np.where(feas, cost, track)
    order = np.lexsort((key, tier))
    return order[tier[order] < 2]


def _rank_key(ev: Evaluation, idx: np.ndarray) -> tuple[int, float]:
    if idx.size == 0:
        return (3, math.inf)
    i = int(idx[0])
    if math.isfinite(ev.cost[i]):
        return (0, ev.cost[i])
    return (1, ev.tracking[i])


def _best_cost(ev: Evaluation) -> float:
    h = ev.history()
    return float(h[-1]) if h.size else math.inf


def _best(ev: Evaluation) -> str:
    c = _best_cost(ev)
    return "none feasible" if not math.isfinite(c) else f"{c:.4g}"


def plant_family(
    plant, count: int, mass_range: float, viscous_max: float, seed: int
) -> tuple[list, list[tuple[float, float]]]:
    """The nominal plant and ``count - 1`` perturbed ones: mass scale in
    ``[1 - mass_range, 1 + mass_range]`` and viscous damping in ``[0, viscous_max]``
    (every joint the same, N m s/rad) drawn by Sobol, the box's two extreme corners first."""
    from ..scenario import scale_mass
    from ..sim import Plant

    if count < 1:
        raise InputError(f"--robust must be at least 1, got {count}")
    if not (0 <= mass_range < 1) or viscous_max < 0:
        raise InputError("--mass-range must be in [0, 1) and --viscous-max non-negative")
    n = plant.n
    corners = [(1 - mass_range, viscous_max), (1 + mass_range, 0.0), (1 + mass_range, viscous_max)]
    pts = [(1.0, None)] + corners
    if count > len(pts):
        u = sample_unit("sobol", count - len(pts), 2, seed + 7)
        pts += [(1 - mass_range + 2 * mass_range * a, viscous_max * b) for a, b in u]
    base_visc = np.broadcast_to(np.asarray(plant.viscous, dtype=float), (n,))
    fam = []
    for s, v in pts[:count]:
        if v is None:
            fam.append(
                Plant(
                    robot=plant.robot,
                    viscous=jnp.asarray(base_visc),
                    coulomb=jnp.broadcast_to(plant.coulomb, (n,)),
                    coulomb_velocity=plant.coulomb_velocity,
                    saturate=plant.saturate,
                    sensors=plant.sensors,
                )
            )
            continue
        fam.append(
            Plant(
                robot=scale_mass(plant.robot, float(s)),
                viscous=jnp.asarray(base_visc + v),
                coulomb=jnp.broadcast_to(plant.coulomb, (n,)),
                coulomb_velocity=plant.coulomb_velocity,
                saturate=plant.saturate,
                sensors=plant.sensors,
            )
        )
    return fam, [(1.0, 0.0)] + [(float(s), float(v)) for s, v in pts[1:count]]


def check_tunable(setup, objective: str, batch: int, scn=None) -> None:
    """Refuse, with one line, what this search cannot tune (before any work)."""
    from ..control import SaturatedPBC

    if objective not in OBJECTIVES:
        raise InputError(f"--objective: '{objective}' is not one of {', '.join(OBJECTIVES)}")
    ctrl = setup.controller
    if not isinstance(ctrl, SaturatedPBC):
        raise ScenarioError(
            f"tune: the controller is '{ctrl.law}'; only the saturated PBC "
            '(type = "saturated_pbc") is tunable'
        )
    if setup.sim.get("mode") not in ("continuous", "sampled", "experiment"):
        raise ScenarioError(f"tune: mode '{setup.sim.get('mode')}' is not tunable")
    if setup.sim.get("mode") == "experiment" and scn is not None:
        from ._standin import check_standin

        check_standin(scn)
    if setup.sim.get("adaptive"):
        raise ScenarioError("tune: adaptive steps are not batchable; use fixed steps")
    if batch < 1:
        raise InputError(f"--batch must be at least 1, got {batch}")


def problem_from_setup(
    setup,
    objective: str,
    window: float,
    max_error: float,
    batch: int,
    family: list | None = None,
    samples: int = 301,
    scn=None,
) -> Problem:
    """A :class:`Problem` from a built scenario; refuses laws this search cannot tune.

    An experiment scenario (``mode = "experiment"``, needs ``scn``) is evaluated on the
    batched stand-in of its real-time loop (:mod:`armctl.tuning._experiment`), with two
    more constraints: alpha within both the bound (5.7) and the scenario's own alpha, and
    the x_c Euler step inside the unit circle at the loop's rate."""
    from ..control import alpha_bound

    check_tunable(setup, objective, batch)
    ctrl = setup.controller
    span = setup.period or setup.sim["t1"]
    t = jnp.linspace(0.0, span, samples)
    bound = np.asarray(alpha_bound(ctrl.robot, setup.reference, t)["alpha"], dtype=float)
    extra: dict[str, Any] = {}
    if setup.sim.get("mode") == "experiment":
        from ._standin import backend_plant, standin_from_experiment

        if scn is None:
            raise InputError("tune: an experiment scenario needs scn= (its [hardware] table)")
        extra["standin"] = standin_from_experiment(scn, setup)
        family = [backend_plant(p) for p in (family or [setup.plant])]
        bound = np.minimum(bound, np.asarray(ctrl.alpha, dtype=float))
        extra["xc_factor_max"] = 1.0
        extra["ranges"] = EXPERIMENT_RANGES
    return Problem(
        plants=family or [setup.plant],
        controller=ctrl,
        reference=setup.reference,
        q0=np.asarray(setup.q0, dtype=float),
        qd0=np.asarray(setup.qd0, dtype=float),
        sim=dict(setup.sim),
        objective=objective,
        window=float(window),
        max_error=float(max_error),
        torque_limits=np.asarray(setup.plant.robot.torque_limits, dtype=float),
        alpha_max=bound,
        batch=int(batch),
        **extra,
    )
