"""The record of a run, typed per kind: what ``metrics.json`` holds, read through properties.

A record is frozen: it wraps the JSON object (JSON types, NaN as ``None``) that
``metrics.json`` holds, and :meth:`AbstractRecord.to_json` gives that object back unchanged,
so the file keeps its keys, values and order.  Each kind names the keys it always has as
typed properties; the metrics a law's family or a user's law adds stay readable by key
(``record["max_path_deviation_m"]``).
"""

import abc
import copy
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, final

from ._status import RunStatus


@dataclass(frozen=True)
class AbstractRecord(abc.ABC, Mapping[str, Any]):
    """One run's record (see the module docstring)."""

    data: Mapping[str, Any]

    def __post_init__(self) -> None:
        object.__setattr__(self, "data", MappingProxyType(copy.deepcopy(dict(self.data))))

    def __getitem__(self, key: str) -> Any:
        return self.data[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.data)

    def __len__(self) -> int:
        return len(self.data)

    def to_json(self) -> dict[str, Any]:
        """The JSON object ``metrics.json`` holds (a copy)."""
        return copy.deepcopy(dict(self.data))

    @property
    def status(self) -> RunStatus:
        return RunStatus.of(self.data.get("status"))

    @property
    @abc.abstractmethod
    def kind(self) -> str:
        """The scenario's kind."""

    @property
    def warnings(self) -> tuple[str, ...]:
        return tuple(self.data.get("warnings", ()))

    @property
    def armctl_version(self) -> str | None:
        return self.data.get("armctl_version")

    @property
    def scenario(self) -> Mapping[str, Any]:
        """The resolved scenario table the run ran."""
        return self.data.get("scenario", {})


@final
@dataclass(frozen=True)
class SimulationRecord(AbstractRecord):
    """A simulation or sampled-data run."""

    @property
    def kind(self) -> str:
        return str(self.data.get("kind", "simulation"))

    @property
    def law(self) -> str:
        return str(self.data["law"])

    @property
    def robot(self) -> str:
        return str(self.data["robot"])

    @property
    def joints(self) -> int:
        return int(self.data["joints"])

    @property
    def diverged_at(self) -> float | None:
        """When the run diverged (s); None for one that did not."""
        t = self.data.get("diverged_at")
        return None if t is None else float(t)

    @property
    def max_abs_error(self) -> list[float | None]:
        """max |q_i - q_d,i| over the run, rad, per joint (None without a joint reference)."""
        return list(self.data.get("max_abs_error") or [])

    @property
    def max_abs_u(self) -> list[float | None]:
        return list(self.data.get("max_abs_u") or [])

    @property
    def lyapunov_nonincreasing(self) -> bool | None:
        return self.data.get("lyapunov_nonincreasing")

    @property
    def wall_time_s(self) -> float | None:
        return self.data.get("wall_time_s")


@final
@dataclass(frozen=True)
class ExperimentRecord(AbstractRecord):
    """A run through the real-time loop against the simulated arm."""

    @property
    def kind(self) -> str:
        return "experiment"

    @property
    def law(self) -> str:
        return str(self.data["law"])

    @property
    def mode(self) -> str:
        """The safety layer's mode at the end (``run``, or the stop it made)."""
        return str(self.data.get("mode", "run"))

    @property
    def interrupted(self) -> bool:
        return bool(self.data.get("interrupted", False))

    @property
    def table_5_1(self) -> Mapping[str, Any] | None:
        return self.data.get("table_5_1")

    @property
    def faults(self) -> list[Mapping[str, Any]]:
        return list(self.data.get("faults", []))


@final
@dataclass(frozen=True)
class SweepRecord(AbstractRecord):
    """A ``[sweep]``: one record per member that has one."""

    @property
    def kind(self) -> str:
        return str(self.data.get("kind", "simulation"))

    @property
    def runs(self) -> list[Mapping[str, Any]]:
        return list(self.data.get("runs", []))

    @property
    def labels(self) -> list[str]:
        return [str(r.get("label")) for r in self.runs]

    @property
    def not_run(self) -> list[str]:
        return list(self.data.get("not_run", []))

    def member_status(self, label: str) -> RunStatus:
        """How the member ``label`` ended (not run: :attr:`RunStatus.INCOMPLETE`)."""
        for r in self.runs:
            if r.get("label") == label:
                return RunStatus.of(r.get("status"))
        return RunStatus.INCOMPLETE


@final
@dataclass(frozen=True)
class DrawingRecord(AbstractRecord):
    """A drawing scenario: one record per (canvas offset, method)."""

    @property
    def kind(self) -> str:
        return "drawing"

    @property
    def runs(self) -> list[Mapping[str, Any]]:
        return list(self.data.get("runs", []))


#: kind (``sweep`` for a sweep of any kind) -> its record's class.
RECORDS: dict[str, type[AbstractRecord]] = {
    "simulation": SimulationRecord,
    "sampled": SimulationRecord,
    "experiment": ExperimentRecord,
    "sweep": SweepRecord,
    "drawing": DrawingRecord,
}
