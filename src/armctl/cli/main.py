"""Entry point: ``armctl COMMAND ...``.

Every user error is an :class:`armctl.errors.ArmctlError`; it is printed as one
line ``armctl: error: ...`` with a non-zero exit status, never a traceback.  The parsers
import nothing heavy: ``armctl --help``, ``--version`` and ``list`` answer without JAX or
matplotlib, which a command imports when it runs.
"""

import argparse
import os
import sys

from .. import __version__
from .._devices import cpu_devices
from ..errors import ArmctlError


def _command_modules() -> tuple:
    """The command modules, each with ``add_parsers(sub)``; none imports another (and none
    imports anything heavy at the top)."""
    from . import animate, bench, codegen, compare, draw, linearize, model, reproduce, run, studio, sweep, tune, worker  # noqa: E501, I001  # fmt: skip

    return (model, run, sweep, compare, linearize, tune, bench, draw, codegen, animate, reproduce,
            studio, worker)  # fmt: skip


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, like every other user error
        self.exit(2, f"armctl: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="armctl",
        description="Model, simulate, tune and run energy-based controllers on robot arms.",
    )
    parser.add_argument("--version", action="version", version=f"armctl {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for module in _command_modules():
        module.add_parsers(sub)
    parser.set_defaults(entry=main)  # what ``armctl worker serve`` runs the handed commands with
    return parser


def main(argv: list[str] | None = None, *, started: float | None = None) -> int:
    """Run ``armctl`` with ``argv`` (default: the command line, handed to the resident
    worker if one runs); the exit status.  ``started``: when the user's wait began."""
    import warnings

    with warnings.catch_warnings():  # the process's warning display is restored after
        warnings.showwarning = _warning_line
        return _main(argv, started)


def _main(argv: list[str] | None, started: float | None = None) -> int:
    from . import _common

    _common.STARTED = _common.time.perf_counter() if started is None else started  # the wait
    if argv is None and sys.argv[1:2] == ["run"]:  # handed to a resident worker if one runs
        from ..resident import hand_over

        if (code := hand_over(sys.argv[1:], t0=_common.time.time())) is not None:
            return code
    os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "3")
    from .. import configure

    configure()  # keep XLA's compiled programs in armctl's cache
    if argv is None:  # the console script, not a call from Python (tests, notebooks)
        cpu_devices()
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:  # argparse: usage errors (status 2), --help/--version (0)
        return int(exit_.code or 0)
    if sys.stdout is None or sys.stdout.closed:  # ``armctl ... >&-``: nothing could be said
        print("armctl: error: standard output is closed", file=sys.stderr)
        return 1
    try:
        code = int(args.func(args) or 0)
        sys.stdout.flush()
        return code
    except ArmctlError as err:
        print(f"armctl: error: {err}", file=sys.stderr)
        return err.exit_code
    except KeyboardInterrupt:
        print("armctl: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (``armctl list | head``): stop quietly
        _silence_stdout()
        return 141
    except OSError as err:  # the disk or the terminal: one line, not a traceback
        where = f" ({err.filename})" if err.filename else ""
        print(f"armctl: error: cannot write{where}: {err.strerror or err}", file=sys.stderr)
        return 1


def _warning_line(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning as one ``armctl: warning:`` line (not Python's two-line form)."""
    text = str(message).replace("\n", " ")
    print(f"armctl: warning: {text}", file=sys.stderr if file is None else file)


def _silence_stdout() -> None:
    """Point stdout at /dev/null so that Python's exit-time flush raises nothing more."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
