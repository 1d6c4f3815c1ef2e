"""The exceptions armctl raises for a user's mistake.

Every error a user can cause derives from :class:`ArmctlError`; the CLI prints
its message on one line and exits with a non-zero status, never a traceback.
"""

import difflib
import functools
from collections.abc import Callable, Iterable
from typing import ParamSpec, TypeVar

_P = ParamSpec("_P")
_R = TypeVar("_R")


class ArmctlError(Exception):
    """Base class: a problem the user can fix.  ``exit_code`` is the CLI's status."""

    exit_code = 2


class PrecisionError(ArmctlError):
    """JAX would compute in float32."""


class DescriptionError(ArmctlError, ValueError):
    """A robot description is malformed or physically impossible."""


class DescriptionWarning(UserWarning):
    """Robot data that is accepted but unusual (e.g. published inertias no rigid body has)."""


class CacheWarning(UserWarning):
    """An artefact armctl keeps on disk (a traced program, a bound, a compiled library)
    failed its check (missing or wrong checksum, unreadable) and was rebuilt."""


class ProgramCacheWarning(CacheWarning):
    """A program kept on disk (``$ARMCTL_CACHE_DIR/programs``) could not be used and was
    traced again."""


class UnknownNameError(ArmctlError, KeyError):
    """A robot, scenario, controller or key name that does not exist."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class InputError(ArmctlError, ValueError):
    """A numeric input of the wrong length, type or value."""


class GainError(ArmctlError, ValueError):
    """Controller gains that break the conditions of the theorem they implement."""


class ScenarioError(ArmctlError, ValueError):
    """A scenario file that cannot be run."""


class RunFailed(ArmctlError, RuntimeError):
    """A run that did not complete.  ``result``: what it computed (an
    :class:`armctl.scenario.Result`, with its status), attached by :func:`armctl.run`;
    nothing computed is lost."""

    def __init__(self, message: str, *, result=None):
        super().__init__(message)
        self.result = result


class SimulationDiverged(RunFailed):
    """A run produced NaN/Inf or left the joint range; the partial result is kept
    (``partial``: the finite part of the trajectory)."""

    def __init__(self, message: str, partial=None, *, result=None):
        super().__init__(message, result=result)
        self.partial = partial


class RunInterrupted(RunFailed):
    """A run stopped by the user (Ctrl-C) before its end; what it finished is kept."""

    exit_code = 130


def one_line(text: str) -> str:
    """``text`` with control characters (newlines, escape codes) written as escapes."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def one_line_errors(f: Callable[_P, _R]) -> Callable[_P, _R]:
    """``f`` with the message of any :class:`DescriptionError` it raises put on one line."""

    @functools.wraps(f)
    def wrapper(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        try:
            return f(*args, **kwargs)
        except DescriptionError as err:
            text = str(err)
            if one_line(text) == text:
                raise
            raise DescriptionError(one_line(text)) from None

    return wrapper


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """``" (did you mean 'x'?)"`` for the closest choice, or ``""``."""
    close = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.5)
    return f" (did you mean '{close[0]}'?)" if close else ""


def unknown(kind: str, name: str, choices: Iterable[str]) -> UnknownNameError:
    """An :class:`UnknownNameError` that lists the choices and suggests the closest."""
    choices = sorted(choices)
    return UnknownNameError(
        f"unknown {kind} '{name}'{did_you_mean(name, choices)}; choose from: {', '.join(choices)}"
    )


class TuningFailed(ArmctlError, RuntimeError):
    """A tuning run in which no candidate met the constraints, or whose winner's re-run
    failed; what it computed is kept as ``partial`` (an :class:`armctl.tuning.TuneResult`)."""

    def __init__(self, message: str, partial=None):
        super().__init__(message)
        self.partial = partial


class SafetyStop(RunFailed):
    """The hardware loop's safety layer stopped a run (end stop, watchdog); results kept."""


class SweepIncomplete(RunFailed):
    """Some members of a sweep failed or diverged; every finished one is kept (on disk with
    ``out``; ``--resume``)."""


class ClaimsError(ArmctlError, ValueError):
    """A claims file or the figure map of the reproduction report (``armctl.report``) that
    cannot be read: the message names the file and the key."""
