"""Progress reports of long library calls (:func:`armctl.run`, :func:`armctl.tuning.tune`).

A library call reports through a :class:`Progress` object: a line before each phase that
can take more than a moment (:meth:`Progress.say`), and the phases themselves run through
:meth:`Progress.stage`, which times them.  The default, :class:`Progress` itself, is
silent; the command line passes one that prints to stderr.  Any object with these two
methods will do (a notebook widget, a logger).
"""

import time
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")


class Progress:
    """Silent progress: phases are timed (:attr:`phases`), nothing is printed."""

    def __init__(self) -> None:
        #: (phase, seconds) of every :meth:`stage` so far, in order
        self.phases: list[tuple[str, float]] = []

    def say(self, text: str) -> None:
        """One line about what happens next (or a warning)."""

    def stage(self, text: str, work: Callable[[], T]) -> T:
        """Run ``work()`` as the phase ``text``; its wall time goes to :attr:`phases`."""
        t0 = time.perf_counter()
        try:
            return work()
        finally:
            self.phases.append((text, time.perf_counter() - t0))


def as_progress(progress: "Progress | Callable[[str], None] | None") -> Progress:
    """A :class:`Progress` from ``None`` (silent), a callable ``say(text)`` or a Progress."""
    if progress is None:
        return Progress()
    if isinstance(progress, Progress) or (hasattr(progress, "say") and hasattr(progress, "stage")):
        return progress  # type: ignore[return-value]
    if callable(progress):
        say = progress

        class _Say(Progress):
            def say(self, text: str) -> None:
                say(text)

        return _Say()
    raise TypeError(f"progress: expected None, a callable or a Progress, got {progress!r}")
