"""What :func:`armctl.report.reproduce` returns: the claims judged, the runs, the paths."""

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ._claims import Topic
from ._figures import FigureEntry
from ._judge import VERDICTS, Outcome, counts
from ._runs import RunRecord


@dataclass(frozen=True)
class Report:
    """What :func:`reproduce` made: the topics read, every claim's outcome, the runs (made
    or reused), the scenarios not run and why, the figure map, and where it all is."""

    out: Path
    topics: tuple[Topic, ...]
    outcomes: tuple[Outcome, ...]
    runs: tuple[RunRecord, ...]
    not_run: dict[str, str] = field(default_factory=dict)
    figure_map: tuple[FigureEntry, ...] = ()
    quick: bool = False

    @property
    def index(self) -> Path:
        """The HTML report."""
        return self.out / "index.html"

    @property
    def counts(self) -> dict[str, int]:
        """Claims per verdict (:data:`armctl.report.VERDICTS`, zeros included)."""
        return counts(self.outcomes)

    def outcomes_of(self, topic: Topic) -> tuple[Outcome, ...]:
        return tuple(o for o in self.outcomes if o.claim.topic == topic.name)

    def run_of(self, scenario: str) -> RunRecord | None:
        return next((r for r in self.runs if r.scenario == scenario), None)

    def summary(self) -> str:
        """One line per verdict with claims, then the runs made and reused."""
        c = self.counts
        lines = [f"{len(self.outcomes)} claims in {len(self.topics)} topics:"]
        lines += [f"  {c[v]:4d} {v}" for v in VERDICTS if c[v] or v in VERDICTS[:6]]
        made = sum(not r.reused for r in self.runs)
        lines.append(
            f"{len(self.runs)} scenarios: {made} run, {len(self.runs) - made} reused, "
            f"{len(self.not_run)} not run"
        )
        return "\n".join(lines)

    def record(self) -> dict[str, Any]:
        """The report as JSON data (``report.json``)."""
        return {
            "quick": self.quick,
            "counts": self.counts,
            "not_run": self.not_run,
            "claims": [
                {
                    "id": o.claim.id,
                    "topic": o.claim.topic,
                    "scenario": o.claim.scenario,
                    "metric": o.claim.metric,
                    "thesis_value": o.claim.thesis_value,
                    "value": o.value,
                    "verdict": o.verdict,
                    "detail": o.why(),
                    "band": o.band,
                    "cause": [
                        {
                            "scenario": c.check.scenario,
                            "metric": c.check.metric,
                            "shows": c.check.shows,
                            "value": c.value,
                            "holds": c.holds,
                        }
                        for c in o.causes
                    ],  # fmt: skip
                }
                for o in self.outcomes
            ],
        }
