"""Progress reports of long library calls (:func:`armctl.run`, :func:`armctl.tuning.tune`).

A library call reports through an :class:`AbstractProgress`: a line before each phase that
can take more than a moment (:meth:`~AbstractProgress.say`), and the phases themselves run
through :meth:`~AbstractProgress.stage`, which times them.  The default,
:class:`SilentProgress`, prints nothing; :class:`CallbackProgress` hands each line to a
function (a notebook widget, a logger); the command line passes one that prints to stderr.

Work of a known size (a sweep's members, tuning's candidates) is counted with a
:class:`Countdown`, which says how much is done and about how long the rest takes.
"""

import abc
import time
from collections.abc import Callable
from typing import TypeVar, final

__all__ = [
    "AbstractProgress",
    "CallbackProgress",
    "Countdown",
    "Progress",
    "SilentProgress",
    "as_progress",
    "bar_text",
    "seconds_text",
]

T = TypeVar("T")


class AbstractProgress(abc.ABC):
    """How a long call reports: phases are timed (:attr:`phases`); :meth:`say` is the kind's."""

    def __init__(self) -> None:
        #: (phase, seconds) of every :meth:`stage` so far, in order
        self.phases: list[tuple[str, float]] = []

    @abc.abstractmethod
    def say(self, text: str) -> None:
        """One line about what happens next (or a warning)."""

    def advance(self, done: float, total: float, unit: str = "s") -> None:
        """How far the running phase has come: ``done`` of ``total`` (e.g. simulated
        seconds of an experiment through the hardware loop); shown by progress that shows it."""
        return None

    def stage(self, text: str, work: Callable[[], T]) -> T:
        """Run ``work()`` as the phase ``text``; its wall time goes to :attr:`phases`."""
        t0 = time.perf_counter()
        try:
            return work()
        finally:
            self.phases.append((text, time.perf_counter() - t0))


#: The name of :class:`AbstractProgress` in type annotations.
Progress = AbstractProgress


@final
class SilentProgress(AbstractProgress):
    """Progress that prints nothing (the library's default): its phases are still timed."""

    def say(self, text: str) -> None:
        pass


@final
class CallbackProgress(AbstractProgress):
    """Progress that hands each line to ``say(text)``."""

    def __init__(self, say: Callable[[str], None]):
        super().__init__()
        self._say = say

    def say(self, text: str) -> None:
        self._say(text)


def bar_text(done: float, total: float, unit: str = "s", width: int = 20) -> str:
    """``"[#####.....]  5.0 of 20 s"``: a text bar of ``done`` out of ``total``."""
    frac = min(max(done / total, 0.0), 1.0) if total > 0 else 1.0
    filled = int(round(frac * width))
    return f"[{'#' * filled}{'.' * (width - filled)}] {done:.1f} of {total:g} {unit}"


def seconds_text(seconds: float) -> str:
    """A duration in seconds as a person reads it: ``"1.2 s"``, ``"42 s"``, ``"3 min 5 s"``."""
    if seconds < 10:
        return f"{seconds:.1f} s"
    if seconds < 60:
        return f"{seconds:.0f} s"
    minutes, secs = divmod(round(seconds), 60)
    if minutes < 60:
        return f"{minutes} min {secs} s"
    return f"{minutes // 60} h {minutes % 60} min"


class Countdown:
    """``total`` items of work counted as they finish, with an estimate of the time left.

    :meth:`add` counts items and takes their wall time from ``clock`` (seconds, default
    :func:`time.perf_counter`): the time since the previous :meth:`add` or :meth:`start`.
    Items counted with ``timed=False`` (reused, not run) add nothing to the mean.  The
    estimate is the mean time of the timed items times the items left.
    """

    def __init__(self, total: int, clock: Callable[[], float] = time.perf_counter):
        self.total = total
        self.clock = clock
        #: items done so far (timed or not)
        self.done = 0
        #: items done with their time counted, and that time in seconds
        self.timed = 0
        self.seconds = 0.0
        self._mark = clock()

    def start(self) -> None:
        """Start the clock now (the work before it, e.g. a compilation, is not counted)."""
        self._mark = self.clock()

    def add(self, n: int = 1, timed: bool = True) -> float:
        """Count ``n`` more items done; returns the seconds since the previous count."""
        now = self.clock()
        dt, self._mark = now - self._mark, now
        self.done += n
        if timed:
            self.timed += n
            self.seconds += dt
        return dt

    def left(self) -> float | None:
        """About how many seconds the items left take; ``None`` before any was timed."""
        if self.timed == 0:
            return None
        return self.seconds / self.timed * max(self.total - self.done, 0)

    def left_text(self) -> str:
        """``"; about 2.4 s left"``, or ``""`` when nothing is left or nothing was timed."""
        left = self.left()
        if left is None or self.done >= self.total:
            return ""
        return f"; about {seconds_text(left)} left"


def as_progress(
    progress: "AbstractProgress | Callable[[str], None] | None", fn: str = "progress"
) -> AbstractProgress:
    """A progress from ``None`` (silent), a callable ``say(text)`` or an
    :class:`AbstractProgress`; anything else is one error line naming the function ``fn``."""
    if progress is None:
        return SilentProgress()
    if isinstance(progress, AbstractProgress):
        return progress
    if callable(progress):
        return CallbackProgress(progress)
    from .errors import InputError

    raise InputError(
        f"{fn}: progress must be None, a callable say(text) or an "
        f"armctl.progress.AbstractProgress, got {type(progress).__name__}"
    )
