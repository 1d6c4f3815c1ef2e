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
import sys
import threading
import time
from collections.abc import Callable
from typing import TypeVar, final

__all__ = [
    "AbstractProgress",
    "CallbackProgress",
    "Countdown",
    "Progress",
    "SilentProgress",
    "TerminalProgress",
    "as_progress",
    "bar_text",
    "seconds_text",
]

T = TypeVar("T")


class AbstractProgress(abc.ABC):
    """How a long call reports: phases are timed (:attr:`phases`); :meth:`say` is the kind's.

    ``quiet``: whether it keeps what it is told to itself (work handed to other processes
    then stays silent too)."""

    quiet: bool = False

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
        return self.timed(text, work)

    def timed(self, text: str, work: Callable[[], T]) -> T:
        """Run ``work()`` as the phase ``text`` without announcing it (a short step the last
        line still accounts for); its wall time goes to :attr:`phases`."""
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

    quiet = True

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


#: How often the terminal's ticker redraws its line (elapsed seconds, and a bar), s.
TICK_S = 1.0


@final
class TerminalProgress(AbstractProgress):
    """Stage messages on stderr (nothing with ``quiet``); on a terminal, elapsed seconds
    while a stage runs.  :meth:`total` is the wall time since ``started`` (a
    :func:`time.perf_counter` reading; default now); the time until this object is made
    (imports, arguments) is the phase ``start-up``."""

    def __init__(self, quiet: bool = False, started: float | None = None):
        super().__init__()
        started = time.perf_counter() if started is None else started
        self.quiet = quiet
        self.tty = sys.stderr.isatty()
        self.t0 = started
        self.phases.append(("start-up", time.perf_counter() - started))
        self._lock = threading.Lock()
        self._ticked = False  # the ticker's "  12 s" is on the current line
        self._advanced: tuple[float, float, str] | None = None  # the running phase's bar

    def say(self, text: str) -> None:
        if not self.quiet or text.startswith("warning:"):  # warnings print under -q too
            with self._lock:
                head = "\r" if self._ticked else ""  # over the ticker, which is shorter
                self._ticked = False
                print(f"{head}armctl: {text}", file=sys.stderr, flush=True)

    def stage(self, text: str, work: Callable[[], T]) -> T:
        self.say(f"{text} ...")
        stop = threading.Event()
        t0 = time.perf_counter()

        self._advanced = None

        def tick():
            while not stop.wait(TICK_S):
                with self._lock:
                    line = f"\r  {time.perf_counter() - t0:5.0f} s"
                    if self._advanced is not None:
                        line += "  " + bar_text(*self._advanced)
                    print(line, end="", file=sys.stderr, flush=True)
                    self._ticked = True

        ticker = threading.Thread(target=tick, daemon=True)
        if self.tty and not self.quiet:
            ticker.start()
        try:
            return super().stage(text, work)
        finally:
            stop.set()
            if ticker.is_alive():
                ticker.join()
                if self._ticked:
                    print("\r", end="", file=sys.stderr)

    def advance(self, done: float, total: float, unit: str = "s") -> None:
        """Shown by the ticker, on a terminal only."""
        self._advanced = (done, total, unit)

    def total(self) -> float:
        return time.perf_counter() - self.t0

    def done(self) -> None:
        """The last line: the wall time the user waited, split into the timed phases (and
        ``other``: the time outside them); phases under 0.05 s are left out."""
        total = self.total()
        parts = [f"{name} {secs:.1f} s" for name, secs in self.phases if secs >= 0.05]
        other = total - sum(secs for _, secs in self.phases)
        if other >= 0.05:
            parts.append(f"other {other:.1f} s")
        self.say(f"done in {total:.1f} s" + (f" ({', '.join(parts)})" if parts else ""))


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
