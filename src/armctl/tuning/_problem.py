"""What one tuning run evaluates: a law's search space, the plants and the constraints.

One interface, :class:`AbstractProblem`, two final kinds:

* :class:`SimulationProblem`: a continuous or sampled-data scenario, each candidate run
  by :func:`armctl.sim.simulate_batch`;
* :class:`LoopProblem`: an experiment scenario, each candidate run on the batched stand-in
  of its real-time loop (:class:`armctl.tuning.StandIn`).

Hard constraints, never traded against the cost (:meth:`AbstractProblem.score`):

* torque limits: a run whose commanded ``max |u_i|`` exceeds the robot's limit is
  infeasible, as is one that diverges (NaN, out of the joint range, a safety fault);
* the saturation bound (000 eq 5.7) on the law's saturated gain, where it has one;
* positivity where the law declares it, and the law's own checks (its ``__check_init__``);
* for ``energy`` and ``overshoot``: the tracking error over the window stays within
  ``max_error`` (otherwise the cheapest controller is the one that does nothing);
* on the loop: the controller state's Euler step inside the unit circle
  (:func:`armctl.tuning.state_step_radius`).

Objectives (smaller is better), from each run's arrays over ``[window, T]``:
``tracking`` = ``max_i max_t |q_i - q_d,i|`` rad; ``energy`` = ``int sum_i u_i^2 dt`` over the
whole run, N^2 m^2 s; ``overshoot`` = ``max_i`` of :func:`armctl.analysis.overshoot`, rad.
A candidate that fails is data (infeasible, cost inf), never an error.
"""

import abc
from collections.abc import Sequence
from typing import Literal, final

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..control import AbstractController
from ..errors import InputError
from ..references import AbstractJointReference
from ..sim import Plant, SimConfig, Trajectory, simulate_batch, stack
from ._metrics import Metrics, run_metrics, worst_case
from ._space import Gains, Space, law_accepts
from ._standin import StandIn, loop_result, reference_q, run_standin, state_step_radius

OBJECTIVES = ("tracking", "energy", "overshoot")
#: The objectives with a smooth surrogate: what ``--refine`` can follow.
REFINABLE = ("tracking", "energy")
Objective = Literal["tracking", "energy", "overshoot"]
#: A commanded torque beyond the limit by more than this relative margin is infeasible.
TORQUE_RTOL = 1e-9
#: Relative round-off allowed on the saturation bound (a candidate at the bound meets it).
BOUND_RTOL = 1e-12


@final
class Scoring(eqx.Module):
    """How candidates are scored: the objective over ``[window, T]`` s, the tracking bound
    ``max_error`` rad of ``energy``/``overshoot``, the torque limits N m and the saturation
    bound N m of the law's saturated gain (None: the law has none)."""

    objective: Objective
    window: float
    max_error: float
    torque_limits: np.ndarray
    bound: np.ndarray | None


