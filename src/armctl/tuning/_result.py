"""What a tuning run returns: :class:`TuneResult`, which saves itself."""

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._io import make_out, write_json, write_npz, write_text
from ..cluster import ClusterError
from ..errors import TuningFailed
from . import _report as report
from ._metrics import Metrics
from ._search import Evaluation

#: What a tuning folder holds; an existing one is not overwritten without force.
TUNE_FILES = ("tuning.json", "samples.npz", "tuned.toml", "winner.npz")
#: What ``status`` may be (see :class:`TuneResult`).
STATUSES = ("tuned", "baseline_better", "infeasible", "incomplete")


@dataclass(frozen=True)
class TuneResult:
    """A finished (or partly finished) tuning run.

    ``record``: the report (``tuning.json``); ``status``: ``"tuned"`` (the winner beats the
    scenario's gains), ``"baseline_better"`` (no candidate does; nothing written as tuned
    unless ``accept_worse``), ``"infeasible"`` (no point met the constraints) or
    ``"incomplete"`` (a cluster failed; what finished is kept).  ``samples``: every
    candidate (``samples.npz``); ``winner_arrays``: the winner's run (``winner.npz``);
    ``tuned_toml``: the tuned scenario's text.
    """

    record: dict[str, Any]
    samples: dict[str, np.ndarray] = field(repr=False)
    winner_arrays: dict[str, np.ndarray] | None = field(default=None, repr=False)
    tuned_toml: str | None = field(default=None, repr=False)
    evaluation: Evaluation | None = field(default=None, repr=False)
    baseline: Metrics | None = field(default=None, repr=False)

    @property
    def status(self) -> str:
        return str(self.record["status"])

    def summary(self) -> str:
        """What ``armctl tune`` prints: the winner's cost, the scenario's own, and the tuned
        gains per joint (with the saturation bound where the law has one)."""
        rec = self.record
        objective, lines = rec["objective"], []
        best, base = rec["best"], rec["baseline"]
        if best is not None:
            lines.append(
                f"{rec['scenario_name']}: {objective} = {best['cost']:.5g} after "
                f"{rec['evaluations']} candidates ({rec['feasible']} feasible) in "
                f"{rec['wall_time_s']:.1f} s"
            )
        if base is not None:
            cost = "inf (infeasible)" if base["cost"] is None else f"{base['cost']:.5g}"
            infeasible = "" if base["feasible"] else " (infeasible)"
            lines.append(f"scenario's own gains: {objective} = {cost}{infeasible}")
        rows = dict(rec.get("tuned_gains", {}))
        if rec["saturation_bound"] is not None:
            rows[f"bound ({rec['saturated_gain']}, 5.7)"] = rec["saturation_bound"]
        if rows:
            n = max(np.atleast_1d(np.asarray(v)).size for v in rows.values())
            width = max([10, *map(len, rows)])
            lines.append(" " * width + "".join(f"{f'q{i + 1}':>12s}" for i in range(n)))
            for k, v in rows.items():
                values = np.atleast_1d(np.asarray(v, dtype=float))
                lines.append(f"{k:{width}s}" + "".join(f"{x:>12.5g}" for x in values))
        return "\n".join(lines)

    def figures(self) -> dict[str, Any]:
        ev, base = self.evaluation, self.baseline
        if ev is None or not len(ev):
            return {}
        best = ev.best_index()
        cost = None if base is None else float(base["cost"])
        return {
            "history.png": report.plot_history(ev, None, self.record["objective"], cost),
            "tradeoff.png": report.plot_tradeoff(ev, None, best, base),
        }

    def save(self, out: str | Path, *, figures: bool = True) -> list[str]:
        """The report, the samples, the winner's run, the tuned scenario and the figures."""
        out = make_out(Path(out))
        written = []
        if len(self.samples.get("cost", [])):
            write_npz(out / "samples.npz", self.samples)
            written.append("samples.npz")
        if self.winner_arrays is not None:
            write_npz(out / "winner.npz", self.winner_arrays)
            written.append("winner.npz")
        if self.tuned_toml is not None:
            write_text(out / "tuned.toml", self.tuned_toml)
            written.append("tuned.toml")
        write_json(out / "tuning.json", self.record)
        written.insert(0, "tuning.json")
        if figures:
            for name, fig in self.figures().items():
                fig.savefig(out / name, dpi=120)
                written.append(name)
        return written

    def check(self) -> "TuneResult":
        """``self``, unless no point met the constraints (:class:`~armctl.errors.TuningFailed`)."""
        if self.status == "infeasible":
            raise TuningFailed(
                f"tune: none of the {self.record['evaluations']} candidates met the constraints",
                partial=self,
            )
        return self


def candidate(ev: Evaluation, i: int) -> dict[str, Any]:
    """Candidate ``i`` of ``ev`` as ``tuning.json`` records it."""
    return {
        "gains": ev.gains[i],
        "cost": ev.cost[i],
        "tracking": ev.tracking[i],
        "energy": ev.energy[i],
        "overshoot": ev.overshoot[i],
        "max_abs_u": ev.max_u[i],
        "feasible": ev.feasible[i],
        "phase": ev.phase[i],
        "index": i,
    }


def kept_after_cluster_failure(err: ClusterError, out: str | Path | None, finished: list,
                               info: dict[str, Any]) -> ClusterError:  # fmt: skip
    """After a cluster failure: write the candidates finished before it (samples.npz,
    tuning.json with status 'incomplete') when ``out`` is given; the error to raise.
    ``finished``: (gains, scored result) of each evaluation, the baseline's first."""
    if not finished or out is None:
        return err
    base = finished[0]
    ev = Evaluation()
    for gains, res in finished[1:]:
        ev.record(gains, res, "finished")
    best = ev.best_index()
    result = TuneResult(
        {
            **info,
            "status": "incomplete",
            "error": str(err),
            "evaluations": len(ev),
            "baseline_cost": float(base[1]["cost"][0]),
            "best": None if best is None else {"gains": ev.gains[best], "cost": ev.cost[best]},
            "history_best_so_far": ev.history(),
        },
        report.samples_arrays(ev) if len(ev) else {},
    )
    result.save(out, figures=False)
    return ClusterError(
        f"{err}; the {len(ev)} candidates finished are kept in {out}/tuning.json"
        + (" and samples.npz" if len(ev) else "")
    )
