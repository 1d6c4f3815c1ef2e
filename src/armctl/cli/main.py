"""Entry point: ``armctl COMMAND ...``.

Every user error is an :class:`armctl.errors.ArmctlError`; it is printed as one
line ``armctl: error: ...`` with a non-zero exit status, never a traceback.
"""

import argparse
import os
import sys

from ..errors import ArmctlError


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, like every other user error
        self.exit(2, f"armctl: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    from . import model

    parser = _Parser(prog="armctl", description=__doc__.splitlines()[0] if __doc__ else None)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    model.add_parsers(sub)
    # run.py: run, list
    for extra in ("run", "sweep", "compare", "linearize", "tune", "bench", "draw"):
        try:
            module = __import__(f"armctl.cli.{extra}", fromlist=["add_parsers"])
        except ModuleNotFoundError as err:  # pragma: no cover - command not built yet
            if err.name != f"armctl.cli.{extra}":
                raise  # a broken import inside the module must not hide the command
            continue
        module.add_parsers(sub)
    return parser


def _cpu_devices() -> None:
    """One JAX CPU device per core (at most 8; ``ARMCTL_CPU_DEVICES=N`` sets N), so that
    ``simulate_batch`` can split a batch between the cores (XLA:CPU runs one computation
    on one core).  Only for the ``armctl`` process itself, before JAX starts its backend;
    single runs are unaffected (they run on the first device)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    try:
        n = int(os.environ.get("ARMCTL_CPU_DEVICES", min(cores, 8)))
    except ValueError:
        n = 1
    if n < 2:
        return
    import jax

    try:
        jax.config.update("jax_num_cpu_devices", n)
    except Exception:  # noqa: BLE001 - the backend already started (armctl used as a library)
        pass


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "3")
    if argv is None:  # the console script, not a call from Python (tests, notebooks)
        _cpu_devices()
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:  # argparse: usage errors (status 2) and --help (status 0)
        return int(exit_.code or 0)
    try:
        return int(args.func(args) or 0)
    except ArmctlError as err:
        print(f"armctl: error: {err}", file=sys.stderr)
        return err.exit_code
    except KeyboardInterrupt:
        print("armctl: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
