"""How a run ended: :class:`RunStatus`, whose members carry their message and their error.

A run's record keeps its status as the text ``metrics.json`` has always held
(``"completed"``, ``"diverged"``, ``"interrupted at t = 3.2 s"``, ``"stopped by the safety
layer (hold)"``, ``"incomplete"``, ``"failed"``); :meth:`RunStatus.of` reads it back.
"""

import enum

from ...errors import (
    RunFailed,
    RunInterrupted,
    SafetyStop,
    SimulationDiverged,
    SweepIncomplete,
)


class RunStatus(enum.Enum):
    """How a run ended (as :class:`diffrax.RESULTS` says how a solve ended)."""

    COMPLETED = "completed"
    DIVERGED = "diverged"
    STOPPED = "stopped by the safety layer"
    INTERRUPTED = "interrupted"
    INCOMPLETE = "incomplete"
    FAILED = "failed"

    @property
    def message(self) -> str:
        """What the status means, in one line."""
        return _MESSAGES[self]

    @property
    def error(self) -> type[RunFailed] | None:
        """The error a run that ended so raises (None for a completed run)."""
        return _ERRORS[self]

    @property
    def ok(self) -> bool:
        return self is RunStatus.COMPLETED

    @classmethod
    def of(cls, text: object) -> "RunStatus":
        """The status a record's ``status`` text says (a missing one: completed)."""
        if text is None:
            return cls.COMPLETED
        s = str(text)
        for member in cls:
            if s == member.value or s.startswith(member.value):
                return member
        return cls.FAILED


_MESSAGES = {
    RunStatus.COMPLETED: "the run completed",
    RunStatus.DIVERGED: "the run diverged: NaN or Inf, or a joint far beyond its limits",
    RunStatus.STOPPED: "the safety layer stopped the run (an end stop, the watchdog, a fault)",
    RunStatus.INTERRUPTED: "the run was interrupted before its end (Ctrl-C)",
    RunStatus.INCOMPLETE: "some runs of the sweep did not complete",
    RunStatus.FAILED: "the run failed",
}

_ERRORS: dict[RunStatus, type[RunFailed] | None] = {
    RunStatus.COMPLETED: None,
    RunStatus.DIVERGED: SimulationDiverged,
    RunStatus.STOPPED: SafetyStop,
    RunStatus.INTERRUPTED: RunInterrupted,
    RunStatus.INCOMPLETE: SweepIncomplete,
    RunStatus.FAILED: RunFailed,
}