class AbstractProblem(eqx.Module):
    """A tuning problem: the law's search space, the scenario's controller (its held fields
    and model), the reference, the plant family (the nominal plant first), the scoring, and
    the batch size every compiled run is padded to."""

    space: eqx.AbstractVar[Space]
    controller: eqx.AbstractVar[AbstractController]
    reference: eqx.AbstractVar[AbstractJointReference]
    plants: eqx.AbstractVar[tuple[Plant, ...]]
    scoring: eqx.AbstractVar[Scoring]
    batch: eqx.AbstractVar[int]

    def controllers(self, gains: Sequence[Gains]) -> eqx.Module:
        """The scenario's controller with each candidate set, stacked (leading axis)."""
        return stack([self.space.apply(self.controller, g) for g in gains])

    @abc.abstractmethod
    def chunk_metrics(self, gains: Sequence[Gains], members: int) -> Metrics:
        """One batch (``gains`` padded to :attr:`batch`): the worst case over the plant
        family of the first ``members`` candidates (the unit of work of a cluster task)."""

    @abc.abstractmethod
    def trajectories(self, gains: Sequence[Gains]) -> list[Trajectory]:
        """Each candidate's run on the nominal plant (as the search ran it)."""

    @abc.abstractmethod
    def constraints(self, gains: Sequence[Gains]) -> np.ndarray:
        """Which candidates meet the constraints on the gains themselves (bool, (k,))."""

    @abc.abstractmethod
    def refinable(self) -> "SimulationProblem":
        """This problem, where gradient refinement applies; else one line why not."""

    def gain_constraints(self, gains: Sequence[Gains]) -> np.ndarray:
        """Positivity where declared, the saturation bound, the law's own checks."""
        ok = np.ones(len(gains), dtype=bool)
        bound = self.scoring.bound
        for i, g in enumerate(gains):
            for a in self.space.axes:
                v = np.asarray(g[a.name], dtype=float)
                if a.positive and not np.all(v > 0):
                    ok[i] = False
                if a.saturated and bound is not None and np.any(v > bound * (1 + BOUND_RTOL)):
                    ok[i] = False
            ok[i] = ok[i] and law_accepts(self.space.apply(self.controller, g))
        return ok

    def score(self, gains: Sequence[Gains], res: Metrics) -> Metrics:
        """The hard constraints and the objective: ``res`` (the per-candidate metrics) with
        ``feasible`` and ``cost`` (inf where infeasible) added."""
        s = self.scoring
        ok = ~np.asarray(res["bad"], dtype=bool)
        ok &= np.all(np.asarray(res["max_u"]) <= s.torque_limits * (1 + TORQUE_RTOL), axis=-1)
        ok &= np.isfinite(res["tracking"]) & np.isfinite(res["energy"])
        ok &= self.constraints(gains)
        if s.objective != "tracking":
            ok &= np.asarray(res["tracking"]) <= s.max_error
        res["feasible"] = ok
        res["cost"] = np.where(ok, np.asarray(res[s.objective], dtype=float), np.inf)
        return res

    def padded(self, gains: Sequence[Gains]) -> list[Gains]:
        """``gains`` padded with its last entry to a multiple of :attr:`batch`."""
        k = len(gains)
        size = -(-k // self.batch) * self.batch
        return list(gains) + [gains[-1]] * (size - k)


def _member(trajs: Trajectory, i: int) -> Trajectory:
    return jax.tree_util.tree_map(lambda a: a[i], trajs)


@final
class SimulationProblem(AbstractProblem):
    """A simulated scenario: ``config`` the run's settings, from ``(q0, qd0)``."""

    space: Space
    controller: AbstractController
    reference: AbstractJointReference
    plants: tuple[Plant, ...]
    scoring: Scoring
    batch: int
    q0: np.ndarray
    qd0: np.ndarray
    config: SimConfig

    def _run(self, plant: Plant, gains: Sequence[Gains]) -> Trajectory:
        c = self.config
        return simulate_batch(plant, self.controllers(gains), self.reference,
                              jnp.asarray(self.q0), jnp.asarray(self.qd0), t1=c.t1, dt=c.dt,
                              mode=c.mode, rate=c.rate, substeps=c.substeps, solver=c.solver,
                              save_every=c.save_every)  # fmt: skip

    def chunk_metrics(self, gains: Sequence[Gains], members: int) -> Metrics:
        runs = []
        for plant in self.plants:
            tr = self._run(plant, gains)
            t = np.asarray(tr.t, dtype=float)[0]
            w = self.scoring.window
            runs.append(run_metrics(t, tr.q, tr.q_ref, tr.u, tr.diverged_at, w, members))
        return worst_case(runs)

    def trajectories(self, gains: Sequence[Gains]) -> list[Trajectory]:
        trajs = self._run(self.plants[0], self.padded(gains))
        return [_member(trajs, i) for i in range(len(gains))]

    def constraints(self, gains: Sequence[Gains]) -> np.ndarray:
        return self.gain_constraints(gains)

    def refinable(self) -> "SimulationProblem":
        if self.scoring.objective not in REFINABLE:
            raise InputError(
                f"--refine: the '{self.scoring.objective}' objective is not differentiable; "
                f"use one of {', '.join(REFINABLE)}"
            )
        return self


@final
class LoopProblem(AbstractProblem):
    """An experiment scenario on the batched stand-in of its loop (``standin``); the
    controller state's Euler step must have a spectral radius below ``step_radius_max``."""

    space: Space
    controller: AbstractController
    reference: AbstractJointReference
    plants: tuple[Plant, ...]
    scoring: Scoring
    batch: int
    standin: StandIn
    step_radius_max: float = 1.0

    def chunk_metrics(self, gains: Sequence[Gains], members: int) -> Metrics:
        si = self.standin
        ctrls = self.controllers(gains)
        q_ref = reference_q(si)
        runs = []
        for plant in self.plants:
            out = run_standin(si, ctrls, plant)
            t = np.asarray(out["t"], dtype=float)
            fault = np.asarray(out["fault"], dtype=bool)
            first = np.where(fault.any(1), t[np.argmax(fault, axis=1)], np.nan)
            u = np.nan_to_num(out["u"], nan=np.inf)
            q = out["q"]
            w = self.scoring.window
            runs.append(run_metrics(t, q, np.broadcast_to(q_ref, q.shape), u, first, w, members))
        return worst_case(runs)

    def trajectories(self, gains: Sequence[Gains]) -> list[Trajectory]:
        """The *measured* runs (as ``LoopResult.trajectory`` gives them), by the stand-in."""
        si = self.standin
        out = run_standin(si, self.controllers(self.padded(gains)), self.plants[0])
        law, robot = self.controller.law, self.controller.robot  # type: ignore[attr-defined]
        return [
            loop_result(si, out, i, law).trajectory(robot, si.reference, si.chain)
            for i in range(len(gains))
        ]

    def constraints(self, gains: Sequence[Gains]) -> np.ndarray:
        ok = self.gain_constraints(gains)
        padded = self.padded(gains)
        radius = np.concatenate([
            state_step_radius(self.standin, self.controllers(padded[i : i + self.batch]))
            for i in range(0, len(padded), self.batch)
        ])[: len(gains)]  # fmt: skip
        return ok & (radius < self.step_radius_max)

    def refinable(self) -> "SimulationProblem":
        raise InputError(
            "--refine: an experiment scenario's measured run is not differentiable in the "
            "gains (quantised encoders, counts rounded to integers); tune it without --refine"
        )
